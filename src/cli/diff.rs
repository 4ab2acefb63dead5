//! `slidecheck diff OLD NEW`: what changed between two revisions of a
//! design. The same `{"design": NEW, "old_design": OLD, "check", "options"}`
//! request that `POST /api/v1/diffs` takes; a summary (or the result JSON)
//! on standard output. The exit code is 0 when the diff ran and 2 for
//! invalid input; with `--check`, both designs are checked with the same
//! options and the exit code is the new design's verdict, as `check`'s (0
//! pass, 1 fail, 3 outside an informative set's envelopes).

use super::flags::{CHECK_CMD, OptionFlags};
use super::{Common, Invalid, print_json};
use clap::Args;
use serde_json::{Value, json};
use slidecheck::diff::{self, DiffRequest};
use slidecheck::input::InputError;
use slidecheck::sim::{NoObserver, RunError};
use std::path::PathBuf;
use std::process::ExitCode;

impl super::Deferred for DiffArgs {
    /// The request's `design` is the new revision here.
    fn after(cmd: clap::Command) -> clap::Command {
        cmd.mut_arg("design", |a| {
            a.value_name("NEW").help(
                "The new revision: a JSON design, a CAD centreline CSV or `-` for standard input, read as DESIGN is by `check`",
            )
        })
    }
}

#[derive(Args)]
pub struct DiffArgs {
    /// The old revision: a JSON design or a CSV centreline (the CSV flags
    /// apply to both files).
    old: PathBuf,
    /// The new revision (the `design` of the request; its help and name
    /// are set where the command is declared).
    #[command(flatten)]
    common: Common,
    /// Check both designs with the same options (the population of `check`
    /// and its flags) and compare them rule by rule and zone by zone; the
    /// exit code is then the new design's verdict.
    #[arg(long)]
    check: bool,
    /// Print the whole result as JSON instead of a summary.
    #[arg(long)]
    json: bool,
    /// Write the printable HTML report of the comparison to FILE.
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    #[command(flatten)]
    flags: OptionFlags<CHECK_CMD>,
}

/// Runs the diff.
pub fn diff(a: &DiffArgs) -> Result<ExitCode, Invalid> {
    let flags = &a.flags.0;
    super::set_input_limit(a.common.max_input_bytes);
    let mut options = a.common.options_file()?;
    options.extend(flags.options()?);
    let old_common = Common {
        design: a.old.clone(),
        ..a.common.clone()
    };
    let (new_design, new_sha) = a.common.design_hashed()?;
    let (old_design, old_sha) = old_common.design_hashed()?;
    let body = json!({
        "design": new_design,
        "old_design": old_design,
        "check": a.check,
        "options": Value::Object(options),
    });
    let mut req = DiffRequest::from_json(&body).map_err(|e| errors(a, &old_common, &e))?;
    req.new.submitted_sha256 = new_sha;
    req.old.submitted_sha256 = old_sha;
    let result = match diff::run(&req, &mut NoObserver) {
        Ok(r) => r,
        Err(RunError::Input(e)) => {
            return Err(a.common.errors(flags, &e.prefixed("options")));
        }
        Err(RunError::Interrupted) => return Err(Invalid("the diff was interrupted".into())),
    };
    if let Some(p) = &a.report {
        std::fs::write(p, slidecheck::report::diff::report(&result))
            .map_err(|e| Invalid(format!("cannot write the report {}: {e}", p.display())))?;
    }
    if a.json {
        print_json(&result, a.common.pretty)?;
    } else {
        print!("{}", result.summary());
    }
    Ok(match result.check.as_ref().map(|c| c.new_verdict.outcome) {
        None | Some("pass" | "within") => ExitCode::SUCCESS,
        Some("outside") => ExitCode::from(3),
        Some(_) => ExitCode::from(1),
    })
}

/// The request's problems: the old design's under its file, the rest as
/// `check` names them.
fn errors(a: &DiffArgs, old: &Common, e: &InputError) -> Invalid {
    let (mut of_old, mut rest) = (
        InputError { errors: Vec::new() },
        InputError { errors: Vec::new() },
    );
    for fe in &e.errors {
        match fe.field.strip_prefix("old_design") {
            Some(tail) => {
                let mut fe = fe.clone();
                fe.field = format!("design{tail}");
                of_old.errors.push(fe);
            }
            None => rest.errors.push(fe.clone()),
        }
    }
    let mut parts = Vec::new();
    if !of_old.errors.is_empty() {
        parts.push(old.errors(&a.flags.0, &of_old).0);
    }
    if !rest.errors.is_empty() {
        parts.push(a.common.errors(&a.flags.0, &rest).0);
    }
    Invalid(parts.join("\n"))
}
