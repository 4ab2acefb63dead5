//! One adult ride down the family example at default settings, in the full
//! model (the default) and in the seed's: the core's speed target is 5,000x
//! real time on one core (a 15 s ride in at most 3 ms) in either.
//!
//! The full model's water profile depends on the axis alone and is shared by
//! every ride on it (`Water::along`): the rides below after the first reuse
//! it, as a check's, a calibration's and a population's rides do. The first
//! ride of an axis works it out: `first ride of the axis` rides a fresh copy
//! of the axis each time and prices that.

/// The test helpers, shared with the benchmarks.
#[path = "../tests/support/mod.rs"]
mod support;

use criterion::{Criterion, criterion_group, criterion_main};
use slidecheck::sim::options::Model;
use slidecheck::sim::{self, NoObserver, SimOptions};
use std::hint::black_box;

fn ride(c: &mut Criterion) {
    for model in [Model::Full, Model::Seed] {
        one_model(c, model);
    }
}

fn one_model(c: &mut Criterion, model: Model) {
    let design = support::example("family-tube");
    let opts = SimOptions {
        model,
        ..SimOptions::default()
    };
    let m = model.as_str();
    let once = sim::run(&design.axis, &opts, &mut NoObserver).expect("the ride runs");
    eprintln!(
        "family tube, {m} model: {:.2} s ride, {} steps, {:?}",
        once.end_t_s,
        once.steps.len(),
        once.outcome
    );
    // Wall time below is what criterion reports; on a shared machine the
    // thread's own CPU time is the steadier figure, so it is printed too:
    // 20 batches of 25 rides, the median batch and the best.
    let mut per_ride: Vec<f64> = (0..20)
        .map(|_| {
            let t0 = thread_cpu_s();
            for _ in 0..25 {
                black_box(sim::run(&design.axis, &opts, &mut NoObserver).expect("the ride runs"));
            }
            (thread_cpu_s() - t0) / 25.0
        })
        .collect();
    per_ride.sort_by(f64::total_cmp);
    for (what, t) in [("median", per_ride[10]), ("best", per_ride[0])] {
        eprintln!(
            "family tube, {m} model, {what} batch: {:.3} ms CPU per ride = {:.0}x real time on one core (target 5,000x: {:.3} ms)",
            t * 1e3,
            once.end_t_s / t,
            once.end_t_s / 5000.0 * 1e3
        );
    }
    if model == Model::Full {
        let mut first: Vec<f64> = (0..20)
            .map(|_| {
                let t0 = thread_cpu_s();
                for _ in 0..25 {
                    let fresh = design.axis.clone();
                    black_box(sim::run(&fresh, &opts, &mut NoObserver).expect("the ride runs"));
                }
                (thread_cpu_s() - t0) / 25.0
            })
            .collect();
        first.sort_by(f64::total_cmp);
        eprintln!(
            "family tube, {m} model, first ride of the axis (its water worked out), median batch: {:.3} ms CPU per ride, best {:.3} ms",
            first[10] * 1e3,
            first[0] * 1e3
        );
    }
    if model == Model::Full {
        c.bench_function("family_tube_adult_first_ride_of_the_axis_full", |b| {
            b.iter(|| {
                let fresh = design.axis.clone();
                sim::run(black_box(&fresh), black_box(&opts), &mut NoObserver)
                    .expect("the ride runs")
            })
        });
    }
    c.bench_function(&format!("family_tube_adult_ride_{m}"), |b| {
        b.iter(|| {
            sim::run(black_box(&design.axis), black_box(&opts), &mut NoObserver)
                .expect("the ride runs")
        })
    });
    let options = slidecheck::ride::RideOptions::new(opts.clone());
    c.bench_function(&format!("family_tube_adult_simulate_and_judge_{m}"), |b| {
        b.iter(|| {
            slidecheck::ride::run(black_box(&design), &options, &mut NoObserver)
                .expect("the ride runs")
        })
    });
}

/// CPU time of this thread (s).
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50);
    targets = ride
}
criterion_main!(benches);
