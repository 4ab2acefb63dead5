//! The acceptance check through HTTP: the same life cycle as simulations,
//! the verdict with its governing cases, the report, and the command line's
//! answer field for field.

use crate::harness::{Server, id_of, poll_doc, poll_job, slow_check, strings};
use crate::support::{example_json, example_path, slidecheck};
use serde_json::{Value, json};

const CHECKS: &str = "/api/v1/checks";

/// `slidecheck check FILE --json` on the example.
fn cli_check(file: &str) -> Value {
    let out = slidecheck(&["check", file, "--json"]);
    serde_json::from_slice(&out.stdout).unwrap_or(Value::Null)
}

#[test]
fn a_passing_design_passes_and_its_report_is_a_self_contained_page() {
    let s = Server::start(|_| {});
    let r = s.post(CHECKS, &json!({"design": example_json("family-short")}));
    assert_eq!(r.status, 202, "{}", r.text());
    let id = id_of(&r);
    assert_eq!(r.json()["kind"], "check");
    assert_eq!(
        r.header("location"),
        Some(format!("{CHECKS}/{id}").as_str())
    );
    let doc = poll_job(
        s.addr,
        &format!("{CHECKS}/{id}"),
        crate::harness::EVENTUALLY,
        |st| st == "done",
    );
    assert_eq!(doc["status"], "done", "{doc}");
    assert_eq!(doc["progress"], 1.0);
    let result = &doc["result"];
    assert_eq!(result["verdict"]["pass"], true, "{}", result["verdict"]);
    assert_eq!(result["verdict"]["cases_run"], 27);
    assert_eq!(result["verdict"]["rule_set"], "en1069-1");
    assert!(
        result["verdict"]["reasons"]
            .as_array()
            .is_some_and(Vec::is_empty)
    );
    assert!(result["audit"].as_array().is_some_and(|a| !a.is_empty()));
    assert!(
        result["dispatch"]["interval_s"]
            .as_f64()
            .is_some_and(|t| t > 0.0),
        "{}",
        result["dispatch"]
    );
    assert_eq!(result["cases"].as_array().map_or(0, Vec::len), 27);
    // The same answer as the command line, field for field, but for when
    // each ran and what was submitted: a file there (its bytes' SHA-256),
    // the design member here (its canonical JSON's, the design's `sha256`).
    let mut cli = cli_check(&example_path("family-short"));
    assert_eq!(
        result["design_sha256"]["submitted"],
        result["design"]["sha256"]
    );
    assert_eq!(
        result["design_sha256"]["resolved"],
        cli["design_sha256"]["resolved"]
    );
    let mut ours = result.clone();
    for r in [&mut ours, &mut cli] {
        r["checked_at"] = serde_json::Value::Null;
        r["design_sha256"]["submitted"] = serde_json::Value::Null;
    }
    assert_eq!(ours, cli);

    let link = doc["links"]["report"].as_str().unwrap_or_default();
    assert_eq!(link, format!("{CHECKS}/{id}/report"));
    let report = s.get(link);
    assert_eq!(report.status, 200);
    assert!(
        report
            .header("content-type")
            .is_some_and(|c| c.starts_with("text/html")),
        "{:?}",
        report.header("content-type")
    );
    let html = report.text();
    assert!(html.starts_with("<!DOCTYPE html>"), "{}", &html[..80]);
    assert!(html.contains("PASS") && html.contains("Family Tube Short"));
    assert!(html.contains("<svg"), "pictures inline");
    for external in ["<script", "src=\"http", "href=\"http", "<link"] {
        assert!(!html.contains(external), "self-contained: {external}");
    }
    assert_eq!(
        s.get(&format!("{CHECKS}/{id}/design")).json(),
        example_json("family-short")
    );
}

#[test]
fn a_failing_design_fails_naming_the_governing_case_and_where() {
    let s = Server::start(|_| {});
    let r = s.post(
        &format!("{CHECKS}?wait=600"),
        &json!({"design": example_json("speed-slide")}),
    );
    assert_eq!(r.status, 200, "{}", r.text());
    let result = &r.json()["result"];
    let verdict = &result["verdict"];
    assert_eq!(verdict["pass"], false);
    let reasons = verdict["reasons"].as_array().cloned().unwrap_or_default();
    assert!(!reasons.is_empty());
    assert!(
        reasons
            .iter()
            .filter_map(Value::as_str)
            .any(|l| l.contains("governing case") && l.contains(" m: ")),
        "{reasons:?}"
    );
    let zones = result["danger_zones"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    let g = zones
        .iter()
        .find(|z| z["kind"] == "g_limit" && z["severity"] == "fail")
        .unwrap_or_else(|| panic!("no failing g_limit zone: {zones:?}"));
    // The 2.5 m bend of the speed slide starts about 27 m down the chute.
    let from = g["from_m"].as_f64().unwrap_or(-1.0);
    let to = g["to_m"].as_f64().unwrap_or(-1.0);
    assert!((20.0..40.0).contains(&from) && to > from, "{g}");
    assert!(g["peak_g"].as_f64().is_some_and(|x| x > 4.0), "{g}");
    let case = g["case"].as_u64().unwrap_or(u64::MAX) as usize;
    let governing = &result["cases"][case];
    assert_eq!(governing["rider"], g["rider"]);
    assert_eq!(governing["friction"], g["friction"]);
    assert_eq!(governing["pass"], false);
    let report = s.get(&format!("{CHECKS}/{}/report", id_of(&r))).text();
    assert!(report.contains("FAIL"));
}

/// A design's `metadata.calibration` written by slidecheck is read: a
/// malformed friction entry is a 422 naming the field; the same block by
/// another writer is the designer's own, not read, and the check runs on
/// the model's grid, saying so.
#[test]
fn a_malformed_slidecheck_calibration_is_422_naming_the_field() {
    let s = Server::start(|_| {});
    let mut d = example_json("family-short");
    d["metadata"] = json!({"calibration": {
        "written_by": "slidecheck compare --calibrate --write-design",
        "date": "2026-12-24T10:00:00Z",
        "parameters": [{"name": "friction", "prior": 0.08, "value": "0.06", "identifiable": true}]}});
    let r = s.post(CHECKS, &json!({"design": d}));
    assert_eq!(r.status, 422, "{}", r.text());
    assert_eq!(r.header("content-type"), Some("application/problem+json"));
    let p = r.json();
    assert_eq!(p["type"], "urn:slidecheck:problem:invalid-input");
    let e = &p["errors"][0];
    assert_eq!(
        e["field"], "design.metadata.calibration.parameters[0].value",
        "{p}"
    );
    assert!(
        e["message"]
            .as_str()
            .is_some_and(|m| m.contains("must be a number, got a string")),
        "{p}"
    );
    // Another writer's block: accepted, not read.
    d["metadata"]["calibration"]["written_by"] = json!("our CAD export");
    let r = s.post(
        CHECKS,
        &json!({"design": d, "options": {"riders": ["adult"], "start_speed_mps": [1]}}),
    );
    assert_eq!(r.status, 202, "{}", r.text());
    let doc = poll_job(
        s.addr,
        &format!("{CHECKS}/{}", id_of(&r)),
        crate::harness::EVENTUALLY,
        |st| st == "done",
    );
    let pf = &doc["result"]["population_friction"];
    assert_eq!(pf["from"], "model default", "{pf}");
    assert_eq!(pf["values"], json!([0.04, 0.06, 0.09]), "{pf}");
    assert!(
        pf["note"]
            .as_str()
            .is_some_and(|n| n.contains("was not read")),
        "{pf}"
    );
}

#[test]
fn bad_check_input_is_422_with_field_paths_and_kinds_do_not_mix() {
    let s = Server::start(|c| c.max_check_rides = 500);
    let mut d = example_json("family-short");
    d["elements"][1]["bend_radius_m"] = json!(0.1);
    let r = s.post(
        CHECKS,
        &json!({"design": d, "options": {"friction": [0.05, -1], "riders": ["giant"],
                "rule_set": "nope", "colour": 1}}),
    );
    assert_eq!(r.status, 422, "{}", r.text());
    assert_eq!(r.header("content-type"), Some("application/problem+json"));
    let p = r.json();
    assert_eq!(p["type"], "urn:slidecheck:problem:invalid-input");
    let fields = strings(&p["errors"], "field");
    for want in [
        "design.elements[1].bend_radius_m",
        "options.friction[1]",
        "options.riders[0]",
        "options.rule_set",
        "options.colour",
    ] {
        assert!(fields.iter().any(|f| f == want), "{want} in {fields:?}");
    }
    // The service's own cap on rides names itself.
    let big = s.post(
        CHECKS,
        &json!({"design": example_json("family-short"), "options": {"sample": {"count": 501}}}),
    );
    assert_eq!(big.status, 422);
    assert!(big.text().contains("max_check_rides"), "{}", big.text());
    // Hint rides: a cap given beyond the service's is refused naming it;
    // the default cap is lowered to the service's.
    let family = example_json("family-short");
    for (hints, field) in [
        (json!({"max_rides": 501}), "options.hints.max_rides"),
        (json!({"max_rides": 0}), "options.hints.max_rides"),
        (json!({"max_rides": 2.5}), "options.hints.max_rides"),
        (json!({"rides": 5}), "options.hints.rides"),
        (json!("yes"), "options.hints"),
    ] {
        let r = s.post(
            CHECKS,
            &json!({"design": family, "options": {"hints": hints}}),
        );
        assert_eq!(r.status, 422, "{hints}: {}", r.text());
        let fields = strings(&r.json()["errors"], "field");
        assert!(fields.iter().any(|f| f == field), "{hints}: {fields:?}");
    }
    let ok = s.post(
        &format!("{CHECKS}?wait=600"),
        &json!({"design": example_json("speed-slide"), "options": {"hints": true}}),
    );
    assert_eq!(ok.status, 200, "{}", ok.text());
    let h = &ok.json()["result"]["hints"];
    assert_eq!(h["max_rides"], json!(500), "{h}");
    assert!(
        h["rides"].as_u64().is_some_and(|n| n > 0 && n <= 500),
        "{h}"
    );
    assert_eq!(
        s.send(
            "POST",
            CHECKS,
            &[("Content-Type", "application/json")],
            Some(b"{")
        )
        .status,
        400
    );

    // A simulation is not a check, and the other way round.
    let sim = s.post(
        "/api/v1/simulations",
        &json!({"design": example_json("family-short"), "options": {"rider": "child"}}),
    );
    assert_eq!(sim.status, 202);
    let sim_id = id_of(&sim);
    assert_eq!(s.get(&format!("{CHECKS}/{sim_id}")).status, 404);
    assert_eq!(
        s.send("DELETE", &format!("{CHECKS}/{sim_id}"), &[], None)
            .status,
        404
    );
    assert_eq!(s.get(&format!("{CHECKS}/{sim_id}/report")).status, 404);
    assert_eq!(s.get(&format!("{CHECKS}/nope/report")).status, 404);
}

#[test]
fn checks_wait_dedup_cancel_and_list_like_simulations() {
    // One check at a time: the second waits in the queue.
    let s = Server::start(|c| {
        c.workers = 1;
        c.check_jobs = 1;
    });
    let body = json!({"design": example_json("family-short"), "options": {"riders": ["child"]}});
    let first = s.post(&format!("{CHECKS}?wait=600"), &body);
    assert_eq!(first.status, 200, "{}", first.text());
    assert_eq!(first.json()["reused"], false);
    assert_eq!(first.json()["result"]["verdict"]["cases_run"], 9);
    let again = s.post(CHECKS, &body);
    assert_eq!(again.status, 202);
    assert_eq!(again.json()["reused"], true);
    assert_eq!(id_of(&again), id_of(&first));
    // A finished check cannot be cancelled.
    let done = s.send("DELETE", &format!("{CHECKS}/{}", id_of(&first)), &[], None);
    assert_eq!(done.status, 409);

    let running = id_of(&s.post(CHECKS, &slow_check(1)));
    let queued = id_of(&s.post(CHECKS, &slow_check(2)));
    let st = poll_job(
        s.addr,
        &format!("{CHECKS}/{running}"),
        crate::harness::EVENTUALLY,
        |st| st != "queued",
    );
    assert_eq!(st["status"], "running", "{st}");
    // Progress is the fraction of rides done.
    let progress = |st: &Value| st["progress"].as_f64().unwrap_or(-1.0);
    let st = poll_doc(
        s.addr,
        &format!("{CHECKS}/{running}"),
        crate::harness::EVENTUALLY,
        |st| progress(st) > 0.0,
    );
    let p = progress(&st);
    assert!(p > 0.0 && p < 1.0, "{st}");
    // Cancelled, a job keeps the progress it had reached: the queued one
    // none, the running one at least what was read before.
    let mut reached = Vec::new();
    for id in [&queued, &running] {
        let c = s.send("DELETE", &format!("{CHECKS}/{id}"), &[], None);
        assert_eq!(c.status, 200, "{}", c.text());
        assert_eq!(c.json()["status"], "cancelled");
        reached.push(progress(&c.json()));
    }
    assert_eq!(reached[0], 0.0, "the queued check had not started");
    assert!(reached[1] >= p && reached[1] < 1.0, "{reached:?} after {p}");
    let later = s.get(&format!("{CHECKS}/{running}")).json();
    assert_eq!(progress(&later), reached[1], "{later}");
    assert_eq!(s.get(&format!("{CHECKS}/{running}/report")).status, 409);
    // The worker is free again at once: a cancelled check stops within a ride.
    let quick = s.post(
        &format!("{CHECKS}?wait=600"),
        &json!({"design": example_json("family-short"), "options": {"riders": ["heavy"]}}),
    );
    assert_eq!(quick.json()["status"], "done", "{}", quick.text());

    let list = s.get(&format!("{CHECKS}?limit=10")).json();
    let ids = strings(&list["jobs"], "id");
    let quick_id = id_of(&quick);
    let first_id = id_of(&first);
    assert_eq!(
        ids,
        [
            quick_id.as_str(),
            queued.as_str(),
            running.as_str(),
            first_id.as_str()
        ],
        "newest first, checks only"
    );
    let sims = s.get("/api/v1/simulations").json();
    assert_eq!(sims["jobs"].as_array().map_or(usize::MAX, Vec::len), 0);
    let cancelled = s.get(&format!("{CHECKS}?status=cancelled")).json();
    assert_eq!(cancelled["jobs"].as_array().map_or(0, Vec::len), 2);
}

#[test]
fn the_check_wall_time_cap_fails_a_check_and_names_the_cap() {
    let s = Server::start(|c| c.check_wall_time_s = 0.05);
    let r = s.post(&format!("{CHECKS}?wait=600"), &slow_check(9));
    assert_eq!(r.status, 200, "{}", r.text());
    let doc = r.json();
    assert_eq!(doc["status"], "failed", "{doc}");
    assert_eq!(
        doc["error"]["type"],
        "urn:slidecheck:problem:wall-time-exceeded"
    );
    assert!(
        doc["error"]["detail"]
            .as_str()
            .is_some_and(|d| d.contains("check_wall_time_s")),
        "{doc}"
    );
}
