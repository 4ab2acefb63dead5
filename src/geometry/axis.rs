//! The arc-length axis of a slide: segments laid end to end from s = 0 to the
//! slide length, the wall continued straight beyond both ends, the cross-section
//! properties along s, the section frame, and nearest-point projection.

use super::segment::{Local, Segment, Shape, VERTICAL_EPS};
use super::{Section, Vec3};

/// How far the straight continuation of the wall reaches beyond each end (m).
/// The ride ends when the centre of mass passes the end; this only has to cover
/// the rider's reach, and a generous value costs nothing.
pub(crate) const EXTENSION_M: f64 = 1000.0;

/// How far beyond the largest tube radius a projection may land before the
/// warm start counts as lost (m): deeper than any sphere sinks into the wall.
const LOST_MARGIN_M: f64 = 0.1;

/// The section frame at a point of the axis: tangent, horizontal left, and up
/// (`u = t × l`). Where the tangent is vertical the left vector is carried over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub t: Vec3,
    pub l: Vec3,
    pub u: Vec3,
}

/// Result of projecting a point onto the axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisPoint {
    /// Chute length of the nearest axis point (m); below 0 or above the slide
    /// length on the straight continuations.
    pub s: f64,
    /// The nearest axis point.
    pub point: Vec3,
    /// Distance from the query point to `point` (m).
    pub dist: f64,
    /// Index of the segment it lies on: pass it back as the next hint.
    pub seg: usize,
}

/// Where a projection starts looking: the segment of the last answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Hint(pub usize);

/// A piecewise-constant cross-section property span starting at `s_from`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Span {
    pub s_from: f64,
    pub section: Section,
}

/// The validated axis. Built only through [`crate::geometry::Design`].
#[derive(Debug, Clone)]
pub struct Axis {
    /// `segs[0]` and the last are the straight continuations.
    pub(crate) segs: Vec<Segment>,
    pub(crate) spans: Vec<Span>,
    length_m: f64,
    /// For each segment, the index of the span holding all of it, or
    /// `usize::MAX` when a section boundary falls inside it: the hot loop's
    /// section lookup without a search.
    seg_span: Vec<usize>,
    /// Smallest tube radius anywhere (m): a sphere nearer the axis than this
    /// minus its radius touches nothing, whatever its section.
    min_tube_radius_m: f64,
    /// A point farther than this from its projection means the warm start lost
    /// track (contact spheres live inside the tube, at most a few centimetres
    /// into the wall): search globally.
    lost_dist_m: f64,
    /// What rides work out from the axis alone and share (the water's
    /// profile for each flow): [`Axis::derived`].
    derived: Derived,
}

/// Tables worked out from an axis alone, each under a key, built once and
/// shared by every ride on it. A clone starts empty: a cloned axis may be
/// changed ([`Axis::with_default_friction`]) before it is ridden.
#[derive(Default)]
struct Derived(std::sync::Mutex<Vec<(u64, DerivedTable)>>);

type DerivedTable = std::sync::Arc<dyn std::any::Any + Send + Sync>;

/// The most tables one axis keeps: one per vehicle's default flow and a few
/// more; beyond that the oldest is dropped (it is rebuilt if needed).
const MAX_DERIVED: usize = 8;

impl Clone for Derived {
    fn clone(&self) -> Self {
        Derived::default()
    }
}

impl std::fmt::Debug for Derived {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.0.lock().map(|v| v.len()).unwrap_or(0);
        write!(f, "Derived({n} tables)")
    }
}

impl Axis {
    /// Wraps real segments (contiguous from s = 0) with the end continuations.
    pub(crate) fn new(real: Vec<Segment>, spans: Vec<Span>) -> Self {
        assert!(!real.is_empty(), "an axis needs at least one segment");
        assert!(!spans.is_empty(), "an axis needs cross-section properties");
        let first = &real[0];
        let last = &real[real.len() - 1];
        let t0 = first.tangent(0.0);
        let p0 = first.point(0.0);
        let t1 = last.tangent(last.len);
        let p1 = last.point(last.len);
        let length_m = last.s0 + last.len;
        let left_start = first.left0;
        let left_end = last.carried_left(last.len, &t1);
        let mut segs = Vec::with_capacity(real.len() + 2);
        segs.push(Segment {
            s0: -EXTENSION_M,
            len: EXTENSION_M,
            shape: Shape::Line {
                p0: p0 - t0 * EXTENSION_M,
                t: t0,
            },
            left0: left_start,
        });
        segs.extend(real);
        segs.push(Segment {
            s0: length_m,
            len: EXTENSION_M,
            shape: Shape::Line { p0: p1, t: t1 },
            left0: left_end,
        });
        let max_r = spans
            .iter()
            .map(|s| s.section.tube_radius_m)
            .fold(0.0, f64::max);
        let min_r = spans
            .iter()
            .map(|s| s.section.tube_radius_m)
            .fold(f64::INFINITY, f64::min);
        let span_of = |s: f64| spans.partition_point(|sp| sp.s_from <= s).saturating_sub(1);
        let seg_span = segs
            .iter()
            .enumerate()
            .map(|(i, g)| {
                // The continuations reach to ±infinity in effect.
                let (a, b) = match i {
                    0 => (f64::NEG_INFINITY, g.s0 + g.len),
                    _ if i == segs.len() - 1 => (g.s0, f64::INFINITY),
                    _ => (g.s0, g.s0 + g.len),
                };
                let k = span_of(a.max(-1e300));
                let inside = spans.get(k + 1).is_none_or(|next| next.s_from >= b);
                if inside && (k == 0 || spans[k].s_from <= a) {
                    k
                } else {
                    usize::MAX
                }
            })
            .collect();
        Self {
            seg_span,
            min_tube_radius_m: min_r,
            segs,
            spans,
            length_m,
            lost_dist_m: max_r + LOST_MARGIN_M,
            derived: Derived::default(),
        }
    }

    /// The table of type `T` under `key` worked out from this axis by
    /// `build`, built by the first ride that asks and shared by every later
    /// one (and by rides on other threads, which wait for it). `build` must
    /// depend on the axis and `key` alone.
    pub(crate) fn derived<T: Send + Sync + 'static>(
        &self,
        key: u64,
        build: impl FnOnce(&Axis) -> T,
    ) -> std::sync::Arc<T> {
        let mut tables = self.derived.0.lock().unwrap_or_else(|e| e.into_inner());
        let found = tables
            .iter()
            .find(|(k, t)| *k == key && t.is::<T>())
            .map(|(_, t)| t.clone());
        if let Some(t) = found.and_then(|t| t.downcast::<T>().ok()) {
            return t;
        }
        let t = std::sync::Arc::new(build(self));
        if tables.len() >= MAX_DERIVED {
            tables.remove(0);
        }
        tables.push((key, t.clone()));
        t
    }

    /// Length of the slide along its axis (m).
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Number of segments, the two end continuations included.
    pub fn segment_count(&self) -> usize {
        self.segs.len()
    }

    /// Index of the segment holding chute length `s` (continuations included).
    fn seg_index(&self, s: f64) -> usize {
        // First segment whose start is beyond s, minus one.
        let i = self.segs.partition_point(|g| g.s0 <= s);
        i.saturating_sub(1).min(self.segs.len() - 1)
    }

    /// Axis point at chute length `s` (beyond the ends: on the straight continuation).
    pub fn point_at(&self, s: f64) -> Vec3 {
        let i = self.seg_index(s);
        let g = &self.segs[i];
        g.point(self.local_sigma(i, s))
    }

    fn local_sigma(&self, i: usize, s: f64) -> f64 {
        let g = &self.segs[i];
        let sigma = s - g.s0;
        if i == 0 {
            // Before the start the continuation is unbounded in effect.
            sigma.max(0.0)
        } else {
            sigma.clamp(0.0, g.len)
        }
    }

    /// Hint for a projection near chute length `s`.
    pub fn hint_at(&self, s: f64) -> Hint {
        Hint(self.seg_index(s))
    }

    /// Unit tangent at `s`.
    pub fn tangent_at(&self, s: f64) -> Vec3 {
        let i = self.seg_index(s);
        self.segs[i].tangent(self.local_sigma(i, s))
    }

    /// Curvature (1/m) at `s`.
    pub fn curvature_at(&self, s: f64) -> f64 {
        let i = self.seg_index(s);
        self.segs[i].curvature(self.local_sigma(i, s))
    }

    /// The section frame at `s`.
    pub fn frame_at(&self, s: f64) -> Frame {
        let i = self.seg_index(s);
        self.frame_on(i, self.local_sigma(i, s))
    }

    /// The section frame on segment `seg` at local arc length `sigma`.
    pub(crate) fn frame_on(&self, seg: usize, sigma: f64) -> Frame {
        self.frame_with_tangent(seg, sigma, self.segs[seg].tangent(sigma))
    }

    fn frame_with_tangent(&self, seg: usize, sigma: f64, t: Vec3) -> Frame {
        let g = &self.segs[seg];
        let zx = Vec3::z().cross(&t);
        let n = zx.norm();
        let l = if n > VERTICAL_EPS {
            zx / n
        } else {
            g.carried_left(sigma, &t)
        };
        Frame {
            t,
            l,
            u: t.cross(&l),
        }
    }

    /// The frame at a projection result.
    pub fn frame_at_point(&self, p: &AxisPoint) -> Frame {
        let g = &self.segs[p.seg];
        match &g.shape {
            // On an arc the tangent at the point is b × (point - c) / r:
            // no trigonometry (the series sample this at every step).
            Shape::Arc { c, r, b, .. } => {
                let t = b.cross(&(p.point - c)) * (1.0 / r);
                self.frame_with_tangent(p.seg, p.s - g.s0, t)
            }
            _ => self.frame_on(p.seg, p.s - g.s0),
        }
    }

    /// This axis with `friction` wherever the design gave none.
    #[must_use]
    pub fn with_default_friction(&self, friction: f64) -> Axis {
        let mut a = self.clone();
        for sp in &mut a.spans {
            if sp.section.friction_is_default {
                sp.section.friction = friction;
            }
        }
        a
    }

    /// Cross-section properties at chute length `s`.
    pub fn section_at(&self, s: f64) -> &Section {
        let i = self.spans.partition_point(|sp| sp.s_from <= s);
        &self.spans[i.saturating_sub(1)].section
    }

    /// Cross-section properties at a projection result: no search when the
    /// segment lies within one section (always, for element designs).
    #[inline]
    pub fn section_at_point(&self, p: &AxisPoint) -> &Section {
        match self.section_of_segment(p.seg) {
            Some(sec) => sec,
            None => self.section_at(p.s),
        }
    }

    /// Beyond this distance from its projection a point counts as lost (m).
    #[inline]
    pub(crate) fn lost_dist(&self) -> f64 {
        self.lost_dist_m
    }

    /// Smallest tube radius anywhere on the axis (m).
    pub fn min_tube_radius_m(&self) -> f64 {
        self.min_tube_radius_m
    }

    /// Largest tube radius anywhere on the axis (m).
    pub fn max_tube_radius_m(&self) -> f64 {
        self.lost_dist_m - LOST_MARGIN_M
    }

    /// Where the properties change: `(s_from, section)` pairs in order; the first
    /// also holds before the start.
    pub fn sections(&self) -> impl Iterator<Item = (f64, &Section)> {
        self.spans.iter().map(|s| (s.s_from.max(0.0), &s.section))
    }

    /// Nearest axis point to `q`, searched from `hint` (the segment of the last
    /// answer): walks to neighbouring segments while they are nearer, so it finds
    /// the local minimum of the distance next to the hint: the right one where the
    /// axis comes back near itself (a helix). Only when the local answer is farther
    /// than any point inside the tube can be does it search every segment.
    #[inline]
    pub fn project(&self, q: &Vec3, hint: Hint) -> AxisPoint {
        let local = self.project_local(q, hint);
        if local.dist <= self.lost_dist_m {
            return local;
        }
        let global = self.project_global(q);
        if global.dist < local.dist {
            global
        } else {
            local
        }
    }

    /// The warm-started local search alone (see [`Axis::project`]).
    #[inline]
    pub fn project_local(&self, q: &Vec3, hint: Hint) -> AxisPoint {
        self.local_with::<true>(q, hint)
    }

    /// [`Axis::project`] for a contact sphere: the same point, distance and
    /// segment, but `s` is NaN where it would cost a computation (inside an
    /// arc or a cubic). Where the contact needs it after all (a section
    /// boundary inside the segment, an open section's rim), project again
    /// with [`Axis::project`].
    #[inline]
    pub fn project_contact(&self, q: &Vec3, hint: Hint) -> AxisPoint {
        let local = self.local_with::<false>(q, hint);
        if local.dist <= self.lost_dist_m {
            local
        } else {
            self.project(q, hint)
        }
    }

    /// The section holding all of segment `seg`, or `None` when a section
    /// boundary falls inside it (then look it up by chute length).
    #[inline]
    pub fn section_of_segment(&self, seg: usize) -> Option<&Section> {
        match self.seg_span.get(seg) {
            Some(&k) if k != usize::MAX => Some(&self.spans[k].section),
            _ => None,
        }
    }

    #[inline]
    fn local_with<const SIGMA: bool>(&self, q: &Vec3, hint: Hint) -> AxisPoint {
        let n = self.segs.len();
        let mut i = hint.0.min(n - 1);
        let mut best = self.segs[i].project_with::<SIGMA>(q);
        // Walk at most the whole axis; in practice one or two steps.
        for _ in 0..n {
            let next = match best.clamped {
                1 if i + 1 < n => i + 1,
                -1 if i > 0 => i - 1,
                _ => break,
            };
            let cand = self.segs[next].project_with::<SIGMA>(q);
            if cand.dist2 < best.dist2 - 1e-18 {
                i = next;
                best = cand;
            } else {
                break;
            }
        }
        self.answer(i, &best)
    }

    /// Nearest point over every segment: the fallback when lost, and the reference
    /// where no hint is known.
    pub fn project_global(&self, q: &Vec3) -> AxisPoint {
        let mut best_i = 0;
        let mut best = self.segs[0].project(q);
        for (i, g) in self.segs.iter().enumerate().skip(1) {
            let cand = g.project(q);
            if cand.dist2 < best.dist2 {
                best = cand;
                best_i = i;
            }
        }
        self.answer(best_i, &best)
    }

    #[inline]
    fn answer(&self, i: usize, l: &Local) -> AxisPoint {
        AxisPoint {
            s: self.segs[i].s0 + l.sigma,
            point: l.point,
            dist: l.dist2.sqrt(),
            seg: i,
        }
    }

    /// Height difference between the start and the end (m, positive going down).
    pub fn drop_m(&self) -> f64 {
        self.point_at(0.0).z - self.point_at(self.length_m).z
    }

    /// Chute lengths where a real segment starts (joints), 0 first.
    pub fn joints(&self) -> impl Iterator<Item = f64> + '_ {
        self.segs[1..self.segs.len() - 1].iter().map(|g| g.s0)
    }

    /// True when the axis came from CAD points (a spline).
    pub fn is_spline(&self) -> bool {
        matches!(self.segs[1].shape, Shape::Cubic { .. })
    }
}
