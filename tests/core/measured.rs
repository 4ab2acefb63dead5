//! Measured runs made by the simulator (issue 15, point 7): a ride with a
//! known friction resampled at a logger's rate, with noise, a clock offset
//! and a mount tilt, then read, aligned, compared and calibrated against.

use super::support::example;
use slidecheck::measured::synth::{self, Spec};
use slidecheck::measured::{self, CompareOptions, ImportOptions};
use slidecheck::ride::RideOptions;
use slidecheck::sim::{NoObserver, SimOptions};

/// The design every synthetic run here rides: the family tube, short.
const DESIGN: &str = "family-short";

/// A recording of the design ridden at `friction`, as `spec` says.
fn recording(friction: f64, spec: &Spec) -> String {
    let d = example(DESIGN);
    let mut o = SimOptions::default();
    o.friction = Some(friction);
    o.sample_interval_s = o.dt_s;
    let axis = d.axis_for(true);
    let ride = slidecheck::sim::run(&axis, &o, &mut NoObserver).unwrap();
    synth::recording(&ride, spec)
}

#[test]
fn a_run_at_the_design_friction_matches_its_simulation() {
    let spec = Spec {
        offset_s: 3.37,
        noise_g: 0.05,
        tilt_deg: 6.0,
        ..Spec::default()
    };
    let text = recording(0.08, &spec);
    let run = measured::import::read(&text, &ImportOptions::default()).unwrap();
    let d = example(DESIGN);
    let c = measured::compare(
        &d,
        &RideOptions::new(SimOptions::default()),
        &run,
        &CompareOptions::default(),
    )
    .unwrap()
    .comparison;
    println!("{}", serde_json::to_string_pretty(&serde_json::json!({
        "alignment": c.alignment, "tilt": c.tilt, "misfit": c.misfit, "measured": c.measured.verdict, "sim": c.simulated})).unwrap());
    assert!(
        (c.alignment.offset_s - 3.37).abs() < 0.02,
        "{:?}",
        c.alignment
    );
    assert!((c.tilt.angle_deg - 6.0).abs() < 0.5, "{:?}", c.tilt);
}
