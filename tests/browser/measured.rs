//! The page's measured run: a logger file chosen beside
//! the design, compared through `POST /api/v1/comparisons`, the verdict on
//! the measurement, measured G drawn on the simulated with the misfit, the
//! misfit table and the calibrated check; a bad file's error naming its
//! line; screenshots at 1400 and 390 px.

use super::*;

/// Chooses `path` (in the repository) as the logger file.
async fn choose_logger_file(c: &Client, path: &str) {
    let full = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path);
    c.find(Locator::Css("#measured-file"))
        .await
        .expect("the logger file input")
        .send_keys(full.to_str().expect("a UTF-8 path"))
        .await
        .expect("file chosen");
    wait_js(
        c,
        "document.getElementById('measured-info').textContent.includes('lines read')",
    )
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_logger_file_is_compared_and_drawn_on_the_simulation() {
    let sess = session().await;
    let c = &sess.c;
    defaults_read(c).await;
    pick_example(c, "family-short").await;
    // A bad file first: the problem names the field and the line.
    let bad = scratch_file(
        "measured-bad.csv",
        "t_s,ax_g,ay_g,az_g\n0,0,0,1\n0.01,0,zero,1\n",
    );
    choose_logger_file(c, &bad).await;
    compare(c).await;
    let err = wait_js(c, "document.getElementById('measured-errors').textContent").await;
    let err = err.as_str().unwrap_or("");
    assert!(
        err.contains("measured[0].csv") && err.contains("line 3, column ay_g"),
        "{err}"
    );

    choose_logger_file(c, "examples/measured/family-short-generic.csv").await;
    js(c, "document.getElementById('calibrate').checked = true;").await;
    compare(c).await;
    let id = wait_js(
        c,
        "document.getElementById('measured-result').dataset.comparison",
    )
    .await;
    let id = id.as_str().expect("the comparison's id").to_string();
    let job = fetch_json(c, &format!("/api/v1/comparisons/{id}")).await;
    let r = &job["result"];
    let run = &r["runs"][0];
    assert_eq!(
        js(
            c,
            "return document.getElementById('measured-result').dataset.verdict;"
        )
        .await,
        json!(if run["measured"]["verdict"]["pass"] == true {
            "pass"
        } else {
            "fail"
        })
    );
    // The overlay draws every point of the result's, both sides and the misfit.
    let n = run["overlay"]["s_m"].as_array().map_or(0, Vec::len);
    assert!(n > 100, "{n} overlay points");
    assert_eq!(
        js(
            c,
            "return +document.getElementById('overlay').dataset.points;"
        )
        .await,
        json!(n)
    );
    for class in ["measured-line", "simulated-line", "diff-line"] {
        let pts = js(c, &format!("const p = document.querySelector('#overlay polyline.{class}'); return p ? p.getAttribute('points').split(' ').length : 0;")).await;
        assert_eq!(pts, json!(n), "{class}");
    }
    assert!(js(c, "return !!document.querySelector('#overlay rect.band');").await == json!(true));
    // Against the calibrated model too, the misfit smaller there.
    let m = run["calibrated"]["overlay"]["s_m"]
        .as_array()
        .map_or(0, Vec::len);
    assert_eq!(
        js(
            c,
            "return +document.getElementById('overlay-calibrated').dataset.points;"
        )
        .await,
        json!(m)
    );
    let rms = |v: &Value| v["misfit"][0]["rms"].as_f64().unwrap();
    assert!(
        rms(&run["calibrated"]) < rms(run),
        "calibration lowers the misfit"
    );
    // The misfit table: one row per signal of the result, its RMS as shown.
    let rows = js(c, "return [...document.querySelectorAll('#misfit tbody tr')].map(r => [r.dataset.signal, r.children[1].textContent]);").await;
    let want: Vec<Value> = run["misfit"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| json!([m["signal"], format!("{:.3}", m["rms"].as_f64().unwrap())]))
        .collect();
    assert_eq!(rows, json!(want));
    // The calibration and the rerun check.
    let fitted = js(c, "return document.querySelector('#calibration-table tr[data-param=friction] td:last-child').textContent;").await;
    let f = r["calibration"]["parameters"][0]["value"].as_f64().unwrap();
    assert!(
        fitted
            .as_str()
            .unwrap_or("")
            .starts_with(&format!("{f:.4}")),
        "{fitted}"
    );
    assert!((f / 0.095 - 1.0).abs() < 0.05, "{f}");
    let recheck = js(c, "return document.getElementById('recheck').textContent;").await;
    assert!(
        recheck
            .as_str()
            .unwrap_or("")
            .contains("with the calibration"),
        "{recheck}"
    );
    no_page_errors(c).await;
    for (size, name) in [(DESKTOP, "measured-1400.png"), (PHONE, "measured-390.png")] {
        c.set_window_size(size.0, size.1).await.expect("resize");
        let overflow = js(
            c,
            "return document.documentElement.scrollWidth - window.innerWidth;",
        )
        .await;
        assert!(
            overflow.as_i64().unwrap_or(99) <= 1,
            "{name}: overflows by {overflow}"
        );
        js(
            c,
            "document.getElementById('measured-result').scrollIntoView();",
        )
        .await;
        screenshot(c, name).await;
    }
}

/// Presses "Compare with the measured run".
async fn compare(c: &Client) {
    c.find(Locator::Css("#run-compare"))
        .await
        .expect("the compare button")
        .click()
        .await
        .expect("clicked");
}

/// A file under the target directory with `body`, for the file input.
fn scratch_file(name: &str, body: &str) -> String {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let p = dir.join(name);
    std::fs::write(&p, body).expect("scratch file");
    p.to_str().expect("UTF-8").to_string()
}
