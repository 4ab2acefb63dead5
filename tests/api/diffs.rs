//! Two revisions of a design compared through HTTP (`POST /api/v1/diffs`):
//! the same answer as `slidecheck diff`, the report, and errors naming the
//! old design's fields under `old_design`.

use crate::harness::{Server, id_of};
use crate::support::{example_json, example_path, scratch, slidecheck};
use serde_json::{Value, json};

#[test]
fn a_diff_over_http_is_the_command_lines_and_names_the_old_designs_errors() {
    let s = Server::start(|_| {});
    let mut new = example_json("speed-slide");
    new["elements"][1]["bend_radius_m"] = json!(18);
    let body = json!({"design": new, "old_design": example_json("speed-slide"), "check": true});
    let r = s.post("/api/v1/diffs?wait=600", &body);
    assert_eq!(r.status, 200, "{}", r.text());
    let doc = r.json();
    assert_eq!(doc["kind"], "diff");
    assert_eq!(doc["status"], "done", "{doc}");
    let result = &doc["result"];
    let changed = result["geometry"]["changed"].as_array().expect("changed");
    assert_eq!(changed.len(), 1, "{result}");
    // The command line's answer, field for field (the hashes aside: the
    // command line hashes the files' bytes, HTTP the designs' JSON).
    let p = scratch("speed-slide-r18-api.json");
    std::fs::write(&p, new.to_string()).expect("written");
    let out = slidecheck(&[
        "diff",
        &example_path("speed-slide"),
        &p,
        "--check",
        "--json",
    ]);
    let cli: Value = serde_json::from_slice(&out.stdout).expect("the CLI's JSON");
    for key in ["geometry", "check", "g_envelope", "model_revision"] {
        assert_eq!(result[key], cli[key], "{key} differs");
    }
    // The report and the design as posted (the new one).
    let id = id_of(&r);
    let rep = s.get(&format!("/api/v1/diffs/{id}/report"));
    assert_eq!(rep.status, 200);
    assert!(rep.text().contains("Where the chute changed"));
    let design = s.get(&format!("/api/v1/diffs/{id}/design"));
    assert_eq!(design.json()["elements"][1]["bend_radius_m"], json!(18));
    // The same request again is the same job.
    let again = s.post("/api/v1/diffs?wait=600", &body);
    assert_eq!(again.json()["reused"], true);
    assert_eq!(id_of(&again), id);
    // Errors: the old design's under old_design, a missing one named.
    let bad = s.post(
        "/api/v1/diffs",
        &json!({"design": example_json("speed-slide"),
                "old_design": {"elements": [{"type": "straight", "length_m": -1}]},
                "check": "yes"}),
    );
    assert_eq!(bad.status, 422, "{}", bad.text());
    let fields: Vec<String> = bad.json()["errors"]
        .as_array()
        .expect("errors")
        .iter()
        .map(|e| e["field"].as_str().unwrap_or("").to_string())
        .collect();
    assert!(fields.contains(&"check".to_string()), "{fields:?}");
    assert!(
        fields
            .iter()
            .any(|f| f.starts_with("old_design.elements[0]")),
        "{fields:?}"
    );
    let missing = s.post(
        "/api/v1/diffs",
        &json!({"design": example_json("speed-slide")}),
    );
    assert_eq!(missing.status, 422);
    assert!(missing.text().contains("old_design"), "{}", missing.text());
}
