//! The page's measured run: a logger file chosen beside
//! the design, compared through `POST /api/v1/comparisons`, the verdict on
//! the measurement, measured G drawn on the simulated with the misfit, the
//! misfit table and the calibrated check; a bad file's error naming its
//! line; a recording of another slide shown inconclusive, and no result left
//! on screen once another comparison starts or fails; a light and a heavy
//! rider's runs compared together, each with its rider; screenshots at 1400
//! and 390 px.

use super::*;

/// Chooses `path` (in the repository) as the logger file.
async fn choose_logger_file(c: &Client, path: &str) {
    choose_logger_files(c, &[path]).await;
}

/// Chooses `paths` (in the repository) as the logger files, one a run,
/// instead of any chosen before.
async fn choose_logger_files(c: &Client, paths: &[&str]) {
    let full: Vec<String> = paths
        .iter()
        .map(|p| {
            let f = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p);
            f.to_str().expect("a UTF-8 path").to_string()
        })
        .collect();
    js(c, "document.getElementById('measured-file').value = '';").await;
    c.find(Locator::Css("#measured-file"))
        .await
        .expect("the logger file input")
        .send_keys(&full.join("\n"))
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
    compare_broken_file(c, "measured-bad.csv").await;

    choose_logger_file(c, "examples/measured/family-short-generic.csv").await;
    js(c, "document.getElementById('calibrate').checked = true;").await;
    let job = compared_job(c).await;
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
    // The two misfits on screen are different figures, and each says which:
    // the overlay's is this run's |G| at the stated friction, the fit's the
    // RMS of the G components over what it fits, from the scan's start.
    let key = js(
        c,
        "return document.getElementById('overlay-key').textContent;",
    )
    .await;
    let rms_g = rms(run);
    assert!(
        key.as_str().is_some_and(
            |k| k.contains("this run's |G|") && k.contains(&format!("RMS {rms_g:.3} g"))
        ),
        "{key}"
    );
    let fit = js(
        c,
        "return document.getElementById('fit-misfit').textContent;",
    )
    .await;
    let before = r["calibration"]["rms_before_g"]
        .as_f64()
        .expect("the fit's start");
    assert!(
        fit.as_str().is_some_and(|t| t.contains("G components")
            && t.contains(&format!("{before:.4} g at its start"))
            && t.contains("another figure")),
        "{fit}"
    );
    let recheck = js(c, "return document.getElementById('recheck').textContent;").await;
    assert!(
        recheck
            .as_str()
            .unwrap_or("")
            .contains("with the calibration"),
        "{recheck}"
    );
    no_page_errors(c).await;
    for (size, name) in [(DESKTOP, "measured-1400"), (PHONE, "measured-390")] {
        c.set_window_size(size.0, size.1).await.expect("resize");
        assert_measured_fits(c, name).await;
        screenshot(c, &format!("{name}.png")).await;
        element_screenshot(c, "#measured-result", &format!("{name}-panel.png")).await;
    }
}

/// Records, at every comparison the page posts, what the measured panel
/// shows at that moment (in `window.atComparisonPost`): a result still on
/// screen then belongs to the comparison before.
async fn record_panel_at_each_comparison(c: &Client) {
    js(
        c,
        r#"window.atComparisonPost = [];
        const send = window.fetch;
        window.fetch = function (path, init) {
          if (String(path).startsWith('/api/v1/comparisons') && init && init.method === 'POST') {
            const box = document.getElementById('measured-result');
            window.atComparisonPost.push({hidden: box.hidden, verdict: box.dataset.verdict || null,
              text: document.getElementById('measured-verdict').textContent.slice(0, 80),
              misfit_rows: document.querySelectorAll('#misfit tbody tr').length,
              overlay_lines: document.querySelectorAll('#overlay polyline').length});
          }
          return send.apply(this, arguments);
        };"#,
    )
    .await;
}

/// What the measured panel showed when the last comparison was posted.
async fn panel_at_last_post(c: &Client) -> Value {
    js(
        c,
        "return window.atComparisonPost[window.atComparisonPost.length - 1];",
    )
    .await
}

/// The measured panel empty and hidden: no verdict, overlay or table rows.
const PANEL_CLEARED: &str = "(() => { const box = document.getElementById('measured-result'); return box.hidden && !box.dataset.verdict && !box.dataset.comparison && document.getElementById('measured-verdict').textContent === '' && document.querySelectorAll('#misfit tbody tr, #overlay *, #overlay-calibrated *').length === 0 && document.getElementById('calibration').textContent === ''; })()";

/// At the window's width: nothing wider than the window, no table wider
/// than its own scroll box, every text of the overlays shown at least 10 CSS
/// px and inside its chart.
async fn assert_measured_fits(c: &Client, name: &str) {
    let overflow = js(
        c,
        "return document.documentElement.scrollWidth - window.innerWidth;",
    )
    .await;
    assert!(
        overflow.as_i64().unwrap_or(99) <= 1,
        "{name}: the page overflows by {overflow}"
    );
    // The overlay is drawn again at its new width.
    wait_js(c, "[...document.querySelectorAll('#measured-result svg.overlay')].filter(svg => svg.clientWidth > 0).every(svg => svg.viewBox.baseVal.width === Math.round(svg.clientWidth))").await;
    let tables = js(c, "return [...document.querySelectorAll('#measured-result table')].map(t => { const w = t.closest('.table-wrap'); return [t.id, w ? w.scrollWidth - w.clientWidth : 99, Math.round(t.getBoundingClientRect().right - document.getElementById('measured-result').getBoundingClientRect().right)]; });").await;
    for t in tables.as_array().expect("tables") {
        assert!(
            t[1].as_i64().unwrap_or(99) <= 1 && t[2].as_i64().unwrap_or(99) <= 1,
            "{name}: table {t} is wider than its box"
        );
    }
    let texts = js(c, "return [...document.querySelectorAll('#measured-result svg.overlay')].filter(svg => svg.clientWidth > 0).flatMap(svg => { const k = svg.getScreenCTM().a, w = svg.viewBox.baseVal.width; return [...svg.querySelectorAll('text')].map(t => { const b = t.getBBox(); return [svg.id, t.textContent, +(parseFloat(getComputedStyle(t).fontSize) * k).toFixed(2), b.x >= -0.5 && b.x + b.width <= w + 0.5]; }); });").await;
    let texts = texts.as_array().expect("overlay texts");
    assert!(texts.len() >= 5, "{name}: {texts:?}");
    for t in texts {
        assert!(
            t[2].as_f64().unwrap_or(0.0) >= 10.0 && t[3] == json!(true),
            "{name}: overlay text {t} is under 10 px or outside the chart"
        );
    }
}

/// A screenshot of the element `css` alone, the window made tall enough for
/// it first (an element screenshot stops at the window's edge), then put back.
pub(super) async fn element_screenshot(c: &Client, css: &str, name: &str) {
    let (w, h) = c.get_window_size().await.expect("window size");
    let full = js(c, "return document.documentElement.scrollHeight;").await;
    let full_h = full.as_u64().unwrap_or(h).clamp(h, 6000) as u32;
    c.set_window_size(w as u32, full_h + 120)
        .await
        .expect("resize");
    tokio::time::sleep(Duration::from_millis(300)).await;
    let png = c
        .find(Locator::Css(css))
        .await
        .expect("the element")
        .screenshot()
        .await
        .expect("an element screenshot");
    c.set_window_size(w as u32, h as u32)
        .await
        .expect("resize back");
    std::fs::write(artifacts().join(name), png).expect("screenshot written");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_recording_of_another_slide_is_inconclusive_and_no_result_outlives_its_comparison() {
    let sess = session().await;
    let c = &sess.c;
    defaults_read(c).await;
    record_panel_at_each_comparison(c).await;
    pick_example(c, "family-short").await;
    choose_logger_file(c, "examples/measured/family-short-generic.csv").await;
    compare(c).await;
    let v = wait_js(
        c,
        "document.getElementById('measured-result').dataset.verdict",
    )
    .await;
    assert_eq!(v, json!("pass"));
    let text = js(
        c,
        "return document.getElementById('measured-verdict').textContent;",
    )
    .await;
    assert!(
        text.as_str().unwrap_or("").contains("MEASUREMENT PASSES"),
        "{text}"
    );

    // The same recording against the speed slide: it cannot be of it.
    pick_example(c, "speed-slide").await;
    wait_js(
        c,
        "document.getElementById('geometry-info').textContent.startsWith('Speed Slide')",
    )
    .await;
    // Another design: the pass of the one before goes with it.
    assert_eq!(
        js(c, &format!("return {PANEL_CLEARED};")).await,
        json!(true)
    );
    compare(c).await;
    let v = wait_js(
        c,
        "document.getElementById('measured-result').dataset.verdict",
    )
    .await;
    assert_eq!(v, json!("inconclusive"));
    let at_post = panel_at_last_post(c).await;
    assert_eq!(
        at_post,
        json!({"hidden": true, "verdict": null, "text": "", "misfit_rows": 0, "overlay_lines": 0}),
        "the pass stood while the next comparison was sent"
    );
    let id = js(
        c,
        "return document.getElementById('measured-result').dataset.comparison;",
    )
    .await;
    let job = fetch_json(
        c,
        &format!("/api/v1/comparisons/{}", id.as_str().expect("an id")),
    )
    .await;
    let r = &job["result"];
    assert_eq!(r["design"]["name"], json!("Speed Slide"));
    assert_eq!(r["verdict"]["status"], json!("inconclusive"));
    assert_eq!(r["verdict"]["pass"], json!(false));
    let reasons = r["runs"][0]["design_match"]["reasons"]
        .as_array()
        .expect("reasons");
    assert!(!reasons.is_empty());
    let shown = js(c, "return [document.querySelector('#measured-verdict .big').textContent, getComputedStyle(document.querySelector('#measured-verdict .big')).color, [...document.querySelectorAll('#measured-verdict ul.reasons li')].map(li => li.textContent), document.body.innerText];").await;
    assert_eq!(
        shown[0],
        json!("INCONCLUSIVE: this recording cannot be of this design")
    );
    // Amber (--warn), neither the pass green nor the fail red.
    assert_eq!(shown[1], json!("rgb(154, 103, 0)"));
    assert_eq!(shown[2], json!(reasons));
    let body = shown[3].as_str().unwrap_or("");
    assert!(
        reasons[0]
            .as_str()
            .is_some_and(|x| x.contains("correlation of |G|") && x.contains("under 0.8")),
        "{reasons:?}"
    );
    assert!(!body.contains("PASS"), "a pass left on screen: {body}");
    no_page_errors(c).await;
    for (size, name) in [
        (DESKTOP, "measured-inconclusive-1400"),
        (PHONE, "measured-inconclusive-390"),
    ] {
        c.set_window_size(size.0, size.1).await.expect("resize");
        assert_measured_fits(c, name).await;
        screenshot(c, &format!("{name}.png")).await;
        element_screenshot(c, "#measured-result", &format!("{name}-panel.png")).await;
    }

    // A broken file: its error, and nothing left of the inconclusive result.
    compare_broken_file(c, "measured-broken.csv").await;
    assert_eq!(
        js(c, &format!("return {PANEL_CLEARED};")).await,
        json!(true)
    );
    assert_eq!(
        panel_at_last_post(c).await["hidden"],
        json!(true),
        "the inconclusive result stood while the broken file was sent"
    );
    let body = js(c, "return document.body.innerText;").await;
    let body = body.as_str().unwrap_or("");
    assert!(
        !body.contains("PASS") && !body.contains("INCONCLUSIVE"),
        "{body}"
    );
    no_page_errors(c).await;
    sess.end().await;
}

/// Presses "Compare with the measured run" and gives the comparison's job
/// once the page shows it.
async fn compared_job(c: &Client) -> Value {
    compare(c).await;
    let id = wait_js(
        c,
        "document.getElementById('measured-result').dataset.comparison",
    )
    .await;
    let id = id.as_str().expect("the comparison's id").to_string();
    fetch_json(c, &format!("/api/v1/comparisons/{id}")).await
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
/// Compares a logger file (written as `name`) whose third line holds a word
/// for a number: the page shows the problem naming the field, the line and
/// the column.
async fn compare_broken_file(c: &Client, name: &str) {
    let bad = scratch_file(name, "t_s,ax_g,ay_g,az_g\n0,0,0,1\n0.01,0,zero,1\n");
    choose_logger_file(c, &bad).await;
    compare(c).await;
    let err = wait_js(c, "document.getElementById('measured-errors').textContent").await;
    let err = err.as_str().unwrap_or("");
    assert!(
        err.contains("measured[0].csv") && err.contains("line 3, column ay_g"),
        "{err}"
    );
}

fn scratch_file(name: &str, body: &str) -> String {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let p = dir.join(name);
    std::fs::write(&p, body).expect("scratch file");
    p.to_str().expect("UTF-8").to_string()
}

/// A light and a heavy rider's runs chosen together, the first given the
/// child preset and the second a mass: one comparison of two runs, each
/// named with its rider in the runs table, the worst marked and shown
/// first, another shown when its row is picked; the table fits the phone.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn several_riders_runs_are_compared_together() {
    let sess = session().await;
    let c = &sess.c;
    defaults_read(c).await;
    pick_example(c, "family-short").await;
    choose_logger_files(
        c,
        &[
            "examples/measured/family-short-child.csv",
            "examples/measured/family-short-heavy.csv",
        ],
    )
    .await;
    let rows = js(
        c,
        "return document.querySelectorAll('#measured-runs .run-rider').length;",
    )
    .await;
    assert_eq!(rows, json!(2), "one rider row a file");
    js(
        c,
        r#"const rows = document.querySelectorAll('#measured-runs .run-rider');
        const sel = rows[0].querySelector('.run-preset'); sel.value = 'child'; sel.dispatchEvent(new Event('change'));
        const kg = rows[1].querySelector('.run-mass'); kg.value = '120'; kg.dispatchEvent(new Event('input'));
        document.getElementById('calibrate').checked = true;"#,
    )
    .await;
    let job = compared_job(c).await;
    let r = &job["result"];
    assert_eq!(
        r["runs"][0]["rider"]["name"], "child",
        "{}",
        r["runs"][0]["rider"]
    );
    assert_eq!(r["runs"][1]["rider"]["mass_kg"], 120.0);
    let f = r["calibration"]["parameters"][0]["value"]
        .as_f64()
        .unwrap_or(0.0);
    assert!((f / 0.095 - 1.0).abs() < 0.05, "{f}");
    let worst = r["verdict"]["worst_run"]["run"]
        .as_u64()
        .expect("a worst run") as usize;
    let table = js(c, "return {hidden: document.getElementById('runs-wrap').hidden, rows: [...document.querySelectorAll('#runs tbody tr')].map(r => [r.children[0].textContent, r.children[1].textContent, r.getAttribute('aria-selected')])};").await;
    assert_eq!(table["hidden"], json!(false), "{table}");
    let rows = table["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 2, "{table}");
    assert_eq!(rows[0][1], json!("child, 25 kg"), "{table}");
    assert_eq!(rows[1][1], json!("120.0 kg"), "{table}");
    assert!(
        rows[worst][0].as_str().unwrap_or("").ends_with("(worst)"),
        "{table}"
    );
    assert_eq!(
        rows[worst][2],
        json!("true"),
        "the worst is shown first: {table}"
    );
    let shown = |i: usize| r["runs"][i]["name"].as_str().unwrap_or("").to_string();
    let text = js(
        c,
        "return document.getElementById('measured-verdict').textContent;",
    )
    .await;
    assert!(
        text.as_str()
            .unwrap_or("")
            .contains(&format!("Shown: {}", shown(worst))),
        "{text}"
    );
    let other = 1 - worst;
    js(
        c,
        &format!(
            "document.querySelectorAll('#runs tbody tr')[{other}].querySelector('button').click();"
        ),
    )
    .await;
    wait_js(
        c,
        &format!(
            "document.getElementById('measured-verdict').textContent.includes('Shown: {}')",
            shown(other)
        ),
    )
    .await;
    let n = r["runs"][other]["overlay"]["s_m"]
        .as_array()
        .map_or(0, Vec::len);
    assert_eq!(
        js(
            c,
            "return +document.getElementById('overlay').dataset.points;"
        )
        .await,
        json!(n),
        "the picked run's overlay"
    );
    no_page_errors(c).await;
    for (size, name) in [
        (DESKTOP, "measured-riders-1400"),
        (PHONE, "measured-riders-390"),
    ] {
        c.set_window_size(size.0, size.1).await.expect("resize");
        assert_measured_fits(c, name).await;
        screenshot(c, &format!("{name}.png")).await;
        element_screenshot(c, "#measured-result", &format!("{name}-panel.png")).await;
    }
    sess.end().await;
}
