//! Danger zones and the verdict: each kind produced by a ride made to produce
//! it, and the G rules' durations checked on exact signals.

use crate::support::*;
use serde_json::json;
use slidecheck::ride::SimulationResult;
use slidecheck::safety::{RuleSet, Severity, ZoneKind, zones};
use slidecheck::sim::series::Steps;
use slidecheck::sim::{Outcome, Ride, Series, SimOptions};

fn kinds(r: &SimulationResult) -> Vec<(&'static str, String)> {
    r.danger_zones
        .iter()
        .map(|z| (z.kind, format!("{:?}", z.severity)))
        .collect()
}

/// A ride record holding only a per-step G signal (dt 0.002 s), at 1 m/s.
fn synthetic(g: Vec<f64>, contacts: Vec<u8>) -> Ride {
    let n = g.len();
    let dt = 0.002;
    Ride {
        outcome: Outcome::Exited,
        end_t_s: (n - 1) as f64 * dt,
        end_s_m: (n - 1) as f64 * dt,
        exit_speed_mps: Some(1.0),
        max_speed_mps: 1.0,
        dt_s: dt,
        integration_steps: n - 1,
        steps: Steps {
            s_m: (0..n).map(|i| i as f64 * dt).collect(),
            g,
            contacts,
        },
        series: Series::default(),
        ejection: None,
        stall: None,
        slide_length_m: (n - 1) as f64 * dt,
        drop_m: 0.0,
        energy: None,
    }
}

/// 1 g with one plateau of `peak` g from 1.0 s lasting `dur` s.
fn pulse(peak: f64, dur: f64) -> Vec<f64> {
    (0..1500)
        .map(|i| {
            let t = i as f64 * 0.002;
            if t >= 1.0 && t < 1.0 + dur { peak } else { 1.0 }
        })
        .collect()
}

#[test]
fn g_above_2_6_for_less_than_0_1_s_is_a_warning_and_longer_fails() {
    let rules = RuleSet::en1069();
    // Crossing times are interpolated between steps: with a step signal the
    // crossings sit mid-step, so the measured duration is the plateau's to
    // within one step (2 ms).
    for (dur, kind, sev) in [
        (0.06, ZoneKind::GBrief, Severity::Warning),
        (0.14, ZoneKind::GDuration, Severity::Fail),
    ] {
        let g = pulse(3.0, dur);
        let z = zones::find(&synthetic(g.clone(), vec![3; g.len()]), &g, &rules);
        assert_eq!(z.len(), 1, "{z:?}");
        assert_eq!((z[0].kind, z[0].severity), (kind, sev));
        assert!(
            (z[0].duration_s - dur).abs() <= 0.002 + 1e-9,
            "duration {}",
            z[0].duration_s
        );
        assert!((z[0].from_m - 1.0).abs() < 0.003 && (z[0].to_m - (1.0 + dur)).abs() < 0.003);
        assert_eq!(z[0].peak_g, 3.0);
    }
    // Above 4.0 g at all fails, even briefly (the brief 2.6 g warning around
    // it is covered by it; see below).
    let g = pulse(4.5, 0.04);
    let z = zones::find(&synthetic(g.clone(), vec![3; g.len()]), &g, &rules);
    let k: Vec<_> = z.iter().map(|z| (z.kind, z.severity)).collect();
    assert_eq!(k, [(ZoneKind::GLimit, Severity::Fail)]);
    // Exactly 2.6 g is safe.
    let g = pulse(2.6, 0.5);
    assert!(zones::find(&synthetic(g.clone(), vec![3; g.len()]), &g, &rules).is_empty());
}

/// Over one stretch the speed slide listed `g_brief
/// warning ... allowed` beside `g_limit fail 4.50 g`. A failing zone covers
/// the warnings of its rule family over the same stretch; a warning beside it
/// (another stretch) or of another family stays.
#[test]
fn issue_13_12_one_stretch_gets_the_failing_zone_only() {
    let rules = RuleSet::en1069();
    // 4.5 g for 0.04 s at 1.0 s, and 3 g for 0.05 s at 2.0 s: a failure and,
    // a metre on, an allowed brief excess.
    let mut g = pulse(4.5, 0.04);
    g[1000..1025].iter_mut().for_each(|x| *x = 3.0);
    let z = zones::find(&synthetic(g.clone(), vec![3; g.len()]), &g, &rules);
    let k: Vec<_> = z.iter().map(|z| (z.kind, z.severity)).collect();
    assert_eq!(
        k,
        [
            (ZoneKind::GLimit, Severity::Fail),
            (ZoneKind::GBrief, Severity::Warning)
        ]
    );
    assert!(z[1].from_m > 1.9, "{:?}", z[1]);
    for z in z.iter().filter(|z| z.peak_g > rules.g_never.limit_g) {
        assert!(!z.reason.contains(": allowed"), "{z:?}");
    }
    // An airborne warning inside an airborne failure of the same ride cannot
    // happen (one stretch, one zone), so check the rule on the merged form:
    // warnings overlapping a failure of their family go, others stay.
    use Severity::{Fail, Warning};
    let gone = zones::covered_warnings(&[
        ("g_limit", Fail, 10.0, 12.0),
        ("g_brief", Warning, 11.5, 13.0),
        ("g_brief", Warning, 12.5, 13.0),
        ("rollover", Warning, 10.0, 12.0),
        ("airborne", Fail, 20.0, 24.0),
        ("airborne", Warning, 20.0, 21.0),
        ("airborne", Warning, 30.0, 31.0),
    ]);
    assert_eq!(gone, [false, true, false, false, false, true, false]);
}

#[test]
fn airborne_stretches_warn_then_fail() {
    let rules = RuleSet::en1069();
    for (steps, sev) in [
        (50usize, Some(Severity::Warning)),
        (200, Some(Severity::Fail)),
        (5, None),
    ] {
        let mut c = vec![3u8; 1500];
        c[600..600 + steps].iter_mut().for_each(|x| *x = 0);
        let g = vec![1.0; 1500];
        let z = zones::find(&synthetic(g.clone(), c), &g, &rules);
        let air: Vec<_> = z.iter().filter(|z| z.kind == ZoneKind::Airborne).collect();
        match sev {
            None => assert!(air.is_empty(), "{air:?}"),
            Some(s) => {
                assert_eq!(air.len(), 1);
                assert_eq!(air[0].severity, s);
                assert!((air[0].duration_s - steps as f64 * 0.002).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn a_tight_fast_bend_breaks_the_g_limits() {
    let r = simulate(&example("speed-slide"), &SimOptions::default());
    let k = kinds(&r);
    assert!(k.contains(&("g_limit", "Fail".into())), "{k:?}");
    assert!(!r.verdict.pass);
    assert!(
        r.verdict
            .reasons
            .iter()
            .any(|s| s.starts_with("g_limit at "))
    );
    // The zone sits in the 2.5 m bend, which starts 16 + 12·27° + 6 = 27.65 m
    // down the chute and is 3.93 m long.
    let gl = r.danger_zones.iter().find(|z| z.kind == "g_limit").unwrap();
    assert!(gl.from_m > 27.0 && gl.from_m < 31.6, "{gl:?}");
}

#[test]
fn an_open_section_in_a_fast_bend_ejects() {
    // A half-pipe open to 60° from the bottom, in a 4 m bend at about 9 m/s:
    // the rider needs about 64° of wall and goes over the rim.
    let d = design(json!({
        "tube_radius_m": 0.5, "friction": 0.08,
        "start": {"position_m": [0, 0, 10], "heading_deg": 0, "slope_deg": -25},
        "elements": [
            {"type": "straight", "length_m": 10},
            {"type": "bend", "bend_radius_m": 15, "angle_deg": 25, "turn_deg": 90},
            {"type": "bend", "bend_radius_m": 4, "angle_deg": 90, "turn_deg": 0, "open_angle_deg": 60},
            {"type": "straight", "length_m": 5}
        ]
    }));
    let r = simulate(&d, &SimOptions::default());
    assert_eq!(r.summary.outcome, "ejected");
    assert!(
        kinds(&r).contains(&("ejection", "Fail".into())),
        "{:?}",
        kinds(&r)
    );
    assert!(!r.verdict.pass);
    assert!(r.summary.exit_speed_mps.is_none());
    // The same bend closed keeps the rider in.
    let text = json!({
        "tube_radius_m": 0.5, "friction": 0.08,
        "start": {"position_m": [0, 0, 10], "heading_deg": 0, "slope_deg": -25},
        "elements": [
            {"type": "straight", "length_m": 10},
            {"type": "bend", "bend_radius_m": 15, "angle_deg": 25, "turn_deg": 90},
            {"type": "bend", "bend_radius_m": 4, "angle_deg": 90, "turn_deg": 0},
            {"type": "straight", "length_m": 5}
        ]
    });
    let r = simulate(&design(text), &SimOptions::default());
    assert_eq!(r.summary.outcome, "exited");
}

#[test]
fn a_flat_slide_stalls_the_rider() {
    // Dry: the full model's water would carry the rider down 2°.
    let d = design(json!({
        "tube_radius_m": 0.5, "friction": 0.08, "water_flow_lps": 0,
        "start": {"position_m": [0, 0, 100], "heading_deg": 0, "slope_deg": -2},
        "elements": [{"type": "straight", "length_m": 40}]
    }));
    let r = simulate(&d, &SimOptions::default());
    assert_eq!(r.summary.outcome, "stalled");
    let st = r
        .danger_zones
        .iter()
        .find(|z| z.kind == "stall")
        .expect("a stall zone");
    assert_eq!(format!("{:?}", st.severity), "Fail");
    // From 1 m/s on 2° with μ = 0.08 the rider stops after v0²/(2 g (f μ cos a
    // - sin a)) = 1/(2·9.81·0.0483) ≈ 1.06 m (f = 1.038).
    assert!(st.to_m > 0.9 && st.to_m < 1.25, "stopped at {}", st.to_m);
}

#[test]
fn a_steep_run_out_is_too_fast() {
    let r = simulate(&incline(-30.0, 30.0, 0.08), &SimOptions::default());
    assert!(r.summary.exit_speed_mps.unwrap() > 10.0);
    assert!(
        kinds(&r).contains(&("exit_speed", "Fail".into())),
        "{:?}",
        kinds(&r)
    );
}

#[test]
fn running_out_of_time_fails() {
    let r = simulate(&example("family-tube"), &opts(|o| o.max_time_s = 3.0));
    assert_eq!(r.summary.outcome, "time_limit");
    assert!(kinds(&r).contains(&("time_limit", "Fail".into())));
    assert!(!r.verdict.pass);
}

#[test]
fn a_gentle_slide_passes_with_no_zones() {
    let r = simulate(&incline(-8.0, 30.0, 0.08), &SimOptions::default());
    assert!(
        r.verdict.pass && r.danger_zones.is_empty(),
        "{:?}",
        kinds(&r)
    );
    assert_eq!(r.verdict.standard, "EN 1069-1");
}
