//! The service through HTTP on this machine: jobs per second for the family
//! example (every job distinct, so none is served from the dedup store), and
//! the latency of reading a finished result while the worker pool is
//! saturated; and what a submission refused for its client's share of the
//! queue costs the service (the real binary, its request threads' CPU time).
//! `cargo bench --bench service`; `SLIDECHECK_BENCH_JOBS` sets the number of
//! jobs (default 200), `SLIDECHECK_BENCH_BIN` another binary to measure the
//! refusals of (an older build, say). Shares the tests' client and server
//! harness.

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

use harness::{Server, family_request, id_of};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};
use support::example_json;

/// Client threads posting at once: enough to keep every worker busy.
const CLIENTS: usize = 8;
/// Reads timed under saturation.
const READS: usize = 400;

fn percentile(sorted_s: &[f64], p: f64) -> f64 {
    let i = ((sorted_s.len() as f64 - 1.0) * p).round() as usize;
    sorted_s[i.min(sorted_s.len() - 1)]
}

fn main() {
    let jobs: usize = std::env::var("SLIDECHECK_BENCH_JOBS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200);
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let s = Arc::new(Server::start(|c| {
        c.workers = cores;
        c.queue_capacity = 10_000;
    }));
    println!("service benchmark: {cores} workers, {CLIENTS} clients, {jobs} family-tube jobs");

    // Warm up: storage, page cache, code.
    for n in 0..4 {
        s.post(
            "/api/v1/simulations?wait=60",
            &family_request(1_000_000 + n, None),
        );
    }

    // The stored documents' codec, on a family-tube series as stored: the
    // gzip level 6 rows were written with before, and the zstd level 1
    // written now (time per pack, best of 20, and the bytes kept).
    let warm = s.post(
        "/api/v1/simulations?wait=60",
        &family_request(1_500_000, None),
    );
    let series = s
        .get(&format!("/api/v1/simulations/{}/series", id_of(&warm)))
        .body;
    let best = |f: &dyn Fn() -> usize| {
        let mut t_best = f64::MAX;
        let mut size = 0;
        for _ in 0..20 {
            let t = Instant::now();
            size = f();
            t_best = t_best.min(t.elapsed().as_secs_f64());
        }
        (t_best * 1e3, size)
    };
    let (gz_ms, gz_bytes) = best(&|| {
        use std::io::Write;
        let mut z = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::new(6));
        let _ = z.write_all(&series);
        z.finish().map_or(0, |b| b.len())
    });
    let (zs_ms, zs_bytes) = best(&|| zstd::bulk::compress(&series, 1).map_or(0, |b| b.len()));
    println!(
        "codec on a {} byte series: gzip 6 {gz_ms:.2} ms, {gz_bytes} bytes; zstd 1 {zs_ms:.2} ms, {zs_bytes} bytes",
        series.len()
    );

    // Throughput: each client posts with ?wait and takes the next job.
    let next = Arc::new(AtomicUsize::new(0));
    let start = Instant::now();
    let threads: Vec<_> = (0..CLIENTS)
        .map(|_| {
            let (s, next) = (s.clone(), next.clone());
            std::thread::spawn(move || {
                let mut done = 0usize;
                loop {
                    let n = next.fetch_add(1, Ordering::Relaxed);
                    if n >= jobs {
                        return done;
                    }
                    let r = s.post("/api/v1/simulations?wait=60", &family_request(n, None));
                    if r.status == 200 && r.json()["status"] == "done" {
                        done += 1;
                    }
                }
            })
        })
        .collect();
    let done: usize = threads.into_iter().map(|t| t.join().unwrap_or(0)).sum();
    let wall_s = start.elapsed().as_secs_f64();
    println!(
        "throughput: {done}/{jobs} done in {wall_s:.2} s = {:.1} jobs/s ({:.1} ms per job per worker)",
        done as f64 / wall_s,
        wall_s * 1e3 * cores as f64 / done.max(1) as f64
    );

    // The same rides without HTTP or storage, on as many threads: the floor.
    let design = slidecheck::geometry::Design::from_json(&example_json("family-tube"))
        .unwrap_or_else(|e| panic!("{e}"));
    let design = Arc::new(design);
    let next = Arc::new(AtomicUsize::new(0));
    let start = Instant::now();
    let threads: Vec<_> = (0..cores)
        .map(|_| {
            let (design, next) = (design.clone(), next.clone());
            std::thread::spawn(move || {
                let options = slidecheck::ride::RideOptions::new(Default::default());
                while next.fetch_add(1, Ordering::Relaxed) < jobs {
                    let r =
                        slidecheck::ride::run(&design, &options, &mut slidecheck::sim::NoObserver);
                    assert!(r.is_ok());
                }
            })
        })
        .collect();
    for t in threads {
        let _ = t.join();
    }
    let core_s = start.elapsed().as_secs_f64();
    println!(
        "core alone: {jobs} rides on {cores} threads in {core_s:.2} s = {:.1} rides/s",
        jobs as f64 / core_s
    );

    // Latency of reading a result while every worker is busy: a backlog of
    // jobs ten times finer in dt (about ten times longer each).
    let probe = s.post(
        "/api/v1/simulations?wait=60",
        &family_request(2_000_000, None),
    );
    let path = format!("/api/v1/simulations/{}", id_of(&probe));
    let backlog: Vec<String> = (0..(cores * 20))
        .map(|n| {
            id_of(&s.post(
                "/api/v1/simulations",
                &family_request(3_000_000 + n, Some(0.0002)),
            ))
        })
        .collect();
    std::thread::sleep(Duration::from_millis(200));
    let busy = s.get("/healthz").json()["workers_busy"]
        .as_u64()
        .unwrap_or(0);
    let mut lat_s: Vec<f64> = (0..READS)
        .map(|_| {
            let t = Instant::now();
            let r = s.get(&path);
            assert_eq!(r.status, 200);
            t.elapsed().as_secs_f64()
        })
        .collect();
    let still_busy = s.get("/healthz").json()["workers_busy"]
        .as_u64()
        .unwrap_or(0);
    lat_s.sort_by(f64::total_cmp);
    println!(
        "read latency with {busy}/{cores} workers busy before and {still_busy} after ({READS} reads of a done job with its result): \
         p50 {:.2} ms, p95 {:.2} ms, p99 {:.2} ms, max {:.2} ms",
        percentile(&lat_s, 0.5) * 1e3,
        percentile(&lat_s, 0.95) * 1e3,
        percentile(&lat_s, 0.99) * 1e3,
        lat_s[lat_s.len() - 1] * 1e3
    );
    for id in backlog {
        s.send("DELETE", &format!("/api/v1/simulations/{id}"), &[], None);
    }
    drop(s);
    refusals(wall_s * 1e3 * cores as f64 / done.max(1) as f64);
}

/// CPU time (s) of the request side of the service `pid`: its main thread
/// and tokio's threads (the async workers and the blocking pool, where
/// bodies are parsed and storage is called), not the job threads nor
/// rayon's, which ride.
fn request_cpu_s(pid: u32) -> f64 {
    let ticks = 100.0; // USER_HZ on Linux
    let mut total = 0u64;
    for task in std::fs::read_dir(format!("/proc/{pid}/task"))
        .into_iter()
        .flatten()
        .flatten()
    {
        let stat = std::fs::read_to_string(task.path().join("stat")).unwrap_or_default();
        // `tid (comm) state ...`: comm may hold spaces, so split at the last ')'.
        let Some((head, rest)) = stat.rsplit_once(')') else {
            continue;
        };
        let (tid, comm) = head.split_once(" (").unwrap_or(("", ""));
        if !(comm.starts_with("tokio") || tid == pid.to_string()) {
            continue;
        }
        let f: Vec<&str> = rest.split_whitespace().collect();
        // utime and stime are fields 14 and 15 of stat, 12 and 13 after comm.
        let field = |i: usize| f.get(i).and_then(|v| v.parse::<u64>().ok()).unwrap_or(0);
        total += field(11) + field(12);
    }
    total as f64 / ticks
}

/// A client holding its share of the queue (a long check running, four
/// more waiting) posts `REFUSED` distinct rides, each
/// answered 429: the CPU time the service's request threads spend on them,
/// per refusal, against `ride_cpu_ms`, a whole job's.
fn refusals(ride_cpu_ms: f64) {
    const REFUSED: usize = 2000;
    let bin = std::env::var("SLIDECHECK_BENCH_BIN")
        .unwrap_or_else(|_| env!("CARGO_BIN_EXE_slidecheck").to_string());
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let mut child = std::process::Command::new(&bin)
        .args(["serve", "--addr", "127.0.0.1:0", "--workers", "1"])
        .args(["--check-jobs", "1", "--client-checks", "1"])
        .args(["--queue-capacity", "64", "--queue-share", "0.0625"])
        .arg("--data")
        .arg(dir.path())
        .env("RUST_LOG", "error")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("{bin}: {e}"));
    let mut line = String::new();
    if let Some(out) = child.stdout.take() {
        let _ = std::io::BufRead::read_line(&mut std::io::BufReader::new(out), &mut line);
    }
    let addr: std::net::SocketAddr = line
        .trim()
        .strip_prefix("listening on http://")
        .and_then(|a| a.parse().ok())
        .unwrap_or_else(|| panic!("first line was {line:?}"));
    let post = |path: &str, body: &serde_json::Value| {
        http::request_from(2, addr, "POST", path, Some(body)).unwrap_or_else(|e| panic!("{e}"))
    };
    // One check of 10,000 rides running (tens of seconds), four waiting:
    // the client's share.
    let held: Vec<u16> = (0..5)
        .map(|n| post("/api/v1/checks", &harness::check_sample(n, 10_000)).status)
        .collect();
    assert_eq!(held, [202; 5], "the share filled");
    let before = request_cpu_s(child.id());
    let start = Instant::now();
    let mut refused = 0;
    for n in 0..REFUSED {
        let r = post("/api/v1/simulations", &family_request(5_000_000 + n, None));
        if r.status == 429 {
            refused += 1;
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    let cpu_s = request_cpu_s(child.id()) - before;
    let _ = child.kill();
    let _ = child.wait();
    assert_eq!(refused, REFUSED, "every submission past the share refused");
    println!(
        "refusals: {refused} submissions past the client's share in {wall_s:.2} s; the request \
         threads' CPU {:.1} us per refusal = {:.1} % of a ride job's {ride_cpu_ms:.2} ms",
        cpu_s * 1e6 / refused as f64,
        cpu_s * 1e3 / refused as f64 / ride_cpu_ms * 100.0
    );
}
