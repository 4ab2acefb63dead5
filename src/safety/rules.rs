//! Rule sets as data: each limit with its value, source and confidence, read from
//! TOML (`rules/en1069-1.toml` is built in).

use serde::{Deserialize, Serialize};

/// The built-in EN 1069-1 rule set, as shipped in `rules/en1069-1.toml`.
pub const EN1069_TOML: &str = include_str!("../../rules/en1069-1.toml");

/// Where a limit comes from and how sure we are of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cited {
    pub source: String,
    pub confidence: String,
    /// The standard's clause the limit stands in, where known (`7.1`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clause: Option<String>,
    /// What kind of rule it is: a clause of the named standard, a limit a
    /// secondary source reports the standard sets, or the rule set's own.
    #[serde(default)]
    pub basis: Basis,
    /// The few words a verdict names the rule's basis by, after its kind
    /// (`after DIN EN 1069-1:2010, not verified against EN 1069-1:2017`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub basis_note: Option<String>,
}

/// What kind of rule a limit is, by what its source is.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Basis {
    /// A clause of the named standard, read in its text (`clause` names it).
    Clause,
    /// A limit the standard is reported to set by a secondary source
    /// (`source` names it), its text not read: not verified.
    Reported,
    /// The rule set's own limit, with its reasoning in `source`.
    Own,
    /// The rule file does not say (a user's file that gives no `basis`).
    #[default]
    Unstated,
}

impl Basis {
    /// The basis as results name it.
    pub fn as_str(self) -> &'static str {
        match self {
            Basis::Clause => "clause",
            Basis::Reported => "reported",
            Basis::Own => "own",
            Basis::Unstated => "unstated",
        }
    }
}

impl Cited {
    /// The limit's kind and source in a few words, for a zone's reason (the
    /// rule table and the report give the source whole).
    pub fn short(&self) -> String {
        let note = self
            .basis_note
            .as_ref()
            .map_or(String::new(), |n| format!(", {n}"));
        match self.basis {
            Basis::Clause => format!("clause {}", self.clause.as_deref().unwrap_or("?")),
            Basis::Reported => format!("a reported limit{note}"),
            Basis::Own => format!("the rule set's own limit{note}"),
            Basis::Unstated => self.source.clone(),
        }
    }

    /// A clause basis without the clause it names is refused: a verdict
    /// would credit the standard with a clause nobody named.
    pub(crate) fn check(&self, path: &str) -> Result<(), RuleSetError> {
        if self.basis == Basis::Clause && self.clause.is_none() {
            return Err(RuleSetError::at(
                format!("{path}.clause"),
                "a limit whose basis is `clause` must name the clause",
            ));
        }
        Ok(())
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GLimit {
    pub limit_g: f64,
    #[serde(default)]
    pub max_duration_s: Option<f64>,
    #[serde(flatten)]
    pub cited: Cited,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Filter {
    pub cutoff_hz: f64,
    #[serde(flatten)]
    pub cited: Cited,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunOut {
    pub max_exit_speed_mps: f64,
    #[serde(flatten)]
    pub cited: Cited,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Airborne {
    pub report_min_duration_s: f64,
    pub max_duration_s: f64,
    #[serde(flatten)]
    pub cited: Cited,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stall {
    pub window_s: f64,
    pub min_advance_m: f64,
    #[serde(flatten)]
    pub cited: Cited,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rollover {
    pub max_tilt_deg: f64,
    /// `warning` or `fail`.
    pub severity: super::Severity,
    #[serde(flatten)]
    pub cited: Cited,
}

/// One rule set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleSet {
    pub id: String,
    pub standard: String,
    /// The standard's edition the set applies (`EN 1069-1:2017`); `version`
    /// is the rule file's own revision.
    #[serde(default)]
    pub edition: Option<String>,
    pub version: String,
    pub title: String,
    pub g_safe: GLimit,
    pub g_brief: GLimit,
    pub g_never: GLimit,
    pub filter: Filter,
    pub run_out: RunOut,
    pub airborne: Airborne,
    pub ejection: Cited,
    pub stall: Stall,
    pub rollover: Rollover,
}

/// A rule set that could not be read or checked, or a limit override that
/// does not apply: where in the set (dotted paths, as overrides name limits:
/// `g_never.limit_g`, `envelope.gz_positive.points.2`) and why. Requests map
/// the paths back to the field the user wrote.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", self.describe())]
pub struct RuleSetError {
    /// The limits the problem is about, the first the one at fault; empty
    /// when it is about the document as a whole (TOML syntax, a missing table).
    pub paths: Vec<String>,
    /// Why, without the path.
    pub message: String,
}

impl RuleSetError {
    /// A problem with the limit at `path`.
    pub fn at(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            paths: vec![path.into()],
            message: message.into(),
        }
    }

    /// A problem with the document as a whole (TOML that does not read).
    pub fn document(message: impl std::fmt::Display) -> Self {
        Self {
            paths: Vec::new(),
            message: message.to_string(),
        }
    }

    /// Whether the problem is about the limit at `path` or one inside or around it.
    pub fn concerns(&self, path: &str) -> bool {
        let within = |inner: &str, outer: &str| {
            inner == outer
                || inner
                    .strip_prefix(outer)
                    .is_some_and(|rest| rest.starts_with('.'))
        };
        self.paths
            .iter()
            .any(|p| within(path, p) || within(p, path))
    }

    fn describe(&self) -> String {
        match self.paths.first() {
            Some(p) => format!("{p}: {}", self.message),
            None => self.message.clone(),
        }
    }
}

impl RuleSet {
    /// The built-in EN 1069-1 set.
    pub fn en1069() -> RuleSet {
        RuleSet::from_toml(EN1069_TOML).expect("the built-in rule set parses")
    }

    /// Reads and checks a rule set.
    pub fn from_toml(text: &str) -> Result<RuleSet, RuleSetError> {
        Self::checked(toml::from_str(text).map_err(RuleSetError::document)?)
    }

    /// Reads and checks a rule set from the JSON form of its TOML, as the
    /// build writes it for the built-in sets (a tenth of the TOML parse).
    pub fn from_json(text: &str) -> Result<RuleSet, RuleSetError> {
        Self::checked(serde_json::from_str(text).map_err(RuleSetError::document)?)
    }

    /// `rs` if its limits and citations are sound.
    fn checked(rs: RuleSet) -> Result<RuleSet, RuleSetError> {
        let positive = [
            ("g_safe.limit_g", rs.g_safe.limit_g),
            ("g_brief.limit_g", rs.g_brief.limit_g),
            ("g_never.limit_g", rs.g_never.limit_g),
            ("run_out.max_exit_speed_mps", rs.run_out.max_exit_speed_mps),
            ("airborne.max_duration_s", rs.airborne.max_duration_s),
            ("stall.window_s", rs.stall.window_s),
            ("rollover.max_tilt_deg", rs.rollover.max_tilt_deg),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(RuleSetError::at(
                    name,
                    format!("must be a positive number, got {v}"),
                ));
            }
        }
        if rs
            .g_brief
            .max_duration_s
            .is_none_or(|d| d.is_nan() || d <= 0.0)
        {
            return Err(RuleSetError::at(
                "g_brief.max_duration_s",
                "must be a positive number",
            ));
        }
        if !(rs.stall.min_advance_m.is_finite() && rs.stall.min_advance_m >= 0.0) {
            return Err(RuleSetError::at(
                "stall.min_advance_m",
                format!("must be a number >= 0, got {}", rs.stall.min_advance_m),
            ));
        }
        for (path, c) in [
            ("g_safe", &rs.g_safe.cited),
            ("g_brief", &rs.g_brief.cited),
            ("g_never", &rs.g_never.cited),
            ("filter", &rs.filter.cited),
            ("run_out", &rs.run_out.cited),
            ("airborne", &rs.airborne.cited),
            ("ejection", &rs.ejection),
            ("stall", &rs.stall.cited),
            ("rollover", &rs.rollover.cited),
        ] {
            c.check(path)?;
        }
        if rs.g_never.limit_g < rs.g_brief.limit_g {
            return Err(RuleSetError {
                paths: vec!["g_never.limit_g".into(), "g_brief.limit_g".into()],
                message: format!(
                    "{} g must not be below g_brief.limit_g {} g",
                    rs.g_never.limit_g, rs.g_brief.limit_g
                ),
            });
        }
        Ok(rs)
    }

    /// `g_brief.max_duration_s` (checked present by `from_toml`).
    pub fn g_brief_max_s(&self) -> f64 {
        self.g_brief.max_duration_s.unwrap_or(0.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_set_has_the_seed_limits() {
        let rs = RuleSet::en1069();
        assert_eq!(rs.g_safe.limit_g, 2.6);
        assert_eq!(rs.g_never.limit_g, 4.0);
        assert_eq!(rs.g_brief_max_s(), 0.1);
        assert_eq!(rs.run_out.max_exit_speed_mps, 10.0);
        assert_eq!(rs.standard, "EN 1069-1");
    }

    #[test]
    fn a_broken_set_is_refused_with_the_field() {
        let bad = EN1069_TOML.replace("limit_g = 4.0", "limit_g = -1.0");
        let e = RuleSet::from_toml(&bad).unwrap_err();
        assert_eq!(e.paths, ["g_never.limit_g"]);
        assert!(
            e.to_string()
                .starts_with("g_never.limit_g: must be a positive")
        );
        assert!(e.concerns("g_never") && e.concerns("g_never.limit_g"));
        assert!(!e.concerns("g_never_x") && !e.concerns("g_brief.limit_g"));
    }
}
