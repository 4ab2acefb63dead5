//! The cross-correlation alignment's score at every lag: the Pearson
//! correlation of the simulated |G| with the stretch of the measured |G| it
//! overlaps, for every shift that keeps at least half the ride in the log.
//!
//! One Pearson correlation per lag is O(n·m) for a log of n samples and a
//! ride of m. Here each lag costs O(1) past two O((n + m) log m) passes:
//! the overlap's sums and sums of squares come from prefix sums, and the
//! cross products `Σ s[k]·x[k + lag]` from FFT correlation in overlap-save
//! blocks (each block an FFT of a fixed length of about 2m, so the memory is
//! O(m) beside the signals, and the observer is asked between blocks whether
//! to go on). Both signals are centred first (a Pearson correlation does not
//! change when a constant is added to either), which keeps the prefix sums'
//! cancellation small.

use crate::sim::Observer;
use realfft::RealFftPlanner;

/// An overlap whose variance is below this share of its sum of squares
/// (about the rounding left by prefix sums of a constant stretch) is taken as
/// constant: no correlation, 0, as the one-lag Pearson correlation gives.
const FLAT: f64 = 1e-9;

/// Why no scores were made.
#[derive(Debug, Clone, PartialEq)]
pub enum ScoreStop {
    /// The observer asked to stop.
    Interrupted,
    /// The FFT refused its buffers (a length mismatch: a bug).
    Fft(String),
}

/// For each lag `l` in `-half ..= log.len() - half` (index `l + half`): the
/// Pearson correlation of `sim[k]` with `log[k + l]` over the `k` where both
/// exist, or -1 where fewer than 3 samples overlap (the lag cannot win), or
/// 0 where either side of the overlap is constant. `obs` hears the fraction
/// of the lags done and may stop it.
pub fn scores(
    sim: &[f64],
    log: &[f64],
    half: usize,
    obs: &mut dyn Observer,
) -> Result<Vec<f64>, ScoreStop> {
    let (m, n) = (sim.len(), log.len());
    let lags = n + 1;
    let centred = |v: &[f64]| {
        let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
        v.iter().map(|x| x - mean).collect::<Vec<f64>>()
    };
    let (s, x) = (centred(sim), centred(log));
    let (ps, ps2) = prefix_sums(&s);
    let (px, px2) = prefix_sums(&x);
    let cross = cross_products(&s, &x, half, lags, obs)?;
    Ok(cross
        .iter()
        .enumerate()
        .map(|(i, &c)| {
            let l = i as isize - half as isize;
            let from = (-l).max(0) as usize;
            let to = m.min((n as isize - l).max(0) as usize);
            if to <= from + 2 {
                return -1.0;
            }
            let k = (to - from) as f64;
            let (a, b) = ((from as isize + l) as usize, (to as isize + l) as usize);
            let (ss, ss2) = (ps[to] - ps[from], ps2[to] - ps2[from]);
            let (sx, sx2) = (px[b] - px[a], px2[b] - px2[a]);
            let (vs, vx) = (ss2 - ss * ss / k, sx2 - sx * sx / k);
            if vs <= FLAT * ss2 || vx <= FLAT * sx2 {
                return 0.0;
            }
            ((c - ss * sx / k) / (vs * vx).sqrt()).clamp(-1.0, 1.0)
        })
        .collect())
}

/// `(Σ v[..i], Σ v[..i]²)` for every `i` in `0..=v.len()`.
fn prefix_sums(v: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut p = Vec::with_capacity(v.len() + 1);
    let mut p2 = Vec::with_capacity(v.len() + 1);
    let (mut a, mut b) = (0.0, 0.0);
    p.push(a);
    p2.push(b);
    for x in v {
        a += x;
        b += x * x;
        p.push(a);
        p2.push(b);
    }
    (p, p2)
}

/// `c[i] = Σ_k s[k]·y[k + i]` for `i` in `0..count`, where `y[j]` is
/// `x[j - half]` inside `x` and 0 outside: by overlap-save, each block of
/// output from one forward and one inverse real FFT of length `len` (a power
/// of two at least twice `s`), `len - s.len() + 1` outputs per block.
fn cross_products(
    s: &[f64],
    x: &[f64],
    half: usize,
    count: usize,
    obs: &mut dyn Observer,
) -> Result<Vec<f64>, ScoreStop> {
    let m = s.len();
    let len = (2 * m).max(64).next_power_of_two();
    let valid = len - m + 1;
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(len);
    let inv = planner.plan_fft_inverse(len);
    let fft = |e: realfft::FftError| ScoreStop::Fft(e.to_string());
    let mut buf = fwd.make_input_vec();
    buf[..m].copy_from_slice(s);
    let mut s_spec = fwd.make_output_vec();
    fwd.process(&mut buf, &mut s_spec).map_err(fft)?;
    // The correlation theorem: conj(S)·Y transforms back to
    // len · Σ_k s[k]·y[(k + i) mod len]; no wrap for i ≤ len - m.
    s_spec.iter_mut().for_each(|v| *v = v.conj() / len as f64);
    let mut spec = fwd.make_output_vec();
    let mut out = Vec::with_capacity(count);
    let y = |j: usize| {
        j.checked_sub(half)
            .and_then(|k| x.get(k))
            .copied()
            .unwrap_or(0.0)
    };
    while out.len() < count {
        let i0 = out.len();
        for (j, b) in buf.iter_mut().enumerate() {
            *b = y(i0 + j);
        }
        fwd.process(&mut buf, &mut spec).map_err(fft)?;
        for (v, w) in spec.iter_mut().zip(&s_spec) {
            *v *= w;
        }
        // The spectrum of a real signal is real at 0 and at len / 2; the
        // inverse transform insists on it exactly.
        let last = spec.len() - 1;
        spec[0].im = 0.0;
        spec[last].im = 0.0;
        inv.process(&mut spec, &mut buf).map_err(fft)?;
        let take = valid.min(count - i0);
        out.extend_from_slice(&buf[..take]);
        if !obs.progress(out.len() as f64 / count as f64) {
            return Err(ScoreStop::Interrupted);
        }
    }
    Ok(out)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::measured::align::pearson;
    use crate::sim::NoObserver;

    /// The one-lag Pearson correlation at every lag, as the alignment made
    /// them before: the reference the fast scores are held to.
    pub(crate) fn brute(sim: &[f64], log: &[f64], half: usize) -> Vec<f64> {
        let (m, n) = (sim.len(), log.len());
        (-(half as isize)..=(n as isize - half as isize))
            .map(|l| {
                let from = (-l).max(0) as usize;
                let to = m.min((n as isize - l).max(0) as usize);
                if to <= from + 2 {
                    return -1.0;
                }
                let w: Vec<f64> = (from..to).map(|k| log[(k as isize + l) as usize]).collect();
                pearson(&sim[from..to], &w)
            })
            .collect()
    }

    /// A reproducible uniform stream in [0, 1) (xorshift64*).
    fn noise(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed.max(1);
        move || {
            s ^= s >> 12;
            s ^= s << 25;
            s ^= s >> 27;
            (s.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn worst_difference(sim: &[f64], log: &[f64], half: usize) -> f64 {
        let fast = scores(sim, log, half, &mut NoObserver).unwrap_or_default();
        let slow = brute(sim, log, half);
        assert_eq!(fast.len(), slow.len());
        fast.iter()
            .zip(&slow)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    }

    /// Random signals of many lengths, the log shorter and longer than the
    /// ride, around 1 g as |G| is: every lag's score within 1e-9 of the
    /// brute force (the prefix sums and the FFT each leave rounding of about
    /// 1e-13 of the sums here; 1e-9 leaves room for short overlaps, whose
    /// variance is small beside their sums).
    #[test]
    fn every_lag_scores_as_the_one_lag_pearson_on_random_signals() {
        let mut r = noise(7);
        let mut worst: f64 = 0.0;
        for (m, n) in [
            (3, 3),
            (5, 40),
            (40, 5),
            (100, 1000),
            (700, 300),
            (1000, 4000),
        ] {
            let sim: Vec<f64> = (0..m).map(|_| 1.0 + 0.5 * (r() - 0.5)).collect();
            let log: Vec<f64> = (0..n).map(|_| 1.0 + 0.5 * (r() - 0.5)).collect();
            worst = worst.max(worst_difference(&sim, &log, m / 2));
        }
        println!("random signals: largest score difference {worst:.2e}");
        assert!(worst < 1e-9, "{worst}");
    }

    /// A ride-like |G| (a slow rise and bends as G bumps, a filtered look)
    /// hidden in a longer log with noise and a quiet start: the scores within
    /// 1e-9, and the same best lag.
    #[test]
    fn a_ride_hidden_in_a_log_scores_as_the_brute_force() {
        let mut r = noise(11);
        let m = 1500;
        let sim: Vec<f64> = (0..m)
            .map(|k| {
                let t = k as f64 * 0.01;
                1.0 + 0.8 * (-(t - 4.0).powi(2)).exp()
                    + 0.5 * (-(t - 9.0).powi(2) / 0.5).exp()
                    + 0.1 * (t * 2.0).sin()
            })
            .collect();
        let lead = 1234;
        let log: Vec<f64> = (0..6000)
            .map(|i| {
                let base = if i >= lead && i < lead + m {
                    sim[i - lead]
                } else {
                    1.0
                };
                base + 0.02 * (r() - 0.5)
            })
            .collect();
        let worst = worst_difference(&sim, &log, m / 2);
        println!("ride in a log: largest score difference {worst:.2e}");
        assert!(worst < 1e-9, "{worst}");
        let fast = scores(&sim, &log, m / 2, &mut NoObserver).unwrap_or_default();
        let best = |v: &[f64]| {
            v.iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map(|(i, _)| i)
        };
        assert_eq!(best(&fast), best(&brute(&sim, &log, m / 2)));
        assert_eq!(best(&fast), Some(lead + m / 2));
    }

    /// A constant stretch has no correlation (0), as the one-lag Pearson
    /// correlation of an exactly constant window gives.
    #[test]
    fn a_constant_overlap_scores_zero() {
        let sim: Vec<f64> = (0..50).map(|k| (k as f64 * 0.3).sin()).collect();
        let log = vec![1.0; 400];
        let fast = scores(&sim, &log, 25, &mut NoObserver).unwrap_or_default();
        assert!(fast.iter().all(|v| *v == 0.0 || *v == -1.0), "{fast:?}");
    }

    /// An observer that says stop stops the scores between blocks.
    #[test]
    fn the_observer_stops_the_scores() {
        struct StopAfter(usize);
        impl Observer for StopAfter {
            fn progress(&mut self, _: f64) -> bool {
                self.0 = self.0.saturating_sub(1);
                self.0 > 0
            }
        }
        let sim = vec![1.0; 100];
        let log = vec![1.0; 100_000];
        let mut obs = StopAfter(3);
        assert_eq!(
            scores(&sim, &log, 50, &mut obs),
            Err(ScoreStop::Interrupted)
        );
        assert_eq!(obs.0, 0);
    }
}
