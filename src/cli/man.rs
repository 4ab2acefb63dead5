//! `slidecheck man`: the manual pages, one per command, from the same flag
//! definitions as `--help` (clap_mangen renders them).

use super::Invalid;
use clap::{Args, Command};
use std::path::PathBuf;
use std::process::ExitCode;

/// The flags of `slidecheck man`.
#[derive(Args)]
pub struct ManArgs {
    /// The command whose page to print (`simulate`, `check`, `keys create`,
    /// ...); without it, the top page `slidecheck(1)`.
    #[arg(value_name = "COMMAND", num_args = 0..)]
    pub command: Vec<String>,
    /// Write every page (slidecheck.1, slidecheck-simulate.1, ...) into this
    /// folder instead of printing one, and list the files written.
    #[arg(long, value_name = "DIR", conflicts_with = "command")]
    pub dir: Option<PathBuf>,
}

/// Prints one page, or writes them all to `--dir`.
pub fn man(args: &ManArgs, top: Command) -> Result<ExitCode, Invalid> {
    // `build` names each subcommand by its path ("slidecheck-keys-create"),
    // which is the page's title and the name the top page refers to.
    let mut top = top.disable_help_subcommand(true);
    top.build();
    if let Some(dir) = &args.dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| Invalid(format!("--dir {}: {e}", dir.display())))?;
        let mut written = Vec::new();
        write_all(&top, dir, &mut written)
            .map_err(|e| Invalid(format!("--dir {}: {e}", dir.display())))?;
        for path in written {
            println!("{}", path.display());
        }
        return Ok(ExitCode::SUCCESS);
    }
    let mut page = top;
    for (depth, name) in args.command.iter().enumerate() {
        let parent = page.get_name().to_string();
        page = page
            .find_subcommand(name)
            .filter(|c| !c.is_hide_set())
            .cloned()
            .ok_or_else(|| {
                let known: Vec<&str> = page
                    .get_subcommands()
                    .filter(|c| !c.is_hide_set())
                    .map(|c| c.get_name())
                    .collect();
                Invalid(format!(
                    "man: {} has no command {name:?}; it has {}",
                    if depth == 0 { "slidecheck" } else { &parent },
                    known.join(", ")
                ))
            })?;
    }
    let mut out = Vec::new();
    titled(page)
        .render(&mut out)
        .map_err(|e| Invalid(format!("cannot render the man page: {e}")))?;
    std::io::Write::write_all(&mut std::io::stdout().lock(), &out)
        .map_err(|e| Invalid(format!("cannot write the man page: {e}")))?;
    Ok(ExitCode::SUCCESS)
}

/// A command's page, its footer naming the program and its version (a
/// subcommand has no version of its own).
fn titled(cmd: Command) -> clap_mangen::Man {
    clap_mangen::Man::new(cmd).source(concat!("slidecheck ", env!("CARGO_PKG_VERSION")))
}

/// Writes `cmd`'s page and its subcommands' pages, depth first.
fn write_all(
    cmd: &Command,
    dir: &std::path::Path,
    written: &mut Vec<PathBuf>,
) -> std::io::Result<()> {
    written.push(titled(cmd.clone()).generate_to(dir)?);
    for sub in cmd.get_subcommands().filter(|c| !c.is_hide_set()) {
        write_all(sub, dir, written)?;
    }
    Ok(())
}
