//! The population check rerun with the calibrated parameters (docs/measured.md,
//! "The calibrated check"): the check's own population with its friction
//! values scaled by the fitted friction over the design's, and its riders'
//! drag area, wetted width and contact damping by the fitted factors; the
//! verdict and every rule's margin before and after.

use super::calibrate::{Calibration, Param};
use super::rnd;
use crate::check::{self, CheckRequest, CheckResult, Population};
use crate::rides::Rides;
use crate::sim::Observer;
use crate::sim::RunError;
use serde::Serialize;

/// A check's verdict in brief.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Brief {
    pub pass: bool,
    pub cases_run: usize,
    pub cases_failed: usize,
    pub reasons: Vec<String>,
}

impl Brief {
    fn of(r: &CheckResult) -> Brief {
        Brief {
            pass: r.verdict.pass,
            cases_run: r.verdict.cases_run,
            cases_failed: r.verdict.cases_failed,
            reasons: r.verdict.reasons.clone(),
        }
    }
}

/// One rule's worst value and margin before and after.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RuleChange {
    pub rule: String,
    pub unit: &'static str,
    pub limit: Option<f64>,
    pub worst_before: Option<f64>,
    pub worst_after: Option<f64>,
    pub margin_before: Option<f64>,
    pub margin_after: Option<f64>,
    pub status_before: &'static str,
    pub status_after: &'static str,
}

/// The check before and after calibration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Recheck {
    /// What was changed in the population, in words.
    pub applied: Vec<String>,
    pub before: Brief,
    pub after: Brief,
    pub rules: Vec<RuleChange>,
}

/// `req` with the calibration applied to its population, and what was done.
pub fn calibrated_request(req: &CheckRequest, cal: &Calibration) -> (CheckRequest, Vec<String>) {
    let mut out = req.clone();
    let mut applied = Vec::new();
    let prior = cal
        .parameters
        .iter()
        .find(|p| p.name == "friction")
        .map(|p| p.prior);
    let scale = match (cal.value(Param::Friction), prior) {
        (Some(v), Some(p)) if p > 0.0 && (v - p).abs() > 0.0 => Some(v / p),
        _ => None,
    };
    let factor = |p: Param| cal.value(p).filter(|v| (v - 1.0).abs() > 0.0);
    let (air, water, damping) = (
        factor(Param::Air),
        factor(Param::Water),
        factor(Param::Damping),
    );
    match &mut out.options.population {
        Population::Grid {
            riders, friction, ..
        } => {
            if let Some(k) = scale {
                for f in friction.iter_mut() {
                    *f = rnd(*f * k);
                }
                applied.push(format!(
                    "friction values × {:.4} (fitted {:.4} over the design's {:.4}): {:?}",
                    k,
                    prior.unwrap_or(0.0) * k,
                    prior.unwrap_or(0.0),
                    friction
                ));
            }
            for r in riders.iter_mut() {
                if let Some(a) = air {
                    r.drag_area_m2 *= a;
                }
                if let Some(w) = water {
                    r.wetted_width_m *= w;
                }
                if let Some(d) = damping {
                    r.damping_ns_per_m2 *= d;
                    if let Some(fc) = &mut r.full_contact {
                        fc.damping_ns_per_m2 *= d;
                    }
                }
            }
            for (name, v) in [
                ("air drag area", air),
                ("wetted width", water),
                ("contact damping", damping),
            ] {
                if let Some(v) = v {
                    applied.push(format!("every rider's {name} × {v:.4}"));
                }
            }
        }
        Population::Sample { friction, .. } => {
            if let Some(k) = scale {
                friction.from *= k;
                friction.to *= k;
                applied.push(format!(
                    "sampled friction range × {k:.4}: {:.4}-{:.4}",
                    friction.from, friction.to
                ));
            }
            if air.is_some() || water.is_some() || damping.is_some() {
                applied.push(
                    "the fitted air, water and damping factors are not applied to a sampled population (its riders are made from their mass); use a grid"
                        .into(),
                );
            }
        }
    }
    if applied.is_empty() {
        applied.push("nothing: the calibration left every parameter at its prior".into());
    }
    (out, applied)
}

/// Runs the check as asked and with the calibration applied, its rides
/// where `rides` says.
pub fn recheck(
    req: &CheckRequest,
    cal: &Calibration,
    rides: Rides<'_>,
    obs: &mut dyn Observer,
) -> Result<(Recheck, CheckResult, CheckResult), RunError> {
    let before = check::run_on(rides, req, obs)?;
    let (calibrated, applied) = calibrated_request(req, cal);
    let after = check::run_on(rides, &calibrated, obs)?;
    let rules = before
        .rule_table
        .iter()
        .map(|b| {
            let a = after.rule_table.iter().find(|a| a.rule == b.rule);
            RuleChange {
                rule: b.rule.clone(),
                unit: b.unit,
                limit: b.limit,
                worst_before: b.worst,
                worst_after: a.and_then(|a| a.worst),
                margin_before: b.margin,
                margin_after: a.and_then(|a| a.margin),
                status_before: b.status,
                status_after: a.map_or("", |a| a.status),
            }
        })
        .collect();
    Ok((
        Recheck {
            applied,
            before: Brief::of(&before),
            after: Brief::of(&after),
            rules,
        },
        before,
        after,
    ))
}
