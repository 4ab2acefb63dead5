//! The acceptance check's speed (issue 5): the default 27-ride check of the
//! family example (target: at most 0.2 s on 2 cores) and a 1,000-ride random
//! sample (target: at most 5 s). `cargo bench --bench check`.

use criterion::{Criterion, criterion_group, criterion_main};
use serde_json::{Value, json};
use slidecheck::check::{self, CheckRequest};
use slidecheck::sim::NoObserver;
use std::time::Duration;

fn family() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/designs/family-tube.json"
    );
    let text = std::fs::read_to_string(path).expect("the family example");
    serde_json::from_str(&text).expect("valid JSON")
}

fn request(options: Value) -> CheckRequest {
    CheckRequest::from_json(&json!({"design": family(), "options": options}))
        .expect("a valid request")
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
}

criterion_group!(benches, bench);
criterion_main!(benches);
