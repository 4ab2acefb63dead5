//! Servers for the tests: in-process on port 0 with their own data directory,
//! or the real binary (for `kill -9`).
//!
//! The store: SQLite in the data directory, or, when `SLIDECHECK_TEST_POSTGRES`
//! holds an admin URL (`bash .ci/postgres cargo test --test api`), a fresh
//! PostgreSQL database per data directory, made there at the first start and
//! named in the directory (`postgres-url`) so that a restart finds it. The
//! whole suite runs against each; the few tests that only mean something on
//! SQLite's files say so ([`sqlite_only`]).

use crate::http::{self, Response};
use crate::support::{command, example_json};
use serde_json::{Value, json};
use slidecheck::service::{Config, Running};
use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

/// The slowest simulation the limits allow, near enough (dt 10 µs: 1.45 M
/// steps, about 0.25 s of one core here; tests that need a job to stay
/// running longer use [`slow_check`]), made distinct by `n` so that
/// deduplication does not merge it with another.
pub fn slow_request(n: u32) -> Value {
    json!({"design": example_json("family-tube"), "options": {"dt_s": 0.00001, "max_time_s": 20,
           "start_speed_mps": 1.0 + f64::from(n) * 1e-3}})
}

/// The family tube example, read once.
#[allow(dead_code)] // used by the benchmarks, which include this file
static FAMILY: std::sync::LazyLock<Value> =
    std::sync::LazyLock::new(|| example_json("family-tube"));

/// A family-tube simulation made distinct by `n` (its push-off speed), at
/// step `dt_s` when given: the benchmarks' jobs, none served from the dedup
/// store.
#[allow(dead_code)] // used by the benchmarks, which include this file
pub fn family_request(n: usize, dt_s: Option<f64>) -> Value {
    let mut options = json!({"start_speed_mps": 1.0 + n as f64 * 1e-6});
    if let Some(dt) = dt_s {
        options["dt_s"] = json!(dt);
    }
    json!({"design": *FAMILY, "options": options})
}

/// A service running in this process, shut down gracefully when dropped.
pub struct Server {
    pub addr: SocketAddr,
    pub dir: tempfile::TempDir,
    running: Option<Running>,
    rt: tokio::runtime::Runtime,
}

/// The environment variable with the PostgreSQL admin URL.
pub const POSTGRES_ENV: &str = "SLIDECHECK_TEST_POSTGRES";

/// The admin URL of the PostgreSQL server the suite runs against, if any.
pub fn postgres_admin() -> Option<String> {
    std::env::var(POSTGRES_ENV).ok().filter(|u| !u.is_empty())
}

/// How long a test waits for work to happen (a job to start, to end, a
/// queue to drain) before it gives up: a wait ends as soon as the event
/// comes, so this only needs to be long enough for a machine many times
/// slower than this one. The workers run at nice 10: beside two busy loops
/// at nice 0 on two cores they get about a tenth of a core. The servers the
/// tests start hold a `?wait=` that long too (the default caps it at 60 s).
pub const EVENTUALLY: Duration = Duration::from_secs(600);

/// A lease short enough that a killed instance's jobs move on quickly (s).
pub const TEST_LEASE_S: f64 = 2.0;

/// The PostgreSQL database of data directory `dir`: made the first time
/// (`t_<pid>_<n>`); `None` when the suite runs on SQLite.
pub fn database_for(dir: &Path) -> Option<String> {
    static N: AtomicU32 = AtomicU32::new(0);
    let admin = postgres_admin()?;
    let file = dir.join("postgres-url");
    if let Ok(url) = std::fs::read_to_string(&file) {
        return Some(url);
    }
    let name = format!(
        "t_{}_{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    );
    let url = slidecheck::service::store::pg::create_database(&admin, &name)
        .unwrap_or_else(|e| panic!("create database {name}: {e}"));
    std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(&file, &url).unwrap_or_else(|e| panic!("{e}"));
    Some(url)
}

/// True, after saying why, when the suite runs on PostgreSQL and the test
/// is about SQLite's own files: the caller returns.
pub fn sqlite_only(why: &str) -> bool {
    let pg = postgres_admin().is_some();
    if pg {
        eprintln!("SQLite only, skipped on PostgreSQL: {why}");
    }
    pg
}

/// The test configuration: a fresh data directory (and its database on
/// PostgreSQL), no static page.
pub fn config(dir: &Path) -> Config {
    let database = database_for(dir);
    Config {
        addr: "127.0.0.1:0".into(),
        data_dir: dir.to_path_buf(),
        static_dir: dir.join("no-static"),
        workers: 2,
        lease_s: if database.is_some() {
            TEST_LEASE_S
        } else {
            Config::default().lease_s
        },
        database,
        max_wait_s: EVENTUALLY.as_secs_f64(),
        ..Config::default()
    }
}

/// The keys of the store of data directory `dir`, as `slidecheck keys` opens them.
pub fn key_book(dir: &Path) -> slidecheck::service::keys::KeyBook {
    slidecheck::service::keys::KeyBook::open_at(&config(dir).store_location())
        .unwrap_or_else(|e| panic!("key book: {e}"))
}

impl Server {
    /// Starts with `tune` applied to the test configuration.
    pub fn start(tune: impl FnOnce(&mut Config)) -> Server {
        let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("temp dir: {e}"));
        Server::start_in(dir, tune)
    }

    /// Starts on an existing data directory (a restart).
    pub fn start_in(dir: tempfile::TempDir, tune: impl FnOnce(&mut Config)) -> Server {
        let mut c = config(dir.path());
        tune(&mut c);
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .unwrap_or_else(|e| panic!("runtime: {e}"));
        let running = rt
            .block_on(slidecheck::service::start(c))
            .unwrap_or_else(|e| panic!("start: {e}"));
        Server {
            addr: running.addr,
            dir,
            running: Some(running),
            rt,
        }
    }

    /// Graceful shutdown; returns the data directory for a restart.
    pub fn stop(mut self) -> tempfile::TempDir {
        if let Some(r) = self.running.take() {
            self.rt.block_on(r.shutdown());
        }
        let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("temp dir: {e}"));
        std::mem::replace(&mut self.dir, dir)
    }

    pub fn get(&self, path: &str) -> Response {
        http::get(self.addr, path).unwrap_or_else(|e| panic!("GET {path}: {e}"))
    }

    pub fn post(&self, path: &str, body: &Value) -> Response {
        http::post_json(self.addr, path, body).unwrap_or_else(|e| panic!("POST {path}: {e}"))
    }

    pub fn send(
        &self,
        method: &str,
        path: &str,
        headers: &[(&str, &str)],
        body: Option<&[u8]>,
    ) -> Response {
        http::request(self.addr, method, path, headers, body)
            .unwrap_or_else(|e| panic!("{method} {path}: {e}"))
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Some(r) = self.running.take() {
            self.rt.block_on(r.shutdown());
        }
        // The database goes with the data directory naming it.
        if let (Some(admin), Ok(url)) = (
            postgres_admin(),
            std::fs::read_to_string(self.dir.path().join("postgres-url")),
        ) && let Some(name) = url.rsplit('/').next()
        {
            let _ = slidecheck::service::store::pg::drop_database(&admin, name);
        }
    }
}

/// A simulation of the longest real slide of `examples/real` (a 100 s ride)
/// sampled at every 2 ms step, waited for: its series is several MB (9 MB of
/// JSON). Its id.
pub fn big_series_job(s: &Server) -> String {
    let design: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/real/escape-longest.json"
        ))
        .unwrap_or_else(|e| panic!("{e}")),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let body = json!({"design": design,
        "options": {"sample_interval_s": 0.002, "max_time_s": 100}});
    let r = s.post("/api/v1/simulations?wait=600", &body);
    assert_eq!(r.status, 200, "{}", r.text());
    id_of(&r)
}

/// The id of a job answer.
pub fn id_of(r: &Response) -> String {
    r.json()["id"].as_str().unwrap_or_default().to_string()
}

/// The `key` string of each object in the array `list`, in order (none when
/// `list` is not an array): the ids of a job list, the fields of a problem.
pub fn strings(list: &Value, key: &str) -> Vec<String> {
    list.as_array()
        .map(|a| {
            a.iter()
                .filter_map(|x| x[key].as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

/// A check that takes several seconds (a 3,000-ride sample of the short
/// family tube, each ride a few ms, so a cancel acts within milliseconds),
/// made distinct by `n`.
pub fn slow_check(n: u32) -> Value {
    check_sample(n, 3000)
}

/// A check of a `count`-ride sample of the short family tube, seed `n`.
pub fn check_sample(n: u32, count: u32) -> Value {
    json!({"design": example_json("family-short"), "options": {"sample": {"count": count, "seed": n}}})
}

/// Polls `GET /api/v1/simulations/{id}` until `done(status)` or `limit` passes.
pub fn poll_until(
    addr: SocketAddr,
    id: &str,
    limit: Duration,
    done: impl Fn(&str) -> bool,
) -> Value {
    poll_job(addr, &format!("/api/v1/simulations/{id}"), limit, done)
}

/// Polls a job's path until `done(status)` or `limit` passes.
pub fn poll_job(
    addr: SocketAddr,
    path: &str,
    limit: Duration,
    done: impl Fn(&str) -> bool,
) -> Value {
    poll_doc(addr, path, limit, |doc| {
        done(doc["status"].as_str().unwrap_or_default())
    })
}

/// Polls the job document at `path` until `done` holds for it (or `limit`
/// passes); the document it held for, so that what a test asserts on is
/// what met the condition, not a later or earlier read.
pub fn poll_doc(
    addr: SocketAddr,
    path: &str,
    limit: Duration,
    done: impl Fn(&Value) -> bool,
) -> Value {
    let start = Instant::now();
    loop {
        let r = http::get(addr, path).unwrap_or_else(|e| panic!("poll: {e}"));
        let doc = r.json();
        if done(&doc) || start.elapsed() > limit {
            return doc;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// `slidecheck serve` on port 0 with the data directory `dir` (and its
/// database on PostgreSQL), logging warnings only.
fn serve(dir: &Path) -> Command {
    let mut c = command(&["serve", "--addr", "127.0.0.1:0", "--data"]);
    c.arg(dir)
        .arg("--max-wait")
        .arg(EVENTUALLY.as_secs().to_string())
        .env("RUST_LOG", "warn");
    if let Some(url) = database_for(dir) {
        c.arg("--database")
            .arg(url)
            .arg("--lease-time")
            .arg(TEST_LEASE_S.to_string());
    }
    c
}

/// The real binary serving `dir`, its address read from its first line.
pub struct Binary {
    pub child: Child,
    pub addr: SocketAddr,
}

impl Binary {
    pub fn start(dir: &Path, extra: &[&str]) -> Binary {
        let mut child = serve(dir)
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| panic!("spawn: {e}"));
        let out = child.stdout.take().unwrap_or_else(|| panic!("no stdout"));
        let mut line = String::new();
        BufReader::new(out)
            .read_line(&mut line)
            .unwrap_or_else(|e| panic!("read: {e}"));
        let addr = line
            .trim()
            .strip_prefix("listening on http://")
            .and_then(|a| a.parse().ok())
            .unwrap_or_else(|| panic!("first line was {line:?}"));
        Binary { child, addr }
    }

    /// `kill -9`.
    pub fn kill9(mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// The process's peak resident memory so far (VmHWM), in KiB.
    pub fn peak_rss_kib(&self) -> u64 {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id()))
            .unwrap_or_default();
        status
            .lines()
            .find_map(|l| l.strip_prefix("VmHWM:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
            .unwrap_or(0)
    }
}

/// Runs `slidecheck serve` on `dir` expecting it to refuse to start: its
/// exit code and standard error (it is killed, and the test fails, if it
/// starts listening instead).
pub fn serve_refused(dir: &Path) -> (Option<i32>, String) {
    let mut child = serve(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("spawn: {e}"));
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap_or_else(|e| panic!("{e}")) {
            break s;
        }
        if start.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("slidecheck serve started on {}", dir.display());
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut err = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = std::io::Read::read_to_string(&mut e, &mut err);
    }
    (status.code(), err)
}

impl Drop for Binary {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
