//! The start pose: the rider lying on its back, feet first, at rest on the
//! bottom of the section at `start_s_m`, each sphere sunk by its static
//! penetration, so the ride starts without a drop or a bounce.

use super::body::{Body, RiderConsts};
use super::contact::Hints;
use crate::geometry::{Axis, Frame, Hint, Vec3};
use crate::input::InputError;
use crate::math::G;
use crate::rider::MAX_SPHERES;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

/// The rest pose and the projection hints that go with it.
pub struct Rest {
    pub body: Body,
    pub hints: Hints,
}

/// Places the rider at rest at chute length `s`, moving at `speed` along
/// the tangent: the centre-of-mass height above the section bottom, the pitch
/// and the roll at which every sphere sits at its static depth in the wall
/// ([`Placement::equal_depths`]), then refined to static balance with the
/// real contact law ([`Placement::balance`]).
pub fn rest_pose(axis: &Axis, rc: &RiderConsts, s: f64, speed: f64) -> Result<Rest, InputError> {
    let at = Placement::new(axis, rc, s)?;
    let mut x = at.equal_depths();
    if rc.inflated.is_some() {
        // The equal depths are the seed's rigid spheres': sink the inflated
        // tube from there until it carries the weight, then balance.
        x = at.settle(x);
    }
    if rc.n_spheres >= 3 {
        x = at.balance(x);
    }
    // An under-determined rider (fewer than 3 spheres) settles on a least-squares
    // pose; a failed solve only costs a small initial bounce, so accept it unless
    // it is far off.
    if !x.iter().all(|v| v.is_finite()) || x.y.abs() > 1.0 || x.z.abs() > 1.0 {
        return Err(InputError::one(
            "rider",
            format!("the rider cannot be placed at rest at s = {s} m"),
        ));
    }
    let (pos, rot) = at.pose(&x);
    let mut hints = Hints::new(at.hint);
    for (k, p) in rc.spheres().iter().enumerate() {
        hints.0[k] = crate::geometry::Hint(axis.project(&(pos + rot * p), at.hint).seg);
    }
    for (k, p) in rc
        .inflated
        .iter()
        .flat_map(|i| i.samples().iter())
        .enumerate()
    {
        hints.1[k] = crate::geometry::Hint(axis.project(&(pos + rot * p), at.hint).seg);
    }
    Ok(Rest {
        body: Body {
            pos,
            linvel: at.frame.t * speed,
            rot: UnitQuaternion::from_rotation_matrix(&rot),
            angvel: Vec3::zeros(),
        },
        hints,
    })
}

/// The rider at one chute length, posed by `x` = (height of the centre of
/// mass along u, pitch about l, roll about t) in the section's frame.
struct Placement<'a> {
    axis: &'a Axis,
    rc: &'a RiderConsts,
    frame: Frame,
    origin: Vec3,
    basis: Matrix3<f64>,
    hint: Hint,
    /// The distance from the axis at which a sphere carries its static load (m).
    target: f64,
}

impl<'a> Placement<'a> {
    /// Refuses a rider whose spheres do not fit the section at `s`.
    fn new(axis: &'a Axis, rc: &'a RiderConsts, s: f64) -> Result<Self, InputError> {
        let frame = axis.frame_at(s);
        let origin = axis.point_at(s);
        let basis = Matrix3::from_columns(&[frame.t, frame.l, frame.u]);
        let sec = *axis.section_at(s);
        let r = rc.sphere_radius_m;
        let n = rc.n_spheres as f64;
        // Load on the bottom: the part of gravity pressing towards -u.
        let press = (frame.u.z).max(0.0);
        let depth = rc.mass_kg * G * press / (n * rc.k);
        let target = sec.tube_radius_m - r + depth;

        let widest = rc.spheres().iter().map(|p| p.y.abs()).fold(0.0, f64::max);
        if widest + r >= sec.tube_radius_m
            || rc
                .spheres()
                .iter()
                .any(|p| p.x.abs() > 5.0 * sec.tube_radius_m + 5.0)
        {
            return Err(InputError::one(
                "rider",
                format!(
                    "the rider's contact spheres reach {:.3} m to the side and do not fit the tube of radius {} m at s = {s} m",
                    widest + r,
                    sec.tube_radius_m
                ),
            ));
        }
        Ok(Placement {
            axis,
            rc,
            frame,
            origin,
            basis,
            hint: axis.hint_at(s),
            target,
        })
    }

    fn pose(&self, x: &Vec3) -> (Vec3, Rotation3<f64>) {
        let local = Rotation3::from_axis_angle(&Vec3::y_axis(), x.y)
            * Rotation3::from_axis_angle(&Vec3::x_axis(), x.z);
        let world = Rotation3::from_matrix_unchecked(self.basis) * local;
        (self.origin + self.frame.u * x.x, world)
    }

    /// Each sphere's distance from the axis less the target.
    fn residual(&self, x: &Vec3, out: &mut [f64]) {
        let (pos, rot) = self.pose(x);
        for (k, p) in self.rc.spheres().iter().enumerate() {
            let c = pos + rot * p;
            out[k] = self.axis.project(&c, self.hint).dist - self.target;
        }
    }

    /// The pose with every sphere at the target depth: three unknowns, one
    /// equation per sphere, by damped Gauss-Newton from lying flat; with more
    /// than three spheres, the least-squares pose.
    fn equal_depths(&self) -> Vec3 {
        let m = self.rc.n_spheres;
        let lowest = self
            .rc
            .spheres()
            .iter()
            .map(|p| p.z)
            .fold(f64::INFINITY, f64::min);
        let mut x = Vec3::new(-self.target - lowest, 0.0, 0.0);
        let mut res = [0.0; MAX_SPHERES];
        let mut trial = [0.0; MAX_SPHERES];
        let mut jac = [[0.0; 3]; MAX_SPHERES];
        let norm2 = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>();
        self.residual(&x, &mut res[..m]);
        let mut lambda = 1e-6;
        for _ in 0..100 {
            if norm2(&res[..m]).sqrt() < 1e-10 {
                break;
            }
            for j in 0..3 {
                let mut xp = x;
                xp[j] += 1e-7;
                self.residual(&xp, &mut trial[..m]);
                for k in 0..m {
                    jac[k][j] = (trial[k] - res[k]) / 1e-7;
                }
            }
            let mut jtj = Matrix3::zeros();
            let mut jtr = Vec3::zeros();
            for k in 0..m {
                let row = Vec3::from(jac[k]);
                jtj += row * row.transpose();
                jtr += row * res[k];
            }
            let step = (jtj + Matrix3::identity() * lambda)
                .try_inverse()
                .map(|inv| -(inv * jtr));
            let Some(step) = step else { break };
            let xn = x + step;
            self.residual(&xn, &mut trial[..m]);
            let (before, after) = (norm2(&res[..m]), norm2(&trial[..m]));
            if after < before {
                x = xn;
                res[..m].copy_from_slice(&trial[..m]);
                lambda = (lambda * 0.3).max(1e-12);
                // More spheres than unknowns leave a residual that no pose
                // removes (a head or a hand sits higher than the heels): stop
                // once a step no longer buys a part in 1e12 of it.
                if before - after <= 1e-12 * before {
                    break;
                }
            } else if lambda > 1e3 {
                // Damped to a crawl without progress: the pose is as close as
                // this start gets.
                break;
            } else {
                lambda *= 10.0;
            }
        }
        x
    }

    /// The accelerations at rest in pose `x` (in g, and g-equivalents for
    /// pitch and roll) under the real contact law.
    fn imbalance(&self, x: &Vec3, out: &mut [f64; 3]) {
        let rc = self.rc;
        let (pos, rot) = self.pose(x);
        let body = Body {
            pos,
            linvel: Vec3::zeros(),
            rot: UnitQuaternion::from_rotation_matrix(&rot),
            angvel: Vec3::zeros(),
        };
        let mut h = Hints::new(self.hint);
        let e = super::contact::evaluate(self.axis, rc, None, &body, &mut h);
        out[0] = e.linacc.dot(&self.frame.u) / G;
        out[1] = e.angacc.y * rc.inertia.y / (rc.mass_kg * G);
        out[2] = e.angacc.x * rc.inertia.x / (rc.mass_kg * G);
    }

    /// `x` moved along u to where the wall carries the weight, pitch and roll
    /// kept: bisection on the acceleration along u, between `x` and 0.3 m
    /// lower (the contact force only grows as the rider sinks).
    fn settle(&self, x: Vec3) -> Vec3 {
        let lift = |h: f64| {
            let mut b = [0.0; 3];
            self.imbalance(&Vec3::new(h, x.y, x.z), &mut b);
            b[0]
        };
        let (mut lo, mut hi) = (x.x - 0.3, x.x);
        if lift(hi) >= 0.0 || lift(lo) <= 0.0 {
            return x;
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if lift(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Vec3::new(0.5 * (lo + hi), x.y, x.z)
    }

    /// Refines `x` to static balance: no acceleration along u and no pitch or
    /// roll acceleration, the rider held at rest. The equal-depth pose assumed
    /// equal loads; they are not (the heel carries about a third), and
    /// starting off balance would bounce. Newton, stopping when it stops helping.
    fn balance(&self, mut x: Vec3) -> Vec3 {
        let mut b = [0.0; 3];
        self.imbalance(&x, &mut b);
        for _ in 0..30 {
            let nb = Vec3::from(b).norm();
            if nb < 1e-9 {
                break;
            }
            let mut jm = Matrix3::zeros();
            for j in 0..3 {
                let mut xp = x;
                xp[j] += 1e-7;
                let mut bp = [0.0; 3];
                self.imbalance(&xp, &mut bp);
                for k in 0..3 {
                    jm[(k, j)] = (bp[k] - b[k]) / 1e-7;
                }
            }
            let Some(inv) = jm.try_inverse() else { break };
            let xn = x - inv * Vec3::from(b);
            let mut bn = [0.0; 3];
            self.imbalance(&xn, &mut bn);
            if Vec3::from(bn).norm() >= nb {
                break;
            }
            x = xn;
            b = bn;
        }
        x
    }
}
