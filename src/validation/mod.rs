//! The validation set (docs/validation.md) as a least-squares problem: the
//! real slides of `examples/real/` ridden in the full model for a vector of
//! the model's free parameters ([`Params`]), each published figure against
//! its simulated one as a residual `r = ln(simulated / published) / σ`.
//!
//! # The parameters
//! Nothing published fixes them (docs/validation.md, "What was fitted, and
//! what was not"): the body's friction on a wetted slide (the full model's
//! default where a design gives none, and none of the set's designs does),
//! the share of the water's drag a rider faster than the water feels
//! ([`crate::sim::water::PLANING_FACTOR`]), a scale on every rider's air
//! drag area, and the ring tube's and the raft's friction factors.
//!
//! # The residuals
//! A ratio, in logarithms: a top speed, a ride time and a G-load are
//! compared on one scale, a figure twice the published one weighs as much
//! as one half of it, and `σ` is the figure's relative precision (for small
//! `σ`, `ln(1 + σ) ≈ σ`). Each figure's `σ` comes from its entry in the
//! design's `metadata.validation.figures` ([`Figure::sigma`]):
//! - a `sigma` given there, with its `sigma_reason`: 0.1 for a measured
//!   record (exact, but the fastest rider's, where the set rides the
//!   ordinary one), 0.2 for one rider's timed ride (riders' times spread by
//!   about a fifth), a range, a bound, a racers' figure or sources that
//!   disagree;
//! - otherwise a `max_g` figure [`SIGMA_G`]: none of the looping slides'
//!   loops is published as a shape, each is drawn as a circle, so the
//!   G-load tests the drawing as much as the model and should barely steer
//!   a fit;
//! - otherwise a figure flagged as a `miss` [`SIGMA_MISS`]: the docs say
//!   why the design or the source cannot be met (a figure for part of the
//!   ride, a single test ride, a second average that disagrees with the
//!   first, an assumed layout);
//! - otherwise [`SIGMA_ROUNDED`]: an operator's or the press's rounded
//!   figure ("about", "up to", km/h or mph in round numbers).
//!
//! A ride that fails, stalls or does not reach the end gives each of its
//! figures [`FAILED_RESIDUAL`]: large and finite, so a fit steps away from
//! it instead of stopping.

/// The fit of the parameters to the set, with leave-one-slide-out.
pub mod global;
/// Levenberg-Marquardt least squares with bounds.
pub mod lm;

use crate::geometry::Design;
use crate::geometry::design::DEFAULT_FRICTION_FULL;
use crate::ride::{self, RideOptions};
use crate::rider::{RAFT_FRICTION_FACTOR, Rider, TUBE_FRICTION_FACTOR, Vehicle};
use crate::sim::options::Model;
use crate::sim::water::PLANING_FACTOR;
use crate::sim::{NoObserver, Outcome, SimOptions};
use rayon::prelude::*;
use serde_json::Value;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// σ of a `max_g` figure (module docs).
pub const SIGMA_G: f64 = 0.5;
/// σ of a figure flagged as a `miss` (module docs).
pub const SIGMA_MISS: f64 = 0.2;
/// σ of any other figure: a rounded published figure (module docs).
pub const SIGMA_ROUNDED: f64 = 0.1;
/// The residual of each figure of a ride that did not reach the end (in σ).
pub const FAILED_RESIDUAL: f64 = 10.0;
/// The set's rides: the full model's longest time cap, G filtered at 5 Hz
/// (as tests/core/real_slides.rs rides them).
pub const MAX_TIME_S: f64 = 600.0;
pub const G_FILTER_HZ: f64 = 5.0;

/// The full model's accuracy over the validation set as its global fit
/// measures it (docs/validation/fit.md, the section of the parameters the
/// set determines): per kind of figure, the RMS of `ln(simulated /
/// published)`, each figure predicted by the fit that did not see its
/// slide (leave-one-slide-out), as ±% (`exp(rms) - 1`, one σ). Written
/// down from the report; a test holds it to the report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accuracy {
    /// Slides in the set.
    pub slides: usize,
    /// Top speeds, and their spread (%).
    pub top_speeds: usize,
    pub top_speed_pct: f64,
    /// Ride times, and their spread (%).
    pub ride_times: usize,
    pub ride_time_pct: f64,
}

/// The accuracy the report states (see [`Accuracy`]).
pub const ACCURACY: Accuracy = Accuracy {
    slides: 19,
    top_speeds: 14,
    top_speed_pct: 17.4,
    ride_times: 10,
    ride_time_pct: 38.8,
};

impl Accuracy {
    /// The accuracy in words, for a report.
    pub fn text(&self) -> String {
        format!(
            "top speeds within ±{:.0} % and ride times within ±{:.0} % (1σ) of the published ones over {} real slides ({} and {} figures), each slide predicted by a fit of the model's free parameters that did not see it (docs/validation.md)",
            self.top_speed_pct, self.ride_time_pct, self.slides, self.top_speeds, self.ride_times
        )
    }
}

/// What a figure is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The ride's highest speed (m/s).
    TopSpeed,
    /// Time to the end of the axis (s).
    RideTime,
    /// The peak G filtered at 5 Hz.
    MaxG,
}

impl Kind {
    pub fn parse(s: &str) -> Option<Kind> {
        match s {
            "top_speed_mps" => Some(Kind::TopSpeed),
            "ride_time_s" => Some(Kind::RideTime),
            "max_g" => Some(Kind::MaxG),
            _ => None,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Kind::TopSpeed => "top_speed_mps",
            Kind::RideTime => "ride_time_s",
            Kind::MaxG => "max_g",
        }
    }
}

/// One published figure of the set.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Index of its slide in [`Set::slides`].
    pub slide: usize,
    /// The rider preset it is ridden by.
    pub rider: String,
    pub kind: Kind,
    pub published: f64,
    /// The figure as the sources give it.
    pub as_published: String,
    /// Its relative precision (module docs), and why.
    pub sigma: f64,
    pub sigma_reason: String,
    /// Whether docs/validation.md counts it as a miss.
    pub miss: bool,
}

impl Figure {
    /// The weight of its residual, `1 / σ`.
    pub fn weight(&self) -> f64 {
        1.0 / self.sigma
    }

    /// The simulated value of this figure in `s`.
    pub fn simulated(&self, s: &Simulated) -> f64 {
        match self.kind {
            Kind::TopSpeed => s.top_speed_mps,
            Kind::RideTime => s.ride_time_s,
            Kind::MaxG => s.max_g,
        }
    }

    /// `ln(simulated / published)`, `None` when the ride failed, did not
    /// reach the end or gave no positive finite figure.
    pub fn log_ratio(&self, s: Option<&Simulated>) -> Option<f64> {
        let s = s.filter(|s| s.exited)?;
        let x = self.simulated(s);
        (x.is_finite() && x > 0.0).then(|| (x / self.published).ln())
    }

    /// The residual for the ride `s` (module docs).
    pub fn residual(&self, s: Option<&Simulated>) -> f64 {
        self.log_ratio(s)
            .map_or(FAILED_RESIDUAL, |l| l * self.weight())
    }
}

/// One slide of the set.
#[derive(Debug, Clone)]
pub struct Slide {
    /// The file's stem (`kilimanjaro`).
    pub slug: String,
    /// The design's name.
    pub name: String,
    pub rider: String,
    pub vehicle: Vehicle,
    pub design: Design,
}

/// The validation set: its slides and their figures.
#[derive(Debug, Clone)]
pub struct Set {
    pub slides: Vec<Slide>,
    pub figures: Vec<Figure>,
}

impl Set {
    /// The set in the crate's `examples/real/`.
    pub fn load_default() -> Result<Set, String> {
        Set::load(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/real"
        )))
    }

    /// Every `*.json` design in `dir` with a `metadata.validation`, in the
    /// order of their file names.
    pub fn load(dir: &Path) -> Result<Set, String> {
        let mut files: Vec<_> = std::fs::read_dir(dir)
            .map_err(|e| format!("{}: {e}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        files.sort();
        let mut set = Set {
            slides: Vec::new(),
            figures: Vec::new(),
        };
        for path in &files {
            let at = |e: String| format!("{}: {e}", path.display());
            let text = std::fs::read_to_string(path).map_err(|e| at(e.to_string()))?;
            let v: Value = serde_json::from_str(&text).map_err(|e| at(e.to_string()))?;
            let val = &v["metadata"]["validation"];
            if val.is_null() {
                continue;
            }
            let design = Design::from_json(&v).map_err(|e| at(e.to_string()))?;
            let rider = val["rider"]
                .as_str()
                .ok_or_else(|| at("metadata.validation.rider is not a string".into()))?;
            let preset = Rider::preset(rider)
                .ok_or_else(|| at(format!("rider \"{rider}\" is not a preset")))?;
            let slide = set.slides.len();
            let figures = val["figures"]
                .as_array()
                .ok_or_else(|| at("metadata.validation.figures is not an array".into()))?;
            for (i, f) in figures.iter().enumerate() {
                let fat = |e: &str| at(format!("metadata.validation.figures[{i}]: {e}"));
                set.figures
                    .push(read_figure(f, slide, rider).map_err(|e| fat(&e))?);
            }
            set.slides.push(Slide {
                slug: path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                name: v["name"].as_str().unwrap_or_default().to_string(),
                rider: rider.to_string(),
                vehicle: preset.vehicle,
                design,
            });
        }
        Ok(set)
    }

    /// The indices of the figures of `slide`.
    pub fn figures_of(&self, slide: usize) -> Vec<usize> {
        (0..self.figures.len())
            .filter(|&i| self.figures[i].slide == slide)
            .collect()
    }
}

/// One entry of `metadata.validation.figures`, its σ as the module docs say.
fn read_figure(f: &Value, slide: usize, rider: &str) -> Result<Figure, String> {
    let name = f["figure"].as_str().ok_or("figure is not a string")?;
    let kind = Kind::parse(name).ok_or_else(|| format!("unknown figure \"{name}\""))?;
    let published = f["published"]
        .as_f64()
        .filter(|x| x.is_finite() && *x > 0.0)
        .ok_or("published is not a positive number")?;
    let miss = f["miss"].is_string();
    let (sigma, sigma_reason) = match f.get("sigma") {
        Some(s) => {
            let s = s
                .as_f64()
                .filter(|x| x.is_finite() && *x > 0.0)
                .ok_or("sigma is not a positive number")?;
            let why = f["sigma_reason"]
                .as_str()
                .ok_or("sigma is given without its sigma_reason")?;
            (s, why.to_string())
        }
        None if kind == Kind::MaxG => (
            SIGMA_G,
            "a G-load of an assumed (circular) loop: it tests the drawing as much as the model"
                .to_string(),
        ),
        None if miss => (
            SIGMA_MISS,
            "flagged as a miss: the design or the source cannot meet it (the figure's miss says why)"
                .to_string(),
        ),
        None => (SIGMA_ROUNDED, "a rounded published figure".to_string()),
    };
    Ok(Figure {
        slide,
        rider: rider.to_string(),
        kind,
        published,
        as_published: f["as_published"].as_str().unwrap_or_default().to_string(),
        sigma,
        sigma_reason,
        miss,
    })
}

/// The full model's free parameters (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// The body's friction coefficient on a wetted slide.
    pub friction: f64,
    /// The share of the water's drag on a rider faster than the water.
    pub planing: f64,
    /// The factor on every rider's `drag_area_m2`.
    pub drag_scale: f64,
    /// The ring tube's friction factor (the `tube` and `double-tube` presets).
    pub tube_factor: f64,
    /// The raft's friction factor.
    pub raft_factor: f64,
}

impl Params {
    pub const N: usize = 5;
    pub const NAMES: [&'static str; 5] = [
        "friction",
        "planing",
        "drag_scale",
        "tube_factor",
        "raft_factor",
    ];
    /// The physical range of each: a friction from below the slipperiest
    /// running-water value known to above a braking one (as
    /// [`crate::measured::calibrate::FRICTION_SCAN`]), a planing share from
    /// almost none to the whole drag (0.01: a fit in logarithms cannot reach
    /// 0, and 1 % of the drag is none to the ride), a drag area from half to
    /// twice the riders', friction factors from a tenth to twice a body's.
    pub const BOUNDS: [(f64, f64); 5] =
        [(0.01, 0.2), (0.01, 1.0), (0.5, 2.0), (0.1, 2.0), (0.1, 2.0)];

    /// The model's values today.
    pub fn current() -> Params {
        Params {
            friction: DEFAULT_FRICTION_FULL,
            planing: PLANING_FACTOR,
            drag_scale: 1.0,
            tube_factor: TUBE_FRICTION_FACTOR,
            raft_factor: RAFT_FRICTION_FACTOR,
        }
    }

    pub fn to_array(&self) -> [f64; 5] {
        [
            self.friction,
            self.planing,
            self.drag_scale,
            self.tube_factor,
            self.raft_factor,
        ]
    }

    pub fn from_array(a: &[f64]) -> Params {
        Params {
            friction: a[0],
            planing: a[1],
            drag_scale: a[2],
            tube_factor: a[3],
            raft_factor: a[4],
        }
    }

    /// Whether parameter `k` can move a ride of `vehicle`: the tube's factor
    /// only a tube's, the raft's only a raft's.
    pub fn moves(k: usize, vehicle: Vehicle) -> bool {
        match k {
            3 => vehicle == Vehicle::Tube,
            4 => vehicle == Vehicle::Raft,
            _ => true,
        }
    }

    /// The options the set's `rider` preset is ridden with under these
    /// parameters; `None` for a name that is no preset.
    pub fn options(&self, rider: &str) -> Option<SimOptions> {
        let mut r = Rider::preset(rider)?;
        r.drag_area_m2 *= self.drag_scale;
        match r.vehicle {
            Vehicle::Tube => r.friction_factor = self.tube_factor,
            Vehicle::Raft => r.friction_factor = self.raft_factor,
            Vehicle::Body => {}
        }
        let mut o = SimOptions {
            model: Model::Full,
            rider: r,
            max_time_s: MAX_TIME_S,
            friction: Some(self.friction),
            planing_factor: self.planing,
            ..SimOptions::default()
        };
        o.g_filter_hz = G_FILTER_HZ;
        Some(o)
    }

    /// The bits of the parameters that can move a ride of `vehicle`, the
    /// others zero: two parameter vectors with the same key ride it alike.
    fn key(&self, vehicle: Vehicle) -> [u64; 5] {
        let a = self.to_array();
        std::array::from_fn(|k| {
            if Params::moves(k, vehicle) {
                a[k].to_bits()
            } else {
                0
            }
        })
    }
}

/// The figures of one ride.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Simulated {
    pub top_speed_mps: f64,
    pub ride_time_s: f64,
    pub max_g: f64,
    /// Whether the rider reached the end of the chute.
    pub exited: bool,
}

/// Rides `slide` with `p`; `None` when the ride cannot be run (its options
/// refused, or a panic in the model, which is caught so that one bad
/// parameter vector ends no fit).
pub fn ride(slide: &Slide, p: &Params) -> Option<Simulated> {
    let o = p.options(&slide.rider)?;
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        ride::run(&slide.design, &RideOptions::new(o), &mut NoObserver).ok()
    }))
    .ok()
    .flatten()
    .map(|(ride, result)| Simulated {
        top_speed_mps: ride.max_speed_mps,
        ride_time_s: ride.end_t_s,
        max_g: result.summary.max_g,
        exited: ride.outcome == Outcome::Exited,
    })
}

/// A slide's index and the bits of the parameters that move its ride.
type RideKey = (usize, [u64; 5]);

/// Rides the set's slides for many parameter vectors, each (slide, the
/// parameters that move it) once: a ride already ridden is taken from the
/// cache, so the points of a finite-difference Jacobian that differ only
/// in the tube's factor ride only the tubes again, and a leave-one-out fit
/// started where the full fit ended starts from the rides it already has.
pub struct Evaluator<'a> {
    pub set: &'a Set,
    cache: Mutex<HashMap<RideKey, Option<Simulated>>>,
    rides: AtomicUsize,
}

impl<'a> Evaluator<'a> {
    pub fn new(set: &'a Set) -> Self {
        Evaluator {
            set,
            cache: Mutex::new(HashMap::new()),
            rides: AtomicUsize::new(0),
        }
    }

    /// How many rides were ridden (not taken from the cache).
    pub fn rides(&self) -> usize {
        self.rides.load(Ordering::Relaxed)
    }

    /// The rides of `slides` for each of `points`, in parallel:
    /// `[point][position in slides]`.
    pub fn simulate(&self, points: &[Params], slides: &[usize]) -> Vec<Vec<Option<Simulated>>> {
        let key = |p: &Params, s: usize| (s, p.key(self.set.slides[s].vehicle));
        let mut todo: Vec<(usize, Params)> = Vec::new();
        {
            let cache = self.cache.lock().expect("the cache");
            let mut seen = std::collections::HashSet::new();
            for p in points {
                for &s in slides {
                    let k = key(p, s);
                    if !cache.contains_key(&k) && seen.insert(k) {
                        todo.push((s, *p));
                    }
                }
            }
        }
        let done: Vec<_> = todo
            .par_iter()
            .map(|(s, p)| (key(p, *s), ride(&self.set.slides[*s], p)))
            .collect();
        self.rides.fetch_add(done.len(), Ordering::Relaxed);
        let mut cache = self.cache.lock().expect("the cache");
        cache.extend(done);
        points
            .iter()
            .map(|p| slides.iter().map(|&s| cache[&key(p, s)]).collect())
            .collect()
    }

    /// The residuals of `figures` (indices into the set's figures) for each
    /// of `points`: `[point][position in figures]`.
    pub fn residuals(&self, points: &[Params], figures: &[usize]) -> Vec<Vec<f64>> {
        let mut slides: Vec<usize> = figures.iter().map(|&i| self.set.figures[i].slide).collect();
        slides.sort_unstable();
        slides.dedup();
        let rides = self.simulate(points, &slides);
        rides
            .iter()
            .map(|per| {
                figures
                    .iter()
                    .map(|&i| {
                        let f = &self.set.figures[i];
                        let at = slides.binary_search(&f.slide).expect("its slide");
                        f.residual(per[at].as_ref())
                    })
                    .collect()
            })
            .collect()
    }

    /// `ln(simulated / published)` of `figures` at `p` (`None` where the
    /// ride failed).
    pub fn log_ratios(&self, p: &Params, figures: &[usize]) -> Vec<Option<f64>> {
        let slides: Vec<usize> = figures.iter().map(|&i| self.set.figures[i].slide).collect();
        let rides = self.simulate(std::slice::from_ref(p), &slides);
        figures
            .iter()
            .zip(&rides[0])
            .map(|(&i, s)| self.set.figures[i].log_ratio(s.as_ref()))
            .collect()
    }
}

/// The residuals of every figure of `set` at `p`, in the set's order.
pub fn residuals(set: &Set, p: &Params) -> Vec<f64> {
    let all: Vec<usize> = (0..set.figures.len()).collect();
    Evaluator::new(set)
        .residuals(std::slice::from_ref(p), &all)
        .remove(0)
}

#[cfg(test)]
mod tests {
    /// [`ACCURACY`] is the report's: the leave-one-out ratios of the
    /// determined parameters' section of docs/validation/fit.md, their RMS
    /// of logarithms per kind within 0.5 percentage points.
    #[test]
    fn the_stated_accuracy_is_the_fit_reports() {
        let report = include_str!("../../docs/validation/fit.md");
        let section = report
            .split("\n## The parameters the set determines")
            .nth(1)
            .expect("the determined parameters' section");
        let table = section
            .split("### Per figure")
            .nth(1)
            .and_then(|t| t.split("###").next())
            .expect("its per-figure table");
        let (mut speeds, mut times) = (Vec::new(), Vec::new());
        for line in table.lines().filter(|l| l.starts_with("| ")) {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            let Some(Ok(loo)) = cells.get(8).map(|c| c.parse::<f64>()) else {
                continue;
            };
            match cells[3] {
                "top_speed_mps" => speeds.push(loo.ln()),
                "ride_time_s" => times.push(loo.ln()),
                _ => {}
            }
        }
        let pct = |v: &[f64]| {
            let rms = (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
            100.0 * rms.exp_m1()
        };
        let (ts, rt) = (pct(&speeds), pct(&times));
        eprintln!(
            "leave-one-out: top speeds ±{ts:.1} % over {}, ride times ±{rt:.1} % over {}",
            speeds.len(),
            times.len()
        );
        assert_eq!(
            (ACCURACY.top_speeds, ACCURACY.ride_times),
            (speeds.len(), times.len())
        );
        assert!((ACCURACY.top_speed_pct - ts).abs() < 0.5, "top speeds {ts}");
        assert!((ACCURACY.ride_time_pct - rt).abs() < 0.5, "ride times {rt}");
    }

    use super::*;

    /// Every figure's residual is finite, one per figure (27), and the
    /// current parameters ride each slide as tests/core/real_slides.rs does
    /// (the friction given as the option rides as the design's default).
    #[test]
    fn the_sets_residuals_are_finite_and_one_per_figure() {
        let set = Set::load_default().expect("the set");
        assert_eq!(set.slides.len(), 19);
        assert_eq!(set.figures.len(), 27);
        let r = residuals(&set, &Params::current());
        assert_eq!(r.len(), set.figures.len());
        assert!(r.iter().all(|x| x.is_finite()), "{r:?}");
        assert!(
            r.iter().all(|x| x.abs() < FAILED_RESIDUAL),
            "every slide ridden: {r:?}"
        );
        // The same ride as with the design's default friction.
        let s = &set.slides[set.figures[0].slide];
        let mut plain = Params::current().options(&s.rider).expect("preset");
        plain.friction = None;
        let (a, _) = ride::run(&s.design, &RideOptions::new(plain), &mut NoObserver).expect("ride");
        let b = ride(s, &Params::current()).expect("ride");
        assert_eq!(a.end_t_s, b.ride_time_s);
        assert_eq!(a.max_speed_mps, b.top_speed_mps);
    }

    /// The planing knob: set to [`PLANING_FACTOR`] the ride is the default
    /// ride bit for bit; at 0 a rider faster than the water down a wet speed
    /// slide (Kilimanjaro's, 25 m/s) feels no water drag and is faster.
    #[test]
    fn the_planing_knob_is_the_constant_by_default_and_moves_a_fast_ride() {
        let set = Set::load_default().expect("the set");
        let s = set
            .slides
            .iter()
            .find(|s| s.slug == "kilimanjaro")
            .expect("kilimanjaro");
        let axis = s.design.axis_for(true);
        let base = SimOptions {
            model: Model::Full,
            ..SimOptions::default()
        };
        let knob = SimOptions {
            planing_factor: PLANING_FACTOR,
            ..base.clone()
        };
        let run = |o: &SimOptions| crate::sim::run(&axis, o, &mut NoObserver).expect("ride");
        let (a, b) = (run(&base), run(&knob));
        assert_eq!(a.end_t_s.to_bits(), b.end_t_s.to_bits());
        assert_eq!(a.max_speed_mps.to_bits(), b.max_speed_mps.to_bits());
        assert_eq!(a.series, b.series);
        assert_eq!(a.energy, b.energy);
        let dry = run(&SimOptions {
            planing_factor: 0.0,
            ..base
        });
        assert!(
            dry.max_speed_mps > a.max_speed_mps + 0.05,
            "no planing drag: {} against {} m/s",
            dry.max_speed_mps,
            a.max_speed_mps
        );
        assert!(dry.end_t_s < a.end_t_s);
    }

    /// σ from the JSON: a `sigma` given there wins, a G-load is 0.5, a miss
    /// 0.2, any other 0.1.
    #[test]
    fn sigma_follows_the_figures_fields() {
        let f = |v: Value| read_figure(&v, 0, "adult");
        let base = serde_json::json!({"figure": "top_speed_mps", "published": 10.0});
        assert_eq!(f(base.clone()).unwrap().sigma, SIGMA_ROUNDED);
        let mut g = base.clone();
        g["figure"] = "max_g".into();
        g["miss"] = "why".into();
        assert_eq!(f(g).unwrap().sigma, SIGMA_G);
        let mut m = base.clone();
        m["miss"] = "why".into();
        assert_eq!(f(m).unwrap().sigma, SIGMA_MISS);
        let mut s = base.clone();
        s["sigma"] = 0.05.into();
        assert!(f(s.clone()).is_err(), "a sigma needs its reason");
        s["sigma_reason"] = "a record".into();
        let s = f(s).unwrap();
        assert_eq!((s.sigma, s.sigma_reason.as_str()), (0.05, "a record"));
    }

    /// A failed ride gives the large finite residual, a ratio its logarithm
    /// over σ.
    #[test]
    fn a_failed_ride_gives_a_large_finite_residual() {
        let f = read_figure(
            &serde_json::json!({"figure": "ride_time_s", "published": 10.0}),
            0,
            "adult",
        )
        .unwrap();
        let mut s = Simulated {
            top_speed_mps: 1.0,
            ride_time_s: 20.0,
            max_g: 1.0,
            exited: true,
        };
        assert!((f.residual(Some(&s)) - 2f64.ln() / SIGMA_ROUNDED).abs() < 1e-12);
        s.exited = false;
        assert_eq!(f.residual(Some(&s)), FAILED_RESIDUAL);
        assert_eq!(f.residual(None), FAILED_RESIDUAL);
    }
}
