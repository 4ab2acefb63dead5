//! The rider's rigid-body state and the rider constants the force model needs.

use super::inflated::InflatedConsts;
use super::options::{Model, SimOptions};
use super::water;
use crate::geometry::Vec3;
use crate::math::{F4, LANES, Points4};
use crate::rider::{MAX_SPHERES, Rider};
use nalgebra::UnitQuaternion;

/// Position and velocity of the rider as a rigid body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Centre of mass, world frame (m).
    pub pos: Vec3,
    /// Velocity of the centre of mass, world frame (m/s).
    pub linvel: Vec3,
    /// Orientation: body frame to world frame.
    pub rot: UnitQuaternion<f64>,
    /// Angular velocity in the body frame (rad/s).
    pub angvel: Vec3,
}

impl Body {
    /// World-frame velocity of a point at `lever` (world frame, from the centre of mass).
    #[inline]
    pub fn velocity_at(&self, angvel_world: &Vec3, lever: &Vec3) -> Vec3 {
        self.linvel + angvel_world.cross(lever)
    }

    /// Every component finite; checked at every step, so without branches:
    /// `x - x` is 0 for a finite `x` and NaN otherwise, and one NaN makes
    /// the sum NaN.
    #[inline]
    #[allow(clippy::eq_op, reason = "x - x is the finiteness test")]
    pub fn is_finite(&self) -> bool {
        let zeros = |v: &[f64]| v.iter().fold(0.0, |a, x| a + (x - x));
        let c = &self.rot.coords;
        zeros(self.pos.as_slice())
            + zeros(self.linvel.as_slice())
            + zeros(self.angvel.as_slice())
            + zeros(c.as_slice())
            == 0.0
    }
}

/// Density of the air around an outdoor slide (kg/m³): the ISO 2533 standard
/// atmosphere has 1.225 at sea level and 15 °C; by the gas law it is 1.18 at
/// 25 °C, a water park's summer day. 1.2 lies between; the difference is far
/// below the drag area's uncertainty.
pub const AIR_DENSITY_KG_M3: f64 = 1.2;

/// Four lanes of contact zones.
#[derive(Debug, Clone, Copy, Default)]
pub struct Batch {
    /// Sphere centres in the body frame (the centre of mass, 0, for the hull
    /// and unused lanes).
    pub p: Points4,
    /// Each lane's sphere radius: the hull's in its lane, 0 in unused lanes.
    pub radius: F4,
    /// Whether a lane is a contact: a sphere, or the hull when it has a radius.
    pub used: [bool; LANES],
    /// The slot of `Hints` each lane starts its projection from (the centre
    /// of mass's for the hull and unused lanes), and whether it writes it back.
    pub slot: [usize; LANES],
    pub writes: [bool; LANES],
}

/// Rider constants in the form the hot loop uses: fixed-size, no allocation.
#[derive(Debug, Clone, Copy)]
pub struct RiderConsts {
    pub mass_kg: f64,
    pub inv_mass: f64,
    pub inertia: Vec3,
    pub inv_inertia: Vec3,
    pub spheres: [Vec3; MAX_SPHERES],
    pub n_spheres: usize,
    pub sphere_radius_m: f64,
    pub hull_radius_m: f64,
    pub k: f64,
    pub c: f64,
    /// The contact zones in batches of four lanes ([`crate::geometry::lanes`]):
    /// up to three spheres and the hull in one batch, up to seven in two
    /// (four spheres, then the rest with the hull in the last lane).
    pub batches: [Batch; 2],
    /// How many of `batches` are used: 1 or 2.
    pub n_batches: usize,
    /// Air drag per unit mass, `½ ρ C_d A / m` (1/m): the drag deceleration is
    /// `drag_per_kg · |v| v`. Zero in the seed model.
    pub drag_per_kg: f64,
    /// Whether the full model's terms apply: air, water, holding position.
    pub full: bool,
    /// The rider's friction against the slide's (`rider`, "Tubes and
    /// rafts"); 1 in the seed model.
    pub friction_factor: f64,
    /// The water's drag per unit mass and depth, `½ ρ_w C_w w / m` (1/m²)
    /// ([`super::water`]).
    pub water_drag_per_kg: f64,
    /// The share of that drag a rider faster than the water feels
    /// ([`water::PLANING_FACTOR`] unless the options say otherwise).
    pub planing_factor: f64,
    /// Deepest the body reaches under the water (m), and half its width (m).
    pub body_depth_m: f64,
    pub half_width_m: f64,
    /// Holding position (`rider`, "Holding position"): most torque (N·m),
    /// gain (N·m/rad) and damping (N·m·s/rad) about the body's long axis.
    pub hold_max_nm: f64,
    pub hold_k: f64,
    pub hold_c: f64,
    /// The full model's inflated tube, for a vehicle that has one
    /// ([`super::inflated`]): it then touches the wall with that tube and
    /// the hull instead of `batches`.
    pub inflated: Option<InflatedConsts>,
}

impl RiderConsts {
    pub fn new(r: &Rider) -> Self {
        let mut spheres = [Vec3::zeros(); MAX_SPHERES];
        for (slot, p) in spheres.iter_mut().zip(r.spheres()) {
            *slot = p;
        }
        let inertia = Vec3::from(r.inertia_kgm2);
        let n_spheres = r.spheres_m.len().min(MAX_SPHERES - 1);
        let n_batches = if n_spheres < LANES { 1 } else { 2 };
        let mut batches = [Batch::default(); 2];
        for (b, batch) in batches.iter_mut().enumerate().take(n_batches) {
            // The spheres of this batch, then unused lanes; the last batch's
            // last lane is the hull at the centre of mass.
            let first = b * LANES;
            let last = b + 1 == n_batches;
            for k in 0..LANES {
                let i = first + k;
                if last && k == LANES - 1 {
                    batch.radius[k] = r.hull_radius_m;
                    batch.used[k] = r.hull_radius_m > 0.0;
                    batch.slot[k] = MAX_SPHERES - 1;
                    batch.writes[k] = true;
                } else if i < n_spheres {
                    batch.p.set(k, &spheres[i]);
                    batch.radius[k] = r.sphere_radius_m;
                    batch.used[k] = true;
                    batch.slot[k] = i;
                    batch.writes[k] = true;
                } else {
                    batch.slot[k] = MAX_SPHERES - 1;
                }
            }
        }
        Self {
            mass_kg: r.mass_kg,
            inv_mass: 1.0 / r.mass_kg,
            inertia,
            inv_inertia: inertia.map(|x| 1.0 / x),
            spheres,
            n_spheres,
            sphere_radius_m: r.sphere_radius_m,
            hull_radius_m: r.hull_radius_m,
            k: r.stiffness_n_per_m,
            c: r.damping_ns_per_m2,
            batches,
            n_batches,
            drag_per_kg: 0.0,
            full: false,
            friction_factor: 1.0,
            water_drag_per_kg: 0.0,
            planing_factor: water::PLANING_FACTOR,
            body_depth_m: r.body_depth_m,
            half_width_m: 0.5 * r.wetted_width_m,
            hold_max_nm: 0.0,
            hold_k: 0.0,
            hold_c: 0.0,
            inflated: None,
        }
    }

    /// The constants of `r` under `model`: the full model touches the wall
    /// with the full body's spheres where the rider has them (or an
    /// inflated vehicle's tube), and adds the air, the water and the effort
    /// of holding position.
    pub fn for_model(r: &Rider, model: Model) -> Self {
        if model == Model::Seed {
            return Self::new(r);
        }
        let mut rc = match &r.full_contact {
            Some(fc) => {
                let mut body = r.clone();
                body.spheres_m = fc.spheres_m.clone();
                body.stiffness_n_per_m = fc.stiffness_n_per_m;
                body.damping_ns_per_m2 = fc.damping_ns_per_m2;
                Self::new(&body)
            }
            None => Self::new(r),
        };
        let m = r.mass_kg;
        rc.full = true;
        rc.inflated = r.inflated.as_ref().map(InflatedConsts::new);
        rc.friction_factor = r.friction_factor;
        rc.drag_per_kg = 0.5 * AIR_DENSITY_KG_M3 * r.drag_area_m2 / m;
        rc.water_drag_per_kg =
            0.5 * water::WATER_DENSITY_KG_M3 * water::WATER_DRAG_COEFFICIENT * r.wetted_width_m / m;
        if r.hold_torque_nm > 0.0 {
            // Full effort at HOLD_FULL_EFFORT_RAD off the back; damping ratio
            // HOLD_DAMPING_RATIO about the long axis (`rider`, "Holding position").
            rc.hold_max_nm = r.hold_torque_nm;
            rc.hold_k = r.hold_torque_nm / crate::rider::HOLD_FULL_EFFORT_RAD;
            rc.hold_c = 2.0 * crate::rider::HOLD_DAMPING_RATIO * (rc.hold_k * rc.inertia.x).sqrt();
        }
        rc
    }

    /// The constants of `opts.rider` under `opts.model`
    /// ([`RiderConsts::for_model`]) with the options' planing share.
    pub fn for_options(opts: &SimOptions) -> Self {
        let mut rc = Self::for_model(&opts.rider, opts.model);
        rc.planing_factor = opts.planing_factor;
        rc
    }

    pub fn spheres(&self) -> &[Vec3] {
        &self.spheres[..self.n_spheres]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A NaN or an infinity in any of the 13 components is caught; finite
    /// states, huge ones included, pass.
    #[test]
    fn is_finite_catches_every_component() {
        let ok = Body {
            pos: Vec3::new(1.0, -2.0, 1e300),
            linvel: Vec3::new(0.0, -0.0, 3.0),
            rot: UnitQuaternion::from_scaled_axis(Vec3::new(0.1, 0.2, 0.3)),
            angvel: Vec3::new(-1e-300, 5.0, 6.0),
        };
        assert!(ok.is_finite());
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for k in 0..13 {
                let mut b = ok;
                match k {
                    0..=2 => b.pos[k] = bad,
                    3..=5 => b.linvel[k - 3] = bad,
                    6..=8 => b.angvel[k - 6] = bad,
                    _ => b.rot.as_mut_unchecked().coords[k - 9] = bad,
                }
                assert!(!b.is_finite(), "component {k} = {bad}");
            }
        }
    }
}
