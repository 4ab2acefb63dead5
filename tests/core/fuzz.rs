//! Property tests at volume on hostile input: the design parser, the CSV reader,
//! the options and the simulator never panic, every ride ends within its caps,
//! and no result holds a NaN. `PROPTEST_CASES` raises the count for long runs
//! (docs/testing.md, "Fuzzing").

use proptest::prelude::*;
use serde_json::{Value, json};
use slidecheck::geometry::Design;
use slidecheck::geometry::csv::design_from_csv;
use slidecheck::ride::{self, RideOptions};
use slidecheck::sim::{NoObserver, SimOptions};
use std::sync::atomic::{AtomicUsize, Ordering};

fn cases(default: u32) -> ProptestConfig {
    let n = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default);
    ProptestConfig {
        cases: n,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// A runner drawing from a fixed seed, for tests that count what they ran.
fn fixed_runner(default_cases: u32) -> proptest::test_runner::TestRunner {
    let rng = proptest::test_runner::TestRng::deterministic_rng(
        proptest::test_runner::RngAlgorithm::ChaCha,
    );
    proptest::test_runner::TestRunner::new_with_rng(cases(default_cases), rng)
}

/// Any JSON value, a few levels deep, biased towards the design's own keys.
fn any_json() -> impl Strategy<Value = Value> {
    let key = prop_oneof![
        Just("elements".to_string()),
        Just("points".to_string()),
        Just("start".to_string()),
        Just("type".to_string()),
        Just("length_m".to_string()),
        Just("bend_radius_m".to_string()),
        Just("tube_radius_m".to_string()),
        Just("sections".to_string()),
        "[a-z_]{1,12}",
    ];
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        any::<f64>()
            .prop_map(|x| serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)),
        (-1e6f64..1e6).prop_map(|x| json!(x)),
        any::<i64>().prop_map(|x| json!(x)),
        prop_oneof![Just("straight"), Just("bend"), Just("adult"), Just("")].prop_map(|s| json!(s)),
        ".{0,20}".prop_map(Value::String),
    ];
    leaf.prop_recursive(4, 64, 8, move |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..8).prop_map(Value::Array),
            prop::collection::btree_map(key.clone(), inner, 0..8)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

/// Mostly valid numbers in `lo..hi`, now and then one at or beyond a limit.
fn num(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![12 => lo..hi, 1 => Just(0.0), 1 => Just(-1.0), 1 => Just(1e-9), 1 => Just(hi * 100.0)]
}

/// Element lists: most are valid, some break a rule somewhere.
fn element() -> impl Strategy<Value = Value> {
    prop_oneof![
        (
            num(0.5, 30.0),
            proptest::option::weighted(0.15, 30.0f64..180.0)
        )
            .prop_map(|(l, open)| {
                let mut e = json!({"type": "straight", "length_m": l});
                if let Some(o) = open {
                    e["open_angle_deg"] = json!(o);
                }
                e
            }),
        (
            num(0.6, 20.0),
            num(5.0, 180.0),
            -400.0f64..400.0,
            proptest::option::weighted(0.15, 30.0f64..180.0),
            proptest::option::weighted(0.1, 0.3f64..0.55)
        )
            .prop_map(|(r, a, t, open, tube)| {
                let mut e =
                    json!({"type": "bend", "bend_radius_m": r, "angle_deg": a, "turn_deg": t});
                if let Some(o) = open {
                    e["open_angle_deg"] = json!(o);
                }
                if let Some(tr) = tube {
                    e["tube_radius_m"] = json!(tr);
                }
                e
            }),
    ]
}

fn element_design() -> impl Strategy<Value = Value> {
    (
        prop::collection::vec(element(), 1..8),
        prop_oneof![8 => -60.0f64..0.0, 1 => -95.0f64..95.0],
        -400.0f64..400.0,
        0.0f64..0.2,
    )
        .prop_map(|(els, slope, heading, friction)| {
            json!({"tube_radius_m": 0.5, "friction": friction,
                   "start": {"position_m": [0, 0, 30], "heading_deg": heading, "slope_deg": slope},
                   "elements": els})
        })
}

/// CAD points: a random descending walk that turns a little at each point,
/// now and then sharply (which validation must refuse).
fn points_design() -> impl Strategy<Value = Value> {
    prop::collection::vec(
        (
            prop_oneof![10 => -0.12f64..0.12, 1 => -2.0f64..2.0],
            0.5f64..2.0,
            -0.4f64..0.02,
        ),
        3..60,
    )
    .prop_map(|steps| {
        let mut p = [0.0, 0.0, 40.0];
        let mut heading: f64 = 0.0;
        let mut pts = vec![p];
        for (turn, len, dz) in steps {
            heading += turn;
            p = [
                p[0] + len * heading.cos(),
                p[1] + len * heading.sin(),
                p[2] + dz,
            ];
            pts.push(p);
        }
        json!({"tube_radius_m": 0.5, "friction": 0.08, "points": pts})
    })
}

fn options() -> impl Strategy<Value = Value> {
    (prop_oneof![Just("adult"), Just("child"), Just("heavy")], 0.0f64..16.0, 0.0005f64..0.006, proptest::option::of(0.0f64..0.3), 0.0f64..20.0)
        .prop_map(|(rider, v, dt, mu, hz)| {
            let mut o = json!({"rider": rider, "start_speed_mps": v, "dt_s": dt, "max_time_s": 8.0, "g_filter_hz": hz});
            if let Some(m) = mu { o["friction"] = json!(m); }
            o
        })
}

/// Cases that got as far as a ride, so the ride tests cannot pass vacuously.
static RIDDEN: AtomicUsize = AtomicUsize::new(0);
static TRIED: AtomicUsize = AtomicUsize::new(0);

/// Runs the design if it is valid and checks the result is whole and finite.
fn ride_checks(design: &Value, opts: &Value) -> Result<(), TestCaseError> {
    TRIED.fetch_add(1, Ordering::Relaxed);
    let Ok(d) = Design::from_json(design) else {
        return Ok(());
    };
    let Ok(options) = RideOptions::from_json(Some(opts)) else {
        return Ok(());
    };
    let o = &options.sim;
    let Ok((ride, res)) = ride::run(&d, &options, &mut NoObserver) else {
        return Ok(());
    };
    RIDDEN.fetch_add(1, Ordering::Relaxed);
    prop_assert!(ride.end_t_s <= o.max_time_s + o.dt_s + 1e-9);
    let text = serde_json::to_string(&res).expect("serialises");
    let v: Value = serde_json::from_str(&text).expect("valid JSON");
    for (k, x) in v["summary"].as_object().expect("summary") {
        prop_assert!(
            !x.is_null() || k == "exit_speed_mps",
            "summary.{} is null",
            k
        );
    }
    for (k, col) in v["series"].as_object().expect("series") {
        for x in col.as_array().expect("column") {
            prop_assert!(
                x.as_f64().is_some_and(f64::is_finite),
                "series.{} holds {}",
                k,
                x
            );
        }
    }
    finite_fields(
        &v["danger_zones"],
        "zone",
        &[
            "from_m",
            "to_m",
            "t_from_s",
            "t_to_s",
            "peak_g",
            "duration_s",
        ],
    )
}

/// Each of `keys` in every object of the array `list` (`what`, in the
/// message) is a finite number.
fn finite_fields(list: &Value, what: &str, keys: &[&str]) -> Result<(), TestCaseError> {
    for x in list.as_array().expect(what) {
        for k in keys {
            prop_assert!(
                x[k].as_f64().is_some_and(f64::is_finite),
                "{} {} is {}",
                what,
                k,
                x[k]
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(cases(400))]

    #[test]
    fn any_json_is_a_design_or_an_error_naming_fields(v in any_json()) {
        if let Err(e) = Design::from_json(&v) {
            prop_assert!(!e.errors.is_empty());
        }
        let _ = SimOptions::from_json(Some(&v));
        let _ = slidecheck::rider::Rider::from_json(&v, "rider");
    }

    #[test]
    fn any_text_is_a_design_or_an_error(s in ".{0,300}") {
        let _ = Design::from_json_str(&s);
        if let Ok(v) = design_from_csv(&s, "fuzz") {
            let _ = Design::from_json(&v);
        }
    }

    #[test]
    fn csv_like_text_never_panics(lines in prop::collection::vec((-1e3f64..1e3, -1e3f64..1e3, -1e3f64..1e3, 0u8..6), 0..50)) {
        let text: String = lines.iter().map(|(x, y, z, k)| match k {
            0 => format!("{x},{y},{z}\n"),
            1 => format!("{x};{y}\n"),
            2 => "x,y,z\n".to_string(),
            3 => format!("{x}\t{y}\t{z}\t{x}\n"),
            4 => format!("{x} {y} {z}\n"),
            _ => format!("{x},{x},{x}\n"),
        }).collect();
        if let Ok(v) = design_from_csv(&text, "fuzz") {
            let _ = Design::from_json(&v);
        }
    }
}

#[test]
fn random_designs_ride_to_a_finite_end() {
    // Both generators in one test so the count below covers them. A fixed
    // seed: the count must not depend on the luck of the draw (the other
    // properties here draw afresh on every run).
    let runner = || fixed_runner(150);
    runner()
        .run(&(element_design(), options()), |(d, o)| ride_checks(&d, &o))
        .unwrap_or_else(|e| panic!("element designs: {e}"));
    runner()
        .run(&(points_design(), options()), |(d, o)| ride_checks(&d, &o))
        .unwrap_or_else(|e| panic!("CAD points: {e}"));
    let (ridden, tried) = (
        RIDDEN.load(Ordering::Relaxed),
        TRIED.load(Ordering::Relaxed),
    );
    eprintln!("fuzz rides: {ridden} of {tried} generated cases were valid and rode");
    assert!(
        ridden * 4 >= tried,
        "only {ridden} of {tried} cases rode: the generators test too little"
    );
}

/// Check options: mostly valid, now and then out of range or of the wrong kind.
fn check_options() -> impl Strategy<Value = Value> {
    let riders = prop::collection::vec(
        prop_oneof![
            Just(json!("child")),
            Just(json!("adult")),
            Just(json!("heavy")),
            Just(json!("giant")),
            Just(json!(3))
        ],
        0..3,
    );
    let list = prop_oneof![
        (0.0f64..0.2).prop_map(|x| json!(x)),
        prop::collection::vec(prop_oneof![9 => 0.0f64..0.3, 1 => -0.05f64..0.0], 0..3)
            .prop_map(|v| json!(v)),
        (0.0f64..0.1, 0.0f64..0.2, 0.01f64..0.2)
            .prop_map(|(a, b, h)| json!({"from": a, "to": b, "step": h})),
        Just(json!("x")),
    ];
    let speeds = prop::collection::vec(prop_oneof![9 => 0.0f64..4.0, 1 => -1.0f64..0.0], 1..3)
        .prop_map(|v| json!(v));
    (
        riders,
        list,
        speeds,
        proptest::option::weighted(0.3, (1u32..4, any::<u32>())),
        proptest::option::weighted(
            0.2,
            prop_oneof![Just("en1069-1"), Just("astm-f2291"), Just("nope")],
        ),
        proptest::option::weighted(0.2, 0.5f64..8.0),
    )
        .prop_map(|(riders, friction, speeds, sample, rule_set, limit)| {
            let mut o = json!({"max_time_s": 6.0, "dt_s": 0.004});
            match sample {
                Some((count, seed)) => o["sample"] = json!({"count": count, "seed": seed}),
                None => {
                    if !riders.is_empty() {
                        o["riders"] = json!(riders);
                    }
                    o["friction"] = friction;
                    o["start_speed_mps"] = speeds;
                }
            }
            if let Some(r) = rule_set {
                o["rule_set"] = json!(r);
            }
            if let Some(g) = limit {
                o["limits"] = json!({"g_never.limit_g": g});
            }
            o
        })
}

static CHECKED: AtomicUsize = AtomicUsize::new(0);

proptest! {
    #![proptest_config(cases(400))]

    #[test]
    fn any_json_is_a_check_request_or_an_error_naming_fields(v in any_json(), o in any_json()) {
        if let Err(e) = slidecheck::check::CheckRequest::from_json(&v) {
            prop_assert!(!e.errors.is_empty());
        }
        let body = json!({"design": {"elements": [{"type": "straight", "length_m": 5}]}, "options": o});
        if let Err(e) = slidecheck::check::CheckRequest::from_json(&body) {
            prop_assert!(e.errors.iter().all(|f| f.field.starts_with("options")), "{:?}", e.errors);
        }
    }
}

/// Runs a random check if its request is valid; the result must be whole.
fn check_checks(d: &Value, o: &Value) -> Result<(), TestCaseError> {
    let body = json!({"design": d, "options": o});
    let Ok(req) = slidecheck::check::CheckRequest::from_json(&body) else {
        return Ok(());
    };
    let Ok(result) = slidecheck::check::run(&req, &mut NoObserver) else {
        return Ok(());
    };
    CHECKED.fetch_add(1, Ordering::Relaxed);
    let html = slidecheck::report::check::report(&result);
    prop_assert!(html.starts_with("<!DOCTYPE html>"));
    let v: Value = serde_json::to_value(&result).expect("serialises");
    prop_assert_eq!(
        v["verdict"]["cases_run"].as_u64(),
        Some(req.options.population.len() as u64)
    );
    finite_fields(
        &v["cases"],
        "case",
        &[
            "ride_time_s",
            "max_speed_mps",
            "max_g",
            "max_g_at_m",
            "airborne_time_s",
        ],
    )?;
    prop_assert_eq!(
        v["verdict"]["pass"].as_bool(),
        Some(
            v["verdict"]["reasons"]
                .as_array()
                .is_some_and(Vec::is_empty)
        )
    );
    Ok(())
}

#[test]
fn random_checks_end_with_whole_results() {
    // A fixed seed, as for the rides: the count below must not be luck.
    fixed_runner(40)
        .run(&(element_design(), check_options()), |(d, o)| {
            check_checks(&d, &o)
        })
        .unwrap_or_else(|e| panic!("checks: {e}"));
    let n = CHECKED.load(Ordering::Relaxed);
    eprintln!("fuzz checks: {n} valid random checks ran");
    assert!(
        n >= 5,
        "only {n} random checks ran: the generator tests too little"
    );
}
