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
use crate::geometry::Axis;
use nalgebra::UnitQuaternion;

/// One rider on one axis, stepped in time. Allocates nothing after `new`.
#[derive(Debug, Clone)]
pub struct Simulator<'a> {
    axis: &'a Axis,
    rc: RiderConsts,
    friction: Option<f64>,
    dt: f64,
    t: f64,
    body: Body,
    eval: Eval,
    hints: Hints,
}

impl<'a> Simulator<'a> {
    /// Starts at `body` at time 0, sphere projections warm-started from `hints`.
    pub fn new(
        axis: &'a Axis,
        rc: RiderConsts,
        friction: Option<f64>,
        dt: f64,
        body: Body,
        mut hints: Hints,
    ) -> Self {
        let eval = contact::evaluate(axis, &rc, friction, &body, &mut hints);
        Self {
            axis,
            rc,
            friction,
            dt,
            t: 0.0,
            body,
            eval,
            hints,
        }
    }

    /// Advances one step of `dt`.
    #[inline]
    pub fn step(&mut self) {
        let dt = self.dt;
        let b = self.body;
        let e0 = self.eval;
        let pos = b.pos + b.linvel * dt + e0.linacc * (0.5 * dt * dt);
        let w_mid = b.angvel + e0.angacc * (0.5 * dt);
        let mut rot = b.rot * UnitQuaternion::from_scaled_axis(w_mid * dt);
        rot.renormalize_fast();
        let predicted = Body {
            pos,
            linvel: b.linvel + e0.linacc * dt,
            rot,
            angvel: b.angvel + e0.angacc * dt,
        };
        let e1 = contact::evaluate(
            self.axis,
            &self.rc,
            self.friction,
            &predicted,
            &mut self.hints,
        );
        self.body = Body {
            pos,
            linvel: b.linvel + (e0.linacc + e1.linacc) * (0.5 * dt),
            rot,
            angvel: b.angvel + (e0.angacc + e1.angacc) * (0.5 * dt),
        };
        self.eval = e1;
        self.t += dt;
    }

    pub fn body(&self) -> &Body {
        &self.body
    }

    /// The force evaluation of the latest step.
    pub fn eval(&self) -> &Eval {
        &self.eval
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

    /// Total mechanical energy (J): kinetic (translation and rotation),
    /// gravitational (z = 0 as reference) and the contacts' spring energy. Damping
    /// and friction only ever remove energy.
    pub fn energy_j(&self) -> f64 {
        let b = &self.body;
        let m = self.rc.mass_kg;
        let kin = 0.5 * m * b.linvel.norm_squared()
            + 0.5 * b.angvel.dot(&self.rc.inertia.component_mul(&b.angvel));
        let pot = m * crate::rider::G * b.pos.z;
        kin + pot + contact::spring_energy(self.axis, &self.rc, b, &self.hints)
    }
}
