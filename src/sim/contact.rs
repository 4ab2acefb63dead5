//! The force model (docs/model.md, "Contact and forces": the seed paper's eq.
//! 1-5): penalty normal force `k·u + c·u·du/dt` towards
//! the axis at each contact sphere, regularised Coulomb friction, gravity, and
//! the resulting accelerations.

use super::body::{Body, RiderConsts};
use super::water::{self, Water};
use crate::geometry::lanes::Projections4;
use crate::geometry::{Axis, AxisPoint, Hint, Vec3};
use crate::math::{F4, G, LANES, M4, Points4, atan2};
use crate::rider::{MAX_SAMPLES, MAX_SPHERES};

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
    /// Sum of every force but gravity, world frame (N): the contact forces
    /// (normal and friction), and in the full model the air's drag. What an
    /// accelerometer on the rider feels; G is its size over the weight.
    pub contact_force: Vec3,
    /// How many contact zones (spheres, and the hull) touch the wall with a
    /// positive normal force.
    pub contacts: u8,
    /// The centre of mass projected onto the axis (for the hull, and reused by
    /// the ride loop so it is projected once per step).
    pub com: AxisPoint,
    /// The power of the air's and the water's forces on the rider (W): the
    /// full model's energy budget. Zero in the seed model.
    pub air_power_w: f64,
    pub water_power_w: f64,
}

/// Per-sphere warm starts for the axis projection, then per sample of an
/// inflated vehicle's tube, its halves' last folds about each fold line
/// (rad) and the fold line last chosen ([`super::inflated`]).
#[derive(Debug, Clone, Copy)]
pub struct Hints(
    pub [Hint; MAX_SPHERES],
    pub [Hint; MAX_SAMPLES],
    pub [f64; 2 * super::inflated::FOLD_LINES],
    pub usize,
);

impl Hints {
    pub fn new(h: Hint) -> Self {
        Self(
            [h; MAX_SPHERES],
            [h; MAX_SAMPLES],
            [0.0; 2 * super::inflated::FOLD_LINES],
            0,
        )
    }
}

/// Forces and accelerations for `body`, with contact spheres projected onto the
/// axis from `hints` (updated). `friction` overrides the design's when given.
///
/// The contact zones go through batches of four lanes
/// ([`crate::geometry::lanes`], [`super::body::Batch`]): up to three spheres
/// and the hull in one (the seed's riders), up to seven spheres and the hull
/// in two. Either way gives the bits of going sphere by sphere (tests below).
/// An inflated vehicle touches with its tube instead ([`super::inflated`]).
#[inline(always)]
pub fn evaluate(
    axis: &Axis,
    rc: &RiderConsts,
    friction: Option<f64>,
    body: &Body,
    hints: &mut Hints,
) -> Eval {
    if let Some(inf) = &rc.inflated {
        return super::inflated::evaluate(axis, rc, inf, friction, body, hints);
    }
    let rm = body.rot.to_rotation_matrix();
    let w = rm * body.angvel;
    let mut sum = Sum::default();
    let mut com = None;
    // The seed's riders have one batch, the full model's bodies two; the
    // last holds the centre of mass. One call site: two (the first batch,
    // then the second when there is one) ran 20 % more instructions per
    // seed ride, the batch no longer kept in registers.
    for b in &rc.batches[..rc.n_batches] {
        com = Some(batch(axis, rc, friction, body, &rm, &w, b, hints, &mut sum));
    }
    let com = com.expect("at least one batch");
    accelerations(rc, body, &rm, sum.force, sum.torque, sum.contacts, com)
}

/// The summed contact forces, their moment about the centre of mass, and how
/// many zones touch.
#[derive(Default)]
struct Sum {
    force: Vec3,
    torque: Vec3,
    contacts: u8,
}

impl Sum {
    #[inline(always)]
    fn add(&mut self, force: Vec3, lever: Vec3) {
        self.force += force;
        self.torque += lever.cross(&force);
        self.contacts += 1;
    }
}

/// [`evaluate`] sphere by sphere: the reference the batches are tested against.
#[cfg(test)]
fn evaluate_one_by_one(
    axis: &Axis,
    rc: &RiderConsts,
    friction: Option<f64>,
    body: &Body,
    hints: &mut Hints,
) -> Eval {
    // One matrix for every rotation below: cheaper than rotating by the quaternion.
    let rm = body.rot.to_rotation_matrix();
    let angvel_world = rm * body.angvel;
    let mut sum = Sum::default();
    let r = rc.sphere_radius_m;
    for (i, p) in rc.spheres().iter().enumerate() {
        let arm = rm * p;
        let ap = axis.project_contact(&(body.pos + arm), hints.0[i]);
        hints.0[i] = Hint(ap.seg);
        if let Some(f) = contact_force(axis, rc, friction, body, &angvel_world, &arm, r, &ap) {
            sum.add(f.force, f.lever);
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
            sum.add(f.force, f.lever);
        }
    }
    accelerations(rc, body, &rm, sum.force, sum.torque, sum.contacts, com)
}

/// One batch of four lanes of [`evaluate`], its forces added to `sum` in
/// lane order; the centre of mass's projection (the last lane's: the true
/// one when the batch holds it).
/// Lanes whose section has a boundary inside the segment or a rim take the
/// one-sphere [`contact_force`].
///
/// It runs for every batch of every force evaluation: its pieces are
/// `#[inline(always)]`, so they compile into it with no calls between them.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn batch(
    axis: &Axis,
    rc: &RiderConsts,
    friction: Option<f64>,
    body: &Body,
    rm: &nalgebra::Rotation3<f64>,
    angvel_world: &Vec3,
    b: &super::body::Batch,
    hints: &mut Hints,
    sum: &mut Sum,
) -> AxisPoint {
    const LAST: usize = LANES - 1;
    let cx = Ctx {
        axis,
        rc,
        friction,
        body,
        w: angvel_world,
    };
    let centres = Centres::of(rm, b, &body.pos);
    let ap = project_lanes(axis, &centres.q, b, hints);
    let walls = Walls::of(axis, rc, friction, &ap);
    let forces = lane_forces(&cx, b, &centres, &ap, &walls);
    let com = ap.get(LAST);
    if !walls.alone.iter().any(|&a| a) {
        // Every lane computed above (nearly always). Kept apart from the loop
        // below: one loop for both ran 3.7 % more instructions per ride.
        for k in 0..LANES {
            if b.used[k] && forces.touch.lane(k) {
                sum.add(forces.f.get(k), forces.lever.get(k));
            }
        }
        return com;
    }
    add_mixed(&cx, b, &centres.arm, &ap, &walls, &forces, sum);
    com
}

/// What one force evaluation's batches share: the axis, the rider, the
/// friction override and the body's state, its angular velocity in the
/// world frame.
struct Ctx<'a> {
    axis: &'a Axis,
    rc: &'a RiderConsts,
    friction: Option<f64>,
    body: &'a Body,
    w: &'a Vec3,
}

/// A batch's contact zones in the world frame, lane by lane: the arms from
/// the centre of mass and the centres.
struct Centres {
    arm: Points4,
    q: Points4,
}

impl Centres {
    /// The arms `rm * p` and centres `pos + arm` of batch `b`, in
    /// nalgebra's order of terms.
    #[inline(always)]
    fn of(rm: &nalgebra::Rotation3<f64>, b: &super::body::Batch, pos: &Vec3) -> Centres {
        let m = rm.matrix();
        let p = &b.p;
        let row = |i: usize| (p.x * m[(i, 0)] + p.y * m[(i, 1)]) + p.z * m[(i, 2)];
        let arm = Points4 {
            x: row(0),
            y: row(1),
            z: row(2),
        };
        let q = Points4 {
            x: arm.x + pos.x,
            y: arm.y + pos.y,
            z: arm.z + pos.z,
        };
        Centres { arm, q }
    }
}

/// The centres `q` of batch `b` projected onto the axis, each lane from its
/// hint; the lanes that own a hint write their segment back.
#[inline(always)]
fn project_lanes(
    axis: &Axis,
    q: &Points4,
    b: &super::body::Batch,
    hints: &mut Hints,
) -> Projections4 {
    // Fixed-length copies (a slice would call memcpy); the slots are below
    // MAX_SPHERES, a power of two, so the mask takes the bounds checks away.
    const MASK: usize = MAX_SPHERES - 1;
    let lane_hints: [Hint; LANES] = std::array::from_fn(|k| hints.0[b.slot[k] & MASK]);
    let ap = axis.project4(q, &lane_hints);
    for k in 0..LANES {
        if b.writes[k] {
            hints.0[b.slot[k] & MASK] = Hint(ap.seg[k]);
        }
    }
    ap
}

/// Per lane, the wall at its projection: the section's tube radius and
/// friction (the override, or the section's, times the rider's factor), or
/// `alone` where the section is open and the lane takes the one-sphere path.
struct Walls {
    tube: F4,
    mu: F4,
    alone: [bool; LANES],
}

impl Walls {
    /// The walls at projections `ap`: one section's, splatted, when every
    /// lane is on one closed segment (nearly always), else lane by lane.
    #[inline(always)]
    fn of(axis: &Axis, rc: &RiderConsts, friction: Option<f64>, ap: &Projections4) -> Walls {
        let mut tube = F4::default();
        let mut mu = F4::default();
        let mut alone = [false; LANES];
        let mut sec0 = None;
        if ap.seg.iter().all(|&g| g == ap.seg[0]) {
            sec0 = axis.section_of_segment(ap.seg[0]).filter(|s| !s.is_open());
        }
        if let Some(sec) = sec0 {
            tube = F4::splat(sec.tube_radius_m);
            mu = F4::splat(friction.unwrap_or(sec.friction) * rc.friction_factor);
        } else {
            for k in 0..LANES {
                match axis.section_of_segment(ap.seg[k]) {
                    Some(sec) if !sec.is_open() => {
                        tube[k] = sec.tube_radius_m;
                        mu[k] = friction.unwrap_or(sec.friction) * rc.friction_factor;
                    }
                    _ => alone[k] = true,
                }
            }
        }
        Walls { tube, mu, alone }
    }
}

/// Every lane's contact force, its lever from the centre of mass, and
/// whether the lane touches (penetrating, off the axis, pushing outwards).
struct LaneForces {
    f: Points4,
    lever: Points4,
    touch: M4,
}

/// Seed eq. 1-2 in every lane, in [`contact_force`]'s order of operations:
/// the penetration, the normal force with its damping, and the regularised
/// friction against the sliding velocity.
#[inline(always)]
fn lane_forces(
    cx: &Ctx<'_>,
    b: &super::body::Batch,
    c: &Centres,
    ap: &Projections4,
    walls: &Walls,
) -> LaneForces {
    let (arm, q, radius, rc) = (&c.arm, &c.q, b.radius, cx.rc);
    let (w, v0) = (cx.w, cx.body.linvel);
    let dist = ap.dist;
    let u = (dist + radius) - walls.tube;
    let inv = F4::splat(1.0) / dist;
    let (ox, oy, oz) = (
        (q.x - ap.point.x) * inv,
        (q.y - ap.point.y) * inv,
        (q.z - ap.point.z) * inv,
    );
    let lever = Points4 {
        x: arm.x + ox * radius,
        y: arm.y + oy * radius,
        z: arm.z + oz * radius,
    };
    let (lx, ly, lz) = (lever.x, lever.y, lever.z);
    let vx = (lz * w.y - ly * w.z) + v0.x;
    let vy = (lx * w.z - lz * w.x) + v0.y;
    let vz = (ly * w.x - lx * w.y) + v0.z;
    let v_out = (ox * vx + oy * vy) + oz * vz;
    let normal = u * rc.k + (u * rc.c) * v_out;
    let (tx, ty, tz) = (vx - ox * v_out, vy - oy * v_out, vz - oz * v_out);
    let coef = (-walls.mu * normal)
        / (((tx * tx + ty * ty) + tz * tz) + FRICTION_REG_MPS * FRICTION_REG_MPS).sqrt();
    let f = Points4 {
        x: tx * coef - ox * normal,
        y: ty * coef - oy * normal,
        z: tz * coef - oz * normal,
    };
    let zero = F4::splat(0.0);
    let touch = u.gt(zero) & dist.gt(zero) & normal.gt(zero);
    LaneForces { f, lever, touch }
}

/// The used lanes' forces added to `sum` in lane order when some lanes are
/// alone on their `walls`: those by the one-sphere [`contact_force`], the
/// rest as computed in `forces`.
#[inline(always)]
fn add_mixed(
    cx: &Ctx<'_>,
    b: &super::body::Batch,
    arm: &Points4,
    ap: &Projections4,
    walls: &Walls,
    forces: &LaneForces,
    sum: &mut Sum,
) {
    for k in 0..LANES {
        if !b.used[k] {
            continue;
        }
        let c = if walls.alone[k] {
            let a = ap.get(k);
            contact_force(
                cx.axis,
                cx.rc,
                cx.friction,
                cx.body,
                cx.w,
                &arm.get(k),
                b.radius[k],
                &a,
            )
        } else if forces.touch.lane(k) {
            Some(Contact {
                force: forces.f.get(k),
                lever: forces.lever.get(k),
            })
        } else {
            None
        };
        if let Some(c) = c {
            sum.add(c.force, c.lever);
        }
    }
}

/// The accelerations from the summed contact force and torque.
#[inline]
pub(super) fn accelerations(
    rc: &RiderConsts,
    body: &Body,
    rm: &nalgebra::Rotation3<f64>,
    force: Vec3,
    torque: Vec3,
    contacts: u8,
    com: AxisPoint,
) -> Eval {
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
        air_power_w: 0.0,
        water_power_w: 0.0,
    }
}

/// Adds the full model's terms to an evaluation of `body` (docs/model.md,
/// "Models"): the air's drag `-½ ρ C_d A |v| v` at the centre of mass
/// (`rider`, "Air drag"); the water's push towards its velocity
/// ([`super::water`]); and the rider's effort to stay on the back (`rider`,
/// "Holding position"). The air and the water act on the body's surface, so
/// they are felt like the contact forces (they are in G); the effort is a
/// couple the rider braces against the wall, so it needs a contact and adds
/// no force.
#[inline(always)]
pub fn add_full_model(rc: &RiderConsts, water: &Water, body: &Body, e: &mut Eval) {
    let v = body.linvel;
    let air = v * (-rc.drag_per_kg * v.norm());
    let mut acc = air;
    e.air_power_w = rc.mass_kg * air.dot(&v);
    e.water_power_w = 0.0;
    let com = e.com;
    if e.contacts > 0 && com.dist > 1e-9 {
        let out = (body.pos - com.point) * (1.0 / com.dist);
        let w = water.at(com.s);
        if w.speed_mps > 0.0 {
            // The angle δ between the rider's direction from the axis and the
            // water's deepest point, less the angle its half width spans (the
            // body's near edge is that much closer): off = max(δ - a, 0),
            // by its cosine, with no trigonometry.
            let c = (out.dot(&w.down) / w.down.norm()).clamp(-1.0, 1.0);
            let cos_off = if c >= w.cos_half_width {
                1.0
            } else {
                c * w.cos_half_width + (1.0 - c * c).sqrt() * w.sin_half_width
            };
            if cos_off > w.cos_half_arc {
                let depth = w.tube_radius_m * (cos_off - w.cos_half_arc);
                let dv = w.t * w.speed_mps - v;
                let dv = dv - out * out.dot(&dv);
                let k = rc.water_drag_per_kg * depth.min(rc.body_depth_m);
                let along = dv.dot(&w.t);
                let a = if along > 0.0 {
                    // Slower than the water: the rider dams the band of the
                    // stream it covers (sim::blocking), and the drag form
                    // gives the push across the stream.
                    let side = dv - w.t * along;
                    let x = w.tube_radius_m * out.dot(&w.across) / w.across.norm();
                    let push = blocked_push_n(rc, &w, x, along, depth);
                    side * (k * side.norm()) + w.t * (push * rc.inv_mass)
                } else {
                    // Faster than the water, the body planes on it (sim::water).
                    dv * (k * rc.planing_factor * dv.norm())
                };
                acc += a;
                e.water_power_w = rc.mass_kg * a.dot(&v);
            }
        }
        if rc.hold_max_nm > 0.0 {
            // Turn the back towards the wall about the body's long axis.
            let rm = body.rot.to_rotation_matrix();
            let (x, z) = (rm * Vec3::x(), rm * Vec3::z());
            let want = -out;
            let want = want - x * x.dot(&want);
            let err = atan2(z.cross(&want).dot(&x), z.dot(&want));
            let tau = (rc.hold_k * err - rc.hold_c * body.angvel.x)
                .clamp(-rc.hold_max_nm, rc.hold_max_nm);
            e.angacc.x += tau * rc.inv_inertia.x;
        }
    }
    e.linacc += acc;
    e.contact_force += acc * rc.mass_kg;
}

/// The push (N) along the stream on a rider slower than the water by
/// `rel_speed_mps` whose middle lies `x_m` across the surface from the
/// water's deepest point (docs/model.md, "Flowing water"): the band of the
/// stream under the rider's width, its wetted area taken from the section's
/// by the share a parabola of the water's depth and surface width gives
/// (a circle's segment to second order in its half-arc), dams against the
/// rider as against a plate across a channel of the band's width and mean
/// depth (sim::blocking). The rider blocks the stream up to the body's
/// depth; a stream deeper than the body flows over it, and from twice the
/// body's depth on (`near_depth_m` at the rider's near edge) only the drag
/// form pushes.
#[inline]
fn blocked_push_n(
    rc: &RiderConsts,
    w: &water::WaterAt,
    x_m: f64,
    rel_speed_mps: f64,
    near_depth_m: f64,
) -> f64 {
    let c = w.surface_half_width_m;
    let (x1, x2) = (
        (x_m - rc.half_width_m).max(-c),
        (x_m + rc.half_width_m).min(c),
    );
    if x2 <= x1 || c <= 0.0 {
        return 0.0;
    }
    let share = ((x2 - x1) - (x2 * x2 * x2 - x1 * x1 * x1) / (3.0 * c * c)) / (4.0 / 3.0 * c);
    let band = x2 - x1;
    let mean_depth = (share * w.area_m2 / band).min(rc.body_depth_m);
    let dam = super::blocking::dammed_force_n(band, mean_depth, rel_speed_mps, rc.body_depth_m);
    let drag = rc.water_drag_per_kg
        * rc.mass_kg
        * near_depth_m.min(rc.body_depth_m)
        * rel_speed_mps
        * rel_speed_mps;
    let blocked = (2.0 - near_depth_m / rc.body_depth_m).clamp(0.0, 1.0);
    blocked * dam + (1.0 - blocked) * drag
}

/// The force of one contact and where it acts.
pub(super) struct Contact {
    pub force: Vec3,
    /// From the centre of mass to the contact point, world frame.
    pub lever: Vec3,
}

/// Seed eq. 1-2 for one sphere of radius `r` whose centre is `arm` from the
/// centre of mass and projects onto the axis at `ap`; `None` when it does not
/// touch (no penetration, above an open rim, or the damping would pull).
#[inline]
#[allow(clippy::too_many_arguments)]
pub(super) fn contact_force(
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
    let mu = friction.unwrap_or(sec.friction) * rc.friction_factor;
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

/// Spring energy stored in the contacts (J): `Σ ½ k u²` over penetrating
/// spheres; an inflated vehicle's, its tube's and folds' and the hull's.
pub fn spring_energy(axis: &Axis, rc: &RiderConsts, body: &Body, hints: &Hints) -> f64 {
    if let Some(inf) = &rc.inflated {
        let mut h = *hints;
        return super::inflated::contacts(axis, rc, inf, None, body, &mut h)
            .1
            .spring_j;
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rider::Rider;
    use crate::test_support::{example_axes, lcg};
    use nalgebra::UnitQuaternion;

    fn bits(v: &Vec3) -> [u64; 3] {
        [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
    }

    /// The four-lane evaluation gives the bits of the one-by-one evaluation
    /// (forces, accelerations, contact count, the centre's projection and
    /// the updated hints) for bodies in, against and through the wall, turned
    /// every way, on arcs, lines, a spline and an open section, for every
    /// preset, with the hints sometimes disagreeing.
    #[test]
    fn lanes_give_the_bits_of_one_by_one() {
        let mut rng = 11u64;
        let mut touching = 0;
        let mut n = 0;
        for axis in example_axes() {
            for (preset, model) in ["adult", "child", "heavy", "tube", "double-tube", "raft"]
                .into_iter()
                .flat_map(|p| super::super::options::Model::ALL.map(|m| (p, m)))
            {
                let rc = RiderConsts::for_model(&Rider::preset(preset).expect("preset"), model);
                if rc.inflated.is_some() {
                    // The full model's vehicles touch with their inflated
                    // tube (sim::inflated, tested there).
                    continue;
                }
                for _ in 0..1500 {
                    let mut r = || lcg(&mut rng) - 0.5;
                    let s = (r() * 1.1 + 0.5) * axis.length_m();
                    let f = axis.frame_at(s);
                    let reach = 0.5 * axis.max_tube_radius_m();
                    let pos = axis.point_at(s) + f.l * (r() * reach) - f.u * (r() + 0.5) * reach;
                    let body = Body {
                        pos,
                        linvel: Vec3::new(r(), r(), r()) * 20.0,
                        rot: UnitQuaternion::from_scaled_axis(Vec3::new(r(), r(), r()) * 7.0),
                        angvel: Vec3::new(r(), r(), r()) * 6.0,
                    };
                    let mut h = Hints::new(axis.hint_at(s));
                    if r() < -0.3 {
                        for k in 0..rc.n_spheres {
                            h.0[k] = axis.hint_at(s + r() * 4.0);
                        }
                    }
                    let friction = if r() < 0.0 { None } else { Some(0.1) };
                    let (mut ha, mut hb) = (h, h);
                    let a = evaluate(&axis, &rc, friction, &body, &mut ha);
                    let b = evaluate_one_by_one(&axis, &rc, friction, &body, &mut hb);
                    let at = format!("{preset} {model:?} at s {s}");
                    assert_eq!(bits(&a.linacc), bits(&b.linacc), "{at}");
                    assert_eq!(bits(&a.angacc), bits(&b.angacc), "{at}");
                    assert_eq!(bits(&a.contact_force), bits(&b.contact_force), "{at}");
                    assert_eq!(a.contacts, b.contacts, "{at}");
                    assert_eq!(a.com, b.com, "{at}");
                    assert_eq!(ha.0, hb.0, "{at}");
                    touching += usize::from(a.contacts > 0);
                    n += 1;
                }
            }
        }
        // Most of the bodies touch the wall, so the contact arithmetic is compared.
        assert!(touching * 2 > n, "{touching} of {n} touch");
    }
}
