//! The population check rerun with the calibrated parameters (docs/measured.md,
//! "The calibrated check"): the check's own population with its friction
//! moved so that its nominal (the model's default friction for the default
//! grid, the geometric middle of the options' own) becomes the fitted one,
//! and its riders' drag area, wetted width and contact damping scaled by the
//! fitted factors; the verdict and every rule's margin before and after.

use super::calibrate::{Calibration, Param};
use crate::check::population::FrictionFrom;
use crate::check::{self, CheckRequest, CheckResult, Population};
use crate::geometry::MeasuredFriction;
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
    if let Some(line) = spread_fitted_friction(&mut out, cal) {
        applied.push(line);
    }
    let factor = |p: Param| cal.value(p).filter(|v| (v - 1.0).abs() > 0.0);
    let (air, water, damping) = (
        factor(Param::Air),
        factor(Param::Water),
        factor(Param::Damping),
    );
    match &mut out.options.population {
        Population::Grid { riders, .. } => {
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
                    if let Some(i) = &mut r.inflated {
                        i.damping_s_per_m *= d;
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
        Population::Sample { .. } => {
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

/// Moves `req`'s population friction so that its nominal becomes the
/// fitted friction, as a check of the design as measured spreads it
/// ([`crate::check::Population::spread_friction`]); what was done, in
/// words, or `None` where the friction was not fitted, not identifiable,
/// or is the nominal already.
fn spread_fitted_friction(req: &mut CheckRequest, cal: &Calibration) -> Option<String> {
    let fitted = cal
        .parameters
        .iter()
        .find(|p| p.name == Param::Friction.as_str() && p.identifiable)?;
    let o = &mut req.options;
    let from = o.friction_from.clone();
    let spread = o
        .population
        .spread_friction(&from, o.sim.model, fitted.value)?;
    let nominal = match &from {
        FrictionFrom::ModelDefault => "the model's default friction, its grid's middle",
        FrictionFrom::Options => "the geometric middle of the options' friction",
        FrictionFrom::Calibration(_) => "the design's measured friction (metadata.calibration)",
        FrictionFrom::Fitted(_) => "the friction fitted before",
    };
    let why = format!(
        "the fitted {:.4} over the population's nominal {:.4}, {nominal}",
        spread.to, spread.nominal
    );
    if from != FrictionFrom::Options {
        o.friction_from = FrictionFrom::Fitted(MeasuredFriction {
            value: fitted.value,
            sigma: fitted.sigma,
            date: None,
            recordings: cal.offsets.len(),
        });
    }
    Some(match &o.population {
        Population::Grid { friction, .. } => format!(
            "friction values × {:.4} ({why}): {friction:?}",
            spread.factor
        ),
        Population::Sample { friction, .. } => format!(
            "sampled friction range × {:.4} ({why}): {:.4}-{:.4}",
            spread.factor, friction.from, friction.to
        ),
    })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measured::calibrate::Fitted;
    use serde_json::{Value, json};

    /// A straight chute stated at friction 0.10, checked with `options`.
    fn request(options: Value) -> CheckRequest {
        let design = json!({"friction": 0.1, "start": {"slope_deg": -20},
            "elements": [{"type": "straight", "length_m": 10}]});
        CheckRequest::from_json(&json!({"design": design, "options": options})).unwrap()
    }

    /// A calibration that fitted `friction` (prior the design's 0.10).
    fn fitted(friction: f64) -> Calibration {
        Calibration {
            solver: "test",
            scan: None,
            parameters: vec![Fitted {
                name: "friction",
                unit: "",
                prior: 0.1,
                value: friction,
                sigma: Some(0.0001),
                identifiable: true,
                note: None,
            }],
            offsets: Vec::new(),
            rms_before_g: 0.2,
            rms_after_g: 0.05,
            residuals: 100,
            evaluations: 10,
            rides: 10,
            correlation: Vec::new(),
        }
    }

    fn grid(req: &CheckRequest) -> Vec<f64> {
        match &req.options.population {
            Population::Grid { friction, .. } => friction.clone(),
            Population::Sample { .. } => panic!("a sample"),
        }
    }

    #[test]
    fn the_default_grid_moves_to_the_fitted_friction_whatever_the_design_states() {
        // The full model's grid is 0.04, 0.06, 0.09 about its 0.06 whatever
        // the design's 0.10: fitted 0.06, it stays where it is (the ratio
        // fitted over stated would have put it at 0.024-0.054).
        let (after, applied) = calibrated_request(&request(json!({})), &fitted(0.06));
        assert_eq!(grid(&after), vec![0.04, 0.06, 0.09]);
        assert_eq!(
            applied,
            vec!["nothing: the calibration left every parameter at its prior"]
        );
        // Fitted 0.072: × 1.2 from the model's 0.06.
        let (after, applied) = calibrated_request(&request(json!({})), &fitted(0.072));
        assert_eq!(grid(&after), vec![0.048, 0.072, 0.108]);
        assert!(
            applied[0].starts_with(
                "friction values × 1.2000 (the fitted 0.0720 over the population's nominal 0.0600, the model's default friction"
            ),
            "{applied:?}"
        );
        assert_eq!(
            after.options.friction_from.measured().map(|m| m.value),
            Some(0.072)
        );
        // The seed model's grid is about its 0.08.
        let (after, _) = calibrated_request(&request(json!({"model": "seed"})), &fitted(0.06));
        assert_eq!(grid(&after), vec![0.0375, 0.06, 0.09]);
    }

    #[test]
    fn the_options_own_grid_moves_by_its_geometric_middle() {
        // 0.05 and 0.2: nominal √(0.05 · 0.2) = 0.1, so × 0.06 / 0.1.
        let req = request(json!({"friction": [0.05, 0.2]}));
        let (after, applied) = calibrated_request(&req, &fitted(0.06));
        assert_eq!(grid(&after), vec![0.03, 0.12]);
        assert!(
            applied[0].contains("over the population's nominal 0.1000, the geometric middle"),
            "{applied:?}"
        );
        assert_eq!(after.options.friction_from, FrictionFrom::Options);
    }

    #[test]
    fn a_sample_s_default_range_moves_about_the_model_s_friction() {
        let req = request(json!({"sample": {"count": 5}}));
        let (after, applied) = calibrated_request(&req, &fitted(0.072));
        let Population::Sample { friction, .. } = after.options.population else {
            panic!("not a sample");
        };
        assert!((friction.from - 0.048).abs() < 1e-12 && (friction.to - 0.108).abs() < 1e-12);
        assert!(applied[0].starts_with("sampled friction range × 1.2000"));
    }

    #[test]
    fn a_friction_not_identified_moves_nothing() {
        let mut cal = fitted(0.06);
        cal.parameters[0].identifiable = false;
        cal.parameters[0].value = 0.1;
        let (after, _) = calibrated_request(&request(json!({})), &cal);
        assert_eq!(grid(&after), vec![0.04, 0.06, 0.09]);
        assert_eq!(after.options.friction_from, FrictionFrom::ModelDefault);
    }
}
