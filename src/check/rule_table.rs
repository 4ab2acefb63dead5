//! The rule table of a check: one row per rule of the rule set, with the
//! limit applied, the worst value the population reached (whether or not it
//! broke the rule), where, in which case, the margin left and the citation.
//! Passed rules are rows too: an inspector files what was checked, not only
//! what failed.

use super::result::{CaseResult, CheckZone};
use crate::safety::axes::AxisRuleSet;
use crate::safety::filter::zero_phase_lowpass;
use crate::safety::rules::{Cited, RuleSet, Stall};
use crate::safety::{RuleBook, Severity, zones};
use crate::sim::{Ride, SimOptions};
use serde::Serialize;

/// What one ride reached against the rules that zones judge only when
/// broken: (value, where in m), `None` when it never came near.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Reached {
    /// The longest time above the safe G level (s).
    pub above_safe: Option<(f64, f64)>,
    /// The longest time without contact (s).
    pub airborne: Option<(f64, f64)>,
    /// The highest body tilt at a series sample (degrees).
    pub tilt: Option<(f64, f64)>,
    /// Per envelope of a body-axis set, the highest level of its signal (g).
    pub envelopes: Vec<Option<(f64, f64)>>,
}

/// The highest of `xs` and where (`s`), the first of equal ones.
fn highest(xs: &[f64], s: &[f64]) -> Option<(f64, f64)> {
    xs.iter().zip(s).fold(None, |m, (&x, &at)| match m {
        Some((v, _)) if v >= x => m,
        _ => Some((x, at)),
    })
}

impl Reached {
    /// What `ride`, judged by `book` on `g_filtered`, reached.
    pub fn of(book: &RuleBook, ride: &Ride, g_filtered: &[f64], opts: &SimOptions) -> Reached {
        let ser = &ride.series;
        let tilt = highest(&ser.body_tilt_deg, &ser.s_m);
        match book {
            RuleBook::Limits(r) => Reached {
                above_safe: zones::longest_above(ride, g_filtered, r.g_safe.limit_g),
                airborne: zones::longest_airborne(ride),
                tilt,
                envelopes: Vec::new(),
            },
            RuleBook::BodyAxes(r) => Reached {
                airborne: zones::longest_airborne(ride),
                tilt,
                envelopes: envelope_levels(r, ride, opts),
                ..Reached::default()
            },
        }
    }
}

fn envelope_levels(r: &AxisRuleSet, ride: &Ride, opts: &SimOptions) -> Vec<Option<(f64, f64)>> {
    let ser = &ride.series;
    let fs = 1.0 / opts.sample_interval_s;
    r.envelope
        .iter()
        .map(|env| {
            let raw = match env.component {
                crate::safety::axes::Component::Gx => &ser.gx,
                crate::safety::axes::Component::Gy => &ser.gy,
                crate::safety::axes::Component::Gz => &ser.gz,
            };
            let x = env.signal(&zero_phase_lowpass(raw, fs, r.filter.cutoff_hz));
            highest(&x, &ser.s_m)
        })
        .collect()
}

/// One rule of the set as the check applied it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RuleRow {
    /// The rule-set entry (`g_never`, `run_out`, an envelope's id).
    pub rule: String,
    /// What it asks, in words, with its numbers.
    pub requirement: String,
    /// The limit applied, in `unit`; null where the rule is not one number.
    pub limit: Option<f64>,
    pub unit: &'static str,
    /// The worst value over the population, in `unit`, where (m) and in
    /// which case (its index in `cases`); null where nothing was reached.
    pub worst: Option<f64>,
    pub worst_at_m: Option<f64>,
    pub case: Option<usize>,
    /// `limit - worst` in `unit`: negative where the rule is broken (for
    /// `rollover`'s tilt and the G levels, by how much).
    pub margin: Option<f64>,
    /// `pass`, `warning`, `fail`, `exceeded` (the safe G level, judged by
    /// `g_brief`), or `applied` (the G filter).
    pub status: &'static str,
    pub source: String,
    /// The standard's clause, where a source names one.
    pub clause: Option<String>,
    pub confidence: String,
    /// What kind of rule it is: `clause` (of the named standard, read in
    /// its text), `reported` (a limit a secondary source says the standard
    /// sets, not verified), `own` (the rule set's own limit, its reasoning
    /// in `source`) or `unstated` (a rule file that does not say).
    pub basis: &'static str,
    /// The few words the verdict names the basis by, where the file gives them.
    pub basis_note: Option<String>,
    /// The limits of this rule the user changed (the options' `limits`, the
    /// command line's `--limit`): the path, the value applied and the
    /// rule file's.
    pub changed: Vec<crate::safety::overrides::Applied>,
}

/// The rule an override's path changes: its first segment, or an
/// envelope's id (`envelope.gz_positive.points.2.1`).
pub fn rule_of_path(path: &str) -> &str {
    let mut parts = path.split('.');
    match (parts.next(), parts.next()) {
        (Some("envelope"), Some(id)) => id,
        (Some(first), _) => first,
        _ => path,
    }
}

/// Six decimals, and no -0.
fn r6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6 + 0.0
}

/// The worst of `value(case)` over the cases: (value, where, case index),
/// the first case on ties.
fn worst(
    cases: &[CaseResult],
    value: impl Fn(usize, &CaseResult) -> Option<(f64, f64)>,
) -> Option<(f64, f64, usize)> {
    cases
        .iter()
        .enumerate()
        .filter_map(|(i, c)| value(i, c).map(|(v, at)| (v, at, c.index)))
        .fold(None, |m, x| match m {
            Some(m) if m.0 >= x.0 => Some(m),
            _ => Some(x),
        })
}

/// The table's rows for every rule of `book`, in the set's order.
pub fn table(
    book: &RuleBook,
    g_filter_hz: f64,
    cases: &[CaseResult],
    reached: &[Reached],
    zones: &[CheckZone],
    overrides: &[crate::safety::overrides::Applied],
) -> Vec<RuleRow> {
    let mut rows = rows(book, g_filter_hz, cases, reached, zones);
    for o in overrides {
        let rule = rule_of_path(&o.path);
        if let Some(row) = rows.iter_mut().find(|r| r.rule == rule) {
            row.changed.push(o.clone());
        }
    }
    rows
}

fn rows(
    book: &RuleBook,
    g_filter_hz: f64,
    cases: &[CaseResult],
    reached: &[Reached],
    zones: &[CheckZone],
) -> Vec<RuleRow> {
    // A merged zone judged by `rule`: its worst severity.
    let judged = |rule: &str| {
        zones
            .iter()
            .filter(|z| z.zone.rule == rule)
            .map(|z| z.zone.severity)
            .max()
    };
    let row = Row {
        judged: &judged,
        cases,
    };
    match book {
        RuleBook::Limits(r) => limits_rows(r, g_filter_hz, &row, reached),
        RuleBook::BodyAxes(r) => axes_rows(r, g_filter_hz, &row, reached),
    }
}

/// What building a row needs besides the rule.
struct Row<'a> {
    judged: &'a dyn Fn(&str) -> Option<Severity>,
    cases: &'a [CaseResult],
}

/// What a worst value says on its own: a failure, a warning, or nothing.
type Judge<'a> = &'a dyn Fn(f64) -> Option<Severity>;

/// A rule that only a zone judges (the safe level, the envelopes, the filter).
fn unjudged(_: f64) -> Option<Severity> {
    None
}

impl Row<'_> {
    /// A row from the worst value; its status the worse of what `judge` says
    /// of the worst value and what the zones judged by `rule` say. A rule
    /// nobody came near shows 0 when it has a limit.
    fn numeric(
        &self,
        (rule, requirement): (&str, String),
        (limit, unit): (Option<f64>, &'static str),
        worst: Option<(f64, f64, usize)>,
        judge: Judge,
        cited: &Cited,
    ) -> RuleRow {
        let by_value = worst.and_then(|w| judge(w.0));
        let status = match by_value.max((self.judged)(rule)) {
            Some(Severity::Fail) => "fail",
            Some(Severity::Warning) => "warning",
            None => "pass",
        };
        let value = worst.map(|w| w.0).or(limit.map(|_| 0.0));
        RuleRow {
            rule: rule.to_string(),
            requirement,
            limit,
            unit,
            worst: value.map(r6),
            worst_at_m: worst.map(|w| r6(w.1)),
            case: worst.map(|w| w.2),
            margin: limit.zip(value).map(|(l, w)| r6(l - w)),
            status,
            source: cited.source.clone(),
            clause: cited.clause.clone(),
            confidence: cited.confidence.clone(),
            basis: cited.basis.as_str(),
            basis_note: cited.basis_note.clone(),
            changed: Vec::new(),
        }
    }

    /// The rides that ended in one of `outcomes`: how many, where the first
    /// ended and which it is; `None` when none did.
    fn count(&self, outcomes: &[&str]) -> Option<(f64, f64, usize)> {
        let mut hit = self.cases.iter().filter(|c| outcomes.contains(&c.outcome));
        let first = hit.next()?;
        Some(((1 + hit.count()) as f64, first.end_s_m, first.index))
    }
}

/// A count of rides (ejected, stopped) as a row: none allowed, so there is
/// no margin to tell.
fn count_row(row: &Row, rule: (&str, String), outcomes: &[&str], c: &Cited) -> RuleRow {
    let fails = |n: f64| (n > 0.0).then_some(Severity::Fail);
    let mut r = row.numeric(rule, (Some(0.0), "rides"), row.count(outcomes), &fails, c);
    r.margin = None;
    r
}

/// The rows every rule set shares: no ride ejected, none stopped.
fn outcome_rows(row: &Row, ejection: &Cited, stall: &Stall) -> [RuleRow; 2] {
    [
        count_row(
            row,
            (
                "ejection",
                "the rider never leaves an open section over its rim".into(),
            ),
            &["ejected"],
            ejection,
        ),
        count_row(
            row,
            (
                "stall",
                format!(
                    "the rider reaches the end (a stop: less than {} m of progress in {} s)",
                    stall.min_advance_m, stall.window_s
                ),
            ),
            &["stalled", "time_limit"],
            &stall.cited,
        ),
    ]
}

fn filter_row(cutoff_hz: f64, applied_hz: f64, c: &Cited) -> RuleRow {
    RuleRow {
        rule: "filter".into(),
        requirement: format!(
            "G judged after a {cutoff_hz} Hz low-pass (zero-phase Butterworth); this check applied {applied_hz} Hz"
        ),
        limit: Some(cutoff_hz),
        unit: "Hz",
        worst: None,
        worst_at_m: None,
        case: None,
        margin: None,
        status: "applied",
        source: c.source.clone(),
        clause: c.clause.clone(),
        confidence: c.confidence.clone(),
        basis: c.basis.as_str(),
        basis_note: c.basis_note.clone(),
        changed: Vec::new(),
    }
}

/// The rows of a rule set of limits: the G rules and the filter they are
/// judged after, then what the ride does (exit speed, flight, ejection,
/// stops, rollover).
fn limits_rows(r: &RuleSet, g_filter_hz: f64, row: &Row, reached: &[Reached]) -> Vec<RuleRow> {
    g_rows(r, g_filter_hz, row, reached)
        .into_iter()
        .chain(ride_rows(r, row, reached))
        .collect()
}

/// The G rules (safe level, brief excursions above it, never-exceed) and
/// the filter the G is judged after.
fn g_rows(r: &RuleSet, g_filter_hz: f64, row: &Row, reached: &[Reached]) -> [RuleRow; 4] {
    let (safe, never, brief) = (r.g_safe.limit_g, r.g_never.limit_g, r.g_brief_max_s());
    let max_g = worst(row.cases, |_, c| Some((c.max_g, c.max_g_at_m)));
    let mut g_safe = row.numeric(
        ("g_safe", format!("G at or below {safe} g is safe")),
        (Some(safe), "g"),
        max_g,
        &unjudged,
        &r.g_safe.cited,
    );
    if max_g.is_some_and(|w| w.0 > safe) {
        g_safe.status = "exceeded";
    }
    let above = worst(row.cases, |i, _| reached.get(i).and_then(|r| r.above_safe));
    [
        g_safe,
        row.numeric(
            (
                "g_brief",
                format!("G above {safe} g only for less than {brief} s"),
            ),
            (Some(brief), "s"),
            above,
            &|v| {
                (v >= brief)
                    .then_some(Severity::Fail)
                    .or((v > 0.0).then_some(Severity::Warning))
            },
            &r.g_brief.cited,
        ),
        row.numeric(
            ("g_never", format!("G never above {never} g")),
            (Some(never), "g"),
            max_g,
            &|v| (v > never).then_some(Severity::Fail),
            &r.g_never.cited,
        ),
        filter_row(r.filter.cutoff_hz, g_filter_hz, &r.filter.cited),
    ]
}

/// The rules on what the ride does: the exit speed into the run-out, time
/// without contact, ejections and stops, and the rider's tilt.
fn ride_rows(r: &RuleSet, row: &Row, reached: &[Reached]) -> [RuleRow; 5] {
    let air = r.airborne.max_duration_s;
    let tilt = r.rollover.max_tilt_deg;
    let exit = worst(row.cases, |_, c| c.exit_speed_mps.map(|v| (v, c.end_s_m)));
    let [ejected, stopped] = outcome_rows(row, &r.ejection, &r.stall);
    [
        row.numeric(
            (
                "run_out",
                format!(
                    "exit speed at most {} m/s into the run-out",
                    r.run_out.max_exit_speed_mps
                ),
            ),
            (Some(r.run_out.max_exit_speed_mps), "m/s"),
            exit,
            &|v| (v > r.run_out.max_exit_speed_mps).then_some(Severity::Fail),
            &r.run_out.cited,
        ),
        row.numeric(
            (
                "airborne",
                format!(
                    "no contact with the wall at most {air} s (listed from {} s)",
                    r.airborne.report_min_duration_s
                ),
            ),
            (Some(air), "s"),
            worst(row.cases, |i, _| reached.get(i).and_then(|r| r.airborne)),
            &|v| {
                (v > air)
                    .then_some(Severity::Fail)
                    .or((v >= r.airborne.report_min_duration_s).then_some(Severity::Warning))
            },
            &r.airborne.cited,
        ),
        ejected,
        stopped,
        row.numeric(
            (
                "rollover",
                format!("the rider stays on its back: body tilt at most {tilt}°"),
            ),
            (Some(tilt), "°"),
            worst(row.cases, |i, _| reached.get(i).and_then(|r| r.tilt)),
            &|v| (v > tilt).then_some(r.rollover.severity),
            &r.rollover.cited,
        ),
    ]
}

fn axes_rows(r: &AxisRuleSet, g_filter_hz: f64, row: &Row, reached: &[Reached]) -> Vec<RuleRow> {
    let mut rows: Vec<RuleRow> = r
        .envelope
        .iter()
        .enumerate()
        .map(|(k, env)| {
            let points: Vec<String> = env
                .points
                .iter()
                .map(|p| format!("{} g for {} s", p[1], p[0]))
                .collect();
            row.numeric(
                (
                    &env.id,
                    format!(
                        "{} within its duration envelope: {}",
                        env.id,
                        points.join(", ")
                    ),
                ),
                (None, "g"),
                worst(row.cases, |i, _| {
                    reached
                        .get(i)
                        .and_then(|r| r.envelopes.get(k).copied().flatten())
                }),
                &unjudged,
                &env.cited,
            )
        })
        .collect();
    rows.push(filter_row(r.filter.cutoff_hz, g_filter_hz, &r.filter.cited));
    rows.extend(outcome_rows(row, &r.ejection, &r.stall));
    rows
}
