//! One adult ride down the family example at default settings: the core's
//! speed target is 5,000x real time on one core (a 15 s ride in at most 3 ms).

use criterion::{Criterion, criterion_group, criterion_main};
use slidecheck::geometry::Design;
use slidecheck::sim::{self, NoObserver, SimOptions};
use std::hint::black_box;

fn family() -> Design {
    Design::from_json_str(include_str!("../examples/designs/family-tube.json"))
        .expect("the family example is valid")
}

fn ride(c: &mut Criterion) {
    let design = family();
    let opts = SimOptions::default();
    let once = sim::run(&design.axis, &opts, &mut NoObserver).expect("the ride runs");
    eprintln!(
        "family tube: {:.2} s ride, {} steps, {:?}",
        once.end_t_s,
        once.steps.len(),
        once.outcome
    );
    c.bench_function("family_tube_adult_ride", |b| {
        b.iter(|| {
            sim::run(black_box(&design.axis), black_box(&opts), &mut NoObserver)
                .expect("the ride runs")
        })
    });
    let rules = slidecheck::safety::RuleSet::en1069();
    c.bench_function("family_tube_adult_simulate_and_judge", |b| {
        b.iter(|| {
            slidecheck::report::simulate(black_box(&design), &opts, &rules, &mut NoObserver)
                .expect("the ride runs")
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50);
    targets = ride
}
criterion_main!(benches);
