//! The HTTP shell around the core (docs/contract.md, "HTTP"; openapi.yaml): routes, problem+json
//! errors, the job queue and its worker threads, durable storage. The core
//! modules never import anything from here.

/// Large answers sent in bounded memory.
pub mod answer;
/// Who may do what: open, legacy token or keys mode; job owners.
pub mod auth;
/// What each client address holds, bounded per address.
pub mod clients;
/// Service settings with their units and defaults.
pub mod config;
/// Body and query extractors that answer with problems.
pub mod extract;
/// Fair shares of bounded resources between clients: parse slots, answer turns and memory.
pub mod fair;
/// Turns at the CPU, ride by ride, fair between clients.
pub mod gate;
/// The `Host` allowlist and the security headers.
pub mod hosts;
/// Jobs: submission, the worker pool, progress, cancel, recovery, shutdown.
pub mod jobs;
/// Per-client API keys, stored hashed; `slidecheck keys`.
pub mod keys;
/// The accept loop: connection cap, header timeout, graceful shutdown.
mod listen;
/// Prometheus metrics.
pub mod metrics;
/// RFC 9457 problem documents.
pub mod problem;
/// The bounded queue feeding the workers.
mod queue;
/// Deleting finished jobs past the retention setting.
mod retention;
/// The HTTP routes and their shared layers.
pub mod routes;
/// Series thinning and CSV.
pub mod series;
/// Start, run until a signal, shut down gracefully.
mod server;
/// Durable storage of jobs, inputs and results (SQLite).
pub mod store;

pub use config::Config;
pub use server::{Running, ServeError, serve, start};
