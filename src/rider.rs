//! Riders: the presets (docs/model.md, "The rider") and custom riders, as rigid bodies touching
//! the wall with contact spheres (heels, shoulder blades).
//!
//! Body frame: x forward (feet first), y left, z up out of the belly; sphere
//! centres are relative to the centre of mass.
//!
//! # Contact stiffness and damping
//! No published values exist that we could find. We choose them from two targets:
//! - **Stiffness** `k` (N/m per contact): the static penetration
//!   `δ = m g / (n k)` should be about 1 cm. For the adult, `k = 2·10⁴ N/m` with
//!   three contacts gives `δ = 75·9.81 / (3·2·10⁴) = 1.23 cm`. `k` scales with
//!   mass so every preset sinks the same 1.23 cm.
//! - **Damping** `c` (N·s/m², the seed's `c·u·du/dt`): linearised about the
//!   static penetration the damping coefficient is `c·δ`. We set it to a damping
//!   ratio `ζ = 0.3` for one contact carrying `m/n`:
//!   `c = 2 ζ sqrt(k m / n) / δ`, so a landing decays by `exp(-2πζ/sqrt(1-ζ²))`
//!   ≈ 0.14 per oscillation: gone within a few oscillations. For the adult,
//!   `c ≈ 3.46·10⁴ N·s/m²`. With `k ∝ m`, `sqrt(k m) ∝ m` and `δ` is the same
//!   for every preset, so `c ∝ m` and every preset has the same ζ.
//!
//! # The body hull
//! Three points carry a rider lying on its back, but nothing stops a rigid
//! triangle from tipping over its heel-to-shoulder line and turning face down,
//! with the centre of mass then outside the tube. A real body would meet the wall
//! with its side or belly. The hull is one more sphere, centred at the centre of
//! mass, with the same contact law: by default two thirds of the depth of the
//! back below the centre of mass (0.10 m for the adult), so it touches only when
//! the rider is turned far over or pressed some 5 cm deeper than at rest (beyond
//! 5 g). When it touches it counts in `contacts` like any contact zone (so a
//! turned-over rider lying on the wall is not airborne). `hull_radius_m: 0`
//! removes it.
//!
//! # Air drag
//! The full model pulls the centre of mass back with `½ ρ C_d A |v| v` in still
//! air. Nothing published gives the drag of a water-slide rider that we could
//! find; we build `C_d·A` from the body instead:
//! - `A`, the frontal area of a body lying on its back and moving feet first,
//!   is taken as shoulder breadth × body depth (arms crossed on the chest, the
//!   feet and head within that box): 0.41 × 0.24 m for the adult, 0.27 × 0.15 m
//!   for the 25 kg child, 0.45 × 0.31 m for the 120 kg rider. These are round
//!   figures of the size anthropometric surveys report (adult men: biacromial
//!   breadth about 0.40 m, chest depth about 0.25 m; children of 7 to 8 years
//!   about 0.27 m and 0.15 m), not values read from one table; the heavy
//!   rider's depth is the adult's grown with the extra mass.
//! - `C_d = 0.8`: a blunt body in line with the flow, some four to seven of its
//!   widths long, has a drag coefficient of about 0.8 to 1 on its end area
//!   (Hoerner, Fluid-Dynamic Drag, 1965, for cylinders in axial flow); a body
//!   is rounder than a cylinder's flat end and less than that, so we take the
//!   low end. The uncertainty is large, ±30 %.
//!
//! So `C_d·A` is 0.079 m² for the adult, 0.032 m² for the child and 0.112 m² for
//! the heavy rider: per kilogram the child's is 23 % larger than the adult's, and
//! that is why a child comes out slower on a long fast slide (a smaller body
//! has more surface for its mass). A custom rider may give
//! `drag_area_m2`; by default it is the adult's scaled by (mass / 75 kg)^(2/3).
//!
//! # Holding position
//! The full model's preset bodies touch the wall with six spheres
//! ([`FULL_BODY_SPHERES_M`]: heels, buttocks, shoulder blades, the back of the
//! head) over soft tissue that gives [`FULL_BODY_SINK_M`] under the body's
//! weight, and brace against roll with up to [`HOLD_TORQUE_NM_PER_KG`], full
//! at [`HOLD_FULL_EFFORT_RAD`] off the back. The reasons and the sources (none
//! published for the torque or the give; reasoned there) are in
//! docs/model.md, "Holding position".
//!
//! # Tubes and rafts
//! `tube`, `double-tube` and `raft`: rigid bodies with their riders' mass, no
//! bracing, a tube sliding at [`TUBE_FRICTION_FACTOR`] of a body's friction, a raft at
//! [`RAFT_FRICTION_FACTOR`];
//! masses, inertias and drag areas with their reasons in docs/model.md,
//! "Tubes and rafts". The seed model touches with their rigid rings of
//! spheres (`spheres_m`); the full model with their inflated tube
//! ([`Inflated`], [`crate::sim::inflated`]):
//! - **Pressure**: [`TUBE_INFLATION_KPA`] (2.0 psi) for a tube,
//!   [`RAFT_INFLATION_KPA`] (2.5 psi) for a raft. No water-park tube's or
//!   raft's pressure is published that we could find; boat-towed ring tubes
//!   are inflated to about 2 psi and rafts and inflatable boats to 2.5 psi
//!   (docs/validation/sources.md, items 5h-5k).
//! - **Tube**: the ring 1.08 m across with the published 10.5 in tube
//!   ([`TUBE_CROSS_SECTION_RADIUS_M`]), sampled at 16 azimuths; the raft's
//!   rim keeps the seed's 0.85 m ring and 0.15 m, with its floor as one more
//!   sample.
//! - **Damping**: Hunt and Crossley's `χ` = [`INFLATED_DAMPING_S_PER_M`],
//!   the full model's body's `c / k` (2.02 s/m, "Holding position"): the air
//!   in the tube is a nearly lossless spring, and what takes a landing's
//!   energy is the riders' bodies seated on it.
//! - **Fold**: a tube's or a raft's halves fold about a line down the chute
//!   against their crossings' wrinkling moment, rising over
//!   [`FOLD_ELASTIC_RAD`] (0.3 rad: the curvature at wrinkling, `p / (2 E
//!   t)`, over the half metre of ring that bends, for a vinyl wall of `E t`
//!   ≈ 10 kN/m).

use crate::geometry::Vec3;
use crate::input::{InputError, Num, Reader, index};
use crate::math::G;
use serde::Serialize;
use serde_json::{Map, Value};

/// Adult contact stiffness per contact (N/m); see the module docs.
pub const ADULT_STIFFNESS_N_PER_M: f64 = 2.0e4;
/// Damping ratio at static load that fixes the default damping; see the module docs.
pub const DAMPING_RATIO: f64 = 0.3;
/// Most contact spheres on a custom rider.
pub const MAX_CONTACT_SPHERES: usize = 7;
/// Slots in the hot loop's fixed arrays: the contact spheres and the hull.
pub const MAX_SPHERES: usize = MAX_CONTACT_SPHERES + 1;
/// Most samples of an inflated vehicle's tube (the double tube's 24).
pub const MAX_SAMPLES: usize = 24;

/// A rider: a rigid body with contact spheres.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rider {
    /// Preset name, or the custom rider's `name` (default "custom").
    pub name: String,
    /// Mass (kg).
    pub mass_kg: f64,
    /// Principal moments of inertia about body x, y, z (kg·m²).
    pub inertia_kgm2: [f64; 3],
    /// Contact sphere centres in the body frame, relative to the centre of mass (m).
    pub spheres_m: Vec<[f64; 3]>,
    /// Radius of every contact sphere (m).
    pub sphere_radius_m: f64,
    /// Radius of the body hull at the centre of mass (m), 0 = none (module docs).
    pub hull_radius_m: f64,
    /// Normal stiffness per contact (N/m).
    pub stiffness_n_per_m: f64,
    /// Normal damping per contact, the seed's `c` in `k·u + c·u·du/dt` (N·s/m²).
    pub damping_ns_per_m2: f64,
    /// Drag area `C_d·A` against the air, lying on the back feet first (m²);
    /// used by the full model only (module docs, "Air drag").
    pub drag_area_m2: f64,
    /// What the rider rides on: its body, a ring tube or a raft. Picks the
    /// slide kind's default water flow (docs/model.md, "Flowing water").
    pub vehicle: Vehicle,
    /// Width of the body (or the tube's, the raft's) in the water (m).
    pub wetted_width_m: f64,
    /// Deepest the body reaches under the water's surface (m): caps the depth
    /// the water's form drag acts on.
    pub body_depth_m: f64,
    /// Friction against the slide's coefficient (full model only): 1 on the
    /// body, [`TUBE_FRICTION_FACTOR`] in a ring tube, [`RAFT_FRICTION_FACTOR`]
    /// on a raft (module docs, "Tubes and rafts").
    pub friction_factor: f64,
    /// Most torque the rider puts into staying on the back (N·m), 0 = passive
    /// (module docs, "Holding position"); full model only.
    pub hold_torque_nm: f64,
    /// Where the full model's body touches the wall, when it differs from
    /// `spheres_m` (the presets: heels, buttocks, shoulder blades and the back
    /// of the head; module docs, "Holding position").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub full_contact: Option<FullContact>,
    /// How the full model's vehicle touches the wall when it is inflated
    /// (the presets `tube`, `double-tube` and `raft`, or a custom vehicle
    /// given `inflation_pressure_kpa`): its tube sampled round the ring
    /// (module docs, "Tubes and rafts"). The seed model keeps `spheres_m`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inflated: Option<Inflated>,
}

/// An inflated vehicle's contact in the full model ([`crate::sim::inflated`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inflated {
    /// Inflation pressure (kPa).
    pub pressure_kpa: f64,
    /// The tube's core sampled round the ring: centres of its cross-section
    /// circles, body frame, from the centre of mass (m).
    pub samples_m: Vec<[f64; 3]>,
    /// The radius of the tube's cross-section (m).
    pub tube_radius_m: f64,
    /// The length of ring each sample stands for (m).
    pub patch_length_m: f64,
    /// How many times the fold line crosses the tube: the crossings each
    /// half folds against; 0 for a vehicle that does not fold.
    pub fold_hinges: u8,
    /// The fold's elastic range (rad).
    pub fold_elastic_rad: f64,
    /// A point of the fold line, body frame (m): the ring's centre.
    pub fold_centre_m: [f64; 3],
    /// Hunt and Crossley's damping `χ` of `N = K √u (1 + χ du/dt)` (s/m).
    pub damping_s_per_m: f64,
}

/// What a rider rides on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Vehicle {
    Body,
    Tube,
    Raft,
}

impl Vehicle {
    pub const ALL: [Vehicle; 3] = [Vehicle::Body, Vehicle::Tube, Vehicle::Raft];

    pub fn as_str(self) -> &'static str {
        match self {
            Vehicle::Body => "body",
            Vehicle::Tube => "tube",
            Vehicle::Raft => "raft",
        }
    }

    pub fn parse(s: &str) -> Option<Vehicle> {
        Vehicle::ALL.into_iter().find(|v| v.as_str() == s)
    }
}

/// The full model's contact layout of a preset body rider.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FullContact {
    /// Sphere centres, body frame, from the centre of mass (m).
    pub spheres_m: Vec<[f64; 3]>,
    /// Stiffness per contact (N/m): soft tissue, [`FULL_BODY_SINK_M`] under
    /// the weight on the five spheres that carry it lying flat.
    pub stiffness_n_per_m: f64,
    /// Damping per contact, damping ratio [`FULL_BODY_DAMPING_RATIO`] at
    /// static load (N·s/m²).
    pub damping_ns_per_m2: f64,
}

/// The preset names accepted by `--rider` and `options.rider`.
pub const PRESETS: &[&str] = &["adult", "child", "heavy", "tube", "double-tube", "raft"];
/// The presets that are a person on the body.
pub const BODY_PRESETS: &[&str] = &["adult", "child", "heavy"];

impl Rider {
    /// A preset (docs/model.md's table): `adult`, `child` or `heavy` on the
    /// body, or a ring tube, a double tube or a family raft.
    pub fn preset(name: &str) -> Option<Rider> {
        if let Some(r) = vehicle_preset(name) {
            return Some(r);
        }
        // Shoulder breadth and body depth (m) give the frontal area; module
        // docs, "Air drag".
        let (mass, inertia, scale, breadth, depth) = match name {
            "adult" => (75.0, [1.39, 19.5, 20.1], 1.0, 0.41, 0.24),
            "child" => (25.0, [0.167, 2.34, 2.41], 0.6, 0.27, 0.15),
            "heavy" => (120.0, [2.22, 31.2, 32.2], 1.05, 0.45, 0.31),
            _ => return None,
        };
        let scaled = |ps: &[[f64; 3]]| ps.iter().map(|p| p.map(|c| c * scale)).collect::<Vec<_>>();
        let spheres = scaled(&[
            [0.95, 0.0, -0.10],
            [-0.45, 0.15, -0.10],
            [-0.45, -0.15, -0.10],
        ]);
        let radius = 0.05 * scale;
        let mut rider =
            Rider::with_default_contact(name.to_string(), mass, inertia, spheres, radius);
        rider.drag_area_m2 = drag_area(breadth, depth);
        rider.wetted_width_m = breadth;
        rider.body_depth_m = depth;
        rider.hold_torque_nm = HOLD_TORQUE_NM_PER_KG * mass;
        let full = scaled(&FULL_BODY_SPHERES_M);
        let k = mass * G / (FULL_BODY_CARRYING * FULL_BODY_SINK_M);
        let delta = FULL_BODY_SINK_M;
        let c = 2.0 * FULL_BODY_DAMPING_RATIO * (k * mass / FULL_BODY_CARRYING).sqrt() / delta;
        rider.full_contact = Some(FullContact {
            spheres_m: full,
            stiffness_n_per_m: k,
            damping_ns_per_m2: c,
        });
        Some(rider)
    }

    /// A rider whose stiffness and damping follow the module docs' rule.
    pub fn with_default_contact(
        name: String,
        mass_kg: f64,
        inertia_kgm2: [f64; 3],
        spheres_m: Vec<[f64; 3]>,
        sphere_radius_m: f64,
    ) -> Rider {
        let n = spheres_m.len().max(1) as f64;
        let k = default_stiffness(mass_kg);
        let c = default_damping(mass_kg, k, n);
        let hull_radius_m = default_hull_radius(&spheres_m, sphere_radius_m);
        Rider {
            name,
            mass_kg,
            inertia_kgm2,
            spheres_m,
            sphere_radius_m,
            hull_radius_m,
            stiffness_n_per_m: k,
            damping_ns_per_m2: c,
            drag_area_m2: default_drag_area(mass_kg),
            vehicle: Vehicle::Body,
            wetted_width_m: 0.41 * (mass_kg / 75.0).powf(1.0 / 3.0),
            body_depth_m: 0.24 * (mass_kg / 75.0).powf(1.0 / 3.0),
            friction_factor: 1.0,
            hold_torque_nm: HOLD_TORQUE_NM_PER_KG * mass_kg,
            full_contact: None,
            inflated: None,
        }
    }

    /// Reads `"adult"`, `"child"`, `"heavy"` or a custom rider object at `path`.
    pub fn from_json(v: &Value, path: &str) -> Result<Rider, InputError> {
        if let Value::String(name) = v {
            return Rider::preset(name).ok_or_else(|| {
                InputError::one(
                    path,
                    format!(
                        "unknown rider \"{name}\"; expected one of {} or a rider object",
                        PRESETS.join(", ")
                    ),
                )
            });
        }
        let mut r = Reader::new();
        let Some(obj) = r.object(v, path) else {
            return Err(InputError::one(
                path,
                format!(
                    "must be a preset name ({}) or a rider object",
                    PRESETS.join(", ")
                ),
            ));
        };
        r.deny_unknown(obj, path, RIDER_FIELDS);
        let name = r.opt_str(obj, path, "name").unwrap_or("custom").to_string();
        let mass = r.num(obj, path, "mass_kg", Num::Positive { max: 500.0 });
        let inertia = read_inertia(&mut r, obj, path);
        let spheres = read_spheres(&mut r, obj, path);
        let radius = r.num(obj, path, "sphere_radius_m", Num::Positive { max: 0.5 });
        let overrides = Overrides::read(&mut r, obj, path);
        overrides.check(&mut r, path, spheres.as_ref().map(Vec::len));
        if r.has_errors() {
            return Err(r.into_error());
        }
        let (Some(mass), Some(inertia), Some(spheres), Some(radius)) =
            (mass, inertia, spheres, radius)
        else {
            return Err(InputError::one(path, "incomplete rider"));
        };
        let mut rider = Rider::with_default_contact(name, mass, inertia, spheres, radius);
        overrides.apply(&mut rider);
        Ok(rider)
    }

    /// Sphere centres as vectors.
    pub fn spheres(&self) -> impl Iterator<Item = Vec3> + '_ {
        self.spheres_m.iter().map(|p| Vec3::from(*p))
    }

    /// Static penetration under the full weight shared by every sphere (m).
    pub fn static_penetration_m(&self) -> f64 {
        self.mass_kg * G / (self.spheres_m.len() as f64 * self.stiffness_n_per_m)
    }
}

/// The fields a custom rider object may have; any other is an error.
pub const RIDER_FIELDS: &[&str] = &[
    "name",
    "mass_kg",
    "inertia_kgm2",
    "spheres_m",
    "sphere_radius_m",
    "hull_radius_m",
    "stiffness_n_per_m",
    "damping_ns_per_m2",
    "drag_area_m2",
    "vehicle",
    "wetted_width_m",
    "body_depth_m",
    "hold_torque_nm",
    "friction_factor",
    "inflation_pressure_kpa",
];

/// A custom rider's required `inertia_kgm2`, `[Ix, Iy, Iz]`: each principal
/// moment above 0 and at most 1000 kg·m². Errors go to `r`.
fn read_inertia(r: &mut Reader, obj: &Map<String, Value>, path: &str) -> Option<[f64; 3]> {
    match obj.get("inertia_kgm2") {
        None | Some(Value::Null) => {
            r.error(
                crate::input::join(path, "inertia_kgm2"),
                "is required: [Ix, Iy, Iz] in kg·m²",
            );
            None
        }
        Some(v) => {
            let p = crate::input::join(path, "inertia_kgm2");
            r.vec3(v, &p).and_then(|i| {
                if i.iter().all(|&x| x > 0.0 && x <= 1000.0) {
                    Some(i)
                } else {
                    r.error(
                        p,
                        "each principal moment must be greater than 0 and at most 1000 kg·m²",
                    );
                    None
                }
            })
        }
    }
}

/// A custom rider's required `spheres_m`: 1 to [`MAX_CONTACT_SPHERES`]
/// centres, each within 3 m of the centre of mass. Errors go to `r`; a
/// centre that is not a vector is left out (its error reported).
fn read_spheres(r: &mut Reader, obj: &Map<String, Value>, path: &str) -> Option<Vec<[f64; 3]>> {
    let spheres_path = crate::input::join(path, "spheres_m");
    match obj.get("spheres_m") {
        Some(Value::Array(items)) if (1..=MAX_CONTACT_SPHERES).contains(&items.len()) => {
            let mut out = Vec::with_capacity(items.len());
            for (i, item) in items.iter().enumerate() {
                let p = index(&spheres_path, i);
                if let Some(c) = r.vec3(item, &p) {
                    if c.iter().any(|x| x.abs() > 3.0) {
                        r.error(p, "sphere centres must be within 3 m of the centre of mass");
                    }
                    out.push(c);
                }
            }
            Some(out)
        }
        Some(Value::Array(items)) => {
            r.error(
                &spheres_path,
                format!(
                    "needs 1 to {MAX_CONTACT_SPHERES} contact spheres, got {}",
                    items.len()
                ),
            );
            None
        }
        None | Some(Value::Null) => {
            r.error(
                &spheres_path,
                "is required: contact sphere centres [[x, y, z], ...] in m",
            );
            None
        }
        Some(other) => {
            r.error(
                &spheres_path,
                format!(
                    "must be an array of [x, y, z], got {}",
                    crate::input::type_name(other)
                ),
            );
            None
        }
    }
}

/// A custom rider's optional fields: each replaces what
/// [`Rider::with_default_contact`] derived from the mass when given.
struct Overrides {
    hull: Option<f64>,
    k: Option<f64>,
    c: Option<f64>,
    drag: Option<f64>,
    /// `Some(Body)` when the field is absent, `None` when it was invalid.
    vehicle: Option<Vehicle>,
    width: Option<f64>,
    depth: Option<f64>,
    hold: Option<f64>,
    friction_factor: Option<f64>,
    inflation: Option<f64>,
}

impl Overrides {
    /// Reads the optional fields, in the order their errors are reported.
    fn read(r: &mut Reader, obj: &Map<String, Value>, path: &str) -> Overrides {
        let hull = r.opt_num(obj, path, "hull_radius_m", Num::NonNegative { max: 1.0 });
        let k = r.opt_num(obj, path, "stiffness_n_per_m", Num::Positive { max: 1e8 });
        let c = r.opt_num(
            obj,
            path,
            "damping_ns_per_m2",
            Num::NonNegative { max: 1e9 },
        );
        let drag = r.opt_num(obj, path, "drag_area_m2", Num::NonNegative { max: 5.0 });
        let vehicle = match r.opt_str(obj, path, "vehicle") {
            None => Some(Vehicle::Body),
            Some(v) => Vehicle::parse(v).or_else(|| {
                r.error(
                    crate::input::join(path, "vehicle"),
                    format!("unknown vehicle \"{v}\"; expected \"body\", \"tube\" or \"raft\""),
                );
                None
            }),
        };
        let size = Num::Positive { max: 10.0 };
        let width = r.opt_num(obj, path, "wetted_width_m", size);
        let depth = r.opt_num(obj, path, "body_depth_m", size);
        let hold = r.opt_num(
            obj,
            path,
            "hold_torque_nm",
            Num::NonNegative { max: 1000.0 },
        );
        let friction_factor =
            r.opt_num(obj, path, "friction_factor", Num::NonNegative { max: 5.0 });
        let inflation = r.opt_num(
            obj,
            path,
            "inflation_pressure_kpa",
            Num::Positive {
                max: MAX_INFLATION_KPA,
            },
        );
        Overrides {
            hull,
            k,
            c,
            drag,
            vehicle,
            width,
            depth,
            hold,
            friction_factor,
            inflation,
        }
    }

    /// Errors of fields that are valid alone but not together with the
    /// rest: an inflation pressure needs a tube or a raft, with at least
    /// three spheres round its ring.
    fn check(&self, r: &mut Reader, path: &str, spheres: Option<usize>) {
        if self.inflation.is_none() {
            return;
        }
        let p = crate::input::join(path, "inflation_pressure_kpa");
        if self.vehicle == Some(Vehicle::Body) {
            r.error(
                &p,
                "only a vehicle is inflated: give \"vehicle\": \"tube\" or \"raft\"",
            );
        }
        if let Some(n) = spheres.filter(|&n| n < 3) {
            r.error(
                p,
                format!(
                    "an inflated vehicle needs at least 3 contact spheres round its ring, got {n}"
                ),
            );
        }
    }

    /// Puts the given fields into `rider`. A stiffness without a damping
    /// recomputes the default damping from it; a vehicle other than the body
    /// holds no torque and a tube slides on its own friction factor, unless
    /// those fields are given too; an inflation pressure makes the spheres
    /// the full model's inflated tube ([`inflated_custom`]).
    fn apply(self, rider: &mut Rider) {
        let mass = rider.mass_kg;
        if let Some(k) = self.k {
            rider.stiffness_n_per_m = k;
            if self.c.is_none() {
                rider.damping_ns_per_m2 = default_damping(mass, k, rider.spheres_m.len() as f64);
            }
        }
        if let Some(c) = self.c {
            rider.damping_ns_per_m2 = c;
        }
        if let Some(h) = self.hull {
            rider.hull_radius_m = h;
        }
        if let Some(d) = self.drag {
            rider.drag_area_m2 = d;
        }
        if let Some(v) = self.vehicle {
            rider.vehicle = v;
            if v != Vehicle::Body {
                rider.hold_torque_nm = 0.0;
            }
            rider.friction_factor = vehicle_friction_factor(v);
        }
        for (field, x) in [
            (&mut rider.wetted_width_m, self.width),
            (&mut rider.body_depth_m, self.depth),
            (&mut rider.hold_torque_nm, self.hold),
            (&mut rider.friction_factor, self.friction_factor),
        ] {
            if let Some(x) = x {
                *field = x;
            }
        }
        if let Some(p) = self.inflation {
            rider.inflated = Some(inflated_custom(rider, p));
        }
    }
}

/// The full model's touch points of the adult body (module docs, "Holding
/// position"), x towards the feet, z out of the belly: both heels, the
/// buttocks, both shoulder blades and the back of the head, which sits 4 cm
/// off the wall plane and touches when the head is thrown back or the body
/// lands. The child's and the heavy rider's are scaled like the seed's.
pub const FULL_BODY_SPHERES_M: [[f64; 3]; 6] = [
    [0.95, 0.09, -0.10],
    [0.95, -0.09, -0.10],
    [0.05, 0.0, -0.10],
    [-0.45, 0.15, -0.10],
    [-0.45, -0.15, -0.10],
    [-0.78, 0.0, -0.06],
];

/// How far the full model's body sinks into the wall lying at rest (m): the
/// soft tissue over heels, buttocks and shoulder blades (module docs,
/// "Holding position"). The seed's rigid spheres sink 1.2 cm.
pub const FULL_BODY_SINK_M: f64 = 0.025;
/// The full body's spheres that carry it lying flat: all but the head.
pub const FULL_BODY_CARRYING: f64 = 5.0;
/// Damping ratio of the full body's soft tissue at static load.
pub const FULL_BODY_DAMPING_RATIO: f64 = 0.5;

/// Most torque a rider puts into staying on the back, per kilogram of body
/// (N·m/kg): module docs, "Holding position".
pub const HOLD_TORQUE_NM_PER_KG: f64 = 0.5;
/// A ring tube's friction against the slide's coefficient (which is a
/// body's): module docs, "Tubes and rafts".
pub const TUBE_FRICTION_FACTOR: f64 = 0.5;
/// A raft's friction against the slide's coefficient: 1.25, the validation
/// set's global fit (docs/validation/fit.md: 1.25 ± 15 % with the friction,
/// the only two parameters the set determines). No published value exists;
/// a raft's floor, pressed flat over a patch far larger than a body's, drags
/// more than a body in the same film. The fit rests on Ricochet Rapids'
/// two figures alone (docs/validation.md, "The global fit").
pub const RAFT_FRICTION_FACTOR: f64 = 1.25;

/// The friction factor a vehicle slides with by default.
pub fn vehicle_friction_factor(v: Vehicle) -> f64 {
    match v {
        Vehicle::Body => 1.0,
        Vehicle::Tube => TUBE_FRICTION_FACTOR,
        Vehicle::Raft => RAFT_FRICTION_FACTOR,
    }
}
/// One pound per square inch (kPa).
const PSI_KPA: f64 = 6.894_757;
/// A ring tube's inflation pressure (kPa): 2.0 psi (module docs, "Tubes and
/// rafts").
pub const TUBE_INFLATION_KPA: f64 = 2.0 * PSI_KPA;
/// A raft's inflation pressure (kPa): 2.5 psi.
pub const RAFT_INFLATION_KPA: f64 = 2.5 * PSI_KPA;
/// The radius of a ring tube's cross-section (m): half its published 10.5 in.
pub const TUBE_CROSS_SECTION_RADIUS_M: f64 = 0.5 * 10.5 * 0.0254;
/// Hunt and Crossley's damping `χ` of an inflated tube (s/m): the full
/// model's body's `c / k` (module docs, "Tubes and rafts").
pub const INFLATED_DAMPING_S_PER_M: f64 = 2.0;
/// How far a half of a ring tube folds before its crossings hold their
/// most moment (rad): module docs, "Tubes and rafts".
pub const FOLD_ELASTIC_RAD: f64 = 0.3;
/// Highest inflation pressure a custom vehicle may give (kPa): a documented
/// limit, some ten times a tube's.
pub const MAX_INFLATION_KPA: f64 = 100.0;
/// How far the body is turned off its back about its long axis when the
/// rider's effort is full (rad): 20°.
pub const HOLD_FULL_EFFORT_RAD: f64 = 0.35;
/// Damping ratio of the effort about the long axis.
pub const HOLD_DAMPING_RATIO: f64 = 0.5;

/// A ring tube, a double tube or a family raft with its riders (module docs,
/// "Tubes and rafts"); `None` for other names.
fn vehicle_preset(name: &str) -> Option<Rider> {
    use std::f64::consts::PI;
    let ring = |n: usize, radius: f64, z: f64| -> Vec<[f64; 3]> {
        (0..n)
            .map(|k| {
                let a = 2.0 * PI * k as f64 / n as f64;
                [radius * a.cos(), radius * a.sin(), z]
            })
            .collect()
    };
    // mass, inertia, spheres, sphere radius, C_d·A, wetted width, depth
    let (vehicle, mass, inertia, spheres, radius, drag, width, depth) = match name {
        "tube" => (
            Vehicle::Tube,
            83.0,
            [4.4, 8.2, 7.7],
            ring(6, 0.42, -0.13),
            0.12,
            0.48,
            1.08,
            0.26,
        ),
        "double-tube" => {
            let mut s = vec![[0.9, 0.0, -0.13], [-0.9, 0.0, -0.13], [0.0, 0.0, -0.13]];
            for x in [0.5, -0.5] {
                for y in [0.4, -0.4] {
                    s.push([x, y, -0.13]);
                }
            }
            (
                Vehicle::Tube,
                164.0,
                [8.8, 57.0, 56.0],
                s,
                0.12,
                0.55,
                1.04,
                0.26,
            )
        }
        "raft" => {
            let mut s = vec![[0.0, 0.0, -0.10]];
            s.extend(ring(6, 0.85, -0.10));
            (
                Vehicle::Raft,
                335.0,
                [88.6, 88.6, 149.0],
                s,
                0.15,
                1.0,
                2.0,
                0.30,
            )
        }
        _ => return None,
    };
    let mut r = Rider::with_default_contact(name.to_string(), mass, inertia, spheres, radius);
    r.vehicle = vehicle;
    r.drag_area_m2 = drag;
    r.wetted_width_m = width;
    r.body_depth_m = depth;
    r.hold_torque_nm = 0.0;
    r.friction_factor = vehicle_friction_factor(vehicle);
    r.inflated = Some(inflated_preset(name)?);
    Some(r)
}

/// The full model's inflated tube of a vehicle preset (module docs, "Tubes
/// and rafts"): a ring tube of 1.08 m across its 10.5 in (0.267 m) tube,
/// sampled at 16 azimuths; a double tube of two such rings of 0.387 m (core)
/// side by side, 12 samples each; a raft's rim of 0.85 m and 0.15 m, 16
/// samples, and its floor as one more, where the seed's spheres are.
fn inflated_preset(name: &str) -> Option<Inflated> {
    use std::f64::consts::PI;
    let ring = |n: usize, x: f64, radius: f64, z: f64| -> Vec<[f64; 3]> {
        (0..n)
            .map(|k| {
                let a = 2.0 * PI * k as f64 / n as f64;
                [x + radius * a.cos(), radius * a.sin(), z]
            })
            .collect()
    };
    let tube = TUBE_CROSS_SECTION_RADIUS_M;
    let (pressure_kpa, samples_m, tube_radius_m, patch_length_m, fold_hinges, z) = match name {
        "tube" => {
            let core = 0.54 - tube;
            let s = ring(16, 0.0, core, -0.13);
            (
                TUBE_INFLATION_KPA,
                s,
                tube,
                2.0 * PI * core / 16.0,
                2,
                -0.13,
            )
        }
        "double-tube" => {
            let core = 0.52 - tube;
            let x = 1.02 - 0.52;
            let mut s = ring(12, x, core, -0.13);
            s.extend(ring(12, -x, core, -0.13));
            (
                TUBE_INFLATION_KPA,
                s,
                tube,
                2.0 * PI * core / 12.0,
                4,
                -0.13,
            )
        }
        "raft" => {
            let mut s = ring(16, 0.0, 0.85, -0.10);
            s.push([0.0, 0.0, -0.10]);
            (
                RAFT_INFLATION_KPA,
                s,
                0.15,
                2.0 * PI * 0.85 / 16.0,
                2,
                -0.10,
            )
        }
        _ => return None,
    };
    Some(Inflated {
        pressure_kpa,
        samples_m,
        tube_radius_m,
        patch_length_m,
        fold_hinges,
        fold_elastic_rad: FOLD_ELASTIC_RAD,
        fold_centre_m: [0.0, 0.0, z],
        damping_s_per_m: INFLATED_DAMPING_S_PER_M,
    })
}

/// A custom vehicle's inflated tube (`inflation_pressure_kpa`): its contact
/// spheres read as the tube's cross-sections round the ring, in order, each
/// standing for an equal share of the ring's length (the closed polyline
/// through them); a tube folds about its centre (two crossings), a raft does
/// not.
fn inflated_custom(rider: &Rider, pressure_kpa: f64) -> Inflated {
    let s = &rider.spheres_m;
    let n = s.len();
    let perimeter: f64 = (0..n)
        .map(|i| (Vec3::from(s[(i + 1) % n]) - Vec3::from(s[i])).norm())
        .sum();
    let centre = s.iter().map(|p| Vec3::from(*p)).sum::<Vec3>() / n as f64;
    Inflated {
        pressure_kpa,
        samples_m: s.clone(),
        tube_radius_m: rider.sphere_radius_m,
        patch_length_m: perimeter / n as f64,
        fold_hinges: 2,
        fold_elastic_rad: FOLD_ELASTIC_RAD,
        fold_centre_m: centre.into(),
        damping_s_per_m: INFLATED_DAMPING_S_PER_M,
    }
}

/// Two thirds of the depth of the back (the lowest sphere surface) below the
/// centre of mass; 0 when the spheres are not below it (module docs).
pub fn default_hull_radius(spheres_m: &[[f64; 3]], sphere_radius_m: f64) -> f64 {
    let depth = spheres_m.iter().map(|p| -p[2]).fold(f64::MIN, f64::max) + sphere_radius_m;
    if depth > 0.0 { depth * 2.0 / 3.0 } else { 0.0 }
}

/// Drag coefficient of a rider lying feet first, on the frontal area
/// `breadth × depth` (module docs, "Air drag").
pub const DRAG_COEFFICIENT: f64 = 0.8;

/// `C_d·A` (m²) of a rider of shoulder `breadth` and body `depth` (m).
pub fn drag_area(breadth: f64, depth: f64) -> f64 {
    DRAG_COEFFICIENT * breadth * depth
}

/// The drag area of a custom rider that gives none: the adult's, scaled by
/// mass^(2/3) (a body of the adult's shape and density).
pub fn default_drag_area(mass_kg: f64) -> f64 {
    drag_area(0.41, 0.24) * (mass_kg / 75.0).powf(2.0 / 3.0)
}

/// `k` for a rider of `mass_kg`: the adult's, scaled with mass (module docs).
pub fn default_stiffness(mass_kg: f64) -> f64 {
    ADULT_STIFFNESS_N_PER_M * mass_kg / 75.0
}

/// `c` for damping ratio [`DAMPING_RATIO`] at static load (module docs).
pub fn default_damping(mass_kg: f64, k: f64, n: f64) -> f64 {
    let delta = mass_kg * G / (n * k);
    2.0 * DAMPING_RATIO * (k * mass_kg / n).sqrt() / delta
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn presets_sink_about_a_centimetre() {
        for name in BODY_PRESETS {
            let r = Rider::preset(name).unwrap();
            assert_relative_eq!(r.static_penetration_m(), 0.012_262_5, max_relative = 1e-9);
        }
        let adult = Rider::preset("adult").unwrap();
        assert_relative_eq!(adult.damping_ns_per_m2, 34_600.0, max_relative = 1e-3);
    }

    /// The vehicle presets carry their inflated tube for the full model; the
    /// seed model's spheres are the rigid ring's as they were.
    #[test]
    fn vehicle_presets_are_inflated_and_keep_the_seed_ring() {
        for (name, n, hinges) in [("tube", 16, 2), ("double-tube", 24, 4), ("raft", 17, 2)] {
            let r = Rider::preset(name).unwrap();
            let i = r.inflated.as_ref().expect("inflated");
            assert_eq!((i.samples_m.len(), i.fold_hinges), (n, hinges), "{name}");
            assert!(i.samples_m.len() <= MAX_SAMPLES);
        }
        let tube = Rider::preset("tube").unwrap();
        assert_eq!(tube.spheres_m.len(), 6);
        assert_eq!(tube.sphere_radius_m, 0.12);
        assert_relative_eq!(tube.inflated.unwrap().pressure_kpa, 13.789514);
        for name in BODY_PRESETS {
            assert!(Rider::preset(name).unwrap().inflated.is_none());
        }
    }

    fn custom(extra: Value) -> Result<Rider, InputError> {
        let mut v = serde_json::json!({"mass_kg": 80, "inertia_kgm2": [4, 8, 8],
            "spheres_m": [[0.4, 0, -0.1], [0, 0.4, -0.1], [-0.4, 0, -0.1], [0, -0.4, -0.1]],
            "sphere_radius_m": 0.12});
        for (k, x) in extra.as_object().unwrap() {
            v[k] = x.clone();
        }
        Rider::from_json(&v, "options.rider")
    }

    /// A custom tube keeps its own rigid spheres unless it gives an
    /// inflation pressure; then its spheres are the tube's cross-sections
    /// round the ring, each for a quarter of the ring's polyline here, and
    /// it folds about its centre.
    #[test]
    fn a_custom_vehicle_is_inflated_only_when_it_says_so() {
        let rigid = custom(serde_json::json!({"vehicle": "tube"})).unwrap();
        assert!(rigid.inflated.is_none());
        let r =
            custom(serde_json::json!({"vehicle": "tube", "inflation_pressure_kpa": 15})).unwrap();
        let i = r.inflated.expect("inflated");
        assert_eq!(i.samples_m, r.spheres_m);
        assert_eq!(
            (i.pressure_kpa, i.tube_radius_m, i.fold_hinges),
            (15.0, 0.12, 2)
        );
        assert_relative_eq!(i.patch_length_m, 0.4 * 2f64.sqrt(), max_relative = 1e-12);
        assert_eq!(i.fold_centre_m, [0.0, 0.0, -0.1]);
        let raft =
            custom(serde_json::json!({"vehicle": "raft", "inflation_pressure_kpa": 15})).unwrap();
        assert_eq!(raft.inflated.unwrap().fold_hinges, 2);
    }

    /// The inflation pressure's errors name the field and why.
    #[test]
    fn an_inflation_pressure_is_validated() {
        let at = "options.rider.inflation_pressure_kpa";
        for (extra, why) in [
            (
                serde_json::json!({"inflation_pressure_kpa": 15}),
                "only a vehicle is inflated",
            ),
            (
                serde_json::json!({"vehicle": "tube", "inflation_pressure_kpa": 0}),
                "greater than 0",
            ),
            (
                serde_json::json!({"vehicle": "tube", "inflation_pressure_kpa": 101}),
                "at most 100",
            ),
            (
                serde_json::json!({"vehicle": "tube", "inflation_pressure_kpa": "2 psi"}),
                "number",
            ),
        ] {
            let e = custom(extra.clone()).unwrap_err();
            assert_eq!(e.errors[0].field, at, "{extra}");
            assert!(
                e.errors[0].message.contains(why),
                "{extra}: {}",
                e.errors[0].message
            );
        }
        let mut two = serde_json::json!({"mass_kg": 80, "inertia_kgm2": [4, 8, 8],
            "spheres_m": [[0.4, 0, -0.1], [-0.4, 0, -0.1]], "sphere_radius_m": 0.12,
            "vehicle": "raft", "inflation_pressure_kpa": 15});
        let e = Rider::from_json(&two, "options.rider").unwrap_err();
        assert_eq!(e.errors[0].field, at);
        assert!(
            e.errors[0].message.contains("at least 3 contact spheres"),
            "{}",
            e.errors[0].message
        );
        two["inflation_pressure_kpa"] = Value::Null;
        assert!(
            Rider::from_json(&two, "options.rider")
                .unwrap()
                .inflated
                .is_none()
        );
    }

    #[test]
    fn unknown_preset_names_the_field() {
        let e = Rider::from_json(&Value::String("giant".into()), "options.rider").unwrap_err();
        assert_eq!(e.errors[0].field, "options.rider");
        assert!(e.errors[0].message.contains("adult"));
    }
}
