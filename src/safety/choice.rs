//! The rule set a request asks for, read from its `options` object: a
//! built-in set by id (`rule_set`), a set of the user's own (`rules_toml`),
//! and limit overrides by dotted path (`limits`). Rides and checks read it
//! alike, and every problem is reported at the field the user wrote:
//! `limits.g_never.limit_g` for an override that does not apply or breaks the
//! set's checks, `rules_toml` for a set that does not read.

use super::overrides::{Applied, LimitOverride};
use super::rulebook::{self, RuleBook};
use crate::input::{Num, Reader, join, type_name};
use crate::sim::SimOptions;
use serde_json::{Map, Value};

/// The option fields read here.
pub const FIELDS: [&str; 3] = ["rule_set", "rules_toml", "limits"];

/// The rule set chosen, and the limits the user changed.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleChoice {
    pub book: RuleBook,
    pub overrides: Vec<Applied>,
}

impl RuleChoice {
    /// `sim` with the set's stall test: the ride loop ends a ride by it, so
    /// that the ride stops where the set says it stalled.
    #[must_use]
    pub fn stall_test(&self, mut sim: SimOptions) -> SimOptions {
        let stall = self.book.stall();
        sim.stall_window_s = stall.window_s;
        sim.stall_min_advance_m = stall.min_advance_m;
        sim
    }
}

impl Default for RuleChoice {
    /// The default built-in set, unchanged.
    fn default() -> Self {
        let book = RuleBook::built_in_unchanged(rulebook::DEFAULT_ID)
            .expect("the default built-in rule set reads")
            .clone();
        RuleChoice {
            book,
            overrides: Vec::new(),
        }
    }
}

/// Reads [`FIELDS`] from `obj` (paths relative to the options object);
/// `None` when the set could not be had. A choice is only good when nothing
/// was reported to `r` (an override that is not a number is reported and left out).
pub fn read(r: &mut Reader, obj: &Map<String, Value>) -> Option<RuleChoice> {
    let (text, field) = source(r, obj)?;
    let overrides = read_overrides(r, obj)?;
    // A built-in set unchanged: the copy parsed once per process.
    if field == "rule_set" && overrides.is_empty() {
        let id = obj
            .get("rule_set")
            .and_then(Value::as_str)
            .unwrap_or(rulebook::DEFAULT_ID);
        if let Some(book) = RuleBook::built_in_unchanged(id) {
            return Some(RuleChoice {
                book: book.clone(),
                overrides: Vec::new(),
            });
        }
    }
    match RuleBook::from_toml(text, &overrides) {
        Ok((book, overrides)) => Some(RuleChoice { book, overrides }),
        Err(e) => {
            // The overrides are at fault only if the set reads without them.
            let set_reads = RuleBook::from_toml(text, &[]).is_ok();
            let at = match overrides.iter().find(|o| e.concerns(&o.path)) {
                Some(o) if set_reads => join("limits", &o.path),
                _ if set_reads => "limits".to_string(),
                _ => field.to_string(),
            };
            r.error(at, format!("the rule set is not valid: {e}"));
            None
        }
    }
}

/// The TOML of the chosen set, and the field that chose it.
fn source<'v>(r: &mut Reader, obj: &'v Map<String, Value>) -> Option<(&'v str, &'static str)> {
    let id = r.opt_str(obj, "", "rule_set");
    let custom = r.opt_str(obj, "", "rules_toml");
    match (id, custom) {
        (Some(_), Some(_)) => {
            r.error(
                "rules_toml",
                "give either `rule_set` (a built-in id) or `rules_toml`, not both",
            );
            None
        }
        (_, Some(t)) => Some((t, "rules_toml")),
        (id, None) => {
            let id = id.unwrap_or(rulebook::DEFAULT_ID);
            match RuleBook::built_in_toml(id) {
                Some(t) => Some((t, "rule_set")),
                None => {
                    let ids: Vec<&str> = rulebook::BUILT_IN.iter().map(|(i, _)| *i).collect();
                    r.error(
                        "rule_set",
                        format!("unknown rule set \"{id}\"; built in: {}", ids.join(", ")),
                    );
                    None
                }
            }
        }
    }
}

/// `limits`: `{"g_never.limit_g": 4.5, ..}`.
fn read_overrides(r: &mut Reader, obj: &Map<String, Value>) -> Option<Vec<LimitOverride>> {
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
                    type_name(other)
                ),
            );
            return None;
        }
    }
    Some(overrides)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn fields_of(options: Value) -> Vec<String> {
        let mut r = Reader::new();
        let got = read(&mut r, options.as_object().expect("an object"));
        match r.finish(()) {
            Ok(()) => {
                assert!(got.is_some());
                Vec::new()
            }
            Err(e) => e.errors.into_iter().map(|e| e.field).collect(),
        }
    }

    #[test]
    fn each_problem_is_reported_at_the_field_the_user_wrote() {
        assert!(fields_of(json!({})).is_empty());
        assert!(fields_of(json!({"rule_set": "astm-f2291"})).is_empty());
        assert!(fields_of(json!({"limits": {"g_never.limit_g": 4.5}})).is_empty());
        // An override of a limit that is not there, or that breaks a check
        // naming another limit too.
        assert_eq!(
            fields_of(json!({"limits": {"g_nope.limit_g": 1}})),
            ["limits.g_nope.limit_g"]
        );
        assert_eq!(
            fields_of(json!({"limits": {"g_safe.limit_g": 3, "g_brief.limit_g": 5}})),
            ["limits.g_brief.limit_g"]
        );
        // Body-axis envelopes are named by id, an override by a point inside.
        assert_eq!(
            fields_of(json!({"rule_set": "astm-f2291",
                             "limits": {"envelope.gz_positive.points.1.1": 9}})),
            ["limits.envelope.gz_positive.points.1.1"]
        );
        assert_eq!(fields_of(json!({"rules_toml": "[[["})), ["rules_toml"]);
        assert_eq!(
            fields_of(json!({"rules_toml": "x = 1", "limits": {"x": 2}})),
            ["rules_toml"]
        );
        assert_eq!(fields_of(json!({"rule_set": "nope"})), ["rule_set"]);
        assert_eq!(
            fields_of(json!({"rule_set": "en1069-1", "rules_toml": "x = 1"})),
            ["rules_toml"]
        );
        assert_eq!(fields_of(json!({"limits": [1]})), ["limits"]);
        assert_eq!(
            fields_of(json!({"limits": {"g_never.limit_g": "x"}})),
            ["limits.g_never.limit_g"]
        );
    }
}
