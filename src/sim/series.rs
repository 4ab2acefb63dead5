//! What a ride records: every step's chute position, G and contact count (for
//! judging), and the series sampled at a fixed interval (for reading and drawing).

use super::body::Body;
use super::contact::Eval;
use crate::geometry::{Axis, AxisPoint};
use crate::math::{F4, G, atan2};
use serde::Serialize;

/// Per-step record, at the integration rate.
#[derive(Debug, Clone, Default)]
pub struct Steps {
    /// Chute length of the centre of mass (m).
    pub s_m: Vec<f64>,
    /// Raw G-load (docs/model.md, "G-load and the filter": the seed paper's eq. 12).
    pub g: Vec<f64>,
    /// Contact spheres touching the wall.
    pub contacts: Vec<u8>,
}

impl Steps {
    pub fn with_capacity(n: usize) -> Self {
        Self {
            s_m: Vec::with_capacity(n),
            g: Vec::with_capacity(n),
            contacts: Vec::with_capacity(n),
        }
    }

    #[inline]
    pub fn push(&mut self, s: f64, g: f64, contacts: u8) {
        self.s_m.push(s);
        self.g.push(g);
        self.contacts.push(contacts);
    }

    pub fn len(&self) -> usize {
        self.s_m.len()
    }

    pub fn is_empty(&self) -> bool {
        self.s_m.is_empty()
    }
}

/// The state at one instant, as reported.
#[derive(Debug, Clone, Copy, Default)]
pub struct Snapshot {
    pub t_s: f64,
    pub s_m: f64,
    pub pos: [f64; 3],
    pub speed_mps: f64,
    pub g: f64,
    pub contacts: u8,
    pub roll_deg: f64,
    pub pitch_deg: f64,
    pub yaw_deg: f64,
    pub wall_angle_deg: f64,
    pub body_tilt_deg: f64,
    pub g_body: [f64; 3],
    /// The full model's water and energy budget; `None` in the seed model.
    pub full: Option<FullSnap>,
}

/// What the full model adds to a snapshot: the water at the rider and the
/// energy budget since the start (J).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FullSnap {
    pub water_speed_mps: f64,
    pub water_depth_m: f64,
    pub water_angle_deg: f64,
    /// Kinetic energy, translation and rotation.
    pub kinetic_j: f64,
    /// Potential energy against the start's height (negative below it).
    pub potential_j: f64,
    /// Energy taken by the air, by the water (negative: given by it), and by
    /// friction and the contacts' damping (the rest of the balance).
    pub loss_air_j: f64,
    pub loss_water_j: f64,
    pub loss_friction_j: f64,
}

impl FullSnap {
    fn lerp(&self, b: &FullSnap, lam: f64) -> FullSnap {
        let l = |x: f64, y: f64| x + (y - x) * lam;
        FullSnap {
            water_speed_mps: l(self.water_speed_mps, b.water_speed_mps),
            water_depth_m: l(self.water_depth_m, b.water_depth_m),
            water_angle_deg: l(self.water_angle_deg, b.water_angle_deg),
            kinetic_j: l(self.kinetic_j, b.kinetic_j),
            potential_j: l(self.potential_j, b.potential_j),
            loss_air_j: l(self.loss_air_j, b.loss_air_j),
            loss_water_j: l(self.loss_water_j, b.loss_water_j),
            loss_friction_j: l(self.loss_friction_j, b.loss_friction_j),
        }
    }
}

impl Snapshot {
    /// Reads the reported quantities off a state. Angles are relative to the
    /// section frame at the centre of mass's chute position: yaw about u, then
    /// pitch about l, then roll about t (Z-Y-X), right-handed.
    pub fn of(
        axis: &Axis,
        t_s: f64,
        body: &Body,
        eval: &Eval,
        ap: &AxisPoint,
        mass_kg: f64,
    ) -> Self {
        let f = axis.frame_at_point(ap);
        let frame = nalgebra::Matrix3::from_columns(&[f.t, f.l, f.u]);
        let rel = frame.transpose() * body.rot.to_rotation_matrix().matrix();
        // asin and acos through the fast atan2 (within 1e-10 rad): libm's took
        // a sixth of the sampling's time.
        let sp = (-rel[(2, 0)]).clamp(-1.0, 1.0);
        let d = body.pos - ap.point;
        // Pitch, roll, yaw and the wall angle in four lanes.
        let angles = F4::atan2(
            F4([sp, rel[(2, 1)], rel[(1, 0)], d.dot(&f.l)]),
            F4([
                (1.0 - sp * sp).sqrt(),
                rel[(2, 2)],
                rel[(0, 0)],
                -d.dot(&f.u),
            ]),
        );
        let [pitch, roll, yaw, wall] = angles.0;
        // Angle between the belly direction and the way to the axis: 0 lying on
        // the back against the wall, beyond 90 turned over.
        let belly = body.rot * nalgebra::Vector3::z();
        let dist = d.norm();
        let tilt = if dist > 1e-6 {
            let c = (-d.dot(&belly) / dist).clamp(-1.0, 1.0);
            atan2((1.0 - c * c).sqrt(), c)
        } else {
            0.0
        };
        let w = mass_kg * G;
        let gb = body.rot.inverse_transform_vector(&eval.contact_force) / w;
        Snapshot {
            t_s,
            s_m: ap.s,
            pos: body.pos.into(),
            speed_mps: body.linvel.norm(),
            g: eval.contact_force.norm() / w,
            contacts: eval.contacts,
            roll_deg: roll.to_degrees(),
            pitch_deg: pitch.to_degrees(),
            yaw_deg: yaw.to_degrees(),
            wall_angle_deg: wall.to_degrees(),
            body_tilt_deg: tilt.to_degrees(),
            g_body: gb.into(),
            full: None,
        }
    }

    /// Linear interpolation towards `b` by `lam` in [0, 1]; angles the short way
    /// round; the contact count of the nearer one.
    pub fn lerp(&self, b: &Snapshot, lam: f64) -> Snapshot {
        let l = |x: f64, y: f64| x + (y - x) * lam;
        let ang = |x: f64, y: f64| {
            let d = rem_360(y - x + 540.0) - 180.0;
            let v = x + d * lam;
            rem_360(v + 540.0) - 180.0
        };
        Snapshot {
            t_s: l(self.t_s, b.t_s),
            s_m: l(self.s_m, b.s_m),
            pos: [
                l(self.pos[0], b.pos[0]),
                l(self.pos[1], b.pos[1]),
                l(self.pos[2], b.pos[2]),
            ],
            speed_mps: l(self.speed_mps, b.speed_mps),
            g: l(self.g, b.g),
            contacts: if lam < 0.5 { self.contacts } else { b.contacts },
            roll_deg: ang(self.roll_deg, b.roll_deg),
            pitch_deg: l(self.pitch_deg, b.pitch_deg),
            yaw_deg: ang(self.yaw_deg, b.yaw_deg),
            wall_angle_deg: ang(self.wall_angle_deg, b.wall_angle_deg),
            body_tilt_deg: l(self.body_tilt_deg, b.body_tilt_deg),
            g_body: [
                l(self.g_body[0], b.g_body[0]),
                l(self.g_body[1], b.g_body[1]),
                l(self.g_body[2], b.g_body[2]),
            ],
            full: match (&self.full, &b.full) {
                (Some(x), Some(y)) => Some(x.lerp(y, lam)),
                _ => None,
            },
        }
    }
}

/// The time series at a fixed interval (docs/contract.md, "`series`"), struct of arrays.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct Series {
    /// Time (s).
    pub t_s: Vec<f64>,
    /// Chute length of the centre of mass (its nearest axis point) (m).
    pub s_m: Vec<f64>,
    /// Centre of mass, world frame (m).
    pub x_m: Vec<f64>,
    pub y_m: Vec<f64>,
    pub z_m: Vec<f64>,
    /// Speed of the centre of mass (m/s).
    pub speed_mps: Vec<f64>,
    /// Raw G-load, |sum of contact forces| / (m·9.81) (the seed paper's eq. 12,
    /// docs/model.md).
    pub g: Vec<f64>,
    /// `g` after the zero-phase low-pass.
    pub g_filtered: Vec<f64>,
    /// The rate of change of `g_filtered` (g/s): jerk, informative.
    pub jerk_g_per_s: Vec<f64>,
    /// Contact spheres touching the wall.
    pub contacts: Vec<u8>,
    /// Rotation about the tangent relative to the section frame (degrees).
    pub roll_deg: Vec<f64>,
    /// Rotation about the section's left axis; positive = feet lower (degrees).
    pub pitch_deg: Vec<f64>,
    /// Rotation about the section's up axis; positive = feet turned left (degrees).
    pub yaw_deg: Vec<f64>,
    /// Where the centre of mass is around the cross-section, from its lowest
    /// point, positive to the left (degrees): how high the rider climbs the wall.
    pub wall_angle_deg: Vec<f64>,
    /// Angle between the rider's belly direction and the direction from the
    /// centre of mass to the axis (degrees): 0 lying on the back against the
    /// wall, above 90 turned over.
    pub body_tilt_deg: Vec<f64>,
    /// Contact force per unit weight along body x (forward, feet first).
    pub gx: Vec<f64>,
    /// ... along body y (left).
    pub gy: Vec<f64>,
    /// ... along body z (out of the belly; +Gz presses the rider into the slide).
    pub gz: Vec<f64>,
    /// The full model only (empty in the seed's): the water at the rider's
    /// chute position, its speed (m/s), depth (m) and where its deepest
    /// point lies around the section (degrees, as `wall_angle_deg`).
    pub water_speed_mps: Vec<f64>,
    pub water_depth_m: Vec<f64>,
    pub water_angle_deg: Vec<f64>,
    /// The full model only: the energy budget since the start (J), kinetic,
    /// potential against the start's height, and what the air, the water
    /// (negative: given) and friction with the contacts' damping have taken.
    pub energy_kinetic_j: Vec<f64>,
    pub energy_potential_j: Vec<f64>,
    pub loss_air_j: Vec<f64>,
    pub loss_water_j: Vec<f64>,
    pub loss_friction_j: Vec<f64>,
}

impl Series {
    /// Room for `n` samples, the full model's columns too when `full`.
    pub fn with_capacity(n: usize, full: bool) -> Self {
        let v = || Vec::with_capacity(n);
        let f = || Vec::with_capacity(if full { n } else { 0 });
        Self {
            t_s: v(),
            s_m: v(),
            x_m: v(),
            y_m: v(),
            z_m: v(),
            speed_mps: v(),
            g: v(),
            g_filtered: v(),
            jerk_g_per_s: v(),
            contacts: Vec::with_capacity(n),
            roll_deg: v(),
            pitch_deg: v(),
            yaw_deg: v(),
            wall_angle_deg: v(),
            body_tilt_deg: v(),
            gx: v(),
            gy: v(),
            gz: v(),
            water_speed_mps: f(),
            water_depth_m: f(),
            water_angle_deg: f(),
            energy_kinetic_j: f(),
            energy_potential_j: f(),
            loss_air_j: f(),
            loss_water_j: f(),
            loss_friction_j: f(),
        }
    }

    #[inline]
    pub fn push(&mut self, s: &Snapshot) {
        self.t_s.push(s.t_s);
        self.s_m.push(s.s_m);
        self.x_m.push(s.pos[0]);
        self.y_m.push(s.pos[1]);
        self.z_m.push(s.pos[2]);
        self.speed_mps.push(s.speed_mps);
        self.g.push(s.g);
        self.contacts.push(s.contacts);
        self.roll_deg.push(s.roll_deg);
        self.pitch_deg.push(s.pitch_deg);
        self.yaw_deg.push(s.yaw_deg);
        self.wall_angle_deg.push(s.wall_angle_deg);
        self.body_tilt_deg.push(s.body_tilt_deg);
        self.gx.push(s.g_body[0]);
        self.gy.push(s.g_body[1]);
        self.gz.push(s.g_body[2]);
        if let Some(f) = &s.full {
            self.water_speed_mps.push(f.water_speed_mps);
            self.water_depth_m.push(f.water_depth_m);
            self.water_angle_deg.push(f.water_angle_deg);
            self.energy_kinetic_j.push(f.kinetic_j);
            self.energy_potential_j.push(f.potential_j);
            self.loss_air_j.push(f.loss_air_j);
            self.loss_water_j.push(f.loss_water_j);
            self.loss_friction_j.push(f.loss_friction_j);
        }
    }

    /// The full model's columns, named, in the result document's order
    /// (all empty in the seed model).
    pub fn full_columns(&self) -> [(&'static str, &Vec<f64>); 8] {
        [
            ("water_speed_mps", &self.water_speed_mps),
            ("water_depth_m", &self.water_depth_m),
            ("water_angle_deg", &self.water_angle_deg),
            ("energy_kinetic_j", &self.energy_kinetic_j),
            ("energy_potential_j", &self.energy_potential_j),
            ("loss_air_j", &self.loss_air_j),
            ("loss_water_j", &self.loss_water_j),
            ("loss_friction_j", &self.loss_friction_j),
        ]
    }

    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }
}

/// `z.rem_euclid(360.0)`, bit for bit, without the division for the values
/// an interpolation of two angles in (-180, 180] gives (0 to 1080): each
/// subtraction is exact there (Sterbenz), as `fmod` is.
fn rem_360(z: f64) -> f64 {
    if (0.0..360.0).contains(&z) {
        z
    } else if (360.0..720.0).contains(&z) {
        z - 360.0
    } else if (720.0..1080.0).contains(&z) {
        z - 720.0
    } else {
        z.rem_euclid(360.0)
    }
}

#[cfg(test)]
mod tests {
    use super::rem_360;

    /// The shortcut is `rem_euclid` bit for bit, on a dense sweep of the
    /// range an interpolation gives, its edges and values outside it.
    #[test]
    fn rem_360_is_rem_euclid() {
        let mut z = vec![0.0, -0.0, 360.0, 720.0, 1080.0, -1e-300, 359.99999999999994];
        z.extend([
            f64::MIN_POSITIVE,
            719.9999999999999,
            1079.9999999999998,
            -725.5,
            5000.25,
        ]);
        z.extend((0..200_000).map(|k| -100.0 + k as f64 * 0.00637));
        for x in z {
            assert_eq!(rem_360(x).to_bits(), x.rem_euclid(360.0).to_bits(), "{x}");
        }
    }
}
