//! The population part of a check's options: the riders/friction/push-off
//! grid (each a list or a range) or a `sample` of a count, a seed and ranges.

use super::population::{
    DEFAULT_SAMPLE_MASS_KG, DEFAULT_SAMPLE_SEED, DEFAULT_SAMPLE_START_SPEED_MPS, Population, Range,
    SAMPLE_MASS_LIMITS_KG, default_sample_friction,
};
use super::request::MAX_CASES;
use super::values::{range, values};
use crate::input::{Num, Reader, index, join};
use crate::rider::Rider;
use crate::sim::options::Model;
use serde_json::{Map, Value};

const SAMPLE_FIELDS: &[&str] = &["count", "seed", "mass_kg", "friction", "start_speed_mps"];

/// Reads the population from an `options` object (errors into `r`).
pub fn read_population(
    r: &mut Reader,
    obj: &Map<String, Value>,
    model: Model,
) -> Option<Population> {
    let grid_keys = ["riders", "friction", "start_speed_mps"];
    let friction_rule = Num::NonNegative {
        max: crate::geometry::limits::MAX_FRICTION,
    };
    let speed_rule = Num::NonNegative { max: 30.0 };
    let pop = if let Some(sample) = obj.get("sample").filter(|v| !v.is_null()) {
        for k in grid_keys.iter().filter(|k| obj.contains_key(**k)) {
            r.error(
                *k,
                "give either `sample` or the riders/friction/start_speed_mps lists, not both",
            );
        }
        read_sample(r, sample, friction_rule, speed_rule, model)?
    } else {
        let d = Population::default_for(model);
        let Population::Grid {
            riders: d_riders,
            friction: d_friction,
            start_speed_mps: d_speeds,
        } = d
        else {
            return None;
        };
        let riders = match obj.get("riders").filter(|v| !v.is_null()) {
            None => Some(d_riders),
            Some(v) => read_riders(r, v),
        };
        let friction = match obj.get("friction").filter(|v| !v.is_null()) {
            None => Some(d_friction),
            Some(v) => values(r, v, "friction", friction_rule, MAX_CASES),
        };
        let speeds = match obj.get("start_speed_mps").filter(|v| !v.is_null()) {
            None => Some(d_speeds),
            Some(v) => values(r, v, "start_speed_mps", speed_rule, MAX_CASES),
        };
        Population::Grid {
            riders: riders?,
            friction: friction?,
            start_speed_mps: speeds?,
        }
    };
    if pop.is_empty() || pop.len() > MAX_CASES {
        r.error(
            "",
            format!(
                "the population has {} cases; a check needs 1 to {MAX_CASES} (a documented limit)",
                pop.len()
            ),
        );
        return None;
    }
    Some(pop)
}

fn read_riders(r: &mut Reader, v: &Value) -> Option<Vec<Rider>> {
    let Value::Array(items) = v else {
        r.error(
            "riders",
            "must be an array of preset names or rider objects",
        );
        return None;
    };
    if items.is_empty() || items.len() > MAX_CASES {
        r.error("riders", format!("needs 1 to {MAX_CASES} riders"));
        return None;
    }
    let mut out = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        match Rider::from_json(item, &index("riders", i)) {
            Ok(rider) => out.push(rider),
            Err(e) => {
                for fe in e.errors {
                    r.error(fe.field, fe.message);
                }
            }
        }
    }
    (out.len() == items.len()).then_some(out)
}

fn read_sample(
    r: &mut Reader,
    v: &Value,
    friction: Num,
    speed: Num,
    model: Model,
) -> Option<Population> {
    let obj = r.object(v, "sample")?;
    r.deny_unknown(obj, "sample", SAMPLE_FIELDS);
    let count = r.num(
        obj,
        "sample",
        "count",
        Num::Range {
            min: 1.0,
            max: MAX_CASES as f64,
        },
    );
    if count.is_some_and(|c| c.fract() != 0.0) {
        r.error("sample.count", "must be a whole number");
    }
    let seed = r.opt_num(
        obj,
        "sample",
        "seed",
        Num::Range {
            min: 0.0,
            max: 9.007e15,
        },
    );
    if seed.is_some_and(|s| s.fract() != 0.0) {
        r.error("sample.seed", "must be a whole number");
    }
    let (lo, hi) = SAMPLE_MASS_LIMITS_KG;
    let mass_rule = Num::Range { min: lo, max: hi };
    let get = |r: &mut Reader, key: &str, rule: Num, default: (f64, f64)| match obj.get(key) {
        None | Some(Value::Null) => Some(Range {
            from: default.0,
            to: default.1,
        }),
        Some(v) => range(r, v, &join("sample", key), rule),
    };
    let mass_kg = get(r, "mass_kg", mass_rule, DEFAULT_SAMPLE_MASS_KG);
    let fr = get(r, "friction", friction, default_sample_friction(model));
    let sp = get(r, "start_speed_mps", speed, DEFAULT_SAMPLE_START_SPEED_MPS);
    Some(Population::Sample {
        count: count? as usize,
        seed: seed.map_or(DEFAULT_SAMPLE_SEED, |s| s as u64),
        mass_kg: mass_kg?,
        friction: fr?,
        start_speed_mps: sp?,
    })
}
