//! The full model's free parameters fitted to every published figure of the
//! validation set, with leave-one-slide-out (`slidecheck::validation`): a
//! markdown report on stdout. `.ci/validation-fit` writes it to
//! `docs/validation/fit.md`.
//!
//! `cargo run --release --example global_fit [-- --no-loo] [-- --commit REV]`
//! (the commit is read from git when not given).
//!
//! Two fits: all five parameters, then, if the set does not determine some
//! of them, the ones it does, the others held at the model's values now.

use slidecheck::revision::MODEL_REVISION;
use slidecheck::validation::{Params, Set, global};
use std::fmt::Write;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let loo = !args.iter().any(|a| a == "--no-loo");
    let commit = args
        .iter()
        .position(|a| a == "--commit")
        .and_then(|i| args.get(i + 1).cloned())
        .unwrap_or_else(git_commit);
    let set = Set::load_default().unwrap_or_else(|e| {
        eprintln!("global_fit: {e}");
        std::process::exit(1)
    });
    let t0 = Instant::now();
    let now = Params::current();
    let all: Vec<usize> = (0..Params::N).collect();
    let first = global::study(&set, &now, &all, loo);
    eprintln!(
        "global_fit: all five in {:.1} s (+{:.1} s leave-one-out)",
        first.fit_wall_s, first.loo_wall_s
    );
    let pruned = global::prune(&set, &now, &first, loo);
    let wall = t0.elapsed().as_secs_f64();
    let mut body = global::markdown(&set, &first, "All five parameters");
    let mut summary = String::new();
    match &pruned {
        Some((held, last)) => {
            let _ = writeln!(
                summary,
                "The set does not determine all five. Held at the model's values now, one at a time, the worst first:\n"
            );
            for (k, why) in held {
                let _ = writeln!(summary, "- **{}**: {why}", Params::NAMES[*k]);
            }
            let names: Vec<&str> = last.free.iter().map(|&k| Params::NAMES[k]).collect();
            let _ = writeln!(
                summary,
                "\nThe parameters it determines, {}, are fitted again with the others held (the second section).\n",
                names.join(", ")
            );
            body += "\n";
            body += &global::markdown(
                &set,
                last,
                &format!("The parameters the set determines: {}", names.join(", ")),
            );
        }
        None => {
            let _ = writeln!(summary, "The set determines all five parameters.\n");
        }
    }
    print!(
        "# The validation set's global fit\n\nRun on model revision {MODEL_REVISION}, commit {commit}, in {wall:.1} s wall time on {} threads (`cargo run --release --example global_fit`{}; `bash .ci/validation-fit` rebuilds this file). Generated: do not edit.\n\n{}\n{summary}{body}",
        rayon::current_num_threads(),
        if loo { "" } else { " -- --no-loo" },
        global::method(&set)
    );
    eprintln!("global_fit: {wall:.1} s");
}

/// The worktree's commit, marked when it has changes.
fn git_commit() -> String {
    let run = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let Some(rev) = run(&["rev-parse", "--short=12", "HEAD"]) else {
        return "unknown".into();
    };
    let dirty =
        run(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    if dirty {
        format!("{rev} (with uncommitted changes)")
    } else {
        rev
    }
}
