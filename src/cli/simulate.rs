//! `slidecheck simulate`: one rider down one design, the result JSON on
//! standard output (exit 0 whatever the verdict, or 1 when it fails with
//! `--exit-code`; 2 on invalid input).

use super::flags::{OptionFlags, SIMULATE};
use super::{Common, Invalid, print_json};
use clap::Args;
use slidecheck::ride::{self, RideRequest};
use slidecheck::sim::{NoObserver, RunError};
use std::process::ExitCode;

#[derive(Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    common: Common,
    #[command(flatten)]
    flags: OptionFlags<SIMULATE>,
    /// Leave the series out of the result.
    #[arg(long)]
    summary: bool,
    /// Exit 1 when the verdict fails (as `check` does), for pipelines; the
    /// result is printed either way.
    #[arg(long)]
    exit_code: bool,
}

/// Rides and prints the result.
pub fn simulate(a: &SimulateArgs) -> Result<ExitCode, Invalid> {
    let flags = &a.flags.0;
    super::set_input_limit(a.common.max_input_bytes);
    let mut options = a.common.options_file()?;
    options.extend(flags.options()?);
    let body = a.common.request(options)?;
    let req = RideRequest::from_json(&body).map_err(|e| a.common.errors(flags, &e))?;
    let (_, mut result) = match ride::run(&req.design, &req.options, &mut NoObserver) {
        Ok(r) => r,
        Err(RunError::Input(e)) => return Err(a.common.errors(flags, &e.prefixed("options"))),
        Err(RunError::Interrupted) => return Err(Invalid("the ride was interrupted".into())),
    };
    if a.summary {
        result.series = None;
    }
    // A CAD centreline that looks drawn in other units or upside down: said
    // where a person reads it too, beside the result's `points_fit.hints`.
    for h in result.points_fit.iter().flat_map(|f| &f.hints) {
        eprintln!("hint: {h}");
    }
    print_json(&result, a.common.pretty)?;
    Ok(if a.exit_code && !result.verdict.pass {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

impl super::Deferred for SimulateArgs {}
