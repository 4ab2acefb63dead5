//! Starting the service, running it until a signal, and shutting down
//! gracefully: stop accepting, let running jobs finish within a bound, leave
//! the rest queued for the next start.

use super::answer::Answers;
use super::clients::{ClientLimits, Clients};
use super::config::Config;
use super::jobs::Jobs;
use super::listen::{self, ConnLimits};
use super::metrics::Metrics;
use super::retention;
use super::routes::{self, AppState};
use super::store::{Store, StoreError};
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::watch;

/// Why the service could not start.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error("configuration: {0}")]
    Config(String),
    #[error("storage: {0}")]
    Store(#[from] StoreError),
    #[error("{0}")]
    Jobs(#[from] super::jobs::StartError),
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        addr: String,
        source: std::io::Error,
    },
    #[error("cannot start the async runtime: {0}")]
    Runtime(std::io::Error),
}

impl ServeError {
    /// The exit status of `slidecheck serve` for this error: 3 when the
    /// database file is damaged, 2 for anything else that stops a start
    /// (settings, address, a data directory in use).
    pub fn exit_code(&self) -> u8 {
        let damaged = match self {
            ServeError::Store(e) => e.is_damaged(),
            ServeError::Jobs(super::jobs::StartError::Store(e)) => e.is_damaged(),
            _ => false,
        };
        if damaged { 3 } else { 2 }
    }
}

/// A started service (tests and benchmarks start one on port 0).
pub struct Running {
    /// The address actually bound.
    pub addr: SocketAddr,
    stop: watch::Sender<bool>,
    draining: watch::Sender<bool>,
    server: tokio::task::JoinHandle<()>,
    jobs: Arc<Jobs>,
    grace: Duration,
    drain: Duration,
}

/// Connections the kernel completes and queues for the accept loop (capped
/// by `net.core.somaxconn`). Tokio's default of 1,024 fills under a flood of
/// connections arriving faster than they are accepted; past it the kernel
/// drops new clients' handshakes, and they retry only after a second.
const LISTEN_BACKLOG: u32 = 4096;

/// Listens on `addr` (the first address it names) with [`LISTEN_BACKLOG`],
/// the address reusable at once after a restart as tokio's own `bind` does.
async fn bind(addr: &str) -> std::io::Result<tokio::net::TcpListener> {
    let mut last = None;
    for a in tokio::net::lookup_host(addr).await? {
        let socket = if a.is_ipv4() {
            tokio::net::TcpSocket::new_v4()?
        } else {
            tokio::net::TcpSocket::new_v6()?
        };
        #[cfg(unix)]
        socket.set_reuseaddr(true)?;
        match socket.bind(a).and_then(|()| socket.listen(LISTEN_BACKLOG)) {
            Ok(l) => return Ok(l),
            Err(e) => last = Some(e),
        }
    }
    Err(last.unwrap_or_else(|| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the address names no host to listen on",
        )
    }))
}

/// Descriptors kept free of connections: the database, its readers, logs.
const SPARE_FILES: u64 = 128;

/// Raises the soft open-file limit to the hard one, so that `wanted`
/// connections fit; returns the connections that do (fewer than `wanted`,
/// with a warning, when even the hard limit is too low).
fn fit_open_files(wanted: usize) -> usize {
    #[cfg(unix)]
    {
        let mut lim = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        // SAFETY: getrlimit and setrlimit on a struct this function owns.
        unsafe {
            if libc::getrlimit(libc::RLIMIT_NOFILE, &mut lim) != 0 {
                return wanted;
            }
            let need = wanted as u64 + SPARE_FILES;
            if lim.rlim_cur < need && lim.rlim_cur < lim.rlim_max {
                let raised = libc::rlimit {
                    rlim_cur: need.min(lim.rlim_max),
                    rlim_max: lim.rlim_max,
                };
                if libc::setrlimit(libc::RLIMIT_NOFILE, &raised) == 0 {
                    lim.rlim_cur = raised.rlim_cur;
                }
            }
        }
        let fits = lim.rlim_cur.saturating_sub(SPARE_FILES).max(1) as usize;
        if fits < wanted {
            tracing::warn!(
                wanted,
                fits,
                "the open-file limit ({}) holds fewer connections than --max-connections",
                lim.rlim_cur
            );
            return fits;
        }
    }
    wanted
}

/// Says in the log what is open: a service on a non-loopback address with
/// no token and no keys lets anyone on the network submit and read all jobs.
fn warn_if_open(
    config: &Config,
    has_keys: bool,
    addr: SocketAddr,
    hosts: Option<&super::hosts::AllowedHosts>,
) {
    let keys = config.require_keys || has_keys;
    if !addr.ip().is_loopback() && !keys {
        if config.api_token.is_none() {
            tracing::warn!(
                %addr,
                "open mode on a non-loopback address: anyone who can reach it may submit, list \
                 and read every job; create keys with `slidecheck keys create` (docs/security.md)"
            );
        } else {
            tracing::warn!(
                %addr,
                "the API token guards writes only: anyone who can reach this address may list \
                 and read every job; create keys with `slidecheck keys create` (docs/security.md)"
            );
        }
    }
    match hosts {
        Some(h) => tracing::info!(hosts = %h.names().join(","), "Host allowlist"),
        None => tracing::info!("no Host allowlist (--allowed-hosts)"),
    }
}

/// Opens storage, re-queues unfinished jobs, starts the workers and listens.
pub async fn start(config: Config) -> Result<Running, ServeError> {
    config.validate().map_err(ServeError::Config)?;
    let metrics = Arc::new(Metrics::default());
    // Opening the store and recovering its jobs are blocking calls.
    let (c, m) = (config.clone(), metrics.clone());
    let (jobs, has_keys) = tokio::task::spawn_blocking(move || {
        let lease = Duration::from_secs_f64(c.lease_s);
        let store = Store::open(&c.store_location(), lease)?;
        let has_keys = store.has_keys().unwrap_or(false);
        Ok::<_, ServeError>((Arc::new(Jobs::start(store, &c, m)?), has_keys))
    })
    .await
    .map_err(|e| ServeError::Runtime(std::io::Error::other(e)))??;
    let listener = bind(&config.addr)
        .await
        .map_err(|source| ServeError::Bind {
            addr: config.addr.clone(),
            source,
        })?;
    let addr = listener.local_addr().map_err(|source| ServeError::Bind {
        addr: config.addr.clone(),
        source,
    })?;
    let (stop, stopping) = watch::channel(false);
    let (draining_tx, draining) = watch::channel(false);
    let grace = Duration::from_secs_f64(config.shutdown_grace_s.max(0.0));
    let drain = Duration::from_secs_f64(config.drain_s.max(0.0));
    let clients = Clients::new(ClientLimits {
        connections_per_addr: config.max_connections_per_addr,
        waiters_per_addr: config.max_waiters_per_addr,
    });
    let max_connections = fit_open_files(config.max_connections);
    let config_answer_mib = config.max_answer_memory_mib;
    let hosts = super::hosts::AllowedHosts::resolve(&config.allowed_hosts, addr).map(Arc::new);
    warn_if_open(&config, has_keys, addr, hosts.as_deref());
    let state = AppState {
        keys_mode: Arc::new(super::auth::KeysMode::new(config.require_keys)),
        hosts,
        jobs: jobs.clone(),
        config: Arc::new(config),
        metrics,
        clients: clients.clone(),
        answers: Answers::new(config_answer_mib, Duration::from_secs(10)),
        stopping: stopping.clone(),
        draining,
    };
    let limits = ConnLimits {
        header_read_timeout: Duration::from_secs_f64(state.config.header_read_timeout_s),
        max_connections,
        send_timeout: Duration::from_secs_f64(state.config.send_timeout_s),
    };
    tokio::spawn(retention::run(
        jobs.clone(),
        state.config.retention_days,
        stopping.clone(),
    ));
    let app = routes::router(state);
    let server = tokio::spawn(listen::run(listener, app, limits, clients, stopping));
    tracing::info!(%addr, "listening");
    Ok(Running {
        addr,
        stop,
        draining: draining_tx,
        server,
        jobs,
        grace,
        drain,
    })
}

impl Running {
    /// The drain before a shutdown: `/readyz` answers 503 `draining` from
    /// now on, every other route as before, for the configured drain time
    /// or until `cut` resolves (a second signal), whichever comes first.
    pub async fn drain(&self, cut: impl std::future::Future<Output = ()>) {
        let _ = self.draining.send(true);
        if self.drain.is_zero() {
            return;
        }
        tracing::info!(
            drain_s = self.drain.as_secs_f64(),
            "draining: /readyz answers 503, requests are still served"
        );
        tokio::select! {
            _ = tokio::time::sleep(self.drain) => {}
            _ = cut => tracing::info!("a second signal: the drain ends early"),
        }
    }

    /// Graceful shutdown; returns when the workers have ended.
    pub async fn shutdown(self) {
        tracing::info!("shutting down: no new requests, running jobs may finish");
        let _ = self.stop.send(true);
        if self.server.await.is_err() {
            tracing::error!("the server task panicked");
        }
        let jobs = self.jobs.clone();
        let grace = self.grace;
        if tokio::task::spawn_blocking(move || jobs.shutdown(grace))
            .await
            .is_err()
        {
            tracing::error!("the job shutdown panicked");
        }
        tracing::info!("stopped");
    }
}

/// Ctrl-c and SIGTERM, caught from when this is made: made before the
/// service says it listens, so that a signal sent as soon as it does is
/// caught, not the default end of the process.
struct Signals {
    #[cfg(unix)]
    term: Option<tokio::signal::unix::Signal>,
    #[cfg(unix)]
    int: Option<tokio::signal::unix::Signal>,
}

impl Signals {
    fn new() -> Signals {
        #[cfg(unix)]
        {
            use tokio::signal::unix::{SignalKind, signal};
            Signals {
                term: signal(SignalKind::terminate()).ok(),
                int: signal(SignalKind::interrupt()).ok(),
            }
        }
        #[cfg(not(unix))]
        Signals {}
    }

    /// Resolves on the next ctrl-c or SIGTERM.
    async fn next(&mut self) {
        #[cfg(unix)]
        {
            async fn on(s: &mut Option<tokio::signal::unix::Signal>) {
                match s {
                    Some(s) => {
                        s.recv().await;
                    }
                    None => std::future::pending::<()>().await,
                }
            }
            tokio::select! {
                _ = on(&mut self.term) => {},
                _ = on(&mut self.int) => {},
            }
        }
        #[cfg(not(unix))]
        if tokio::signal::ctrl_c().await.is_err() {
            std::future::pending::<()>().await;
        }
    }
}

/// glibc's allocator keeps one arena per thread that allocates at once (up
/// to 8 per core) and rarely gives their memory back: the parsed JSON of a
/// large body, freed, stays resident in whichever arena parsed it. A few
/// arenas keep the peak near the body slots' bound (docs/benchmarks.md,
/// "Memory of the service").
const MALLOC_ARENAS: i32 = 4;

fn limit_malloc_arenas() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets an allocator parameter; called before the
    // runtime starts its threads.
    unsafe {
        if libc::mallopt(libc::M_ARENA_MAX, MALLOC_ARENAS) != 1 {
            tracing::debug!("could not limit the allocator's arenas");
        }
    }
}

/// Threads for blocking work (storage, parsing) in `serve`'s runtime.
const MAX_BLOCKING_THREADS: usize = 64;

/// `json` here makes the logs one JSON object per line.
pub const LOG_FORMAT_ENV: &str = "SLIDECHECK_LOG_FORMAT";

/// `slidecheck serve`: logs to stderr (`RUST_LOG`, default `info`), prints
/// `listening on http://ADDR` on stdout, runs until ctrl-c or SIGTERM.
pub fn serve(config: Config) -> Result<(), ServeError> {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let logs = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()));
    // One JSON object per line for log collectors, when asked.
    let _ = if std::env::var(LOG_FORMAT_ENV).is_ok_and(|v| v == "json") {
        logs.json().try_init()
    } else {
        logs.try_init()
    };
    if config.static_dir.join("index.html").is_file() {
        tracing::info!(dir = %config.static_dir.display(), "review page");
    } else {
        tracing::warn!(
            dir = %config.static_dir.display(),
            "no review page here (no index.html): / answers a note, the API works; \
             start with --static-dir DIR (or SLIDECHECK_STATIC_DIR) naming the repository's static folder"
        );
    }
    limit_malloc_arenas();
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        // Storage calls run here; a burst of requests must not start hundreds
        // of threads.
        .max_blocking_threads(MAX_BLOCKING_THREADS)
        .build()
        .map_err(ServeError::Runtime)?;
    rt.block_on(async {
        let mut signals = Signals::new();
        let running = start(config).await?;
        println!("listening on http://{}", running.addr);
        use std::io::Write;
        let _ = std::io::stdout().flush();
        signals.next().await;
        running.drain(signals.next()).await;
        running.shutdown().await;
        Ok(())
    })
}
