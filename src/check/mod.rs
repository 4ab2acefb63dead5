//! The acceptance check: the design audit, then the whole rider
//! population down the design in parallel, each ride judged by the chosen rule
//! set and boiled down at once to what the check needs (its summary and zones,
//! its maxima per chute bin, its arrival times on the dispatch grid), so a
//! 1,000-ride sample never holds 1,000 series. One verdict over all of it.
//!
//! Deterministic whatever the thread count: the cases are made before any ride,
//! each ride is deterministic, and every reduction (worst per bin, earliest and
//! latest arrival per grid node) breaks ties by case index, so the result does
//! not depend on the order rides finish in.
//!
//! The HTTP service calls [`CheckRequest::from_json`] on the `POST
//! /api/v1/checks` body and [`run`] in a blocking task with an [`Observer`] that
//! reports progress (the fraction of rides done) and can cancel;
//! [`crate::report::check::report`] renders the result as the printable
//! report.

/// The shortest safe dispatch interval.
pub mod dispatch;
/// The worst case per chute position.
pub mod envelope;
/// What would pass: the parameter governing each failing zone, searched.
pub mod hints;
/// When a check ran and the design's hashes.
pub mod identity;
/// The rider population: grid or seeded sample.
pub mod population;
/// Reading the population from the options.
mod population_input;
/// The request and its options.
pub mod request;
/// The result document.
pub mod result;
/// One row per rule: limit, worst value, where, margin, citation.
pub mod rule_table;
/// Value lists and ranges in the options.
mod values;

use crate::check::result::Budget;
pub use population::{Case, Population};
pub use request::{CheckOptions, CheckRequest};
pub use result::{CheckResult, basis_text, rule_label};

use crate::geometry::audit::{AuditOptions, Finding, audit_with};
use crate::rides::Rides;
use crate::safety::DangerZone;
use crate::sim::{self, Observer, Outcome, RunError, Share};
use dispatch::{Arrivals, Dispatcher, Grid, Trace};
use envelope::{Bins, Envelope, RideBins};
use rayon::prelude::*;
use result::{CaseResult, CheckVerdict, DesignInfo, RunSettings, Software};
use rule_table::Reached;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender};

/// What one ride leaves behind.
struct Digest {
    summary: CaseResult,
    zones: Vec<DangerZone>,
    bins: RideBins,
    arrivals: Arrivals,
    /// Where it stopped, if it stopped in the chute.
    stopped_at_m: Option<f64>,
    /// The energy budget along the chute, for the representative case in
    /// the full model.
    budget: Option<Budget>,
    /// What it reached against each rule, for the rule table.
    reached: Reached,
}

/// A ride observer that stops when the check is cancelled.
struct Cancel<'a>(&'a AtomicBool);

impl Observer for Cancel<'_> {
    fn progress(&mut self, _fraction: f64) -> bool {
        !self.0.load(Ordering::Relaxed)
    }
}

/// The case whose water and energy budget a check reports: the middle one
/// (in the default grid the adult at the middle friction and push-off).
pub fn representative(cases: usize) -> usize {
    cases / 2
}

fn ride_case(
    req: &CheckRequest,
    case: &Case,
    bins: &Bins,
    grid: &Grid,
    cancel: &AtomicBool,
) -> Result<Digest, RunError> {
    let opts = req.options.ride_options(case);
    // The energy budget is read from one case; the others' series go
    // without it (nothing else of the check reads those columns).
    let shown = case.index == representative(req.options.population.len());
    let recording = sim::Recording {
        energy_series: shown,
    };
    let ride = sim::run_recording(&req.design.axis, &opts, &mut Cancel(cancel), recording)?;
    let judged = req.options.rules.judge(&ride, &opts);
    let stopped = !matches!(ride.outcome, Outcome::Exited | Outcome::Ejected);
    let budget = shown.then(|| Budget::of(case, &ride, bins)).flatten();
    Ok(Digest {
        reached: Reached::of(&req.options.rules, &ride, &judged.g_filtered, &opts),
        budget,
        summary: CaseResult::of(case, &ride, &judged.g_filtered, &judged.zones),
        bins: RideBins::of(&ride, &judged.g_filtered, bins),
        arrivals: Arrivals::of(&Trace::of(&ride), grid),
        zones: judged.zones,
        stopped_at_m: stopped.then_some(ride.end_s_m),
    })
}

/// Runs the check on rayon's global pool; `obs` hears the fraction of rides
/// done after each ride and may stop the check by answering `false`.
pub fn run(req: &CheckRequest, obs: &mut dyn Observer) -> Result<CheckResult, RunError> {
    run_on(Rides::Pool(None), req, obs)
}

/// [`run`] with the rides where `rides` says (the service runs them under its
/// fair scheduler, at lower priority than its HTTP threads).
pub fn run_on(
    rides: Rides<'_>,
    req: &CheckRequest,
    obs: &mut dyn Observer,
) -> Result<CheckResult, RunError> {
    let o = &req.options;
    let axis = &req.design.axis;
    o.sim.validate_for(axis)?;
    let audit = audit_for(req);
    let cases = o.population.cases();
    let bins = Bins::new(axis.length_m(), o.bin_m);
    let grid = Grid::new(o.sim.start_s_m, axis.length_m(), o.dispatch_gap_m);
    let Some(hint_options) = o.hints else {
        let tally = ride_all(rides, req, &cases, &bins, &grid, obs)?;
        return Ok(tally.result(req, audit));
    };
    // The check takes the first half of the progress, the hints the rest.
    let tally = ride_all(
        rides,
        req,
        &cases,
        &bins,
        &grid,
        &mut Share::new(obs, 0.0, 0.5),
    )?;
    let mut result = tally.result(req, audit);
    let found = hints::hints(
        req,
        &result,
        hint_options,
        rides,
        &mut Share::new(obs, 0.5, 0.5),
    )?;
    result.hints = Some(found);
    Ok(result)
}

/// The design audit, judged at the population's friction and push-off ranges.
fn audit_for(req: &CheckRequest) -> Vec<Finding> {
    audit_of(&req.design, &req.options)
}

/// The design audit a check with `options` gives `design`: for the
/// population's friction and push-off ranges and the options' wall margin.
/// The geometry preview gives the same one for the same options.
pub fn audit_of(design: &crate::geometry::Design, o: &CheckOptions) -> Vec<Finding> {
    let (friction, start_speed_mps) = o.population.ranges();
    audit_with(
        design,
        &AuditOptions {
            friction,
            start_speed_mps,
            wall_margin_m: o.wall_margin_m,
            ..AuditOptions::default()
        },
    )
}

/// Rides every case where `rides` says, each boiled down as it
/// finishes; `obs` hears the fraction done after each ride and may stop the
/// check. The first failing case by index decides the error.
fn ride_all(
    rides: Rides<'_>,
    req: &CheckRequest,
    cases: &[Case],
    bins: &Bins,
    grid: &Grid,
    obs: &mut dyn Observer,
) -> Result<Tally, RunError> {
    let n = cases.len();
    let mut tally = Tally::new(n, *bins, *grid);
    let mut ended = Ended::default();
    let cancel = AtomicBool::new(false);
    let work = Work {
        req,
        cases,
        bins,
        grid,
        cancel: &cancel,
    };
    let (tx, rx) = std::sync::mpsc::channel::<Done>();
    std::thread::scope(|scope| {
        scope.spawn(move || match rides {
            Rides::Pool(pool) => work.on_pool(pool, tx),
            Rides::Gated { threads, .. } => work.gated(rides, threads, tx),
        });
        ended = gather(rx, &mut tally, n, &cancel, obs);
    });
    if ended.stopped {
        return Err(RunError::Interrupted);
    }
    if let Some((_, e)) = ended.first_error {
        return Err(match e {
            RunError::Input(e) => RunError::Input(e),
            RunError::Interrupted => RunError::Interrupted,
        });
    }
    if tally.summaries.iter().any(Option::is_none) {
        return Err(RunError::Interrupted);
    }
    Ok(tally)
}

/// One ride's end as sent to the check's thread: the case's index and its
/// digest or error.
type Done = (usize, Result<Digest, RunError>);

/// The cases to ride and what each ride is boiled down against, shared by
/// the threads that ride them; `cancel` set stops them taking more.
#[derive(Clone, Copy)]
struct Work<'a> {
    req: &'a CheckRequest,
    cases: &'a [Case],
    bins: &'a Bins,
    grid: &'a Grid,
    cancel: &'a AtomicBool,
}

impl Work<'_> {
    /// Case `case` ridden and boiled down.
    fn ride(&self, case: &Case) -> Result<Digest, RunError> {
        ride_case(self.req, case, self.bins, self.grid, self.cancel)
    }

    /// Every case on rayon (`pool`, or the global pool), each sent to `tx`
    /// as it ends; none started once cancelled.
    fn on_pool(self, pool: Option<&rayon::ThreadPool>, tx: Sender<Done>) {
        let all = move || {
            self.cases.par_iter().for_each_with(tx, |tx, case| {
                if !self.cancel.load(Ordering::Relaxed) {
                    let d = self.ride(case);
                    // The receiver lives until every sender is gone.
                    let _ = tx.send((case.index, d));
                }
            });
        };
        match pool {
            Some(p) => p.install(all),
            None => all(),
        }
    }

    /// Every case on `threads` threads of the check's own, each ride under
    /// a turn of `rides`' gate and sent to `tx` as it ends, until the cases
    /// run out or the check is cancelled.
    fn gated(self, rides: Rides<'_>, threads: usize, tx: Sender<Done>) {
        let next = AtomicUsize::new(0);
        let alongside = threads.clamp(1, self.cases.len().max(1));
        std::thread::scope(|s| {
            for _ in 0..alongside {
                let (tx, next) = (tx.clone(), &next);
                s.spawn(move || {
                    // The next case is taken under the turn, so
                    // cases start in order of the turns given.
                    while !self.cancel.load(Ordering::Relaxed) {
                        let Some(d) = rides.turn(alongside, || {
                            let case = self.cases.get(next.fetch_add(1, Ordering::Relaxed))?;
                            Some((case.index, self.ride(case)))
                        }) else {
                            break;
                        };
                        let _ = tx.send(d);
                    }
                });
            }
            drop(tx);
        });
    }
}

/// How the rides ended: the first failing case by index and its error, and
/// whether the observer stopped the check.
#[derive(Default)]
struct Ended {
    first_error: Option<(usize, RunError)>,
    stopped: bool,
}

/// Adds each of the `n` rides to `tally` as it arrives on `rx`, telling
/// `obs` the fraction done; a failed ride, or the observer's no, sets
/// `cancel` so no more start.
fn gather(
    rx: Receiver<Done>,
    tally: &mut Tally,
    n: usize,
    cancel: &AtomicBool,
    obs: &mut dyn Observer,
) -> Ended {
    let mut ended = Ended::default();
    let mut done = 0usize;
    for (i, d) in rx {
        done += 1;
        match d {
            Ok(d) => tally.add(i, d),
            Err(e) => {
                if ended.first_error.as_ref().is_none_or(|(j, _)| i < *j) {
                    ended.first_error = Some((i, e));
                }
                cancel.store(true, Ordering::Relaxed);
            }
        }
        if !ended.stopped && !obs.progress(done as f64 / n as f64) {
            ended.stopped = true;
            cancel.store(true, Ordering::Relaxed);
        }
    }
    ended
}

/// What the rides leave, gathered as they finish (in any order: every
/// reduction breaks ties by case index).
struct Tally {
    envelope: Envelope,
    /// Arrivals of every ride, and of the rides that do not stop in the chute.
    all: Dispatcher,
    moving: Dispatcher,
    summaries: Vec<Option<CaseResult>>,
    zones: Vec<Vec<DangerZone>>,
    reached: Vec<Reached>,
    /// Rides that stopped in the chute, and where.
    stops: Vec<(usize, f64)>,
    budget: Option<Budget>,
}

impl Tally {
    fn new(n: usize, bins: Bins, grid: Grid) -> Tally {
        Tally {
            envelope: Envelope::new(bins),
            all: Dispatcher::new(grid),
            moving: Dispatcher::new(grid),
            summaries: vec![None; n],
            zones: vec![Vec::new(); n],
            reached: vec![Reached::default(); n],
            stops: Vec::new(),
            budget: None,
        }
    }

    fn add(&mut self, i: usize, d: Digest) {
        self.envelope.add(i, &d.bins);
        self.all.add(i, &d.arrivals);
        if let Some(at) = d.stopped_at_m {
            self.stops.push((i, at));
        } else {
            self.moving.add(i, &d.arrivals);
        }
        self.summaries[i] = Some(d.summary);
        self.zones[i] = d.zones;
        self.reached[i] = d.reached;
        if d.budget.is_some() {
            self.budget = d.budget;
        }
    }

    /// The check result: one verdict over every case.
    fn result(self, req: &CheckRequest, audit: Vec<Finding>) -> CheckResult {
        let o = &req.options;
        let axis = &req.design.axis;
        // Every case reported: ride_all returns a tally only then.
        let cases_out: Vec<CaseResult> = self.summaries.into_iter().flatten().collect();
        let mut dispatch = self.all.finish(&self.stops);
        dispatch.interval_without_stops_s = self.moving.finish(&[]).interval_s;
        let rule_set = o.rules.info(o.rule_overrides.clone());
        let mut danger_zones = result::merge_zones(&cases_out, &self.zones);
        for z in &mut danger_zones {
            z.zone.locate(&req.design);
        }
        let rule_table = rule_table::table(
            &o.rules,
            o.sim.g_filter_hz,
            &cases_out,
            &self.reached,
            &danger_zones,
            &rule_set.overrides,
        );
        let verdict = CheckVerdict::new(&rule_set, &cases_out, &danger_zones, &audit, &rule_table);
        let envelope = self.envelope.finish(axis);
        let (population, sample_count, sample_seed) = match &o.population {
            Population::Grid { .. } => ("grid", None, None),
            Population::Sample { count, seed, .. } => ("sample", Some(*count), Some(*seed)),
        };
        CheckResult {
            checked_at: identity::checked_at(),
            design: DesignInfo {
                name: req.design.name.clone(),
                sha256: req.design_sha256.clone(),
                slide_length_m: axis.length_m(),
                drop_m: axis.drop_m(),
                description: req.design.description.clone(),
                metadata: req.design.metadata.clone(),
            },
            design_sha256: identity::DesignHashes {
                submitted: req.submitted_sha256.clone(),
                resolved: identity::resolved_sha256(&req.design),
            },
            software: Software::this(),
            rule_table,
            rule_set,
            verdict,
            danger_zones,
            audit,
            dispatch,
            settings: RunSettings {
                dt_s: o.sim.dt_s,
                g_filter_hz: o.sim.g_filter_hz,
                max_time_s: o.sim.max_time_s,
                start_s_m: o.sim.start_s_m,
                sample_interval_s: o.sim.sample_interval_s,
                bin_m: o.bin_m,
                dispatch_gap_m: o.dispatch_gap_m,
                wall_margin_m: o.wall_margin_m,
                population,
                sample_count,
                sample_seed,
                model: o.sim.model.as_str(),
            },
            population_friction: result::PopulationFriction::of(o, &req.design),
            governing: envelope.governing(),
            cases: cases_out,
            envelope,
            budget: self.budget,
            hints: None,
        }
    }
}
