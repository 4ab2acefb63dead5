//! The `serve` command's flags, turned into the service's configuration.

use super::Invalid;
use clap::Args;
use slidecheck::service::config::{
    DEFAULT_BODY_READ_TIMEOUT_S, DEFAULT_CHECK_JOBS, DEFAULT_CHECK_WALL_TIME_S,
    DEFAULT_CLIENT_CHECKS, DEFAULT_DRAIN_S, DEFAULT_HEADER_READ_TIMEOUT_S, DEFAULT_JOB_WALL_TIME_S,
    DEFAULT_MAX_ANSWER_MEMORY_MIB, DEFAULT_MAX_BODY_BYTES, DEFAULT_MAX_CHECK_RIDES,
    DEFAULT_MAX_CONNECTIONS, DEFAULT_MAX_CONNECTIONS_PER_ADDR, DEFAULT_MAX_PARALLEL_BODIES,
    DEFAULT_MAX_WAIT_S, DEFAULT_MAX_WAITERS_PER_ADDR, DEFAULT_MIN_BODY_RATE_BPS,
    DEFAULT_QUEUE_CAPACITY, DEFAULT_QUEUE_SHARE, DEFAULT_SEND_TIMEOUT_S, DEFAULT_SHUTDOWN_GRACE_S,
};
use slidecheck::service::{Config, serve as run};
use std::path::{Path, PathBuf};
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
    #[arg(
        long,
        env = "SLIDECHECK_ADDR",
        default_value = DEFAULT_ADDR,
        value_name = "HOST:PORT"
    )]
    addr: String,
    /// Directory of the embedded database (not used with --database).
    #[arg(
        long,
        env = "SLIDECHECK_DATA",
        default_value = "./slidecheck-data",
        value_name = "DIR"
    )]
    data: PathBuf,
    /// A PostgreSQL database shared by several instances
    /// (`postgres://USER:PASSWORD@HOST:PORT/DB`); unset = the embedded
    /// SQLite store in --data (docs/scaling.md).
    #[arg(long, env = "DATABASE_URL", value_name = "URL", hide_env_values = true)]
    database: Option<String>,
    /// With --database: how long a lease on a running job holds without the
    /// instance's heartbeat (s); an instance silent for longer is taken for
    /// dead and its jobs run on another.
    #[arg(long, env = "SLIDECHECK_LEASE_TIME", value_name = "S", default_value_t = slidecheck::service::config::DEFAULT_LEASE_S)]
    lease_time: f64,
    /// The review page's files [default: ./static, else the static folder
    /// beside the binary or of the source tree it was built from].
    #[arg(long, env = "SLIDECHECK_STATIC_DIR", value_name = "DIR")]
    static_dir: Option<PathBuf>,
    /// Worker threads running jobs [default: the number of cores].
    #[arg(long, env = "SLIDECHECK_WORKERS", value_name = "N")]
    workers: Option<usize>,
    /// Jobs that may wait for a worker before submissions get 429.
    #[arg(long, env = "SLIDECHECK_QUEUE_CAPACITY", value_name = "N", default_value_t = DEFAULT_QUEUE_CAPACITY)]
    queue_capacity: usize,
    /// The fraction of the queue's places one client (address) may hold.
    #[arg(long, env = "SLIDECHECK_QUEUE_SHARE", value_name = "FRACTION", default_value_t = DEFAULT_QUEUE_SHARE)]
    queue_share: f64,
    /// Acceptance checks and comparisons running at once; their rides take
    /// turns at the workers, ride by ride, with single rides and each other.
    #[arg(long, env = "SLIDECHECK_CHECK_JOBS", value_name = "N", default_value_t = DEFAULT_CHECK_JOBS)]
    check_jobs: usize,
    /// Running acceptance checks and comparisons one client may hold.
    #[arg(long, env = "SLIDECHECK_CLIENT_CHECKS", value_name = "N", default_value_t = DEFAULT_CLIENT_CHECKS)]
    client_checks: usize,
    /// Request body limit (bytes).
    #[arg(long, env = "SLIDECHECK_MAX_BODY_BYTES", value_name = "BYTES", default_value_t = DEFAULT_MAX_BODY_BYTES)]
    max_body_bytes: usize,
    /// Wall-clock cap per simulation job (s).
    #[arg(long, env = "SLIDECHECK_JOB_WALL_TIME", value_name = "S", default_value_t = DEFAULT_JOB_WALL_TIME_S)]
    job_wall_time: f64,
    /// Wall-clock cap per acceptance-check job (s).
    #[arg(long, env = "SLIDECHECK_CHECK_WALL_TIME", value_name = "S", default_value_t = DEFAULT_CHECK_WALL_TIME_S)]
    check_wall_time: f64,
    /// Most rides one acceptance check may ask for.
    #[arg(long, env = "SLIDECHECK_MAX_CHECK_RIDES", value_name = "N", default_value_t = DEFAULT_MAX_CHECK_RIDES)]
    max_check_rides: usize,
    /// Cap on `?wait=S` (s).
    #[arg(long, env = "SLIDECHECK_MAX_WAIT", value_name = "S", default_value_t = DEFAULT_MAX_WAIT_S)]
    max_wait: f64,
    /// How long running jobs may take to finish at shutdown (s).
    #[arg(long, env = "SLIDECHECK_SHUTDOWN_GRACE", value_name = "S", default_value_t = DEFAULT_SHUTDOWN_GRACE_S)]
    shutdown_grace: f64,
    /// After SIGTERM, how long /readyz answers 503 while every other route
    /// still answers, so that a load balancer stops sending requests before
    /// the shutdown begins (s, at most 3600; a second signal ends it).
    #[arg(long, env = "SLIDECHECK_DRAIN", value_name = "S", default_value_t = DEFAULT_DRAIN_S)]
    drain: f64,
    /// Time a client has to send a request's headers, and the longest a
    /// keep-alive connection may idle (s).
    #[arg(long, env = "SLIDECHECK_HEADER_READ_TIMEOUT", value_name = "S", default_value_t = DEFAULT_HEADER_READ_TIMEOUT_S)]
    header_read_timeout: f64,
    /// Time a client has to send a whole request body after its headers (s).
    #[arg(long, env = "SLIDECHECK_BODY_READ_TIMEOUT", value_name = "S", default_value_t = DEFAULT_BODY_READ_TIMEOUT_S)]
    body_read_timeout: f64,
    /// Least rate of a request body after its first 2 s (bytes/s); slower
    /// bodies get a 408. 0 = any rate (the body deadline still applies).
    #[arg(long, env = "SLIDECHECK_MIN_BODY_RATE", value_name = "BYTES_PER_S", default_value_t = DEFAULT_MIN_BODY_RATE_BPS)]
    min_body_rate: f64,
    /// Longest a write to a client may stall, the client reading nothing
    /// (s); then the connection is cut and its answer freed.
    #[arg(long, env = "SLIDECHECK_SEND_TIMEOUT", value_name = "S", default_value_t = DEFAULT_SEND_TIMEOUT_S)]
    send_timeout: f64,
    /// Memory budget of large answers being sent (series, geometries,
    /// designs; MiB): past it they wait, then get a 503.
    #[arg(long, env = "SLIDECHECK_MAX_ANSWER_MEMORY", value_name = "MIB", default_value_t = DEFAULT_MAX_ANSWER_MEMORY_MIB)]
    max_answer_memory: usize,
    /// Connections open at once. At the cap the quietest connection (no
    /// request in progress) of the address holding the most is closed to
    /// make room; a 503 only when every one is serving a request.
    #[arg(long, env = "SLIDECHECK_MAX_CONNECTIONS", value_name = "N", default_value_t = DEFAULT_MAX_CONNECTIONS)]
    max_connections: usize,
    /// Connections one client address may hold open; past it the address's
    /// quietest connection (idle, or still sending its headers) is closed to
    /// make room, and only an address whose every connection is serving a
    /// request gets a 503. 0 = no bound (behind a reverse proxy, whose one
    /// address all clients share).
    #[arg(long, env = "SLIDECHECK_MAX_CONNECTIONS_PER_ADDR", value_name = "N", default_value_t = DEFAULT_MAX_CONNECTIONS_PER_ADDR)]
    max_connections_per_addr: usize,
    /// `?wait` long polls one client address may hold at once; beyond it a
    /// wait answers at once. 0 = no bound.
    #[arg(long, env = "SLIDECHECK_MAX_WAITERS_PER_ADDR", value_name = "N", default_value_t = DEFAULT_MAX_WAITERS_PER_ADDR)]
    max_waiters_per_addr: usize,
    /// Request bodies read and parsed at once (bounds their memory).
    #[arg(long, env = "SLIDECHECK_MAX_PARALLEL_BODIES", value_name = "N", default_value_t = DEFAULT_MAX_PARALLEL_BODIES)]
    max_parallel_bodies: usize,
    /// Delete finished jobs this many days after they ended; 0 keeps them all.
    #[arg(
        long,
        env = "SLIDECHECK_RETENTION_DAYS",
        value_name = "DAYS",
        default_value_t = slidecheck::service::config::DEFAULT_RETENTION_DAYS
    )]
    retention_days: f64,
    /// `Host` values to answer (`name` or `name:port`, comma-separated; `*`
    /// = any). Default: on a loopback address localhost, 127.0.0.1 and
    /// [::1] on any port (against DNS rebinding); elsewhere any.
    #[arg(long, env = "SLIDECHECK_ALLOWED_HOSTS", value_name = "HOSTS")]
    allowed_hosts: Option<String>,
    /// Require an API key on /api/v1 (but defaults and examples) even before
    /// any key exists; on by itself once `slidecheck keys create` has run.
    #[arg(long, env = "SLIDECHECK_REQUIRE_KEYS")]
    require_keys: bool,
}

/// The review page's folder: `given` as it is (the service's log warns when
/// it has no `index.html`); else the first of `./static`, `static` beside the
/// binary (or in `../share/slidecheck/` from it) and the source tree's that
/// has one, so that a service started outside the repository finds its page.
fn static_dir(given: Option<PathBuf>) -> PathBuf {
    let has_page = |d: &Path| d.join("index.html").is_file();
    if let Some(d) = given {
        return d;
    }
    let exe_dir = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(Path::to_path_buf));
    let mut candidates = vec![PathBuf::from("static")];
    if let Some(x) = &exe_dir {
        candidates.push(x.join("static"));
        candidates.push(x.join("../share/slidecheck/static"));
    }
    candidates.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("static"));
    candidates
        .into_iter()
        .find(|d| has_page(d))
        .unwrap_or_else(|| PathBuf::from("static"))
}

/// Where `serve` listens, and `healthcheck` asks, by default.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8080";

/// Runs the service until ctrl-c or SIGTERM.
pub fn serve(a: ServeArgs) -> Result<ExitCode, Invalid> {
    let d = Config::default();
    let config = Config {
        addr: a.addr,
        data_dir: a.data,
        database: a.database,
        lease_s: a.lease_time,
        static_dir: static_dir(a.static_dir),
        workers: a.workers.unwrap_or(d.workers),
        queue_capacity: a.queue_capacity,
        queue_share: a.queue_share,
        check_jobs: a.check_jobs,
        client_checks: a.client_checks,
        max_body_bytes: a.max_body_bytes,
        max_wait_s: a.max_wait,
        job_wall_time_s: a.job_wall_time,
        check_wall_time_s: a.check_wall_time,
        max_check_rides: a.max_check_rides,
        shutdown_grace_s: a.shutdown_grace,
        drain_s: a.drain,
        header_read_timeout_s: a.header_read_timeout,
        body_read_timeout_s: a.body_read_timeout,
        min_body_rate_bps: a.min_body_rate,
        send_timeout_s: a.send_timeout,
        max_answer_memory_mib: a.max_answer_memory,
        max_connections: a.max_connections,
        max_connections_per_addr: a.max_connections_per_addr,
        max_waiters_per_addr: a.max_waiters_per_addr,
        max_parallel_bodies: a.max_parallel_bodies,
        retention_days: a.retention_days,
        allowed_hosts: a
            .allowed_hosts
            .as_deref()
            .map(slidecheck::service::config::parse_origins)
            .unwrap_or_default(),
        require_keys: a.require_keys,
        ..d
    }
    .with_env();
    match run(config) {
        Ok(()) => Ok(ExitCode::SUCCESS),
        Err(e) if e.exit_code() != 2 => {
            eprintln!("slidecheck serve: {e}");
            Ok(ExitCode::from(e.exit_code()))
        }
        Err(e) => Err(Invalid(e.to_string())),
    }
}

impl super::Deferred for ServeArgs {}
