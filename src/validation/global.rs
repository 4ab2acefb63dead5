//! One least-squares fit of the full model's free parameters ([`Params`])
//! over every published figure of the set, and leave-one-slide-out: each
//! slide's figures predicted by a fit to all the others.
//!
//! The fit is in the logarithms of the parameters (each is a positive
//! scale, and a step of 2 % means as much for a friction of 0.06 as for a
//! drag factor of 1), with central differences of ±2 % for the Jacobian
//! ([`STEP`]): a smaller step would see the ride's discrete end (a ride
//! time moves in steps of `dt`) more than the parameter. The uncertainty is
//! `s² (JᵀJ)⁻¹` in those logarithms, so a parameter's σ is relative. A
//! parameter whose relative σ is above
//! [`calibrate::MAX_RELATIVE_SIGMA`](crate::measured::calibrate::MAX_RELATIVE_SIGMA),
//! or correlated above
//! [`calibrate::MAX_CORRELATION`](crate::measured::calibrate::MAX_CORRELATION)
//! with a better-known one, is reported as one the set does not determine,
//! as a calibration against measured runs reports it.
//!
//! Leave-one-out refits from the full fit without the slide's figures
//! (every figure of a slide out together: a slide's figures share its
//! design's assumptions) and compares the slide's figures at that fit with
//! the published ones: the out-of-sample spread is what a new slide's
//! figure can be expected to meet.

use super::lm::{self, Settings, Solution};
use super::{Evaluator, Params, Set};
use crate::measured::calibrate::{MAX_CORRELATION, MAX_RELATIVE_SIGMA};
use nalgebra::DMatrix;
use rayon::prelude::*;
use std::fmt::Write;

/// The finite-difference step, in the parameters' logarithms: ±2 %.
pub const STEP: f64 = 0.02;
/// Most iterations of one fit.
pub const MAX_ITERATIONS: usize = 30;
/// A fit stops when an accepted step lowers `|r|²` by less than this
/// share, or moves no parameter by more than [`XTOL`] (0.1 %): the
/// residuals move in small steps of their own (a ride's discrete end), and
/// a finer optimum is not a better one.
pub const FTOL: f64 = 1e-4;
pub const XTOL: f64 = 1e-3;
/// The two bands counted: within 15 % and within a third (either way).
pub const BANDS: [(f64, f64); 2] = [(0.85, 1.15), (0.75, 1.33)];

/// The fit's box and steps in the logarithms of the `free` parameters
/// (indices into [`Params::NAMES`]).
pub fn settings(free: &[usize]) -> Settings {
    Settings {
        lower: free.iter().map(|&k| Params::BOUNDS[k].0.ln()).collect(),
        upper: free.iter().map(|&k| Params::BOUNDS[k].1.ln()).collect(),
        step: vec![STEP; free.len()],
        central: true,
        max_iterations: MAX_ITERATIONS,
        ftol: FTOL,
        xtol: XTOL,
    }
}

/// `base` with the `free` parameters at the logarithms `x`.
fn params_at(base: &Params, free: &[usize], x: &[f64]) -> Params {
    let mut a = base.to_array();
    for (&k, v) in free.iter().zip(x) {
        a[k] = v.exp();
    }
    Params::from_array(&a)
}

/// Fits the `free` parameters to `figures` (indices into the set's) from
/// `start`, the others held at their values there.
pub fn fit_figures(
    ev: &Evaluator<'_>,
    figures: &[usize],
    start: &Params,
    free: &[usize],
) -> Solution {
    let f = |xs: &[Vec<f64>]| {
        let points: Vec<Params> = xs.iter().map(|x| params_at(start, free, x)).collect();
        ev.residuals(&points, figures)
    };
    let a = start.to_array();
    let x0: Vec<f64> = free.iter().map(|&k| a[k].ln()).collect();
    lm::solve(&f, &x0, &settings(free))
}

/// What the set says about a fit's figures: the spread of their
/// log-ratios and how many lie within each of [`BANDS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// Figures, and how many of them failed (no ratio).
    pub n: usize,
    pub failed: usize,
    /// The root mean square of `ln(simulated / published)` over the rest.
    pub rms: f64,
    /// How many ratios lie within each band.
    pub within: [usize; 2],
}

impl Stats {
    pub fn of(log_ratios: &[Option<f64>]) -> Stats {
        let ok: Vec<f64> = log_ratios.iter().flatten().copied().collect();
        let rms = (ok.iter().map(|v| v * v).sum::<f64>() / ok.len().max(1) as f64).sqrt();
        let within =
            BANDS.map(|(lo, hi)| ok.iter().filter(|l| (lo..=hi).contains(&l.exp())).count());
        Stats {
            n: log_ratios.len(),
            failed: log_ratios.len() - ok.len(),
            rms,
            within,
        }
    }

    /// The RMS as a ±% 1σ: `exp(rms) − 1`.
    pub fn percent(&self) -> f64 {
        100.0 * self.rms.exp_m1()
    }
}

/// One slide left out.
#[derive(Debug, Clone)]
pub struct LeftOut {
    pub slide: usize,
    /// The fit without its figures.
    pub params: Params,
    pub iterations: usize,
    pub converged: bool,
}

/// The fit, its uncertainty and leave-one-out.
#[derive(Debug, Clone)]
pub struct Study {
    /// The parameters fitted (indices into [`Params::NAMES`]); the others
    /// are held at their values in `start`.
    pub free: Vec<usize>,
    /// Where the fit started, each figure's log-ratio and `|r|²` there.
    pub start: Params,
    pub start_log_ratios: Vec<Option<f64>>,
    pub start_cost: f64,
    pub params: Params,
    /// The fit in the free parameters' logarithms.
    pub solution: Solution,
    /// Each figure's log-ratio at the fit.
    pub log_ratios: Vec<Option<f64>>,
    /// Parameters the set does not determine, with why.
    pub undetermined: Vec<(usize, String)>,
    /// Leave-one-out, one per slide (empty when not asked), and each
    /// figure's log-ratio predicted by the fit without its slide.
    pub left_out: Vec<LeftOut>,
    pub loo_log_ratios: Vec<Option<f64>>,
    /// Rides ridden, and the wall time of the fit and of leave-one-out (s).
    pub rides: usize,
    pub fit_wall_s: f64,
    pub loo_wall_s: f64,
}

impl Study {
    /// Each parameter's relative σ (the σ of its logarithm); `None` for
    /// one held.
    pub fn relative_sigma(&self) -> [Option<f64>; Params::N] {
        let sigma = self.solution.sigma();
        std::array::from_fn(|k| self.free.iter().position(|&f| f == k).map(|i| sigma[i]))
    }

    pub fn correlation(&self) -> Option<DMatrix<f64>> {
        self.solution.correlation()
    }
}

/// Fits the `free` parameters to every figure of `set` from `start` (the
/// others held there), then, if `loo`, each slide left out in turn
/// ([`leave_one_out`]).
pub fn study(set: &Set, start: &Params, free: &[usize], loo: bool) -> Study {
    let t0 = std::time::Instant::now();
    let ev = Evaluator::new(set);
    let all: Vec<usize> = (0..set.figures.len()).collect();
    let start_log_ratios = ev.log_ratios(start, &all);
    let start_cost = ev.residuals(std::slice::from_ref(start), &all)[0]
        .iter()
        .map(|r| r * r)
        .sum();
    let solution = fit_figures(&ev, &all, start, free);
    let params = params_at(start, free, &solution.x);
    let log_ratios = ev.log_ratios(&params, &all);
    let undetermined = undetermined(&solution, free);
    let mut st = Study {
        free: free.to_vec(),
        start: *start,
        start_log_ratios,
        start_cost,
        params,
        solution,
        log_ratios,
        undetermined,
        left_out: Vec::new(),
        loo_log_ratios: vec![None; set.figures.len()],
        rides: ev.rides(),
        fit_wall_s: t0.elapsed().as_secs_f64(),
        loo_wall_s: 0.0,
    };
    if loo {
        leave_one_out(&ev, &mut st);
    }
    st
}

/// Leave-one-slide-out for the fit `st`: each slide's figures predicted by
/// the fit to the others, started from `st`'s (the refits in parallel).
pub fn leave_one_out(ev: &Evaluator<'_>, st: &mut Study) {
    let t0 = std::time::Instant::now();
    let set = ev.set;
    let rides0 = ev.rides();
    st.left_out = (0..set.slides.len())
        .into_par_iter()
        .map(|s| {
            let rest: Vec<usize> = (0..set.figures.len())
                .filter(|&i| set.figures[i].slide != s)
                .collect();
            let sol = fit_figures(ev, &rest, &st.params, &st.free);
            LeftOut {
                slide: s,
                params: params_at(&st.params, &st.free, &sol.x),
                iterations: sol.iterations,
                converged: sol.converged,
            }
        })
        .collect();
    for l in &st.left_out {
        let mine = set.figures_of(l.slide);
        for (i, r) in mine.iter().zip(ev.log_ratios(&l.params, &mine)) {
            st.loo_log_ratios[*i] = r;
        }
    }
    st.rides += ev.rides() - rides0;
    st.loo_wall_s = t0.elapsed().as_secs_f64();
}

/// The parameters the set determines: from the fit `first`, the worst
/// undetermined parameter (the largest relative σ, or the one that moves
/// the figures least when `JᵀJ` is singular) is held at its value in
/// `start` and the rest refitted, until every one left is determined (as
/// a calibration drops the parameters its runs cannot tell apart). Returns
/// the parameters held, each with why, and the last fit, with
/// leave-one-out if `loo` (`None` when `first` holds nothing back).
pub fn prune(
    set: &Set,
    start: &Params,
    first: &Study,
    loo: bool,
) -> Option<(Vec<(usize, String)>, Study)> {
    let mut held: Vec<(usize, String)> = Vec::new();
    let mut last = first.clone();
    while !last.undetermined.is_empty() && last.free.len() > 1 {
        let worst = match last.solution.covariance {
            Some(_) => {
                let rel = last.relative_sigma();
                last.undetermined
                    .iter()
                    .max_by(|a, b| {
                        rel[a.0]
                            .unwrap_or(f64::INFINITY)
                            .total_cmp(&rel[b.0].unwrap_or(f64::INFINITY))
                    })
                    .cloned()
            }
            None => {
                let j = &last.solution.j;
                (0..last.free.len())
                    .min_by(|&a, &b| j.column(a).norm().total_cmp(&j.column(b).norm()))
                    .map(|i| {
                        (
                            last.free[i],
                            "it moves the figures least, and JᵀJ is singular".to_string(),
                        )
                    })
            }
        }?;
        let free: Vec<usize> = last
            .free
            .iter()
            .copied()
            .filter(|&k| k != worst.0)
            .collect();
        let others: Vec<&str> = free.iter().map(|&k| Params::NAMES[k]).collect();
        let why = format!(
            "{}; fitted {:.4} beside {}",
            worst.1,
            last.params.to_array()[worst.0],
            others.join(", ")
        );
        held.push((worst.0, why));
        last = study(set, start, &free, false);
    }
    if held.is_empty() {
        return None;
    }
    if loo {
        leave_one_out(&Evaluator::new(set), &mut last);
    }
    Some((held, last))
}

/// The parameters the fit does not determine (indices into
/// [`Params::NAMES`]; `sol` is over the `free` ones): all of them without
/// a covariance (`JᵀJ` singular) or the ones whose relative σ is too
/// large, or that are too correlated with a better-known one.
pub fn undetermined(sol: &Solution, free: &[usize]) -> Vec<(usize, String)> {
    let n = sol.x.len();
    let Some(cov) = &sol.covariance else {
        return free
            .iter()
            .map(|&k| {
                (
                    k,
                    "JᵀJ is singular: some parameter moves no figure, or two move them alike"
                        .to_string(),
                )
            })
            .collect();
    };
    let rel = sol.sigma();
    let mut out = Vec::new();
    for a in 0..n {
        if rel[a] > MAX_RELATIVE_SIGMA {
            out.push((
                free[a],
                format!(
                    "its uncertainty is {:.0} % of its value (more than {:.0} %)",
                    rel[a] * 100.0,
                    MAX_RELATIVE_SIGMA * 100.0
                ),
            ));
            continue;
        }
        for b in 0..n {
            let c = cov[(a, b)] / (cov[(a, a)] * cov[(b, b)]).sqrt();
            if a != b && c.abs() > MAX_CORRELATION && rel[a] >= rel[b] {
                out.push((
                    free[a],
                    format!(
                        "it moves with {} (correlation {c:.3}): the set cannot tell them apart",
                        Params::NAMES[free[b]]
                    ),
                ));
                break;
            }
        }
    }
    out
}

fn ratio(l: Option<f64>) -> String {
    l.map_or("failed".to_string(), |l| format!("{:.2}", l.exp()))
}

fn stats_row(name: &str, s: &Stats) -> String {
    format!(
        "| {name} | {:.3} | ±{:.1} % | {} | {} | {} |\n",
        s.rms,
        s.percent(),
        s.within[0],
        s.within[1],
        s.failed
    )
}

/// The method, once for a report: what is fitted to what, and how.
pub fn method(set: &Set) -> String {
    format!(
        "The full model's free parameters fitted by least squares to all {} published figures of the {} slides of `examples/real/` (`src/validation/`): residuals `ln(simulated / published) / σ`, Levenberg-Marquardt in the parameters' logarithms, central differences of ±{:.0} %, bounds {}. Each figure's σ is in the tables below and explained in `src/validation/mod.rs` (a `sigma` given in the figure's JSON with its reason, else 0.5 for a loop's G-load, 0.2 for a figure flagged as a miss, 0.1 for a rounded figure). The parameters' σ are `s² (JᵀJ)⁻¹` (relative: the σ of their logarithms); a parameter is not determined by the set when its relative σ is above {:.0} % or its correlation with a better-known one above {} (as `src/measured/calibrate.rs` judges a calibration). Leave-one-slide-out (LOO) refits without all of a slide's figures, from the full fit, and predicts them.\n",
        set.figures.len(),
        set.slides.len(),
        STEP * 100.0,
        Params::NAMES
            .iter()
            .zip(Params::BOUNDS)
            .map(|(n, (lo, hi))| format!("{n} {lo}-{hi}"))
            .collect::<Vec<_>>()
            .join(", "),
        MAX_RELATIVE_SIGMA * 100.0,
        MAX_CORRELATION
    )
}

/// One study as a section of a markdown report, titled `title`.
pub fn markdown(set: &Set, st: &Study, title: &str) -> String {
    let mut o = String::new();
    let sol = &st.solution;
    let rel = st.relative_sigma();
    let fitted = st.params.to_array();
    let start = st.start.to_array();
    let names: Vec<&str> = st.free.iter().map(|&k| Params::NAMES[k]).collect();
    let _ = writeln!(o, "## {title}\n");
    let _ = writeln!(o, "### Parameters\n");
    let _ = writeln!(o, "| parameter | now | fitted | σ | σ (relative) | note |");
    let _ = writeln!(o, "|---|---|---|---|---|---|");
    for k in 0..Params::N {
        let mut note = Vec::new();
        let (sigma, relative) = match rel[k] {
            Some(r) => (
                format!("{:.4}", fitted[k] * r),
                format!("{:.1} %", r * 100.0),
            ),
            None => {
                note.push("held (not fitted)".to_string());
                ("-".into(), "-".into())
            }
        };
        if let Some(i) = st.free.iter().position(|&f| f == k)
            && sol.at_bound[i]
        {
            note.push("at its bound".to_string());
        }
        for (i, why) in &st.undetermined {
            if *i == k {
                note.push(format!("not determined: {why}"));
            }
        }
        let _ = writeln!(
            o,
            "| {} | {} | {:.4} | {sigma} | {relative} | {} |",
            Params::NAMES[k],
            start[k],
            fitted[k],
            note.join("; ")
        );
    }
    let m = sol.r.len();
    let _ = writeln!(
        o,
        "\nχ² = {:.2} (at the model's parameters now {:.2}) over {m} figures, {} degrees of freedom: s² = {:.2} (the σ above are scaled by it). {} iterations, {}; {} rides in all; {:.1} s for the fit, {:.1} s for leave-one-out.\n",
        sol.cost,
        st.start_cost,
        m.saturating_sub(st.free.len()),
        sol.s2,
        sol.iterations,
        if sol.converged {
            "converged"
        } else {
            "stopped at the iteration limit"
        },
        st.rides,
        st.fit_wall_s,
        st.loo_wall_s
    );
    let _ = writeln!(o, "### Correlations\n");
    match st.correlation() {
        Some(c) => {
            let _ = writeln!(o, "| | {} |", names.join(" | "));
            let _ = writeln!(o, "|---{}|", "|---".repeat(names.len()));
            for (a, name) in names.iter().enumerate() {
                let row: Vec<String> = (0..names.len())
                    .map(|b| format!("{:.2}", c[(a, b)]))
                    .collect();
                let _ = writeln!(o, "| {name} | {} |", row.join(" | "));
            }
        }
        None => {
            let _ = writeln!(o, "None: JᵀJ is singular.");
        }
    }
    let _ = writeln!(o, "\n### How well the figures are met\n");
    let _ = writeln!(
        o,
        "RMS of `ln(simulated / published)` over the figures (unweighted), as a ±% 1σ (`exp(rms) − 1`), and how many of the {} lie within 0.85-1.15 and 0.75-1.33:\n",
        set.figures.len()
    );
    let _ = writeln!(o, "| | RMS ln | ±% | 0.85-1.15 | 0.75-1.33 | failed |");
    let _ = writeln!(o, "|---|---|---|---|---|---|");
    o += &stats_row("the model now", &Stats::of(&st.start_log_ratios));
    o += &stats_row("fitted (in-sample)", &Stats::of(&st.log_ratios));
    if !st.left_out.is_empty() {
        o += &stats_row("leave-one-slide-out", &Stats::of(&st.loo_log_ratios));
    }
    let _ = writeln!(o, "\n### Per figure\n");
    let _ = writeln!(
        o,
        "Ratios simulated / published: with the model's parameters now, at the fit, and predicted by the fit without the figure's slide (LOO).\n"
    );
    let _ = writeln!(
        o,
        "| slide | rider | figure | published | σ | now | fitted | LOO | miss | σ because |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|---|---|---|---|");
    for (i, f) in set.figures.iter().enumerate() {
        let s = &set.slides[f.slide];
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} ({}) | {} | {} | {} | {} | {} | {} |",
            s.slug,
            f.rider,
            f.kind.as_str(),
            f.published,
            f.as_published,
            f.sigma,
            ratio(st.start_log_ratios[i]),
            ratio(st.log_ratios[i]),
            if st.left_out.is_empty() {
                "-".to_string()
            } else {
                ratio(st.loo_log_ratios[i])
            },
            if f.miss { "miss" } else { "" },
            f.sigma_reason
        );
    }
    let _ = writeln!(o, "\n### Sensitivities\n");
    let _ = writeln!(
        o,
        "`d ln(simulated) / d ln(parameter)` of each figure at the fit (the Jacobian's row times the figure's σ): which figures can tell the parameters apart.\n"
    );
    let _ = writeln!(o, "| slide | figure | {} |", names.join(" | "));
    let _ = writeln!(o, "|---|---{}|", "|---".repeat(names.len()));
    for (i, f) in set.figures.iter().enumerate() {
        let v: Vec<String> = (0..names.len())
            .map(|k| format!("{:+.3}", sol.j[(i, k)] * f.sigma))
            .collect();
        let _ = writeln!(
            o,
            "| {} | {} | {} |",
            set.slides[f.slide].slug,
            f.kind.as_str(),
            v.join(" | ")
        );
    }
    if !st.left_out.is_empty() {
        let _ = writeln!(o, "\n### Leave-one-slide-out fits\n");
        let _ = writeln!(o, "| left out | {} | iterations |", names.join(" | "));
        let _ = writeln!(o, "|---{}|---|", "|---".repeat(names.len()));
        for l in &st.left_out {
            let a = l.params.to_array();
            let v: Vec<String> = st.free.iter().map(|&k| format!("{:.4}", a[k])).collect();
            let _ = writeln!(
                o,
                "| {} | {} | {}{} |",
                set.slides[l.slide].slug,
                v.join(" | "),
                l.iterations,
                if l.converged { "" } else { " (limit)" }
            );
        }
        let mut flags = Vec::new();
        for l in &st.left_out {
            let a = l.params.to_array();
            for &k in &st.free {
                let (lo, hi) = Params::BOUNDS[k];
                if a[k] <= lo || a[k] >= hi {
                    flags.push(format!(
                        "without {}, {} goes to its bound {}",
                        set.slides[l.slide].slug,
                        Params::NAMES[k],
                        a[k]
                    ));
                }
            }
        }
        let (lo, hi) = BANDS[1];
        for (i, f) in set.figures.iter().enumerate() {
            if let Some(r) = st.loo_log_ratios[i].map(f64::exp)
                && !(lo..=hi).contains(&r)
            {
                flags.push(format!(
                    "{} {}: predicted {r:.2} of the published figure without its slide (in-sample {})",
                    set.slides[f.slide].slug,
                    f.kind.as_str(),
                    ratio(st.log_ratios[i])
                ));
            }
        }
        if !flags.is_empty() {
            let _ = writeln!(o, "\nTo look at:\n");
            for f in flags {
                let _ = writeln!(o, "- {f}");
            }
        }
    }
    o
}
