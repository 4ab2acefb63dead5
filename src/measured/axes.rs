//! Which sensor axis is which body axis: a declared mapping (`x=-y,y=x,z=z`)
//! or one detected from the recording, and the small tilt of a sensor mount.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use serde::Serialize;

/// Body axis `i` is `sign[i]` times sensor axis `axis[i]` (0 = x, 1 = y, 2 = z).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AxisMap {
    pub axis: [usize; 3],
    pub sign: [i8; 3],
}

const NAMES: [char; 3] = ['x', 'y', 'z'];

/// A start whose rest reading has a component along the body beyond this
/// share of g is sloped enough to tell x from y by gravity (about 5°).
pub const SLOPE_SHARE: f64 = 0.08;

impl AxisMap {
    /// The sensor's axes are the body's.
    pub const IDENTITY: AxisMap = AxisMap {
        axis: [0, 1, 2],
        sign: [1, 1, 1],
    };

    /// Reads `x=-y,y=x,z=z`: each body axis once, each sensor axis once, a
    /// proper rotation (a mirror image would turn left into right).
    pub fn parse(text: &str) -> Result<AxisMap, String> {
        let mut axis = [usize::MAX; 3];
        let mut sign = [0i8; 3];
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        if parts.len() != 3 {
            return Err(format!(
                "\"{text}\": give three assignments, one per body axis, as x=-y,y=x,z=z"
            ));
        }
        for p in parts {
            let Some((lhs, rhs)) = p.split_once('=') else {
                return Err(format!("\"{p}\" is not of the form body=sensor (x=-y)"));
            };
            let body = axis_index(lhs.trim())
                .ok_or_else(|| format!("\"{lhs}\" is not a body axis (x, y or z)"))?;
            let rhs = rhs.trim();
            let (s, name) = match rhs.strip_prefix('-') {
                Some(n) => (-1, n),
                None => (1, rhs.strip_prefix('+').unwrap_or(rhs)),
            };
            let sensor = axis_index(name)
                .ok_or_else(|| format!("\"{rhs}\" is not a sensor axis (x, y, z, -x, -y or -z)"))?;
            if axis[body] != usize::MAX {
                return Err(format!("body axis {} is given twice", NAMES[body]));
            }
            axis[body] = sensor;
            sign[body] = s;
        }
        let mut seen = [false; 3];
        for &a in &axis {
            if seen[a] {
                return Err(format!("sensor axis {} is used twice", NAMES[a]));
            }
            seen[a] = true;
        }
        let m = AxisMap { axis, sign };
        if m.matrix().determinant() < 0.0 {
            return Err(format!(
                "\"{text}\" is a mirror image (left-handed); flip the sign of one axis"
            ));
        }
        Ok(m)
    }

    /// The body-frame vector of a sensor reading.
    pub fn apply(&self, v: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|i| f64::from(self.sign[i]) * v[self.axis[i]])
    }

    /// The matrix taking sensor coordinates to body coordinates.
    pub fn matrix(&self) -> Matrix3<f64> {
        let mut m = Matrix3::zeros();
        for i in 0..3 {
            m[(i, self.axis[i])] = f64::from(self.sign[i]);
        }
        m
    }

    /// Written as it is read: `x=-y,y=x,z=z`.
    pub fn text(&self) -> String {
        (0..3)
            .map(|i| {
                format!(
                    "{}={}{}",
                    NAMES[i],
                    if self.sign[i] < 0 { "-" } else { "" },
                    NAMES[self.axis[i]]
                )
            })
            .collect::<Vec<_>>()
            .join(",")
    }

    /// Guesses the mapping of a rider lying on the back, feet first, from
    /// the readings (sensor frame, any unit): body z is the sensor axis
    /// gravity loads most at rest (`rest`, the mean of the quiet start). Of
    /// the other two, body x is the one gravity loads at rest on a sloping
    /// start (a rider lying straight has no side component), signed so that
    /// it reads negative (up is towards the head); on a start flatter than
    /// [`SLOPE_SHARE`] of g, the one that swings less over the ride (the
    /// bends' side load is on y), signed so its mean is negative (friction
    /// pushes towards the head). y completes a right-handed frame.
    pub fn detect(rest: [f64; 3], readings: &[[f64; 3]]) -> AxisMap {
        let z = (0..3)
            .max_by(|&a, &b| rest[a].abs().total_cmp(&rest[b].abs()))
            .unwrap_or(2);
        let others: Vec<usize> = (0..3).filter(|&i| i != z).collect();
        let n = readings.len().max(1) as f64;
        let mean = |i: usize| readings.iter().map(|v| v[i]).sum::<f64>() / n;
        let var = |i: usize| {
            let m = mean(i);
            readings.iter().map(|v| (v[i] - m).powi(2)).sum::<f64>() / n
        };
        let size = (rest[0] * rest[0] + rest[1] * rest[1] + rest[2] * rest[2]).sqrt();
        let (a, b) = (others[0], others[1]);
        let sloped = rest[a].abs().max(rest[b].abs()) > SLOPE_SHARE * size;
        let x = if sloped {
            if rest[a].abs() >= rest[b].abs() { a } else { b }
        } else if var(a) <= var(b) {
            a
        } else {
            b
        };
        let y = if x == a { b } else { a };
        let sz: i8 = if rest[z] >= 0.0 { 1 } else { -1 };
        let negative = if sloped {
            rest[x] <= 0.0
        } else {
            mean(x) <= 0.0
        };
        let sx: i8 = if negative { 1 } else { -1 };
        let mut m = AxisMap {
            axis: [x, y, z],
            sign: [sx, 1, sz],
        };
        if m.matrix().determinant() < 0.0 {
            m.sign[1] = -1;
        }
        m
    }
}

fn axis_index(name: &str) -> Option<usize> {
    match name {
        "x" | "X" => Some(0),
        "y" | "Y" => Some(1),
        "z" | "Z" => Some(2),
        _ => None,
    }
}

/// The mount's tilt as found and taken out of the readings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tilt {
    /// `rest`: from gravity in the quiet start against the simulated start
    /// pose; `fit`: the rotation that best lays the measured G vectors on the
    /// simulated ones over the ride (least squares, Kabsch); `none`.
    pub method: &'static str,
    /// The rotation's angle (degrees) and axis (body frame, unit vector).
    pub angle_deg: f64,
    pub axis: [f64; 3],
    /// The rotation taking the sensor's (mapped) frame to the body frame.
    #[serde(skip)]
    pub rotation: Rotation3<f64>,
}

impl Tilt {
    pub fn none() -> Tilt {
        Tilt {
            method: "none",
            angle_deg: 0.0,
            axis: [0.0, 0.0, 1.0],
            rotation: Rotation3::identity(),
        }
    }

    fn of(method: &'static str, rotation: Rotation3<f64>) -> Tilt {
        let (axis, angle) = rotation
            .axis_angle()
            .map_or(([0.0, 0.0, 1.0], 0.0), |(a, ang)| ([a.x, a.y, a.z], ang));
        Tilt {
            method,
            angle_deg: angle.to_degrees(),
            axis,
            rotation,
        }
    }

    /// The smallest rotation taking the measured rest vector onto the
    /// simulated one. Gravity leaves the turn about itself unseen: a tilt
    /// about the rest direction is not found this way.
    pub fn from_rest(measured: [f64; 3], simulated: [f64; 3]) -> Tilt {
        let (a, b) = (Vector3::from(measured), Vector3::from(simulated));
        match Rotation3::rotation_between(&a, &b) {
            Some(r) => Tilt::of("rest", r),
            None => Tilt::none(),
        }
    }

    /// The rotation R minimising Σ |R m_i - s_i|² (Kabsch, by SVD).
    pub fn fit(measured: &[[f64; 3]], simulated: &[[f64; 3]]) -> Tilt {
        let mut h = Matrix3::zeros();
        for (m, s) in measured.iter().zip(simulated) {
            h += Vector3::from(*m) * Vector3::from(*s).transpose();
        }
        let svd = h.svd(true, true);
        let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
            return Tilt::none();
        };
        let v = vt.transpose();
        let d = (v * u.transpose()).determinant().signum();
        let r = v * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
        Tilt::of("fit", Rotation3::from_matrix_unchecked(r))
    }

    pub fn apply(&self, v: [f64; 3]) -> [f64; 3] {
        (self.rotation * Vector3::from(v)).into()
    }

    /// A rotation of `angle_deg` about `axis` (for synthetic runs and tests).
    pub fn rotation(axis: [f64; 3], angle_deg: f64) -> Rotation3<f64> {
        Rotation3::from_axis_angle(
            &Unit::new_normalize(Vector3::from(axis)),
            angle_deg.to_radians(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mapping_reads_applies_and_writes_back() {
        let m = AxisMap::parse("x=-y, y=x, z=z").unwrap();
        assert_eq!(m.apply([1.0, 2.0, 3.0]), [-2.0, 1.0, 3.0]);
        assert_eq!(m.text(), "x=-y,y=x,z=z");
        assert_eq!(AxisMap::parse(&m.text()), Ok(m));
        for bad in [
            "x=y,y=x,z=z",
            "x=x,y=x,z=z",
            "x=x,x=y,z=z",
            "x=q,y=y,z=z",
            "x=x",
        ] {
            assert!(AxisMap::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn detection_finds_the_chest_mount() {
        // Phone flat on the chest, top to the head: sensor (x, y, z) =
        // (body y, -body x, body z). At rest 0.97 g along z, -0.27 along
        // body x; in the ride the side load swings on body y.
        let body_to_sensor = |b: [f64; 3]| [b[1], -b[0], b[2]];
        let rest = body_to_sensor([-0.27, 0.0, 0.97]);
        let ride: Vec<[f64; 3]> = (0..400)
            .map(|i| {
                let ph = i as f64 / 20.0;
                body_to_sensor([-0.1, 0.6 * ph.sin(), 1.2 + 0.1 * ph.cos()])
            })
            .collect();
        assert_eq!(AxisMap::detect(rest, &ride).text(), "x=-y,y=x,z=z");
        // A flat start: told apart by the side load's swing instead.
        let flat = body_to_sensor([0.0, 0.0, 1.0]);
        assert_eq!(AxisMap::detect(flat, &ride).text(), "x=-y,y=x,z=z");
    }

    #[test]
    fn a_tilt_is_found_from_rest_and_by_fitting() {
        let r = Tilt::rotation([0.0, 1.0, 0.0], 7.0);
        let sim = [-0.2, 0.05, 0.98];
        let measured: [f64; 3] = (r.inverse() * Vector3::from(sim)).into();
        let t = Tilt::from_rest(measured, sim);
        // Exact up to rounding for a tilt perpendicular to the rest vector's
        // plane component; 0.01° is far below a sensor's mounting precision.
        let back = t.apply(measured);
        for i in 0..3 {
            assert!((back[i] - sim[i]).abs() < 1e-9);
        }
        let sims: Vec<[f64; 3]> = (0..50)
            .map(|i| {
                let p = i as f64 * 0.3;
                [p.sin() * 0.3, p.cos() * 0.8, 1.0 + 0.2 * p.sin()]
            })
            .collect();
        let r = Tilt::rotation([0.3, -0.5, 0.8], 5.0);
        let meas: Vec<[f64; 3]> = sims
            .iter()
            .map(|s| (r.inverse() * Vector3::from(*s)).into())
            .collect();
        let t = Tilt::fit(&meas, &sims);
        assert!((t.angle_deg - 5.0).abs() < 1e-6, "{}", t.angle_deg);
    }
}
