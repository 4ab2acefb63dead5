//! Property tests at volume on hostile input: the design parser, the CSV reader,
//! the options and the simulator never panic, every ride ends within its caps,
//! and no result holds a NaN. `PROPTEST_CASES` raises the count for long runs
//! (README, "Fuzzing").

use proptest::prelude::*;
use serde_json::{Value, json};
use slidecheck::geometry::Design;
use slidecheck::geometry::csv::design_from_csv;
use slidecheck::report;
use slidecheck::safety::RuleSet;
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
    let Ok(o) = SimOptions::from_json(Some(opts)) else {
        return Ok(());
    };
    let Ok((ride, res)) = report::simulate(&d, &o, &RuleSet::en1069(), &mut NoObserver) else {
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
    for z in v["danger_zones"].as_array().expect("zones") {
        for k in [
            "from_m",
            "to_m",
            "t_from_s",
            "t_to_s",
            "peak_g",
            "duration_s",
        ] {
            prop_assert!(
                z[k].as_f64().is_some_and(f64::is_finite),
                "zone {} is {}",
                k,
                z[k]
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
    let runner = || {
        let rng = proptest::test_runner::TestRng::deterministic_rng(
            proptest::test_runner::RngAlgorithm::ChaCha,
        );
        proptest::test_runner::TestRunner::new_with_rng(cases(150), rng)
    };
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
