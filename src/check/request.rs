//! The check request (`POST /api/v1/checks`: `{"design": {..}, "options"?: {..}}`)
//! read and validated once, every problem reported with its field path
//! (`options.friction[2]`, `design.elements[3].bend_radius_m`).

use super::population::Population;
use super::population_input::read_population;
use crate::geometry::Design;
use crate::geometry::audit::DEFAULT_WALL_MARGIN_M;
use crate::input::{InputError, Num, Reader, join};
use crate::safety::overrides::{Applied, LimitOverride};
use crate::safety::rulebook::{self, RuleBook};
use crate::sim::SimOptions;
use serde_json::{Map, Value};
use sha2::{Digest, Sha256};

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
    pub rules: RuleBook,
    /// The limits the user changed.
    pub rule_overrides: Vec<Applied>,
    /// Step, filter, time cap, start position and sampling for every ride; the
    /// rider, friction and push-off speed come from each case.
    pub sim: SimOptions,
    /// Width of the envelope's chute-position bins (m), 0.05-10.
    pub bin_m: f64,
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
    pub options: CheckOptions,
}

const OPTION_FIELDS: &[&str] = &[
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
];
const SIM_FIELDS: &[&str] = &[
    "dt_s",
    "g_filter_hz",
    "max_time_s",
    "start_s_m",
    "sample_interval_s",
];

/// SHA-256 (hex) of `v` written as canonical JSON: serde_json's map keeps keys
/// sorted, so `to_string` is canonical for a given value.
pub fn content_hash(v: &Value) -> String {
    let text = serde_json::to_string(v).unwrap_or_default();
    Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

impl CheckRequest {
    /// Reads `{"design": {..}, "options"?: {..}}`.
    pub fn from_json(v: &Value) -> Result<CheckRequest, InputError> {
        let mut r = Reader::new();
        let Some(obj) = r.object(v, "") else {
            return Err(r.into_error());
        };
        r.deny_unknown(obj, "", &["design", "options"]);
        let mut errors = r.finish(()).err().map(|e| e.errors).unwrap_or_default();
        let design = match obj.get("design") {
            None | Some(Value::Null) => {
                errors.push(one("design", "is required: the design document"));
                None
            }
            Some(d) => match Design::from_json(d) {
                Ok(design) => Some((design, content_hash(d))),
                Err(e) => {
                    errors.extend(e.prefixed("design").errors);
                    None
                }
            },
        };
        let options = match CheckOptions::from_json(obj.get("options")) {
            Ok(o) => Some(o),
            Err(e) => {
                errors.extend(e.prefixed("options").errors);
                None
            }
        };
        match (design, options) {
            (Some((design, design_sha256)), Some(options)) if errors.is_empty() => {
                Ok(CheckRequest {
                    design,
                    design_sha256,
                    options,
                })
            }
            _ => Err(InputError { errors }),
        }
    }
}

fn one(field: &str, message: &str) -> crate::input::FieldError {
    crate::input::FieldError {
        field: field.into(),
        message: message.into(),
    }
}

impl CheckOptions {
    /// Reads an `options` object (absent = the defaults). Paths are relative
    /// (`friction[2]`).
    pub fn from_json(v: Option<&Value>) -> Result<CheckOptions, InputError> {
        let empty = Map::new();
        let mut r = Reader::new();
        let obj = match v.filter(|v| !v.is_null()) {
            None => &empty,
            Some(v) => match r.object(v, "") {
                Some(o) => o,
                None => return Err(r.into_error()),
            },
        };
        r.deny_unknown(obj, "", OPTION_FIELDS);
        let population = read_population(&mut r, obj);
        let (rules, rule_overrides) = read_rules(&mut r, obj).unzip();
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
        let mut sim_obj: Map<String, Value> = SIM_FIELDS
            .iter()
            .filter_map(|k| obj.get(*k).map(|v| (k.to_string(), v.clone())))
            .collect();
        if let Some(rules) = &rules
            && !sim_obj.contains_key("g_filter_hz")
        {
            sim_obj.insert("g_filter_hz".into(), rules.filter_cutoff_hz().into());
        }
        let sim = SimOptions::from_json(Some(&Value::Object(sim_obj)));
        let mut errors = r.finish(()).err().map(|e| e.errors).unwrap_or_default();
        if let Err(e) = &sim {
            errors.extend(e.errors.iter().cloned());
        }
        match (population, rules, rule_overrides, sim) {
            (Some(population), Some(rules), Some(rule_overrides), Ok(sim)) if errors.is_empty() => {
                Ok(CheckOptions {
                    population,
                    rules,
                    rule_overrides,
                    sim,
                    bin_m,
                    dispatch_gap_m,
                    wall_margin_m,
                })
            }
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

fn read_rules(r: &mut Reader, obj: &Map<String, Value>) -> Option<(RuleBook, Vec<Applied>)> {
    let id = r.opt_str(obj, "", "rule_set");
    let custom = r.opt_str(obj, "", "rules_toml");
    let (text, field) = match (id, custom) {
        (Some(_), Some(_)) => {
            r.error(
                "rules_toml",
                "give either `rule_set` (a built-in id) or `rules_toml`, not both",
            );
            return None;
        }
        (_, Some(t)) => (t, "rules_toml"),
        (id, None) => {
            let id = id.unwrap_or(rulebook::DEFAULT_ID);
            match RuleBook::built_in_toml(id) {
                Some(t) => (t, "rule_set"),
                None => {
                    let ids: Vec<&str> = rulebook::BUILT_IN.iter().map(|(i, _)| *i).collect();
                    r.error(
                        "rule_set",
                        format!("unknown rule set \"{id}\"; built in: {}", ids.join(", ")),
                    );
                    return None;
                }
            }
        }
    };
    let mut overrides = Vec::new();
    match obj.get("limits") {
        None | Some(Value::Null) => {}
        Some(Value::Object(m)) => {
            for (path, v) in m {
                if let Some(value) = r.num_value(v, &join("limits", path), Num::Finite) {
                    overrides.push(LimitOverride {
                        path: path.clone(),
                        value,
                    });
                }
            }
        }
        Some(other) => {
            r.error(
                "limits",
                format!(
                    "must be an object {{\"g_never.limit_g\": 4.5, ..}}, got {}",
                    crate::input::type_name(other)
                ),
            );
            return None;
        }
    }
    match RuleBook::from_toml(text, &overrides) {
        Ok(v) => Some(v),
        Err(e) => {
            let at = overrides
                .iter()
                .find(|o| e.starts_with(&format!("{}:", o.path)) || e.contains(&o.path))
                .map(|o| join("limits", &o.path));
            let field = match at {
                Some(f) => f,
                None if !overrides.is_empty() => "limits".to_string(),
                None => field.to_string(),
            };
            r.error(field, format!("the rule set is not valid: {e}"));
            None
        }
    }
}
