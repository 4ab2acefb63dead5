//! A rule set of either kind (EN 1069-1 style limits, or body-axis envelopes),
//! chosen by its built-in id or read from TOML, with limit overrides, judging
//! one ride: G filtered, danger zones found, a verdict given.

use super::axes::{ASTM_F2291_TOML, AxisRuleSet};
use super::filter::zero_phase_lowpass;
use super::overrides::{self, Applied, LimitOverride};
use super::rules::{EN1069_TOML, RuleSet, RuleSetError, Stall};
use super::{DangerZone, Verdict, zones};
use crate::sim::{Ride, SimOptions};
use serde::Serialize;

/// The built-in rule sets: id and TOML.
pub const BUILT_IN: &[(&str, &str)] = &[("en1069-1", EN1069_TOML), ("astm-f2291", ASTM_F2291_TOML)];

/// The built-in rule sets as JSON, in the order of [`BUILT_IN`]: each TOML
/// file converted by `build.rs`.
const BUILT_IN_JSON: [&str; 2] = [
    include_str!(concat!(env!("OUT_DIR"), "/rules/en1069-1.json")),
    include_str!(concat!(env!("OUT_DIR"), "/rules/astm-f2291.json")),
];

/// The id of the default rule set.
pub const DEFAULT_ID: &str = "en1069-1";

/// One rule set.
#[derive(Debug, Clone, PartialEq)]
pub enum RuleBook {
    /// G with duration, contact, ejection, stall, run-out (EN 1069-1).
    Limits(Box<RuleSet>),
    /// Body-axis G against duration envelopes (ASTM F2291 style).
    BodyAxes(Box<AxisRuleSet>),
}

/// What a rule set is, as a result names it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RuleSetInfo {
    pub id: String,
    pub standard: String,
    /// The standard's edition the set applies, where it names one.
    pub edition: Option<String>,
    /// The rule file's own revision (not an edition of the standard).
    pub version: String,
    pub title: String,
    /// True for a second opinion outside the standard's scope.
    pub informative: bool,
    /// The safe and never-exceed G levels (g), for sets that have them.
    pub g_safe_g: Option<f64>,
    pub g_never_g: Option<f64>,
    /// The other limits a chart can draw, for sets that have them: the
    /// highest exit speed (m/s), the longest flight that is only a warning
    /// (s) and the body tilt that counts as turned over (degrees).
    pub max_exit_speed_mps: Option<f64>,
    pub airborne_max_s: Option<f64>,
    pub rollover_max_tilt_deg: Option<f64>,
    /// The limits the user changed, with what they replaced.
    pub overrides: Vec<Applied>,
    /// True for one of slidecheck's built-in sets (with the user's changes
    /// to its limits, if any), false for a rule file the user gave.
    pub built_in: bool,
}

/// One ride judged.
#[derive(Debug, Clone)]
pub struct Judged {
    /// Filtered G at every integration step.
    pub g_filtered: Vec<f64>,
    pub zones: Vec<DangerZone>,
    pub verdict: Verdict,
}

impl RuleBook {
    /// A built-in set as its file reads, each parsed once per process
    /// (when first asked for).
    pub fn built_in_unchanged(id: &str) -> Option<&'static RuleBook> {
        type Slot = std::sync::OnceLock<Option<RuleBook>>;
        static BOOKS: [Slot; BUILT_IN.len()] = [const { Slot::new() }; BUILT_IN.len()];
        let k = BUILT_IN.iter().position(|(i, _)| *i == id)?;
        BOOKS[k]
            .get_or_init(|| RuleBook::from_built_in_json(BUILT_IN_JSON[k]).ok())
            .as_ref()
    }

    /// A built-in set from the JSON the build wrote from its TOML: the
    /// same set (a test holds them equal) for a tenth of a TOML parse, which
    /// every process that judges a ride pays once.
    fn from_built_in_json(text: &str) -> Result<RuleBook, RuleSetError> {
        let keys: std::collections::BTreeMap<String, serde::de::IgnoredAny> =
            serde_json::from_str(text).map_err(RuleSetError::document)?;
        Ok(if keys.contains_key("envelope") {
            RuleBook::BodyAxes(Box::new(AxisRuleSet::from_json(text)?))
        } else {
            RuleBook::Limits(Box::new(RuleSet::from_json(text)?))
        })
    }

    /// The TOML of a built-in set.
    pub fn built_in_toml(id: &str) -> Option<&'static str> {
        BUILT_IN.iter().find(|(i, _)| *i == id).map(|(_, t)| *t)
    }

    /// Reads a rule set from TOML after applying `overrides`; a set with
    /// `[[envelope]]` tables is a body-axis set. Errors name the path.
    pub fn from_toml(
        text: &str,
        overrides: &[LimitOverride],
    ) -> Result<(RuleBook, Vec<Applied>), RuleSetError> {
        let (text, applied) = overrides::apply(text, overrides)?;
        let is_axes = toml::from_str::<toml::Table>(&text)
            .map_err(RuleSetError::document)?
            .contains_key("envelope");
        let book = if is_axes {
            RuleBook::BodyAxes(Box::new(AxisRuleSet::from_toml(&text)?))
        } else {
            RuleBook::Limits(Box::new(RuleSet::from_toml(&text)?))
        };
        Ok((book, applied))
    }

    /// Names and overrides, for a result.
    pub fn info(&self, overrides: Vec<Applied>) -> RuleSetInfo {
        let (id, standard, version, title, informative) = match self {
            RuleBook::Limits(r) => (&r.id, &r.standard, &r.version, &r.title, false),
            RuleBook::BodyAxes(r) => (&r.id, &r.standard, &r.version, &r.title, r.informative),
        };
        let edition = match self {
            RuleBook::Limits(r) => r.edition.clone(),
            RuleBook::BodyAxes(r) => r.edition.clone(),
        };
        let (g_safe_g, g_never_g) = match self {
            RuleBook::Limits(r) => (Some(r.g_safe.limit_g), Some(r.g_never.limit_g)),
            RuleBook::BodyAxes(_) => (None, None),
        };
        let limits = match self {
            RuleBook::Limits(r) => Some(r),
            RuleBook::BodyAxes(_) => None,
        };
        // A built-in set is one that reads as the built-in file of its id
        // with the same limits changed.
        let again: Vec<LimitOverride> = overrides
            .iter()
            .map(|o| LimitOverride {
                path: o.path.clone(),
                value: o.value,
            })
            .collect();
        let built_in = if again.is_empty() {
            Self::built_in_unchanged(id).is_some_and(|b| b == self)
        } else {
            Self::built_in_toml(id)
                .and_then(|t| RuleBook::from_toml(t, &again).ok())
                .is_some_and(|(b, _)| &b == self)
        };
        RuleSetInfo {
            built_in,
            g_safe_g,
            g_never_g,
            max_exit_speed_mps: limits.map(|r| r.run_out.max_exit_speed_mps),
            airborne_max_s: limits.map(|r| r.airborne.max_duration_s),
            rollover_max_tilt_deg: limits.map(|r| r.rollover.max_tilt_deg),
            id: id.clone(),
            standard: standard.clone(),
            edition,
            version: version.clone(),
            title: title.clone(),
            informative,
            overrides,
        }
    }

    /// When a ride counts as stalled.
    pub fn stall(&self) -> &Stall {
        match self {
            RuleBook::Limits(r) => &r.stall,
            RuleBook::BodyAxes(r) => &r.stall,
        }
    }

    /// The low-pass cut-off the set judges G after (Hz).
    pub fn filter_cutoff_hz(&self) -> f64 {
        match self {
            RuleBook::Limits(r) => r.filter.cutoff_hz,
            RuleBook::BodyAxes(r) => r.filter.cutoff_hz,
        }
    }

    /// Judges one ride: G at every step low-passed with `opts.g_filter_hz`
    /// (zero phase), the zones of the set's kind, the verdict.
    pub fn judge(&self, ride: &Ride, opts: &SimOptions) -> Judged {
        let g_filtered = zero_phase_lowpass(&ride.steps.g, 1.0 / ride.dt_s, opts.g_filter_hz);
        match self {
            RuleBook::Limits(rules) => {
                let zones = zones::find(ride, &g_filtered, rules);
                let verdict = Verdict::from_zones(&zones, rules);
                Judged {
                    g_filtered,
                    zones,
                    verdict,
                }
            }
            RuleBook::BodyAxes(rules) => {
                let mut zones = rules.envelope_zones(&ride.series, opts.sample_interval_s);
                zones.extend(zones::outcome_zones(
                    ride,
                    &g_filtered,
                    &rules.ejection,
                    &rules.stall,
                ));
                zones.sort_by(|a, b| a.t_from_s.total_cmp(&b.t_from_s).then(a.kind.cmp(&b.kind)));
                let verdict = Verdict::named(&zones, &rules.standard, &rules.id, &rules.version);
                Judged {
                    g_filtered,
                    zones,
                    verdict,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_json_is_the_toml() {
        for (k, (id, text)) in BUILT_IN.iter().enumerate() {
            let from_toml = RuleBook::from_toml(text, &[]).unwrap().0;
            let from_json = RuleBook::from_built_in_json(BUILT_IN_JSON[k]).unwrap();
            assert_eq!(from_json, from_toml, "{id}");
            assert_eq!(RuleBook::built_in_unchanged(id), Some(&from_toml), "{id}");
        }
    }

    #[test]
    fn both_built_in_sets_read_as_their_kind() {
        for (id, text) in BUILT_IN {
            let (book, applied) = RuleBook::from_toml(text, &[]).unwrap();
            assert!(applied.is_empty());
            let info = book.info(applied);
            assert_eq!(&info.id, id);
            match (&book, *id) {
                (RuleBook::Limits(_), "en1069-1") => assert!(!info.informative),
                (RuleBook::BodyAxes(r), "astm-f2291") => {
                    assert!(info.informative);
                    assert_eq!(r.envelope.len(), 4);
                }
                _ => panic!("{id} read as the wrong kind"),
            }
            assert_eq!(book.filter_cutoff_hz(), 5.0);
        }
    }

    #[test]
    fn an_override_that_breaks_validation_is_refused() {
        let o = LimitOverride {
            path: "g_never.limit_g".into(),
            value: 2.0,
        };
        let e = RuleBook::from_toml(EN1069_TOML, &[o]).unwrap_err();
        assert!(e.concerns("g_never.limit_g"), "{e}");
    }
}
