//! `slidecheck check`: the acceptance check over the rider population; the
//! exit code is the verdict (0 pass, 1 fail, 2 invalid input; with an
//! informative rule set 0 within its envelopes and 3 outside them, neither an
//! acceptance).

use super::flags::{CHECK_CMD, OptionFlags};
use super::{Common, Invalid, print_json};
use clap::Args;
use serde_json::{Map, Value};
use slidecheck::check::result::case_number;
use slidecheck::check::{self, CheckRequest};
use slidecheck::report::check as html;
use slidecheck::sim::NoObserver;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct CheckArgs {
    #[command(flatten)]
    common: Common,
    /// Print the whole result as JSON instead of a summary.
    #[arg(long)]
    json: bool,
    /// Write the printable HTML report to FILE.
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// For each failing zone, search the design parameter that governs it
    /// (a bend's radius, the run-out's length, the first straight's length
    /// for a stall) for the nearest value that makes the zone pass, and say
    /// whether the whole check then passes (options `hints`).
    #[arg(long)]
    hints: bool,
    /// Most rides the hints may take, their searches and the checks run
    /// again included (default 1000; implies --hints).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=10_000))]
    hint_rides: Option<u64>,
    #[command(flatten)]
    flags: OptionFlags<CHECK_CMD>,
}

/// The grid's fields, which a sample replaces (and the other way round).
const GRID: [&str; 3] = ["riders", "friction", "start_speed_mps"];
/// The sample's flags beside `--sample` itself.
const SAMPLE_DETAIL: [&str; 4] = [
    "sample.seed",
    "sample.mass_kg",
    "sample.friction",
    "sample.start_speed_mps",
];

impl CheckArgs {
    /// The `--options` file overlaid with the flags; a population flag
    /// replaces the file's population of the other kind.
    fn options(&self) -> Result<Map<String, Value>, Invalid> {
        let flags = &self.flags.0;
        let mut o = self.common.options_file()?;
        if flags.has("sample.count") {
            for k in GRID {
                o.remove(k);
            }
        } else if GRID.iter().any(|k| flags.has(k)) {
            o.remove("sample");
        }
        if !flags.has("sample.count") && SAMPLE_DETAIL.iter().any(|k| flags.has(k)) {
            return Err(Invalid(
                "--seed, --mass-range, --friction-range and --speed-range need --sample N".into(),
            ));
        }
        o.extend(flags.options()?);
        match self.hint_rides {
            Some(n) => {
                o.insert("hints".into(), serde_json::json!({ "max_rides": n }));
            }
            None if self.hints => {
                o.insert("hints".into(), Value::Bool(true));
            }
            None => {}
        }
        Ok(o)
    }
}

/// Runs the check; the exit code is the verdict.
pub fn check(a: &CheckArgs) -> Result<ExitCode, Invalid> {
    let flags = &a.flags.0;
    super::set_input_limit(a.common.max_input_bytes);
    let (body, submitted) = a.common.request_hashed(a.options()?)?;
    let mut req = CheckRequest::from_json(&body).map_err(|e| a.common.errors(flags, &e))?;
    req.submitted_sha256 = submitted;
    let result = match check::run(&req, &mut NoObserver) {
        Ok(r) => r,
        Err(slidecheck::sim::RunError::Input(e)) => {
            return Err(a.common.errors(flags, &e.prefixed("options")));
        }
        Err(slidecheck::sim::RunError::Interrupted) => {
            return Err(Invalid("the check was interrupted".into()));
        }
    };
    if let Some(p) = &a.report {
        std::fs::write(p, html::report(&result))
            .map_err(|e| Invalid(format!("cannot write the report {}: {e}", p.display())))?;
    }
    if a.json {
        print_json(&result, a.common.pretty)?;
    } else {
        print!("{}", summary(&result));
    }
    Ok(match result.verdict.outcome {
        "pass" | "within" => ExitCode::SUCCESS,
        "outside" => ExitCode::from(3),
        _ => ExitCode::from(1),
    })
}

/// The human summary on stdout.
fn summary(r: &check::CheckResult) -> String {
    let v = &r.verdict;
    let mut s = format!(
        "{}: {}\n  rule set {} {}{}; {} of {} cases fail\n",
        r.design.name,
        v.headline,
        v.rule_set,
        v.rule_set_version,
        if v.modified {
            ", limits changed by the user"
        } else {
            ""
        },
        v.cases_failed,
        v.cases_run
    );
    for line in &v.reasons {
        s.push_str(&format!("  fail: {line}\n"));
    }
    for line in &v.warnings {
        s.push_str(&format!("  warning: {line}\n"));
    }
    let pf = &r.population_friction;
    if pf.from != "model default" || pf.note.is_some() {
        s.push_str(&format!(
            "  friction: {}\n",
            slidecheck::report::population_friction(r)
        ));
    }
    if let Some(n) = &pf.note {
        s.push_str(&format!("  note: {n}\n"));
    }
    if let Some(h) = &r.hints {
        s.push_str(&format!(
            "  hints ({} of at most {} rides{}):\n",
            h.rides,
            h.max_rides,
            if h.capped {
                ", cut short by the cap"
            } else {
                ""
            }
        ));
        for hint in &h.items {
            s.push_str(&format!("    {}\n", hint.text));
        }
    }
    let d = &r.dispatch;
    match d.interval_s {
        Some(t) => s.push_str(&format!(
            "  dispatch interval: {t:.2} s (gap {} m; case {} ahead of case {})\n",
            d.gap_m,
            d.leader_case.map_or(0, case_number),
            d.follower_case.map_or(0, case_number)
        )),
        None => s.push_str(&format!(
            "  dispatch interval: none, case {} stops near {:.1} m and blocks the chute\n",
            d.blocked_by_case.map_or(0, case_number),
            d.blocked_at_m.unwrap_or(0.0)
        )),
    }
    s
}

impl super::Deferred for CheckArgs {}
