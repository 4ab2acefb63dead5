//! The shortest safe dispatch interval between two consecutive riders.
//!
//! # The gap
//! A follower must never come within `gap_m` (default 5 m) of the rider ahead,
//! both measured at the centre of mass along the chute. Two adults touch at
//! about 1.9 m (heels 0.95 m ahead of the centre of mass, head about as far
//! behind); 5 m keeps some 3 m of clear chute between them. The gap applies while
//! the leader is in the chute: once it has left (exited, or thrown out over a
//! rim) it no longer counts, so as the follower nears the end the leader must be
//! out. Clearing the run-out or pool is an operating rule outside the design.
//!
//! # The method
//! Each ride gives its chute position over time. For a grid of positions `y`
//! (spacing `h`, dividing the gap) we record per ride
//! - `first(y)`: when it first reaches `y` (its running maximum, so a rider
//!   sliding back counts as still as far as it got: conservative), and
//! - `pass(y)`: after when it stays beyond `y` for good (its running minimum
//!   from the end). A ride that stops (stall, time limit) stays where it
//!   stopped forever: `pass(y) = ∞` beyond that point; it blocks the chute.
//!
//! A follower dispatched `T` after its leader is at `y` at time `T + first_B(y)`;
//! the leader must be beyond `y + gap` by then: `T >= pass_A(y + gap) -
//! first_B(y)` for every `y` (with `pass_A` of anything past the end being the
//! time the leader left). Over every ordered pair (A, B), both orders and a case
//! following itself included, the interval is
//! `max_y [max_A pass_A(y + gap) - min_B first_B(y)]`: the max over pairs
//! separates into a max over leaders and a min over followers per `y`, so
//! 1,000 rides cost 1,000 passes over the grid, not a million pairs. The slow
//! leader and the fast follower of the worst pair fall out as the arg-max and
//! arg-min at the binding `y`. Exact on the grid for rides that never slide
//! back; a grid of `h` misses at most `h` of closing.

use crate::sim::{Outcome, Ride};
use serde::Serialize;

/// Target grid spacing (m); the actual one divides the gap exactly.
const TARGET_STEP_M: f64 = 0.05;

/// The position grid of one chute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    pub start_m: f64,
    pub step_m: f64,
    /// Nodes `start_m + k·step_m` for `k` in `0..nodes`, all within the chute.
    pub nodes: usize,
    /// The gap in steps.
    pub gap_steps: usize,
    pub gap_m: f64,
}

impl Grid {
    pub fn new(start_m: f64, length_m: f64, gap_m: f64) -> Grid {
        let (step_m, gap_steps) = if gap_m > 0.0 {
            let k = (gap_m / TARGET_STEP_M).ceil().max(1.0);
            (gap_m / k, k as usize)
        } else {
            (TARGET_STEP_M, 0)
        };
        let nodes = (((length_m - start_m) / step_m + 1e-9).floor() as usize) + 1;
        Grid {
            start_m,
            step_m,
            nodes,
            gap_steps,
            gap_m,
        }
    }

    fn y(&self, k: usize) -> f64 {
        self.start_m + k as f64 * self.step_m
    }
}

/// One ride's position over time: samples, and how it ended.
#[derive(Debug, Clone, Copy)]
pub struct Trace<'a> {
    pub t_s: &'a [f64],
    pub s_m: &'a [f64],
    /// `Some(t)`: it left the chute at `t` (past the end at `end_m`, or over a
    /// rim); `None`: it stays at its last position for good.
    pub left_at_s: Option<f64>,
    /// Where it was last (m): the end of the chute for a ride that exited.
    pub end_m: f64,
}

impl<'a> Trace<'a> {
    /// The trace of a simulated ride (its series).
    pub fn of(ride: &'a Ride) -> Trace<'a> {
        let left = matches!(ride.outcome, Outcome::Exited | Outcome::Ejected);
        Trace {
            t_s: &ride.series.t_s,
            s_m: &ride.series.s_m,
            left_at_s: left.then_some(ride.end_t_s),
            end_m: ride.end_s_m,
        }
    }
}

/// One ride's `first` and `pass` times on a grid (module docs), `∞` for never.
#[derive(Debug, Clone, PartialEq)]
pub struct Arrivals {
    pub first_s: Vec<f64>,
    pub pass_s: Vec<f64>,
    /// When it left the chute; `∞` if it stays (blocks).
    pub gone_s: f64,
}

impl Arrivals {
    pub fn of(tr: &Trace, grid: &Grid) -> Arrivals {
        let mut t: Vec<f64> = tr.t_s.to_vec();
        let mut s: Vec<f64> = tr.s_m.to_vec();
        if let Some(tl) = tr.left_at_s
            && t.last().is_none_or(|&l| tl > l)
        {
            t.push(tl);
            s.push(tr.end_m.max(s.last().copied().unwrap_or(tr.end_m)));
        }
        let n = t.len();
        // Running maximum forward, running minimum backward.
        let mut hi = s.clone();
        for i in 1..n {
            hi[i] = hi[i].max(hi[i - 1]);
        }
        let mut lo = s;
        for i in (0..n.saturating_sub(1)).rev() {
            lo[i] = lo[i].min(lo[i + 1]);
        }
        let gone_s = tr.left_at_s.unwrap_or(f64::INFINITY);
        let first_s = crossings(&t, &hi, grid, f64::INFINITY);
        let pass_s = crossings(&t, &lo, grid, gone_s);
        Arrivals {
            first_s,
            pass_s,
            gone_s,
        }
    }
}

/// For a non-decreasing `m(t)`, the first time it reaches each node (linear
/// between samples); `beyond` for nodes it never reaches.
fn crossings(t: &[f64], m: &[f64], grid: &Grid, beyond: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(grid.nodes);
    let mut i = 0;
    for k in 0..grid.nodes {
        let y = grid.y(k);
        while i < m.len() && m[i] < y {
            i += 1;
        }
        out.push(if i == m.len() {
            beyond
        } else if i == 0 || m[i] <= m[i - 1] {
            t[i]
        } else {
            let lam = (y - m[i - 1]) / (m[i] - m[i - 1]);
            t[i - 1] + lam * (t[i] - t[i - 1])
        });
    }
    out
}

/// A time with the case it belongs to; ties to the lower case.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tagged {
    t: f64,
    case: usize,
}

/// The population's latest `pass` and earliest `first` per node, ride by ride.
#[derive(Debug, Clone)]
pub struct Dispatcher {
    grid: Grid,
    pass: Vec<Option<Tagged>>,
    first: Vec<Option<Tagged>>,
    gone: Option<Tagged>,
}

fn keep(slot: &mut Option<Tagged>, t: f64, case: usize, later: bool) {
    let better = match slot {
        None => true,
        Some(o) => {
            let ahead = if later { t > o.t } else { t < o.t };
            ahead || (t == o.t && case < o.case)
        }
    };
    if better {
        *slot = Some(Tagged { t, case });
    }
}

/// The answer (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Dispatch {
    /// The safety gap between centres of mass along the chute (m).
    pub gap_m: f64,
    /// The shortest safe interval between two riders (s); null when a rider
    /// who stops blocks the chute for everyone behind.
    pub interval_s: Option<f64>,
    /// The pair that sets it: the rider ahead and the one behind (case indices).
    pub leader_case: Option<usize>,
    pub follower_case: Option<usize>,
    /// Where the follower is when it comes closest to the gap (m).
    pub binding_at_m: Option<f64>,
    /// A case that stops in the chute, if any (the lowest index), and where (m).
    pub blocked_by_case: Option<usize>,
    pub blocked_at_m: Option<f64>,
    /// The interval among the riders who leave the chute: what it would be once
    /// the stopping cases are cured (s).
    pub interval_without_stops_s: Option<f64>,
    /// Spacing of the position grid the method runs on (m).
    pub resolution_m: f64,
    pub method: &'static str,
}

/// The method in one line, for results and reports.
pub const METHOD: &str = "max over chute positions y of (latest time any rider is beyond y + gap for good) minus (earliest time any rider first reaches y); every ordered pair of the population, both orders, a case behind itself included";

impl Dispatcher {
    pub fn new(grid: Grid) -> Dispatcher {
        Dispatcher {
            grid,
            pass: vec![None; grid.nodes],
            first: vec![None; grid.nodes],
            gone: None,
        }
    }

    /// Adds case `case`'s arrivals.
    pub fn add(&mut self, case: usize, a: &Arrivals) {
        for (slot, &t) in self.pass.iter_mut().zip(&a.pass_s) {
            keep(slot, t, case, true);
        }
        for (slot, &t) in self.first.iter_mut().zip(&a.first_s) {
            keep(slot, t, case, false);
        }
        keep(&mut self.gone, a.gone_s, case, true);
    }

    /// The interval and the pair that sets it; `stops` lists, for every case
    /// that stopped in the chute, its index and where it stopped.
    pub fn finish(&self, stops: &[(usize, f64)]) -> Dispatch {
        let g = &self.grid;
        let mut best: Option<(f64, usize, usize, usize)> = None;
        for k in 0..g.nodes {
            let Some(f) = self.first[k].filter(|f| f.t.is_finite()) else {
                continue;
            };
            let ahead = if k + g.gap_steps < g.nodes {
                self.pass[k + g.gap_steps]
            } else {
                self.gone
            };
            let Some(p) = ahead else { continue };
            if !p.t.is_finite() {
                best = None;
                break;
            }
            let need = p.t - f.t;
            if best.is_none_or(|b| need > b.0) {
                best = Some((need, p.case, f.case, k));
            }
        }
        let blocked = stops.iter().min_by_key(|s| s.0);
        let found = best.filter(|_| blocked.is_none());
        Dispatch {
            gap_m: g.gap_m,
            interval_s: found.map(|b| b.0.max(0.0)),
            leader_case: found.map(|b| b.1),
            follower_case: found.map(|b| b.2),
            binding_at_m: found.map(|b| g.y(b.3)),
            blocked_by_case: blocked.map(|s| s.0),
            blocked_at_m: blocked.map(|s| s.1),
            interval_without_stops_s: found.map(|b| b.0.max(0.0)),
            resolution_m: g.step_m,
            method: METHOD,
        }
    }
}
