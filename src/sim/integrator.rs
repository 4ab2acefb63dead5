//! The time stepper: velocity Verlet with one force evaluation per step.
//!
//! ```text
//! x₁ = x₀ + v₀ dt + ½ a₀ dt²          q₁ = q₀ ⊗ exp((ω₀ + ½ α₀ dt) dt)
//! a₁ = f(x₁, v₀ + a₀ dt, q₁, ω₀ + α₀ dt)                (one evaluation)
//! v₁ = v₀ + ½ (a₀ + a₁) dt            ω₁ = ω₀ + ½ (α₀ + α₁) dt
//! ```
//! For position-only forces this is the Störmer-Verlet scheme the seed uses
//! (second order, symplectic). The velocity-dependent forces (damping, friction,
//! the gyroscopic term) are evaluated at the first-order predicted velocities,
//! an O(dt²) error inside an O(dt) term, so the scheme stays second order; for
//! them it is Heun's method, whose stability interval reaches `λ dt = -2`,
//! far beyond the friction and damping rates here (`λ dt < 0.3` at dt = 0.002 s).

use super::body::{Body, RiderConsts};
use super::contact::{self, Eval, Hints};
use super::water::Water;
use crate::geometry::{Axis, Vec3};
use nalgebra::UnitQuaternion;

/// The unit quaternion of the rotation vector `v` (angle |v| about v/|v|).
/// Below 0.1 rad (the rider turns less than 0.01 rad per step) by the series
/// of cos(θ/2) and sin(θ/2)/θ to θ⁶, whose next terms are below 1e-15;
/// else exactly.
#[inline]
fn rotation(v: &Vec3) -> UnitQuaternion<f64> {
    let t2 = v.norm_squared();
    if t2 < 0.01 {
        let w = 1.0 - t2 / 8.0 * (1.0 - t2 / 48.0 * (1.0 - t2 / 120.0));
        let k = 0.5 - t2 / 48.0 * (1.0 - t2 / 80.0 * (1.0 - t2 / 168.0));
        UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, v.x * k, v.y * k, v.z * k))
    } else {
        UnitQuaternion::from_scaled_axis(*v)
    }
}

/// Whether the processor has AVX2 (and the step may use it).
fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// One rider on one axis, stepped in time. Allocates nothing after `new`.
#[derive(Debug, Clone)]
pub struct Simulator<'a> {
    axis: &'a Axis,
    /// The water down the chute (dry in the seed model).
    water: &'a Water,
    /// Work done on the rider by the air and by the water so far (J).
    air_work_j: f64,
    water_work_j: f64,
    /// The two before the latest step.
    prev_work_j: (f64, f64),
    rc: RiderConsts,
    friction: Option<f64>,
    dt: f64,
    t: f64,
    /// The time before the latest step, for [`Simulator::undo`].
    t_before: f64,
    /// Steps taken (those undone not counted).
    taken: usize,
    /// The latest state with its force evaluation, and the one before, in
    /// turn: a step writes the older slot, so the previous state is there
    /// to read without a copy.
    states: [(Body, Eval); 2],
    /// Which slot of `states` is the latest.
    cur: usize,
    hints: Hints,
    /// Whether to step with [`Simulator::step_avx2`].
    avx2: bool,
}

impl<'a> Simulator<'a> {
    /// Starts at `body` at time 0, sphere projections warm-started from `hints`.
    pub fn new(
        axis: &'a Axis,
        water: &'a Water,
        rc: RiderConsts,
        friction: Option<f64>,
        dt: f64,
        body: Body,
        mut hints: Hints,
    ) -> Self {
        let mut eval = contact::evaluate(axis, &rc, friction, &body, &mut hints);
        if rc.full {
            contact::add_full_model(&rc, water, &body, &mut eval);
        }
        Self {
            axis,
            water,
            air_work_j: 0.0,
            water_work_j: 0.0,
            prev_work_j: (0.0, 0.0),
            rc,
            friction,
            dt,
            t: 0.0,
            t_before: 0.0,
            taken: 0,
            states: [(body, eval); 2],
            cur: 0,
            hints,
            avx2: has_avx2(),
        }
    }

    /// Advances one step of `dt`.
    ///
    /// On an x86-64 processor with AVX2 the step is compiled a second time for
    /// it and chosen at run time: the contact model's four lanes
    /// ([`crate::geometry::lanes`]) then fill one vector register. Both give
    /// the same bits: no fused multiply-add, and every operation is
    /// IEEE-rounded whatever the vector width (tests below).
    #[inline]
    pub fn step(&mut self) {
        if self.rc.full {
            self.step_as::<true>();
        } else {
            self.step_as::<false>();
        }
    }

    /// [`Simulator::step`] in the full model (`FULL`: air, water, holding
    /// position) or the seed's, chosen by the caller: a loop that knows it
    /// steps without testing each time.
    #[inline]
    pub fn step_as<const FULL: bool>(&mut self) {
        debug_assert_eq!(FULL, self.rc.full);
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `new` found AVX2 on this processor.
            unsafe { self.step_avx2::<FULL>() };
            return;
        }
        self.step_portable::<FULL>();
    }

    /// [`Simulator::step`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn step_avx2<const FULL: bool>(&mut self) {
        self.step_inlined::<FULL>();
    }

    /// [`Simulator::step`] for any processor of the target.
    #[inline(never)]
    fn step_portable<const FULL: bool>(&mut self) {
        self.step_inlined::<FULL>();
    }

    /// Whether the steps are the full model's.
    pub fn is_full(&self) -> bool {
        self.rc.full
    }

    /// The water down the chute.
    pub fn water(&self) -> &Water {
        self.water
    }

    /// Work done on the rider so far by the air and by the water (J);
    /// negative is energy taken from the rider.
    pub fn work_j(&self) -> (f64, f64) {
        (self.air_work_j, self.water_work_j)
    }

    /// [`Simulator::work_j`] before the latest step.
    pub fn prev_work_j(&self) -> (f64, f64) {
        self.prev_work_j
    }

    /// Kinetic energy of `b` (J), translation and rotation.
    pub fn kinetic_j(&self, b: &Body) -> f64 {
        0.5 * self.rc.mass_kg * b.linvel.norm_squared()
            + 0.5 * b.angvel.dot(&self.rc.inertia.component_mul(&b.angvel))
    }

    /// One step; `FULL` adds the full model's terms, compiled apart so that
    /// the seed model's step is the one it always was.
    #[inline(always)]
    fn step_inlined<const FULL: bool>(&mut self) {
        let dt = self.dt;
        let (b, e0) = &self.states[self.cur & 1];
        let pos = b.pos + b.linvel * dt + e0.linacc * (0.5 * dt * dt);
        let w_mid = b.angvel + e0.angacc * (0.5 * dt);
        let mut rot = b.rot * rotation(&(w_mid * dt));
        rot.renormalize_fast();
        let predicted = Body {
            pos,
            linvel: b.linvel + e0.linacc * dt,
            rot,
            angvel: b.angvel + e0.angacc * dt,
        };
        let mut e1 = contact::evaluate(
            self.axis,
            &self.rc,
            self.friction,
            &predicted,
            &mut self.hints,
        );
        if FULL {
            self.prev_work_j = (self.air_work_j, self.water_work_j);
            contact::add_full_model(&self.rc, self.water, &predicted, &mut e1);
            // The trapezoidal rule over the step, like the velocities.
            self.air_work_j += 0.5 * (e0.air_power_w + e1.air_power_w) * dt;
            self.water_work_j += 0.5 * (e0.water_power_w + e1.water_power_w) * dt;
        }
        let next = Body {
            pos,
            linvel: b.linvel + (e0.linacc + e1.linacc) * (0.5 * dt),
            rot,
            angvel: b.angvel + (e0.angacc + e1.angacc) * (0.5 * dt),
        };
        self.cur = (self.cur + 1) & 1;
        self.states[self.cur] = (next, e1);
        self.t_before = self.t;
        self.t += dt;
        self.taken += 1;
    }

    /// Steps taken so far (those undone not counted).
    pub fn steps_taken(&self) -> usize {
        self.taken
    }

    /// Sets the step the next [`Simulator::step`] takes (s): the adaptive
    /// step of the full model's ride loop.
    #[inline]
    pub fn set_dt(&mut self, dt: f64) {
        self.dt = dt;
    }

    /// Takes back the latest step: the state before it is the latest again,
    /// with the warm starts `hints` it had (from [`Simulator::hints`] before
    /// the step). The state before that one is gone: undo once at most
    /// between steps.
    #[inline]
    pub fn undo(&mut self, hints: &Hints) {
        self.cur = (self.cur + 1) & 1;
        self.t = self.t_before;
        self.taken -= 1;
        self.hints = *hints;
        (self.air_work_j, self.water_work_j) = self.prev_work_j;
    }

    /// The latest step's local error estimate: how far its velocities
    /// (m/s) and angular velocities (rad/s, body frame) moved from the
    /// first-order prediction they were evaluated at, `|a₁ - a₀| dt / 2`.
    /// It is the error of the Euler step embedded in the scheme, so it
    /// bounds the scheme's own; it grows where the forces change within a
    /// step (contact transients, landings, a bend's entry) and is nearly
    /// zero on smooth stretches.
    #[inline]
    pub fn step_error(&self) -> (f64, f64) {
        let (e0, e1) = (self.prev_eval(), self.eval());
        let half = 0.5 * self.dt;
        (
            (e1.linacc - e0.linacc).norm() * half,
            (e1.angacc - e0.angacc).norm() * half,
        )
    }

    #[inline]
    pub fn body(&self) -> &Body {
        &self.states[self.cur & 1].0
    }

    /// The force evaluation of the latest step.
    #[inline]
    pub fn eval(&self) -> &Eval {
        &self.states[self.cur & 1].1
    }

    /// The state before the latest step (at time 0: the start).
    #[inline]
    pub fn prev_body(&self) -> &Body {
        &self.states[(self.cur + 1) & 1].0
    }

    /// The force evaluation before the latest step.
    #[inline]
    pub fn prev_eval(&self) -> &Eval {
        &self.states[(self.cur + 1) & 1].1
    }

    pub fn time_s(&self) -> f64 {
        self.t
    }

    pub fn dt_s(&self) -> f64 {
        self.dt
    }

    pub fn rider(&self) -> &RiderConsts {
        &self.rc
    }

    /// The projections' warm starts after the latest step.
    pub fn hints(&self) -> &Hints {
        &self.hints
    }

    /// Total mechanical energy (J): kinetic (translation and rotation),
    /// gravitational (z = 0 as reference) and the contacts' spring energy. Damping
    /// and friction only ever remove energy.
    pub fn energy_j(&self) -> f64 {
        let b = self.body();
        let m = self.rc.mass_kg;
        let kin = self.kinetic_j(b);
        let pot = m * crate::math::G * b.pos.z;
        kin + pot + contact::spring_energy(self.axis, &self.rc, b, &self.hints)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 step and the portable one give the same bits over whole rides
    /// (every example, every preset, both models). Where the processor has no
    /// AVX2 both sides are portable and the test says so.
    #[test]
    fn avx2_and_portable_steps_give_the_same_bits() {
        if !has_avx2() {
            eprintln!("no AVX2 here: portable against portable");
        }
        for axis in crate::test_support::example_axes() {
            for (preset, model) in ["adult", "child", "heavy"]
                .into_iter()
                .flat_map(|p| super::super::options::Model::ALL.map(|m| (p, m)))
            {
                let rider = crate::rider::Rider::preset(preset).expect("preset");
                let rc = RiderConsts::for_model(&rider, model);
                let rest = super::super::rest::rest_pose(&axis, &rc, 0.0, 1.0).expect("rest");
                let water = if model == super::super::options::Model::Full {
                    Water::along(&axis, 25.0, 0.2)
                } else {
                    Water::dry()
                };
                let mut a = Simulator::new(&axis, &water, rc, None, 0.002, rest.body, rest.hints);
                let mut b = a.clone();
                b.avx2 = false;
                for n in 0..4000 {
                    a.step();
                    b.step();
                    let (x, y) = (a.body(), b.body());
                    let same = x.pos.map(f64::to_bits) == y.pos.map(f64::to_bits)
                        && x.linvel.map(f64::to_bits) == y.linvel.map(f64::to_bits)
                        && x.angvel.map(f64::to_bits) == y.angvel.map(f64::to_bits)
                        && x.rot.coords.map(f64::to_bits) == y.rot.coords.map(f64::to_bits);
                    assert!(same, "{preset} {model:?}: step {n} differs: {x:?} != {y:?}");
                    if !x.is_finite() {
                        break;
                    }
                }
            }
        }
    }

    #[test]
    fn small_rotation_series_matches_the_exact_exponential() {
        for v in [
            Vec3::new(1e-4, -2e-4, 3e-5),
            Vec3::new(0.05, 0.06, -0.04),
            Vec3::new(0.0, 0.0, 0.0999),
        ] {
            let a = rotation(&v);
            let b = UnitQuaternion::from_scaled_axis(v);
            assert!((a.coords - b.coords).norm() < 1e-12, "{v:?}");
        }
        let big = Vec3::new(0.3, 0.1, 0.2);
        assert_eq!(rotation(&big), UnitQuaternion::from_scaled_axis(big));
    }
}
