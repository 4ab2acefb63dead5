//! The hot loop allocates nothing per step: a ride three times as long makes
//! the same number of allocations (every buffer is sized once, up front). It
//! has a counting global allocator of its own, so it is a binary of its own.
//! The allocator counts the allocations of the thread that rides only: the
//! test harness's own threads allocate now and then (one run in twelve saw
//! two to four more), which made a global count flaky.

/// The test helpers every binary shares.
#[path = "support/mod.rs"]
mod support;

use slidecheck::geometry::Design;
use slidecheck::sim::{self, NoObserver, SimOptions};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    /// Allocations made by this thread (a const initialiser: reading it
    /// allocates nothing).
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // Not available while the thread is being torn down: nothing to count then.
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

fn allocs() -> usize {
    ALLOCS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_for(design: &Design, max_time_s: f64) -> (usize, usize) {
    let opts = SimOptions {
        max_time_s,
        ..SimOptions::default()
    };
    // A fresh copy of the axis: each ride works out the water's table (the
    // rides of one axis share it, so a second ride on it would allocate less).
    let axis = design.axis.clone();
    let before = allocs();
    let ride = sim::run(&axis, &opts, &mut NoObserver).expect("the ride runs");
    (allocs() - before, ride.steps.len())
}

#[test]
fn a_longer_ride_allocates_no_more() {
    let design = support::example("family-tube");
    let (short, n_short) = allocations_for(&design, 4.0);
    let (long, n_long) = allocations_for(&design, 12.0);
    eprintln!("allocations: {short} for {n_short} steps, {long} for {n_long} steps");
    assert!(n_long > 2 * n_short);
    assert_eq!(short, long, "allocations grew with the number of steps");
}

#[test]
fn a_ride_on_an_axis_already_ridden_allocates_less() {
    // The second ride shares the first one's water table.
    let design = support::example("family-tube");
    let opts = SimOptions {
        max_time_s: 4.0,
        ..SimOptions::default()
    };
    let axis = design.axis.clone();
    let ride = |axis: &slidecheck::geometry::Axis| {
        let before = allocs();
        sim::run(axis, &opts, &mut NoObserver).expect("the ride runs");
        allocs() - before
    };
    let (first, second) = (ride(&axis), ride(&axis));
    eprintln!("allocations: {first} for the first ride of the axis, {second} for the next");
    assert!(second < first, "{second} >= {first}");
}
