//! The rider population of a check: a grid of riders × friction × push-off
//! speed, or a seeded random sample of rider mass, friction and push-off.
//!
//! # Reproducible sampling
//! The sample draws from ChaCha8 (crate `chacha20`, RustCrypto), seeded with
//! `seed_from_u64` (rand_core's documented PCG32 expansion of the u64 into the
//! 32-byte key). Both are specified algorithms whose output the crates treat as
//! a value-breaking change, so a seed gives the same cases on every platform.
//! Each draw is a u64 turned into `[0, 1)` as `(x >> 11) · 2⁻⁵³` (here, not by a
//! distribution crate whose algorithm could change); per case in the order mass,
//! friction, push-off. Cases are drawn once, in order, before any ride runs, so
//! the thread count cannot change them.

use crate::geometry::MeasuredFriction;
use crate::geometry::design::{DEFAULT_FRICTION as DEFAULT_FRICTION_SEED, DEFAULT_FRICTION_FULL};
use crate::rider::Rider;
use crate::sim::options::Model;
use chacha20::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use serde::Serialize;

/// One ride of the population.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Position in the population, from 0.
    pub index: usize,
    pub rider: Rider,
    /// Coulomb friction, overriding the design's everywhere.
    pub friction: f64,
    /// Push-off speed along the tangent (m/s).
    pub start_speed_mps: f64,
}

impl Case {
    /// `adult, friction 0.05, push-off 2 m/s`.
    pub fn label(&self) -> String {
        format!(
            "{}, friction {}, push-off {} m/s",
            self.rider.name,
            round(self.friction, 4),
            round(self.start_speed_mps, 3)
        )
    }
}

fn round(x: f64, digits: i32) -> f64 {
    let f = 10f64.powi(digits);
    (x * f).round() / f
}

/// A closed range of a sampled quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Range {
    pub from: f64,
    pub to: f64,
}

/// How the cases are made.
#[derive(Debug, Clone, PartialEq)]
pub enum Population {
    /// Every rider at every friction at every push-off speed (riders outermost).
    Grid {
        riders: Vec<Rider>,
        friction: Vec<f64>,
        start_speed_mps: Vec<f64>,
    },
    /// `count` cases drawn uniformly from the ranges (module docs).
    Sample {
        count: usize,
        seed: u64,
        mass_kg: Range,
        friction: Range,
        start_speed_mps: Range,
    },
}

/// The default grid's riders, friction and push-off speeds: light child to
/// heavy adult, polished to dry (docs/model.md, "The acceptance check").
pub const DEFAULT_RIDERS: &[&str] = &["child", "adult", "heavy"];
/// A check's default riders on a slide built for `vehicle` (the design's
/// `vehicle`): the body presets, both ring tubes, or the raft. Those too wide
/// for the chute are left out (a single-ring slide takes no double tube).
pub fn vehicle_riders(vehicle: crate::rider::Vehicle) -> &'static [&'static str] {
    match vehicle {
        crate::rider::Vehicle::Body => DEFAULT_RIDERS,
        crate::rider::Vehicle::Tube => &["tube", "double-tube"],
        crate::rider::Vehicle::Raft => &["raft"],
    }
}
pub const DEFAULT_FRICTION: &[f64] = &[0.05, 0.08, 0.12];
/// The full model's friction grid: its default 0.06 for a wetted slide with
/// water flowing (docs/model.md, "Friction"), and a third less and a half
/// more, as the seed's grid spans its 0.08 (polished or over-watered to
/// dry).
pub const FULL_DEFAULT_FRICTION: &[f64] = &[0.04, 0.06, 0.09];

/// The default friction grid of `model`.
pub fn default_friction(model: Model) -> &'static [f64] {
    match model {
        Model::Seed => DEFAULT_FRICTION,
        Model::Full => FULL_DEFAULT_FRICTION,
    }
}
pub const DEFAULT_START_SPEEDS_MPS: &[f64] = &[0.0, 1.0, 2.0];
/// A random sample's default spans: the presets' masses (kg), push-off
/// speeds over the grid's span (m/s), friction over the model's grid, and
/// the seed.
pub const DEFAULT_SAMPLE_MASS_KG: (f64, f64) = (25.0, 120.0);
pub const DEFAULT_SAMPLE_START_SPEED_MPS: (f64, f64) = (0.0, 2.0);
pub const DEFAULT_SAMPLE_SEED: u64 = 0;

/// A random sample's default friction span in `model`: its grid's ends.
pub fn default_sample_friction(model: Model) -> (f64, f64) {
    let grid = default_friction(model);
    (grid[0], grid[grid.len() - 1])
}
/// The model's own friction where a design gives none, the nominal of its
/// default grid and sample range (the grid is spread about it).
pub fn model_friction(model: Model) -> f64 {
    match model {
        Model::Seed => DEFAULT_FRICTION_SEED,
        Model::Full => DEFAULT_FRICTION_FULL,
    }
}

/// Where a check's population friction comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum FrictionFrom {
    /// The model's default grid (or a sample's default range).
    ModelDefault,
    /// The options' own values (`friction`, or `sample.friction`).
    Options,
    /// The model's default grid (or range) spread about the friction the
    /// design's `metadata.calibration` records as measured.
    Calibration(MeasuredFriction),
    /// The model's default grid (or range) spread about a friction just
    /// fitted: a comparison's calibrated check (docs/measured.md, "The
    /// calibrated check").
    Fitted(MeasuredFriction),
}

impl FrictionFrom {
    /// How the result names it.
    pub fn as_str(&self) -> &'static str {
        match self {
            FrictionFrom::ModelDefault => "model default",
            FrictionFrom::Options => "options",
            FrictionFrom::Calibration(_) => "design.metadata.calibration",
            FrictionFrom::Fitted(_) => "calibration",
        }
    }

    /// The measured or fitted friction the default is spread about, if it is.
    pub fn measured(&self) -> Option<&MeasuredFriction> {
        match self {
            FrictionFrom::Calibration(m) | FrictionFrom::Fitted(m) => Some(m),
            FrictionFrom::ModelDefault | FrictionFrom::Options => None,
        }
    }
}

/// What [`Population::spread_friction`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// The population's nominal friction before.
    pub nominal: f64,
    /// The nominal after.
    pub to: f64,
    /// `to / nominal`: the factor on every value before.
    pub factor: f64,
}

/// Lightest and heaviest sampled rider (kg): the presets span 25-120 kg and
/// riders are extrapolated from them at most this far (see [`rider_of_mass`]).
pub const SAMPLE_MASS_LIMITS_KG: (f64, f64) = (20.0, 150.0);

impl Default for Population {
    fn default() -> Self {
        Population::default_for(Model::Seed)
    }
}

impl Population {
    /// The default grid of `model`.
    pub fn default_for(model: Model) -> Self {
        Population::Grid {
            riders: DEFAULT_RIDERS
                .iter()
                .filter_map(|n| Rider::preset(n))
                .collect(),
            friction: default_friction(model).to_vec(),
            start_speed_mps: DEFAULT_START_SPEEDS_MPS.to_vec(),
        }
    }
}

impl Population {
    /// The friction the population is spread about, its friction coming
    /// `from` there in `model`: the model's own friction for its default
    /// grid or range, the measured friction for the default spread about
    /// it, and for the options' own values the geometric middle
    /// √(lowest · highest) (the middle of the ends where the lowest is 0).
    pub fn nominal_friction(&self, from: &FrictionFrom, model: Model) -> f64 {
        match from {
            FrictionFrom::ModelDefault => model_friction(model),
            FrictionFrom::Calibration(m) | FrictionFrom::Fitted(m) => m.value,
            FrictionFrom::Options => {
                let ((lo, hi), _) = self.ranges();
                if lo > 0.0 {
                    (lo * hi).sqrt()
                } else {
                    (lo + hi) / 2.0
                }
            }
        }
    }

    /// Moves the population's friction (coming `from` there in `model`) so
    /// that its nominal becomes `to`: every value × `to` / nominal, a grid's
    /// values to 4 decimals, a sample's range ends as they come. The default
    /// grid or range is scaled from the model's own (so spreading it twice
    /// rounds once). `None`, and nothing moved, where the nominal is
    /// already `to`, or 0.
    pub fn spread_friction(
        &mut self,
        from: &FrictionFrom,
        model: Model,
        to: f64,
    ) -> Option<Spread> {
        let nominal = self.nominal_friction(from, model);
        if nominal <= 0.0 || to == nominal {
            return None;
        }
        let (base, k) = match from {
            FrictionFrom::Options => (None, to / nominal),
            _ => (Some(model), to / model_friction(model)),
        };
        match self {
            Population::Grid { friction, .. } => {
                if let Some(m) = base {
                    *friction = default_friction(m).to_vec();
                }
                for f in friction.iter_mut() {
                    *f = round(*f * k, 4);
                }
            }
            Population::Sample { friction, .. } => {
                if let Some(m) = base {
                    let (from, to) = default_sample_friction(m);
                    *friction = Range { from, to };
                }
                friction.from *= k;
                friction.to *= k;
            }
        }
        Some(Spread {
            nominal,
            to,
            factor: to / nominal,
        })
    }

    /// How many cases it makes.
    pub fn len(&self) -> usize {
        match self {
            Population::Grid {
                riders,
                friction,
                start_speed_mps,
            } => riders.len() * friction.len() * start_speed_mps.len(),
            Population::Sample { count, .. } => *count,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Lowest and highest friction and push-off speed, for the audit.
    pub fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let span = |v: &[f64]| {
            v.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                })
        };
        match self {
            Population::Grid {
                friction,
                start_speed_mps,
                ..
            } => (span(friction), span(start_speed_mps)),
            Population::Sample {
                friction,
                start_speed_mps,
                ..
            } => (
                (friction.from, friction.to),
                (start_speed_mps.from, start_speed_mps.to),
            ),
        }
    }

    /// The cases, in a fixed order.
    pub fn cases(&self) -> Vec<Case> {
        match self {
            Population::Grid {
                riders,
                friction,
                start_speed_mps,
            } => {
                let mut out = Vec::with_capacity(self.len());
                for r in riders {
                    for &f in friction {
                        for &v in start_speed_mps {
                            out.push(Case {
                                index: out.len(),
                                rider: r.clone(),
                                friction: f,
                                start_speed_mps: v,
                            });
                        }
                    }
                }
                out
            }
            Population::Sample {
                count,
                seed,
                mass_kg,
                friction,
                start_speed_mps,
            } => {
                let mut rng = ChaCha8Rng::seed_from_u64(*seed);
                let mut draw = |r: &Range| {
                    let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
                    r.from + (r.to - r.from) * u
                };
                (0..*count)
                    .map(|index| {
                        let m = draw(mass_kg);
                        let f = draw(friction);
                        let v = draw(start_speed_mps);
                        Case {
                            index,
                            rider: rider_of_mass(m),
                            friction: f,
                            start_speed_mps: v,
                        }
                    })
                    .collect()
            }
        }
    }
}

/// A rider of `mass_kg` between the presets: sphere positions and radius and
/// the principal moments of inertia interpolated linearly in mass between the
/// two neighbouring presets (child 25 kg, adult 75 kg, heavy 120 kg),
/// extrapolated along the end segments outside them; stiffness and damping by
/// the presets' rule ([`Rider::with_default_contact`]). At a preset's mass it
/// is that preset (but for the name). Meant for `SAMPLE_MASS_LIMITS_KG`.
pub fn rider_of_mass(mass_kg: f64) -> Rider {
    let anchors: Vec<Rider> = DEFAULT_RIDERS
        .iter()
        .filter_map(|n| Rider::preset(n))
        .collect();
    let k = if mass_kg <= anchors[1].mass_kg { 0 } else { 1 };
    let (a, b) = (&anchors[k], &anchors[k + 1]);
    let lam = (mass_kg - a.mass_kg) / (b.mass_kg - a.mass_kg);
    // This form gives each preset's numbers exactly at lam = 0 and 1.
    let mix = |x: f64, y: f64| x * (1.0 - lam) + y * lam;
    let inertia = [0, 1, 2].map(|i| mix(a.inertia_kgm2[i], b.inertia_kgm2[i]));
    let spheres = a
        .spheres_m
        .iter()
        .zip(&b.spheres_m)
        .map(|(p, q)| [0, 1, 2].map(|i| mix(p[i], q[i])))
        .collect();
    Rider::with_default_contact(
        format!("{mass_kg:.1} kg"),
        mass_kg,
        inertia,
        spheres,
        mix(a.sphere_radius_m, b.sphere_radius_m),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_grid_is_27_cases_riders_outermost() {
        let c = Population::default().cases();
        assert_eq!(c.len(), 27);
        assert_eq!(c[0].label(), "child, friction 0.05, push-off 0 m/s");
        assert_eq!(c[26].label(), "heavy, friction 0.12, push-off 2 m/s");
        assert!(c.iter().enumerate().all(|(i, c)| c.index == i));
    }

    #[test]
    fn a_seed_gives_the_same_sample_and_another_seed_another() {
        let p = |seed| Population::Sample {
            count: 50,
            seed,
            mass_kg: Range {
                from: 25.0,
                to: 120.0,
            },
            friction: Range {
                from: 0.05,
                to: 0.12,
            },
            start_speed_mps: Range { from: 0.0, to: 2.0 },
        };
        let a = p(7).cases();
        assert_eq!(a, p(7).cases());
        assert_ne!(a, p(8).cases());
        assert!(a.iter().all(|c| (25.0..=120.0).contains(&c.rider.mass_kg)
            && (0.05..=0.12).contains(&c.friction)
            && (0.0..=2.0).contains(&c.start_speed_mps)));
        // Pinned: ChaCha8 from seed_from_u64(7), first draw scaled to 25-120 kg.
        // If this changes, the sampling algorithm changed: a breaking change.
        assert_eq!(
            format!("{:.9}", a[0].rider.mass_kg),
            PINNED_FIRST_MASS_SEED7
        );
    }

    const PINNED_FIRST_MASS_SEED7: &str = "39.990629217";

    #[test]
    fn rider_of_mass_is_the_preset_at_its_mass() {
        for name in DEFAULT_RIDERS {
            let p = Rider::preset(name).unwrap();
            let r = rider_of_mass(p.mass_kg);
            assert_eq!(r.inertia_kgm2, p.inertia_kgm2);
            assert_eq!(r.sphere_radius_m, p.sphere_radius_m);
            for (a, b) in r.spheres_m.iter().zip(&p.spheres_m) {
                for i in 0..3 {
                    assert!((a[i] - b[i]).abs() < 1e-12);
                }
            }
        }
        let light = rider_of_mass(SAMPLE_MASS_LIMITS_KG.0);
        assert!(light.inertia_kgm2.iter().all(|&i| i > 0.0) && light.sphere_radius_m > 0.0);
    }
}
