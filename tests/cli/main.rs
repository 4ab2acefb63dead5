//! The command line through the real binary (`CARGO_BIN_EXE_slidecheck`):
//! `slidecheck simulate` and `slidecheck check`, their flags, output, exit
//! codes and messages (docs/contract.md).

/// CAD centrelines: standard input, the CSV design flags, hints.
mod cad;
/// `slidecheck check`: exit codes, messages, report, thread-count independence.
mod check;
/// `slidecheck compare`: sample layouts, calibration, exit codes, bad files.
mod compare;
/// `slidecheck diff`: stretches changed and moved, both checks compared.
mod diff;
/// Docs that cannot drift: help, openapi.yaml and the contract's defaults.
mod docs;
/// `slidecheck keys`: create, list, revoke, beside a running service.
mod keys;
/// `slidecheck serve` from the environment, `healthcheck`, completions, man.
mod serve;
/// `slidecheck simulate`: the result, flags, sampling, exit codes, CSV input.
mod simulate;
/// The test helpers every binary shares.
#[path = "../support/mod.rs"]
mod support;
