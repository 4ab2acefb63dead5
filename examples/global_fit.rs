//! The full model's free parameters fitted to every published figure of the
//! validation set, with leave-one-slide-out (`slidecheck::validation`): a
//! markdown report on stdout. `.ci/validation-fit` writes it to
//! `docs/validation/fit.md`.
//!
//! `cargo run --release --example global_fit [-- --no-loo] [-- --commit REV]`
//! (the commit is read from git when not given).

use slidecheck::revision::MODEL_REVISION;
use slidecheck::validation::{Params, Set, global};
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
    let study = global::study(&set, &Params::current(), loo);
    let wall = t0.elapsed().as_secs_f64();
    let header = format!(
        "Run on model revision {MODEL_REVISION}, commit {commit}, in {wall:.1} s wall time on {} threads (`cargo run --release --example global_fit`{}; `bash .ci/validation-fit` rebuilds this file). Generated: do not edit.",
        rayon::current_num_threads(),
        if loo { "" } else { " -- --no-loo" }
    );
    print!("{}", global::markdown(&set, &study, &header));
    eprintln!("global_fit: {wall:.1} s, {} rides", study.rides);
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
