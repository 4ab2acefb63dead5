//! One piece of the axis (a straight line, a circular arc or a cubic of the CAD
//! spline) and the exact local queries on it: point, tangent, curvature and
//! nearest point, all in terms of the arc length `sigma` from the piece's start.

use super::Vec3;
use crate::math::atan2;

/// Below this |z × t| the tangent counts as vertical and the left vector is carried.
pub(crate) const VERTICAL_EPS: f64 = 1e-9;

/// Gauss-Legendre nodes and weights on [-1, 1], 5 points: exact for degree 9, and
/// |P'(u)| of a short cubic piece is smooth enough that this is at round-off.
const GL5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

#[derive(Debug, Clone)]
pub(crate) enum Shape {
    /// `p(sigma) = p0 + t * sigma`.
    Line { p0: Vec3, t: Vec3 },
    /// Circle of radius `r` around `c`; at its start the axis is at `c - r*n0` heading
    /// `t0`; it turns about `b = t0 × n0` through `angle` radians.
    Arc {
        c: Vec3,
        r: f64,
        n0: Vec3,
        t0: Vec3,
        b: Vec3,
        angle: f64,
        /// `(cos angle, sin angle)`: the end's in-plane direction, so that the
        /// projection decides "inside the angle" without trigonometry.
        end_dir: (f64, f64),
    },
    /// `P(u) = a + b u + c u² + d u³` for `u` in `[0, h]` (chord-length parameter).
    Cubic {
        a: Vec3,
        b: Vec3,
        c: Vec3,
        d: Vec3,
        h: f64,
    },
}

/// The nearest point of one segment to a query point.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Local {
    /// Arc length from the segment start, in `[0, len]`.
    pub sigma: f64,
    pub point: Vec3,
    pub dist2: f64,
    /// -1 when clamped to the start, +1 when clamped to the end, else 0.
    pub clamped: i8,
}

impl Local {
    /// The projection of `q` onto `point`, at arc length `sigma`.
    #[inline(always)]
    fn of(q: &Vec3, point: Vec3, sigma: f64, clamped: i8) -> Local {
        Local {
            sigma,
            point,
            dist2: (q - point).norm_squared(),
            clamped,
        }
    }
}

#[derive(Debug, Clone)]
pub(crate) struct Segment {
    /// Chute length at the segment's start.
    pub s0: f64,
    /// Arc length of the segment.
    pub len: f64,
    pub shape: Shape,
    /// Left vector at the start, carried through vertical stretches.
    pub left0: Vec3,
}

impl Segment {
    /// Point at arc length `sigma` from the start.
    pub fn point(&self, sigma: f64) -> Vec3 {
        match &self.shape {
            Shape::Line { p0, t } => p0 + t * sigma,
            Shape::Arc { c, r, n0, t0, .. } => {
                let phi = sigma / r;
                c + (t0 * phi.sin() - n0 * phi.cos()) * *r
            }
            Shape::Cubic { a, b, c, d, .. } => {
                let u = self.u_at(sigma);
                a + (b + (c + d * u) * u) * u
            }
        }
    }

    /// Unit tangent at `sigma`.
    pub fn tangent(&self, sigma: f64) -> Vec3 {
        match &self.shape {
            Shape::Line { t, .. } => *t,
            Shape::Arc { r, n0, t0, .. } => {
                let phi = sigma / r;
                t0 * phi.cos() + n0 * phi.sin()
            }
            Shape::Cubic { b, c, d, .. } => {
                let u = self.u_at(sigma);
                (b + (c * 2.0 + d * (3.0 * u)) * u).normalize()
            }
        }
    }

    /// Curvature (1/m) at `sigma`.
    pub fn curvature(&self, sigma: f64) -> f64 {
        match &self.shape {
            Shape::Line { .. } => 0.0,
            Shape::Arc { r, .. } => 1.0 / r,
            Shape::Cubic { .. } => self.cubic_curvature_u(self.u_at(sigma)),
        }
    }

    pub(crate) fn cubic_curvature_u(&self, u: f64) -> f64 {
        match &self.shape {
            Shape::Cubic { b, c, d, .. } => {
                let d1 = b + (c * 2.0 + d * (3.0 * u)) * u;
                let d2 = c * 2.0 + d * (6.0 * u);
                let n = d1.norm();
                d1.cross(&d2).norm() / (n * n * n)
            }
            _ => self.curvature(0.0),
        }
    }

    /// The left vector to use where the tangent is vertical: `left0` carried along.
    pub fn carried_left(&self, sigma: f64, t: &Vec3) -> Vec3 {
        let l = match &self.shape {
            Shape::Arc { r, b, .. } => rotate(&self.left0, b, sigma / r),
            _ => self.left0,
        };
        // Keep it exactly perpendicular to the tangent.
        let l = l - t * t.dot(&l);
        let n = l.norm();
        if n > 1e-12 { l / n } else { self.left0 }
    }

    /// Nearest point of this segment to `q`.
    #[inline]
    pub fn project(&self, q: &Vec3) -> Local {
        self.project_with::<true>(q)
    }

    /// Nearest point of this segment to `q`; with `SIGMA = false` the arc
    /// length along the segment is left out (NaN) where it costs something
    /// (inside an arc: an atan2; on a cubic: the arc-length quadrature), for
    /// the contact spheres, which need only the point and the distance.
    ///
    /// It runs for every contact sphere in every integration step: the
    /// pieces per shape are `#[inline(always)]`, so they compile into it with
    /// no call per shape.
    #[inline]
    pub fn project_with<const SIGMA: bool>(&self, q: &Vec3) -> Local {
        match &self.shape {
            Shape::Line { p0, t } => self.project_line(q, p0, t),
            Shape::Arc {
                c,
                r,
                n0,
                t0,
                angle,
                end_dir,
                ..
            } => self.project_arc::<SIGMA>(q, c, *r, (n0, t0), *angle, *end_dir),
            Shape::Cubic { a, b, c, d, h } => self.project_cubic::<SIGMA>(q, a, b, c, d, *h),
        }
    }

    /// [`Self::project_with`] on the line `p0 + t·sigma`: the foot of the
    /// perpendicular, clamped to the segment's ends.
    #[inline(always)]
    fn project_line(&self, q: &Vec3, p0: &Vec3, t: &Vec3) -> Local {
        let raw = (q - p0).dot(t);
        let (sigma, clamped) = clamp(raw, self.len);
        Local::of(q, p0 + t * sigma, sigma, clamped)
    }

    /// [`Self::project_with`] on the arc around `c` of radius `r` that
    /// starts at `c - r·n0` heading `t0` and turns through `angle`, its end
    /// in the in-plane direction `(ca, sa)` = `(cos angle, sin angle)`.
    #[inline(always)]
    fn project_arc<const SIGMA: bool>(
        &self,
        q: &Vec3,
        c: &Vec3,
        r: f64,
        (n0, t0): (&Vec3, &Vec3),
        angle: f64,
        (ca, sa): (f64, f64),
    ) -> Local {
        let w = q - c;
        // In-plane coordinates of q around the centre, from the start
        // point's direction -n0 towards t0; theta, its angle from the
        // start direction in [0, 2π), is inside the arc when
        // theta <= angle: for angle <= π when q is on the start's side
        // (y >= 0) and before the end direction (cross >= 0), for a
        // longer arc when either holds.
        let (x, y) = (-w.dot(n0), w.dot(t0));
        let before_end = x * sa - y * ca >= 0.0;
        let inside = if angle <= std::f64::consts::PI {
            y >= 0.0 && before_end
        } else {
            y >= 0.0 || before_end
        };
        let rho = (x * x + y * y).sqrt();
        let (point, sigma, clamped) = if inside {
            // The nearest point is the in-plane direction scaled to
            // the radius.
            let point = if rho > 1e-12 {
                c + (t0 * y - n0 * x) * (r / rho)
            } else {
                c - n0 * r
            };
            let sigma = if SIGMA {
                arc_sigma(x, y, angle, r)
            } else {
                f64::NAN
            };
            (point, sigma, 0)
        } else if x * ca + y * sa > x {
            // Outside: the nearer end, the one whose direction is
            // nearer q's.
            (c + (t0 * sa - n0 * ca) * r, self.len, 1)
        } else {
            (c - n0 * r, 0.0, -1)
        };
        Local::of(q, point, sigma, clamped)
    }

    /// [`Self::project_with`] on the cubic `a + b u + c u² + d u³`, `u` in
    /// `[0, h]`: Newton's nearest parameter ([`cubic_nearest_u`]), or an end
    /// where that is nearer.
    #[inline(always)]
    fn project_cubic<const SIGMA: bool>(
        &self,
        q: &Vec3,
        a: &Vec3,
        b: &Vec3,
        c: &Vec3,
        d: &Vec3,
        h: f64,
    ) -> Local {
        let u = cubic_nearest_u(q, a, b, c, d, h);
        let clamped = if u <= 0.0 {
            -1
        } else if u >= h {
            1
        } else {
            0
        };
        let point = a + (b + (c + d * u) * u) * u;
        let sigma = if SIGMA { self.arclen_u(u) } else { f64::NAN };
        let mut best = Local::of(q, point, sigma, clamped);
        // Newton may settle on a clamped end when the interior is nearer or
        // the other way round; the ends are cheap to compare.
        for (uu, cl) in [(0.0, -1i8), (h, 1i8)] {
            let p = a + (b + (c + d * uu) * uu) * uu;
            let d2 = (q - p).norm_squared();
            if d2 < best.dist2 - 1e-15 {
                best = Local {
                    sigma: if cl < 0 { 0.0 } else { self.len },
                    point: p,
                    dist2: d2,
                    clamped: cl,
                };
            }
        }
        best
    }

    /// Arc length from the start to parameter `u` of a cubic.
    pub(crate) fn arclen_u(&self, u: f64) -> f64 {
        match &self.shape {
            Shape::Cubic { b, c, d, .. } => cubic_arclen(b, c, d, u),
            _ => u,
        }
    }

    /// Parameter `u` of a cubic at arc length `sigma` (Newton on the arc length).
    pub(crate) fn u_at(&self, sigma: f64) -> f64 {
        match &self.shape {
            Shape::Cubic { b, c, d, h, .. } => {
                if sigma <= 0.0 {
                    return 0.0;
                }
                if sigma >= self.len {
                    return *h;
                }
                let mut u = sigma / self.len * h;
                for _ in 0..8 {
                    let f = cubic_arclen(b, c, d, u) - sigma;
                    let speed = (b + (c * 2.0 + d * (3.0 * u)) * u).norm();
                    let nu = (u - f / speed).clamp(0.0, *h);
                    let done = (nu - u).abs() < 1e-13 * h.max(1.0);
                    u = nu;
                    if done {
                        break;
                    }
                }
                u
            }
            _ => sigma,
        }
    }
}

/// The parameter in `[0, h]` of the cubic `a + b u + c u² + d u³` nearest
/// `q`: Newton on D(u) = |P(u) - q|²/2 from the projection on the chord, at
/// most 12 steps, each clamped to `[0, h]`.
#[inline(always)]
fn cubic_nearest_u(q: &Vec3, a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3, h: f64) -> f64 {
    let p_end = a + (b + (c + d * h) * h) * h;
    let chord = p_end - a;
    let mut u = ((q - a).dot(&chord) / chord.norm_squared() * h).clamp(0.0, h);
    // Newton on D(u) = |P(u) - q|²/2: D' = (P-q)·P', D'' = P'·P' + (P-q)·P''.
    // D'' > 0 whenever q is nearer the axis than the radius of curvature,
    // which validation guarantees for points inside the tube.
    for _ in 0..12 {
        let p = a + (b + (c + d * u) * u) * u;
        let d1 = b + (c * 2.0 + d * (3.0 * u)) * u;
        let d2 = c * 2.0 + d * (6.0 * u);
        let e = p - q;
        let g = e.dot(&d1);
        let hess = d1.norm_squared() + e.dot(&d2);
        let step = if hess > 1e-12 {
            g / hess
        } else {
            g / d1.norm_squared().max(1e-12)
        };
        let nu = (u - step).clamp(0.0, h);
        let done = (nu - u).abs() < 1e-12 * h.max(1.0);
        u = nu;
        if done {
            break;
        }
    }
    u
}

/// Arc length along an arc of radius `r` through `angle` to the in-plane
/// direction `(x, y)` (from the start direction towards the start tangent),
/// for a point inside the arc's angle.
#[inline]
pub(crate) fn arc_sigma(x: f64, y: f64, angle: f64, r: f64) -> f64 {
    let mut theta = atan2(y, x);
    if theta < 0.0 {
        theta += std::f64::consts::TAU;
    }
    theta.min(angle) * r
}

/// Arc length of `u ↦ a + b u + c u² + d u³` over `[0, u]` by 5-point Gauss-Legendre.
pub(crate) fn cubic_arclen(b: &Vec3, c: &Vec3, d: &Vec3, u: f64) -> f64 {
    let half = 0.5 * u;
    let mut sum = 0.0;
    for (x, w) in GL5 {
        let uu = half * (x + 1.0);
        sum += w * (b + (c * 2.0 + d * (3.0 * uu)) * uu).norm();
    }
    sum * half
}

fn clamp(raw: f64, len: f64) -> (f64, i8) {
    if raw <= 0.0 {
        (0.0, -1)
    } else if raw >= len {
        (len, 1)
    } else {
        (raw, 0)
    }
}

/// Rodrigues: `v` rotated about the unit axis `k` by `angle` radians.
pub(crate) fn rotate(v: &Vec3, k: &Vec3, angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    v * c + k.cross(v) * s + k * (k.dot(v) * (1.0 - c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn quarter_arc() -> Segment {
        // Radius 2 around the origin, starting at (2,0,0)... expressed as c - r*n0.
        let n0 = Vec3::new(-1.0, 0.0, 0.0);
        let t0 = Vec3::new(0.0, 1.0, 0.0);
        Segment {
            s0: 0.0,
            len: std::f64::consts::PI,
            shape: Shape::Arc {
                c: Vec3::zeros(),
                r: 2.0,
                n0,
                t0,
                b: t0.cross(&n0),
                angle: std::f64::consts::FRAC_PI_2,
                end_dir: (0.0, 1.0),
            },
            left0: n0,
        }
    }

    #[test]
    fn arc_points_and_projection_are_exact() {
        let arc = quarter_arc();
        assert_relative_eq!(arc.point(0.0), Vec3::new(2.0, 0.0, 0.0), epsilon = 1e-12);
        assert_relative_eq!(
            arc.point(arc.len),
            Vec3::new(0.0, 2.0, 0.0),
            epsilon = 1e-12
        );
        // A point at 45° outside the arc, 0.3 above its plane.
        let q = Vec3::new(3.0, 3.0, 0.3);
        let p = arc.project(&q);
        assert_eq!(p.clamped, 0);
        assert_relative_eq!(p.sigma, std::f64::consts::FRAC_PI_4 * 2.0, epsilon = 1e-12);
        // Beyond the end: clamped there.
        let p = arc.project(&Vec3::new(-1.0, 2.0, 0.0));
        assert_eq!(p.clamped, 1);
        assert_relative_eq!(p.sigma, arc.len, epsilon = 1e-12);
        let p = arc.project(&Vec3::new(2.0, -1.0, 0.0));
        assert_eq!(p.clamped, -1);
    }

    #[test]
    fn cubic_arclength_of_a_straight_cubic_is_its_length() {
        // P(u) = u e_x reparameterised as u + 0.1u² - small: monotone, straight.
        let seg_b = Vec3::new(1.0, 0.0, 0.0);
        let seg_c = Vec3::new(0.05, 0.0, 0.0);
        let seg_d = Vec3::new(0.0, 0.0, 0.0);
        let l = cubic_arclen(&seg_b, &seg_c, &seg_d, 2.0);
        assert_relative_eq!(l, 2.0 + 0.05 * 4.0, epsilon = 1e-12);
    }

    #[test]
    fn rotate_quarter_turn() {
        let v = rotate(&Vec3::x(), &Vec3::z(), std::f64::consts::FRAC_PI_2);
        assert_relative_eq!(v, Vec3::y(), epsilon = 1e-15);
    }
}
