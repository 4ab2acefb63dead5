//! The axis sampled for drawing and inspection: points, tangents, curvature,
//! slope and cross-section along s.

use super::{Axis, Vec3};
use serde::Serialize;

/// One sample of the axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisSample {
    pub s_m: f64,
    pub point_m: [f64; 3],
    pub tangent: [f64; 3],
    /// 1 / radius of curvature (1/m).
    pub curvature_per_m: f64,
    /// Angle of the tangent to the horizontal, negative going down (degrees).
    pub slope_deg: f64,
    pub tube_radius_m: f64,
    pub open_angle_deg: f64,
    pub friction: f64,
}

impl Axis {
    /// Samples from 0 to the end at most `step_m` apart, the end and every joint
    /// included (so a curvature jump shows on both sides).
    pub fn sample(&self, step_m: f64) -> Vec<AxisSample> {
        self.sample_range(0.0, self.length_m(), step_m, true)
    }

    /// Samples from `from_m` to `to_m` (within the axis) at most `step_m`
    /// apart, both ends included, and the joints between them when
    /// `at_joints`.
    pub fn sample_range(
        &self,
        from_m: f64,
        to_m: f64,
        step_m: f64,
        at_joints: bool,
    ) -> Vec<AxisSample> {
        let len = self.length_m();
        let to = to_m.clamp(0.0, len);
        let from = from_m.clamp(0.0, to);
        let step = step_m.max(len / 1e6).max(1e-3);
        let mut s_values: Vec<f64> = Vec::new();
        let inside = self.joints().filter(|j| (from..=to).contains(j));
        let breaks: Vec<f64> = if at_joints {
            inside.chain(std::iter::once(to)).collect()
        } else {
            vec![to]
        };
        let mut a = from;
        for &b in &breaks {
            // A joint at the range's start (s = 0 is one) or end starts or
            // ends no stretch: it is sampled once, as its neighbours are.
            if b <= a {
                continue;
            }
            let n = ((b - a) / step).ceil().max(1.0) as usize;
            for k in 0..n {
                s_values.push(a + (b - a) * k as f64 / n as f64);
            }
            a = b;
        }
        s_values.push(to);
        s_values.into_iter().map(|s| self.sample_at(s)).collect()
    }

    /// One sample at `s`. At a joint the curvature is that of the piece after it.
    pub fn sample_at(&self, s: f64) -> AxisSample {
        let p = self.point_at(s);
        let t: Vec3 = self.tangent_at(s);
        let sec = self.section_at(s);
        AxisSample {
            s_m: s,
            point_m: p.into(),
            tangent: t.into(),
            curvature_per_m: self.curvature_at(s),
            slope_deg: t.z.clamp(-1.0, 1.0).asin().to_degrees(),
            tube_radius_m: sec.tube_radius_m,
            open_angle_deg: sec.open_angle_rad.to_degrees(),
            friction: sec.friction,
        }
    }
}
