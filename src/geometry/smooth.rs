//! The smoothing fit of CAD points: the cubic smoothing spline (Reinsch 1967)
//! that passes within a tolerance of every point, for exports whose rounding
//! (1 mm, 0.1 mm) would otherwise be read as curvature.
//!
//! With knots at the chord-length parameters `t_i` of the given points `y_i`,
//! the smoothing spline `f` minimises `Σ |y_i - f(t_i)|² + α ∫ |f''(t)|² dt`.
//! It is the natural cubic spline with values `g = y - α Q γ` and second
//! derivatives `γ` (zero at both ends), where `(R + α QᵀQ) γ = Qᵀ y`; `Q` is
//! the `n × (n-2)` second-difference matrix and `R` the `(n-2)²` tridiagonal
//! one of the interpolating spline (Green & Silverman, *Nonparametric
//! Regression and Generalized Linear Models*, 1994, §2.3). `R + α QᵀQ` is
//! symmetric, positive definite and pentadiagonal, so each solve is a banded
//! LDLᵀ in O(n), the three coordinates sharing one factorisation.
//!
//! The tolerance decides α: the largest α (the smoothest curve of the family)
//! whose largest deviation `max_i |g_i - y_i|` is at most the tolerance,
//! found by bisection on log α. The deviation grows with α, from 0 (the
//! interpolating spline) to that of the least-squares line.

use super::Vec3;

/// The smoothed values at the given points and the spline's second derivatives there.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed {
    /// `g_i`, the curve at the parameter of point `i`.
    pub values: Vec<Vec3>,
    /// `γ_i`, the second derivatives (zero at both ends).
    pub second: Vec<Vec3>,
    /// The parameter steps (the given points' chord lengths, m).
    pub h: Vec<f64>,
    /// `max_i |g_i - y_i|` (m).
    pub max_deviation_m: f64,
    /// Where it is.
    pub max_deviation_at: usize,
}

/// The bisection on log α stops when α is known within 1 %: the deviation
/// changes by less than that, far below the tolerance's own precision. From
/// a bracket of about 10⁴⁰ that takes 14 solves.
const LOG_ALPHA_PRECISION: f64 = 0.01;

/// The smoothest spline of the family within `tol_m` of every point
/// (`tol_m > 0`, at least 4 points, consecutive points distinct).
pub fn smooth(points: &[Vec3], tol_m: f64) -> Smoothed {
    let sys = System::new(points);
    let len: f64 = sys.h.iter().sum();
    let mean_h = len / sys.h.len() as f64;
    // α ~ L⁴ / h for a smoothing length L (the equivalent kernel's width):
    // from a hundredth of a point spacing to ten axis lengths.
    let alpha_of = |l: f64| l.powi(4) / mean_h;
    let (mut lo, mut hi) = (alpha_of(mean_h * 1e-2).ln(), alpha_of(len * 10.0).ln());
    let mut best = sys.solve(lo.exp());
    if best.max_deviation_m > tol_m {
        // Even the least smoothing moves a point too far (a tolerance below
        // the float noise): the interpolating spline's values.
        return sys.solve(0.0);
    }
    let top = sys.solve(hi.exp());
    if top.max_deviation_m <= tol_m {
        return top;
    }
    while hi - lo > LOG_ALPHA_PRECISION {
        let mid = 0.5 * (lo + hi);
        let s = sys.solve(mid.exp());
        if s.max_deviation_m <= tol_m {
            lo = mid;
            best = s;
        } else {
            hi = mid;
        }
    }
    best
}

/// The bands of `R`, `QᵀQ` and the right-hand side `Qᵀy`.
struct System<'a> {
    y: &'a [Vec3],
    h: Vec<f64>,
    /// Column `j` of `Q` (interior knot `j + 1`): rows `j`, `j + 1`, `j + 2`.
    q: Vec<[f64; 3]>,
    /// `R`: diagonal and first off-diagonal.
    r0: Vec<f64>,
    r1: Vec<f64>,
    /// `QᵀQ`: diagonal, first and second off-diagonals.
    qq0: Vec<f64>,
    qq1: Vec<f64>,
    qq2: Vec<f64>,
    qty: Vec<Vec3>,
}

impl<'a> System<'a> {
    fn new(y: &'a [Vec3]) -> System<'a> {
        let h = super::spline::chords(y);
        let m = y.len() - 2;
        let q: Vec<[f64; 3]> = (0..m)
            .map(|j| {
                let (a, b) = (1.0 / h[j], 1.0 / h[j + 1]);
                [a, -a - b, b]
            })
            .collect();
        let r0 = (0..m).map(|j| (h[j] + h[j + 1]) / 3.0).collect();
        let r1 = (0..m).map(|j| h[j + 1] / 6.0).collect();
        let qq0 = q
            .iter()
            .map(|c| c[0] * c[0] + c[1] * c[1] + c[2] * c[2])
            .collect();
        let qq1 = (0..m)
            .map(|j| match q.get(j + 1) {
                Some(n) => q[j][1] * n[0] + q[j][2] * n[1],
                None => 0.0,
            })
            .collect();
        let qq2 = (0..m)
            .map(|j| q.get(j + 2).map_or(0.0, |n| q[j][2] * n[0]))
            .collect();
        let qty = (0..m)
            .map(|j| y[j] * q[j][0] + y[j + 1] * q[j][1] + y[j + 2] * q[j][2])
            .collect();
        System {
            y,
            h,
            q,
            r0,
            r1,
            qq0,
            qq1,
            qq2,
            qty,
        }
    }

    /// The smoothing spline for `alpha` (0: the interpolating one).
    fn solve(&self, alpha: f64) -> Smoothed {
        let ldl = self.factor(alpha);
        let gamma = self.second_derivatives(&ldl);
        let (values, worst, at) = self.values(&gamma, alpha);
        let n = self.y.len();
        let mut second = Vec::with_capacity(n);
        second.push(Vec3::zeros());
        second.extend(gamma);
        second.push(Vec3::zeros());
        Smoothed {
            values,
            second,
            h: self.h.clone(),
            max_deviation_m: worst,
            max_deviation_at: at,
        }
    }

    /// LDLᵀ of the pentadiagonal R + α QᵀQ: its diagonal d and the two
    /// subdiagonals of L, l1 = L[j+1][j] and l2 = L[j+2][j].
    fn factor(&self, alpha: f64) -> Ldl {
        let m = self.q.len();
        let mut d = vec![0.0; m];
        let mut l1 = vec![0.0; m];
        let mut l2 = vec![0.0; m];
        for j in 0..m {
            let a0 = self.r0[j] + alpha * self.qq0[j];
            let a1 = self.r1[j] + alpha * self.qq1[j];
            let a2 = alpha * self.qq2[j];
            let mut dj = a0;
            if j >= 1 {
                dj -= l1[j - 1] * l1[j - 1] * d[j - 1];
            }
            if j >= 2 {
                dj -= l2[j - 2] * l2[j - 2] * d[j - 2];
            }
            d[j] = dj;
            let carry = if j >= 1 {
                l2[j - 1] * d[j - 1] * l1[j - 1]
            } else {
                0.0
            };
            l1[j] = (a1 - carry) / dj;
            l2[j] = a2 / dj;
        }
        Ldl { d, l1, l2 }
    }

    /// γ, the spline's second derivatives at the inner knots: (R + α QᵀQ) γ
    /// = Qᵀy solved with the factors, forward then back.
    fn second_derivatives(&self, f: &Ldl) -> Vec<Vec3> {
        let (d, l1, l2) = (&f.d, &f.l1, &f.l2);
        let m = self.q.len();
        let mut z = self.qty.clone();
        for j in 0..m {
            if j >= 1 {
                let p = z[j - 1];
                z[j] -= p * l1[j - 1];
            }
            if j >= 2 {
                let p = z[j - 2];
                z[j] -= p * l2[j - 2];
            }
        }
        let mut gamma = vec![Vec3::zeros(); m];
        for j in (0..m).rev() {
            let mut x = z[j] / d[j];
            if j + 1 < m {
                x -= gamma[j + 1] * l1[j];
            }
            if j + 2 < m {
                x -= gamma[j + 2] * l2[j];
            }
            gamma[j] = x;
        }
        gamma
    }

    /// The spline's values at the knots, g = y - α Q γ, with the largest
    /// deviation from a point and that point's index.
    fn values(&self, gamma: &[Vec3], alpha: f64) -> (Vec<Vec3>, f64, usize) {
        let m = self.q.len();
        // Row i of Q γ gathers columns i - 2, i - 1 and i.
        let n = self.y.len();
        let mut values = Vec::with_capacity(n);
        let (mut worst, mut at) = (0.0f64, 0);
        for i in 0..n {
            let mut qg = Vec3::zeros();
            if i < m {
                qg += gamma[i] * self.q[i][0];
            }
            if (1..=m).contains(&i) {
                qg += gamma[i - 1] * self.q[i - 1][1];
            }
            if i >= 2 && i - 2 < m {
                qg += gamma[i - 2] * self.q[i - 2][2];
            }
            let g = self.y[i] - qg * alpha;
            let dev = (g - self.y[i]).norm();
            // A NaN (a solve gone wrong) counts as too far.
            let dev = if dev.is_nan() { f64::INFINITY } else { dev };
            if dev > worst {
                worst = dev;
                at = i;
            }
            values.push(g);
        }
        (values, worst, at)
    }
}

/// The factors of [`System::factor`]: LDLᵀ with L unit lower triangular and
/// two subdiagonals wide.
struct Ldl {
    d: Vec<f64>,
    l1: Vec<f64>,
    l2: Vec<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn no_smoothing_interpolates_and_a_line_stays_a_line() {
        let pts: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new(i as f64 * 0.7, 0.1 * i as f64, 5.0 - 0.3 * i as f64))
            .collect();
        let s = System::new(&pts).solve(0.0);
        assert!(s.max_deviation_m < 1e-12);
        // A line has no curvature to penalise: the smoothest spline is the line.
        let s = smooth(&pts, 0.01);
        for (g, y) in s.values.iter().zip(&pts) {
            assert_relative_eq!(*g, *y, epsilon = 1e-9);
        }
        assert!(s.second.iter().all(|m| m.norm() < 1e-6));
    }

    #[test]
    fn rounding_noise_is_smoothed_within_the_tolerance() {
        // An arc of radius 6 m, 2 cm apart, rounded to 1 mm: the interpolating
        // spline's second derivatives are noise of ~ q/h² = 2.5 /m; smoothed
        // within 1 mm they come back to the arc's 1/6 /m within 20 %.
        let pts: Vec<Vec3> = (0..400)
            .map(|i| {
                let a = i as f64 * 0.02 / 6.0;
                Vec3::new(6.0 * a.cos(), 6.0 * a.sin(), 0.0).map(|c| (c * 1e3).round() / 1e3)
            })
            .collect();
        let raw = System::new(&pts).solve(0.0);
        let worst_raw = raw.second.iter().map(|m| m.norm()).fold(0.0, f64::max);
        assert!(worst_raw > 1.0, "{worst_raw}");
        let s = smooth(&pts, 1e-3);
        assert!(s.max_deviation_m <= 1e-3 && s.max_deviation_m > 4e-4);
        for m in &s.second[20..380] {
            assert!((m.norm() - 1.0 / 6.0).abs() < 0.2 / 6.0, "{}", m.norm());
        }
    }
}
