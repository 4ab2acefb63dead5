//! The two axes laid side by side: each sampled every `ds` along the chute
//! by what its shape is there, independent of where it lies (the slope, the
//! curvature towards the chute's left and up, the bank, the tube's radius
//! and opening), and the two sequences aligned by the least-cost alignment
//! that lets a stretch be matched, dropped from the old or added in the new
//! (Needleman-Wunsch). A bend moved 2 m down the chute is then matched as
//! the same bend 2 m later, with 2 m added before it and taken off after,
//! not as one bend removed and another added; and everything downstream of
//! a changed bend, which keeps its shape but lies elsewhere, is matched as
//! moved.

use crate::geometry::{Axis, Vec3};
use serde::Serialize;

/// What the shape is at one sample.
#[derive(Debug, Clone, Copy)]
struct Shape {
    slope_deg: f64,
    /// Curvature towards the chute's left and up (1/m).
    k_left: f64,
    k_up: f64,
    bank_deg: f64,
    radius_m: f64,
    open_deg: f64,
}

/// How far two samples' shapes may differ and still be the same shape:
/// below what a drawing or a CAD export repeats to (a tenth of a degree of
/// slope, a curvature of a 200 m radius, a millimetre of tube).
const SLOPE_TOL_DEG: f64 = 0.2;
const CURVATURE_TOL: f64 = 0.005;
const BANK_TOL_DEG: f64 = 1.0;
const RADIUS_TOL_M: f64 = 0.002;
const OPEN_TOL_DEG: f64 = 1.0;
/// The cost of leaving a sample unmatched, in squared tolerances: a pair
/// of samples that differ by more than about √(2 GAP) tolerances is cheaper
/// dropped and added than matched.
const GAP: f64 = 2.0;
/// A stretch of the same bank and section whose axis lies no further than
/// this from the other's, laid on it at the stretch's start, is the same
/// shape, rounded (m).
const ROUNDED_M: f64 = 0.01;
/// Costs closer than this are equal.
const TIE: f64 = 1e-9;
/// The most a difference of curvature adds to a pair's cost: above the
/// same shape's 1, well below two samples left out ([`GAP`] each), so that
/// a sample is not left out and another added to pair two others better.
const BEND_CAP: f64 = 0.6 * GAP;
/// The most samples of either axis; a longer chute is sampled more coarsely.
const MAX_SAMPLES: usize = 2000;
/// The finest spacing (m).
const FINEST_DS_M: f64 = 0.1;

impl Shape {
    /// The cost of matching `self` with `o`: the sum of each difference
    /// over its tolerance, squared; at most 1 for the same shape.
    fn cost(&self, o: &Shape) -> Cost {
        let sq = |a: f64, b: f64, tol: f64| ((a - b) / tol).powi(2);
        let bank = sq(wrap_deg(self.bank_deg - o.bank_deg), 0.0, BANK_TOL_DEG);
        let lie = sq(self.slope_deg, o.slope_deg, SLOPE_TOL_DEG) + bank;
        // Capped: a difference of curvature alone (a bend's radius changed,
        // a joint's step rounded by a CAD fit) pairs the samples rather
        // than leaves them out, so that where the lengths agree the two
        // chutes stay matched sample for sample through it.
        let bend = (sq(self.k_left, o.k_left, CURVATURE_TOL)
            + sq(self.k_up, o.k_up, CURVATURE_TOL))
        .min(BEND_CAP);
        let section = sq(self.radius_m, o.radius_m, RADIUS_TOL_M)
            + sq(self.open_deg, o.open_deg, OPEN_TOL_DEG);
        Cost {
            shape: (lie + bend + section).min(1e6),
            axis: lie + bend > 0.5,
            banked: bank > 0.5,
            section: section > 0.5,
        }
    }
}

/// What matching two samples costs, and what differs.
#[derive(Debug, Clone, Copy)]
struct Cost {
    /// The shapes' difference, in squared tolerances.
    shape: f64,
    axis: bool,
    /// Whether the bank differs.
    banked: bool,
    section: bool,
}

/// What a pair's distance in space adds to its cost, at most: enough to
/// prefer, among pairs of the same shape, the two samples at the same place
/// (so that two equal stretches are matched sample for sample, not one
/// sample apart), too little to make a pair dearer than leaving its
/// samples out.
const PLACE_WEIGHT: f64 = 0.2;
/// The distance past which a pair's place no longer adds (m): downstream of
/// a change, where every pair lies metres apart, the shape decides alone.
const PLACE_SCALE_M: f64 = 1.0;

fn place_cost(a: &Vec3, b: &Vec3) -> f64 {
    PLACE_WEIGHT * ((a - b).norm_squared() / (PLACE_SCALE_M * PLACE_SCALE_M)).min(1.0)
}

fn wrap_deg(a: f64) -> f64 {
    (a + 180.0).rem_euclid(360.0) - 180.0
}

/// One axis sampled.
struct Samples {
    s: Vec<f64>,
    p: Vec<Vec3>,
    /// The frame's axes as a matrix's columns: tangent, left, up.
    frame: Vec<nalgebra::Matrix3<f64>>,
    shape: Vec<Shape>,
}

fn sample(axis: &Axis, ds: f64) -> Samples {
    let n = ((axis.length_m() / ds).floor() as usize).max(1);
    // The curvature by a central difference over 2 mm: within an element
    // it is the element's own (arcs and splines are smooth); a sample that
    // close to a joint is rare, and one sample is not a change (below).
    let h = 1e-3;
    let mut out = Samples {
        s: Vec::with_capacity(n),
        p: Vec::with_capacity(n),
        frame: Vec::with_capacity(n),
        shape: Vec::with_capacity(n),
    };
    for k in 0..n {
        let s = ((k as f64 + 0.5) * ds).min(axis.length_m());
        let f = axis.frame_at(s);
        let (a, b) = ((s - h).max(0.0), (s + h).min(axis.length_m()));
        let dt = if b > a {
            (axis.tangent_at(b) - axis.tangent_at(a)) / (b - a)
        } else {
            Vec3::zeros()
        };
        let sec = axis.section_at(s);
        out.s.push(s);
        out.p.push(axis.point_at(s));
        out.frame
            .push(nalgebra::Matrix3::from_columns(&[f.t, f.l, f.u]));
        out.shape.push(Shape {
            slope_deg: f.t.z.clamp(-1.0, 1.0).asin().to_degrees(),
            k_left: dt.dot(&f.l),
            k_up: dt.dot(&f.u),
            bank_deg: f.l.z.atan2(f.u.z).to_degrees(),
            radius_m: sec.tube_radius_m,
            open_deg: sec.open_angle_rad.to_degrees(),
        });
    }
    out
}

/// One step of the alignment.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Step {
    /// Old sample i matched with new sample j; whether the shapes are the
    /// same, and what differs.
    Pair {
        i: usize,
        j: usize,
        same: bool,
        axis: bool,
        banked: bool,
        section: bool,
    },
    /// Old sample i has no counterpart (dropped).
    Old(usize),
    /// New sample j has no counterpart (added).
    New(usize),
}

/// A stretch where the two designs differ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Changed {
    /// Where it is along each design's chute (m).
    pub old_from_m: f64,
    pub old_to_m: f64,
    pub new_from_m: f64,
    pub new_to_m: f64,
    /// What differs there: `axis`, `cross_section`, or both.
    pub what: Vec<&'static str>,
    /// The largest distance from a point of either design's axis in the
    /// stretch to the other design's axis (m).
    pub max_displacement_m: f64,
    /// In words.
    pub description: String,
}

/// A stretch of the same shape that lies elsewhere: further along the
/// chute, or displaced in space (downstream of a change).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Moved {
    pub old_from_m: f64,
    pub old_to_m: f64,
    pub new_from_m: f64,
    pub new_to_m: f64,
    /// How much further along the chute it lies in the new design (m).
    pub shift_m: f64,
    /// The largest distance between matched points of the two axes (m).
    pub max_offset_m: f64,
}

/// The geometry's comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GeometryDiff {
    pub old_length_m: f64,
    pub new_length_m: f64,
    /// The spacing the axes were compared at (m).
    pub sample_m: f64,
    /// Whether the two axes are the same shape everywhere.
    pub same_shape: bool,
    pub changed: Vec<Changed>,
    pub moved: Vec<Moved>,
    /// How much of the new chute has the old one's shape (m).
    pub unchanged_m: f64,
}

/// The alignment, kept to map positions from one design to the other.
pub struct Alignment {
    pub diff: GeometryDiff,
    /// For each old sample, the new sample it was matched with (or the last
    /// one matched before it), and the spacing.
    map: Vec<(f64, f64)>,
}

impl Alignment {
    /// The new design's chute length that matches the old's `s` (m), by the
    /// matched samples around it; off the samples' ends, by the offset at
    /// the nearest end.
    pub fn to_new(&self, s: f64) -> f64 {
        let m = &self.map;
        if m.is_empty() {
            return s;
        }
        let k = m.partition_point(|&(o, _)| o < s);
        if k == 0 {
            return s + (m[0].1 - m[0].0);
        }
        if k == m.len() {
            let (o, n) = m[m.len() - 1];
            return s + (n - o);
        }
        let ((o0, n0), (o1, n1)) = (m[k - 1], m[k]);
        if o1 - o0 <= 0.0 {
            return n0;
        }
        n0 + (n1 - n0) * (s - o0) / (o1 - o0)
    }
}

fn r3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3 + 0.0
}

/// Compares the two axes.
pub fn compare(old: &Axis, new: &Axis) -> Alignment {
    let longest = old.length_m().max(new.length_m());
    let ds = (longest / MAX_SAMPLES as f64).max(FINEST_DS_M);
    let (a, b) = (sample(old, ds), sample(new, ds));
    let steps = align(&a, &b);
    let mut map = Vec::new();
    for st in &steps {
        if let Step::Pair { i, j, .. } = *st {
            map.push((a.s[i], b.s[j]));
        }
    }
    let changed_at = |st: &Step| !matches!(st, Step::Pair { same: true, .. });
    // Runs of changed steps; runs a sample or two apart are one (a joint's
    // finite difference).
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut k = 0;
    while k < steps.len() {
        if !changed_at(&steps[k]) {
            k += 1;
            continue;
        }
        let start = k;
        while k < steps.len() && changed_at(&steps[k]) {
            k += 1;
        }
        match runs.last_mut() {
            Some(last) if start - last.1 <= 2 => last.1 = k,
            _ => runs.push((start, k)),
        }
    }
    // A run of one step, a lone sample unmatched or unlike its match: the
    // sampling grid's rounding of two lengths that differ by other than a
    // whole number of samples, or a sample on a joint; not a change of
    // shape (a change shorter than a sample is below what the comparison
    // resolves).
    runs.retain(|&(from, to)| to - from > 1);
    let mut changed = Vec::new();
    let mut kept = Vec::new();
    for &(from, to) in &runs {
        let c = changed_stretch(&steps, from, to, (&a, &b), (old, new), ds);
        // The same bank and cross-section, the same length, and the axis
        // within a centimetre of the other's once both are laid on each
        // other at the stretch's start: a slope's or a curvature's step at
        // a joint rounded (as a CAD export's smooth fit rounds it), below
        // what a drawing or a fabrication holds.
        let rounded = steps[from..to].iter().all(|st| match *st {
            Step::Pair {
                banked, section, ..
            } => !banked && !section,
            _ => true,
        }) && local_displacement(&steps[from..to], &a, &b) < ROUNDED_M
            && ((c.old_to_m - c.old_from_m) - (c.new_to_m - c.new_from_m)).abs() <= ds * 1.5;
        if !rounded {
            changed.push(c);
            kept.push((from, to));
        }
    }
    let runs = kept;
    let moved = moved_runs(&steps, &runs, &a, &b, ds);
    let changed_new: f64 = changed.iter().map(|c| c.new_to_m - c.new_from_m).sum();
    let diff = GeometryDiff {
        old_length_m: r3(old.length_m()),
        new_length_m: r3(new.length_m()),
        sample_m: r3(ds),
        same_shape: changed.is_empty() && (old.length_m() - new.length_m()).abs() < ds,
        changed,
        moved,
        unchanged_m: r3((new.length_m() - changed_new).max(0.0)),
    };
    Alignment { diff, map }
}

/// The least-cost alignment of `a` with `b`: a pair costs its shapes'
/// difference and a little for the distance between its samples
/// ([`place_cost`]), a sample left unmatched [`GAP`].
fn align(a: &Samples, b: &Samples) -> Vec<Step> {
    let (n, m) = (a.shape.len(), b.shape.len());
    // 0: pair, 1: old dropped, 2: new added.
    let mut from = vec![0u8; (n + 1) * (m + 1)];
    let mut prev: Vec<f64> = (0..=m).map(|j| j as f64 * GAP).collect();
    let mut cur = vec![0.0; m + 1];
    for d in from.iter_mut().take(m + 1).skip(1) {
        *d = 2;
    }
    for i in 1..=n {
        cur[0] = i as f64 * GAP;
        from[i * (m + 1)] = 1;
        for j in 1..=m {
            let pair = prev[j - 1]
                + a.shape[i - 1].cost(&b.shape[j - 1]).shape
                + place_cost(&a.p[i - 1], &b.p[j - 1]);
            let drop = prev[j] + GAP;
            let add = cur[j - 1] + GAP;
            // On a tie (within rounding) a sample is left unmatched rather
            // than paired: read back from the end, the gap then sits at the
            // end of a run of the same shape, so a straight shortened by
            // 2 m is its first part kept and 2 m taken off its end, not 2 m
            // taken off its start and the rest moved.
            let (c, d) = if pair < drop.min(add) - TIE {
                (pair, 0)
            } else if drop <= add {
                (drop, 1)
            } else {
                (add, 2)
            };
            cur[j] = c;
            from[i * (m + 1) + j] = d;
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    let (mut i, mut j) = (n, m);
    let mut steps = Vec::with_capacity(n + m);
    while i > 0 || j > 0 {
        match from[i * (m + 1) + j] {
            0 => {
                let c = a.shape[i - 1].cost(&b.shape[j - 1]);
                steps.push(Step::Pair {
                    i: i - 1,
                    j: j - 1,
                    same: c.shape <= 1.0,
                    axis: c.axis,
                    banked: c.banked,
                    section: c.section,
                });
                i -= 1;
                j -= 1;
            }
            1 => {
                steps.push(Step::Old(i - 1));
                i -= 1;
            }
            _ => {
                steps.push(Step::New(j - 1));
                j -= 1;
            }
        }
    }
    steps.reverse();
    steps
}

/// How far the old axis strays from the new over `steps` once the two are
/// laid on each other at the run's first pair (its point and frame): the
/// run's own change of shape, whatever moved the chute before it (m).
fn local_displacement(steps: &[Step], a: &Samples, b: &Samples) -> f64 {
    let pairs: Vec<(usize, usize)> = steps
        .iter()
        .filter_map(|st| match *st {
            Step::Pair { i, j, .. } => Some((i, j)),
            _ => None,
        })
        .collect();
    let Some(&(i0, j0)) = pairs.first() else {
        return f64::INFINITY;
    };
    let turn = b.frame[j0] * a.frame[i0].transpose();
    // Each old point's distance to the new polyline about its pair: not to
    // the paired sample itself, which may lie a sample along.
    let near = |q: Vec3, j: usize| {
        let lo = j.saturating_sub(2);
        let hi = (j + 2).min(b.p.len() - 1);
        (lo..hi)
            .map(|k| segment_distance(&q, &b.p[k], &b.p[k + 1]))
            .fold((q - b.p[j]).norm(), f64::min)
    };
    pairs
        .iter()
        .map(|&(i, j)| near(b.p[j0] + turn * (a.p[i] - a.p[i0]), j))
        .fold(0.0, f64::max)
}

/// The distance from `q` to the segment from `a` to `b`.
fn segment_distance(q: &Vec3, a: &Vec3, b: &Vec3) -> f64 {
    let d = b - a;
    let len2 = d.norm_squared();
    let t = if len2 > 0.0 {
        ((q - a).dot(&d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (q - (a + d * t)).norm()
}

/// The old and new sample ranges a run of steps covers: (first, one past
/// the last), or where it sits when it covers none of that design's.
fn ranges(steps: &[Step], from: usize, to: usize) -> ((usize, usize), (usize, usize)) {
    let (mut oi, mut nj): (Vec<usize>, Vec<usize>) = (Vec::new(), Vec::new());
    for st in &steps[from..to] {
        match *st {
            Step::Pair { i, j, .. } => {
                oi.push(i);
                nj.push(j);
            }
            Step::Old(i) => oi.push(i),
            Step::New(j) => nj.push(j),
        }
    }
    // Where the run sits on a design it has no samples of: after the last
    // sample of that design matched before it.
    let before = |old: bool| {
        steps[..from]
            .iter()
            .rev()
            .find_map(|st| match (*st, old) {
                (Step::Pair { i, .. }, true) | (Step::Old(i), true) => Some(i + 1),
                (Step::Pair { j, .. }, false) | (Step::New(j), false) => Some(j + 1),
                _ => None,
            })
            .unwrap_or(0)
    };
    let span = |v: &[usize], old: bool| match (v.iter().min(), v.iter().max()) {
        (Some(&lo), Some(&hi)) => (lo, hi + 1),
        _ => {
            let at = before(old);
            (at, at)
        }
    };
    (span(&oi, true), span(&nj, false))
}

fn changed_stretch(
    steps: &[Step],
    from: usize,
    to: usize,
    (a, b): (&Samples, &Samples),
    (old, new): (&Axis, &Axis),
    ds: f64,
) -> Changed {
    let ((o0, o1), (n0, n1)) = ranges(steps, from, to);
    let (mut axis, mut section) = (false, false);
    for st in &steps[from..to] {
        match *st {
            Step::Pair {
                axis: x,
                section: y,
                ..
            } => {
                axis |= x;
                section |= y;
            }
            // A stretch added or dropped changes the axis's length.
            _ => axis = true,
        }
    }
    let mut what = Vec::new();
    if axis {
        what.push("axis");
    }
    if section {
        what.push("cross_section");
    }
    // Each design's points here against the other's whole axis.
    let mut far: f64 = 0.0;
    for i in o0..o1 {
        far = far.max(new.project_global(&a.p[i]).dist);
    }
    for j in n0..n1 {
        far = far.max(old.project_global(&b.p[j]).dist);
    }
    let at = |k: usize, len: f64| r3((k as f64 * ds).min(len));
    let c = Changed {
        old_from_m: at(o0, old.length_m()),
        old_to_m: at(o1, old.length_m()),
        new_from_m: at(n0, new.length_m()),
        new_to_m: at(n1, new.length_m()),
        what,
        max_displacement_m: r3(far),
        description: String::new(),
    };
    let (old_len, new_len) = (c.old_to_m - c.old_from_m, c.new_to_m - c.new_from_m);
    let description = if new_len <= 0.0 {
        format!(
            "old {:.1}-{:.1} m ({old_len:.1} m) removed at the new {:.1} m",
            c.old_from_m, c.old_to_m, c.new_from_m
        )
    } else if old_len <= 0.0 {
        format!(
            "new {:.1}-{:.1} m ({new_len:.1} m) added at the old {:.1} m",
            c.new_from_m, c.new_to_m, c.old_from_m
        )
    } else {
        format!(
            "{} changed: old {:.1}-{:.1} m ({old_len:.1} m), new {:.1}-{:.1} m ({new_len:.1} m); the axis moved up to {:.2} m",
            match (axis, section) {
                (true, true) => "the axis and the cross-section",
                (false, true) => "the cross-section",
                _ => "the axis",
            },
            c.old_from_m,
            c.old_to_m,
            c.new_from_m,
            c.new_to_m,
            c.max_displacement_m
        )
    };
    Changed { description, ..c }
}

/// The runs of the same shape between the changed ones that lie elsewhere
/// in the new design (further along the chute by half a sample or more, or
/// displaced in space by more than one and a half samples, the
/// alignment's resolution), at least half a metre long.
fn moved_runs(
    steps: &[Step],
    changed: &[(usize, usize)],
    a: &Samples,
    b: &Samples,
    ds: f64,
) -> Vec<Moved> {
    let mut bounds = vec![0];
    for &(f, t) in changed {
        bounds.push(f);
        bounds.push(t);
    }
    bounds.push(steps.len());
    let mut out = Vec::new();
    for w in bounds.chunks(2) {
        let (from, to) = (w[0], w[1]);
        let pairs: Vec<(usize, usize)> = steps[from..to]
            .iter()
            .filter_map(|st| match *st {
                Step::Pair { i, j, .. } => Some((i, j)),
                _ => None,
            })
            .collect();
        let (Some(&(i0, j0)), Some(&(i1, j1))) = (pairs.first(), pairs.last()) else {
            continue;
        };
        if (i1 + 1 - i0) as f64 * ds < 0.5 {
            continue;
        }
        let offset = pairs
            .iter()
            .map(|&(i, j)| (a.p[i] - b.p[j]).norm())
            .fold(0.0, f64::max);
        let shift = (j0 as f64 - i0 as f64) * ds;
        // A sample's spacing apart is the alignment's own resolution.
        if offset > 1.5 * ds || shift.abs() > ds / 2.0 {
            out.push(Moved {
                old_from_m: r3(i0 as f64 * ds),
                old_to_m: r3((i1 + 1) as f64 * ds),
                new_from_m: r3(j0 as f64 * ds),
                new_to_m: r3((j1 + 1) as f64 * ds),
                shift_m: r3(shift),
                max_offset_m: r3(offset),
            });
        }
    }
    out
}
