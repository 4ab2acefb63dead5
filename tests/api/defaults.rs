//! `GET /api/v1/defaults` against the library's own constants and rule sets.

use crate::harness::Server;
use crate::support::example_json;
use serde_json::{Value, json};
use slidecheck::check::population::{
    DEFAULT_FRICTION, DEFAULT_RIDERS, DEFAULT_START_SPEEDS_MPS, FULL_DEFAULT_FRICTION,
};
use slidecheck::check::request::{DEFAULT_BIN_M, DEFAULT_DISPATCH_GAP_M};
use slidecheck::geometry::audit::DEFAULT_WALL_MARGIN_M;
use slidecheck::geometry::design;
use slidecheck::report::colour;
use slidecheck::rider::{PRESETS, Rider};
use slidecheck::safety::rulebook::{BUILT_IN, DEFAULT_ID, RuleBook};
use slidecheck::sim::{SimOptions, options};

#[test]
fn the_defaults_are_the_librarys_constants_and_rule_sets() {
    let s = Server::start(|_| {});
    let r = s.get("/api/v1/defaults");
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.header("content-type"), Some("application/json"));
    assert_eq!(r.header("cache-control"), Some("no-cache"));
    // Revalidation: the tag answered is 304 while unchanged, another 200.
    let tag = r.header("etag").expect("an ETag").to_string();
    let same = s.send("GET", "/api/v1/defaults", &[("If-None-Match", &tag)], None);
    assert_eq!(same.status, 304, "{}", same.text());
    assert!(same.text().is_empty(), "{}", same.text());
    assert_eq!(same.header("etag"), Some(tag.as_str()));
    let other = s.send(
        "GET",
        "/api/v1/defaults",
        &[("If-None-Match", "\"stale\"")],
        None,
    );
    assert_eq!(other.status, 200);
    let d = r.json();
    assert_eq!(
        d["design"],
        json!({
            "tube_radius_m": design::DEFAULT_TUBE_RADIUS_M,
            "open_angle_deg": design::DEFAULT_OPEN_ANGLE_DEG,
            "friction": design::DEFAULT_FRICTION_FULL,
            "friction_by_model": {"full": design::DEFAULT_FRICTION_FULL, "seed": design::DEFAULT_FRICTION},
        })
    );
    let o = SimOptions::default();
    assert_eq!(
        d["options"],
        json!({
            "model": "full",
            "models": ["full", "seed"],
            "rider": o.rider.name,
            "start_speed_mps": options::DEFAULT_START_SPEED_MPS,
            "start_s_m": 0.0,
            "dt_s": options::DEFAULT_DT_S,
            "g_filter_hz": options::DEFAULT_G_FILTER_HZ,
            "max_time_s": options::DEFAULT_MAX_TIME_S,
            "sample_interval_s": options::DEFAULT_SAMPLE_INTERVAL_S,
            "step": "adaptive",
            "steps": options::STEPS,
        })
    );
    let riders: Vec<Value> = PRESETS
        .iter()
        .map(|n| {
            let r = Rider::preset(n).unwrap_or_else(|| panic!("preset {n}"));
            json!({"name": n, "mass_kg": r.mass_kg})
        })
        .collect();
    assert_eq!(d["riders"], json!(riders));
    assert_eq!(
        d["check"],
        json!({
            "riders": DEFAULT_RIDERS,
            "friction": FULL_DEFAULT_FRICTION,
            "seed_friction": DEFAULT_FRICTION,
            "start_speed_mps": DEFAULT_START_SPEEDS_MPS,
            "cases": DEFAULT_RIDERS.len() * FULL_DEFAULT_FRICTION.len() * DEFAULT_START_SPEEDS_MPS.len(),
            "bin_m": DEFAULT_BIN_M,
            "dispatch_gap_m": DEFAULT_DISPATCH_GAP_M,
            "wall_margin_m": DEFAULT_WALL_MARGIN_M,
            "vehicle_riders": {
                "body": DEFAULT_RIDERS,
                "tube": ["tube", "double-tube"],
                "raft": ["raft"],
            },
        })
    );
    assert_eq!(d["default_rule_set"], DEFAULT_ID);
    let sets: Vec<Value> = BUILT_IN
        .iter()
        .map(|(id, text)| {
            let (book, applied) =
                RuleBook::from_toml(text, &[]).unwrap_or_else(|e| panic!("{id}: {e}"));
            let info = book.info(applied);
            json!({
                "id": info.id, "standard": info.standard, "version": info.version,
                "title": info.title, "informative": info.informative,
                "g_safe_g": info.g_safe_g, "g_never_g": info.g_never_g,
                "filter_cutoff_hz": book.filter_cutoff_hz(),
            })
        })
        .collect();
    assert_eq!(d["rule_sets"], json!(sets));
    // The two kinds are there: one with G limits, one of body-axis envelopes.
    assert!(sets.iter().any(|r| r["g_never_g"].is_number()));
    assert!(sets.iter().any(|r| r["g_never_g"].is_null()));

    // And a default simulation is judged by the default set's limits.
    let job = s.post(
        "/api/v1/simulations?wait=600",
        &json!({"design": example_json("family-tube"), "options": {"rider": "child"}}),
    );
    let rs = &job.json()["result"]["rule_set"];
    let default = sets.iter().find(|r| r["id"] == DEFAULT_ID).cloned();
    let default = default.unwrap_or(Value::Null);
    assert_eq!(rs["id"], default["id"], "{}", job.text());
    assert_eq!(rs["g_safe_g"], default["g_safe_g"]);
    assert_eq!(rs["g_never_g"], default["g_never_g"]);
}

/// The stops of the published colour scale (`colour_scale`) for the limits
/// `safe` and `never`, placed as openapi.yaml says a client places them: by
/// the published data alone, not by the library's code.
fn published_stops(scale: &Value, safe: f64, never: f64) -> Vec<(f64, [f64; 3])> {
    let num = |k: &str| {
        scale[k]
            .as_f64()
            .unwrap_or_else(|| panic!("{k} in {scale}"))
    };
    let top = (never * num("top_factor")).max(num("top_min_g"));
    let place = |p: &Value| match p.as_str() {
        Some("zero") => 0.0,
        Some("one_g") => 1.0,
        Some("safe") => safe,
        Some("never") => never,
        Some("top") => top,
        _ => panic!("not a place: {p}"),
    };
    let holds = |st: &Value, k: &str, cmp: fn(f64, f64) -> bool| {
        st[k].is_null() || cmp(place(&st["at"]), place(&st[k]))
    };
    let stops = scale["stops"].as_array().expect("stops");
    stops
        .iter()
        .filter(|st| {
            holds(st, "only_if_above", |g, a| g > a) && holds(st, "only_if_below", |g, b| g < b)
        })
        .map(|st| {
            let rgb: [f64; 3] = serde_json::from_value(st["rgb"].clone()).expect("an rgb");
            (place(&st["at"]), rgb)
        })
        .collect()
}

#[test]
fn the_colour_scale_is_the_one_the_report_draws() {
    let s = Server::start(|_| {});
    let r = s.get("/api/v1/defaults");
    assert_eq!(r.status, 200, "{}", r.text());
    let d = r.json();
    let scale = &d["colour_scale"];
    // Blue at 0 g, green at 1 g, yellow at the safe limit, red at the
    // never-exceed limit, purple at the top.
    let named: Vec<(&str, &str)> = scale["stops"]
        .as_array()
        .expect("stops")
        .iter()
        .map(|st| {
            (
                st["name"].as_str().unwrap_or(""),
                st["at"].as_str().unwrap_or(""),
            )
        })
        .collect();
    assert_eq!(
        named,
        [
            ("blue", "zero"),
            ("green", "one_g"),
            ("yellow", "safe"),
            ("red", "never"),
            ("purple", "top")
        ]
    );
    assert_eq!(scale["airborne"], colour::AIRBORNE);
    assert_eq!(scale["no_data"], colour::NO_DATA);
    // The default rule set's limits, and limits that leave stops out: no
    // green at or under a safe limit of 1 g, no yellow at 0 g, no red at
    // the safe limit; a never-exceed limit whose top is past 6 g.
    let default = d["rule_sets"]
        .as_array()
        .and_then(|a| a.iter().find(|r| r["id"] == DEFAULT_ID))
        .expect("the default rule set");
    let safe = default["g_safe_g"].as_f64().expect("a safe limit");
    let never = default["g_never_g"].as_f64().expect("a never-exceed limit");
    for (safe, never) in [
        (safe, never),
        (3.0, 5.0),
        (0.8, 2.0),
        (1.0, 2.0),
        (0.0, 3.0),
        (2.0, 2.0),
    ] {
        assert_eq!(
            published_stops(scale, safe, never),
            colour::stops(safe, never),
            "safe {safe} g, never {never} g"
        );
        let top = published_stops(scale, safe, never).last().map(|s| s.0);
        assert_eq!(top, Some(colour::scale_max(never)));
    }
}
