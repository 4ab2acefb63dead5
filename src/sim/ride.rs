//! The ride loop: start at rest at `start_s_m`, step until the rider exits,
//! stalls, is ejected over a rim or time runs out, recording every step and
//! sampling the series at a fixed interval.

use super::body::{Body, RiderConsts};
use super::integrator::Simulator;
use super::options::{Model, SimOptions};
use super::rest::rest_pose;
use super::series::{FullSnap, Series, Snapshot, Steps};
use super::water::{Water, default_flow_lps};
use crate::geometry::{Axis, AxisPoint};
use crate::input::InputError;
use serde::Serialize;

/// How a ride ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The centre of mass passed the end of the axis.
    Exited,
    /// No forward progress of 0.1 m in 2 s: stopped, or rocking in a dip.
    Stalled,
    /// The centre of mass left an open section over its rim.
    Ejected,
    /// `max_time_s` was reached.
    TimeLimit,
    /// The rider went through a closed wall or the state stopped being finite:
    /// the contact model is outside its range. Never seen in tests; a failure.
    Diverged,
}

impl Outcome {
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Exited => "exited",
            Outcome::Stalled => "stalled",
            Outcome::Ejected => "ejected",
            Outcome::TimeLimit => "time_limit",
            Outcome::Diverged => "diverged",
        }
    }
}

/// A stretch of the ride in time and chute length.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stretch {
    pub t_from_s: f64,
    pub t_to_s: f64,
    pub from_m: f64,
    pub to_m: f64,
}

/// Everything one ride produced.
#[derive(Debug, Clone)]
pub struct Ride {
    pub outcome: Outcome,
    /// When the ride ended (s): at the exit, interpolated between steps.
    pub end_t_s: f64,
    /// Chute position of the centre of mass at the end (m).
    pub end_s_m: f64,
    pub exit_speed_mps: Option<f64>,
    pub max_speed_mps: f64,
    pub dt_s: f64,
    /// The integrator's steps (in the seed model and with a fixed step, one
    /// per recorded step; with the adaptive step, fewer).
    pub integration_steps: usize,
    pub steps: Steps,
    pub series: Series,
    /// From the centre of mass rising above the rim to leaving the section.
    pub ejection: Option<Stretch>,
    /// From the last real progress to the stall.
    pub stall: Option<Stretch>,
    pub slide_length_m: f64,
    pub drop_m: f64,
    /// The full model's energy budget: the start's kinetic energy (J) and the
    /// budget at the last step; `None` in the seed model.
    pub energy: Option<(f64, FullSnap)>,
}

/// Asked now and then how the ride is going; answer `false` to stop it.
pub trait Observer {
    /// `fraction`: the farthest chute position reached over the slide length.
    fn progress(&mut self, fraction: f64) -> bool;
}

/// An observer that passes on `from + share * fraction`: one part of a run
/// that holds several (a diff's two checks, a check's hints).
pub struct Share<'a> {
    inner: &'a mut dyn Observer,
    from: f64,
    share: f64,
}

impl<'a> Share<'a> {
    pub fn new(inner: &'a mut dyn Observer, from: f64, share: f64) -> Share<'a> {
        Share { inner, from, share }
    }
}

impl Observer for Share<'_> {
    fn progress(&mut self, fraction: f64) -> bool {
        self.inner.progress(self.from + self.share * fraction)
    }
}

/// An observer that never stops a ride.
pub struct NoObserver;

impl Observer for NoObserver {
    fn progress(&mut self, _fraction: f64) -> bool {
        true
    }
}

/// Why a run (a ride, a check, a comparison) did not produce a result: the
/// one error of every use case that rides.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The options do not fit this design (paths from where the caller
    /// read them).
    #[error("{0}")]
    Input(#[from] InputError),
    /// The observer asked to stop.
    #[error("the run was interrupted")]
    Interrupted,
}

/// Steps between observer calls.
const OBSERVE_EVERY: usize = 512;

/// Rides `opts.rider` down `axis`: from rest at `start_s_m`, one step at a
/// time, each recorded (and the series sampled), until one of the ends in
/// [`Watch::ended`] or `max_time_s`.
pub fn run(axis: &Axis, opts: &SimOptions, obs: &mut dyn Observer) -> Result<Ride, RunError> {
    run_recording(axis, opts, obs, Recording::ALL)
}

/// What a ride's series records besides the motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Recording {
    /// The full model's water and energy budget at every sample (the
    /// series' `water_*`, `energy_*` and `loss_*` columns). A check reads
    /// them from one case only; without them a sample costs a water lookup
    /// and the rider's kinetic energy less. Nothing else of the ride
    /// changes, the summary's energy included.
    pub energy_series: bool,
}

impl Recording {
    /// Everything.
    pub const ALL: Recording = Recording {
        energy_series: true,
    };
}

/// [`run`], recording what `recording` asks for.
pub fn run_recording(
    axis: &Axis,
    opts: &SimOptions,
    obs: &mut dyn Observer,
    recording: Recording,
) -> Result<Ride, RunError> {
    opts.validate()?;
    opts.validate_for(axis)?;
    let rc = RiderConsts::for_options(opts);
    let rest = rest_pose(axis, &rc, opts.start_s_m, opts.start_speed_mps)?;
    let dt = opts.dt_s;
    let length = axis.length_m();
    let water = match opts.model {
        Model::Full => Water::along(
            axis,
            default_flow_lps(opts.rider.vehicle),
            0.5 * opts.rider.wetted_width_m,
        ),
        Model::Seed => Water::dry(),
    };
    let mut sim = Simulator::new(axis, &water, rc, opts.friction, dt, rest.body, rest.hints);

    let n_max = (opts.max_time_s / dt).ceil() as usize;
    let mut rec = Recorder::new(axis, opts, n_max, &sim, recording);
    let mut watch = Watch::new(sim.eval().com.s, opts);
    let mut max_speed = sim.body().linvel.norm();
    // The loop compiled for each model (the seed model's is the loop it
    // always was).
    let (ended, last) = if sim.is_full() && !opts.fixed_step {
        let control = StepControl::for_options(opts);
        let t_end = n_max as f64 * dt;
        adaptive_steps(
            &mut sim,
            &mut rec,
            &mut watch,
            &mut max_speed,
            t_end,
            control,
            obs,
        )?
    } else if sim.is_full() {
        steps::<true>(&mut sim, &mut rec, &mut watch, &mut max_speed, n_max, obs)?
    } else {
        steps::<false>(&mut sim, &mut rec, &mut watch, &mut max_speed, n_max, obs)?
    };
    let end = ended.unwrap_or_else(|| End::at(Outcome::TimeLimit, last.0, last.1));
    obs.progress(if end.outcome == Outcome::Exited {
        1.0
    } else {
        (watch.max_s / length).clamp(0.0, 1.0)
    });
    let energy = sim.is_full().then(|| {
        let b = sim.body();
        let snap = full_snap(
            &sim,
            b,
            sim.eval().com.s,
            sim.work_j(),
            rec.z0,
            rec.kinetic0,
        );
        (rec.kinetic0, snap)
    });
    Ok(Ride {
        energy,
        outcome: end.outcome,
        end_t_s: end.t_s,
        end_s_m: end.s_m,
        exit_speed_mps: end.exit_speed_mps,
        max_speed_mps: max_speed,
        dt_s: dt,
        integration_steps: sim.steps_taken(),
        steps: rec.steps,
        series: rec.series,
        ejection: end.ejection,
        stall: end.stall,
        slide_length_m: length,
        drop_m: axis.drop_m(),
    })
}

/// Steps until the ride ends or `n_max` steps are taken: how it ended, if it
/// did, and the time and chute position of the last step.
#[inline(always)]
fn steps<const FULL: bool>(
    sim: &mut Simulator,
    rec: &mut Recorder,
    watch: &mut Watch,
    max_speed: &mut f64,
    n_max: usize,
    obs: &mut dyn Observer,
) -> Result<(Option<End>, (f64, f64)), RunError> {
    let axis = rec.axis;
    let dt = sim.dt_s();
    let mut last = (0.0, sim.eval().com.s);
    for n in 1..=n_max {
        let t_prev = sim.time_s();
        sim.step_as::<FULL>();
        let t = n as f64 * dt;
        let g = rec.record(n, t_prev, t, sim);
        let step = (n, t_prev, t, g);
        if let Some(end) = after_step(axis, sim, watch, max_speed, &mut last, step, obs)? {
            return Ok((Some(end), last));
        }
    }
    Ok((None, last))
}

/// What follows every step, fixed or adaptive, once step `n` from `t_prev`
/// to `t` is recorded with G `g`: the top speed, the farthest point, the end
/// tests, `last` (the time and chute position of the latest step that did not
/// end the ride) and, now and then, the observer. `Some`: the ride ended.
#[inline(always)]
fn after_step(
    axis: &Axis,
    sim: &Simulator,
    watch: &mut Watch,
    max_speed: &mut f64,
    last: &mut (f64, f64),
    (n, t_prev, t, g): (usize, f64, f64, f64),
    obs: &mut dyn Observer,
) -> Result<Option<End>, RunError> {
    *max_speed = max_speed.max(sim.body().linvel.norm());
    let s = sim.eval().com.s;
    watch.max_s = watch.max_s.max(s);
    if let Some(end) = watch.ended(axis, sim, t_prev, t, g) {
        return Ok(Some(end));
    }
    *last = (t, s);
    if n.is_multiple_of(OBSERVE_EVERY)
        && !obs.progress((watch.max_s / axis.length_m()).clamp(0.0, 1.0))
    {
        return Err(RunError::Interrupted);
    }
    Ok(None)
}

/// The full model's step control: the step the integrator takes, chosen
/// by its local error ([`Simulator::step_error`]) between `min_s` and
/// `max_s`. The recorded steps stay on the grid of `dt_s`, interpolated.
#[derive(Debug, Clone, Copy)]
struct StepControl {
    min_s: f64,
    max_s: f64,
    /// The local error a step may make in the velocity (m/s) and the
    /// angular velocity (rad/s).
    tol_v: f64,
    tol_w: f64,
}

impl StepControl {
    fn for_options(opts: &SimOptions) -> StepControl {
        let dt = opts.dt_s;
        // The G filter keeps what changes slower than its cut-off: 20 steps
        // per period of the cut-off resolve it (10 ms at 5 Hz), and the
        // step stays within 5 recording intervals.
        let by_filter = if opts.g_filter_hz > 0.0 {
            1.0 / (20.0 * opts.g_filter_hz)
        } else {
            f64::INFINITY
        };
        StepControl {
            min_s: dt / 8.0,
            max_s: (5.0 * dt).min(by_filter).max(dt),
            tol_v: STEP_TOL_MPS,
            tol_w: STEP_TOL_RADPS,
        }
    }

    /// The step's error over the tolerance (accept at most 1).
    #[inline(always)]
    fn ratio(&self, sim: &Simulator) -> f64 {
        let (ev, ew) = sim.step_error();
        (ev / self.tol_v).max(ew / self.tol_w)
    }

    /// The next step after one of `h` with error ratio `r`: the
    /// second-order controller's `h (0.9 / sqrt(r))`, grown at most 1.5
    /// times and shrunk at most 4 times at once.
    #[inline(always)]
    fn next(&self, h: f64, r: f64) -> f64 {
        let f = if r > 0.0 { 0.9 / r.sqrt() } else { 1.5 };
        (h * f.clamp(0.25, 1.5)).clamp(self.min_s, self.max_s)
    }
}

/// The local error the full model's adaptive step allows in the velocity
/// per step (m/s). Chosen by measurement, not from a source (docs/model.md,
/// "The time step"): at 2 mm/s the figures of every example and real slide
/// stay within 0.15 % of the fixed 2 ms step's; at 4 mm/s the steps are about
/// 5 % fewer and the peaks of G up to 0.2 % lower.
const STEP_TOL_MPS: f64 = 2e-3;
/// The same for the angular velocity (rad/s), chosen with it by the same
/// measurement.
const STEP_TOL_RADPS: f64 = 2e-2;

/// [`steps`] with the step chosen by its error ([`StepControl`]) until the
/// ride ends or `t_end`; the steps recorded on the grid of the options' `dt_s`.
fn adaptive_steps(
    sim: &mut Simulator,
    rec: &mut Recorder,
    watch: &mut Watch,
    max_speed: &mut f64,
    t_end: f64,
    control: StepControl,
    obs: &mut dyn Observer,
) -> Result<(Option<End>, (f64, f64)), RunError> {
    let axis = rec.axis;
    let mut last = (0.0, sim.eval().com.s);
    let mut h = rec.dt.min(control.max_s);
    let mut n = 0usize;
    let mut retrying = false;
    loop {
        let t_prev = sim.time_s();
        let left = t_end - t_prev;
        if left <= 1e-9 * rec.dt {
            return Ok((None, last));
        }
        // A step that would end within a quarter of itself of the next
        // sample, or pass it, ends on it (within the largest step): the
        // sample is then the step's state, not an interpolation. A step taken
        // again after its error was too large is not stretched (it would be
        // refused again, at the smallest step for ever). The slack absorbs
        // the rounding of the time's running sum.
        let mut h_try = h.min(left);
        let to_sample = rec.next_sample_t - t_prev;
        let slack = 1e-6 * rec.dt;
        let reach = if retrying {
            h_try
        } else {
            (1.25 * h_try).min(control.max_s)
        };
        if to_sample > 1e-9 * rec.dt && to_sample >= 0.5 * h_try && to_sample <= reach + slack {
            h_try = to_sample.min(left);
        }
        let hints = *sim.hints();
        sim.set_dt(h_try);
        sim.step_as::<true>();
        let r = control.ratio(sim);
        if r > 1.0 && h_try > control.min_s && sim.body().is_finite() {
            sim.undo(&hints);
            h = control.next(h_try, r).min(0.5 * h_try).max(control.min_s);
            retrying = true;
            continue;
        }
        retrying = false;
        n += 1;
        let t = sim.time_s();
        let g = rec.record_on_grid(n, t_prev, t, sim);
        let step = (n, t_prev, t, g);
        if let Some(end) = after_step(axis, sim, watch, max_speed, &mut last, step, obs)? {
            return Ok((Some(end), last));
        }
        h = control.next(h_try, r);
    }
}

/// Every step's G and chute position, and the series sampled at a fixed
/// interval whatever the step.
struct Recorder<'a> {
    axis: &'a Axis,
    mass: f64,
    /// The rider's weight (N), for G.
    weight: f64,
    dt: f64,
    interval: f64,
    steps: Steps,
    series: Series,
    next_sample: usize,
    next_sample_t: f64,
    /// The next point of the steps' grid (adaptive steps only).
    next_step: usize,
    next_step_t: f64,
    /// The snapshot of the previous step, when one was taken.
    prev_snap: Option<(usize, Snapshot)>,
    /// Whether samples carry the water and the energy budget.
    energy: bool,
    /// The full model's energy budget: the start's height and kinetic energy.
    z0: f64,
    kinetic0: f64,
}

impl<'a> Recorder<'a> {
    /// Room for the whole ride, and the start recorded.
    fn new(
        axis: &'a Axis,
        opts: &SimOptions,
        n_max: usize,
        sim: &Simulator,
        recording: Recording,
    ) -> Self {
        let mass = sim.rider().mass_kg;
        let weight = mass * crate::math::G;
        let energy = sim.is_full() && recording.energy_series;
        let mut steps = Steps::with_capacity(n_max + 2);
        let mut series = Series::with_capacity(
            (opts.max_time_s / opts.sample_interval_s).ceil() as usize + 2,
            energy,
        );
        let ap0 = sim.eval().com;
        steps.push(
            ap0.s,
            sim.eval().contact_force.norm() / weight,
            sim.eval().contacts,
        );
        let z0 = sim.body().pos.z;
        let kinetic0 = sim.kinetic_j(sim.body());
        let mut first = Snapshot::of(axis, 0.0, sim.body(), sim.eval(), &ap0, mass);
        if energy {
            first.full = Some(full_snap(sim, sim.body(), ap0.s, (0.0, 0.0), z0, kinetic0));
        }
        series.push(&first);
        Recorder {
            energy,
            z0,
            kinetic0,
            axis,
            mass,
            weight,
            dt: opts.dt_s,
            interval: opts.sample_interval_s,
            steps,
            series,
            next_sample: 1,
            next_sample_t: opts.sample_interval_s,
            next_step: 1,
            next_step_t: opts.dt_s,
            prev_snap: Some((0, first)),
        }
    }

    /// Records step `n` (time `t`, the one before at `t_prev`) and the
    /// samples due since; the step's G.
    #[inline(always)]
    fn record(&mut self, n: usize, t_prev: f64, t: f64, sim: &Simulator) -> f64 {
        let eval = sim.eval();
        let g = eval.contact_force.norm() / self.weight;
        self.steps.push(eval.com.s, g, eval.contacts);
        self.samples(n, t_prev, t, self.dt, sim);
        g
    }

    /// Records an adaptive step `n` of `t - t_prev`: the points of the
    /// steps' grid (every `dt`) it passed, interpolated between its two
    /// states (the contacts of the nearer), and the samples due; the step's G.
    #[inline(always)]
    fn record_on_grid(&mut self, n: usize, t_prev: f64, t: f64, sim: &Simulator) -> f64 {
        let (e0, e1) = (sim.prev_eval(), sim.eval());
        let g = e1.contact_force.norm() / self.weight;
        let h = t - t_prev;
        if self.next_step_t <= t + 1e-9 * self.dt {
            let g0 = e0.contact_force.norm() / self.weight;
            while self.next_step_t <= t + 1e-9 * self.dt {
                let lam = ((self.next_step_t - t_prev) / h).clamp(0.0, 1.0);
                if lam > 1.0 - 1e-9 {
                    self.steps.push(e1.com.s, g, e1.contacts);
                } else {
                    let contacts = if lam < 0.5 { e0.contacts } else { e1.contacts };
                    self.steps.push(
                        e0.com.s + (e1.com.s - e0.com.s) * lam,
                        g0 + (g - g0) * lam,
                        contacts,
                    );
                }
                self.next_step += 1;
                self.next_step_t = self.next_step as f64 * self.dt;
            }
        }
        self.samples(n, t_prev, t, h, sim);
        g
    }

    /// The samples due in `(t_prev, t]` after step `n` of `dt`, interpolated
    /// between the two states.
    #[inline(always)]
    fn samples(&mut self, n: usize, t_prev: f64, t: f64, dt: f64, sim: &Simulator) {
        let (body, eval) = (sim.body(), sim.eval());
        let ap = &eval.com;
        // Samples due in (t_prev, t], interpolated between the two steps.
        while self.next_sample_t <= t + 1e-9 * dt {
            let ts = self.next_sample_t;
            let mut b = Snapshot::of(self.axis, t, body, eval, ap, self.mass);
            if self.energy {
                b.full = Some(full_snap(
                    sim,
                    body,
                    ap.s,
                    sim.work_j(),
                    self.z0,
                    self.kinetic0,
                ));
            }
            let lam = ((ts - t_prev) / dt).clamp(0.0, 1.0);
            // On the step itself (dt divides the interval) no interpolation.
            let mut s = if lam > 1.0 - 1e-9 {
                b
            } else {
                let a = match self.prev_snap {
                    Some((k, s)) if k == n - 1 => s,
                    _ => {
                        let (pb, pe) = (sim.prev_body(), sim.prev_eval());
                        let mut a = Snapshot::of(self.axis, t_prev, pb, pe, &pe.com, self.mass);
                        if self.energy {
                            let w = sim.prev_work_j();
                            a.full = Some(full_snap(sim, pb, pe.com.s, w, self.z0, self.kinetic0));
                        }
                        a
                    }
                };
                a.lerp(&b, lam)
            };
            s.t_s = ts;
            self.series.push(&s);
            self.prev_snap = Some((n, b));
            self.next_sample += 1;
            self.next_sample_t = self.next_sample as f64 * self.interval;
        }
    }
}

/// The water at `body` (at chute length `s`) and its energy budget, with the
/// air's and the water's `work` on it so far, against the start's height `z0`
/// and kinetic energy `kinetic0`.
fn full_snap(
    sim: &Simulator,
    body: &Body,
    s: f64,
    work: (f64, f64),
    z0: f64,
    kinetic0: f64,
) -> FullSnap {
    let w = sim.water().at(s);
    let kinetic = sim.kinetic_j(body);
    let potential = sim.rider().mass_kg * crate::math::G * (body.pos.z - z0);
    let (air, water) = (-work.0, -work.1);
    FullSnap {
        water_speed_mps: w.speed_mps,
        water_depth_m: w.depth_m,
        water_angle_deg: w.bank_rad.to_degrees(),
        kinetic_j: kinetic,
        potential_j: potential,
        loss_air_j: air,
        loss_water_j: water,
        loss_friction_j: kinetic0 - kinetic - potential - air - water,
    }
}

/// How and where a ride ended.
struct End {
    outcome: Outcome,
    t_s: f64,
    s_m: f64,
    exit_speed_mps: Option<f64>,
    ejection: Option<Stretch>,
    stall: Option<Stretch>,
}

impl End {
    fn at(outcome: Outcome, t_s: f64, s_m: f64) -> End {
        End {
            outcome,
            t_s,
            s_m,
            exit_speed_mps: None,
            ejection: None,
            stall: None,
        }
    }
}

/// What the end tests remember between steps.
struct Watch {
    /// The chute position last counted as progress, and when.
    progress_s: f64,
    progress_t: f64,
    /// Farthest chute position so far.
    max_s: f64,
    /// Since when (and from where) the centre of mass is above an open rim.
    above_rim: Option<(f64, f64)>,
    /// The stall test (see [`SimOptions::stall_window_s`]).
    stall_window_s: f64,
    stall_min_advance_m: f64,
}

impl Watch {
    fn new(s0: f64, opts: &SimOptions) -> Watch {
        Watch {
            progress_s: s0,
            progress_t: 0.0,
            max_s: s0,
            above_rim: None,
            stall_window_s: opts.stall_window_s,
            stall_min_advance_m: opts.stall_min_advance_m,
        }
    }

    /// Whether the step just taken (to `t`, with G `g`) ends the ride: the
    /// state stopped being finite, the centre of mass passed the end, left an
    /// open section over its rim or went through a wall, or the rider stalled.
    #[inline(always)]
    fn ended(&mut self, axis: &Axis, sim: &Simulator, t_prev: f64, t: f64, g: f64) -> Option<End> {
        let (body, ap) = (sim.body(), &sim.eval().com);
        if !body.is_finite() || !g.is_finite() {
            return Some(End::at(Outcome::Diverged, t, ap.s));
        }
        let length = axis.length_m();
        if ap.s >= length {
            // Interpolate the crossing of the end between the two steps.
            let (prev_body, prev_ap) = (sim.prev_body(), &sim.prev_eval().com);
            let lam = ((length - prev_ap.s) / (ap.s - prev_ap.s)).clamp(0.0, 1.0);
            let v0 = prev_body.linvel.norm();
            let speed = body.linvel.norm();
            let mut end = End::at(Outcome::Exited, t_prev + lam * sim.dt_s(), length);
            end.exit_speed_mps = Some(v0 + (speed - v0) * lam);
            return Some(end);
        }
        if let Some(end) = self.off_the_wall(axis, body, ap, t) {
            return Some(end);
        }
        if ap.s > self.progress_s + self.stall_min_advance_m {
            self.progress_s = ap.s;
            self.progress_t = t;
        } else if t - self.progress_t >= self.stall_window_s {
            let mut end = End::at(Outcome::Stalled, t, ap.s);
            end.stall = Some(Stretch {
                t_from_s: self.progress_t,
                t_to_s: t,
                from_m: self.progress_s.min(ap.s),
                to_m: self.max_s.max(self.progress_s),
            });
            return Some(end);
        }
        None
    }

    /// Ejected over an open rim, or through a closed wall (the penalty model
    /// broke down).
    #[inline(always)]
    fn off_the_wall(&mut self, axis: &Axis, body: &Body, ap: &AxisPoint, t: f64) -> Option<End> {
        let sec = axis.section_at_point(ap);
        if !(ap.dist > 0.0 && (sec.is_open() || ap.dist > sec.tube_radius_m)) {
            self.above_rim = None;
            return None;
        }
        let f = axis.frame_at_point(ap);
        let out = (body.pos - ap.point) / ap.dist;
        let beyond_rim = -out.dot(&f.u) < sec.open_angle_rad.cos();
        if sec.is_open() && beyond_rim {
            let (t0, s0) = *self.above_rim.get_or_insert((t, ap.s));
            if ap.dist > sec.tube_radius_m {
                let mut end = End::at(Outcome::Ejected, t, ap.s);
                end.ejection = Some(Stretch {
                    t_from_s: t0,
                    t_to_s: t,
                    from_m: s0.min(ap.s),
                    to_m: s0.max(ap.s),
                });
                return Some(end);
            }
        } else {
            self.above_rim = None;
        }
        if !beyond_rim && ap.dist > sec.tube_radius_m + 0.25 {
            return Some(End::at(Outcome::Diverged, t, ap.s));
        }
        None
    }
}
