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
        let len = self.length_m();
        let step = step_m.max(len / 1e6).max(1e-3);
        let mut s_values: Vec<f64> = Vec::new();
        let joints: Vec<f64> = self.joints().chain(std::iter::once(len)).collect();
        let mut from = 0.0;
        for &j in &joints {
            let n = ((j - from) / step).ceil().max(1.0) as usize;
            for k in 0..n {
                s_values.push(from + (j - from) * k as f64 / n as f64);
            }
            from = j;
        }
        s_values.push(len);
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
