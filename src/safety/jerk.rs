//! Jerk: the rate of change of the filtered G-load (g/s), an informative
//! comfort figure. No limit is applied: no rule set slidecheck carries
//! (EN 1069-1 as the seed paper reports it, the body-axis envelopes of
//! `rules/astm-f2291.toml`) contains one, and no published jerk limit for
//! water slides was found (docs/model.md, "Jerk").

/// The rate of change of `g` (g, every `dt_s`) in g/s: central differences
/// inside, one-sided at the two ends; empty for an empty series, zero for a
/// single value. Of the filtered G, so that the contact's millisecond
/// transients (which the filter exists to remove) do not swamp it.
pub fn rate(g: &[f64], dt_s: f64) -> Vec<f64> {
    let n = g.len();
    match n {
        0 => Vec::new(),
        1 => vec![0.0],
        _ => (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                (g[b] - g[a]) / ((b - a) as f64 * dt_s)
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::rate;

    /// A G that rises linearly has its slope as jerk everywhere; a
    /// sinusoid's jerk is its derivative within the central difference's
    /// error, (ω dt)² / 6 relative.
    #[test]
    fn the_rate_of_a_line_and_of_a_sine_is_their_derivative() {
        let dt = 0.002;
        let line: Vec<f64> = (0..500).map(|i| 1.0 + 3.0 * i as f64 * dt).collect();
        for j in rate(&line, dt) {
            assert!((j - 3.0).abs() < 1e-9, "{j}");
        }
        let w = 2.0 * std::f64::consts::PI * 2.0;
        let sine: Vec<f64> = (0..1000)
            .map(|i| 1.0 + 0.5 * (w * i as f64 * dt).sin())
            .collect();
        let j = rate(&sine, dt);
        let tol = 0.5 * w * (w * dt).powi(2) / 6.0 * 1.01;
        for (i, v) in j.iter().enumerate().skip(1).take(998) {
            let want = 0.5 * w * (w * i as f64 * dt).cos();
            assert!((v - want).abs() <= tol, "at {i}: {v} against {want}");
        }
        assert_eq!(rate(&[], dt), Vec::<f64>::new());
        assert_eq!(rate(&[2.0], dt), vec![0.0]);
    }
}
