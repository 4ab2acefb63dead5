//! Service settings: each with its unit and default (README.md, "Limits").

use super::store::StoreLocation;
use std::path::PathBuf;

/// Environment variable holding the bearer token for the write endpoints.
pub const TOKEN_ENV: &str = "SLIDECHECK_API_TOKEN";
/// Environment variable with the CORS origins: `*` or a comma-separated list.
pub const CORS_ENV: &str = "SLIDECHECK_CORS_ORIGINS";

/// Default request body limit (bytes): a 100 000-point CAD centreline fits.
pub const DEFAULT_MAX_BODY_BYTES: usize = 8 * 1024 * 1024;
/// Default number of jobs that may wait for a worker.
pub const DEFAULT_QUEUE_CAPACITY: usize = 256;
/// Default share of the queue's places one client may hold (a fraction): a
/// pipeline alone may queue half the places, and others still find room.
pub const DEFAULT_QUEUE_SHARE: f64 = 0.5;
/// Default number of acceptance checks running at once: their rides take
/// turns at the workers ride by ride, so a running check costs memory for its
/// tally and a parked thread per worker, not a worker.
pub const DEFAULT_CHECK_JOBS: usize = 8;
/// Default number of running checks one client may hold.
pub const DEFAULT_CLIENT_CHECKS: usize = 2;
/// Longest `?wait=S` honoured (s); longer waits are cut to this.
pub const DEFAULT_MAX_WAIT_S: f64 = 60.0;
/// Default wall-clock cap on one job (s); beyond it the job fails.
pub const DEFAULT_JOB_WALL_TIME_S: f64 = 120.0;
/// Default wall-clock cap on one acceptance check (s): a check is up to
/// thousands of rides (a 1,000-ride sample of a family tube takes about 5 s
/// on 2 cores, the 27-ride default well under a second), so it gets its own cap.
pub const DEFAULT_CHECK_WALL_TIME_S: f64 = 300.0;
/// Default cap on the rides of one check (the core's own limit).
pub const DEFAULT_MAX_CHECK_RIDES: usize = crate::check::request::MAX_CASES;
/// Default cap on the simulated time a job may ask for (s), `options.max_time_s`.
pub const DEFAULT_MAX_SIM_TIME_S: f64 = crate::sim::options::MAX_MAX_TIME_S;
/// Default time a client has to send a request's headers (s); also the
/// longest a keep-alive connection may idle between requests.
pub const DEFAULT_HEADER_READ_TIMEOUT_S: f64 = 10.0;
/// Default time a client has to send a whole request body (s), from the end
/// of its headers: 8 MiB in 30 s is about 280 KB/s.
pub const DEFAULT_BODY_READ_TIMEOUT_S: f64 = 30.0;
/// Default least rate a request body must keep after its first 2 s
/// (bytes/s): a body trickling slower is cut with a 408. 8 KiB/s is well
/// below any working link; the whole-body deadline still applies.
pub const DEFAULT_MIN_BODY_RATE_BPS: f64 = 8192.0;
/// Default longest a write to a client may stall, the client reading
/// nothing (s): then the connection is cut and its answer freed.
pub const DEFAULT_SEND_TIMEOUT_S: f64 = 30.0;
/// Default memory budget of large answers being sent (MiB): series,
/// geometries and designs wait for room past it, then get a 503.
pub const DEFAULT_MAX_ANSWER_MEMORY_MIB: usize = 256;
/// Default cap on open connections; at it the quietest connection of the
/// address holding the most is closed to make room (`clients.rs`). The
/// service raises its open-file limit to fit (and lowers this when it cannot).
pub const DEFAULT_MAX_CONNECTIONS: usize = 8192;
/// Default cap on the connections one client address may hold open: well
/// above what a browser (6) or a pipeline's pool uses, far below the total.
/// Past it the address's quietest connection is closed to make room.
/// Behind a reverse proxy every client has the proxy's address: raise it, or
/// set 0 (no bound), and let the proxy bound its clients.
pub const DEFAULT_MAX_CONNECTIONS_PER_ADDR: usize = 64;
/// Default cap on the `?wait` long polls one address may hold at once;
/// beyond it a wait answers at once with the job as it is.
pub const DEFAULT_MAX_WAITERS_PER_ADDR: usize = 16;
/// Default number of request bodies read and parsed at once: each may hold
/// up to the body limit and its parsed JSON (measured: about 120 MiB for an
/// 8 MiB dense point list), so this bounds their memory (4 x 120 MiB).
pub const DEFAULT_MAX_PARALLEL_BODIES: usize = 4;
/// Default retention (days): finished jobs are deleted 30 days after they
/// ended, so that storage stops growing (about 100 KB per simulation, 30 KB
/// per default check, compressed); 0 keeps every job.
pub const DEFAULT_RETENTION_DAYS: f64 = 30.0;
/// Environment variable with the PostgreSQL URL, as `serve --database`.
pub const DATABASE_ENV: &str = "DATABASE_URL";
/// Default lease on a running job (s), on a shared database: renewed every
/// quarter of it, so an instance is taken for dead after 10 s of silence.
pub const DEFAULT_LEASE_S: f64 = 10.0;
/// How long running jobs may take to finish at shutdown (s) before they are
/// stopped and put back in the queue.
pub const DEFAULT_SHUTDOWN_GRACE_S: f64 = 20.0;
/// How long `/readyz` answers 503 after SIGTERM before the service stops
/// taking requests (s): none by default, as a service with no load balancer
/// in front of it has nobody to tell.
pub const DEFAULT_DRAIN_S: f64 = 0.0;
/// The longest drain a configuration may ask for (s).
pub const MAX_DRAIN_S: f64 = 3600.0;

/// Everything `serve` needs.
#[derive(Debug, Clone)]
pub struct Config {
    /// `HOST:PORT` to listen on; port 0 picks a free one.
    pub addr: String,
    /// Directory of the embedded database (unused with `database`).
    pub data_dir: PathBuf,
    /// A PostgreSQL database shared by several instances (`postgres://…`);
    /// `None` = the embedded SQLite store in `data_dir`.
    pub database: Option<String>,
    /// How long a lease on a running job holds without a heartbeat (s), on
    /// a shared database: an instance silent for longer is taken for dead
    /// and its jobs run elsewhere.
    pub lease_s: f64,
    /// Directory of the review page, served at `/` when it has an `index.html`.
    pub static_dir: PathBuf,
    /// Worker threads running jobs (default: the number of cores).
    pub workers: usize,
    /// Jobs that may wait for a worker before submissions get 429.
    pub queue_capacity: usize,
    /// The fraction of `queue_capacity` one client may hold (0 < x <= 1).
    pub queue_share: f64,
    /// Acceptance checks running at once.
    pub check_jobs: usize,
    /// Running checks one client may hold.
    pub client_checks: usize,
    /// Request body limit (bytes); larger bodies get 413.
    pub max_body_bytes: usize,
    /// Cap on `?wait=S` (s).
    pub max_wait_s: f64,
    /// Wall-clock cap per simulation job (s).
    pub job_wall_time_s: f64,
    /// Wall-clock cap per check job (s).
    pub check_wall_time_s: f64,
    /// Most rides one check may ask for.
    pub max_check_rides: usize,
    /// Cap on `options.max_time_s` (s), at most the core's own limit.
    pub max_sim_time_s: f64,
    /// Bound on waiting for running jobs at shutdown (s).
    pub shutdown_grace_s: f64,
    /// After SIGTERM, how long `/readyz` fails while everything else still
    /// answers, before the shutdown begins (s).
    pub drain_s: f64,
    /// Time to send a request's headers, and the longest idle keep-alive (s).
    pub header_read_timeout_s: f64,
    /// Time to send a whole body after the headers (s); else 408.
    pub body_read_timeout_s: f64,
    /// Least rate of a request body after its first 2 s (bytes/s); 0 = any.
    pub min_body_rate_bps: f64,
    /// Longest a write to a client may stall (s).
    pub send_timeout_s: f64,
    /// Memory budget of large answers being sent (MiB).
    pub max_answer_memory_mib: usize,
    /// Connections open at once.
    pub max_connections: usize,
    /// Connections one client address may hold; 0 = no bound.
    pub max_connections_per_addr: usize,
    /// `?wait` long polls one client address may hold; 0 = no bound.
    pub max_waiters_per_addr: usize,
    /// Bodies read and parsed at once; others wait, up to the body timeout.
    pub max_parallel_bodies: usize,
    /// Finished jobs are deleted this many days after they ended; 0 = never.
    pub retention_days: f64,
    /// Bearer token required by the write endpoints; `None` = open.
    pub api_token: Option<String>,
    /// Origins allowed by CORS: empty = no CORS headers, `*` = any.
    pub cors_origins: Vec<String>,
    /// `Host` values answered (`name` or `name:port`); empty = the loopback
    /// names when bound to loopback, else no check; `*` = no check.
    pub allowed_hosts: Vec<String>,
    /// Keys mode even before any key exists (docs/security.md).
    pub require_keys: bool,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            addr: "127.0.0.1:8080".into(),
            data_dir: PathBuf::from("slidecheck-data"),
            database: None,
            lease_s: DEFAULT_LEASE_S,
            static_dir: PathBuf::from("static"),
            workers: std::thread::available_parallelism().map_or(2, |n| n.get()),
            queue_capacity: DEFAULT_QUEUE_CAPACITY,
            queue_share: DEFAULT_QUEUE_SHARE,
            check_jobs: DEFAULT_CHECK_JOBS,
            client_checks: DEFAULT_CLIENT_CHECKS,
            max_body_bytes: DEFAULT_MAX_BODY_BYTES,
            max_wait_s: DEFAULT_MAX_WAIT_S,
            job_wall_time_s: DEFAULT_JOB_WALL_TIME_S,
            check_wall_time_s: DEFAULT_CHECK_WALL_TIME_S,
            max_check_rides: DEFAULT_MAX_CHECK_RIDES,
            max_sim_time_s: DEFAULT_MAX_SIM_TIME_S,
            shutdown_grace_s: DEFAULT_SHUTDOWN_GRACE_S,
            drain_s: DEFAULT_DRAIN_S,
            header_read_timeout_s: DEFAULT_HEADER_READ_TIMEOUT_S,
            body_read_timeout_s: DEFAULT_BODY_READ_TIMEOUT_S,
            min_body_rate_bps: DEFAULT_MIN_BODY_RATE_BPS,
            send_timeout_s: DEFAULT_SEND_TIMEOUT_S,
            max_answer_memory_mib: DEFAULT_MAX_ANSWER_MEMORY_MIB,
            max_connections: DEFAULT_MAX_CONNECTIONS,
            max_connections_per_addr: DEFAULT_MAX_CONNECTIONS_PER_ADDR,
            max_waiters_per_addr: DEFAULT_MAX_WAITERS_PER_ADDR,
            max_parallel_bodies: DEFAULT_MAX_PARALLEL_BODIES,
            retention_days: DEFAULT_RETENTION_DAYS,
            api_token: None,
            cors_origins: Vec::new(),
            allowed_hosts: Vec::new(),
            require_keys: false,
        }
    }
}

impl Config {
    /// Where the job store is: the database when one is given, else the
    /// data directory's SQLite file.
    pub fn store_location(&self) -> StoreLocation {
        StoreLocation::new(self.database.as_deref(), &self.data_dir)
    }

    /// Takes the token and the CORS origins from the environment.
    #[must_use]
    pub fn with_env(mut self) -> Config {
        self.api_token = std::env::var(TOKEN_ENV).ok().filter(|t| !t.is_empty());
        self.cors_origins = std::env::var(CORS_ENV)
            .map(|v| parse_origins(&v))
            .unwrap_or_default();
        self
    }
}

impl Config {
    /// Refuses settings that cannot work, naming the setting.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("max_wait_s", self.max_wait_s),
            ("job_wall_time_s", self.job_wall_time_s),
            ("check_wall_time_s", self.check_wall_time_s),
            ("header_read_timeout_s", self.header_read_timeout_s),
            ("body_read_timeout_s", self.body_read_timeout_s),
            ("send_timeout_s", self.send_timeout_s),
            ("max_sim_time_s", self.max_sim_time_s),
            ("lease_s", self.lease_s),
        ];
        for (name, x) in positive {
            if !(x.is_finite() && x > 0.0) {
                return Err(format!(
                    "{name} must be a positive number of seconds, got {x}"
                ));
            }
        }
        if !(self.shutdown_grace_s.is_finite() && self.shutdown_grace_s >= 0.0) {
            return Err(format!(
                "shutdown_grace_s must be zero or more seconds, got {}",
                self.shutdown_grace_s
            ));
        }
        if !(self.drain_s.is_finite() && (0.0..=MAX_DRAIN_S).contains(&self.drain_s)) {
            return Err(format!(
                "drain_s must be 0 to {MAX_DRAIN_S} seconds, got {}",
                self.drain_s
            ));
        }
        if !(self.queue_share > 0.0 && self.queue_share <= 1.0) {
            return Err(format!(
                "queue_share must be a fraction of the queue above 0 and at most 1, got {}",
                self.queue_share
            ));
        }
        if !(self.min_body_rate_bps.is_finite() && self.min_body_rate_bps >= 0.0) {
            return Err(format!(
                "min_body_rate must be zero (any rate) or more bytes per second, got {}",
                self.min_body_rate_bps
            ));
        }
        if !(self.retention_days.is_finite() && self.retention_days >= 0.0) {
            return Err(format!(
                "retention_days must be zero (keep every job) or more days, got {}",
                self.retention_days
            ));
        }
        if self.workers == 0
            || self.queue_capacity == 0
            || self.max_body_bytes == 0
            || self.max_check_rides == 0
            || self.max_connections == 0
            || self.max_parallel_bodies == 0
            || self.max_answer_memory_mib == 0
            || self.check_jobs == 0
            || self.client_checks == 0
        {
            return Err("workers, queue_capacity, max_body_bytes, max_check_rides, \
                 max_connections, max_parallel_bodies, max_answer_memory_mib, check_jobs \
                 and client_checks must be at least 1"
                .into());
        }
        if self.max_check_rides > DEFAULT_MAX_CHECK_RIDES {
            return Err(format!(
                "max_check_rides must be at most {DEFAULT_MAX_CHECK_RIDES}, got {}",
                self.max_check_rides
            ));
        }
        Ok(())
    }
}

/// `*` or `https://a.example, https://b.example` into a list.
pub fn parse_origins(v: &str) -> Vec<String> {
    v.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(String::from)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_that_cannot_work_are_refused() {
        assert_eq!(Config::default().validate(), Ok(()));
        let bad = [
            Config {
                max_wait_s: -1.0,
                ..Config::default()
            },
            Config {
                job_wall_time_s: f64::NAN,
                ..Config::default()
            },
            Config {
                shutdown_grace_s: f64::INFINITY,
                ..Config::default()
            },
            Config {
                drain_s: -1.0,
                ..Config::default()
            },
            Config {
                drain_s: MAX_DRAIN_S + 1.0,
                ..Config::default()
            },
            Config {
                workers: 0,
                ..Config::default()
            },
        ];
        for c in bad {
            assert!(c.validate().is_err(), "{c:?}");
        }
        assert_eq!(parse_origins(" * , "), ["*"]);
        // The database when one is given, else the data directory's file.
        let c = Config::default();
        assert_eq!(c.store_location(), StoreLocation::Dir(c.data_dir.clone()));
        let url = "postgres://u@h/d".to_string();
        let pg = Config {
            database: Some(url.clone()),
            ..Config::default()
        };
        assert_eq!(pg.store_location(), StoreLocation::Postgres(url));
        let blank = Config {
            database: Some(" ".into()),
            ..Config::default()
        };
        assert_eq!(
            blank.store_location(),
            StoreLocation::Dir(blank.data_dir.clone())
        );
        let bad = Config {
            lease_s: 0.0,
            ..Config::default()
        };
        assert!(bad.validate().unwrap_err().contains("lease_s"));
        assert_eq!(
            parse_origins("https://a.example,https://b.example").len(),
            2
        );
    }
}
