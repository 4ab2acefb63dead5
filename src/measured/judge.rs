//! The measurement judged by the rule set the design is judged by
//! (docs/measured.md, "The verdict on the measurement"): the measured run,
//! placed on the chute by its alignment, becomes a ride (one step per
//! sample, its G what the sensor read) and goes through `safety` as any
//! simulated ride does.

use super::align::TimeMap;
use super::filter::{Filter, FilterKind};
use super::reference::{MAG, Prepared, Reference};
use super::span::Span;
use crate::ride::{RideOptions, ZoneOut};
use crate::safety::{RuleBook, Verdict, zones};
use crate::sim::series::Steps;
use crate::sim::{Outcome, Ride, Series, SimOptions};
use serde::Serialize;

/// Filtered |G| below this (g) counts as no contact: a sensor in free fall
/// reads about 0.
pub const AIRBORNE_G: f64 = 0.2;

/// What the measurement's verdict is: the rule set's pass or fail, or
/// neither when the recording cannot be of the design
/// (set by the comparison use case).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Pass,
    Fail,
    Inconclusive,
}

/// The measurement's verdict and zones.
#[derive(Debug, Clone, Serialize)]
pub struct MeasuredVerdict {
    /// `pass`, `fail` or `inconclusive` (then `verdict.pass` is false and
    /// `verdict.warnings` says why).
    pub status: Status,
    pub verdict: Verdict,
    pub danger_zones: Vec<ZoneOut>,
    /// The filter G was judged after.
    pub filter: Filter,
    /// Rules the measurement cannot be judged by, and why.
    pub not_judged: Vec<String>,
    /// Highest filtered |G| of the measurement and where (g, m).
    pub max_g: f64,
    pub max_g_at_m: f64,
    /// The measured exit speed, where the recording has one (m/s).
    pub exit_speed_mps: Option<f64>,
    /// The share of the measured ride judged ([`Span::coverage`]); below 1
    /// `span.not_covered` and `verdict.warnings` say which part was not.
    pub coverage: f64,
    /// The measured ride judged: where it starts and ends, and how each
    /// end was found.
    pub span: Span,
}

/// The measured run as a ride: the samples of the measured ride `span`
/// (from the rest before the start to the rider's stop, as far as the
/// recording goes), each at the chute position the simulated rider had then
/// as aligned (the start before the simulated start, the end after the
/// simulated end).
pub fn measured_ride(meas: &Prepared, reference: &Reference, map: &TimeMap, span: &Span) -> Ride {
    let index = |t: f64| (t - meas.t0_s) / meas.dt_s;
    let first = index(span.from_t_s).ceil().max(0.0) as usize;
    let last = (index(span.to_t_s).floor().max(0.0) as usize).min(meas.len() - 1);
    let first = first.min(last);
    let inverse = TimeMap {
        knots: map.knots.iter().map(|&(a, b)| (b, a)).collect(),
    };
    let n = last - first + 1;
    let mut steps = Steps::with_capacity(n);
    let mut series = Series::with_capacity(n, false);
    for i in first..=last {
        let t = meas.t0_s + i as f64 * meas.dt_s;
        let tau = inverse.logger_t(t);
        let s = reference.s_at(tau);
        let r = meas.raw[i];
        let g = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        let contacts = u8::from(meas.g[MAG][i] >= AIRBORNE_G);
        steps.push(s, g, contacts);
        let speed = meas.speed_at(t).unwrap_or_else(|| reference.speed_at(tau));
        push_sample(
            &mut series,
            (i - first) as f64 * meas.dt_s,
            s,
            speed,
            r,
            contacts,
        );
    }
    let max_speed = series.speed_mps.iter().copied().fold(0.0, f64::max);
    // The exit speed where the simulated rider leaves the chute, as aligned.
    let end = map.logger_t(reference.end_t_s).min(meas.t_end_s());
    let exit_speed = meas.speed_at(end);
    Ride {
        outcome: Outcome::Exited,
        end_t_s: (n - 1) as f64 * meas.dt_s,
        end_s_m: steps.s_m[n - 1],
        exit_speed_mps: exit_speed.or_else(|| gate_exit_speed(meas, reference)),
        max_speed_mps: max_speed,
        dt_s: meas.dt_s,
        // Measured, not integrated.
        integration_steps: 0,
        steps,
        series,
        ejection: None,
        stall: None,
        slide_length_m: reference.ride.slide_length_m,
        drop_m: reference.ride.drop_m,
        energy: None,
    }
}

/// One sample of the measured ride on `series`: what the sensor read, the
/// attitude unknown (0).
fn push_sample(series: &mut Series, t: f64, s: f64, speed: f64, r: [f64; 3], contacts: u8) {
    series.t_s.push(t);
    series.s_m.push(s);
    series.speed_mps.push(speed);
    series
        .g
        .push((r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt());
    series.contacts.push(contacts);
    series.gx.push(r[0]);
    series.gy.push(r[1]);
    series.gz.push(r[2]);
    for v in [
        &mut series.x_m,
        &mut series.y_m,
        &mut series.z_m,
        &mut series.roll_deg,
        &mut series.pitch_deg,
        &mut series.yaw_deg,
        &mut series.wall_angle_deg,
        &mut series.body_tilt_deg,
    ] {
        v.push(0.0);
    }
}

/// The mean speed between the last two gates, if the last is at the end.
fn gate_exit_speed(meas: &Prepared, reference: &Reference) -> Option<f64> {
    let n = meas.gates.len();
    if n < 2 {
        return None;
    }
    let (a, b) = (meas.gates[n - 2], meas.gates[n - 1]);
    ((b.s_m - reference.end_s_m).abs() <= 0.5).then(|| (b.s_m - a.s_m) / (b.t_s - a.t_s))
}

/// Judges the measured run by `options`' rule set after `filter`.
pub fn judge_measured(
    meas: &Prepared,
    reference: &Reference,
    map: &TimeMap,
    options: &RideOptions,
    filter: &Filter,
) -> MeasuredVerdict {
    let span = Span::of(meas, reference, map);
    let ride = measured_ride(meas, reference, map, &span);
    let opts = SimOptions {
        g_filter_hz: filter.cutoff_hz,
        sample_interval_s: ride.dt_s,
        ..options.sim.clone()
    };
    let book = &options.rules.book;
    let (g_filtered, zones, verdict) = match (book, filter.kind) {
        (RuleBook::Limits(rules), FilterKind::Butterworth4) => {
            let gf = filter.apply(&ride.steps.g, 1.0 / ride.dt_s);
            let z = zones::find(&ride, &gf, rules);
            let v = Verdict::from_zones(&z, rules);
            (gf, z, v)
        }
        _ => {
            let j = book.judge(&ride, &opts);
            (j.g_filtered, j.zones, j.verdict)
        }
    };
    let (i, max_g) = g_filtered
        .iter()
        .enumerate()
        .fold((0, f64::MIN), |m, (i, &g)| if g > m.1 { (i, g) } else { m });
    let mut not_judged = vec![
        "rollover: a recording of acceleration alone does not give the body's attitude in the chute"
            .to_string(),
        "ejection and stall: the chute position comes from the alignment, not from the recording"
            .to_string(),
    ];
    if matches!(book, RuleBook::BodyAxes(_)) && filter.kind == FilterKind::Butterworth4 {
        not_judged.push(
            "the body-axis envelopes filter each component as the rule set says (zero phase), not with butterworth4"
                .into(),
        );
    }
    if ride.exit_speed_mps.is_none() {
        not_judged.push(
            "exit speed: the recording has no speed column and no gate pair at the end".into(),
        );
    }
    let mut verdict = verdict;
    if span.coverage < 1.0 {
        verdict.warnings.extend(span.not_covered.iter().cloned());
    }
    MeasuredVerdict {
        status: if verdict.pass {
            Status::Pass
        } else {
            Status::Fail
        },
        coverage: span.coverage,
        span,
        max_g,
        max_g_at_m: ride.steps.s_m[i],
        exit_speed_mps: ride.exit_speed_mps,
        verdict,
        danger_zones: zones.iter().map(ZoneOut::from).collect(),
        filter: *filter,
        not_judged,
    }
}
