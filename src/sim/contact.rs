//! The force model (seed eq. 1-5): penalty normal force `k·u + c·u·du/dt` towards
//! the axis at each contact sphere, regularised Coulomb friction, gravity, and
//! the resulting accelerations.

use super::body::{Body, RiderConsts};
use crate::geometry::{Axis, AxisPoint, Hint, Vec3};
use crate::rider::{G, MAX_SPHERES};

/// Friction regularisation speed (m/s): below it the Coulomb force fades
/// linearly to zero, `F = -μ N v_t / sqrt(|v_t|² + v_eps²)`, so it cannot chatter
/// when the sliding speed changes sign. 1 cm/s keeps `μ N / (m v_eps) · dt` far
/// below the explicit stability limit at dt = 0.002 s, and makes the friction
/// force at 1 m/s sliding differ from Coulomb's by 5·10⁻⁵.
pub const FRICTION_REG_MPS: f64 = 0.01;

/// What one force evaluation found.
#[derive(Debug, Clone, Copy)]
pub struct Eval {
    /// Acceleration of the centre of mass, world frame (m/s²).
    pub linacc: Vec3,
    /// Angular acceleration, body frame (rad/s²).
    pub angacc: Vec3,
    /// Sum of all contact forces (normal and friction), world frame (N).
    pub contact_force: Vec3,
    /// How many contact zones (spheres, and the hull) touch the wall with a
    /// positive normal force.
    pub contacts: u8,
    /// The centre of mass projected onto the axis (for the hull, and reused by
    /// the ride loop so it is projected once per step).
    pub com: AxisPoint,
}

/// Per-sphere warm starts for the axis projection.
#[derive(Debug, Clone, Copy)]
pub struct Hints(pub [Hint; MAX_SPHERES]);

impl Hints {
    pub fn new(h: Hint) -> Self {
        Self([h; MAX_SPHERES])
    }
}

/// Forces and accelerations for `body`, with contact spheres projected onto the
/// axis from `hints` (updated). `friction` overrides the design's when given.
#[inline]
pub fn evaluate(
    axis: &Axis,
    rc: &RiderConsts,
    friction: Option<f64>,
    body: &Body,
    hints: &mut Hints,
) -> Eval {
    // One matrix for every rotation below: cheaper than rotating by the quaternion.
    let rm = body.rot.to_rotation_matrix();
    let angvel_world = rm * body.angvel;
    let mut force = Vec3::zeros();
    let mut torque = Vec3::zeros();
    let mut contacts = 0u8;
    let r = rc.sphere_radius_m;
    for (i, p) in rc.spheres().iter().enumerate() {
        let arm = rm * p;
        let ap = axis.project_contact(&(body.pos + arm), hints.0[i]);
        hints.0[i] = Hint(ap.seg);
        if let Some(f) = contact_force(axis, rc, friction, body, &angvel_world, &arm, r, &ap) {
            force += f.force;
            torque += f.lever.cross(&f.force);
            contacts += 1;
        }
    }
    let com = axis.project(&body.pos, hints.0[MAX_SPHERES - 1]);
    hints.0[MAX_SPHERES - 1] = Hint(com.seg);
    if rc.hull_radius_m > 0.0 {
        // The body hull at the centre of mass: touches only when the rider is
        // turned far from lying on its back (module docs of `rider`).
        let ap = com;
        if let Some(f) = contact_force(
            axis,
            rc,
            friction,
            body,
            &angvel_world,
            &Vec3::zeros(),
            rc.hull_radius_m,
            &ap,
        ) {
            force += f.force;
            torque += f.lever.cross(&f.force);
            contacts += 1;
        }
    }
    let linacc = force * rc.inv_mass - Vec3::new(0.0, 0.0, G);
    // Euler's equations in the body frame: I ω' = τ - ω × I ω.
    let w = body.angvel;
    let tau = rm.inverse_transform_vector(&torque);
    let angacc = (tau - w.cross(&rc.inertia.component_mul(&w))).component_mul(&rc.inv_inertia);
    Eval {
        linacc,
        angacc,
        contact_force: force,
        contacts,
        com,
    }
}

/// The force of one contact and where it acts.
struct Contact {
    force: Vec3,
    /// From the centre of mass to the contact point, world frame.
    lever: Vec3,
}

/// Seed eq. 1-2 for one sphere of radius `r` whose centre is `arm` from the
/// centre of mass and projects onto the axis at `ap`; `None` when it does not
/// touch (no penetration, above an open rim, or the damping would pull).
#[inline]
#[allow(clippy::too_many_arguments)]
fn contact_force(
    axis: &Axis,
    rc: &RiderConsts,
    friction: Option<f64>,
    body: &Body,
    angvel_world: &Vec3,
    arm: &Vec3,
    r: f64,
    ap: &crate::geometry::AxisPoint,
) -> Option<Contact> {
    // Nearer the axis than the narrowest tube allows: no contact, no lookup.
    if ap.dist + r <= axis.min_tube_radius_m() {
        return None;
    }
    // One section lookup; the chute length, left out by `project_contact`,
    // only where the section needs it (a boundary inside the segment, a rim).
    let full;
    let (ap, sec) = match axis.section_of_segment(ap.seg) {
        Some(sec) if !(sec.is_open() && ap.s.is_nan()) => (ap, sec),
        _ => {
            full = if ap.s.is_nan() {
                axis.project(&(body.pos + arm), Hint(ap.seg))
            } else {
                *ap
            };
            (&full, axis.section_at_point(&full))
        }
    };
    // Penetration of the sphere into the wall (seed's u_i).
    let u = ap.dist + r - sec.tube_radius_m;
    if u <= 0.0 || ap.dist <= 0.0 {
        return None;
    }
    // Unit vector from the axis out to the sphere centre.
    let out = (body.pos + arm - ap.point) * (1.0 / ap.dist);
    if sec.is_open() && above_rim(axis, ap, &out, sec.open_angle_rad) {
        return None;
    }
    let lever = arm + out * r;
    let v = body.velocity_at(angvel_world, &lever);
    let v_out = out.dot(&v);
    let normal = rc.k * u + rc.c * u * v_out;
    if normal <= 0.0 {
        return None;
    }
    let v_t = v - out * v_out;
    let mu = friction.unwrap_or(sec.friction);
    let f_t =
        v_t * (-mu * normal / (v_t.norm_squared() + FRICTION_REG_MPS * FRICTION_REG_MPS).sqrt());
    Some(Contact {
        force: f_t - out * normal,
        lever,
    })
}

/// Whether the outward direction `out` at `ap` points above the rim of an open
/// section: its angle from the lowest point exceeds the open angle.
#[inline]
pub fn above_rim(
    axis: &Axis,
    ap: &crate::geometry::AxisPoint,
    out: &Vec3,
    open_angle_rad: f64,
) -> bool {
    let frame = axis.frame_at_point(ap);
    -out.dot(&frame.u) < open_angle_rad.cos()
}

/// Spring energy stored in the contacts (J): `Σ ½ k u²` over penetrating spheres.
pub fn spring_energy(axis: &Axis, rc: &RiderConsts, body: &Body, hints: &Hints) -> f64 {
    let one = |centre: Vec3, r: f64, hint: Hint| {
        let ap = axis.project(&centre, hint);
        let sec = axis.section_at(ap.s);
        let u = ap.dist + r - sec.tube_radius_m;
        if u <= 0.0 || ap.dist <= 0.0 {
            return 0.0;
        }
        let out = (centre - ap.point) / ap.dist;
        if sec.is_open() && above_rim(axis, &ap, &out, sec.open_angle_rad) {
            return 0.0;
        }
        0.5 * rc.k * u * u
    };
    let mut e = 0.0;
    for (i, p) in rc.spheres().iter().enumerate() {
        e += one(body.pos + body.rot * p, rc.sphere_radius_m, hints.0[i]);
    }
    if rc.hull_radius_m > 0.0 {
        e += one(body.pos, rc.hull_radius_m, hints.0[MAX_SPHERES - 1]);
    }
    e
}
