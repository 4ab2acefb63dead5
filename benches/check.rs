//! The acceptance check's speed: the default 27-ride check of the family
//! example (target: at most 25 ms on 2 cores), a 1,000-ride random sample,
//! and a 10,000-ride one (target: at most 5 s; timed three times, the best
//! and the worst printed, criterion's ten samples being minutes).
//! `cargo bench --bench check`.

/// The test helpers, shared with the benchmarks.
#[path = "../tests/support/mod.rs"]
mod support;

use criterion::{Criterion, criterion_group, criterion_main};
use serde_json::{Value, json};
use slidecheck::check::{self, CheckRequest};
use slidecheck::sim::NoObserver;
use std::time::Duration;

fn request(options: Value) -> CheckRequest {
    support::check_request(support::example_json("family-tube"), options)
}

fn bench(c: &mut Criterion) {
    let default = request(Value::Null);
    let mut g = c.benchmark_group("check");
    g.sample_size(20).measurement_time(Duration::from_secs(10));
    g.bench_function("family_tube_default_27", |b| {
        b.iter(|| check::run(&default, &mut NoObserver).expect("the check runs"))
    });
    let sample = request(json!({"sample": {"count": 1000, "seed": 1}}));
    g.sample_size(10).measurement_time(Duration::from_secs(60));
    g.bench_function("family_tube_sample_1000", |b| {
        b.iter(|| check::run(&sample, &mut NoObserver).expect("the check runs"))
    });
    g.finish();
    let big = request(json!({"sample": {"count": 10000, "seed": 1}}));
    let times: Vec<f64> = (0..3)
        .map(|_| {
            let t = std::time::Instant::now();
            check::run(&big, &mut NoObserver).expect("the check runs");
            t.elapsed().as_secs_f64()
        })
        .collect();
    let best = times.iter().copied().fold(f64::MAX, f64::min);
    let worst = times.iter().copied().fold(0.0, f64::max);
    println!(
        "check/family_tube_sample_10000: best {best:.2} s, worst {worst:.2} s of 3, on {} threads",
        rayon::current_num_threads()
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
