//! `slidecheck diff OLD NEW` through the real binary: the stretches that
//! changed and nothing else, a stretch moved along the chute found as moved,
//! a CAD export of a design against the design, both checks compared rule by
//! rule, the exit codes and the errors.

use crate::support::{cad_export, example_json, example_path, scratch, slidecheck, text};
use serde_json::{Value, json};

/// Runs `diff` with `args` and reads its JSON.
fn diff_json(args: &[&str]) -> (i32, Value) {
    let mut all = vec!["diff", "--json"];
    all.extend_from_slice(args);
    let out = slidecheck(&all);
    let code = out.status.code().unwrap_or(-1);
    let v = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("diff {args:?} JSON: {e}\n{}", text(&out.stderr)));
    (code, v)
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// Writes `design` to a scratch file.
fn write(name: &str, design: &Value) -> String {
    let p = scratch(name);
    std::fs::write(&p, design.to_string()).expect("written");
    p
}

#[test]
fn the_family_tube_against_its_short_version_is_its_end_removed() {
    // family-short is the family tube's first five elements with the sixth
    // (an 8 m straight) cut to 6 m and the rest gone: the first 49.83 m
    // are the same, then 41.13 m of the old are removed.
    let (code, v) = diff_json(&[&example_path("family-tube"), &example_path("family-short")]);
    assert_eq!(code, 0, "{v}");
    let g = &v["geometry"];
    println!("{}", serde_json::to_string_pretty(g).unwrap());
    let changed = g["changed"].as_array().expect("changed");
    assert_eq!(changed.len(), 1, "{g}");
    let c = &changed[0];
    assert!((f(&c["old_from_m"]) - 49.83).abs() < 0.15, "{c}");
    assert!((f(&c["old_to_m"]) - 90.96).abs() < 0.15, "{c}");
    assert!((f(&c["new_from_m"]) - 49.83).abs() < 0.15, "{c}");
    assert_eq!(c["new_from_m"], c["new_to_m"]);
    assert_eq!(g["moved"], json!([]), "nothing else moved");
    assert!((f(&g["unchanged_m"]) - 49.83).abs() < 0.15);
    assert_eq!(v["check"], Value::Null, "not checked without --check");
}

/// The speed slide with its first bend's radius 12 m -> 18 m: that bend is
/// 27 deg of arc, 5.65 m long, now 8.48 m.
fn speed_slide_wider_bend() -> String {
    let mut d = example_json("speed-slide");
    assert_eq!(d["elements"][1]["bend_radius_m"], json!(12));
    d["elements"][1]["bend_radius_m"] = json!(18);
    write("speed-slide-r18.json", &d)
}

#[test]
fn one_bend_radius_changed_is_that_bend_and_the_rest_moved() {
    let new = speed_slide_wider_bend();
    let (code, v) = diff_json(&[&example_path("speed-slide"), &new, "--check"]);
    let g = &v["geometry"];
    println!("{}", serde_json::to_string_pretty(g).unwrap());
    let changed = g["changed"].as_array().expect("changed");
    assert_eq!(changed.len(), 1, "{g}");
    let c = &changed[0];
    let arc = 27f64.to_radians();
    for (k, want) in [
        ("old_from_m", 16.0),
        ("old_to_m", 16.0 + 12.0 * arc),
        ("new_from_m", 16.0),
        ("new_to_m", 16.0 + 18.0 * arc),
    ] {
        assert!((f(&c[k]) - want).abs() < 0.15, "{k}: {c}");
    }
    assert_eq!(c["what"], json!(["axis"]));
    assert!(f(&c["max_displacement_m"]) > 0.1, "{c}");
    // Everything after it: the same shape, 2.83 m further along.
    let moved = g["moved"].as_array().expect("moved");
    assert_eq!(moved.len(), 1, "{g}");
    assert!((f(&moved[0]["shift_m"]) - 6.0 * arc).abs() < 0.15, "{g}");
    assert!((f(&moved[0]["old_to_m"]) - 51.68).abs() < 0.15, "{g}");
    // Both checked: every rule with its worst and margin in both.
    let chk = &v["check"];
    let rules = chk["rules"].as_array().expect("rules");
    assert_eq!(rules.len(), 9, "{chk}");
    for r in rules {
        for side in ["old", "new"] {
            assert!(r[side]["status"].is_string(), "{r}");
        }
    }
    let g_never = rules
        .iter()
        .find(|r| r["rule"] == "g_never")
        .expect("g_never");
    assert!(f(&g_never["old"]["margin"]) < 0.0 && f(&g_never["new"]["margin"]) < 0.0);
    assert!(
        (f(&g_never["margin_change"])
            - (f(&g_never["new"]["margin"]) - f(&g_never["old"]["margin"])))
        .abs()
            < 1e-6
    );
    // The never-exceed zone past the 2.5 m bend is the same zone, carried
    // 2.8 m down the chute by the alignment.
    let zones = chk["zones"].as_array().expect("zones");
    let lim = zones
        .iter()
        .find(|z| {
            z["kind"] == "g_limit" && f(&z["old_from_m"]) > 27.0 && f(&z["old_from_m"]) < 29.0
        })
        .expect("the g_limit zone at the 2.5 m bend");
    assert_ne!(lim["change"], "disappeared", "{lim}");
    assert!(
        (f(&lim["old_on_new_from_m"]) - f(&lim["old_from_m"]) - 6.0 * arc).abs() < 0.2,
        "{lim}"
    );
    assert_eq!(chk["new_verdict"]["outcome"], "fail");
    assert_eq!(code, 1, "--check exits with the new design's verdict");
    assert_eq!(
        v["g_envelope"]["new_from_m"].as_array().map(Vec::len),
        v["g_envelope"]["new_g_filtered"].as_array().map(Vec::len)
    );
}

#[test]
fn a_bend_moved_down_the_chute_is_found_moved_not_removed_and_added() {
    let design = |before: f64, after: f64| {
        json!({
            "name": "moved bend",
            "tube_radius_m": 0.5,
            "start": {"position_m": [0, 0, 20], "heading_deg": 0, "slope_deg": -10},
            "elements": [
                {"type": "straight", "length_m": before},
                {"type": "bend", "bend_radius_m": 6, "angle_deg": 90, "turn_deg": 90},
                {"type": "straight", "length_m": after}
            ]
        })
    };
    let old = write("moved-old.json", &design(10.0, 10.0));
    let new = write("moved-new.json", &design(12.0, 8.0));
    let (code, v) = diff_json(&[&old, &new]);
    assert_eq!(code, 0);
    let g = &v["geometry"];
    println!("{}", serde_json::to_string_pretty(g).unwrap());
    let bend = (10.0, 10.0 + 6.0 * 90f64.to_radians());
    // No changed stretch overlaps the bend in either design.
    for c in g["changed"].as_array().expect("changed") {
        assert!(
            f(&c["old_to_m"]) <= bend.0 + 0.15 || f(&c["old_from_m"]) >= bend.1 - 0.15,
            "the bend is reported changed: {c}"
        );
        assert!(f(&c["new_to_m"]) - f(&c["new_from_m"]) < 2.2, "{c}");
    }
    // The bend lies in a stretch found moved 2 m along the chute.
    let moved = g["moved"].as_array().expect("moved");
    assert!(
        moved.iter().any(|m| f(&m["old_from_m"]) <= bend.0 + 0.15
            && f(&m["old_to_m"]) >= bend.1 - 0.15
            && (f(&m["shift_m"]) - 2.0).abs() < 0.15),
        "{g}"
    );
    // 2 m added, 2 m taken off: together 4 m, no more.
    let added: f64 = g["changed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| f(&c["new_to_m"]) - f(&c["new_from_m"]) + f(&c["old_to_m"]) - f(&c["old_from_m"]))
        .sum();
    assert!((added - 4.0).abs() < 0.3, "{g}");
}

#[test]
fn a_cad_export_of_a_design_has_the_designs_shape() {
    // The family tube's axis as a CAD program exports it (2,000 points,
    // millimetres rounded), read by the CSV reader and its smoothing fit,
    // against the element design.
    let (csv, _) = cad_export("family-tube", 2000, 3);
    let p = scratch("family-tube-export.csv");
    std::fs::write(&p, csv).expect("written");
    let (code, v) = diff_json(&[&example_path("family-tube"), &p]);
    assert_eq!(code, 0, "{v}");
    let g = &v["geometry"];
    println!("{}", serde_json::to_string_pretty(g).unwrap());
    assert!(
        (f(&g["old_length_m"]) - f(&g["new_length_m"])).abs() < 0.05,
        "{g}"
    );
    // The fit rounds each joint's step of curvature over a few decimetres,
    // the axis within a millimetre of the design's: the same shape.
    assert_eq!(g["changed"], json!([]), "{g}");
    assert_eq!(g["moved"], json!([]), "{g}");
    assert_eq!(g["same_shape"], true, "{g}");
    // The same export with one bend's radius 8 m -> 9 m in the design: that
    // bend is found, in the export's chute length, to within the fit's
    // rounding at its joints (the curvature eases in over about 0.5 m).
    let mut d = example_json("family-tube");
    d["elements"][4]["bend_radius_m"] = json!(9);
    let (_, v) = diff_json(&[&p, &write("family-tube-r9.json", &d)]);
    let g = &v["geometry"];
    let changed = g["changed"].as_array().expect("changed");
    assert_eq!(changed.len(), 1, "{g}");
    let start: f64 = 8.0 + 15.0 * 10.3f64.to_radians() + 8.0 * 90f64.to_radians() + 8.0;
    assert!((f(&changed[0]["old_from_m"]) - start).abs() < 0.8, "{g}");
    assert!(
        (f(&changed[0]["new_to_m"]) - (start + 9.0 * 90f64.to_radians())).abs() < 0.8,
        "{g}"
    );
    let moved = g["moved"].as_array().expect("moved");
    assert_eq!(moved.len(), 1, "{g}");
    assert!(
        (f(&moved[0]["shift_m"]) - 90f64.to_radians()).abs() < 0.15,
        "{g}"
    );
}

#[test]
fn a_design_against_itself_is_the_same_and_bad_input_names_the_file() {
    let same = slidecheck(&[
        "diff",
        &example_path("speed-slide"),
        &example_path("speed-slide"),
    ]);
    assert_eq!(same.status.code(), Some(0));
    assert!(
        text(&same.stdout).contains("the same axis and cross-sections"),
        "{}",
        text(&same.stdout)
    );
    let bad = write(
        "diff-bad.json",
        &json!({"elements": [{"type": "bend", "bend_radius_m": 0.1, "angle_deg": 90, "turn_deg": 0}]}),
    );
    let out = slidecheck(&["diff", &bad, &example_path("speed-slide")]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains(&format!("invalid design {bad}")) && err.contains("elements[0].bend_radius_m"),
        "{err}"
    );
    let out = slidecheck(&[
        "diff",
        &example_path("speed-slide"),
        &bad,
        "--friction",
        "7",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(err.contains(&format!("invalid design {bad}")), "{err}");
    assert!(err.contains("--friction"), "{err}");
    // A report to file.
    let report = scratch("diff-report.html");
    let out = slidecheck(&[
        "diff",
        &example_path("speed-slide"),
        &speed_slide_wider_bend(),
        "--check",
        "--report",
        &report,
    ]);
    assert_eq!(out.status.code(), Some(1));
    let html = std::fs::read_to_string(&report).expect("the report");
    for want in [
        "Where the chute changed",
        "Rule by rule",
        "Danger zones",
        "data-chart=\"diff-g\"",
        "<nav class=\"contents\">",
    ] {
        assert!(html.contains(want), "no {want}");
    }
}
