//! The water's profile along the chute: one-dimensional gradually varied
//! flow with the pressure of its depth, fast (supercritical) flow worked
//! downstream from where the water enters, slow (subcritical) flow worked
//! upstream from the free end, and the two joined by a hydraulic jump where
//! their specific forces agree (docs/model.md, "Flowing water").
//!
//! # The equations
//! At every node the water's total head is its bed's height, the pressure
//! of its depth and its speed's head,
//!
//! ```text
//! H = z_b + y cos θ + V² / 2g,     V = Q / A(y),
//! ```
//!
//! `y` the depth at the section's deepest point (normal to the bed, so its
//! pressure carries `g cos θ`), `z_b` the height of the section's lowest
//! point and `θ` the chute's slope. Along the chute the head falls by
//! Manning's friction slope, `dH/ds = −n² V² / R^(4/3)`, `R = A / P`: the
//! standard step method of Chow, *Open-Channel Hydraulics* (1959), ch. 10
//! ("Computation of gradually varied flow"), with the friction slope the
//! mean of the two ends of each step. Given the head at a node, the depth
//! there is the root of the specific energy `E(y) = y cos θ + Q² / 2g A²`,
//! which has two: the shallow (supercritical) one below the critical depth,
//! where `E` is least (`g cos θ A³ = Q² T`, `T` the surface's width), and
//! the deep (subcritical) one above it.
//!
//! # Controls and the jump
//! - The **forward pass** starts where the water enters, at the larger of
//!   the normal and the critical speed of the entry's slope (a start tub
//!   pours the water over its lip), and takes the shallow root downstream.
//!   Where the head left is less than the critical energy (the flow would
//!   have to pass critical), on a falling or level stretch the water is
//!   taken at its critical depth; on a climb it runs up as a thin tongue
//!   whose speed only its head carries, `V² = 2g (H − z_b)` less friction,
//!   and above the height its energy reaches the chute is dry. Downstream of
//!   a dry stretch it stays dry until a section whose flow differs from the
//!   one before (a new inlet) feeds water again.
//! - The **backward pass** starts at the free end at the critical depth (a
//!   free overfall) and takes the deep root upstream. Where the head is less
//!   than the critical energy (a steep stretch, on which slow flow cannot
//!   exist) it is floored at critical, which makes every break from steep to
//!   mild a control; where the deep root would be deeper than the section
//!   allows (a pond that would overflow the tube, such as the foot of a loop
//!   whose top lies far above the free end), no slow flow is controlled from
//!   downstream until a steep stretch upstream starts it again.
//! - **Joining them:** where both passes give water, the one with the larger
//!   specific force `M = g cos θ A ȳ + Q² / A` (`ȳ` the centroid's depth
//!   below the surface) holds: a jump stands where the two agree (Chow
//!   1959, ch. 15, and the US Army Corps of Engineers' HEC-RAS Hydraulic
//!   Reference Manual, "Mixed flow regime", which computes both profiles and
//!   compares their specific forces the same way). The forward pass takes
//!   the joined state as it goes on, so a pond behind a small rise carries
//!   its water over the crest.

use crate::math::G;

/// Manning's roughness the profile uses (s/m^(1/3)); the module that builds
/// the nodes passes its own.
#[derive(Debug, Clone, Copy)]
pub struct Roughness(pub f64);

/// The wetted part of a section at the level `x` (a shape's own variable:
/// the half-arc for a circle, the depth for a wide channel).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Wetted {
    pub depth_m: f64,
    pub area_m2: f64,
    pub top_width_m: f64,
    pub perimeter_m: f64,
    /// First moment of the area about the surface, `A ȳ` (m³).
    pub moment_m3: f64,
    /// `dA/dx`, `dy/dx` and `dT/dx`.
    pub d_area: f64,
    pub d_depth: f64,
    pub d_top_width: f64,
}

/// A cross-section's shape.
pub trait Shape: Copy {
    /// The wetted part at level `x`, for `0 < x <= max_level()`.
    fn wetted(&self, x: f64) -> Wetted;
    /// The deepest the water may be (a tube's half, an open rim).
    fn max_level(&self) -> f64;
    /// The level whose wetted area is `area` (at most `max_level()`), from a
    /// guess.
    fn level_for_area(&self, area: f64, guess: f64) -> f64;
}

/// A circular section of radius `r`, the level its half-arc about the
/// lowest point, at most `max_half_arc`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    pub radius_m: f64,
    pub max_half_arc: f64,
}

impl Shape for Circle {
    #[inline]
    fn wetted(&self, beta: f64) -> Wetted {
        let r = self.radius_m;
        let (sin, cos) = beta.sin_cos();
        let area = r * r * (beta - sin * cos);
        Wetted {
            depth_m: r * (1.0 - cos),
            area_m2: area,
            top_width_m: 2.0 * r * sin,
            perimeter_m: 2.0 * r * beta,
            moment_m3: 2.0 / 3.0 * r * r * r * sin * sin * sin - r * cos * area,
            d_area: 2.0 * r * r * sin * sin,
            d_depth: r * sin,
            d_top_width: 2.0 * r * cos,
        }
    }

    fn max_level(&self) -> f64 {
        self.max_half_arc
    }

    fn level_for_area(&self, area: f64, guess: f64) -> f64 {
        super::water::half_arc_for_area(self.radius_m, area, self.max_half_arc, guess)
    }
}

/// A channel so wide that its sides do not matter, per metre of width: the
/// textbook case whose profiles have closed forms (used by the tests).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wide {
    pub max_depth_m: f64,
}

impl Shape for Wide {
    fn wetted(&self, y: f64) -> Wetted {
        Wetted {
            depth_m: y,
            area_m2: y,
            top_width_m: 1.0,
            perimeter_m: 1.0,
            moment_m3: 0.5 * y * y,
            d_area: 1.0,
            d_depth: 1.0,
            d_top_width: 0.0,
        }
    }

    fn max_level(&self) -> f64 {
        self.max_depth_m
    }

    fn level_for_area(&self, area: f64, _guess: f64) -> f64 {
        area.min(self.max_depth_m)
    }
}

/// One node of the chute for the profile.
#[derive(Debug, Clone, Copy)]
pub struct Node<S: Shape> {
    /// Height of the section's lowest point (m).
    pub bed_z_m: f64,
    /// Cosine of the chute's slope (the depth's pressure carries it).
    pub cos_slope: f64,
    /// The chute's downward slope, `sin θ` (negative on a climb).
    pub sin_slope: f64,
    /// The flow (m³/s); 0 is dry.
    pub flow_m3s: f64,
    pub shape: S,
}

/// Which pass the water at a node came from, and how.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    /// No water.
    Dry,
    /// Fast flow from upstream.
    Supercritical,
    /// Slow flow from downstream.
    Subcritical,
    /// At its critical depth (a control, or the floor of the forward pass).
    Critical,
    /// Running up a climb on its speed alone.
    RunUp,
}

/// The water at one node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flow {
    /// The shape's level (0 where dry).
    pub level: f64,
    pub speed_mps: f64,
    pub depth_m: f64,
    pub regime: Regime,
}

const DRY: Flow = Flow {
    level: 0.0,
    speed_mps: 0.0,
    depth_m: 0.0,
    regime: Regime::Dry,
};

/// The specific energy `y cos θ + Q² / 2g A²` of level `x`, and its
/// derivative in `x`.
#[inline]
fn energy<S: Shape>(n: &Node<S>, x: f64) -> (f64, f64) {
    let w = n.shape.wetted(x);
    let q2 = n.flow_m3s * n.flow_m3s;
    let e = w.depth_m * n.cos_slope + q2 / (2.0 * G * w.area_m2 * w.area_m2);
    let de = w.d_depth * n.cos_slope - q2 * w.d_area / (G * w.area_m2 * w.area_m2 * w.area_m2);
    (e, de)
}

/// The specific force per unit weight density, `cos θ A ȳ + Q² / g A` (m³).
#[inline]
fn force<S: Shape>(n: &Node<S>, x: f64) -> f64 {
    let w = n.shape.wetted(x);
    n.cos_slope * w.moment_m3 + n.flow_m3s * n.flow_m3s / (G * w.area_m2)
}

/// The critical level, where `g cos θ A³ = Q² T`, bracketed and found by
/// Newton's method kept inside the bracket (from `guess`); the section's
/// deepest level if the critical depth lies beyond it.
fn critical_level<S: Shape>(n: &Node<S>, guess: f64) -> f64 {
    let q2 = n.flow_m3s * n.flow_m3s;
    let c = G * n.cos_slope.max(1e-3);
    let f = |x: f64| {
        let w = n.shape.wetted(x);
        let a3 = w.area_m2 * w.area_m2 * w.area_m2;
        (c * a3 - q2 * w.top_width_m, w)
    };
    let max = n.shape.max_level();
    if f(max).0 <= 0.0 {
        return max;
    }
    let x = if guess > 0.0 && guess < max {
        guess
    } else {
        0.5 * max
    };
    bracketed_newton(
        (0.0, max),
        x,
        |x| {
            let (fx, w) = f(x);
            let df = 3.0 * c * w.area_m2 * w.area_m2 * w.d_area - q2 * w.d_top_width;
            (fx / df, fx < 0.0)
        },
        |_, _| 1e-12 * max,
    )
}

/// Newton's method kept inside the bracket `(lo, hi)` from `x`: `step(x)`
/// gives the Newton step's length (residual over derivative) and whether
/// the root lies above `x`; a step that would leave the bracket bisects
/// it instead. It returns once a step is within `tol(x, hi)` (`hi` as
/// narrowed by that step's `x`), before the bracket is asked: at the root
/// `x` has just become one of its ends, and a step onto it is no reason to
/// bisect. After 100 steps it returns where it is.
#[inline(always)]
pub(crate) fn bracketed_newton(
    (mut lo, mut hi): (f64, f64),
    mut x: f64,
    mut step: impl FnMut(f64) -> (f64, bool),
    tol: impl Fn(f64, f64) -> f64,
) -> f64 {
    for _ in 0..100 {
        let (delta, root_above) = step(x);
        if root_above {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - delta;
        if (newton - x).abs() <= tol(x, hi) {
            return newton;
        }
        x = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
    }
    x
}

/// The level on the branch `(lo, hi)` whose specific energy is `e`
/// (monotonic there: falling on the shallow branch, rising on the deep one),
/// by Newton's method kept inside the bracket.
fn level_for_energy<S: Shape>(
    n: &Node<S>,
    e: f64,
    (lo, hi): (f64, f64),
    rising: bool,
    guess: f64,
) -> f64 {
    let x = if guess > lo && guess < hi {
        guess
    } else {
        0.5 * (lo + hi)
    };
    bracketed_newton(
        (lo, hi),
        x,
        |x| {
            let (ex, de) = energy(n, x);
            let above = ex > e;
            ((ex - e) / de, above != rising)
        },
        |_, hi| 1e-12 * hi.max(1e-9),
    )
}

/// The total head and Manning's friction slope at level `x`, from one look
/// at the section.
#[inline]
fn head_and_slope<S: Shape>(n: &Node<S>, x: f64, roughness: Roughness) -> (f64, f64) {
    let w = n.shape.wetted(x);
    let q2 = n.flow_m3s * n.flow_m3s;
    let v = n.flow_m3s / w.area_m2;
    let r = (w.area_m2 / w.perimeter_m).max(1e-6);
    (
        n.bed_z_m + (w.depth_m * n.cos_slope + q2 / (2.0 * G * w.area_m2 * w.area_m2)),
        roughness.0 * roughness.0 * v * v / r.powf(4.0 / 3.0),
    )
}

/// Manning's friction slope at level `x`.
#[inline]
fn friction_slope<S: Shape>(n: &Node<S>, x: f64, roughness: Roughness) -> f64 {
    let w = n.shape.wetted(x);
    let v = n.flow_m3s / w.area_m2;
    let r = (w.area_m2 / w.perimeter_m).max(1e-6);
    roughness.0 * roughness.0 * v * v / r.powf(4.0 / 3.0)
}

/// A node's critical level and whether its slope is steep (its normal flow
/// faster than critical: the slope beats the friction at critical depth).
#[derive(Debug, Clone, Copy)]
struct Critical {
    level: f64,
    energy: f64,
    steep: bool,
}

/// The profile of the water over `nodes`, spaced `ds_m` apart; `entry(i)`
/// gives the level water enters with at node `i` (the first node and every
/// new inlet).
pub fn solve<S: Shape>(
    nodes: &[Node<S>],
    ds_m: f64,
    roughness: Roughness,
    entry: impl Fn(usize) -> f64,
) -> Vec<Flow> {
    let mut guess = 0.0;
    let crit: Vec<Critical> = nodes
        .iter()
        .map(|n| {
            if n.flow_m3s <= 0.0 {
                return Critical {
                    level: 0.0,
                    energy: 0.0,
                    steep: false,
                };
            }
            let level = critical_level(n, guess);
            guess = level;
            Critical {
                level,
                energy: energy(n, level).0,
                steep: n.sin_slope > friction_slope(n, level, roughness),
            }
        })
        .collect();
    let back = backward(nodes, &crit, ds_m, roughness);
    forward(nodes, &crit, &back, ds_m, roughness, entry)
}

/// The backward pass: the slow flow controlled from downstream at each node
/// (`Some(level)` below critical or at it), `None` where none is.
fn backward<S: Shape>(
    nodes: &[Node<S>],
    crit: &[Critical],
    ds: f64,
    roughness: Roughness,
) -> Vec<Option<(f64, Regime)>> {
    let n = nodes.len();
    let mut out = vec![None; n];
    let mut state: Option<(f64, Regime)> = None;
    for i in (0..n).rev() {
        let node = &nodes[i];
        if node.flow_m3s <= 0.0 {
            state = None;
            continue;
        }
        let floor = Some((crit[i].level, Regime::Critical));
        state = match state {
            // The free end, a node below a dry one, a flow that changed, or
            // a steep stretch after no control: critical.
            None if i == n - 1 || crit[i].steep => floor,
            None => None,
            Some(_) if nodes[i + 1].flow_m3s != node.flow_m3s => floor,
            Some((x1, _)) => {
                let up = &nodes[i + 1];
                let (head, sf1) = head_and_slope(up, x1, roughness);
                let step = |sf0: f64| head + 0.5 * (sf0 + sf1) * ds - node.bed_z_m;
                let max = node.shape.max_level();
                let e_max = energy(node, max).0;
                let sub = |e: f64, guess: f64| -> Option<f64> {
                    if e <= crit[i].energy {
                        None
                    } else if e > e_max {
                        Some(f64::INFINITY)
                    } else {
                        Some(level_for_energy(node, e, (crit[i].level, max), true, guess))
                    }
                };
                match sub(step(sf1), x1) {
                    None => floor,
                    Some(x) if x.is_infinite() => None,
                    Some(x) => match sub(step(friction_slope(node, x, roughness)), x) {
                        None => floor,
                        Some(x) if x.is_infinite() => None,
                        Some(x) => Some((x, Regime::Subcritical)),
                    },
                }
            }
        };
        out[i] = state;
    }
    out
}

/// The forward pass, joined with the backward one by specific force.
fn forward<S: Shape>(
    nodes: &[Node<S>],
    crit: &[Critical],
    back: &[Option<(f64, Regime)>],
    ds: f64,
    roughness: Roughness,
    entry: impl Fn(usize) -> f64,
) -> Vec<Flow> {
    let mut out: Vec<Flow> = Vec::with_capacity(nodes.len());
    for (i, node) in nodes.iter().enumerate() {
        let q = node.flow_m3s;
        let flow = if q <= 0.0 {
            DRY
        } else {
            match out.last() {
                None => entered(node, &crit[i], back[i], entry(i)),
                Some(p) if p.regime == Regime::Dry => {
                    if nodes[i - 1].flow_m3s != q {
                        entered(node, &crit[i], back[i], entry(i))
                    } else {
                        DRY
                    }
                }
                Some(p) => step(&nodes[i - 1], p, node, &crit[i], back[i], ds, roughness),
            }
        };
        out.push(flow);
    }
    out
}

/// The water entering at a node at level `x` (or at critical if that is
/// deeper), joined with the backward pass.
fn entered<S: Shape>(node: &Node<S>, crit: &Critical, back: Option<(f64, Regime)>, x: f64) -> Flow {
    let (x, regime) = if x < crit.level {
        (x, Regime::Supercritical)
    } else {
        (crit.level, Regime::Critical)
    };
    join(node, Some((x, regime)), back)
}

/// One step of the forward pass from node `p0` (water `prev`) to `node`.
fn step<S: Shape>(
    p0: &Node<S>,
    prev: &Flow,
    node: &Node<S>,
    crit: &Critical,
    back: Option<(f64, Regime)>,
    ds: f64,
    roughness: Roughness,
) -> Flow {
    let slow = back.filter(|b| b.1 == Regime::Subcritical);
    match prev.regime {
        Regime::RunUp => return run_up(p0, prev, node, back, ds, roughness),
        // Slow flow goes on as the backward pass has it, or passes critical
        // where that pass is floored (a break to a steep stretch).
        Regime::Subcritical => {
            return join(
                node,
                slow.is_none().then_some((crit.level, Regime::Critical)),
                slow,
            );
        }
        _ => {}
    }
    let (head, sf0) = head_and_slope(p0, prev.level, roughness);
    let e_at = |sf1: f64| head - 0.5 * (sf0 + sf1) * ds - node.bed_z_m;
    let shallow = |e: f64| {
        (e > crit.energy).then(|| level_for_energy(node, e, (0.0, crit.level), false, prev.level))
    };
    let fast = shallow(e_at(sf0))
        .and_then(|x| shallow(e_at(friction_slope(node, x, roughness))))
        .map(|x| (x, Regime::Supercritical));
    if fast.is_some() || slow.is_some() {
        return join(node, fast, back);
    }
    if node.sin_slope < 0.0 {
        // Choked on a climb: the water runs up on what head it has.
        let e = e_at(sf0);
        let v2 = 2.0 * G * e;
        if v2 <= 0.0 {
            return DRY;
        }
        return run_up_flow(node, v2.sqrt(), prev.level);
    }
    join(node, Some((crit.level, Regime::Critical)), back)
}

/// A step up a climb on the water's speed alone: `V² = V₀² − 2g Δz` less
/// friction, dry once nothing is left; a slow flow from downstream (a pond
/// over a small rise) takes over where there is one.
fn run_up<S: Shape>(
    p0: &Node<S>,
    prev: &Flow,
    node: &Node<S>,
    back: Option<(f64, Regime)>,
    ds: f64,
    roughness: Roughness,
) -> Flow {
    if back.is_some_and(|b| b.1 == Regime::Subcritical) {
        return join(node, None, back);
    }
    let sf = friction_slope(p0, prev.level, roughness);
    let v2 = prev.speed_mps * prev.speed_mps - 2.0 * G * (node.bed_z_m - p0.bed_z_m + sf * ds);
    if v2 <= 0.0 {
        return DRY;
    }
    run_up_flow(node, v2.sqrt(), prev.level)
}

fn run_up_flow<S: Shape>(node: &Node<S>, v: f64, guess: f64) -> Flow {
    let level = node.shape.level_for_area(node.flow_m3s / v, guess);
    let w = node.shape.wetted(level);
    Flow {
        level,
        speed_mps: v,
        depth_m: w.depth_m,
        regime: Regime::RunUp,
    }
}

/// The state that holds at a node given the forward pass's candidate and the
/// backward pass's: the larger specific force where both give water, a
/// subcritical state over a critical floor.
fn join<S: Shape>(node: &Node<S>, fwd: Option<(f64, Regime)>, back: Option<(f64, Regime)>) -> Flow {
    let pick = match (fwd, back) {
        (Some(f), Some(b)) if b.1 == Regime::Subcritical => {
            if f.1 == Regime::Supercritical && force(node, f.0) >= force(node, b.0) {
                f
            } else {
                b
            }
        }
        (Some(f), _) => f,
        (None, Some(b)) => b,
        (None, None) => return DRY,
    };
    let w = node.shape.wetted(pick.0);
    Flow {
        level: pick.0,
        speed_mps: node.flow_m3s / w.area_m2,
        depth_m: w.depth_m,
        regime: pick.1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const N: Roughness = Roughness(0.010);

    fn level(len_m: f64, ds: f64, q: f64, bed: impl Fn(f64) -> f64) -> Vec<Node<Wide>> {
        let n = (len_m / ds).round() as usize + 1;
        (0..n)
            .map(|i| {
                let s = i as f64 * ds;
                let slope = (bed(s - 1e-6) - bed(s + 1e-6)) / 2e-6;
                let sin = slope / (1.0 + slope * slope).sqrt();
                Node {
                    bed_z_m: bed(s),
                    cos_slope: (1.0 - sin * sin).sqrt(),
                    sin_slope: sin,
                    flow_m3s: q,
                    shape: Wide { max_depth_m: 0.5 },
                }
            })
            .collect()
    }

    /// The distance upstream of a free overfall at which the H2 curve of a
    /// wide level channel has depth `y`: integrating dy/dx = -S_f / (1 - Fr²),
    /// S_f = n² q² / y^(10/3), Fr² = y_c³ / y³, from the critical depth at the
    /// brink gives [3/13 y^(13/3) - 3/4 y_c³ y^(4/3)] from y_c to y, over n² q².
    fn h2_distance(y: f64, q: f64, n: f64) -> f64 {
        let yc = (q * q / G).cbrt();
        let f = |y: f64| 3.0 / 13.0 * y.powf(13.0 / 3.0) - 0.75 * yc.powi(3) * y.powf(4.0 / 3.0);
        (f(y) - f(yc)) / (n * n * q * q)
    }

    /// A level channel 200 m long, fed slow water, ends in a free overfall:
    /// the profile is the H2 curve, within 2e-4 of the depth of the closed
    /// form from 2 m upstream of the brink on (nearer, the curve turns
    /// vertical and the 0.1 m step cannot follow it).
    #[test]
    fn a_level_channel_to_a_free_overfall_takes_the_h2_curve() {
        let (q, ds, len) = (0.05, 0.1, 200.0);
        let nodes = level(len, ds, q, |_| 0.0);
        let flows = solve(&nodes, ds, N, |_| 1.0);
        let yc = (q * q / G).cbrt();
        assert!(
            (flows.last().unwrap().depth_m - yc).abs() < 1e-9,
            "critical at the brink"
        );
        let mut worst: f64 = 0.0;
        for (i, f) in flows.iter().enumerate() {
            let x = len - i as f64 * ds;
            assert_eq!(
                f.regime,
                if i + 1 == flows.len() {
                    Regime::Critical
                } else {
                    Regime::Subcritical
                }
            );
            if x < 2.0 {
                continue;
            }
            // The closed form's depth at x, by bisection.
            let (mut lo, mut hi) = (yc, 2.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if h2_distance(mid, q, N.0) < x {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            worst = worst.max((f.depth_m / lo - 1.0).abs());
        }
        println!(
            "H2: y_c {yc:.4} m, upstream {:.4} m, worst error {worst:.2e}",
            flows[0].depth_m
        );
        assert!(flows[0].depth_m > 2.0 * yc, "the water deepens upstream");
        assert!(worst < 2e-4, "{worst:e}");
    }

    /// Fast water fed onto a level channel slows (an H3 curve) until it
    /// jumps to the H2 curve from the brink; the depths either side of the
    /// jump are Bélanger's sequent depths, y₂ / y₁ = (√(1 + 8 F₁²) − 1) / 2,
    /// within the change of one 0.1 m step (3 %).
    #[test]
    fn fast_water_on_a_level_channel_jumps_to_its_sequent_depth() {
        let (q, ds, len) = (0.05, 0.1, 100.0);
        let nodes = level(len, ds, q, |_| 0.0);
        let flows = solve(&nodes, ds, N, |_| 0.01);
        let jump = flows
            .windows(2)
            .position(|w| {
                w[0].regime == Regime::Supercritical && w[1].regime == Regime::Subcritical
            })
            .expect("a jump");
        let (y1, y2) = (flows[jump].depth_m, flows[jump + 1].depth_m);
        let f1 = q / y1 / (G * y1).sqrt();
        let sequent = 0.5 * ((1.0 + 8.0 * f1 * f1).sqrt() - 1.0) * y1;
        println!(
            "jump at {:.1} m: {y1:.4} m (F {f1:.2}) to {y2:.4} m, sequent {sequent:.4} m",
            jump as f64 * ds
        );
        assert!(
            jump > 10 && jump + 20 < flows.len(),
            "the jump stands inside the channel"
        );
        assert!((y2 / sequent - 1.0).abs() < 0.03, "{y2} against {sequent}");
        // Upstream of it the water slowed, as the H3 curve does.
        assert!(flows[jump].depth_m > flows[1].depth_m);
    }

    /// Fast water running up a climb it cannot top (frictionless, so the
    /// energy balance is exact): it is dry from the height of its total head
    /// on, within one step's rise; with friction it stops lower.
    #[test]
    fn water_up_a_climb_runs_as_high_as_its_head_and_is_dry_above() {
        let (q, ds) = (0.02, 0.05);
        // 20 m level, then a 10 % climb rising 3 m, then level again.
        let bed = |s: f64| ((s - 20.0).clamp(0.0, 30.0)) * 0.1;
        let nodes = level(60.0, ds, q, bed);
        let y0 = 0.01;
        let head = nodes[0].cos_slope * y0 + q * q / (2.0 * G * y0 * y0);
        for (rough, name) in [(Roughness(1e-9), "frictionless"), (N, "n 0.010")] {
            let flows = solve(&nodes, ds, rough, |_| y0);
            let dry = flows
                .iter()
                .position(|f| f.regime == Regime::Dry)
                .expect("a dry point");
            let top = nodes[dry - 1].bed_z_m;
            println!(
                "{name}: head {head:.4} m, last wet bed {top:.4} m, first dry {:.4} m",
                nodes[dry].bed_z_m
            );
            assert!(
                flows[dry..].iter().all(|f| f.regime == Regime::Dry),
                "dry above"
            );
            if rough.0 < 1e-6 {
                assert!(
                    top <= head && head - top < 0.1 * ds * 1.01 + 1e-9,
                    "{top} {head}"
                );
            } else {
                assert!(top < head - 0.01, "friction takes some of the head");
            }
        }
    }

    /// A small rise the fast water cannot top on its own: the pond behind it
    /// (the slow flow from the free end) fills it and the water goes on
    /// over the crest.
    #[test]
    fn a_pond_carries_the_water_over_a_small_rise() {
        let (q, ds) = (0.05, 0.1);
        let bed = |s: f64| {
            if (40.0..42.0).contains(&s) {
                (s - 40.0) * 0.05
            } else if (42.0..44.0).contains(&s) {
                (44.0 - s) * 0.05
            } else {
                0.0
            }
        };
        let nodes = level(80.0, ds, q, bed);
        let flows = solve(&nodes, ds, N, |_| 0.01);
        assert!(
            flows.iter().all(|f| f.regime != Regime::Dry),
            "wet throughout"
        );
    }
}
