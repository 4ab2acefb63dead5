//! Four points projected at once: the three contact spheres and the centre of
//! mass of one force evaluation, as structure-of-arrays lanes. Each lane does
//! the arithmetic of [`Segment::project_with`] in the same order, so the answers
//! are bit for bit those of the one-point projection (`tests` below and the
//! contact model's tests check this); the compiler turns the lane loops into
//! vector instructions. Lanes the shared segment cannot answer alone (the
//! point lies beyond one of its ends, or is lost) fall back to the one-point
//! search, which gives them the same answer it always did.

use super::Vec3;
use super::axis::{Axis, AxisPoint, Hint};
use super::segment::{Segment, Shape, arc_sigma};

/// Lanes per batch.
pub const LANES: usize = 4;

/// Four points (m), one per lane.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Points4 {
    pub x: [f64; LANES],
    pub y: [f64; LANES],
    pub z: [f64; LANES],
}

impl Points4 {
    /// Lane `k` as a vector.
    #[inline]
    pub fn get(&self, k: usize) -> Vec3 {
        Vec3::new(self.x[k], self.y[k], self.z[k])
    }

    /// Sets lane `k`.
    #[inline]
    pub fn set(&mut self, k: usize, v: &Vec3) {
        self.x[k] = v.x;
        self.y[k] = v.y;
        self.z[k] = v.z;
    }
}

/// Four projections, as [`AxisPoint`]s in lanes.
#[derive(Debug, Clone, Copy)]
pub struct Projections4 {
    pub s: [f64; LANES],
    pub point: Points4,
    pub dist: [f64; LANES],
    pub seg: [usize; LANES],
}

impl Projections4 {
    /// Lane `k` as an [`AxisPoint`].
    #[inline]
    pub fn get(&self, k: usize) -> AxisPoint {
        AxisPoint {
            s: self.s[k],
            point: self.point.get(k),
            dist: self.dist[k],
            seg: self.seg[k],
        }
    }

    #[inline]
    fn set(&mut self, k: usize, ap: &AxisPoint) {
        self.s[k] = ap.s;
        self.point.set(k, &ap.point);
        self.dist[k] = ap.dist;
        self.seg[k] = ap.seg;
    }
}

/// The nearest points of one segment to four query points.
#[derive(Default)]
struct Local4 {
    /// NaN inside an arc (as `project_with::<false>`).
    sigma: [f64; LANES],
    point: Points4,
    dist2: [f64; LANES],
    clamped: [i8; LANES],
    /// An arc's in-plane coordinates of each query point, for the chute
    /// length of the lane that needs it.
    plane: ([f64; LANES], [f64; LANES]),
}

impl Segment {
    /// [`Segment::project_with::<false>`] for four points into `l`; false on a cubic,
    /// whose Newton iteration does not suit lanes. Written without branches
    /// in the lane loops (both sides computed, one selected) so that they
    /// vectorise.
    #[inline(always)]
    fn project4(&self, q: &Points4, l: &mut Local4) -> bool {
        match &self.shape {
            Shape::Line { p0, t } => {
                let len = self.len;
                for k in 0..LANES {
                    let raw =
                        ((q.x[k] - p0.x) * t.x + (q.y[k] - p0.y) * t.y) + (q.z[k] - p0.z) * t.z;
                    let lo = raw <= 0.0;
                    let hi = raw >= len;
                    let sigma = if lo {
                        0.0
                    } else if hi {
                        len
                    } else {
                        raw
                    };
                    l.sigma[k] = sigma;
                    l.clamped[k] = if lo { -1 } else { hi as i8 };
                    l.point.x[k] = p0.x + t.x * sigma;
                    l.point.y[k] = p0.y + t.y * sigma;
                    l.point.z[k] = p0.z + t.z * sigma;
                }
            }
            Shape::Arc {
                c,
                r,
                n0,
                t0,
                angle,
                end_dir: (ca, sa),
                ..
            } => {
                let long = *angle > std::f64::consts::PI;
                let (r, ca, sa) = (*r, *ca, *sa);
                // The two ends, as the one-point projection computes them.
                let start = c - n0 * r;
                let end = c + (t0 * sa - n0 * ca) * r;
                for k in 0..LANES {
                    let (wx, wy, wz) = (q.x[k] - c.x, q.y[k] - c.y, q.z[k] - c.z);
                    let x = -((wx * n0.x + wy * n0.y) + wz * n0.z);
                    let y = (wx * t0.x + wy * t0.y) + wz * t0.z;
                    let before_end = x * sa - y * ca >= 0.0;
                    let after_start = y >= 0.0;
                    let inside = if long {
                        after_start | before_end
                    } else {
                        after_start & before_end
                    };
                    let rho = (x * x + y * y).sqrt();
                    let f = r / rho;
                    let ix = c.x + (t0.x * y - n0.x * x) * f;
                    let iy = c.y + (t0.y * y - n0.y * x) * f;
                    let iz = c.z + (t0.z * y - n0.z * x) * f;
                    let at_end = !inside & (x * ca + y * sa > x);
                    let interior = inside & (rho > 1e-12);
                    let (px, py, pz) = if interior {
                        (ix, iy, iz)
                    } else if at_end {
                        (end.x, end.y, end.z)
                    } else {
                        (start.x, start.y, start.z)
                    };
                    l.point.x[k] = px;
                    l.point.y[k] = py;
                    l.point.z[k] = pz;
                    l.sigma[k] = if inside {
                        f64::NAN
                    } else if at_end {
                        self.len
                    } else {
                        0.0
                    };
                    l.clamped[k] = if inside {
                        0
                    } else if at_end {
                        1
                    } else {
                        -1
                    };
                    l.plane.0[k] = x;
                    l.plane.1[k] = y;
                }
            }
            Shape::Cubic { .. } => return false,
        }
        for k in 0..LANES {
            let (dx, dy, dz) = (
                q.x[k] - l.point.x[k],
                q.y[k] - l.point.y[k],
                q.z[k] - l.point.z[k],
            );
            l.dist2[k] = (dx * dx + dy * dy) + dz * dz;
        }
        true
    }
}

impl Axis {
    /// Lanes 0 to 2 as [`Axis::project_contact`], lane 3 as [`Axis::project`],
    /// each searched from its hint: the same answers, with the arithmetic of
    /// lanes that share a segment done together.
    #[inline(always)]
    pub fn project4(&self, q: &Points4, hints: &[Hint; LANES]) -> Projections4 {
        let mut out = Projections4 {
            s: [0.0; LANES],
            point: Points4::default(),
            dist: [0.0; LANES],
            seg: [0; LANES],
        };
        let mut l = Local4::default();
        let h = hints[0];
        let i = h.0.min(self.segs.len() - 1);
        let g = &self.segs[i];
        if hints.iter().all(|x| *x == h) && g.project4(q, &mut l) {
            // All on one segment (nearly always).
            let lost = self.lost_dist();
            let mut walk = false;
            for k in 0..LANES {
                let d = l.dist2[k].sqrt();
                out.dist[k] = d;
                out.s[k] = g.s0 + l.sigma[k];
                out.seg[k] = i;
                walk |= (l.clamped[k] != 0) | (d > lost);
            }
            out.point = l.point;
            const C: usize = LANES - 1;
            if let Shape::Arc { r, angle, .. } = &g.shape
                && l.clamped[C] == 0
            {
                out.s[C] = g.s0 + arc_sigma(l.plane.0[C], l.plane.1[C], *angle, *r);
            }
            if walk {
                // Beyond an end (a walk to the neighbour) or lost.
                for k in 0..LANES {
                    if l.clamped[k] != 0 || out.dist[k] > lost {
                        out.set(k, &self.project_lane(k, q, h));
                    }
                }
            }
            return out;
        }
        self.project4_apart(q, hints, &mut l, &mut out);
        out
    }

    /// [`Axis::project4`] where the hints differ, segment by segment.
    #[inline(always)]
    fn project4_apart(
        &self,
        q: &Points4,
        hints: &[Hint; LANES],
        l: &mut Local4,
        out: &mut Projections4,
    ) {
        let mut done = [false; LANES];
        for first in 0..LANES {
            if done[first] {
                continue;
            }
            let hint = hints[first];
            let i = hint.0.min(self.segs.len() - 1);
            let g = &self.segs[i];
            if !g.project4(q, l) {
                for k in first..LANES {
                    if !done[k] && hints[k] == hint {
                        out.set(k, &self.project_lane(k, q, hint));
                        done[k] = true;
                    }
                }
                continue;
            }
            for k in first..LANES {
                if done[k] || hints[k] != hint {
                    continue;
                }
                done[k] = true;
                let dist = l.dist2[k].sqrt();
                if l.clamped[k] != 0 || dist > self.lost_dist() {
                    out.set(k, &self.project_lane(k, q, hint));
                    continue;
                }
                let sigma = match &g.shape {
                    Shape::Arc { r, angle, .. } if k == LANES - 1 => {
                        arc_sigma(l.plane.0[k], l.plane.1[k], *angle, *r)
                    }
                    _ => l.sigma[k],
                };
                out.s[k] = g.s0 + sigma;
                out.point.x[k] = l.point.x[k];
                out.point.y[k] = l.point.y[k];
                out.point.z[k] = l.point.z[k];
                out.dist[k] = dist;
                out.seg[k] = i;
            }
        }
    }

    /// One lane by the one-point search.
    fn project_lane(&self, k: usize, q: &Points4, hint: Hint) -> AxisPoint {
        if k == LANES - 1 {
            self.project(&q.get(k), hint)
        } else {
            self.project_contact(&q.get(k), hint)
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::geometry::Design;

    /// Deterministic pseudo-random numbers in [0, 1).
    pub(crate) fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    fn same(a: &AxisPoint, b: &AxisPoint) -> bool {
        a.seg == b.seg
            && a.dist.to_bits() == b.dist.to_bits()
            && a.point.map(f64::to_bits) == b.point.map(f64::to_bits)
            && (a.s.to_bits() == b.s.to_bits() || (a.s.is_nan() && b.s.is_nan()))
    }

    /// Every lane gives the bits of the one-point projection, on arcs, lines
    /// and a spline, near the axis, beyond segment ends and far off it.
    #[test]
    fn four_lanes_give_the_bits_of_one_point_projections() {
        let mut rng = 7u64;
        let mut checked = 0;
        for json in [
            include_str!("../../examples/designs/family-tube.json"),
            include_str!("../../examples/designs/speed-slide.json"),
            include_str!("../../examples/designs/helix-points.json"),
            include_str!("../../examples/designs/half-pipe.json"),
        ] {
            let axis = Design::from_json_str(json).expect("example is valid").axis;
            let len = axis.length_m();
            for _ in 0..4000 {
                let s = (lcg(&mut rng) * 1.1 - 0.05) * len;
                let hint = axis.hint_at(s);
                let centre = axis.point_at(s);
                let spread = if lcg(&mut rng) < 0.05 { 5.0 } else { 0.8 };
                let mut q = Points4::default();
                for k in 0..LANES {
                    let d = Vec3::new(lcg(&mut rng), lcg(&mut rng), lcg(&mut rng))
                        .map(|v| (v - 0.5) * 2.0 * spread);
                    q.set(k, &(centre + d));
                }
                // Mostly one hint for all; sometimes each lane its own.
                let mut hints = [hint; LANES];
                if lcg(&mut rng) < 0.3 {
                    for h in hints.iter_mut() {
                        *h = axis.hint_at(s + (lcg(&mut rng) - 0.5) * 3.0);
                    }
                }
                let got = axis.project4(&q, &hints);
                for (k, &hint) in hints.iter().enumerate() {
                    let want = if k == LANES - 1 {
                        axis.project(&q.get(k), hint)
                    } else {
                        axis.project_contact(&q.get(k), hint)
                    };
                    assert!(
                        same(&got.get(k), &want),
                        "lane {k} at s {s}: {:?} != {want:?}",
                        got.get(k)
                    );
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 4 * 4000 * LANES);
    }
}
