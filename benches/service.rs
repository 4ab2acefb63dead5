//! The service through HTTP on this machine: jobs per second for the family
//! example (every job distinct, so none is served from the dedup store), and
//! the latency of reading a finished result while the worker pool is
//! saturated. `cargo bench --bench service`; `SLIDECHECK_BENCH_JOBS` sets the
//! number of jobs (default 200). Shares the tests' client and server harness.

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
}
