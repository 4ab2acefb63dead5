//! Synthetic measured runs made by the simulator (docs/measured.md,
//! "Synthetic runs"): a simulated ride's body-frame G, with a quiet start
//! before it, resampled at a logger's rate, turned by a mount tilt, shifted
//! by a clock offset and with noise added, written in either layout. The
//! tests calibrate against them, knowing the answer; the sample files in
//! `examples/measured/` were made this way.

use super::axes::Tilt;
use super::interp;
use crate::math::G;
use crate::safety::filter::zero_phase_lowpass;
use crate::sim::Ride;
use nalgebra::Vector3;

/// How to turn a ride into a recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    pub rate_hz: f64,
    /// The logger's time when the rider leaves (s); the logger starts at 0,
    /// at rest.
    pub offset_s: f64,
    /// Recorded after the end of the chute (s).
    pub after_s: f64,
    /// Standard deviation of white noise on each axis (g).
    pub noise_g: f64,
    /// The mount's tilt: the sensor is turned by this from the body frame.
    pub tilt_axis: [f64; 3],
    pub tilt_deg: f64,
    pub seed: u64,
    pub speed: bool,
    /// Chute positions of timing gates, written in a `gate_s_m` column.
    pub gates_m: Vec<f64>,
    pub phyphox: bool,
}

impl Default for Spec {
    fn default() -> Self {
        Spec {
            rate_hz: 200.0,
            offset_s: 2.0,
            after_s: 1.0,
            noise_g: 0.0,
            tilt_axis: [0.0, 1.0, 0.0],
            tilt_deg: 0.0,
            seed: 1,
            speed: false,
            gates_m: Vec::new(),
            phyphox: false,
        }
    }
}

/// Deterministic standard normal numbers (splitmix64, Box-Muller).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// The recording of `ride` (its series sampled finely, at every step or
/// near it) as CSV text; `rest` is what the sensor reads before the start
/// ([`super::reference::rest_reading`]).
pub fn recording(ride: &Ride, rest: [f64; 3], spec: &Spec) -> String {
    let ser = &ride.series;
    let fs_sim = 1.0 / (ser.t_s[1] - ser.t_s[0]);
    // The logger's own anti-alias filter: a quarter of its rate, at most 50 Hz.
    let aa = (0.25 * spec.rate_hz).min(50.0);
    let comp = [&ser.gx, &ser.gy, &ser.gz].map(|v| zero_phase_lowpass(v, fs_sim, aa));
    let turn = Tilt::rotation(spec.tilt_axis, spec.tilt_deg).inverse();
    let mut noise = Noise(spec.seed);
    let end = ride.end_t_s;
    let n = ((spec.offset_s + end + spec.after_s) * spec.rate_hz).floor() as usize + 1;
    let gate_rows: Vec<usize> = spec
        .gates_m
        .iter()
        .filter_map(|&s| {
            let j = ride.steps.s_m.iter().position(|&x| x >= s)?;
            let t = spec.offset_s + j as f64 * ride.dt_s;
            Some((t * spec.rate_hz).round() as usize)
        })
        .collect();
    let mut out = String::with_capacity(n * 48);
    if spec.phyphox {
        out.push_str("\"Time (s)\",\"Acceleration x (m/s^2)\",\"Acceleration y (m/s^2)\",\"Acceleration z (m/s^2)\",\"Absolute acceleration (m/s^2)\"\n");
    } else {
        out.push_str("t_s,ax_g,ay_g,az_g");
        if spec.speed {
            out.push_str(",speed_mps");
        }
        if !spec.gates_m.is_empty() {
            out.push_str(",gate_s_m");
        }
        out.push('\n');
    }
    for k in 0..n {
        let t = k as f64 / spec.rate_hz;
        let tau = (t - spec.offset_s).clamp(0.0, end);
        let body = if t < spec.offset_s {
            Vector3::from(rest)
        } else {
            Vector3::new(
                interp(&ser.t_s, &comp[0], tau),
                interp(&ser.t_s, &comp[1], tau),
                interp(&ser.t_s, &comp[2], tau),
            )
        };
        let mut a: [f64; 3] = (turn * body).into();
        for v in &mut a {
            *v += spec.noise_g * noise.normal();
        }
        if spec.phyphox {
            // Flat on the chest, screen out, top to the head: the phone's
            // x is the body's y, its y the body's -x (`x=-y,y=x,z=z`).
            let p = [a[1] * G, -a[0] * G, a[2] * G];
            let m = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            out.push_str(&format!(
                "{t:.5},{:.5},{:.5},{:.5},{m:.5}\n",
                p[0], p[1], p[2]
            ));
            continue;
        }
        out.push_str(&format!("{t:.5},{:.5},{:.5},{:.5}", a[0], a[1], a[2]));
        if spec.speed {
            let v = if t < spec.offset_s {
                0.0
            } else {
                interp(&ser.t_s, &ser.speed_mps, tau)
            };
            out.push_str(&format!(",{v:.3}"));
        }
        if !spec.gates_m.is_empty() {
            match gate_rows.iter().position(|&r| r == k) {
                Some(i) => out.push_str(&format!(",{}", spec.gates_m[i])),
                None => out.push(','),
            }
        }
        out.push('\n');
    }
    out
}
