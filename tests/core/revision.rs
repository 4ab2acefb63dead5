//! The model revision is raised whenever results change: the digest of a
//! fixed set of result documents, made as the service makes what it stores
//! (`JobKind::run` on the request's text), is recorded here beside the
//! revision it belongs to. A change that moves any byte of any of them
//! (physics, riders, rule sets, filtering, a field added, the report's
//! markup) fails this test until `MODEL_REVISION` in `src/revision.rs` is
//! raised and the new digest recorded; raising the revision alone fails it
//! too, until its digest is recorded.
//!
//! The digest is of this machine's floating point: the release build on
//! x86-64 Linux that CI runs. Another platform's libm may round a last digit
//! differently; there the test says so by failing, and the per-document
//! digests it prints show which results moved.

use crate::support::example_text;
use slidecheck::revision::MODEL_REVISION;
use slidecheck::rides::Rides;
use slidecheck::service::jobs::Limits;
use slidecheck::service::jobs::kind::JobKind;
use slidecheck::sim::NoObserver;

/// The revision and the digest of its results, as the last raise recorded it.
const RECORDED: (u32, &str) = (
    16,
    "0551a9ef16a3755b2d363c7f94af4a2584933ad66cb9fe31f7eedbd72d62c53d",
);

const MEASURED: &str = include_str!("../../examples/measured/family-short-phyphox.csv");

/// A closed chute wide enough for the raft (3 m), so that every vehicle
/// rides it: 20 m at 8°, a bend of 8 m keeping the slope, 10 m.
const WIDE: &str = r#"{"name": "wide", "tube_radius_m": 1.5,
    "start": {"position_m": [0, 0, 10], "heading_deg": 0, "slope_deg": -8},
    "elements": [{"type": "straight", "length_m": 20},
                 {"type": "bend", "bend_radius_m": 8, "angle_deg": 90, "turn_deg": -8.13},
                 {"type": "straight", "length_m": 10}]}"#;

/// The requests: every example in both models with the default rider, every
/// rider preset down the family tube, each vehicle in both models down a
/// chute it fits, two checks and a comparison.
fn requests() -> Vec<(String, JobKind, String)> {
    let mut out = Vec::new();
    for rider in ["tube", "double-tube", "raft"] {
        for model in ["seed", "full"] {
            out.push((
                format!("simulation wide {rider} {model}"),
                JobKind::SIMULATION,
                format!(
                    r#"{{"design": {WIDE}, "options": {{"rider": "{rider}", "model": "{model}"}}}}"#
                ),
            ));
        }
    }
    for name in [
        "family-short",
        "family-tube",
        "half-pipe",
        "helix-points",
        "speed-slide",
    ] {
        for model in ["seed", "full"] {
            out.push((
                format!("simulation {name} {model}"),
                JobKind::SIMULATION,
                format!(
                    r#"{{"design": {}, "options": {{"model": "{model}"}}}}"#,
                    example_text(name)
                ),
            ));
        }
    }
    for rider in slidecheck::rider::PRESETS {
        out.push((
            format!("simulation family-tube {rider}"),
            JobKind::SIMULATION,
            format!(
                r#"{{"design": {}, "options": {{"rider": "{rider}"}}}}"#,
                example_text("family-tube")
            ),
        ));
    }
    let short = example_text("family-short");
    out.push((
        "check family-short".into(),
        JobKind::CHECK,
        format!(r#"{{"design": {short}}}"#),
    ));
    // A check with flights and failing zones: its envelope's airborne
    // column and its zones' texts are in the digest too.
    out.push((
        "check speed-slide".into(),
        JobKind::CHECK,
        format!(r#"{{"design": {}}}"#, example_text("speed-slide")),
    ));
    out.push((
        "comparison family-short phyphox".into(),
        JobKind::COMPARISON,
        format!(
            r#"{{"design": {short}, "measured": [{{"csv": {}, "name": "phyphox"}}]}}"#,
            serde_json::Value::String(MEASURED.into())
        ),
    ));
    out
}

/// Every document a run stores, with the check's time (the one field that
/// is not the computation's) taken out; a failed run by its error.
fn documents(kind: JobKind, input: &str) -> Vec<String> {
    let limits = Limits {
        job_wall_time_s: 600.0,
        check_wall_time_s: 600.0,
        max_sim_time_s: 600.0,
        max_check_rides: 10_000,
    };
    match kind.run(input, &limits, Rides::Pool(None), &mut NoObserver) {
        Ok(f) => {
            let result: serde_json::Value =
                serde_json::from_str(&f.result_json).unwrap_or_else(|e| panic!("{e}"));
            let at = result["checked_at"].as_str().map(String::from);
            // As written in the text, and in the report's CSS page header
            // (`-` and `:` escaped there).
            let untimed = |text: &str| match &at {
                Some(at) => {
                    let css = at.replace('-', "\\2d ").replace(':', "\\3a ");
                    text.replace(at, "CHECKED_AT").replace(&css, "CHECKED_AT")
                }
                None => text.to_string(),
            };
            let mut docs = vec![untimed(&f.result_json)];
            docs.extend(f.series_json);
            docs.extend(f.report_html.as_deref().map(untimed));
            docs
        }
        Err(e) => vec![format!("failed: {e:?}")],
    }
}

#[test]
fn the_results_of_this_model_revision_are_the_ones_recorded_for_it() {
    let mut lines = Vec::new();
    let mut report = Vec::new();
    for (name, kind, input) in requests() {
        let docs = documents(kind, &input);
        for (i, d) in docs.iter().enumerate() {
            let h = slidecheck::hash::sha256_hex(d.as_bytes());
            report.push(format!("{h}  {name} #{i}"));
            lines.push(format!("{name} #{i} {h}"));
        }
    }
    let digest = slidecheck::hash::sha256_hex(lines.join("\n").as_bytes());
    let listing = report.join("\n");
    assert_eq!(
        MODEL_REVISION, RECORDED.0,
        "MODEL_REVISION is {MODEL_REVISION}, this test records revision {}: record the new \
         revision's digest, RECORDED = ({MODEL_REVISION}, \"{digest}\")\n{listing}",
        RECORDED.0
    );
    assert_eq!(
        digest,
        RECORDED.1,
        "the results of model revision {MODEL_REVISION} changed: raise MODEL_REVISION in \
         src/revision.rs and record RECORDED = ({}, \"{digest}\") here\n{listing}",
        MODEL_REVISION + 1
    );
}
