//! `slidecheck check` through the real binary: exit codes, messages naming the
//! field, the JSON, the report, and the same answer whatever the thread count.

use crate::support::{
    assert_refused, example_json, example_path, scratch, slidecheck, slidecheck_with, text,
};

#[test]
fn exit_0_when_it_passes_and_1_when_it_fails() {
    let pass = slidecheck(&["check", &example_path("family-short")]);
    assert_eq!(pass.status.code(), Some(0), "{}", text(&pass.stderr));
    assert!(text(&pass.stdout).contains("PASS"));
    let fail = slidecheck(&["check", &example_path("speed-slide")]);
    assert_eq!(fail.status.code(), Some(1), "{}", text(&fail.stderr));
    assert!(text(&fail.stdout).contains("fail: g_limit at"));
}

#[test]
fn an_informative_set_exits_0_within_and_3_outside_its_envelopes() {
    let within = slidecheck(&[
        "check",
        &example_path("family-short"),
        "--rule-set",
        "astm-f2291",
    ]);
    assert_eq!(within.status.code(), Some(0), "{}", text(&within.stderr));
    assert!(text(&within.stdout).contains("INFORMATIVE: within ASTM F2291's envelopes"));
    let outside = slidecheck(&[
        "check",
        &example_path("speed-slide"),
        "--rule-set",
        "astm-f2291",
    ]);
    assert_eq!(outside.status.code(), Some(3), "{}", text(&outside.stderr));
    assert!(text(&outside.stdout).contains("INFORMATIVE: outside ASTM F2291's envelopes"));
    assert!(!text(&outside.stdout).contains("FAIL"));
}

#[test]
fn exit_2_on_invalid_input_naming_the_field() {
    let mut d = example_json("family-short");
    d["elements"][1]["bend_radius_m"] = serde_json::json!(0.4);
    let bad = scratch("bad-design.json");
    std::fs::write(&bad, d.to_string()).unwrap();
    let o = slidecheck(&["check", &bad]);
    assert_refused(&o, "elements[1].bend_radius_m");
    assert!(o.stdout.is_empty());

    let good = example_path("family-short");
    let g = good.as_str();
    for (args, want) in [
        (
            vec!["check", g, "--friction", "0.05,-1"],
            "--friction (options.friction[1])",
        ),
        (
            vec!["check", g, "--rule-set", "en9999"],
            "--rule-set (options.rule_set)",
        ),
        (
            vec!["check", g, "--limit", "g_never.limit_g=2"],
            "--limit (options.limits.g_never.limit_g)",
        ),
        (
            vec!["check", g, "--start-s", "500"],
            "--start-s (options.start_s_m)",
        ),
        (
            vec!["check", g, "--friction", "a,b"],
            "--friction a: `a` is not a number",
        ),
        (
            vec!["check", "no-such-design.json"],
            "cannot read no-such-design.json",
        ),
    ] {
        assert_refused(&slidecheck(&args), want);
    }
}

#[test]
fn the_json_and_the_report_tell_the_same_check() {
    let report = scratch("family-short-report.html");
    let d = example_path("family-short");
    let o = slidecheck(&["check", &d, "--json", "--report", &report]);
    assert_eq!(o.status.code(), Some(0));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let design = example_json("family-short");
    let sha = slidecheck::ride::request::content_hash(&design);
    assert_eq!(r["design"]["sha256"], sha.as_str());
    assert_eq!(r["verdict"]["pass"], true);
    assert_eq!(r["rule_set"]["id"], "en1069-1");
    assert_eq!(r["cases"].as_array().unwrap().len(), 27);
    let html = std::fs::read_to_string(&report).unwrap();
    for want in [
        sha.as_str(),
        "Family Tube Short",
        "EN 1069-1",
        "2.6 g safe",
        "4 g never",
        "<svg",
        "Dispatch interval",
        "Design audit",
        env!("CARGO_PKG_VERSION"),
    ] {
        assert!(html.contains(want), "report lacks {want}");
    }
    assert!(!html.contains("<script") && !html.contains("http-equiv"));
}

/// A population of one ride: the adult at friction 0.08, pushing off at 1 m/s.
const ONE_ADULT: [&str; 6] = [
    "--riders",
    "adult",
    "--friction",
    "0.08",
    "--start-speeds",
    "1",
];

#[test]
fn a_design_name_cannot_inject_markup_into_the_report() {
    let mut d = example_json("family-short");
    d["name"] = serde_json::json!("<script>alert(1)</script>");
    let p = scratch("evil.json");
    std::fs::write(&p, d.to_string()).unwrap();
    let report = scratch("evil.html");
    let o = slidecheck(
        &[
            &["check", p.as_str()][..],
            &ONE_ADULT,
            &["--report", &report],
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(!html.contains("<script>") && html.contains("&lt;script&gt;"));
}

#[test]
fn the_same_check_gives_the_same_json_whatever_the_thread_count() {
    let d = example_path("speed-slide");
    let args = ["check", &d, "--json", "--sample", "12", "--seed", "9"];
    // The time of the check pinned, as the golden set pins it.
    let at = ("SOURCE_DATE_EPOCH", "1765000000");
    let one = slidecheck_with(&args, &[("RAYON_NUM_THREADS", "1"), at], None);
    let three = slidecheck_with(&args, &[("RAYON_NUM_THREADS", "3"), at], None);
    assert_eq!(one.status.code(), Some(1));
    assert!(!one.stdout.is_empty());
    assert_eq!(one.stdout, three.stdout);
}

/// The same geometry as a CAD centreline CSV and as JSON
/// points has one resolved hash; each file's submitted hash is the SHA-256
/// of its bytes; `SOURCE_DATE_EPOCH` pins the time the report prints.
#[test]
fn csv_and_json_of_one_geometry_have_one_resolved_hash() {
    let design = example_json("helix-points");
    let pts = design["points"].as_array().unwrap();
    let mut csv = String::from("x,y,z\n# exported from CAD\n");
    for p in pts {
        let c: Vec<String> = p
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.to_string())
            .collect();
        csv.push_str(&c.join(","));
        csv.push('\n');
    }
    let csv_path = scratch("helix-centreline.csv");
    std::fs::write(&csv_path, &csv).unwrap();
    // The JSON as a pipeline would post it: points and the defaults spelled out.
    let json_doc = serde_json::json!({"name": "Helix", "metadata": {"cad_file": "helix.dwg", "revision": "C"},
        "tube_radius_m": 0.5, "open_angle_deg": 180, "points": pts});
    let json_path = scratch("helix-centreline.json");
    std::fs::write(&json_path, json_doc.to_string()).unwrap();
    let run = |path: &str, report: &str| {
        let args = [
            &["check", path, "--json"][..],
            &ONE_ADULT,
            &["--report", report],
        ]
        .concat();
        let o = slidecheck_with(&args, &[("SOURCE_DATE_EPOCH", "1765000000")], None);
        assert!(
            o.status.code().is_some_and(|c| c < 2),
            "{}",
            text(&o.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let (csv_report, json_report) = (scratch("helix-csv.html"), scratch("helix-json.html"));
    let a = run(&csv_path, &csv_report);
    let b = run(&json_path, &json_report);
    assert_eq!(
        a["design_sha256"]["resolved"],
        b["design_sha256"]["resolved"]
    );
    let sha = |p: &str| slidecheck::hash::sha256_hex(&std::fs::read(p).unwrap());
    assert_eq!(a["design_sha256"]["submitted"], sha(&csv_path).as_str());
    assert_eq!(b["design_sha256"]["submitted"], sha(&json_path).as_str());
    assert_ne!(
        a["design_sha256"]["submitted"],
        b["design_sha256"]["submitted"]
    );
    // 1765000000 s after 1970 is 2025-12-06 05:46:40 UTC.
    assert_eq!(a["checked_at"], "2025-12-06T05:46:40Z");
    let html = std::fs::read_to_string(&json_report).unwrap();
    for want in [
        "2025-12-06T05:46:40Z",
        "<b>cad_file</b>: helix.dwg",
        "<b>revision</b>: C",
        b["design_sha256"]["resolved"].as_str().unwrap(),
    ] {
        assert!(html.contains(want), "report lacks {want}");
    }
    // A sections change is a different resolved design.
    let mut other = json_doc.clone();
    other["sections"] = serde_json::json!([{"from_m": 0, "to_m": 6, "friction": 0.1}]);
    let other_path = scratch("helix-sections.json");
    std::fs::write(&other_path, other.to_string()).unwrap();
    let c = run(&other_path, &scratch("helix-sections.html"));
    assert_ne!(
        c["design_sha256"]["resolved"],
        b["design_sha256"]["resolved"]
    );
}

/// A ring-tube slide that says so (`"vehicle": "tube"`) is checked on ring
/// tubes, not on bodies: the double tube, wider than its 1.5 m channel, is
/// left out. A rider who never starts stalls at 0.0 m, not "-0.0"; a ride
/// ended by the time cap says so and names the flag that raises it.
#[test]
fn a_design_s_vehicle_picks_the_riders_and_the_time_cap_names_its_flag() {
    let longest = "examples/real/escape-longest.json";
    let o = slidecheck(&["check", longest, "--json"]);
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "{}",
        text(&o.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).expect("the result JSON");
    let cases = r["cases"].as_array().expect("cases");
    assert_eq!(cases.len(), 9, "one tube over 3 frictions and 3 push-offs");
    for c in cases {
        assert_eq!(c["rider"], "tube", "{c}");
    }
    // The options' own riders still win; the time cap that ends their ride
    // says so and names the flag that raises it.
    let bodies = slidecheck(&[
        "check",
        longest,
        "--json",
        "--riders",
        "adult",
        "--friction",
        "0.06",
        "--start-speeds",
        "1",
        "--max-time",
        "20",
    ]);
    let b: serde_json::Value = serde_json::from_slice(&bodies.stdout).expect("the result JSON");
    assert_eq!(b["cases"][0]["rider"], "adult");
    let capped = b["danger_zones"].to_string();
    assert!(
        capped.contains("the ride had not reached the end after 20.0 s")
            && capped.contains("--max-time"),
        "{capped}"
    );
    let stuck = text(
        &slidecheck(&[
            "check",
            longest,
            "--riders",
            "adult",
            "--friction",
            "0.2",
            "--start-speeds",
            "0",
            "--max-time",
            "20",
        ])
        .stdout,
    );
    assert!(stuck.contains("fail: stall at 0.0-"), "{stuck}");
    assert!(
        !stuck.contains("at -0.0") && !stuck.contains("near -0.0"),
        "{stuck}"
    );

    // family-short is a 1 m tube: a raft asked for is refused at its own flag.
    let raft = slidecheck(&["check", &example_path("family-short"), "--riders", "raft"]);
    assert_refused(
        &raft,
        "--riders (options.riders[0]): the rider \"raft\" (raft) is 2.000 m wide",
    );
}
