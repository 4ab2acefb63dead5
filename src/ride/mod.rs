//! One ride, the `simulate` use case, for the command line and the service
//! alike: the request (`{"design": {..}, "options": {..}}`) read once, the
//! rider sent down the design, the ride judged by the chosen rule set, and the
//! result document.

/// The request and its options.
pub mod request;
/// The result document.
pub mod result;

pub use request::{RideOptions, RideRequest};
pub use result::{SeriesOut, SimulationResult, Summary, ZoneOut, round_to};

use crate::geometry::Design;
use crate::sim::{self, Observer, Ride, RunError, Series};

/// Rides `options.sim.rider` down `design` and judges the ride by
/// `options.rules`; the series keeps `g_filtered` and its rate of change
/// (`jerk_g_per_s`) sampled like the rest.
/// `obs` hears the fraction of the chute covered and may stop the ride.
pub fn run(
    design: &Design,
    options: &RideOptions,
    obs: &mut dyn Observer,
) -> Result<(Ride, SimulationResult), RunError> {
    let opts = &options.sim;
    let axis = design.axis_for(opts.model == sim::options::Model::Full);
    let mut ride = sim::run(&axis, opts, obs)?;
    let judged = options.rules.book.judge(&ride, opts);
    let jerk = crate::safety::jerk::rate(&judged.g_filtered, ride.dt_s);
    fill_filtered(&mut ride.series, &judged.g_filtered, &jerk, ride.dt_s);
    let result = SimulationResult {
        model_revision: crate::revision::MODEL_REVISION,
        summary: result::summarise(&ride, &judged.g_filtered, &jerk, opts),
        verdict: judged.verdict,
        rule_set: options.rules.book.info(options.rules.overrides.clone()),
        danger_zones: judged
            .zones
            .iter()
            .map(|z| {
                let mut out = ZoneOut::from(z);
                out.locate(design);
                out
            })
            .collect(),
        points_fit: design.points_fit.clone(),
        series: Some(SeriesOut(ride.series.clone())),
    };
    Ok((ride, result))
}

/// Samples the per-step filtered G and its rate of change at the series'
/// times (linear interpolation).
fn fill_filtered(series: &mut Series, gf: &[f64], jerk: &[f64], dt: f64) {
    series.g_filtered.clear();
    series.jerk_g_per_s.clear();
    let last = gf.len().saturating_sub(1);
    for &t in &series.t_s {
        let x = t / dt;
        let i = (x.floor() as usize).min(last);
        let j = (i + 1).min(last);
        let lam = (x - i as f64).clamp(0.0, 1.0);
        series.g_filtered.push(gf[i] + (gf[j] - gf[i]) * lam);
        series
            .jerk_g_per_s
            .push(jerk[i] + (jerk[j] - jerk[i]) * lam);
    }
}
