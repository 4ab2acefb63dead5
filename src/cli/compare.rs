//! `slidecheck compare`: measured runs against the design (docs/measured.md).
//! The flags build the same `{"design", "options", "measured", "comparison"}`
//! request that `POST /api/v1/comparisons` takes; the result JSON on
//! standard output; the exit code is the verdict on the measurements (0
//! pass, 1 a measured run fails the rule set, 2 invalid input, 4
//! inconclusive: a recording cannot be of the design).

use super::flags::{OptionFlags, SIMULATE};
use super::{Common, Invalid, print_json, read_text};
use clap::Args;
use serde_json::{Map, Value, json};
use slidecheck::input::InputError;
use slidecheck::measured::judge::Status;
use slidecheck::measured::provenance::{self, Recording};
use slidecheck::measured::{ComparisonRequest, study};
use slidecheck::sim::NoObserver;
use slidecheck::sim::RunError;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args)]
pub struct CompareArgs {
    #[command(flatten)]
    common: Common,
    #[command(flatten)]
    flags: OptionFlags<SIMULATE>,
    /// A measured run: a logger CSV, the generic layout or phyphox's export
    /// (docs/measured.md). Repeat for several runs, calibrated together.
    #[arg(long, value_name = "RUN.csv", required = true)]
    measured: Vec<PathBuf>,
    /// Timing gates (`gate_s_m,t_s`), one file per --measured, in order.
    #[arg(long, value_name = "FILE")]
    gates: Vec<PathBuf>,
    /// Fit the model's parameters to the runs and rerun the population
    /// check with them.
    #[arg(long)]
    calibrate: bool,
    /// With --calibrate: the parameters to fit, of friction, air, water,
    /// damping [default: friction].
    #[arg(long, value_name = "LIST")]
    fit: Option<String>,
    /// With --calibrate: write the design as calibrated to FILE (pretty
    /// JSON): the design as given with the fitted friction as its friction
    /// and the calibration's provenance in metadata.calibration. Never the
    /// design's own file.
    #[arg(long, value_name = "FILE")]
    write_design: Option<PathBuf>,
    /// With --calibrate: leave the population check out.
    #[arg(long)]
    no_recheck: bool,
    /// The check's options for the rerun, a JSON file (as `check --options`).
    #[arg(long, value_name = "FILE")]
    check_options: Option<PathBuf>,
    /// The filter G is compared and judged after: `zero-phase` (the
    /// design's) or `butterworth4` (single pass) [default: zero-phase].
    #[arg(long, value_name = "KIND")]
    filter: Option<String>,
    /// The filter's cut-off (Hz) [default: 5].
    #[arg(long, value_name = "HZ")]
    cutoff: Option<f64>,
    /// How each run is placed on the chute: auto, trigger, gates or xcorr
    /// [default: auto: gates if given, else the trigger if given, else xcorr].
    #[arg(long, value_name = "METHOD")]
    align: Option<String>,
    /// The start trigger on the logger's clock (s), one per --measured.
    #[arg(long, value_name = "S")]
    start_t: Vec<f64>,
    /// The end of the ride on the logger's clock (s), one per --measured.
    #[arg(long, value_name = "S")]
    end_t: Vec<f64>,
    /// How the mount's tilt is found: auto, rest, fit or none [default: auto].
    #[arg(long, value_name = "METHOD")]
    tilt: Option<String>,
    /// The acceleration's unit, g or mps2 [default: from the header, else detected].
    #[arg(long, value_name = "UNIT")]
    accel_units: Option<String>,
    /// Which sensor axis is each body axis, `x=-y,y=x,z=z` [default: the
    /// generic layout's are the body's; phyphox's and an X16's are detected].
    #[arg(long, value_name = "MAP")]
    axes: Option<String>,
    /// An X16 logger file's counts per g, for a model or gain whose scale
    /// is not known [default: 2048 for the X16-1D and X16-5 at low gain].
    /// A recording the logger split over several files is one --measured
    /// file of their texts one after the other (`cat DATA-*.CSV`).
    #[arg(long, value_name = "N")]
    counts_per_g: Option<f64>,
    /// Who rode each run, once per --measured, in order: a rider preset, a
    /// rider JSON file, or a mass in kg (20-150: a body rider of that mass
    /// made from the presets, as a random population's riders are). Runs
    /// of several riders are calibrated together: one friction, each rider
    /// ridden with its own mass and body. Without it every run's rider is
    /// --rider.
    #[arg(long, value_name = "RIDER|KG")]
    run_rider: Vec<String>,
    /// Leave the overlay series out of the result.
    #[arg(long)]
    summary: bool,
    /// Write the printable HTML report to FILE: the calibrated check's
    /// report with the section "Measured against design", or the section
    /// alone without a recheck.
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
}

impl CompareArgs {
    fn per_run<T: Copy>(&self, v: &[T], flag: &str) -> Result<Vec<Option<T>>, Invalid> {
        if !v.is_empty() && v.len() != self.measured.len() {
            return Err(Invalid(format!(
                "{flag} is given {} times for {} --measured; give it once per run, in order",
                v.len(),
                self.measured.len()
            )));
        }
        Ok((0..self.measured.len())
            .map(|i| v.get(i).copied())
            .collect())
    }

    /// The request body the flags make.
    fn body(&self) -> Result<Value, Invalid> {
        let mut options = self.common.options_file()?;
        options.extend(self.flags.0.options()?);
        let (design, _) = self.common.design_hashed()?;
        let runs = self.measured_runs()?;
        let cmp = self.comparison()?;
        Ok(json!({"design": design, "options": Value::Object(options),
            "measured": runs, "comparison": Value::Object(cmp)}))
    }

    /// The request's `measured` runs: each --measured file's text and name,
    /// with its gates file and triggers (given once per run, in order) and
    /// the declared units and axes.
    fn measured_runs(&self) -> Result<Vec<Value>, Invalid> {
        if !self.gates.is_empty() && self.gates.len() != self.measured.len() {
            return Err(Invalid(format!(
                "--gates is given {} times for {} --measured; give one gates file per run",
                self.gates.len(),
                self.measured.len()
            )));
        }
        let starts = self.per_run(&self.start_t, "--start-t")?;
        let ends = self.per_run(&self.end_t, "--end-t")?;
        let riders = self.run_riders()?;
        let mut runs = Vec::new();
        for (i, p) in self.measured.iter().enumerate() {
            let mut r = Map::new();
            r.insert("csv".into(), read_text(p)?.into());
            r.insert(
                "name".into(),
                p.file_name()
                    .map_or("-".into(), |s| s.to_string_lossy().into_owned())
                    .into(),
            );
            if let Some(g) = self.gates.get(i) {
                r.insert("gates_csv".into(), read_text(g)?.into());
            }
            if let Some(u) = &self.accel_units {
                r.insert("units".into(), u.clone().into());
            }
            if let Some(a) = &self.axes {
                r.insert("axes".into(), a.clone().into());
            }
            if let Some(c) = self.counts_per_g {
                r.insert("counts_per_g".into(), c.into());
            }
            if let Some(s) = starts[i] {
                r.insert("start_t_s".into(), s.into());
            }
            if let Some(e) = ends[i] {
                r.insert("end_t_s".into(), e.into());
            }
            if let Some((field, v)) = riders.get(i) {
                r.insert((*field).into(), v.clone());
            }
            runs.push(Value::Object(r));
        }
        Ok(runs)
    }

    /// Each run's --run-rider read, once per run or not at all: a number as
    /// the run's `mass_kg`, else its `rider` (a preset's name or the JSON
    /// file's rider).
    fn run_riders(&self) -> Result<Vec<(&'static str, Value)>, Invalid> {
        if !self.run_rider.is_empty() && self.run_rider.len() != self.measured.len() {
            return Err(Invalid(format!(
                "--run-rider is given {} times for {} --measured; give it once per run, in order",
                self.run_rider.len(),
                self.measured.len()
            )));
        }
        self.run_rider
            .iter()
            .map(|r| match r.trim().parse::<f64>() {
                Ok(kg) => Ok(("mass_kg", kg.into())),
                Err(_) => super::flags::rider("--run-rider", r).map(|v| ("rider", v)),
            })
            .collect()
    }

    /// The request's `comparison` object: the filter, alignment and tilt
    /// methods, and with --calibrate the parameters to fit, the recheck and
    /// its check options.
    fn comparison(&self) -> Result<Map<String, Value>, Invalid> {
        let mut cmp = Map::new();
        if let Some(f) = &self.filter {
            cmp.insert("filter".into(), f.clone().into());
        }
        if let Some(c) = self.cutoff {
            cmp.insert("cutoff_hz".into(), c.into());
        }
        if let Some(a) = &self.align {
            cmp.insert("align".into(), a.clone().into());
        }
        if let Some(t) = &self.tilt {
            cmp.insert("tilt".into(), t.clone().into());
        }
        if self.fit.is_some() && !self.calibrate {
            return Err(Invalid(
                "--fit chooses what --calibrate fits: give --calibrate too".into(),
            ));
        }
        if self.calibrate {
            let list: Vec<Value> = self
                .fit
                .as_deref()
                .unwrap_or("friction")
                .split(',')
                .map(|s| Value::from(s.trim()))
                .collect();
            cmp.insert("calibrate".into(), Value::Array(list));
            cmp.insert("recheck".into(), (!self.no_recheck).into());
            if let Some(p) = &self.check_options {
                let v: Value = serde_json::from_str(&read_text(p)?).map_err(|e| {
                    Invalid(format!(
                        "--check-options {}: not valid JSON: {e}",
                        p.display()
                    ))
                })?;
                cmp.insert("check".into(), v);
            }
        }
        Ok(cmp)
    }

    /// Where --write-design writes: only with --calibrate, not standard
    /// output (the result goes there), never over the design read.
    fn write_target(&self) -> Result<Option<&Path>, Invalid> {
        let Some(p) = self.write_design.as_deref() else {
            return Ok(None);
        };
        if !self.calibrate {
            return Err(Invalid(
                "--write-design writes the calibrated design: give --calibrate too".into(),
            ));
        }
        if p == Path::new("-") {
            return Err(Invalid(
                "--write-design -: standard output carries the result; name a file".into(),
            ));
        }
        let design = &self.common.design;
        let same = p == design
            || matches!(
                (p.canonicalize(), design.canonicalize()),
                (Ok(a), Ok(b)) if a == b
            );
        if same {
            return Err(Invalid(format!(
                "--write-design {}: that is the design being compared; the calibrated design is \
                 never written over it: name another file",
                p.display()
            )));
        }
        Ok(Some(p))
    }

    /// Every problem, each under the flag or file that gave it.
    fn errors(&self, e: &InputError) -> Invalid {
        let mut ours = Vec::new();
        let mut rest = Vec::new();
        for fe in &e.errors {
            match self.place(&fe.field) {
                Some(place) => ours.push(format!("  {place}: {}", fe.message)),
                None => rest.push(fe.clone()),
            }
        }
        let mut parts = Vec::new();
        if !rest.is_empty() {
            parts.push(
                self.common
                    .errors(&self.flags.0, &InputError { errors: rest })
                    .0,
            );
        }
        if !ours.is_empty() {
            parts.push(format!("invalid measurement:\n{}", ours.join("\n")));
        }
        Invalid(parts.join("\n"))
    }

    /// The flag or file a request field comes from, for our own fields.
    fn place(&self, field: &str) -> Option<String> {
        if let Some(rest) = field.strip_prefix("measured[") {
            let (i, sub) = rest.split_once(']')?;
            let i: usize = i.parse().ok()?;
            let file = self.measured.get(i).map(|p| p.display().to_string())?;
            return Some(match sub {
                ".csv" | "" => format!("--measured {file}"),
                ".gates_csv" => format!(
                    "--gates {}",
                    self.gates.get(i).map_or(file, |g| g.display().to_string())
                ),
                ".units" => "--accel-units".into(),
                ".counts_per_g" => "--counts-per-g".into(),
                ".axes" => "--axes".into(),
                ".start_t_s" => "--start-t".into(),
                ".end_t_s" => "--end-t".into(),
                ".mass_kg" | ".rider" => format!("--run-rider of --measured {file}"),
                r if r.starts_with(".rider") => {
                    format!("--run-rider of --measured {file} ({})", &r[1..])
                }
                other => format!("--measured {file} ({other})"),
            });
        }
        if field == "measured" {
            return Some("--measured".into());
        }
        let sub = field.strip_prefix("comparison.")?;
        Some(
            match sub.split(['.', '[']).next()? {
                "filter" => "--filter",
                "cutoff_hz" => "--cutoff",
                "align" => "--align",
                "tilt" => "--tilt",
                "calibrate" => "--fit",
                "recheck" => "--calibrate",
                _ => return Some(format!("--check-options ({sub})")),
            }
            .to_string(),
        )
    }
}

/// Compares and prints the result; the exit code is the verdict.
pub fn compare(a: &CompareArgs) -> Result<ExitCode, Invalid> {
    super::set_input_limit(a.common.max_input_bytes);
    let target = a.write_target()?;
    let body = a.body()?;
    if target.is_some() {
        provenance::metadata_ready(&body["design"])
            .map_err(|m| Invalid(format!("--write-design: {m}")))?;
    }
    let req = ComparisonRequest::from_json(&body).map_err(|e| a.errors(&e))?;
    let mut result = match study::run(&req, &mut NoObserver) {
        Ok(r) => r,
        Err(RunError::Input(e)) => return Err(a.errors(&e)),
        Err(RunError::Interrupted) => {
            return Err(Invalid("the comparison was interrupted".into()));
        }
    };
    for (r, run) in result.runs.iter().zip(&req.runs) {
        for w in &run.run.warnings {
            eprintln!("warning: {}: {w}", r.name);
        }
        for w in &r.design_match.reasons {
            eprintln!(
                "warning: {}: inconclusive: the recording does not match this design: {w}",
                r.name
            );
        }
    }
    if let Some(p) = &a.report {
        std::fs::write(p, slidecheck::report::measured::report(&result))
            .map_err(|e| Invalid(format!("cannot write the report {}: {e}", p.display())))?;
    }
    if let Some(p) = target {
        write_design(p, &body, &req, &result)?;
    }
    if a.summary {
        for r in &mut result.runs {
            r.comparison.overlay = Default::default();
        }
    }
    print_json(&result, a.common.pretty)?;
    Ok(match result.verdict.status {
        Status::Pass => ExitCode::SUCCESS,
        Status::Fail => ExitCode::from(1),
        Status::Inconclusive => ExitCode::from(INCONCLUSIVE),
    })
}

/// Writes the design as calibrated to `p`, its provenance naming each
/// recording by its file name and the SHA-256 of its text. Not where a
/// recording cannot be of the design: a calibration to it would describe
/// another slide.
fn write_design(
    p: &Path,
    body: &Value,
    req: &ComparisonRequest,
    result: &study::ComparisonResult,
) -> Result<(), Invalid> {
    if result.runs.iter().any(|r| !r.design_match.matches) {
        eprintln!(
            "warning: --write-design {}: not written: a recording cannot be of this design",
            p.display()
        );
        return Ok(());
    }
    let recordings: Vec<Recording> = body["measured"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|r| Recording {
            name: r["name"].as_str().unwrap_or("-").to_string(),
            sha256: slidecheck::hash::sha256_hex(r["csv"].as_str().unwrap_or("").as_bytes()),
        })
        .collect();
    let date = slidecheck::check::identity::checked_at();
    let design = provenance::written_design(req, result, &recordings, &date)
        .map_err(|m| Invalid(format!("--write-design: {m}")))?;
    let text = serde_json::to_string_pretty(&design)
        .map_err(|e| Invalid(format!("--write-design: {e}")))?;
    std::fs::write(p, text + "\n")
        .map_err(|e| Invalid(format!("cannot write the design {}: {e}", p.display())))
}

/// The exit code of an inconclusive comparison: a code no command uses
/// for anything else (0-2 the verdicts and bad input, 3 `serve`'s damaged
/// database).
pub const INCONCLUSIVE: u8 = 4;

impl super::Deferred for CompareArgs {}
