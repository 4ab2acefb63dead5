//! The one G colour scale, shared by the report and the review page
//! (`static/js/colour.js` computes the same colours; a browser test holds the
//! two to each other): blue at rest, green at 1 g, yellow at the safe limit,
//! red at the never-exceed limit, purple at the top of the scale, half as far
//! again as the never-exceed limit and at least 6 g. Stretches flown without
//! contact are not a G level and get a colour outside the scale.

/// A stretch flown without contact (G is near 0 there, which the scale would
/// show as calm blue).
pub const AIRBORNE: &str = "#ed64a6";
/// Where there is no value.
pub const NO_DATA: &str = "#a0aec0";

const BLUE: [f64; 3] = [43.0, 108.0, 176.0];
const GREEN: [f64; 3] = [56.0, 161.0, 105.0];
const YELLOW: [f64; 3] = [236.0, 201.0, 75.0];
const RED: [f64; 3] = [229.0, 62.0, 62.0];
const PURPLE: [f64; 3] = [85.0, 60.0, 154.0];

/// The top of the scale (g) for a never-exceed limit `never`.
pub fn scale_max(never: f64) -> f64 {
    (never * 1.5).max(6.0)
}

/// The scale's stops (g, colour) for the limits `safe` and `never`.
pub fn stops(safe: f64, never: f64) -> Vec<(f64, [f64; 3])> {
    let mut s = vec![(0.0, BLUE)];
    if safe > 1.0 {
        s.push((1.0, GREEN));
    }
    if safe > 0.0 {
        s.push((safe, YELLOW));
    }
    if never > safe {
        s.push((never, RED));
    }
    s.push((scale_max(never), PURPLE));
    s
}

fn css([r, g, b]: [f64; 3]) -> String {
    format!("rgb({r:.0},{g:.0},{b:.0})")
}

/// The colour of `g` (CSS `rgb(...)`), as the page computes it.
pub fn g_colour(g: f64, safe: f64, never: f64) -> String {
    if !g.is_finite() {
        return NO_DATA.to_string();
    }
    let stops = stops(safe, never);
    let x = g.clamp(0.0, scale_max(never));
    for w in stops.windows(2) {
        let ((g0, c0), (g1, c1)) = (w[0], w[1]);
        if x <= g1 {
            let f = (x - g0) / (g1 - g0);
            return css([0, 1, 2].map(|k| (c0[k] + (c1[k] - c0[k]) * f).round()));
        }
    }
    css(PURPLE)
}

/// A stop's colour as CSS, for gradients.
pub fn css_of(c: [f64; 3]) -> String {
    css(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limits_get_their_colours() {
        assert_eq!(g_colour(0.0, 2.6, 4.0), "rgb(43,108,176)");
        assert_eq!(g_colour(1.0, 2.6, 4.0), "rgb(56,161,105)");
        assert_eq!(g_colour(2.6, 2.6, 4.0), "rgb(236,201,75)");
        assert_eq!(g_colour(4.0, 2.6, 4.0), "rgb(229,62,62)");
        assert_eq!(g_colour(6.0, 2.6, 4.0), "rgb(85,60,154)");
        assert_eq!(g_colour(60.0, 2.6, 4.0), "rgb(85,60,154)");
        assert_eq!(g_colour(f64::NAN, 2.6, 4.0), NO_DATA);
        assert_eq!(scale_max(4.0), 6.0);
        assert_eq!(scale_max(5.0), 7.5);
    }
}
