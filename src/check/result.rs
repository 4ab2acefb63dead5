//! The check result: one verdict over the population, with the cases run, the
//! danger zones merged over the population (each naming the case that governs
//! it), the envelope, the audit and the dispatch interval.

use super::dispatch::Dispatch;
use super::envelope::{EnvelopeOut, Governing};
use super::identity::DesignHashes;
use super::population::{Case, FrictionFrom, Population, Range};
use super::request::CheckOptions;
use super::rule_table::RuleRow;
use crate::geometry::audit::{Finding, FindingSeverity};
use crate::geometry::{Design, MeasuredFriction, measured_friction};
use crate::ride::ZoneOut;
use crate::safety::rulebook::RuleSetInfo;
use crate::safety::{DangerZone, Severity, ZoneKind};
use crate::sim::Ride;
use serde::Serialize;

/// The design as the result names it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignInfo {
    pub name: String,
    /// SHA-256 of the design's canonical JSON.
    pub sha256: String,
    pub slide_length_m: f64,
    pub drop_m: f64,
    /// The design's `description` and `metadata` as given (null when absent).
    pub description: Option<String>,
    pub metadata: Option<serde_json::Value>,
}

/// Which program judged it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Software {
    pub name: &'static str,
    pub version: &'static str,
    /// The model revision that computed the result ([`crate::revision`]).
    pub model_revision: u32,
}

impl Software {
    pub fn this() -> Software {
        Software {
            name: env!("CARGO_PKG_NAME"),
            version: env!("CARGO_PKG_VERSION"),
            model_revision: crate::revision::MODEL_REVISION,
        }
    }
}

/// The number a person reads for the case at `index` in `cases`: cases are
/// numbered from 1 in every text (reasons, the report, the command line's
/// summary); the JSON's `index` and `case` fields stay positions from 0.
pub fn case_number(index: usize) -> usize {
    index + 1
}

/// One ride of the population, summarised.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseResult {
    pub index: usize,
    pub rider: String,
    pub mass_kg: f64,
    pub friction: f64,
    pub start_speed_mps: f64,
    /// `exited`, `stalled`, `ejected`, `time_limit`, `diverged`.
    pub outcome: &'static str,
    pub ride_time_s: f64,
    pub exit_speed_mps: Option<f64>,
    pub max_speed_mps: f64,
    /// Average speed (m/s): the chute length ridden (start to where the ride
    /// ended) over the ride time, as a timed sliding test measures it.
    pub mean_speed_mps: f64,
    /// Where the ride ended along the chute (m).
    pub end_s_m: f64,
    /// Highest filtered G (g) and where (m).
    pub max_g: f64,
    pub max_g_at_m: f64,
    /// Time with no contact at all (s).
    pub airborne_time_s: f64,
    pub pass: bool,
    /// Failing and warning zones of this ride.
    pub fails: usize,
    pub warnings: usize,
}

impl CaseResult {
    pub fn of(case: &Case, ride: &Ride, g_filtered: &[f64], zones: &[DangerZone]) -> CaseResult {
        let (i, max_g) =
            g_filtered
                .iter()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |m, (i, &g)| if g > m.1 { (i, g) } else { m },
                );
        let fails = zones
            .iter()
            .filter(|z| z.severity == Severity::Fail)
            .count();
        let air = ride.steps.contacts.iter().filter(|&&c| c == 0).count() as f64 * ride.dt_s;
        let start_m = ride.steps.s_m.first().copied().unwrap_or(0.0);
        let end_s_m = ride.end_s_m.min(ride.slide_length_m);
        let mean_speed_mps = if ride.end_t_s > 0.0 {
            ((end_s_m - start_m) / ride.end_t_s * 1e6).round() / 1e6 + 0.0
        } else {
            0.0
        };
        CaseResult {
            index: case.index,
            rider: case.rider.name.clone(),
            mass_kg: case.rider.mass_kg,
            friction: case.friction,
            start_speed_mps: case.start_speed_mps,
            outcome: ride.outcome.as_str(),
            ride_time_s: ride.end_t_s,
            exit_speed_mps: ride.exit_speed_mps,
            max_speed_mps: ride.max_speed_mps,
            mean_speed_mps,
            end_s_m,
            max_g,
            max_g_at_m: ride.steps.s_m.get(i).copied().unwrap_or(0.0),
            airborne_time_s: air,
            pass: fails == 0,
            fails,
            warnings: zones.len() - fails,
        }
    }

    /// `adult, friction 0.05, push-off 2 m/s`.
    pub fn label(&self) -> String {
        format!(
            "{}, friction {}, push-off {} m/s",
            self.rider,
            (self.friction * 1e4).round() / 1e4,
            (self.start_speed_mps * 1e3).round() / 1e3
        )
    }
}

/// A danger zone over the population: the zones of one kind whose chute
/// stretches overlap, merged, told by the case that governs it (the worst).
#[derive(Debug, Clone, Serialize)]
pub struct CheckZone {
    /// The governing case's zone as a single ride reports it (the fields of
    /// docs/contract.md, "`danger_zones`"), but `from_m`/`to_m` the union of the merged stretches (m).
    #[serde(flatten)]
    pub zone: ZoneOut,
    /// The governing case, and what it is.
    pub case: usize,
    pub rider: String,
    pub friction: f64,
    pub start_speed_mps: f64,
    /// Every case with a zone of this kind here.
    pub cases: Vec<usize>,
}

/// Zones of one kind less than this apart along the chute are one stretch (m).
pub const MERGE_GAP_M: f64 = 0.5;

/// How bad a zone is, to pick the governing case: G for G zones, exit speed
/// for run-out zones, duration for the rest.
fn badness(z: &DangerZone, c: &CaseResult) -> f64 {
    match z.kind {
        ZoneKind::GLimit | ZoneKind::GDuration | ZoneKind::GBrief | ZoneKind::GEnvelope => z.peak_g,
        ZoneKind::ExitSpeed => c.exit_speed_mps.unwrap_or(0.0),
        _ => z.duration_s,
    }
}

/// Merges every case's zones (`zones[i]` belongs to `cases[i]`), failures first,
/// then by position.
pub fn merge_zones(cases: &[CaseResult], zones: &[Vec<DangerZone>]) -> Vec<CheckZone> {
    let mut all: Vec<(usize, &DangerZone)> = zones
        .iter()
        .enumerate()
        .flat_map(|(i, zs)| zs.iter().map(move |z| (i, z)))
        .collect();
    all.sort_by(|a, b| {
        (a.1.kind, a.1.severity, a.1.rule)
            .cmp(&(b.1.kind, b.1.severity, b.1.rule))
            .then(a.1.from_m.total_cmp(&b.1.from_m))
            .then(a.0.cmp(&b.0))
    });
    let mut out: Vec<(CheckZone, f64)> = Vec::new();
    for (i, z) in all {
        let c = &cases[i];
        let bad = badness(z, c);
        let same = out.last_mut().filter(|(m, _)| {
            m.zone.kind == z.kind.as_str()
                && m.zone.severity == z.severity
                && m.zone.rule == z.rule
                && z.from_m <= m.zone.to_m + MERGE_GAP_M
        });
        match same {
            Some((m, worst)) => {
                m.zone.to_m = m.zone.to_m.max(z.to_m);
                if !m.cases.contains(&c.index) {
                    m.cases.push(c.index);
                }
                if bad > *worst || (bad == *worst && c.index < m.case) {
                    let (from_m, to_m) = (m.zone.from_m, m.zone.to_m);
                    let cases = std::mem::take(&mut m.cases);
                    *m = CheckZone {
                        cases,
                        ..zone(z, c)
                    };
                    (m.zone.from_m, m.zone.to_m) = (from_m, to_m);
                    *worst = bad;
                }
            }
            None => out.push((zone(z, c), bad)),
        }
    }
    let mut zs: Vec<CheckZone> = out.into_iter().map(|(z, _)| z).collect();
    // One stretch, one message: a warning of another case that a failure
    // of the same rule family covers goes (zones::covered_warnings).
    let covered = crate::safety::zones::covered_warnings(
        &zs.iter()
            .map(|z| (z.zone.kind, z.zone.severity, z.zone.from_m, z.zone.to_m))
            .collect::<Vec<_>>(),
    );
    let mut covered = covered.into_iter();
    zs.retain(|_| !covered.next().unwrap_or(false));
    for z in &mut zs {
        z.cases.sort_unstable();
    }
    zs.sort_by(|a, b| {
        (b.zone.severity.cmp(&a.zone.severity)).then(a.zone.from_m.total_cmp(&b.zone.from_m))
    });
    zs
}

fn zone(z: &DangerZone, c: &CaseResult) -> CheckZone {
    CheckZone {
        zone: ZoneOut::from(z),
        case: c.index,
        rider: c.rider.clone(),
        friction: c.friction,
        start_speed_mps: c.start_speed_mps,
        cases: vec![c.index],
    }
}

/// Pass or fail over the population, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckVerdict {
    /// True when no ride of the population has a failing zone.
    pub pass: bool,
    pub standard: String,
    pub rule_set: String,
    pub rule_set_version: String,
    /// True for an informative set (outside its standard's scope).
    pub informative: bool,
    /// True when the user overrode a limit of the set.
    pub modified: bool,
    pub cases_run: usize,
    pub cases_failed: usize,
    /// One line per failing merged zone, naming where, why and the governing case.
    pub reasons: Vec<String>,
    /// Warning zones and the audit's warnings, one line each.
    pub warnings: Vec<String>,
    /// What the verdict is: `pass` or `fail` for a set that judges
    /// acceptance, `within` or `outside` for an informative set (a second
    /// opinion outside its standard's scope, never an acceptance).
    pub outcome: &'static str,
    /// The verdict in one sentence, naming each failing rule and its kind
    /// (`FAIL: 1 of 9 rules, run-out speed, slidecheck's limit (...)`).
    pub headline: String,
    /// The rules broken, in the rule table's order.
    pub failing_rules: Vec<FailingRule>,
}

/// One rule broken, as the headline names it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FailingRule {
    /// The rule-set entry (`run_out`).
    pub rule: String,
    /// Its name in words (`run-out speed`).
    pub label: String,
    /// The rule table's `basis` (`clause`, `reported`, `own`, `unstated`).
    pub basis: &'static str,
    /// What kind of limit it is, in words, with the source's few words and
    /// any change the user made to it.
    pub basis_text: String,
}

/// A rule's name in words.
pub fn rule_label(rule: &str) -> String {
    match rule {
        "g_safe" => "safe G level".into(),
        "g_brief" => "time above the safe G level".into(),
        "g_never" => "never-exceed G".into(),
        "filter" => "G filter".into(),
        "run_out" => "run-out speed".into(),
        "airborne" => "time without contact".into(),
        "ejection" => "ejection from an open section".into(),
        "stall" => "stall".into(),
        "rollover" => "rollover".into(),
        other => format!("{other} envelope"),
    }
}

/// The standard's name without a parenthesis (`ASTM F2291`).
fn standard_name(rules: &RuleSetInfo) -> &str {
    rules.standard.split(" (").next().unwrap_or(&rules.standard)
}

/// What kind of limit `row` is, in words: a clause, a limit reported and
/// not verified, the set's own, or one the user changed.
pub fn basis_text(rules: &RuleSetInfo, row: &RuleRow) -> String {
    let note = |s: String| match &row.basis_note {
        Some(n) => format!("{s} ({n})"),
        None => s,
    };
    let standard = standard_name(rules);
    let kind = match row.basis {
        "clause" => format!(
            "{}, clause {}",
            rules.edition.as_deref().unwrap_or(standard),
            row.clause.as_deref().unwrap_or("?")
        ),
        "reported" => note(format!(
            "a limit {standard} is reported to set, not verified against its text"
        )),
        "own" if rules.built_in => note("slidecheck's limit".to_string()),
        "own" => note(format!("the rule file {}'s own limit", rules.id)),
        _ => "its basis is not stated in the rule file".to_string(),
    };
    if row.changed.is_empty() {
        return kind;
    }
    let changes: Vec<String> = row
        .changed
        .iter()
        .map(|c| format!("{} = {} (the rule file's {})", c.path, c.value, c.was))
        .collect();
    format!(
        "a limit changed by the user (options `limits`, `--limit`): {}; the rule file's is {kind}",
        changes.join(", ")
    )
}

/// How many of `rows` are of each basis, in words.
fn bases(rules: &RuleSetInfo, rows: &[RuleRow]) -> String {
    let n = |b: &str| rows.iter().filter(|r| r.basis == b).count();
    let standard = standard_name(rules);
    let mut parts = Vec::new();
    if n("clause") > 0 {
        parts.push(format!(
            "{} clauses of {}",
            n("clause"),
            rules.edition.as_deref().unwrap_or(standard)
        ));
    }
    if n("reported") > 0 {
        parts.push(format!(
            "{} limits {standard} is reported to set, not verified against its text",
            n("reported")
        ));
    }
    if n("own") > 0 {
        let whose = if rules.built_in {
            "slidecheck's own".to_string()
        } else {
            format!("the rule file {}'s own", rules.id)
        };
        parts.push(format!("{} {whose}", n("own")));
    }
    if n("unstated") > 0 {
        parts.push(format!("{} of unstated basis", n("unstated")));
    }
    let changed = rows.iter().filter(|r| !r.changed.is_empty()).count();
    if changed > 0 {
        parts.push(format!("{changed} changed by the user"));
    }
    parts.join("; ")
}

/// The verdict's outcome, its failing rules and its headline.
fn headline(
    rules: &RuleSetInfo,
    pass: bool,
    rows: &[RuleRow],
    zones: &[CheckZone],
) -> (&'static str, String, Vec<FailingRule>) {
    let mut failing: Vec<FailingRule> = rows
        .iter()
        .filter(|r| r.status == "fail")
        .map(|r| FailingRule {
            rule: r.rule.clone(),
            label: rule_label(&r.rule),
            basis: r.basis,
            basis_text: basis_text(rules, r),
        })
        .collect();
    // A failing zone whose rule has no row (never, by construction) still
    // names its rule.
    for z in zones.iter().filter(|z| z.zone.severity == Severity::Fail) {
        if !failing.iter().any(|f| f.rule == z.zone.rule) {
            failing.push(FailingRule {
                rule: z.zone.rule.to_string(),
                label: rule_label(z.zone.rule),
                basis: "unstated",
                basis_text: "its basis is not in the rule table".into(),
            });
        }
    }
    let total = rows.len();
    // Rules of one kind named together: "a and b, <kind>; c, <kind>".
    let mut groups: Vec<(Vec<&str>, &str)> = Vec::new();
    for f in &failing {
        match groups.iter_mut().find(|g| g.1 == f.basis_text) {
            Some(g) => g.0.push(&f.label),
            None => groups.push((vec![&f.label], &f.basis_text)),
        }
    }
    let named = groups
        .iter()
        .map(|(labels, kind)| format!("{}, {kind}", labels.join(" and ")))
        .collect::<Vec<_>>()
        .join("; ");
    let standard = standard_name(rules);
    if rules.informative {
        return if pass {
            (
                "within",
                format!(
                    "INFORMATIVE: within {standard}'s envelopes ({total} rules; not an acceptance: {standard} does not cover water slides)"
                ),
                failing,
            )
        } else {
            (
                "outside",
                format!(
                    "INFORMATIVE: outside {standard}'s envelopes: {} of {total} rules, {named} (not an acceptance: {standard} does not cover water slides)",
                    failing.len()
                ),
                failing,
            )
        };
    }
    let all_clauses = rows
        .iter()
        .all(|r| r.basis == "clause" && r.changed.is_empty());
    let under = match (&rules.edition, all_clauses) {
        (Some(ed), true) => format!(" under {ed}"),
        _ => String::new(),
    };
    if pass {
        (
            "pass",
            format!(
                "PASS{under}: none of {total} rules broken ({})",
                bases(rules, rows)
            ),
            failing,
        )
    } else {
        (
            "fail",
            format!("FAIL{under}: {} of {total} rules, {named}", failing.len()),
            failing,
        )
    }
}

impl CheckVerdict {
    pub fn new(
        rules: &RuleSetInfo,
        cases: &[CaseResult],
        zones: &[CheckZone],
        audit: &[Finding],
        rows: &[RuleRow],
    ) -> CheckVerdict {
        let line = |z: &CheckZone| {
            format!(
                "{} at {:.1}-{:.1} m: {} [governing case {}: {}; {} of {} cases]",
                z.zone.kind,
                z.zone.from_m,
                z.zone.to_m,
                z.zone.reason,
                case_number(z.case),
                cases[z.case].label(),
                z.cases.len(),
                cases.len()
            )
        };
        let reasons: Vec<String> = zones
            .iter()
            .filter(|z| z.zone.severity == Severity::Fail)
            .map(line)
            .collect();
        let mut warnings: Vec<String> = zones
            .iter()
            .filter(|z| z.zone.severity == Severity::Warning)
            .map(line)
            .collect();
        warnings.extend(
            audit
                .iter()
                .filter(|f| f.severity == FindingSeverity::Warning)
                .map(|f| format!("audit: {}", f.message)),
        );
        let pass = reasons.is_empty();
        let (outcome, headline, failing_rules) = headline(rules, pass, rows, zones);
        CheckVerdict {
            outcome,
            headline,
            failing_rules,
            pass,
            standard: rules.standard.clone(),
            rule_set: rules.id.clone(),
            rule_set_version: rules.version.clone(),
            informative: rules.informative,
            modified: !rules.overrides.is_empty(),
            cases_run: cases.len(),
            cases_failed: cases.iter().filter(|c| !c.pass).count(),
            reasons,
            warnings,
        }
    }
}

/// Ride settings shared by every case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSettings {
    pub dt_s: f64,
    pub g_filter_hz: f64,
    pub max_time_s: f64,
    pub start_s_m: f64,
    pub sample_interval_s: f64,
    pub bin_m: f64,
    pub dispatch_gap_m: f64,
    pub wall_margin_m: f64,
    /// `grid` or `sample`, and for a sample its count and seed.
    pub population: &'static str,
    pub sample_count: Option<usize>,
    pub sample_seed: Option<u64>,
    /// The ride model: `seed` or `full`.
    pub model: &'static str,
}

/// The population's friction: where it comes from, the friction it is
/// spread about, and its values (docs/contract.md, "The check").
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PopulationFriction {
    /// `model default`, `options` or `design.metadata.calibration` (the
    /// model's default spread about the design's measured friction); a
    /// comparison's calibrated check, whose result only its report shows,
    /// has `calibration` (the default spread about the friction it fitted).
    pub from: &'static str,
    /// The friction it is spread about: the model's own for its default,
    /// the measured one for the calibration, the geometric middle of the
    /// options' own values.
    pub nominal: f64,
    /// A grid's friction values; null for a sample.
    pub values: Option<Vec<f64>>,
    /// A sample's friction range; null for a grid.
    pub range: Option<Range>,
    /// With `from` the calibration: the measured friction as the design's
    /// `metadata.calibration` records it; else null.
    pub measured: Option<MeasuredFriction>,
    /// Why a `metadata.calibration` of the design was not read, or its
    /// measured friction not used; else null.
    pub note: Option<String>,
}

impl PopulationFriction {
    /// The friction of `o`'s population, checking `design`.
    pub fn of(o: &CheckOptions, design: &Design) -> PopulationFriction {
        let (values, range) = match &o.population {
            Population::Grid { friction, .. } => (Some(friction.clone()), None),
            Population::Sample { friction, .. } => (None, Some(*friction)),
        };
        let note = match (&o.friction_from, &design.measured_friction) {
            (FrictionFrom::Options, Some(m)) => Some(format!(
                "the design's measured friction {} (metadata.calibration) is not used: the \
                 options give the population's friction",
                m.value
            )),
            _ => measured_friction::not_read(design.metadata.as_ref()),
        };
        PopulationFriction {
            from: o.friction_from.as_str(),
            nominal: o.population.nominal_friction(&o.friction_from, o.sim.model),
            values,
            range,
            measured: o.friction_from.measured().cloned(),
            note,
        }
    }
}

/// Everything a check found.
#[derive(Debug, Clone, Serialize)]
pub struct CheckResult {
    /// When the check ran: RFC 3339, UTC (`SOURCE_DATE_EPOCH` pins it).
    pub checked_at: String,
    pub design: DesignInfo,
    /// SHA-256 of the design as submitted and as resolved.
    pub design_sha256: DesignHashes,
    pub software: Software,
    pub rule_set: RuleSetInfo,
    /// One row per rule of the set: the limit, the worst value, where, the
    /// case, the margin and the citation; passed rules too.
    pub rule_table: Vec<RuleRow>,
    pub verdict: CheckVerdict,
    pub danger_zones: Vec<CheckZone>,
    pub audit: Vec<Finding>,
    pub dispatch: Dispatch,
    pub settings: RunSettings,
    pub population_friction: PopulationFriction,
    pub cases: Vec<CaseResult>,
    /// Stretches of the chute and the case with the highest G there.
    pub governing: Vec<Governing>,
    pub envelope: EnvelopeOut,
    /// The full model's water and energy budget along the chute for the
    /// representative case; absent in the seed model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub budget: Option<Budget>,
    /// What would pass: each failing zone's governing parameter searched
    /// (only when the options ask for hints).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hints: Option<super::hints::Hints>,
}

/// One case's water speed and energy budget along the chute, at the last
/// series sample in each bin of the envelope (docs/contract.md, "`series`").
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Budget {
    pub case: usize,
    pub label: String,
    pub s_m: Vec<f64>,
    pub water_speed_mps: Vec<f64>,
    pub energy_kinetic_j: Vec<f64>,
    /// Potential energy released since the start (J): the negative of the
    /// series' `energy_potential_j`.
    pub released_potential_j: Vec<f64>,
    pub loss_air_j: Vec<f64>,
    pub loss_water_j: Vec<f64>,
    pub loss_friction_j: Vec<f64>,
}

impl Budget {
    /// `ride`'s budget at the last sample in each bin, in chute order; `None`
    /// in the seed model.
    pub fn of(case: &Case, ride: &Ride, bins: &super::envelope::Bins) -> Option<Budget> {
        let se = &ride.series;
        if se.energy_kinetic_j.is_empty() {
            return None;
        }
        let mut last = vec![None; bins.count];
        for k in 0..se.len() {
            last[bins.of(se.s_m[k])] = Some(k);
        }
        let idx: Vec<usize> = last.into_iter().flatten().collect();
        let pick = |v: &Vec<f64>, neg: bool| -> Vec<f64> {
            idx.iter()
                .map(|&k| {
                    let x = if neg { -v[k] } else { v[k] };
                    (x * 1e3).round() / 1e3 + 0.0
                })
                .collect()
        };
        Some(Budget {
            case: case.index,
            label: case.label(),
            s_m: pick(&se.s_m, false),
            water_speed_mps: pick(&se.water_speed_mps, false),
            energy_kinetic_j: pick(&se.energy_kinetic_j, false),
            released_potential_j: pick(&se.energy_potential_j, true),
            loss_air_j: pick(&se.loss_air_j, false),
            loss_water_j: pick(&se.loss_water_j, false),
            loss_friction_j: pick(&se.loss_friction_j, false),
        })
    }
}
