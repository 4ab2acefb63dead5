//! Levenberg-Marquardt least squares with bounds, for residuals that come
//! from simulations: no analytic Jacobian, so a finite-difference one, and
//! the residual function takes a batch of points at once so that a
//! Jacobian's points are evaluated side by side.
//!
//! Each iteration solves `(JᵀJ + λ diag(JᵀJ)) δ = −Jᵀr` (Marquardt's
//! scaling: a parameter's step does not depend on its units) over the free
//! parameters, clamps the step into the bounds, and accepts it if it lowers
//! `|r|²` (then `λ` shrinks, towards Gauss-Newton) or raises `λ` and tries
//! again (towards a short gradient step). A parameter on a bound whose
//! gradient points out of the box is held there for that iteration (the
//! active set), so the others still move.
//!
//! The uncertainty is the linearised one at the optimum: the covariance
//! `s² (JᵀJ)⁻¹`, `s² = |r|² / (m − n)` the residual variance, which scales
//! the stated σ of the residuals by how well they are met.

use nalgebra::{DMatrix, DVector};

/// Residuals for each of a batch of points: `f(&[x₁, x₂, ..])[k]` are the
/// residuals at `x_k`, all of the same length.
pub type Batch<'a> = dyn Fn(&[Vec<f64>]) -> Vec<Vec<f64>> + Sync + 'a;

/// The box, the steps and the stopping rules.
#[derive(Debug, Clone)]
pub struct Settings {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// The finite-difference step of each parameter.
    pub step: Vec<f64>,
    /// Central differences (two points per parameter) or forward (one).
    pub central: bool,
    pub max_iterations: usize,
    /// Stop when an accepted step lowers `|r|²` by less than this share.
    pub ftol: f64,
    /// Stop when an accepted step moves no parameter by more than this.
    pub xtol: f64,
}

/// The fit.
#[derive(Debug, Clone)]
pub struct Solution {
    pub x: Vec<f64>,
    /// The residuals at `x`, and `|r|²`.
    pub r: Vec<f64>,
    pub cost: f64,
    /// The Jacobian at `x`.
    pub j: DMatrix<f64>,
    /// `s² (JᵀJ)⁻¹`; `None` when `JᵀJ` is singular (a parameter that
    /// moves no residual, or two that move them alike).
    pub covariance: Option<DMatrix<f64>>,
    /// The residual variance `|r|² / (m − n)`.
    pub s2: f64,
    pub iterations: usize,
    /// Whether a stopping rule was met (not the iteration limit).
    pub converged: bool,
    /// Each parameter on its lower or upper bound.
    pub at_bound: Vec<bool>,
}

impl Solution {
    /// Each parameter's standard deviation, NaN without a covariance.
    pub fn sigma(&self) -> Vec<f64> {
        (0..self.x.len())
            .map(|k| {
                self.covariance
                    .as_ref()
                    .map_or(f64::NAN, |c| c[(k, k)].max(0.0).sqrt())
            })
            .collect()
    }

    /// The correlation matrix of the covariance.
    pub fn correlation(&self) -> Option<DMatrix<f64>> {
        self.covariance.as_ref().map(correlation)
    }
}

/// The correlations of a covariance matrix.
pub fn correlation(c: &DMatrix<f64>) -> DMatrix<f64> {
    let n = c.nrows();
    DMatrix::from_fn(n, n, |a, b| {
        let d = (c[(a, a)] * c[(b, b)]).sqrt();
        if d > 0.0 { c[(a, b)] / d } else { f64::NAN }
    })
}

fn sum2(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// The residuals at `x` and their Jacobian there, by central differences
/// (one-sided where a step would leave the box), every point in one batch.
pub fn jacobian(f: &Batch<'_>, x: &[f64], s: &Settings) -> (Vec<f64>, DMatrix<f64>) {
    let n = x.len();
    let mut points = vec![x.to_vec()];
    // For each parameter: the points' indices and the distance between them.
    let mut pairs = Vec::with_capacity(n);
    for k in 0..n {
        let h = s.step[k];
        let up = (x[k] + h).min(s.upper[k]);
        let down = if s.central || up <= x[k] {
            (x[k] - h).max(s.lower[k])
        } else {
            x[k]
        };
        let mut at = |v: f64| {
            if v == x[k] {
                0
            } else {
                let mut p = x.to_vec();
                p[k] = v;
                points.push(p);
                points.len() - 1
            }
        };
        let (a, b) = (at(up), at(down));
        pairs.push((a, b, up - down));
    }
    let rs = f(&points);
    let m = rs[0].len();
    let mut j = DMatrix::zeros(m, n);
    for (k, &(a, b, d)) in pairs.iter().enumerate() {
        if d > 0.0 {
            for i in 0..m {
                j[(i, k)] = (rs[a][i] - rs[b][i]) / d;
            }
        }
    }
    (rs[0].clone(), j)
}

/// `s² (JᵀJ)⁻¹` and `s²` for residuals `r` with Jacobian `j`.
pub fn covariance(j: &DMatrix<f64>, r: &[f64]) -> (Option<DMatrix<f64>>, f64) {
    let (m, n) = (j.nrows(), j.ncols());
    let s2 = sum2(r) / (m.saturating_sub(n).max(1) as f64);
    let jtj = j.transpose() * j;
    let inv = jtj.cholesky().map(|c| c.inverse() * s2);
    (inv, s2)
}

/// Minimises `|f(x)|²` from `x0` within the box of `s`.
pub fn solve(f: &Batch<'_>, x0: &[f64], s: &Settings) -> Solution {
    let n = x0.len();
    let clamp = |x: &mut [f64]| {
        for ((v, lo), hi) in x.iter_mut().zip(&s.lower).zip(&s.upper) {
            *v = v.clamp(*lo, *hi);
        }
    };
    let mut x = x0.to_vec();
    clamp(&mut x);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut converged = false;
    loop {
        let (r, j) = jacobian(f, &x, s);
        let cost = sum2(&r);
        if converged || iterations >= s.max_iterations || cost == 0.0 {
            let (covariance, s2) = covariance(&j, &r);
            let at_bound = (0..n)
                .map(|k| x[k] <= s.lower[k] || x[k] >= s.upper[k])
                .collect();
            return Solution {
                x,
                r,
                cost,
                j,
                covariance,
                s2,
                iterations,
                converged: converged || cost == 0.0,
                at_bound,
            };
        }
        iterations += 1;
        let jt = j.transpose();
        let a = &jt * &j;
        let g = &jt * DVector::from_column_slice(&r);
        // The active set: held on a bound the descent would leave by, or
        // moving no residual.
        let free: Vec<usize> = (0..n)
            .filter(|&k| {
                let out = (x[k] <= s.lower[k] && g[k] > 0.0) || (x[k] >= s.upper[k] && g[k] < 0.0);
                !out && a[(k, k)] > 0.0
            })
            .collect();
        if free.is_empty() {
            converged = true;
            continue;
        }
        let mut accepted = false;
        while lambda < 1e12 {
            let nf = free.len();
            let mut m = DMatrix::from_fn(nf, nf, |p, q| a[(free[p], free[q])]);
            for p in 0..nf {
                m[(p, p)] *= 1.0 + lambda;
            }
            let rhs = DVector::from_fn(nf, |p, _| -g[free[p]]);
            let Some(delta) = m.cholesky().map(|c| c.solve(&rhs)) else {
                lambda *= 10.0;
                continue;
            };
            let mut trial = x.clone();
            for (p, &k) in free.iter().enumerate() {
                trial[k] += delta[p];
            }
            clamp(&mut trial);
            let rt = f(std::slice::from_ref(&trial)).remove(0);
            let ct = sum2(&rt);
            if ct < cost {
                let moved = (0..n).map(|k| (trial[k] - x[k]).abs()).fold(0.0, f64::max);
                converged = (cost - ct) <= s.ftol * cost || moved <= s.xtol;
                x = trial;
                lambda = (lambda / 3.0).max(1e-9);
                accepted = true;
                break;
            }
            lambda *= 4.0;
        }
        if !accepted {
            // No step lowers the cost: a minimum as far as the residuals
            // can tell.
            converged = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(n: usize, step: f64) -> Settings {
        Settings {
            lower: vec![-1e3; n],
            upper: vec![1e3; n],
            step: vec![step; n],
            central: true,
            max_iterations: 100,
            ftol: 1e-30,
            xtol: 1e-14,
        }
    }

    fn batch<'a>(
        f: impl Fn(&[f64]) -> Vec<f64> + Sync + 'a,
    ) -> impl Fn(&[Vec<f64>]) -> Vec<Vec<f64>> + Sync + 'a {
        move |xs: &[Vec<f64>]| xs.iter().map(|x| f(x)).collect()
    }

    /// y = a exp(b x), noise-free: a and b recovered to 1e-8 from far off.
    #[test]
    fn recovers_an_exponential() {
        let (a, b) = (2.5, -0.7);
        let xs: Vec<f64> = (0..20).map(|i| i as f64 * 0.25).collect();
        let ys: Vec<f64> = xs.iter().map(|x| a * (b * x).exp()).collect();
        let f = batch(|p: &[f64]| {
            xs.iter()
                .zip(&ys)
                .map(|(x, y)| p[0] * (p[1] * x).exp() - y)
                .collect()
        });
        let sol = solve(&f, &[1.0, 0.3], &settings(2, 1e-6));
        assert!(sol.converged);
        assert!((sol.x[0] - a).abs() < 1e-8, "{:?}", sol.x);
        assert!((sol.x[1] - b).abs() < 1e-8, "{:?}", sol.x);
    }

    /// A weighted straight line: the fit and its covariance are the closed
    /// form's, s² Σ⁻¹ with Σ = [[S, Sx], [Sx, Sxx]] of the weights w = 1/σ².
    #[test]
    fn a_straight_lines_covariance_is_the_closed_forms() {
        let xs = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let ys = [1.1, 2.9, 5.2, 6.8, 9.1, 11.2, 12.8];
        let sig = [0.1, 0.2, 0.1, 0.3, 0.2, 0.1, 0.2];
        let f = batch(|p: &[f64]| {
            (0..xs.len())
                .map(|i| (p[0] + p[1] * xs[i] - ys[i]) / sig[i])
                .collect()
        });
        let sol = solve(&f, &[0.0, 0.0], &settings(2, 1e-3));
        let w: Vec<f64> = sig.iter().map(|s| 1.0 / (s * s)).collect();
        let s: f64 = w.iter().sum();
        let sx: f64 = (0..7).map(|i| w[i] * xs[i]).sum();
        let sxx: f64 = (0..7).map(|i| w[i] * xs[i] * xs[i]).sum();
        let sy: f64 = (0..7).map(|i| w[i] * ys[i]).sum();
        let sxy: f64 = (0..7).map(|i| w[i] * xs[i] * ys[i]).sum();
        let d = s * sxx - sx * sx;
        let (c0, c1) = ((sxx * sy - sx * sxy) / d, (s * sxy - sx * sy) / d);
        assert!((sol.x[0] - c0).abs() < 1e-9 && (sol.x[1] - c1).abs() < 1e-9);
        let chi2: f64 = (0..7)
            .map(|i| ((c0 + c1 * xs[i] - ys[i]) / sig[i]).powi(2))
            .sum();
        let s2 = chi2 / 5.0;
        assert!((sol.s2 - s2).abs() < 1e-9 * s2);
        let c = sol.covariance.as_ref().expect("covariance");
        let want = [[sxx / d, -sx / d], [-sx / d, s / d]];
        for (p, row) in want.iter().enumerate() {
            for (q, v) in row.iter().enumerate() {
                assert!(
                    (c[(p, q)] - s2 * v).abs() < 1e-9 * (s2 * v).abs(),
                    "{p} {q}"
                );
            }
        }
        let r = sol.correlation().expect("correlation");
        assert!((r[(0, 1)] - (-sx / (s * sxx).sqrt())).abs() < 1e-9);
    }

    /// A bound the optimum lies beyond holds its parameter there and the
    /// other still reaches its best value given it.
    #[test]
    fn a_bound_holds_and_the_rest_still_fit() {
        // Minimum at (3, -2); the box stops x₀ at 1.
        let f = batch(|p: &[f64]| vec![p[0] - 3.0, p[1] + 2.0, 0.5 * (p[0] - 3.0) + (p[1] + 2.0)]);
        let mut s = settings(2, 1e-4);
        s.upper[0] = 1.0;
        let sol = solve(&f, &[0.0, 0.0], &s);
        assert_eq!(sol.x[0], 1.0);
        assert_eq!(sol.at_bound, vec![true, false]);
        // Given x₀ = 1: minimise (p₁+2)² + (−1 + p₁ + 2)² → p₁ = −1.5, to
        // what |r|² (4.25 there) can tell in double precision.
        assert!((sol.x[1] + 1.5).abs() < 1e-6, "{:?}", sol.x);
    }

    /// A parameter that moves no residual leaves JᵀJ singular: no covariance.
    #[test]
    fn a_parameter_that_moves_nothing_has_no_covariance() {
        let f = batch(|p: &[f64]| vec![p[0] - 1.0, 2.0 * p[0] - 1.0]);
        let f2 = |xs: &[Vec<f64>]| f(&xs.iter().map(|x| vec![x[0]]).collect::<Vec<_>>());
        let sol = solve(&f2, &[0.0, 5.0], &settings(2, 1e-4));
        assert!(sol.covariance.is_none());
        assert!((sol.x[0] - 0.6).abs() < 1e-9, "{:?}", sol.x);
    }
}
