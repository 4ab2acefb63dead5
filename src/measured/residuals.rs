//! The calibration's least-squares problem (docs/measured.md,
//! "Calibration"): the parameters scaled by their priors and each run's
//! nuisance coordinates, the residuals a ride leaves against the recordings,
//! and the problem as argmin's cost function.

use super::Part;
use super::calibrate::{Param, Run, W_GATE, W_SPEED};
use super::filter::Filter;
use super::reference::{Prepared, Reference};
use crate::geometry::Axis;
use crate::rides::Rides;
use crate::sim::{Observer, RunError, SimOptions};
use argmin::core::CostFunction;
use nalgebra::{Rotation3, Vector3};

/// `p` at value `v` in `o` (factors relative to `base`).
pub(super) fn set(o: &mut SimOptions, p: Param, v: f64, base: &SimOptions) {
    match p {
        Param::Friction => o.friction = Some(v),
        Param::Air => o.rider.drag_area_m2 = base.rider.drag_area_m2 * v,
        Param::Water => o.rider.wetted_width_m = base.rider.wetted_width_m * v,
        Param::Damping => {
            o.rider.damping_ns_per_m2 = base.rider.damping_ns_per_m2 * v;
            if let (Some(fc), Some(b)) = (&mut o.rider.full_contact, &base.rider.full_contact) {
                fc.damping_ns_per_m2 = b.damping_ns_per_m2 * v;
            }
            if let (Some(i), Some(b)) = (&mut o.rider.inflated, &base.rider.inflated) {
                i.damping_s_per_m = b.damping_s_per_m * v;
            }
        }
    }
}

/// The least-squares problem: parameters scaled by their priors, then one
/// offset per run (in tenths of a second from the aligned one).
pub(super) struct Problem<'a> {
    pub axis: &'a Axis,
    /// The options each rider's rides start from, and each run's rider
    /// among them (the factors scale each rider's own values).
    pub bases: &'a [SimOptions],
    pub group_of: &'a [usize],
    pub filter: &'a Filter,
    pub params: Vec<Param>,
    pub priors: Vec<f64>,
    pub runs: &'a [Run<'a>],
    /// The grid of simulated times the G residuals are taken at.
    pub grid: Vec<f64>,
    /// Where each ride runs.
    pub rides: Rides<'a>,
    /// Rides run so far (one per rider at every evaluation).
    pub evaluations: std::cell::Cell<usize>,
    /// Hears the share of the evaluation budget used; `false` stops the fit.
    pub obs: std::cell::RefCell<&'a mut dyn Observer>,
    pub stopped: std::cell::Cell<bool>,
}

/// The evaluations a fit is expected to take at most, for progress.
const EXPECTED_EVALUATIONS: f64 = 1500.0;

pub(super) const OFFSET_SCALE_S: f64 = 0.1;
/// Nuisance coordinates per run: the clock offset, then a small rotation
/// (degrees about body x, y, z) on top of the tilt already found. A tilt
/// found from rest leaves the turn about gravity unseen and carries the
/// rest's noise, and a leftover pitch of the sensor reads as a steady force
/// along the chute, which the air and water factors would otherwise absorb.
pub(super) const PER_RUN: usize = 4;

/// A nuisance coordinate's simplex step and Jacobian step (`k` within the
/// run's block).
pub(super) fn nuisance_steps(k: usize) -> (f64, f64) {
    if k == 0 { (1.0, 0.05) } else { (0.5, 0.1) }
}

impl Problem<'_> {
    /// Rider `g`'s options at `x`.
    pub fn options(&self, x: &[f64], g: usize) -> SimOptions {
        let base = &self.bases[g];
        let mut o = base.clone();
        for (i, p) in self.params.iter().enumerate() {
            set(&mut o, *p, x[i] * self.priors[i], base);
        }
        o
    }

    pub fn in_bounds(&self, x: &[f64]) -> bool {
        self.params.iter().enumerate().all(|(i, p)| {
            let v = x[i] * self.priors[i];
            match p {
                Param::Friction => v > 0.0 && v <= crate::geometry::limits::MAX_FRICTION,
                _ => (0.05..=5.0).contains(&v),
            }
        })
    }

    /// The residuals at `x` (every rider ridden once), or `None` where a
    /// ride cannot be run.
    pub fn residuals(&self, x: &[f64]) -> Option<Vec<f64>> {
        let mut references = Vec::with_capacity(self.bases.len());
        for g in 0..self.bases.len() {
            references.push(self.ride(x, g)?);
        }
        let np = self.params.len();
        let mut out = Vec::new();
        for (j, run) in self.runs.iter().enumerate() {
            let b = np + PER_RUN * j;
            let offset = run.offset_s + x[b] * OFFSET_SCALE_S;
            let turn = turn_of(&x[b + 1..b + 4]);
            let r = &references[self.group_of[j]];
            residuals_of(run.meas, r, offset, &turn, &self.grid, &mut out);
        }
        Some(out)
    }

    /// Rider `g`'s ride at `x`, counted; `None` where it cannot be run or
    /// the observer stopped the fit.
    fn ride(&self, x: &[f64], g: usize) -> Option<Reference> {
        let n = self.evaluations.get() + 1;
        self.evaluations.set(n);
        let per = self.bases.len().max(1) as f64;
        let done = (n as f64 / per / EXPECTED_EVALUATIONS).min(1.0);
        let mut obs = self.obs.borrow_mut();
        if self.stopped.get() || !obs.progress(done) {
            self.stopped.set(true);
            return None;
        }
        let o = self.options(x, g);
        // The ride asks the observer as it goes (its progress held at the
        // evaluations'), so a long ride stops when the job does.
        let mut ride = Part {
            obs: &mut **obs,
            from: done,
            span: 0.0,
        };
        match self
            .rides
            .one(|| Reference::simulate_observed(self.axis, &o, self.filter, &mut ride))
        {
            Ok(r) => Some(r),
            Err(RunError::Interrupted) => {
                self.stopped.set(true);
                None
            }
            Err(RunError::Input(_)) => None,
        }
    }
}

/// One run's residuals against `r` at clock offset `offset`, no turn on
/// top of its tilt: as the fit weighs them.
pub(super) fn residuals_at(meas: &Prepared, r: &Reference, offset: f64, grid: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    residuals_of(meas, r, offset, &Rotation3::identity(), grid, &mut out);
    out
}

/// Appends one run's residuals at clock offset `offset`: G components on
/// `grid` (0 where the recording does not reach), speed, gate times.
fn residuals_of(
    meas: &Prepared,
    r: &Reference,
    offset: f64,
    turn: &Rotation3<f64>,
    grid: &[f64],
    out: &mut Vec<f64>,
) {
    let (t0, t1) = (meas.t0_s, meas.t_end_s());
    for &tau in grid {
        let t = offset + tau;
        let inside = t >= t0 && t <= t1;
        let m = turn * Vector3::new(meas.at(0, t), meas.at(1, t), meas.at(2, t));
        for c in 0..3 {
            out.push(if inside { m[c] - r.at(c, tau) } else { 0.0 });
        }
        if meas.speed_mps.is_some() {
            out.push(if inside {
                W_SPEED * (meas.speed_at(t).unwrap_or(0.0) - r.speed_at(tau))
            } else {
                0.0
            });
        }
    }
    for g in &meas.gates {
        let sim = r.time_at_s(g.s_m).unwrap_or(r.end_t_s + 10.0);
        out.push(W_GATE * ((g.t_s - offset) - sim));
    }
}

/// The problem as argmin's cost function (half the sum of squares).
pub(super) struct Cost<'p, 'a>(pub &'p Problem<'a>);

impl CostFunction for Cost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        // Never an error: argmin's Nelder-Mead unwraps the costs of its first
        // simplex (an error there is a panic). Once stopped, every cost is
        // the worst at once (no ride), the solver's remaining iterations
        // cost nothing, and the fit reports the stop.
        if self.0.stopped.get() || !self.0.in_bounds(x) {
            return Ok(f64::MAX / 4.0);
        }
        Ok(match self.0.residuals(x) {
            Some(r) => 0.5 * r.iter().map(|v| v * v).sum::<f64>(),
            None => f64::MAX / 4.0,
        })
    }
}

/// The small rotation of a run's nuisance angles (degrees).
fn turn_of(deg: &[f64]) -> Rotation3<f64> {
    Rotation3::from_scaled_axis(Vector3::new(deg[0], deg[1], deg[2]) * 1f64.to_radians())
}

/// Which residuals are G components, in the order [`residuals_of`] writes them.
fn g_mask(runs: &[Run<'_>], grid: &[f64]) -> Vec<bool> {
    let mut m = Vec::new();
    for run in runs {
        for _ in grid {
            m.extend([true; 3]);
            if run.meas.speed_mps.is_some() {
                m.push(false);
            }
        }
        m.extend(run.meas.gates.iter().map(|_| false));
    }
    m
}

/// The RMS of the G components' residuals inside the recordings (g).
pub(super) fn rms_g(p: &Problem<'_>, r: &[f64]) -> f64 {
    let mask = g_mask(p.runs, &p.grid);
    let g: Vec<f64> = r
        .iter()
        .zip(&mask)
        .filter(|(v, m)| **m && **v != 0.0)
        .map(|(v, _)| *v)
        .collect();
    (g.iter().map(|v| v * v).sum::<f64>() / g.len().max(1) as f64).sqrt()
}
