//! What would pass: each hint applied to its design and the check run again.
//! The speed slide's tight bend (elements[3], radius 2.5 m) breaks the G
//! limits; a design with a level run-out too short breaks the exit speed;
//! one that climbs after a short start stalls. A hint must make its zone
//! pass in the whole check once applied, and be the nearest such value to
//! the search's resolution: a little less must fail again.

use crate::support::{example_json, run_check};
use serde_json::{Value, json};
use slidecheck::check::CheckResult;
use slidecheck::check::hints::Hint;

/// The check of `design` with hints (the default population).
fn hinted(design: &Value) -> CheckResult {
    run_check(design.clone(), json!({"hints": true}))
}

/// `design` with the hint's field set to `value`.
fn applied(design: &Value, hint: &Hint, value: f64) -> Value {
    let element = hint.element.expect("an element hint");
    let field = hint.field.as_deref().unwrap_or("");
    let name = field.rsplit('.').next().unwrap_or("");
    let mut d = design.clone();
    d["elements"][element][name] = json!(value);
    d
}

/// Whether `result` has a failing zone of `kind` over `from..to` (m, with
/// the hint's 1 m margin).
fn fails_at(result: &CheckResult, kind: &str, from: f64, to: f64) -> bool {
    fails_near(result, kind, from, to, 1.0)
}

/// [`fails_at`] within `margin` (m) of the stretch.
fn fails_near(result: &CheckResult, kind: &str, from: f64, to: f64, margin: f64) -> bool {
    result.danger_zones.iter().any(|z| {
        z.zone.kind == kind
            && z.zone.severity == slidecheck::safety::Severity::Fail
            && z.zone.from_m <= to + margin
            && z.zone.to_m >= from - margin
    })
}

/// The hint of the first failing zone of `kind`.
fn hint_of<'a>(r: &'a CheckResult, kind: &str) -> &'a Hint {
    let hints = r.hints.as_ref().expect("hints were asked for");
    hints
        .items
        .iter()
        .find(|h| h.kind == kind)
        .unwrap_or_else(|| panic!("no {kind} hint in {:#?}", hints.items))
}

#[test]
fn the_speed_slides_bend_hint_makes_its_zone_pass_and_a_little_less_fails() {
    let design = example_json("speed-slide");
    let before = hinted(&design);
    let hints = before.hints.as_ref().expect("hints");
    assert!(!hints.capped && hints.rides <= hints.max_rides, "{hints:?}");
    let hint = hint_of(&before, "g_limit");
    assert_eq!(hint.field.as_deref(), Some("elements[3].bend_radius_m"));
    assert_eq!(hint.value, Some(2.5));
    assert_eq!(hint.finding, "passes", "{}", hint.text);
    assert_eq!(hint.zone_passes_check, Some(true), "{}", hint.text);
    let needed = hint.needed.expect("a value");
    assert!(needed > 2.5 && needed < 25.0, "{needed}");
    assert!(
        hint.text
            .contains(&format!("bend_radius_m 2.5 → at least {needed} m passes")),
        "{}",
        hint.text
    );
    // Applied: the zone passes, here carried past the bend's new length
    // (the bend is the zone's element, so its whole new stretch).
    let bend_from = hint.element_from_m.expect("element start");
    let new_to = bend_from + needed * 90f64.to_radians();
    let after = run_check(applied(&design, hint, needed), json!({}));
    assert!(
        !fails_at(&after, "g_limit", bend_from, new_to),
        "still fails with {needed} m: {:#?}",
        after.danger_zones
    );
    // What the hint says the check then is, it is.
    let then = hint.check_then.as_ref().expect("the check was run again");
    assert_eq!(then.pass, after.verdict.pass);
    assert_eq!(then.headline, after.verdict.headline);
    // 0.3 m less (three times the rounding and above the 1 % resolution):
    // the zone fails again, so the value is the nearest to that resolution.
    let less = needed - 0.3;
    let less_to = bend_from + less * 90f64.to_radians();
    let short = run_check(applied(&design, hint, less), json!({}));
    assert!(
        fails_at(&short, "g_limit", bend_from, less_to),
        "{less} m passes too: the hint {needed} m is not the nearest"
    );
}

#[test]
fn a_short_level_run_out_gets_the_length_that_brings_the_exit_speed_down() {
    let design = json!({"name": "Level run-out", "tube_radius_m": 0.5, "friction": 0.08,
        "start": {"position_m": [0, 0, 10], "heading_deg": 0, "slope_deg": -20},
        "elements": [{"type": "straight", "length_m": 25},
                     {"type": "bend", "bend_radius_m": 12, "angle_deg": 20, "turn_deg": 90},
                     {"type": "straight", "length_m": 3}]});
    let before = hinted(&design);
    let hint = hint_of(&before, "exit_speed");
    assert_eq!(hint.field.as_deref(), Some("elements[2].length_m"));
    assert_eq!(hint.finding, "passes", "{}", hint.text);
    let needed = hint.needed.expect("a length");
    let after = run_check(applied(&design, hint, needed), json!({}));
    assert!(
        !after
            .danger_zones
            .iter()
            .any(|z| z.zone.kind == "exit_speed"),
        "{:#?}",
        after.danger_zones
    );
    assert_eq!(
        hint.check_then.as_ref().map(|t| t.pass),
        Some(after.verdict.pass)
    );
    let short = run_check(applied(&design, hint, needed - 0.5), json!({}));
    assert!(
        short
            .danger_zones
            .iter()
            .any(|z| z.zone.kind == "exit_speed"),
        "{} m passes too",
        needed - 0.5
    );
}

#[test]
fn a_run_out_steeper_than_friction_is_told_so_with_the_level_length_in_closed_form() {
    let r = hinted(&example_json("family-tube"));
    let hint = hint_of(&r, "exit_speed");
    assert_eq!(hint.finding, "none_in_range", "{}", hint.text);
    // The family tube's run-out keeps the slide's 5.7° (tan 0.1); the
    // governing case's friction 0.04 holds only 2.3°.
    assert!(hint.text.contains("slopes 5.7° down"), "{}", hint.text);
    assert!(hint.text.contains("atan(0.04) = 2.3°"), "{}", hint.text);
    let case = &r.cases[hint.case];
    let v = case.exit_speed_mps.expect("it exits");
    let level = (v * v - 100.0) / (2.0 * 9.80665 * case.friction);
    assert!(
        hint.text
            .contains(&format!("about {:.1} m", (level * 10.0).ceil() / 10.0)),
        "{level}: {}",
        hint.text
    );
}

#[test]
fn a_stall_after_a_short_start_is_hinted_by_the_first_straight() {
    let design = json!({"name": "Shallow start", "tube_radius_m": 0.5, "friction": 0.08,
        "start": {"position_m": [0, 0, 10], "heading_deg": 0, "slope_deg": -12},
        "elements": [{"type": "straight", "length_m": 2},
                     {"type": "bend", "bend_radius_m": 10, "angle_deg": 16, "turn_deg": 90},
                     {"type": "straight", "length_m": 30},
                     {"type": "bend", "bend_radius_m": 10, "angle_deg": 14, "turn_deg": -90},
                     {"type": "straight", "length_m": 10}]});
    let before = hinted(&design);
    let hint = hint_of(&before, "stall");
    assert_eq!(hint.field.as_deref(), Some("elements[0].length_m"));
    // With the straight long enough the riders on the highest friction stall
    // further on, on the climb after the first bend, about a metre past where
    // the zone is carried: whether that is the same zone (within the hints'
    // 1 m) turns on centimetres, so the finding may be either; the zone
    // itself must be cleared, and the stall on the climb is no nearer to it
    // than half a metre.
    assert!(
        ["passes", "passes_governing_case"].contains(&hint.finding),
        "{}",
        hint.text
    );
    let needed = hint.needed.expect("a length");
    let shift = needed - 2.0;
    let after = run_check(applied(&design, hint, needed), json!({}));
    assert!(
        !fails_near(&after, "stall", hint.from_m + shift, hint.to_m + shift, 0.5),
        "{:#?}",
        after.danger_zones
    );
}

#[test]
fn a_points_design_gets_the_local_radius_its_zone_needs_as_an_estimate() {
    // The helix example drawn at 0.45 of its radius (2 m turns).
    let mut design = example_json("helix-points");
    for p in design["points"].as_array_mut().into_iter().flatten() {
        p[0] = json!(p[0].as_f64().unwrap_or(0.0) * 0.45);
        p[1] = json!(p[1].as_f64().unwrap_or(0.0) * 0.45);
    }
    let r = hinted(&design);
    let estimates: Vec<&Hint> = r
        .hints
        .iter()
        .flat_map(|h| &h.items)
        .filter(|h| h.finding == "estimate")
        .collect();
    assert!(!estimates.is_empty(), "{:#?}", r.hints);
    let mut widest: f64 = 1.0;
    for hint in &estimates {
        let (local, needed) = (hint.value.expect("local"), hint.needed.expect("needed"));
        assert!(local > 1.5 && local < 2.5, "{local}");
        assert!(needed > local, "{needed} <= {local}");
        assert!(hint.text.contains("not ridden"), "{}", hint.text);
        widest = widest.max(needed / local);
    }
    let hint = estimates[0];
    // Drawn at the radius every estimate asks for, the check passes them.
    let f = 0.45 * widest;
    let mut wide = example_json("helix-points");
    for p in wide["points"].as_array_mut().into_iter().flatten() {
        p[0] = json!(p[0].as_f64().unwrap_or(0.0) * f);
        p[1] = json!(p[1].as_f64().unwrap_or(0.0) * f);
    }
    let after = run_check(wide, json!({}));
    assert!(
        !after
            .danger_zones
            .iter()
            .any(|z| z.zone.kind == hint.kind
                && z.zone.severity == slidecheck::safety::Severity::Fail),
        "{:#?}",
        after.danger_zones
    );
}

#[test]
fn hints_are_asked_for_and_capped_by_their_option() {
    let design = example_json("speed-slide");
    assert!(run_check(design.clone(), json!({})).hints.is_none());
    let r = run_check(design, json!({"hints": {"max_rides": 20}}));
    let h = r.hints.expect("hints");
    assert!(h.capped && h.rides <= 20, "{h:?}");
    assert!(h.items.iter().any(|i| i.finding == "capped"));
}
