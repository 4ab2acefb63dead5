//! The accelerometer low-pass: a second-order Butterworth run forward and
//! backward (zero phase), with the cut-off corrected so the two passes together
//! are 3 dB down at the requested frequency (Winter's correction for a dual-pass
//! filter: `f_pass = f_c / (√2 - 1)^(1/4)`).

use std::f64::consts::{PI, SQRT_2};

/// Dual-pass cut-off correction for a 2nd-order filter run twice.
pub fn dual_pass_correction() -> f64 {
    (SQRT_2 - 1.0).powf(0.25)
}

/// Biquad coefficients `(b0, b1, b2, a1, a2)` of a 2nd-order Butterworth low-pass
/// at `fc` for sample rate `fs` (bilinear transform with pre-warping).
fn butterworth2(fc: f64, fs: f64) -> [f64; 5] {
    let k = (PI * fc / fs).tan();
    let norm = 1.0 / (1.0 + SQRT_2 * k + k * k);
    let b0 = k * k * norm;
    [
        b0,
        2.0 * b0,
        b0,
        2.0 * (k * k - 1.0) * norm,
        (1.0 - SQRT_2 * k + k * k) * norm,
    ]
}

/// One pass in direct form II transposed, starting in the steady state of `x[0]`.
pub fn pass(c: &[f64; 5], x: &mut [f64]) {
    let [b0, b1, b2, a1, a2] = *c;
    let Some(&x0) = x.first() else { return };
    let mut z2 = (b2 - a2) * x0;
    let mut z1 = (b1 - a1) * x0 + z2;
    for v in x.iter_mut() {
        let xi = *v;
        let y = b0 * xi + z1;
        z1 = b1 * xi - a1 * y + z2;
        z2 = b2 * xi - a2 * y;
        *v = y;
    }
}

/// `x` sampled at `fs` Hz low-passed at `cutoff_hz` with zero phase. The ends are
/// padded by odd reflection (as scipy's `filtfilt`) so a ride's first and last
/// samples are not pulled towards zero. `cutoff_hz <= 0` returns `x` unchanged.
pub fn zero_phase_lowpass(x: &[f64], fs: f64, cutoff_hz: f64) -> Vec<f64> {
    if cutoff_hz <= 0.0 || x.len() < 2 {
        return x.to_vec();
    }
    let fc = (cutoff_hz / dual_pass_correction()).min(0.45 * fs);
    let c = butterworth2(fc, fs);
    let n = x.len();
    // One period of the cut-off, at least 3 samples, at most the signal.
    let pad = ((fs / cutoff_hz).ceil() as usize).max(3).min(n - 1);
    let mut buf = Vec::with_capacity(n + 2 * pad);
    let (first, last) = (x[0], x[n - 1]);
    buf.extend((1..=pad).rev().map(|i| 2.0 * first - x[i]));
    buf.extend_from_slice(x);
    buf.extend((1..=pad).map(|i| 2.0 * last - x[n - 1 - i]));
    pass(&c, &mut buf);
    buf.reverse();
    pass(&c, &mut buf);
    buf.reverse();
    buf[pad..pad + n].to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn amplitude(f: f64, fs: f64, fc: f64) -> f64 {
        let n = (fs * 20.0) as usize;
        let x: Vec<f64> = (0..n)
            .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
            .collect();
        let y = zero_phase_lowpass(&x, fs, fc);
        // Amplitude over the middle, away from the ends.
        y[n / 4..3 * n / 4]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
    }

    #[test]
    fn minus_3_db_at_the_cutoff_and_unity_at_dc() {
        let fs = 500.0;
        // The corrected dual pass is 3 dB down (1/√2) at fc; tolerance 1 %.
        let a = amplitude(5.0, fs, 5.0);
        assert!((a - 1.0 / SQRT_2).abs() < 0.01, "gain at fc = {a}");
        assert!(amplitude(0.5, fs, 5.0) > 0.99);
        assert!(amplitude(50.0, fs, 5.0) < 1e-3);
        let flat = zero_phase_lowpass(&[2.6; 100], fs, 5.0);
        assert!(flat.iter().all(|v| (v - 2.6).abs() < 1e-12));
    }

    #[test]
    fn two_and_three_samples_are_filtered_without_panicking() {
        // Regression (found by tests/fuzz.rs): a ride ended after one step.
        for n in 2..5 {
            let y = zero_phase_lowpass(&vec![1.5; n], 500.0, 5.0);
            assert_eq!(y.len(), n);
            assert!(y.iter().all(|v| (v - 1.5).abs() < 1e-12));
        }
    }

    #[test]
    fn zero_phase_keeps_a_peak_in_place() {
        let fs = 500.0;
        let x: Vec<f64> = (0..1000)
            .map(|i| (-((i as f64 - 500.0) / 40.0).powi(2)).exp())
            .collect();
        let y = zero_phase_lowpass(&x, fs, 5.0);
        let peak = y.iter().enumerate().fold(
            (0, f64::MIN),
            |m, (i, v)| if *v > m.1 { (i, *v) } else { m },
        );
        assert_eq!(peak.0, 500);
    }
}
