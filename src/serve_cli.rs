//! The `serve` command's flags, turned into the service's configuration.

use crate::Invalid;
use clap::Args;
use slidecheck::service::config::{
    DEFAULT_JOB_WALL_TIME_S, DEFAULT_MAX_BODY_BYTES, DEFAULT_MAX_WAIT_S, DEFAULT_QUEUE_CAPACITY,
    DEFAULT_SHUTDOWN_GRACE_S,
};
use slidecheck::service::{Config, serve as run};
use std::path::PathBuf;
use std::process::ExitCode;

/// `serve`: the token (`SLIDECHECK_API_TOKEN`) and CORS origins
/// (`SLIDECHECK_CORS_ORIGINS`) come from the environment.
#[derive(Args)]
#[command(
    after_help = "Environment: SLIDECHECK_API_TOKEN (bearer token for submitting and \
cancelling jobs; unset = open), SLIDECHECK_CORS_ORIGINS ('*' or a comma-separated list; \
unset = no CORS), SLIDECHECK_LOG_FORMAT=json, RUST_LOG (default info)."
)]
pub struct ServeArgs {
    /// Address to listen on; port 0 picks a free one.
    #[arg(long, default_value = "127.0.0.1:8080", value_name = "HOST:PORT")]
    addr: String,
    /// Directory of the embedded database.
    #[arg(long, default_value = "./slidecheck-data", value_name = "DIR")]
    data: PathBuf,
    /// Directory of the review page.
    #[arg(long, default_value = "static", value_name = "DIR")]
    static_dir: PathBuf,
    /// Worker threads running jobs [default: the number of cores].
    #[arg(long, value_name = "N")]
    workers: Option<usize>,
    /// Jobs that may wait for a worker before submissions get 429.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_QUEUE_CAPACITY)]
    queue_capacity: usize,
    /// Request body limit (bytes).
    #[arg(long, value_name = "BYTES", default_value_t = DEFAULT_MAX_BODY_BYTES)]
    max_body_bytes: usize,
    /// Wall-clock cap per job (s).
    #[arg(long, value_name = "S", default_value_t = DEFAULT_JOB_WALL_TIME_S)]
    job_wall_time: f64,
    /// Cap on `?wait=S` (s).
    #[arg(long, value_name = "S", default_value_t = DEFAULT_MAX_WAIT_S)]
    max_wait: f64,
    /// How long running jobs may take to finish at shutdown (s).
    #[arg(long, value_name = "S", default_value_t = DEFAULT_SHUTDOWN_GRACE_S)]
    shutdown_grace: f64,
}

/// Runs the service until ctrl-c or SIGTERM.
pub fn serve(a: ServeArgs) -> Result<ExitCode, Invalid> {
    let d = Config::default();
    let config = Config {
        addr: a.addr,
        data_dir: a.data,
        static_dir: a.static_dir,
        workers: a.workers.unwrap_or(d.workers),
        queue_capacity: a.queue_capacity,
        max_body_bytes: a.max_body_bytes,
        max_wait_s: a.max_wait,
        job_wall_time_s: a.job_wall_time,
        shutdown_grace_s: a.shutdown_grace,
        ..d
    }
    .with_env();
    run(config).map_err(|e| Invalid(e.to_string()))?;
    Ok(ExitCode::SUCCESS)
}
