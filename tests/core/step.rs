//! The full model's adaptive step against its fixed 2 ms step, on every
//! example design and every real slide of the validation set, each ridden
//! by its own rider: the same outcome, and the ride's figures within the
//! bounds below, in a quarter or fewer of the steps. Run with `--nocapture`
//! for the table docs/model.md ("The time step") gives.
//!
//! The bounds are the accuracy the adaptive step promises, not its
//! measured error (0.15 % at most, in the table): a change that doubled the
//! error would still pass, one that broke the control would not.

use serde_json::Value;
use slidecheck::geometry::Design;
use slidecheck::ride::{self, RideOptions};
use slidecheck::rider::Rider;
use slidecheck::sim::options::Model;
use slidecheck::sim::{NoObserver, SimOptions};

/// Relative bounds on the exit speed and the ride time, and on the peak of
/// the filtered G (a peak is sharper than an average and moves more).
const SPEED_TIME_BOUND: f64 = 0.005;
const PEAK_G_BOUND: f64 = 0.01;
/// The airborne time may differ by this much (s): two recorded steps at each
/// end of a flight.
const AIRBORNE_BOUND_S: f64 = 0.02;

/// The designs: every example (the adult), and every real slide with the
/// rider its validation figures name.
fn cases() -> Vec<(String, Design, &'static str)> {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut out = Vec::new();
    for (dir, riders) in [("examples/designs", false), ("examples/real", true)] {
        let mut files: Vec<_> = std::fs::read_dir(format!("{root}/{dir}"))
            .expect("examples")
            .map(|e| e.expect("entry").path())
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        files.sort();
        for path in files {
            let v: Value =
                serde_json::from_str(&std::fs::read_to_string(&path).expect("read")).expect("json");
            let d = Design::from_json(&v).unwrap_or_else(|e| panic!("{path:?}: {e}"));
            let rider = if riders {
                let name = v["metadata"]["validation"]["rider"]
                    .as_str()
                    .unwrap_or("adult");
                slidecheck::rider::PRESETS
                    .iter()
                    .copied()
                    .find(|p| *p == name)
                    .unwrap_or("adult")
            } else {
                "adult"
            };
            let name = path
                .file_stem()
                .map_or(String::new(), |s| s.to_string_lossy().into());
            out.push((name, d, rider));
        }
    }
    out
}

#[test]
fn the_adaptive_step_rides_as_the_fixed_step_does_in_a_quarter_of_the_steps() {
    let cases = cases();
    assert!(cases.len() >= 20, "{} designs", cases.len());
    println!(
        "| design | rider | outcome | steps fixed | adaptive | exit speed | ride time | peak G (5 Hz) | airborne (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let (mut fixed_steps, mut adaptive_steps) = (0usize, 0usize);
    for (name, d, rider) in &cases {
        let ride_with = |fixed: bool| {
            let o = SimOptions {
                model: Model::Full,
                rider: Rider::preset(rider).expect("a preset"),
                max_time_s: 600.0,
                fixed_step: fixed,
                ..SimOptions::default()
            };
            ride::run(d, &RideOptions::new(o), &mut NoObserver)
                .unwrap_or_else(|e| panic!("{name}: {e}"))
                .1
                .summary
        };
        let (f, a) = (ride_with(true), ride_with(false));
        assert_eq!(f.outcome, a.outcome, "{name}: the same end");
        assert_eq!(f.step, "fixed");
        assert_eq!(a.step, "adaptive");
        assert_eq!(f.integration_steps, f.steps, "{name}: one step per record");
        let rel = |x: f64, y: f64| (y - x) / x;
        let speed = match (f.exit_speed_mps, a.exit_speed_mps) {
            (Some(x), Some(y)) => rel(x, y),
            _ => 0.0,
        };
        let time = rel(f.ride_time_s, a.ride_time_s);
        let g = rel(f.max_g, a.max_g);
        let air = a.airborne_time_s - f.airborne_time_s;
        println!(
            "| {name} | {rider} | {} | {} | {} | {:+.3} % | {:+.3} % | {:+.3} % | {air:+.3} |",
            f.outcome,
            f.integration_steps,
            a.integration_steps,
            speed * 100.0,
            time * 100.0,
            g * 100.0
        );
        assert!(
            speed.abs() < SPEED_TIME_BOUND,
            "{name}: exit speed {speed:+.4}"
        );
        if f.outcome == "exited" {
            assert!(
                time.abs() < SPEED_TIME_BOUND,
                "{name}: ride time {time:+.4}"
            );
        }
        assert!(g.abs() < PEAK_G_BOUND, "{name}: peak G {g:+.4}");
        assert!(
            air.abs() <= AIRBORNE_BOUND_S,
            "{name}: airborne {air:+.3} s"
        );
        assert!(
            a.integration_steps * 5 <= f.integration_steps * 2,
            "{name}: {} adaptive steps against {} fixed",
            a.integration_steps,
            f.integration_steps
        );
        fixed_steps += f.integration_steps;
        adaptive_steps += a.integration_steps;
    }
    println!("all: {fixed_steps} fixed steps, {adaptive_steps} adaptive");
    assert!(
        adaptive_steps * 4 <= fixed_steps,
        "{adaptive_steps} adaptive steps against {fixed_steps} fixed: not a quarter"
    );
}
