//! Jobs per second with one instance and with two on one PostgreSQL
//! database, measured in one run (docs/scaling.md), and the embedded SQLite
//! store beside them. `SLIDECHECK_TEST_POSTGRES` names the server's admin
//! URL (`bash .ci/postgres cargo bench --bench instances` starts a
//! throwaway one); each setup gets a fresh database. `SLIDECHECK_BENCH_JOBS`
//! sets the jobs per setup (default 300).
//!
//! Every instance has as many workers as the machine has cores, as a
//! deployment would: two instances on one machine share its cores (and the
//! database's), so the ratio shows the cost of the shared queue, not
//! capacity added. The jobs: family-tube simulations, every one distinct,
//! at the default step (a few ms each, so the queue's own work shows) and
//! ten times finer (the rides dominate).

/// The API tests' servers and shared requests.
#[allow(dead_code)]
#[path = "../tests/api/harness.rs"]
mod harness;
/// The API tests' small HTTP client.
#[allow(dead_code)]
#[path = "../tests/api/http.rs"]
mod http;
/// The test helpers, shared with the benchmarks.
#[path = "../tests/support/mod.rs"]
mod support;

use harness::{Server, family_request};
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Client threads posting at once: enough to keep every worker busy.
const CLIENTS: usize = 8;
/// Rounds through the setups.
const ROUNDS: usize = 2;

/// Jobs per second for `jobs` distinct jobs posted with `?wait` by
/// [`CLIENTS`] clients spread over `addrs`.
fn throughput(addrs: &[SocketAddr], jobs: usize, first: usize, dt_s: Option<f64>) -> f64 {
    let next = Arc::new(AtomicUsize::new(0));
    let start = Instant::now();
    let threads: Vec<_> = (0..CLIENTS)
        .map(|c| {
            let (next, addr) = (next.clone(), addrs[c % addrs.len()]);
            std::thread::spawn(move || {
                let mut done = 0usize;
                loop {
                    let n = next.fetch_add(1, Ordering::Relaxed);
                    if n >= jobs {
                        return done;
                    }
                    let body = family_request(first + n, dt_s);
                    match http::post_json(addr, "/api/v1/simulations?wait=60", &body) {
                        Ok(r) if r.status == 200 && r.json()["status"] == "done" => done += 1,
                        Ok(r) => eprintln!("job {n}: {} {}", r.status, r.text()),
                        Err(e) => eprintln!("job {n}: {e}"),
                    }
                }
            })
        })
        .collect();
    let done: usize = threads.into_iter().map(|t| t.join().unwrap_or(0)).sum();
    assert_eq!(done, jobs, "every job done");
    done as f64 / start.elapsed().as_secs_f64()
}

/// Servers of one setup: `instances` on one fresh database (PostgreSQL),
/// or one SQLite instance (`instances` 0), each with `workers` workers.
fn setup(instances: usize, workers: usize) -> Vec<Server> {
    let tune = move |c: &mut slidecheck::service::Config| {
        c.workers = workers;
        c.queue_capacity = 10_000;
        c.queue_share = 1.0;
    };
    if instances == 0 {
        let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
        let mut c = harness::config(dir.path());
        c.database = None;
        tune(&mut c);
        return vec![Server::start_in(dir, |x| *x = c)];
    }
    let first = Server::start(tune);
    let url = harness::database_for(first.dir.path()).unwrap_or_else(|| panic!("no database"));
    let mut out = vec![first];
    for _ in 1..instances {
        let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
        std::fs::write(dir.path().join("postgres-url"), &url).unwrap_or_else(|e| panic!("{e}"));
        out.push(Server::start_in(dir, tune));
    }
    out
}

fn main() {
    if harness::postgres_admin().is_none() {
        println!(
            "instances benchmark skipped: set SLIDECHECK_TEST_POSTGRES \
             (bash .ci/postgres cargo bench --bench instances)"
        );
        return;
    }
    let jobs: usize = std::env::var("SLIDECHECK_BENCH_JOBS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300);
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    println!(
        "instances benchmark: {cores} cores, {cores} workers per instance, {CLIENTS} clients, \
         {jobs} family-tube jobs per setup"
    );
    // The setups: (name, instances, workers per instance). The last is a
    // control: one instance with as many workers as the two have together.
    let setups = [
        ("SQLite, 1 instance", 0, cores),
        ("PostgreSQL, 1 instance", 1, cores),
        ("PostgreSQL, 2 instances", 2, cores),
        ("PostgreSQL, 1 instance with 2x workers", 1, 2 * cores),
    ];
    for (label, dt_s) in [
        ("default step", None),
        ("dt 0.0002 s (about 10x longer)", Some(0.0002)),
    ] {
        // Two rounds through the setups, the better of each kept, so that a
        // burst of other load on the machine weighs less.
        let mut best = [0.0f64; 4];
        for round in 0..ROUNDS {
            for (i, &(name, instances, workers)) in setups.iter().enumerate() {
                let servers = setup(instances, workers);
                let addrs: Vec<SocketAddr> = servers.iter().map(|s| s.addr).collect();
                // Warm up: connections, page cache, code.
                let first = (round * setups.len() + i) * 1_000_000;
                throughput(&addrs, 8, first + 900_000, dt_s);
                let rate = throughput(&addrs, jobs, first, dt_s);
                println!("{label}: round {round}: {name}: {rate:.1} jobs/s");
                best[i] = best[i].max(rate);
            }
        }
        for (i, (name, ..)) in setups.iter().enumerate() {
            println!("{label}: best: {name}: {:.1} jobs/s", best[i]);
        }
        println!(
            "{label}: two PostgreSQL instances / one = {:.2}; one with 2x workers / one = {:.2}; \
             PostgreSQL / SQLite (one instance) = {:.2}",
            best[2] / best[1],
            best[3] / best[1],
            best[1] / best[0]
        );
    }
}
