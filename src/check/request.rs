//! The check request (`POST /api/v1/checks`: `{"design": {..}, "options"?: {..}}`)
//! read and validated once, every problem reported with its field path
//! (`options.friction[2]`, `design.elements[3].bend_radius_m`).

use super::hints::{DEFAULT_HINT_RIDES, HintOptions, MAX_HINT_RIDES};
use super::population::{FrictionFrom, Population};
use super::population_input::read_population;
use crate::geometry::Design;
use crate::geometry::audit::DEFAULT_WALL_MARGIN_M;
use crate::input::{InputError, Num, Reader};
use crate::ride::request::{read_request, sim_fields};
use crate::safety::choice;
use crate::safety::overrides::Applied;
use crate::safety::rulebook::RuleBook;
use crate::sim::SimOptions;
use serde_json::Value;

/// Most rides one check may ask for (a documented limit).
pub const MAX_CASES: usize = 10_000;
/// Default width of the envelope's chute-position bins (m).
pub const DEFAULT_BIN_M: f64 = 0.5;
/// Default safety gap between two riders' centres of mass along the chute (m);
/// see `check::dispatch`.
pub const DEFAULT_DISPATCH_GAP_M: f64 = 5.0;

/// Everything a check needs besides the design.
#[derive(Debug, Clone)]
pub struct CheckOptions {
    pub population: Population,
    /// Whether the riders are still the default grid's, for a design's
    /// `vehicle` to pick ([`CheckRequest::complete`]): the options name no
    /// `riders` and no `sample`. False once the request is complete, so that
    /// requests that ride the same population read alike.
    pub riders_open: bool,
    /// Where the population's friction comes from: the model's default,
    /// the options, or the default spread about the design's measured
    /// friction ([`CheckRequest::from_json`]).
    pub friction_from: FrictionFrom,
    pub rules: RuleBook,
    /// The limits the user changed.
    pub rule_overrides: Vec<Applied>,
    /// Step, filter, time cap, start position and sampling for every ride; the
    /// rider, friction and push-off speed come from each case.
    pub sim: SimOptions,
    /// Width of the envelope's chute-position bins (m), 0.05-10.
    pub bin_m: f64,
    /// What would pass, searched for every failing zone; `None`: not asked.
    pub hints: Option<HintOptions>,
    /// Safety gap between consecutive riders' centres of mass (m), 0-100.
    pub dispatch_gap_m: f64,
    /// The audit's clearance between parts of the tube beyond two radii (m).
    pub wall_margin_m: f64,
}

/// A whole check request.
#[derive(Debug, Clone)]
pub struct CheckRequest {
    pub design: Design,
    /// SHA-256 (hex) of the design's canonical JSON (keys sorted, no spaces).
    pub design_sha256: String,
    /// SHA-256 (hex) of the design as submitted: `design_sha256` unless the
    /// caller read it from a file (the command line sets the file's).
    pub submitted_sha256: String,
    pub options: CheckOptions,
}

const OPTION_FIELDS: &[&str] = &[
    "model",
    "riders",
    "friction",
    "start_speed_mps",
    "sample",
    "rule_set",
    "rules_toml",
    "limits",
    "bin_m",
    "dispatch_gap_m",
    "wall_margin_m",
    "dt_s",
    "g_filter_hz",
    "max_time_s",
    "start_s_m",
    "sample_interval_s",
    "step",
    "hints",
];
const SIM_FIELDS: &[&str] = &[
    "model",
    "dt_s",
    "g_filter_hz",
    "max_time_s",
    "start_s_m",
    "sample_interval_s",
    "step",
];

impl CheckRequest {
    /// Reads `{"design": {..}, "options"?: {..}}`. Where the options give
    /// no friction and the design records a measured one, the population's
    /// default friction is spread about it.
    pub fn from_json(v: &Value) -> Result<CheckRequest, InputError> {
        let (design, design_sha256, options) = read_request(v, CheckOptions::from_json)?;
        CheckRequest::complete(design, design_sha256, options)
    }

    /// The check of `design` with `options` as read: the design's vehicle
    /// picks the riders the options leave to the default, its measured
    /// friction centres a default friction, and every rider must fit the
    /// chute (errors at `design.vehicle` and `options.riders[i]`).
    pub fn complete(
        design: Design,
        design_sha256: String,
        mut options: CheckOptions,
    ) -> Result<CheckRequest, InputError> {
        if let (true, Some(vehicle)) = (options.riders_open, design.vehicle) {
            vehicle_population(&mut options, &design, vehicle)?;
        }
        options.riders_open = false;
        if let (FrictionFrom::ModelDefault, Some(m)) =
            (&options.friction_from, &design.measured_friction)
        {
            let model = options.sim.model;
            options
                .population
                .spread_friction(&FrictionFrom::ModelDefault, model, m.value);
            options.friction_from = FrictionFrom::Calibration(m.clone());
        }
        let misfits = population_misfits(&options, &design);
        if !misfits.is_empty() {
            return Err(InputError { errors: misfits });
        }
        Ok(CheckRequest {
            design,
            submitted_sha256: design_sha256.clone(),
            design_sha256,
            options,
        })
    }
}

/// Gives a population whose riders the options left to the default the
/// design's `vehicle`'s riders, those of them that fit the chute; none
/// fitting is the design's error, at `design.vehicle`.
fn vehicle_population(
    options: &mut CheckOptions,
    design: &Design,
    vehicle: crate::rider::Vehicle,
) -> Result<(), InputError> {
    let Population::Grid { riders, .. } = &mut options.population else {
        return Ok(());
    };
    let start = options.sim.start_s_m;
    let presets: Vec<crate::rider::Rider> = super::population::vehicle_riders(vehicle)
        .iter()
        .filter_map(|n| crate::rider::Rider::preset(n))
        .collect();
    let fitting: Vec<_> = presets
        .iter()
        .filter(|r| crate::fit::misfit(r, &design.axis, start).is_none())
        .cloned()
        .collect();
    if fitting.is_empty() {
        let why = presets
            .first()
            .and_then(|r| crate::fit::misfit(r, &design.axis, start))
            .unwrap_or_default();
        return Err(InputError::one(
            "design.vehicle",
            format!(
                "the check rides a {} slide's riders and none fits: {why}",
                vehicle.as_str()
            ),
        ));
    }
    *riders = fitting;
    Ok(())
}

/// Every rider of the population too wide for the design's chute, named
/// by its field: `options.riders[i]`, or a sample's heaviest rider (the
/// widest it makes) under `options.sample.mass_kg`.
fn population_misfits(options: &CheckOptions, design: &Design) -> Vec<crate::input::FieldError> {
    let start = options.sim.start_s_m;
    let field = |field: String, message: String| crate::input::FieldError { field, message };
    match &options.population {
        Population::Grid { riders, .. } => riders
            .iter()
            .enumerate()
            .filter_map(|(i, r)| {
                crate::fit::misfit(r, &design.axis, start)
                    .map(|m| field(format!("options.riders[{i}]"), m))
            })
            .collect(),
        Population::Sample { mass_kg, .. } => {
            let heaviest = super::population::rider_of_mass(mass_kg.to);
            crate::fit::misfit(&heaviest, &design.axis, start)
                .map(|m| {
                    field(
                        "options.sample.mass_kg".into(),
                        format!("the heaviest sampled rider: {m}"),
                    )
                })
                .into_iter()
                .collect()
        }
    }
}

/// `options.hints`: `true` (the default cap of rides), `false` or null (no
/// hints), or `{"max_rides": N}`.
fn read_hints(r: &mut Reader, v: Option<&Value>) -> Option<HintOptions> {
    match v {
        None | Some(Value::Null) | Some(Value::Bool(false)) => None,
        Some(Value::Bool(true)) => Some(HintOptions {
            max_rides: DEFAULT_HINT_RIDES,
            given: false,
        }),
        Some(Value::Object(o)) => {
            r.deny_unknown(o, "hints", &["max_rides"]);
            let max = r
                .opt_num(
                    o,
                    "hints",
                    "max_rides",
                    Num::Range {
                        min: 1.0,
                        max: MAX_HINT_RIDES as f64,
                    },
                )
                .unwrap_or(DEFAULT_HINT_RIDES as f64);
            let given = o.get("max_rides").is_some_and(|v| !v.is_null());
            if max.fract() != 0.0 {
                r.error("hints.max_rides", "must be a whole number of rides");
            }
            Some(HintOptions {
                max_rides: max as usize,
                given,
            })
        }
        Some(_) => {
            r.error(
                "hints",
                "must be true, false or {\"max_rides\": N} (N 1-10000)",
            );
            None
        }
    }
}

impl CheckOptions {
    /// Reads an `options` object (absent = the defaults). Paths are relative
    /// (`friction[2]`).
    pub fn from_json(v: Option<&Value>) -> Result<CheckOptions, InputError> {
        let mut r = Reader::new();
        let Some(obj) = r.options(v) else {
            return Err(r.into_error());
        };
        r.deny_unknown(obj, "", OPTION_FIELDS);
        // The model picks the default friction grid; an unknown one is
        // reported with the other options below.
        let model = obj
            .get("model")
            .and_then(Value::as_str)
            .and_then(crate::sim::options::Model::parse)
            .unwrap_or_default();
        let population = read_population(&mut r, obj, model);
        let given = |v: Option<&Value>| v.is_some_and(|v| !v.is_null());
        let riders_open = !(given(obj.get("riders")) || given(obj.get("sample")));
        let friction_from = if given(obj.get("friction"))
            || given(obj.get("sample").and_then(|s| s.get("friction")))
        {
            FrictionFrom::Options
        } else {
            FrictionFrom::ModelDefault
        };
        let choice = choice::read(&mut r, obj);
        let bin_m = r
            .opt_num(
                obj,
                "",
                "bin_m",
                Num::Range {
                    min: 0.05,
                    max: 10.0,
                },
            )
            .unwrap_or(DEFAULT_BIN_M);
        let dispatch_gap_m = r
            .opt_num(obj, "", "dispatch_gap_m", Num::NonNegative { max: 100.0 })
            .unwrap_or(DEFAULT_DISPATCH_GAP_M);
        let wall_margin_m = r
            .opt_num(obj, "", "wall_margin_m", Num::NonNegative { max: 10.0 })
            .unwrap_or(DEFAULT_WALL_MARGIN_M);
        let hints = read_hints(&mut r, obj.get("hints"));
        let sim = SimOptions::from_json(Some(&sim_fields(obj, SIM_FIELDS, choice.as_ref())));
        let mut errors = r.finish(()).err().map(|e| e.errors).unwrap_or_default();
        if let Err(e) = &sim {
            errors.extend(e.errors.iter().cloned());
        }
        match (population, choice, sim) {
            (Some(population), Some(choice), Ok(sim)) if errors.is_empty() => Ok(CheckOptions {
                population,
                riders_open,
                friction_from,
                sim: choice.stall_test(sim),
                rules: choice.book,
                rule_overrides: choice.overrides,
                bin_m,
                dispatch_gap_m,
                wall_margin_m,
                hints,
            }),
            _ => Err(InputError { errors }),
        }
    }

    /// The options of one ride.
    pub fn ride_options(&self, case: &super::Case) -> SimOptions {
        SimOptions {
            rider: case.rider.clone(),
            friction: Some(case.friction),
            start_speed_mps: case.start_speed_mps,
            ..self.sim.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::identity::resolved_sha256;
    use crate::geometry::measured_friction::WRITTEN_BY;
    use serde_json::json;

    /// A straight chute stated at friction 0.10 with `metadata`.
    fn design(metadata: Value) -> Value {
        json!({"friction": 0.1, "start": {"slope_deg": -20}, "metadata": metadata,
            "elements": [{"type": "straight", "length_m": 10}]})
    }

    /// slidecheck's calibration block with a fitted friction of `value`.
    fn calibration(value: Value) -> Value {
        json!({"cad": "rev B", "calibration": {"written_by": WRITTEN_BY,
            "date": "2026-12-24T10:00:00Z", "recordings": [{"name": "run.csv"}],
            "parameters": [{"name": "friction", "prior": 0.1, "value": value,
                "sigma": 0.0001, "identifiable": true}]}})
    }

    fn friction(req: &CheckRequest) -> Vec<f64> {
        match &req.options.population {
            Population::Grid { friction, .. } => friction.clone(),
            Population::Sample { .. } => panic!("a sample"),
        }
    }

    #[test]
    fn a_measured_friction_centres_the_default_grid_and_only_it() {
        let d = design(calibration(json!(0.072)));
        let req = CheckRequest::from_json(&json!({"design": d})).unwrap();
        assert_eq!(friction(&req), vec![0.048, 0.072, 0.108]);
        assert_eq!(
            req.options.friction_from.as_str(),
            "design.metadata.calibration"
        );
        let seed =
            CheckRequest::from_json(&json!({"design": d, "options": {"model": "seed"}})).unwrap();
        assert_eq!(friction(&seed), vec![0.045, 0.072, 0.108]);
        // The options' own friction is used as given.
        let own = CheckRequest::from_json(&json!({"design": d, "options": {"friction": [0.05]}}))
            .unwrap();
        assert_eq!(friction(&own), vec![0.05]);
        assert_eq!(own.options.friction_from, FrictionFrom::Options);
        let sample = CheckRequest::from_json(
            &json!({"design": d, "options": {"sample": {"count": 3, "friction": {"from": 0.05, "to": 0.06}}}}),
        )
        .unwrap();
        assert_eq!(sample.options.friction_from, FrictionFrom::Options);
    }

    #[test]
    fn another_writer_s_calibration_is_not_read() {
        let mut m = calibration(json!("not a number"));
        m["calibration"]["written_by"] = json!("our own fit");
        let req = CheckRequest::from_json(&json!({"design": design(m)})).unwrap();
        assert_eq!(friction(&req), vec![0.04, 0.06, 0.09]);
        assert_eq!(req.options.friction_from, FrictionFrom::ModelDefault);
        assert!(req.design.measured_friction.is_none());
    }

    #[test]
    fn a_malformed_slidecheck_calibration_is_an_input_error_at_its_path() {
        let e = CheckRequest::from_json(&json!({"design": design(calibration(json!("0.06")))}))
            .unwrap_err();
        assert_eq!(e.errors.len(), 1, "{e:?}");
        assert_eq!(
            e.errors[0].field,
            "design.metadata.calibration.parameters[0].value"
        );
        assert!(
            e.errors[0]
                .message
                .contains("must be a number, got a string"),
            "{e:?}"
        );
    }

    #[test]
    fn the_resolved_hash_takes_the_measured_friction_and_nothing_else_of_the_metadata() {
        let read = |m: Value| Design::from_json(&design(m)).unwrap();
        let plain = resolved_sha256(&read(Value::Null));
        assert_eq!(resolved_sha256(&read(json!({"cad": "rev B"}))), plain);
        let mut foreign = calibration(json!(0.072));
        foreign["calibration"]["written_by"] = json!("our own fit");
        assert_eq!(resolved_sha256(&read(foreign)), plain);
        let measured = resolved_sha256(&read(calibration(json!(0.072))));
        assert_ne!(measured, plain);
        assert_ne!(resolved_sha256(&read(calibration(json!(0.073)))), measured);
        let mut dated = calibration(json!(0.072));
        dated["calibration"]["date"] = json!("2027-01-01T00:00:00Z");
        assert_eq!(resolved_sha256(&read(dated)), measured);
    }
}
