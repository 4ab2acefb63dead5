//! Non-adjacent parts of the axis nearer than their two tube radii plus a wall
//! margin: the tube passes through itself (nearer than the radii) or too near
//! itself to build (within the margin).
//!
//! "Non-adjacent" without a tuned arc-length cut-off: sample `j` counts against
//! sample `i < j` only if the axis *left* the clearance distance of `i` somewhere
//! between them and came back. Neighbours along the axis are always near each
//! other and never count; a helix whose next turn is too close does. Candidate
//! pairs come from a uniform grid hash, so a long design costs O(n), not O(n²).

use super::{Finding, FindingKind, FindingSeverity};
use crate::geometry::AxisSample;
use std::collections::HashMap;

/// Most findings listed; a helix too tight over its whole height is one finding
/// per pair of turns already.
const MAX_FINDINGS: usize = 50;

fn dist(a: &AxisSample, b: &AxisSample) -> f64 {
    let d = [
        a.point_m[0] - b.point_m[0],
        a.point_m[1] - b.point_m[1],
        a.point_m[2] - b.point_m[2],
    ];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// A pair of samples too near each other.
#[derive(Debug, Clone, Copy)]
struct Pair {
    i: usize,
    j: usize,
    /// Distance between the axes minus the two tube radii (m).
    clearance_m: f64,
}

/// A group of neighbouring pairs: one approach of two parts of the axis.
#[derive(Debug, Clone, Copy)]
struct Cluster {
    i: (usize, usize),
    j: (usize, usize),
    worst: f64,
}

/// The self-proximity findings for `samples` (in order of s).
pub fn find(samples: &[AxisSample], margin_m: f64) -> Vec<Finding> {
    let n = samples.len();
    if n < 3 {
        return Vec::new();
    }
    let r_max = samples.iter().map(|p| p.tube_radius_m).fold(0.0, f64::max);
    let reach = 2.0 * r_max + margin_m;
    let cell = |p: &AxisSample| -> (i64, i64, i64) {
        let c = |x: f64| (x / reach).floor() as i64;
        (c(p.point_m[0]), c(p.point_m[1]), c(p.point_m[2]))
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    for (k, p) in samples.iter().enumerate() {
        grid.entry(cell(p)).or_default().push(k);
    }
    let mut pairs = Vec::new();
    let mut near: Vec<usize> = Vec::new();
    for i in 0..n {
        let pi = &samples[i];
        let clear = pi.tube_radius_m + r_max + margin_m;
        // First sample after i that is beyond the clearance distance of i.
        let Some(exit) = (i + 1..n).find(|&k| dist(pi, &samples[k]) > clear) else {
            break;
        };
        let (cx, cy, cz) = cell(pi);
        near.clear();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(v) = grid.get(&(cx + dx, cy + dy, cz + dz)) {
                        near.extend(v.iter().copied().filter(|&j| j > exit));
                    }
                }
            }
        }
        near.sort_unstable();
        for &j in &near {
            let pj = &samples[j];
            let clearance_m = dist(pi, pj) - pi.tube_radius_m - pj.tube_radius_m;
            if clearance_m < margin_m {
                pairs.push(Pair { i, j, clearance_m });
            }
        }
    }
    clusters(&pairs)
        .into_iter()
        .take(MAX_FINDINGS)
        .map(|c| finding(samples, &c, margin_m))
        .collect()
}

/// Groups pairs whose samples neighbour each other on both sides.
fn clusters(pairs: &[Pair]) -> Vec<Cluster> {
    let mut out: Vec<Cluster> = Vec::new();
    for p in pairs {
        let joined = out
            .iter_mut()
            .rev()
            .find(|c| p.i <= c.i.1 + 2 && p.j + 2 >= c.j.0 && p.j <= c.j.1 + 2);
        match joined {
            Some(c) => {
                c.i = (c.i.0.min(p.i), c.i.1.max(p.i));
                c.j = (c.j.0.min(p.j), c.j.1.max(p.j));
                c.worst = c.worst.min(p.clearance_m);
            }
            None => out.push(Cluster {
                i: (p.i, p.i),
                j: (p.j, p.j),
                worst: p.clearance_m,
            }),
        }
    }
    out
}

fn finding(samples: &[AxisSample], c: &Cluster, margin_m: f64) -> Finding {
    let s = |k: usize| samples[k].s_m;
    let through = c.worst < 0.0;
    let (kind, what) = if through {
        (
            FindingKind::SelfIntersection,
            format!(
                "the tube passes through itself ({:.2} m of overlap)",
                -c.worst
            ),
        )
    } else {
        (
            FindingKind::SelfProximity,
            format!(
                "the tubes come within {:.2} m of each other, less than the {margin_m} m wall margin",
                c.worst
            ),
        )
    };
    Finding {
        kind,
        severity: FindingSeverity::Warning,
        from_m: s(c.i.0),
        to_m: s(c.i.1),
        other_from_m: Some(s(c.j.0)),
        other_to_m: Some(s(c.j.1)),
        value: c.worst,
        unit: "m",
        message: format!(
            "{:.1}-{:.1} m and {:.1}-{:.1} m: {what}",
            s(c.i.0),
            s(c.i.1),
            s(c.j.0),
            s(c.j.1)
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Design;
    use serde_json::json;

    /// A helix of radius 4 m descending `pitch_m` per turn, as CAD points.
    fn helix(pitch_m: f64, turns: usize) -> Vec<AxisSample> {
        let r = 4.0;
        let n = turns * 32;
        let pts: Vec<[f64; 3]> = (0..=n)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 32.0;
                [
                    r * a.cos(),
                    r * a.sin(),
                    30.0 - pitch_m * a / std::f64::consts::TAU,
                ]
            })
            .collect();
        Design::from_json(&json!({ "points": pts }))
            .unwrap()
            .axis
            .sample(0.25)
    }

    #[test]
    fn a_helix_with_room_between_turns_is_clear() {
        assert!(find(&helix(3.0, 3), 0.2).is_empty());
    }

    #[test]
    fn a_helix_too_tight_is_found_with_its_clearance() {
        let f = find(&helix(1.1, 3), 0.2);
        assert!(!f.is_empty());
        // Turns 1.1 m apart along the helix axis: nearest points of two turns
        // are about pitch·cos(slope) apart, minus two radii of 0.5 m.
        let worst = f.iter().map(|f| f.value).fold(f64::INFINITY, f64::min);
        assert!(worst > 0.0 && worst < 0.2, "{f:#?}");
        assert!(f.iter().all(|f| f.kind == FindingKind::SelfProximity));
        let g = find(&helix(0.6, 2), 0.2);
        assert!(g.iter().any(|f| f.kind == FindingKind::SelfIntersection));
    }
}
