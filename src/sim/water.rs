//! The water flowing down the chute (the full model; docs/model.md, "Flowing
//! water"): its speed, depth and where it lies in the cross-section along the
//! axis, worked out once per ride before the rider starts.
//!
//! # The flow
//! The water is one-dimensional steady open-channel flow in the circular
//! section, worked out by [`super::profile`]: gradually varied flow with the
//! pressure of its depth and Manning's friction (`n` [`MANNING_N`]), fast
//! water downstream from where it enters, slow water upstream from the free
//! end, joined by a hydraulic jump where their specific forces agree; up a
//! climb it cannot top, the water runs as far as its head carries it and the
//! chute above is dry. On a long uniform slope it settles at Manning's
//! normal flow `V = R^(2/3) S^(1/2) / n`. It is never deeper than half the
//! tube or an open section's rim.
//!
//! # In a bend
//! The water's surface lies across the apparent gravity of the water in the
//! cross-section plane, `g − V² κ N` (`κ` the curvature, `N` towards the
//! bend's centre): in a bend it climbs the outer wall by the angle
//! `atan(V² κ / g cos θ)` of a banked free surface.
//!
//! # On the rider
//! A rider slower than the water dams the band of the stream under its
//! width and is pushed by it ([`super::blocking`]); across the stream, and
//! on a rider faster than the water, the drag form `½ ρ_w C_w w h |Δv| Δv`
//! acts, `Δv` the water's velocity less the rider's in the wall's plane, on
//! the rider's width `w` under the local depth `h` (capped at the body's
//! depth; [`WATER_DRAG_COEFFICIENT`]), a quarter of it on a rider faster than
//! the water ([`PLANING_FACTOR`]). Only a rider touching the wall inside the
//! water's wetted arc feels either ([`super::contact::add_full_model`]).

use crate::geometry::{Axis, Vec3};
use crate::math::G;
use crate::rider::Vehicle;

/// Manning's roughness of wet gel-coated fibreglass (s/m^(1/3)). Chow,
/// Open-Channel Hydraulics (1959), table 5-6, gives 0.008-0.010 for lucite
/// and 0.009-0.013 for glass; a slide's gel coat is as smooth, its joints a
/// little rougher: 0.010. No measurement on a slide was found.
pub const MANNING_N: f64 = 0.010;
/// Density of water (kg/m³).
pub const WATER_DENSITY_KG_M3: f64 = 1000.0;
/// Drag coefficient of the rider's body in the water, on its width × the
/// depth it is under the water's surface: 0.2, a passively towed swimmer's.
/// Narita, Nakashima and Takagi (J. Biomech. 54, 2017) measured a towed
/// swimmer's passive drag as 23.5 v² N, and Zamparo et al. (Eur. J. Appl.
/// Physiol. 106, 2009) the frontal area of a towed swimmer as 0.24 m²; so
/// ½ ρ C_d A = 23.5 gives C_d = 0.196, pressure and skin friction together
/// (Barbosa et al., PLoS ONE 2015: 86 % pressure, 14 % friction). A swimmer
/// is wholly under water; a rider on a slide is under a film of a few
/// centimetres, and we take the drag in proportion to the part of the front
/// under it. No measurement of a body in a shallow stream was found.
pub const WATER_DRAG_COEFFICIENT: f64 = 0.2;
/// The share of that drag a rider feels who is faster than the water.
pub const PLANING_FACTOR: f64 = 0.25;
/// The water fed to a slide that gives no `water_flow_lps`, by what its
/// riders ride on (L/s):
/// - on the body, 25 L/s: EN 1069-1 asks at least 1,500 L/min for a standard
///   body slide (its type 3), as quoted by a manufacturer (SIHAG,
///   sihag.de, "Wasserrutschen nach DIN EN 1069") and by Lindemann,
///   Bädertechnik; a 16 m slide built in Rottenburg in 2017 was fed 90 m³/h,
///   the same 25 L/s;
/// - in ring tubes, 40 L/s, and on rafts, 60 L/s: no published figure found.
///   EN 1069-1 asks 900 L/min per 3 m of width for a wide slide (its type 7),
///   that is flow in proportion to the width ridden; a tube slide's channel
///   is about 1.4 m wide against a body slide's 0.8 m, a raft channel 2 m or
///   more, so these scale the body slide's 25 L/s by that width.
pub fn default_flow_lps(vehicle: Vehicle) -> f64 {
    match vehicle {
        Vehicle::Body => 25.0,
        Vehicle::Tube => 40.0,
        Vehicle::Raft => 60.0,
    }
}

/// Spacing of the table along the chute (m).
const DS_M: f64 = 0.1;
/// The slope assumed for the water's entry speed on a start that is level or
/// climbs: a start tub pours the water into the chute at about this
/// normal-flow speed.
const MIN_ENTRY_SLOPE: f64 = 0.01;

/// The water at one chute position.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WaterAt {
    /// Speed along the chute (m/s); 0 where dry.
    pub speed_mps: f64,
    /// Depth at its deepest point (m).
    pub depth_m: f64,
    /// Where its deepest point lies around the cross-section, from the
    /// section's lowest point, positive to the left (rad): the wall angle it
    /// climbs in a bend.
    pub bank_rad: f64,
    /// Half the wetted arc, about the deepest point (rad).
    pub half_arc_rad: f64,
    /// The tube radius there (m).
    pub tube_radius_m: f64,
    /// The hot loop's forms of the same: the direction of the deepest point
    /// from the axis and the chute's tangent (world frame), the cosine of the
    /// half-arc, and the cosine and sine of the angle the rider's half width
    /// spans at the wall.
    pub down: Vec3,
    pub t: Vec3,
    /// Across the section, square to `down` and `t`: the rider's offset from
    /// the water's deepest point along the surface is `r` times its
    /// direction from the axis dotted with this.
    pub across: Vec3,
    /// The wetted area (m²) and half the surface's width (m).
    pub area_m2: f64,
    pub surface_half_width_m: f64,
    pub cos_half_arc: f64,
    pub cos_half_width: f64,
    pub sin_half_width: f64,
}

/// The water along the whole chute, tabulated every [`DS_M`], for one
/// rider: the profile the axis shares between its rides and the angle the
/// rider's half width spans at the wall at each node.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Water {
    table: std::sync::Arc<Table>,
    /// `(cos, sin)` of the rider's half width over the tube radius, node by
    /// node of `table`.
    width: Vec<(f64, f64)>,
}

/// The water's profile along an axis, every `ds_m`, whoever rides it (the
/// rider's half-width fields of [`WaterAt`] are left at 0).
#[derive(Debug, Clone, Default, PartialEq)]
struct Table {
    at: Vec<WaterAt>,
    /// Spacing of `at` (m).
    ds_m: f64,
}

/// The wetted part of a circular section of radius `r` whose water fills the
/// half-arc `beta` about its deepest point: area and hydraulic radius.
fn segment(r: f64, beta: f64) -> (f64, f64) {
    let area = r * r * (beta - beta.sin() * beta.cos());
    let perimeter = 2.0 * r * beta;
    (
        area,
        if perimeter > 0.0 {
            area / perimeter
        } else {
            0.0
        },
    )
}

/// The half-arc whose wetted area is `area` in a section of radius `r`, at
/// most `beta_max`: Newton's method on `r² (β - sin β cos β) = area` (its
/// derivative `2 r² sin² β`) from `guess`, kept inside a bracket that
/// bisection narrows where a Newton step would leave it. From the node
/// before, it converges in a few steps.
pub(crate) fn half_arc_for_area(r: f64, area: f64, beta_max: f64, guess: f64) -> f64 {
    if segment(r, beta_max).0 <= area {
        return beta_max;
    }
    let beta = if guess > 0.0 && guess < beta_max {
        guess
    } else {
        0.5 * beta_max
    };
    super::profile::bracketed_newton(
        (0.0, beta_max),
        beta,
        |beta| {
            let (sin, cos) = beta.sin_cos();
            let f = r * r * (beta - sin * cos) - area;
            (f / (2.0 * r * r * sin * sin), f < 0.0)
        },
        |beta, _| 1e-13 * beta.max(1e-3),
    )
}

/// Manning's normal flow of `q` (m³/s) in a section of radius `r` at slope
/// `slope`: the speed, with the water no deeper than `beta_max`.
pub fn normal_speed(q: f64, r: f64, slope: f64, beta_max: f64) -> f64 {
    // The discharge grows with the wetted arc up to near full: bisect on it.
    let discharge = |beta: f64| {
        let (a, rh) = segment(r, beta);
        a * rh.powf(2.0 / 3.0) * slope.sqrt() / MANNING_N
    };
    let (mut lo, mut hi) = (0.0, beta_max);
    if discharge(hi) <= q {
        let (a, _) = segment(r, hi);
        return q / a;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if discharge(mid) < q {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    q / segment(r, 0.5 * (lo + hi)).0
}

impl Water {
    /// No water anywhere: the seed model's.
    pub fn dry() -> Water {
        Water {
            table: std::sync::Arc::new(Table {
                at: Vec::new(),
                ds_m: DS_M,
            }),
            width: Vec::new(),
        }
    }

    /// Whether there is no water anywhere.
    pub fn is_dry(&self) -> bool {
        self.table.at.iter().all(|w| w.speed_mps == 0.0)
    }

    /// The water down `axis`, each section carrying its own `water_flow_lps`
    /// or `default_lps` where it gives none, for a rider `half_width_m` wide
    /// on each side in the water: the profile of [`super::profile`] on the
    /// circular sections, every [`DS_M`].
    ///
    /// The profile depends on the axis and `default_lps` alone: it is worked
    /// out by the first ride that asks and shared by every later ride on the
    /// same axis ([`Axis::derived`]); each ride adds only its width's angles.
    pub fn along(axis: &Axis, default_lps: f64, half_width_m: f64) -> Water {
        let table = axis.derived(default_lps.to_bits(), |axis| {
            Table::along(axis, default_lps)
        });
        // The angle changes only where the radius does: most nodes reuse it.
        let mut last = (f64::NAN, (0.0, 0.0));
        let width = table
            .at
            .iter()
            .map(|w| {
                if w.tube_radius_m != last.0 {
                    let (sin, cos) = (half_width_m / w.tube_radius_m).sin_cos();
                    last = (w.tube_radius_m, (cos, sin));
                }
                last.1
            })
            .collect();
        Water { table, width }
    }

    /// The water at chute length `s`, interpolated; the ends' beyond the ends.
    #[inline]
    pub fn at(&self, s: f64) -> WaterAt {
        let at = &self.table.at;
        let n = at.len();
        if n == 0 {
            return WaterAt::default();
        }
        let x = (s / self.table.ds_m).clamp(0.0, (n - 1) as f64);
        let i = (x as usize).min(n.saturating_sub(2));
        let j = (i + 1).min(n - 1);
        let lam = x - i as f64;
        let (a, b) = (&at[i], &at[j]);
        let ((ca, sa), (cb, sb)) = (self.width[i], self.width[j]);
        let l = |p: f64, q: f64| p + (q - p) * lam;
        WaterAt {
            speed_mps: l(a.speed_mps, b.speed_mps),
            depth_m: l(a.depth_m, b.depth_m),
            bank_rad: l(a.bank_rad, b.bank_rad),
            half_arc_rad: l(a.half_arc_rad, b.half_arc_rad),
            tube_radius_m: l(a.tube_radius_m, b.tube_radius_m),
            down: a.down + (b.down - a.down) * lam,
            t: a.t + (b.t - a.t) * lam,
            across: a.across + (b.across - a.across) * lam,
            area_m2: l(a.area_m2, b.area_m2),
            surface_half_width_m: l(a.surface_half_width_m, b.surface_half_width_m),
            cos_half_arc: l(a.cos_half_arc, b.cos_half_arc),
            cos_half_width: l(ca, cb),
            sin_half_width: l(sa, sb),
        }
    }
}

impl Table {
    /// The profile down `axis`, each section carrying its own
    /// `water_flow_lps` or `default_lps` where it gives none.
    fn along(axis: &Axis, default_lps: f64) -> Table {
        use super::profile::{self, Circle, Node, Roughness};
        let length = axis.length_m();
        let n = (length / DS_M).ceil() as usize + 1;
        let ds = length / (n - 1) as f64;
        let nodes: Vec<(Node<Circle>, Vec3)> = (0..n)
            .map(|i| {
                let s = i as f64 * ds;
                let sec = axis.section_at(s);
                let r = sec.tube_radius_m;
                let t = axis.tangent_at(s);
                let cos = (1.0 - t.z * t.z).max(0.0).sqrt();
                let node = Node {
                    bed_z_m: axis.point_at(s).z - r * cos,
                    cos_slope: cos,
                    sin_slope: -t.z,
                    flow_m3s: sec.water_flow_lps.unwrap_or(default_lps).max(0.0) / 1000.0,
                    shape: Circle {
                        radius_m: r,
                        max_half_arc: sec.open_angle_rad.min(std::f64::consts::FRAC_PI_2),
                    },
                };
                (node, t)
            })
            .collect();
        let bare: Vec<Node<Circle>> = nodes.iter().map(|(n, _)| *n).collect();
        // Water enters at the normal-flow speed of the entry's slope.
        let entry = |i: usize| {
            let nd = &bare[i];
            let (q, r, max) = (nd.flow_m3s, nd.shape.radius_m, nd.shape.max_half_arc);
            let v = normal_speed(q, r, nd.sin_slope.max(MIN_ENTRY_SLOPE), max);
            half_arc_for_area(r, q / v, max, 0.5 * max)
        };
        let flows = profile::solve(&bare, ds, Roughness(MANNING_N), entry);
        let at = nodes
            .iter()
            .zip(&flows)
            .enumerate()
            .map(|(i, ((node, t), flow))| {
                let s = i as f64 * ds;
                let r = node.shape.radius_m;
                if flow.speed_mps <= 0.0 {
                    return WaterAt {
                        tube_radius_m: r,
                        cos_half_arc: 1.0,
                        t: *t,
                        ..WaterAt::default()
                    };
                }
                let v = flow.speed_mps;
                let beta = flow.level;
                let f = axis.frame_at(s);
                let bank = bank(axis, &f, s, v);
                let (sin_b, cos_b) = bank.sin_cos();
                let down = f.l * sin_b - f.u * cos_b;
                WaterAt {
                    speed_mps: v,
                    depth_m: flow.depth_m,
                    bank_rad: bank,
                    half_arc_rad: beta,
                    tube_radius_m: r,
                    // From the section's lowest point (-u) towards the left
                    // by the bank angle.
                    down,
                    t: *t,
                    across: t.cross(&down),
                    area_m2: node.flow_m3s / v,
                    surface_half_width_m: r * beta.sin(),
                    cos_half_arc: beta.cos(),
                    ..WaterAt::default()
                }
            })
            .collect();
        Table { at, ds_m: ds }
    }
}

/// The angle the water's surface is tilted by in the cross-section at `s` for
/// water at speed `v`: apparent gravity `g − v² κ N` in the plane of the
/// section, measured from the section's lowest point, positive to the left;
/// `f` is the section's frame there.
fn bank(axis: &Axis, f: &crate::geometry::Frame, s: f64, v: f64) -> f64 {
    let h = 0.05;
    let dt = (axis.tangent_at(s + h) - axis.tangent_at(s - h)) / (2.0 * h);
    // dt/ds = κ N; the water feels -v² κ N besides gravity.
    let a = Vec3::new(0.0, 0.0, -G) - dt * (v * v);
    let (al, au) = (a.dot(&f.l), a.dot(&f.u));
    al.atan2(-au)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Design;

    fn family_tube() -> Design {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/designs/family-tube.json"
        ))
        .unwrap();
        Design::from_json_str(&text).unwrap()
    }

    /// Rides on one axis share its profile; each gets its own width's
    /// angles; a copy of the axis works the profile out again and gets the
    /// same water, bit for bit.
    #[test]
    fn the_profile_is_shared_by_the_rides_of_one_axis_and_the_same_as_anew() {
        let d = family_tube();
        let (adult, child) = (
            Water::along(&d.axis, 25.0, 0.2),
            Water::along(&d.axis, 25.0, 0.12),
        );
        assert!(std::sync::Arc::ptr_eq(&adult.table, &child.table));
        assert_ne!(adult.width, child.width);
        let tube = Water::along(&d.axis, 40.0, 0.2);
        assert!(!std::sync::Arc::ptr_eq(&adult.table, &tube.table));
        let fresh = d.axis.clone();
        let again = Water::along(&fresh, 25.0, 0.2);
        assert!(!std::sync::Arc::ptr_eq(&adult.table, &again.table));
        assert_eq!(adult, again);
        for s in [0.0, 10.37, 45.5, 90.0] {
            assert_eq!(adult.at(s), again.at(s));
            assert!(adult.at(s).speed_mps > 0.0);
        }
    }
}
