//! The `slidecheck` command line: parse, dispatch, exit (see `cli`).

/// The commands and what they share.
mod cli;

use clap::{CommandFactory, Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "slidecheck",
    version,
    about = "Design checks for water slides by simulating the ride"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one rider down a design and print the result JSON.
    Simulate(Box<cli::Lazy<cli::simulate::SimulateArgs>>),
    /// The acceptance check over the rider population: exit 0 pass, 1 fail,
    /// 2 invalid input; with an informative rule set (astm-f2291) 0 within
    /// its envelopes and 3 outside them, neither an acceptance.
    Check(Box<cli::Lazy<cli::check::CheckArgs>>),
    /// Measured runs against the design, the measurement judged, the model
    /// calibrated: exit 0 pass, 1 a measured run fails, 2 invalid input, 4
    /// inconclusive (a recording cannot be of the design).
    Compare(Box<cli::Lazy<cli::compare::CompareArgs>>),
    /// What changed between two revisions of a design (OLD, then NEW): the
    /// stretches of the chute that changed or moved; with --check both
    /// checked and compared rule by rule, the exit code then the new
    /// design's verdict (0 pass, 1 fail, 3 outside an informative set's
    /// envelopes); 2 invalid input.
    Diff(Box<cli::Lazy<cli::diff::DiffArgs>>),
    /// Run the HTTP service (and the review page) until ctrl-c or SIGTERM.
    Serve(Box<cli::Lazy<cli::serve::ServeArgs>>),
    /// Create, list and revoke the service's API keys (works while it runs).
    Keys(cli::keys::KeysArgs),
    /// Ask a running service's /healthz (or /livez, /readyz): exit 0 when it answers 200, 1 otherwise.
    Healthcheck(cli::Lazy<cli::healthcheck::HealthcheckArgs>),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell).
    Completions { shell: clap_complete::Shell },
    /// Print a man page (roff): the top one, or a command's (`slidecheck man
    /// check > slidecheck-check.1`); `--dir DIR` writes them all.
    Man(cli::man::ManArgs),
}

fn main() -> ExitCode {
    cli::flags::show_help_defaults(cli::flags::asks_for_help(std::env::args_os().skip(1)));
    let command = Cli::parse().command;
    if !matches!(command, Command::Serve(_) | Command::Healthcheck(_)) {
        cli::die_quietly_on_a_closed_pipe();
    }
    let run = match command {
        Command::Simulate(a) => cli::simulate::simulate(&a.0),
        Command::Check(a) => cli::check::check(&a.0),
        Command::Compare(a) => cli::compare::compare(&a.0),
        Command::Diff(a) => cli::diff::diff(&a.0),
        Command::Serve(a) => cli::serve::serve(a.0),
        Command::Healthcheck(a) => cli::healthcheck::healthcheck(&a.0),
        Command::Keys(a) => cli::keys::keys(&a),
        Command::Completions { shell } => {
            cli::flags::show_help_defaults(true);
            let mut script = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "slidecheck", &mut script);
            std::io::Write::write_all(&mut std::io::stdout().lock(), &script)
                .map(|()| ExitCode::SUCCESS)
                .map_err(|e| cli::Invalid(format!("cannot write the completion script: {e}")))
        }
        Command::Man(a) => {
            cli::flags::show_help_defaults(true);
            cli::man::man(&a, Cli::command())
        }
    };
    run.unwrap_or_else(|cli::Invalid(msg)| {
        eprintln!("slidecheck: {msg}");
        ExitCode::from(2)
    })
}
