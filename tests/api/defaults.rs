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
use slidecheck::rider::{PRESETS, Rider};
use slidecheck::safety::rulebook::{BUILT_IN, DEFAULT_ID, RuleBook};
use slidecheck::sim::{SimOptions, options};

#[test]
fn the_defaults_are_the_librarys_constants_and_rule_sets() {
    let s = Server::start(|_| {});
    let r = s.get("/api/v1/defaults");
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.header("content-type"), Some("application/json"));
    assert!(
        r.header("cache-control")
            .is_some_and(|c| c.contains("max-age=")),
        "{:?}",
        r.header("cache-control")
    );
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
