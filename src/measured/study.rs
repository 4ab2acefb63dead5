//! The comparison use case (`slidecheck compare`, `POST /api/v1/comparisons`):
//! every measured run compared with the design; with `calibrate`, the
//! parameters fitted to all runs together, each run compared again with the
//! calibrated model, and (with `recheck`) the population check rerun.

use super::Part;
use super::calibrate::{self, CalibrateError, Calibration};
use super::compare::{CompareError, Comparison, Overlay, SignalMisfit, compare_observed};
use super::judge::MeasuredVerdict;
use super::recheck::{self, Recheck};
use super::request::ComparisonRequest;
use crate::check::CheckRequest;
use crate::input::InputError;
use crate::ride::RideOptions;
use crate::rides::Rides;
use crate::safety::rulebook::RuleSetInfo;
use crate::sim::{Observer, RunError};
use serde::Serialize;

/// One run compared again with the calibrated model.
#[derive(Debug, Clone, Serialize)]
pub struct Recompared {
    pub offset_s: f64,
    pub correlation: f64,
    pub misfit: Vec<SignalMisfit>,
    pub measured: MeasuredVerdict,
    /// Both sides along the chute, against the calibrated model.
    pub overlay: Overlay,
    /// The mount's tilt found again (a fitted tilt depends on the model).
    pub tilt: super::Tilt,
}

/// One run's part of the result.
#[derive(Debug, Clone, Serialize)]
pub struct RunResult {
    pub name: String,
    #[serde(flatten)]
    pub comparison: Comparison,
    /// With calibration: the run against the calibrated model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calibrated: Option<Recompared>,
}

/// Pass when every measured run passes the rule set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyVerdict {
    pub pass: bool,
    pub runs: usize,
    pub runs_failed: usize,
    pub reasons: Vec<String>,
}

/// The design compared, as named in the result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignRef {
    pub name: String,
    pub sha256: String,
    pub slide_length_m: f64,
}

/// The comparison result document (docs/contract.md, "Comparisons").
#[derive(Debug, Clone, Serialize)]
pub struct ComparisonResult {
    /// The verdict on the measurements.
    pub verdict: StudyVerdict,
    pub design: DesignRef,
    pub rule_set: RuleSetInfo,
    /// The model revision that computed it ([`crate::revision`]).
    pub model_revision: u32,
    pub runs: Vec<RunResult>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calibration: Option<Calibration>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recheck: Option<Recheck>,
    /// The rerun check's whole result, for the printable report.
    #[serde(skip)]
    pub calibrated_check: Option<crate::check::CheckResult>,
}

fn compare_error(e: CompareError, run: usize) -> RunError {
    match e {
        CompareError::Run(RunError::Input(e)) => RunError::Input(e.prefixed("options")),
        CompareError::Run(RunError::Interrupted) | CompareError::Interrupted => {
            RunError::Interrupted
        }
        CompareError::Align(a) => RunError::Input(InputError::one(format!("measured[{run}]"), a.0)),
    }
}

/// Runs the comparison on rayon's global pool; `obs` hears the fraction
/// done and may stop it.
pub fn run(req: &ComparisonRequest, obs: &mut dyn Observer) -> Result<ComparisonResult, RunError> {
    run_on(Rides::Pool(None), req, obs)
}

/// [`run`] with its rides where `rides` says: each comparison and
/// calibration ride under a turn of the service's gate, the recheck's rides
/// as a check's.
pub fn run_on(
    rides: Rides<'_>,
    req: &ComparisonRequest,
    obs: &mut dyn Observer,
) -> Result<ComparisonResult, RunError> {
    let mut compared = Vec::new();
    let share = 0.05 / req.runs.len() as f64;
    for (i, r) in req.runs.iter().enumerate() {
        // The comparison's ride, alignment and misfit under one turn, each
        // asking the observer as it goes.
        let mut part = Part {
            obs: &mut *obs,
            from: share * i as f64,
            span: share,
        };
        let c = rides
            .one(|| {
                compare_observed(
                    &req.design,
                    &req.options,
                    &r.run,
                    &req.compare_options(r),
                    &mut part,
                )
            })
            .map_err(|e| compare_error(e, i))?;
        compared.push(c);
        if !obs.progress(share * (i + 1) as f64) {
            return Err(RunError::Interrupted);
        }
    }
    let (calibration, recompared) = if req.calibrate.is_empty() {
        (None, vec![None; req.runs.len()])
    } else {
        let runs: Vec<calibrate::Run> = compared
            .iter()
            .map(|c| calibrate::Run {
                meas: &c.prepared,
                offset_s: c.comparison.alignment.offset_s,
            })
            .collect();
        let axis = req
            .design
            .axis_for(req.options.sim.model == crate::sim::options::Model::Full);
        let end = compared[0].reference.end_t_s;
        let mut part = Part {
            obs: &mut *obs,
            from: 0.05,
            span: 0.6,
        };
        let cal = calibrate::calibrate(
            &axis,
            &req.options.sim,
            &req.filter,
            &runs,
            &req.calibrate,
            end,
            rides,
            &mut part,
        )
        .map_err(|e| match e {
            CalibrateError::Interrupted => RunError::Interrupted,
            CalibrateError::Run(RunError::Interrupted) => RunError::Interrupted,
            CalibrateError::Run(RunError::Input(e)) => RunError::Input(e.prefixed("options")),
            CalibrateError::Solver(m) => {
                RunError::Input(InputError::one("comparison.calibrate", m))
            }
        })?;
        let options = RideOptions {
            sim: cal.apply(&req.options.sim),
            rules: req.options.rules.clone(),
        };
        let mut again = Vec::new();
        let share = 0.05 / req.runs.len() as f64;
        for (i, r) in req.runs.iter().enumerate() {
            let mut part = Part {
                obs: &mut *obs,
                from: 0.65 + share * i as f64,
                span: share,
            };
            let c = rides
                .one(|| {
                    compare_observed(
                        &req.design,
                        &options,
                        &r.run,
                        &req.compare_options(r),
                        &mut part,
                    )
                })
                .map_err(|e| compare_error(e, i))?
                .comparison;
            again.push(Some(Recompared {
                offset_s: c.alignment.offset_s,
                correlation: c.alignment.correlation,
                misfit: c.misfit,
                measured: c.measured,
                overlay: c.overlay,
                tilt: c.tilt,
            }));
        }
        (Some(cal), again)
    };
    let (recheck, calibrated_check) = match (&calibration, req.recheck) {
        (Some(cal), true) => {
            let body = req.check_body();
            let creq = CheckRequest::from_json(&body).map_err(|e| {
                RunError::Input(InputError {
                    errors: e
                        .errors
                        .into_iter()
                        .map(|mut fe| {
                            fe.field = fe.field.replacen("options", "comparison.check", 1);
                            fe
                        })
                        .collect(),
                })
            })?;
            let mut part = Part {
                obs: &mut *obs,
                from: 0.7,
                span: 0.3,
            };
            let (r, _, after) =
                recheck::recheck(&creq, cal, rides, &mut part).map_err(|e| match e {
                    RunError::Input(e) => RunError::Input(e.prefixed("comparison.check")),
                    RunError::Interrupted => RunError::Interrupted,
                })?;
            (Some(r), Some(after))
        }
        _ => (None, None),
    };
    let runs: Vec<RunResult> = req
        .runs
        .iter()
        .zip(compared)
        .zip(recompared)
        .map(|((r, c), again)| RunResult {
            name: r.name.clone(),
            comparison: c.comparison,
            calibrated: again,
        })
        .collect();
    let failed: Vec<&RunResult> = runs
        .iter()
        .filter(|r| !r.comparison.measured.verdict.pass)
        .collect();
    let verdict = StudyVerdict {
        pass: failed.is_empty(),
        runs: runs.len(),
        runs_failed: failed.len(),
        reasons: failed
            .iter()
            .flat_map(|r| {
                r.comparison
                    .measured
                    .verdict
                    .reasons
                    .iter()
                    .map(move |x| format!("{}: {x}", r.name))
            })
            .collect(),
    };
    obs.progress(1.0);
    Ok(ComparisonResult {
        model_revision: crate::revision::MODEL_REVISION,
        verdict,
        design: DesignRef {
            name: req.design.name.clone(),
            sha256: req.design_sha256.clone(),
            slide_length_m: req.design.axis.length_m(),
        },
        rule_set: req
            .options
            .rules
            .book
            .info(req.options.rules.overrides.clone()),
        runs,
        calibration,
        recheck,
        calibrated_check,
    })
}
