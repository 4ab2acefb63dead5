//! The two sides of a comparison, filtered alike: the simulated ride on a
//! fixed time grid ([`Reference`]), and the measured run on the logger's
//! grid ([`Prepared`]), each as gx, gy, gz and |G| (g, body frame).

use super::align::on_grid;
use super::axes::Tilt;
use super::filter::Filter;
use super::import::{Gate, MeasuredRun};
use super::interp;
use crate::geometry::Axis;
use crate::sim::body::RiderConsts;
use crate::sim::rest::rest_pose;
use crate::sim::{self, NoObserver, Observer, Ride, RunError, SimOptions};

/// The comparison grid's step (s): 20 samples per period of a 5 Hz cut-off.
pub const GRID_S: f64 = 0.01;
/// Index of |G| among the four signals (gx, gy, gz, |G|).
pub const MAG: usize = 3;
/// The signals' names, in order.
pub const SIGNALS: [&str; 4] = ["gx", "gy", "gz", "g"];

/// The simulated ride, its signals filtered and put on the grid.
#[derive(Debug, Clone)]
pub struct Reference {
    pub ride: Ride,
    pub grid_s: f64,
    /// Grid times from the start to the end of the ride (s).
    pub t_s: Vec<f64>,
    pub s_m: Vec<f64>,
    pub speed_mps: Vec<f64>,
    /// gx, gy, gz, |G| filtered (g).
    pub g: [Vec<f64>; 4],
    /// What a sensor on the rider reads at rest in the start pose, before
    /// the push-off: 1 g straight up, in the body frame (g).
    pub rest: [f64; 3],
    pub end_t_s: f64,
    pub end_s_m: f64,
    /// Time of every integration step, and the farthest chute position
    /// reached by then (never decreasing), for finding when the rider first
    /// passes a point by bisection.
    step_t: Vec<f64>,
    reach_m: Vec<f64>,
}

impl Reference {
    /// Rides `opts` down `axis` with the series at every step, and filters
    /// it with `filter`.
    pub fn simulate(
        axis: &Axis,
        opts: &SimOptions,
        filter: &Filter,
    ) -> Result<Reference, RunError> {
        Reference::simulate_observed(axis, opts, filter, &mut NoObserver)
    }

    /// [`Reference::simulate`] with `obs` watching the ride (and able to
    /// stop it).
    pub fn simulate_observed(
        axis: &Axis,
        opts: &SimOptions,
        filter: &Filter,
        obs: &mut dyn Observer,
    ) -> Result<Reference, RunError> {
        let mut o = opts.clone();
        o.sample_interval_s = o.dt_s.max(o.max_time_s / sim::options::MAX_SAMPLES);
        let ride = sim::run(axis, &o, obs)?;
        let mut r = Reference::of(ride, filter);
        r.rest = rest_reading(axis, &o)?;
        Ok(r)
    }

    /// `ride` (its series sampled at `dt_s` or near it) filtered and gridded;
    /// `rest` is the first sample's G until set.
    pub fn of(ride: Ride, filter: &Filter) -> Reference {
        let ser = &ride.series;
        let fs = 1.0 / (ser.t_s.get(1).copied().unwrap_or(ride.dt_s) - ser.t_s[0]).max(1e-6);
        let filtered = [&ser.gx, &ser.gy, &ser.gz, &ser.g].map(|v| filter.apply(v, fs));
        let end = ride.end_t_s;
        let n = (end / GRID_S).floor() as usize + 1;
        let t_s: Vec<f64> = (0..n).map(|k| k as f64 * GRID_S).collect();
        let at = |v: &[f64]| -> Vec<f64> { t_s.iter().map(|&t| interp(&ser.t_s, v, t)).collect() };
        let g = [0, 1, 2, 3].map(|c| at(&filtered[c]));
        let s_m = at(&ser.s_m);
        let speed_mps = at(&ser.speed_mps);
        let rest = [ser.gx[0], ser.gy[0], ser.gz[0]];
        let step_t: Vec<f64> = (0..ride.steps.len())
            .map(|i| i as f64 * ride.dt_s)
            .collect();
        let reach_m: Vec<f64> = ride
            .steps
            .s_m
            .iter()
            .scan(f64::NEG_INFINITY, |m, &s| {
                *m = m.max(s);
                Some(*m)
            })
            .collect();
        Reference {
            end_s_m: ride.end_s_m,
            end_t_s: end,
            grid_s: GRID_S,
            t_s,
            s_m,
            speed_mps,
            g,
            rest,
            step_t,
            reach_m,
            ride,
        }
    }

    /// When the rider first reaches chute position `s` (s), if it does:
    /// O(log n), so that every gate of a long log costs little.
    pub fn time_at_s(&self, s: f64) -> Option<f64> {
        let ss = &self.ride.steps.s_m;
        if s <= ss[0] {
            return Some(0.0);
        }
        // The first step at or beyond `s` is the first whose farthest reach
        // is (the reach rises exactly where a step goes farther).
        let j = self.reach_m.partition_point(|&x| x < s);
        if j >= ss.len() {
            return None;
        }
        let (a, b) = (ss[j - 1], ss[j]);
        let lam = if b > a { (s - a) / (b - a) } else { 0.0 };
        Some(self.step_t[j - 1] + lam * (self.step_t[j] - self.step_t[j - 1]))
    }

    /// Chute position at simulated time `tau` (m), held at the ends.
    pub fn s_at(&self, tau: f64) -> f64 {
        on_grid(&self.ride.steps.s_m, 0.0, self.ride.dt_s, tau)
    }

    /// Speed at simulated time `tau` (m/s).
    pub fn speed_at(&self, tau: f64) -> f64 {
        on_grid(&self.speed_mps, 0.0, self.grid_s, tau)
    }

    /// Signal `c` at simulated time `tau`.
    pub fn at(&self, c: usize, tau: f64) -> f64 {
        on_grid(&self.g[c], 0.0, self.grid_s, tau)
    }
}

/// What a sensor on the rider reads at rest in the start pose of `opts`:
/// the world's up in the body frame (g).
pub fn rest_reading(axis: &Axis, opts: &SimOptions) -> Result<[f64; 3], RunError> {
    let rc = RiderConsts::for_options(opts);
    let rest = rest_pose(axis, &rc, opts.start_s_m, opts.start_speed_mps)?;
    Ok(rest
        .body
        .rot
        .inverse_transform_vector(&nalgebra::Vector3::z())
        .into())
}

/// The measured run filtered, on the logger's grid, tilt taken out.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub t0_s: f64,
    pub dt_s: f64,
    /// gx, gy, gz, |G| filtered (g).
    pub g: [Vec<f64>; 4],
    /// The readings unfiltered (g, body frame).
    pub raw: Vec<[f64; 3]>,
    pub speed_mps: Option<Vec<f64>>,
    pub gates: Vec<Gate>,
}

impl Prepared {
    pub fn new(run: &MeasuredRun, filter: &Filter) -> Prepared {
        let comp = |k: usize| run.acc_g.iter().map(|a| a[k]).collect::<Vec<f64>>();
        let fs = run.rate_hz;
        let g = [
            filter.apply(&comp(0), fs),
            filter.apply(&comp(1), fs),
            filter.apply(&comp(2), fs),
            filter.apply(&run.magnitude_g(), fs),
        ];
        Prepared {
            t0_s: run.t0_s,
            dt_s: run.dt_s(),
            g,
            raw: run.acc_g.clone(),
            speed_mps: run.speed_mps.clone(),
            gates: run.gates.clone(),
        }
    }

    /// The same run turned by `tilt` (|G| unchanged; the filter is linear,
    /// so filtering and turning commute).
    #[must_use]
    pub fn with_tilt(&self, tilt: &Tilt) -> Prepared {
        let mut p = self.clone();
        for (i, r) in p.raw.iter_mut().enumerate() {
            *r = tilt.apply(*r);
            let f = tilt.apply([self.g[0][i], self.g[1][i], self.g[2][i]]);
            for (k, v) in f.into_iter().enumerate() {
                p.g[k][i] = v;
            }
        }
        p
    }

    pub fn len(&self) -> usize {
        self.raw.len()
    }

    pub fn is_empty(&self) -> bool {
        self.raw.is_empty()
    }

    pub fn t_end_s(&self) -> f64 {
        self.t0_s + (self.len().saturating_sub(1)) as f64 * self.dt_s
    }

    /// Signal `c` at logger time `t`.
    pub fn at(&self, c: usize, t: f64) -> f64 {
        on_grid(&self.g[c], self.t0_s, self.dt_s, t)
    }

    pub fn speed_at(&self, t: f64) -> Option<f64> {
        self.speed_mps
            .as_ref()
            .map(|v| on_grid(v, self.t0_s, self.dt_s, t))
    }

    /// The mean reading and the spread of filtered |G| over `[t0, t0 + len]`.
    pub fn rest(&self, len_s: f64) -> ([f64; 3], f64) {
        let n = ((len_s / self.dt_s) as usize).clamp(1, self.len());
        let mut m = [0.0; 3];
        for r in &self.raw[..n] {
            for k in 0..3 {
                m[k] += r[k] / n as f64;
            }
        }
        let mag = &self.g[MAG][..n];
        let mean = mag.iter().sum::<f64>() / n as f64;
        let sd = (mag.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        (m, sd)
    }
}
