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
        let mut rot = b.rot * rotation(&(w_mid * dt));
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

#[cfg(test)]
mod tests {
    use super::*;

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
