//! Verdicts and governing cases on the example designs, the envelope, a
//! seeded sample, request errors naming the field, progress and cancellation.

use crate::support::{example_json, fail_kinds, run_check};
use serde_json::{Value, json};
use slidecheck::check::{self, CheckRequest};

#[test]
fn speed_slide_fails_in_its_tight_bend_with_the_governing_case() {
    let r = run_check(example_json("speed-slide"), Value::Null);
    assert!(!r.verdict.pass);
    assert_eq!(r.verdict.cases_run, 27);
    // The 2.5 m bend: after a 16 m straight, a 12 m bend of 27° and a 6 m straight.
    let from = 16.0 + 12.0 * 27f64.to_radians() + 6.0;
    let to = from + 2.5 * std::f64::consts::FRAC_PI_2;
    let z = r
        .danger_zones
        .iter()
        .find(|z| z.zone.kind == "g_limit" && z.zone.from_m < to && z.zone.to_m > from)
        .expect("a g_limit zone in the 2.5 m bend");
    let c = &r.cases[z.case];
    assert_eq!(
        (z.rider.as_str(), z.friction, z.start_speed_mps),
        (c.rider.as_str(), c.friction, c.start_speed_mps)
    );
    assert!(!c.pass && c.max_g >= z.zone.peak_g - 1e-12 && z.zone.peak_g > 4.0);
    assert!(z.cases.contains(&z.case));
    let line = r
        .verdict
        .reasons
        .iter()
        .find(|l| l.starts_with("g_limit at"))
        .unwrap();
    assert!(
        line.contains(&format!("governing case {}: {}", z.case + 1, c.label())),
        "{line}"
    );
}

#[test]
fn the_short_family_tube_passes_for_the_whole_population() {
    let r = run_check(example_json("family-short"), Value::Null);
    assert!(r.verdict.pass, "{:#?}", r.verdict.reasons);
    assert_eq!(r.cases.len(), 27);
    for c in &r.cases {
        assert_eq!(c.outcome, "exited", "{}", c.label());
        assert!(c.exit_speed_mps.is_some_and(|v| v <= 10.0));
    }
    assert!(r.dispatch.interval_s.is_some_and(|t| t > 0.0));
}

#[test]
fn the_family_tube_fails_only_by_run_out_speed_at_the_lowest_friction() {
    // Found by the population: at the lowest friction of the sweep riders
    // leave the 91 m tube faster than 10 m/s; above it the tube passes. In
    // the seed model that is 0.05 of 0.05/0.08/0.12; in the full model (the
    // default) 0.04 of 0.04/0.06/0.09.
    for (model, lowest, rest) in [
        ("seed", 0.05, json!([0.08, 0.12])),
        ("full", 0.04, json!([0.06, 0.09])),
    ] {
        let r = run_check(example_json("family-tube"), json!({"model": model}));
        assert!(!r.verdict.pass, "{model}");
        assert!(
            fail_kinds(&r).iter().all(|k| *k == "exit_speed"),
            "{model}: {:?}",
            fail_kinds(&r)
        );
        assert!(
            r.cases
                .iter()
                .filter(|c| !c.pass)
                .all(|c| c.friction == lowest),
            "{model}"
        );
        let r = run_check(
            example_json("family-tube"),
            json!({"model": model, "friction": rest}),
        );
        assert!(r.verdict.pass, "{model}: {:#?}", r.verdict.reasons);
    }
}

#[test]
fn the_envelope_is_the_worst_of_the_rides() {
    let r = run_check(example_json("family-short"), Value::Null);
    let e = &r.envelope;
    let env_max = e
        .g_filtered
        .value
        .iter()
        .flatten()
        .copied()
        .fold(f64::MIN, f64::max);
    let ride_max = r.cases.iter().map(|c| c.max_g).fold(f64::MIN, f64::max);
    // Both are maxima of the same per-step filtered G: equal to the last bit.
    assert_eq!(env_max, ride_max);
    let k = e
        .g_filtered
        .value
        .iter()
        .position(|v| *v == Some(env_max))
        .unwrap();
    let c = e.g_filtered.case[k].unwrap();
    assert_eq!(r.cases[c].max_g, env_max);
    // Governing stretches tile the chute without gaps.
    let g = &r.governing;
    assert_eq!(g[0].from_m, 0.0);
    assert!(g.windows(2).all(|w| (w[0].to_m - w[1].from_m).abs() < 1e-9));
    assert!((g[g.len() - 1].to_m - r.design.slide_length_m).abs() < 1e-9);
}

#[test]
fn a_seeded_sample_is_the_same_sample_every_time() {
    let opts = |seed: u64| json!({"sample": {"count": 6, "seed": seed}});
    let a = run_check(example_json("family-short"), opts(3));
    let again = run_check(example_json("family-short"), opts(3));
    // The same but for when each ran (`checked_at`, to the second).
    let json = |r: &slidecheck::check::CheckResult| {
        let mut v = serde_json::to_value(r).unwrap();
        v["checked_at"] = json!(null);
        v
    };
    assert_eq!(json(&a), json(&again));
    let b = run_check(example_json("family-short"), opts(4));
    assert_ne!(a.cases[0].mass_kg, b.cases[0].mass_kg);
    assert_eq!(a.settings.sample_seed, Some(3));
}

#[test]
fn request_errors_name_the_field_under_design_and_options() {
    let mut d = example_json("family-short");
    d["elements"][1]["bend_radius_m"] = json!(0.4);
    let body =
        json!({"design": d, "options": {"friction": [0.05, -1], "limits": {"g_nope.limit_g": 1}}});
    let e = CheckRequest::from_json(&body).unwrap_err();
    let fields: Vec<&str> = e.errors.iter().map(|f| f.field.as_str()).collect();
    assert!(
        fields.contains(&"design.elements[1].bend_radius_m"),
        "{fields:?}"
    );
    assert!(fields.contains(&"options.friction[1]"), "{fields:?}");
    assert!(
        fields.contains(&"options.limits.g_nope.limit_g"),
        "{fields:?}"
    );
}

/// Counts progress reports and stops the check after `stop_after` of them.
struct Progress {
    seen: Vec<f64>,
    stop_after: usize,
}

impl slidecheck::sim::Observer for Progress {
    fn progress(&mut self, fraction: f64) -> bool {
        self.seen.push(fraction);
        self.seen.len() < self.stop_after
    }
}

#[test]
fn progress_rises_to_one_and_an_observer_can_stop_the_check() {
    let req = CheckRequest::from_json(&json!({"design": example_json("family-short")})).unwrap();
    let mut p = Progress {
        seen: Vec::new(),
        stop_after: usize::MAX,
    };
    check::run(&req, &mut p).unwrap();
    assert_eq!(p.seen.len(), 27);
    assert!(p.seen.windows(2).all(|w| w[0] < w[1]) && p.seen[26] == 1.0);
    let mut stop = Progress {
        seen: Vec::new(),
        stop_after: 2,
    };
    assert!(matches!(
        check::run(&req, &mut stop),
        Err(slidecheck::sim::RunError::Interrupted)
    ));
}
