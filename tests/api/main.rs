//! The HTTP API through real sockets on port 0 (one test binary, as the house
//! style asks): the service in-process for most tests, the real binary for
//! `kill -9` and restart.

/// One job's routes by every spelling of its id: owners, admins, others.
mod access;
/// CAD pipelines: smoothing, CSV jobs, units and up axis, names, located zones.
mod cad;
/// The acceptance check as a job, its verdict and report.
mod checks;
/// Measured runs against a design: verdict, calibration, report, bad files.
mod comparisons;
/// kill -9 with jobs queued and running; damaged and torn database files.
mod crash;
/// CAD centrelines as CSV to the geometry preview.
mod csv;
/// The defaults endpoint against the library's constants.
mod defaults;
/// Two revisions compared: the command line's answer, errors, the report.
mod diffs;
/// A full disk under the data directory (a small tmpfs; needs root).
mod disk;
/// Each class of bad request and its problem.
mod errors;
/// Fair shares of parse slots and of large answers between clients.
mod fairness;
/// Floods from hostile addresses: connections and long polls per address.
mod flood;
/// Starting servers and the requests the tests share.
mod harness;
/// Path traversal, leaks in errors, slow clients.
mod hostile;
/// The small HTTP client.
mod http;
/// A huge comparison: its wall-time cap, cancel, shutdown.
mod huge;
/// Several instances on one PostgreSQL database; SIGKILL mid-run.
mod instances;
/// Submit, poll, wait, result, series, dedup, cancel, list.
mod jobs;
/// API keys: owners, admins, revoked and missing keys, hashes at rest.
mod keys;
/// Real responses checked against openapi.yaml.
mod openapi;
/// Health, metrics, examples, geometry, auth, CORS, gzip.
mod ops;
/// A burst of thousands of submissions in bounded memory.
mod overload;
/// Backpressure, caps, shutdown, kill -9 and restart.
mod restart;
/// Deleting finished jobs past the retention setting.
mod retention;
/// The Host allowlist and the security headers.
mod security;
/// Damaged stored results, series and reports; bytes stored per job.
mod stored;
/// The test helpers every binary shares.
#[path = "../support/mod.rs"]
mod support;
