//! The two filters a measured run can be judged after (docs/measured.md,
//! "Filtering"): today's zero-phase low-pass (`safety::filter`, a 2-pole
//! Butterworth run forward and backward), and the single-pass 4-pole
//! Butterworth low-pass of amusement-ride practice (ASTM F2137 / F2291: a
//! 4-pole Butterworth at 5 Hz), a cascade of two biquads by the bilinear
//! transform with the cut-off pre-warped, so it is exactly 3 dB down there.
//! A single pass delays the signal as a real-time logger's display would.

use crate::safety::filter::{pass, zero_phase_lowpass};
use serde::Serialize;
use std::f64::consts::PI;

/// Default cut-off (Hz), the rule sets' and ASTM practice's.
pub const DEFAULT_CUTOFF_HZ: f64 = 5.0;

/// Which low-pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FilterKind {
    /// The design's: 2-pole Butterworth forward and backward, no lag.
    #[default]
    #[serde(rename = "zero-phase")]
    ZeroPhase,
    /// 4-pole Butterworth, one pass forward (ASTM F2137/F2291 practice).
    Butterworth4,
}

impl FilterKind {
    pub fn parse(s: &str) -> Option<FilterKind> {
        match s {
            "zero-phase" | "zero_phase" => Some(FilterKind::ZeroPhase),
            "butterworth4" => Some(FilterKind::Butterworth4),
            _ => None,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            FilterKind::ZeroPhase => "zero-phase",
            FilterKind::Butterworth4 => "butterworth4",
        }
    }
}

/// A low-pass and its cut-off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Filter {
    pub kind: FilterKind,
    pub cutoff_hz: f64,
}

impl Default for Filter {
    fn default() -> Self {
        Filter {
            kind: FilterKind::ZeroPhase,
            cutoff_hz: DEFAULT_CUTOFF_HZ,
        }
    }
}

impl Filter {
    /// `x` sampled at `fs` low-passed; a cut-off of 0 leaves it unchanged.
    pub fn apply(&self, x: &[f64], fs: f64) -> Vec<f64> {
        match self.kind {
            FilterKind::ZeroPhase => zero_phase_lowpass(x, fs, self.cutoff_hz),
            FilterKind::Butterworth4 => butterworth4(x, fs, self.cutoff_hz),
        }
    }

    /// Checks the cut-off against the sampling rate `fs`.
    pub fn check(&self, fs: f64) -> Result<(), String> {
        if !(self.cutoff_hz >= 0.0 && self.cutoff_hz.is_finite()) {
            return Err(format!("{} Hz must be 0 or more", self.cutoff_hz));
        }
        if self.cutoff_hz > 0.25 * fs {
            return Err(format!(
                "{} Hz must be at most a quarter of the {fs:.0} Hz sampling rate",
                self.cutoff_hz
            ));
        }
        Ok(())
    }
}

/// The two biquads `(b0, b1, b2, a1, a2)` of a 4-pole Butterworth low-pass
/// at `fc` for rate `fs`: the analogue prototype's pole pairs have
/// Q = 1 / (2 cos(π/8)) and 1 / (2 cos(3π/8)); each is mapped by the
/// bilinear transform with K = tan(π fc / fs), so |H| = 1/√2 at fc exactly.
pub fn butterworth4_sections(fc: f64, fs: f64) -> [[f64; 5]; 2] {
    let k = (PI * fc / fs).tan();
    [PI / 8.0, 3.0 * PI / 8.0].map(|th| {
        let q = 1.0 / (2.0 * th.cos());
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * norm;
        [
            b0,
            2.0 * b0,
            b0,
            2.0 * (k * k - 1.0) * norm,
            (1.0 - k / q + k * k) * norm,
        ]
    })
}

/// `x` through the 4-pole Butterworth once, forward, from the steady state
/// of `x[0]` (a run that starts at rest starts without a transient).
pub fn butterworth4(x: &[f64], fs: f64, fc: f64) -> Vec<f64> {
    if fc <= 0.0 || x.is_empty() {
        return x.to_vec();
    }
    let mut y = x.to_vec();
    for c in butterworth4_sections(fc.min(0.45 * fs), fs) {
        pass(&c, &mut y);
    }
    y
}

/// |H(e^{jω})| of the cascade at frequency `f` (closed form, for tests and docs).
pub fn butterworth4_gain(f: f64, fs: f64, fc: f64) -> f64 {
    let w = 2.0 * PI * f / fs;
    let (c1, s1, c2, s2) = (w.cos(), w.sin(), (2.0 * w).cos(), (2.0 * w).sin());
    butterworth4_sections(fc, fs)
        .iter()
        .map(|[b0, b1, b2, a1, a2]| {
            let num = ((b0 + b1 * c1 + b2 * c2).powi(2) + (b1 * s1 + b2 * s2).powi(2)).sqrt();
            let den = ((1.0 + a1 * c1 + a2 * c2).powi(2) + (a1 * s1 + a2 * s2).powi(2)).sqrt();
            num / den
        })
        .product()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::SQRT_2;

    #[test]
    fn minus_3_db_at_the_cutoff_in_closed_form_and_on_a_sine() {
        for (fs, fc) in [(100.0, 5.0), (500.0, 5.0), (1000.0, 10.0), (50.0, 5.0)] {
            // The bilinear transform with pre-warping puts the -3 dB point
            // exactly at fc: closed form to rounding.
            let g = butterworth4_gain(fc, fs, fc);
            assert!((g - 1.0 / SQRT_2).abs() < 1e-12, "fs {fs}: {g}");
            assert!((butterworth4_gain(0.0, fs, fc) - 1.0).abs() < 1e-12);
            // 4 poles: -80 dB per decade well above the cut-off (×10 in f
            // is ×1e-4 in gain; within 20 % for the warping near Nyquist).
            if fs >= 500.0 {
                let g10 = butterworth4_gain(10.0 * fc, fs, fc);
                assert!((g10 / 1e-4 - 1.0).abs() < 0.2, "fs {fs}: {g10}");
            }
            // A sine at fc, past the transient, comes out at 1/√2: its
            // amplitude by projection on sine and cosine over the second half
            // (whole periods), to 0.1 %.
            let n = (fs * 20.0) as usize;
            let w = |i: usize| 2.0 * PI * fc * i as f64 / fs;
            let x: Vec<f64> = (0..n).map(|i| w(i).sin()).collect();
            let y = butterworth4(&x, fs, fc);
            let (mut a, mut b) = (0.0, 0.0);
            for (i, v) in y.iter().enumerate().skip(n / 2) {
                a += v * w(i).sin();
                b += v * w(i).cos();
            }
            let amp = 2.0 / (n - n / 2) as f64 * (a * a + b * b).sqrt();
            assert!((amp - 1.0 / SQRT_2).abs() < 1e-3, "fs {fs}: {amp}");
        }
    }

    #[test]
    fn the_step_response_overshoots_as_a_4_pole_butterworth() {
        // The analogue 4-pole Butterworth's step overshoots by 10.8 % and
        // settles to 1; at fs = 100 fc the digital one is within 0.3 %.
        let (fs, fc) = (500.0, 5.0);
        let x: Vec<f64> = (0..2000).map(|i| if i < 100 { 0.0 } else { 1.0 }).collect();
        let y = butterworth4(&x, fs, fc);
        let peak = y.iter().copied().fold(f64::MIN, f64::max);
        assert!((peak - 1.108).abs() < 0.003, "overshoot {peak}");
        assert!((y[1999] - 1.0).abs() < 1e-6);
        assert!(y[..100].iter().all(|v| v.abs() < 1e-15));
        // Single pass: the response lags, half-way after about 0.1 s (the
        // analogue's 0.52 / fc... read off: between 0.08 and 0.12 s).
        let half = y.iter().position(|v| *v >= 0.5).unwrap();
        let lag = (half - 100) as f64 / fs;
        assert!((0.08..0.12).contains(&lag), "half-way after {lag} s");
        // Starting in x[0]'s steady state: a constant passes unchanged.
        assert!(
            butterworth4(&[2.5; 50], fs, fc)
                .iter()
                .all(|v| (v - 2.5).abs() < 1e-12)
        );
    }

    #[test]
    fn both_kinds_read_and_apply() {
        let f = Filter {
            kind: FilterKind::parse("butterworth4").unwrap(),
            cutoff_hz: 5.0,
        };
        assert!(
            f.apply(&[1.0; 10], 100.0)
                .iter()
                .all(|v| (v - 1.0).abs() < 1e-12)
        );
        assert!(f.check(100.0).is_ok() && f.check(10.0).is_err());
        assert_eq!(FilterKind::parse("zero-phase"), Some(FilterKind::ZeroPhase));
        assert_eq!(FilterKind::parse("bessel"), None);
    }
}
