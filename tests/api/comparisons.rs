//! Measured runs through HTTP (`POST /api/v1/comparisons`): a logger file
//! to a verdict on the measurement and a calibrated population check, the
//! same answer as `slidecheck compare`, the report with its section, and
//! bad files refused as problems naming the field and the line.

use crate::harness::{Server, id_of};
use crate::support::{example_json, example_path, slidecheck};
use serde_json::{Value, json};
use std::time::Instant;

const CMPS: &str = "/api/v1/comparisons";
const GENERIC: &str = include_str!("../../examples/measured/family-short-generic.csv");

#[test]
fn a_logger_file_gives_a_verdict_a_calibration_and_a_report() {
    let s = Server::start(|_| {});
    let body = json!({"design": example_json("family-short"),
        "measured": [{"csv": GENERIC, "name": "family-short-generic.csv"}],
        "comparison": {"calibrate": ["friction"]}});
    let r = s.post(&format!("{CMPS}?wait=600"), &body);
    assert_eq!(r.status, 200, "{}", r.text());
    let doc = r.json();
    assert_eq!(doc["kind"], "comparison");
    assert_eq!(doc["status"], "done", "{doc}");
    let result = &doc["result"];
    assert_eq!(result["verdict"]["pass"], true);
    let f = result["calibration"]["parameters"][0]["value"]
        .as_f64()
        .unwrap();
    let off = result["calibration"]["offsets"][0]["value_s"]
        .as_f64()
        .unwrap();
    println!("API: friction {f:.5} (true 0.095), offset {off:.4} s (true 2.5)");
    assert!((f / 0.095 - 1.0).abs() < 0.05, "{f}");
    assert!((off - 2.5).abs() < 0.05, "{off}");
    assert_eq!(result["recheck"]["after"]["cases_run"], 27);
    // The command line's answer, field for field.
    let out = slidecheck(&[
        "compare",
        &example_path("family-short"),
        "--measured",
        "examples/measured/family-short-generic.csv",
        "--calibrate",
    ]);
    let cli: Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["verdict", "runs", "calibration", "recheck", "rule_set"] {
        assert_eq!(result[key], cli[key], "{key} differs");
    }
    // The report: the calibrated check's, with the section.
    let id = id_of(&r);
    let link = doc["links"]["report"].as_str().unwrap().to_string();
    assert_eq!(link, format!("{CMPS}/{id}/report"));
    let rep = s.get(&link);
    assert_eq!(rep.status, 200);
    let html = rep.text();
    assert!(
        html.contains("</span> Measured against design</h2>"),
        "no section"
    );
    assert!(html.contains("Acceptance check"), "not the check's report");
    // Measured on simulated, against the design and the calibrated model.
    assert_eq!(
        html.matches("aria-label=\"Measured and simulated G along the chute\"")
            .count(),
        2
    );
    assert!(html.contains("Against the calibrated model"));
    // Submitted again: the stored result, not a second run.
    let again = s.post(CMPS, &body);
    assert_eq!(again.json()["reused"], true, "{}", again.text());
}

#[test]
fn bad_files_are_problems_naming_the_field_and_the_line() {
    let s = Server::start(|_| {});
    let design = example_json("family-short");
    let mut broken: Vec<&str> = GENERIC.lines().collect();
    broken[40] = "0.195,0.1,abc,1.0,0";
    let broken = broken.join("\n");
    for (measured, comparison, field, want) in [
        (
            json!([{"csv": broken}]),
            json!({}),
            "measured[0].csv",
            "line 41, column ay_g: \"abc\" is not a number",
        ),
        (
            json!([{"csv": "t_s,ax_g,ay_g,az_g\n0,0,0,1\n0.5,0,0,1\n"}]),
            json!({}),
            "measured[0].csv",
            "sampling rate is 2.0 Hz",
        ),
        (json!([]), json!({}), "measured", "give 1 to 10"),
        (
            json!([{"csv": GENERIC, "axes": "x=x,y=x,z=z"}]),
            json!({}),
            "measured[0].axes",
            "used twice",
        ),
        (
            json!([{"csv": GENERIC}]),
            json!({"filter": "bessel"}),
            "comparison.filter",
            "unknown filter",
        ),
        (
            json!([{"csv": GENERIC}]),
            json!({"calibrate": ["stiffness"]}),
            "comparison.calibrate[0]",
            "not a parameter",
        ),
        (
            json!([{"csv": GENERIC}]),
            json!({"align": "gates"}),
            "measured[0]",
            "needs timing gates",
        ),
    ] {
        let r = s.post(
            &format!("{CMPS}?wait=600"),
            &json!({"design": design, "measured": measured, "comparison": comparison}),
        );
        let p = r.json();
        // Refused at submission, or the job failed on its input.
        let (status, errors) = if r.status == 422 {
            (422, p["errors"].clone())
        } else {
            assert_eq!(p["status"], "failed", "{}", r.text());
            (
                p["error"]["status"].as_u64().unwrap_or(0) as u16,
                p["error"]["errors"].clone(),
            )
        };
        assert_eq!(status, 422, "{}", r.text());
        let hit = errors.as_array().unwrap().iter().any(|e| {
            e["field"] == field && e["message"].as_str().is_some_and(|m| m.contains(want))
        });
        assert!(hit, "{field}: {want} not in {errors}");
    }
}

/// A comparison is a job of many rides, as a check is: it waits in the
/// check lane and its calibration's rides take turns at the workers one by
/// one, so another client's ride does not wait for the whole calibration
/// (before, it held the only worker's turn from start to end).
#[test]
fn a_calibrating_comparison_takes_turns_with_other_clients_rides() {
    let s = Server::start(|c| c.workers = 1);
    let from = |n: u8, path: &str, body: &Value| {
        crate::http::request_from(n, s.addr, "POST", path, Some(body))
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let body = json!({"design": example_json("family-short"),
        "measured": [{"csv": GENERIC, "name": "family-short-generic.csv"}],
        "comparison": {"calibrate": ["friction", "air", "water"]}});
    let cmp = from(2, CMPS, &body);
    assert_eq!(cmp.status, 202, "{}", cmp.text());
    let path = format!("{CMPS}/{}", id_of(&cmp));
    let running = crate::harness::poll_doc(s.addr, &path, crate::harness::EVENTUALLY, |d| {
        d["progress"].as_f64() > Some(0.05)
    });
    assert_eq!(running["status"], "running", "{running}");
    let t0 = Instant::now();
    let ride = json!({"design": example_json("family-short"), "options": {"rider": "child"}});
    let r = from(3, "/api/v1/simulations?wait=600", &ride);
    let ride_s = t0.elapsed().as_secs_f64();
    assert_eq!(r.json()["status"], "done", "{}", r.text());
    let during = s.get(&path).json();
    println!(
        "a ride beside a calibrating comparison on one worker: {ride_s:.3} s; the comparison then: {} at {}",
        during["status"], during["progress"]
    );
    assert_eq!(
        during["status"], "running",
        "the ride waited for it: {during}"
    );
    let done = crate::harness::poll_doc(s.addr, &path, crate::harness::EVENTUALLY, |d| {
        d["status"] != "running" && d["status"] != "queued"
    });
    assert_eq!(done["status"], "done", "{done}");
}

/// The same over HTTP: a run made at 0.06 against the design stated at
/// 0.10, and at 0.085 stated at 0.04, calibrates within 5 %.
#[test]
fn calibration_from_a_friction_stated_far_off() {
    let s = Server::start(|_| {});
    for (i, (truth, stated, offset)) in [(0.06, 0.10, 2.7), (0.085, 0.04, 4.1)]
        .into_iter()
        .enumerate()
    {
        let csv = crate::support::synthetic_recording(
            "family-short",
            truth,
            offset,
            [1.0, 0.0, 0.0],
            600 + i as u64,
        );
        let body = json!({"design": example_json("family-short"),
            "options": {"friction": stated},
            "measured": [{"csv": csv}],
            "comparison": {"calibrate": ["friction"], "recheck": false}});
        let r = s.post(&format!("{CMPS}?wait=600"), &body);
        assert_eq!(r.status, 200, "{}", r.text());
        let cal = &r.json()["result"]["calibration"];
        let f = cal["parameters"][0]["value"].as_f64().unwrap_or(f64::NAN);
        println!(
            "API: true {truth} stated {stated}: friction {f:.5}, {} rides",
            cal["rides"]
        );
        assert!(
            (f / truth - 1.0).abs() < 0.05,
            "friction {f} for {truth}: {cal}"
        );
    }
}

const CHILD: &str = include_str!("../../examples/measured/family-short-child.csv");
const HEAVY: &str = include_str!("../../examples/measured/family-short-heavy.csv");

/// A commissioning test's light and heavy riders over HTTP: each run names
/// its rider (a preset, or a mass), the two are calibrated to one friction
/// (the samples' 0.095 within 5 %), each is judged and tabulated in the
/// report, and a run that gives both a rider and a mass is refused naming
/// the field.
#[test]
fn runs_of_several_riders_over_http() {
    let s = Server::start(|_| {});
    let body = json!({"design": example_json("family-short"),
        "measured": [{"csv": CHILD, "name": "light", "rider": "child"},
                     {"csv": HEAVY, "name": "heavy", "mass_kg": 120}],
        "comparison": {"calibrate": ["friction"], "recheck": false}});
    let r = s.post(&format!("{CMPS}?wait=600"), &body);
    assert_eq!(r.status, 200, "{}", r.text());
    let doc = r.json();
    let result = &doc["result"];
    let f = result["calibration"]["parameters"][0]["value"]
        .as_f64()
        .unwrap();
    println!("API, two riders: friction {f:.5} (true 0.095)");
    assert!((f / 0.095 - 1.0).abs() < 0.05, "{f}");
    assert_eq!(result["runs"][0]["rider"]["name"], "child");
    assert_eq!(result["runs"][0]["rider"]["from"], "measured[0].rider");
    assert_eq!(result["runs"][1]["rider"]["mass_kg"], 120.0);
    assert_eq!(result["runs"][1]["rider"]["from"], "measured[1].mass_kg");
    for run in result["runs"].as_array().unwrap() {
        assert_eq!(run["measured"]["status"], "pass", "{}", run["name"]);
    }
    assert_eq!(result["verdict"]["status"], "pass");
    let worst = &result["verdict"]["worst_run"];
    assert!(
        worst["name"] == "light" || worst["name"] == "heavy",
        "{worst}"
    );
    let html = s.get(&format!("{CMPS}/{}/report", id_of(&r))).text();
    assert!(html.contains("<table class=\"runs\">"), "no runs table");
    assert!(
        html.contains("child, 25 kg (measured[0].rider)"),
        "child row"
    );
    assert!(html.contains("The verdict stands on the worst run"));
    let bad = json!({"design": example_json("family-short"),
        "measured": [{"csv": CHILD, "rider": "child", "mass_kg": 30}]});
    let r = s.post(CMPS, &bad);
    assert_eq!(r.status, 422, "{}", r.text());
    let p = r.json();
    assert_eq!(p["errors"][0]["field"], "measured[0].mass_kg", "{p}");
}
