//! Pure safety judgement: G filtering, rule sets as data, danger zones and the
//! verdict.

/// Body-axis rule sets (ASTM F2291 style): G components against duration envelopes.
pub mod axes;
/// The rule set a request asks for, read from its options.
pub mod choice;
/// The zero-phase accelerometer low-pass.
pub mod filter;
/// The rate of change of the filtered G (informative).
pub mod jerk;
/// Limit overrides applied to a rule set's TOML before it is read.
pub mod overrides;
/// Either kind of rule set, chosen by name or read from TOML, judging a ride.
pub mod rulebook;
/// Rule sets with their sources.
pub mod rules;
/// Danger zones along the chute.
pub mod zones;

pub use rulebook::RuleBook;
pub use rules::RuleSet;
pub use zones::{DangerZone, Severity, ZoneKind};

use serde::Serialize;

/// Pass or fail, by which rules, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    pub pass: bool,
    /// The standard the rule set transcribes ("EN 1069-1").
    pub standard: String,
    /// Rule-set id and version.
    pub rule_set: String,
    pub rule_set_version: String,
    /// One line per failing zone.
    pub reasons: Vec<String>,
    /// One line per warning zone.
    pub warnings: Vec<String>,
}

impl Verdict {
    /// Passes when no zone is a fail (docs/contract.md, "`verdict` and `rule_set`").
    pub fn from_zones(zones: &[DangerZone], rules: &RuleSet) -> Verdict {
        Verdict::named(zones, &rules.standard, &rules.id, &rules.version)
    }

    /// As [`Verdict::from_zones`], for any rule set given by its names.
    pub fn named(zones: &[DangerZone], standard: &str, id: &str, version: &str) -> Verdict {
        let line = |z: &DangerZone| {
            format!(
                "{} at {:.1}-{:.1} m (t {:.2}-{:.2} s): {}",
                z.kind.as_str(),
                z.from_m,
                z.to_m,
                z.t_from_s,
                z.t_to_s,
                z.reason
            )
        };
        let reasons: Vec<String> = zones
            .iter()
            .filter(|z| z.severity == Severity::Fail)
            .map(line)
            .collect();
        let warnings = zones
            .iter()
            .filter(|z| z.severity == Severity::Warning)
            .map(line)
            .collect();
        Verdict {
            pass: reasons.is_empty(),
            standard: standard.to_string(),
            rule_set: id.to_string(),
            rule_set_version: version.to_string(),
            reasons,
            warnings,
        }
    }
}
