//! What changed between two revisions of a design, the `diff` use case for
//! the command line and the service alike: the stretches of the chute where
//! the axis or the cross-section changed ([`align`]), and, when asked, both
//! designs checked with the same options and compared rule by rule (the
//! worst value and margin in each), zone by zone (appeared, disappeared,
//! moved, unchanged: the old zone's stretch carried to the new chute by
//! the alignment) and verdict by verdict.

/// The two axes aligned.
pub mod align;

use crate::check::{self, CheckRequest, CheckResult};
use crate::input::{FieldError, InputError, Reader};
use crate::rides::Rides;
use crate::sim::{Observer, RunError, Share};
use serde::Serialize;
use serde_json::{Map, Value, json};

pub use align::{Alignment, Changed, GeometryDiff, Moved};

/// A diff request: `{"design": NEW, "old_design": OLD, "check"?: bool,
/// "options"?: {..the check's options..}}`.
pub struct DiffRequest {
    /// The new revision, read as a check's request with the options.
    pub new: CheckRequest,
    /// The old revision, with the same options.
    pub old: CheckRequest,
    /// Whether both are checked and compared rule by rule.
    pub check: bool,
    /// The options as given (an empty object for none).
    pub options_json: Map<String, Value>,
}

impl DiffRequest {
    /// Reads the request; every problem with its path from the body (the
    /// old design's under `old_design`).
    pub fn from_json(v: &Value) -> Result<DiffRequest, InputError> {
        let mut r = Reader::new();
        let Some(obj) = r.object(v, "") else {
            return Err(r.into_error());
        };
        r.deny_unknown(obj, "", &["design", "old_design", "check", "options"]);
        let mut errors = r.finish(()).err().map(|e| e.errors).unwrap_or_default();
        let check = match obj.get("check") {
            None | Some(Value::Null) => false,
            Some(Value::Bool(b)) => *b,
            Some(_) => {
                errors.push(FieldError {
                    field: "check".into(),
                    message: "must be true or false".into(),
                });
                false
            }
        };
        let options = obj.get("options").cloned().unwrap_or(Value::Null);
        let part = |design: &str| {
            let body = json!({
                "design": obj.get(design).cloned().unwrap_or(Value::Null),
                "options": options,
            });
            CheckRequest::from_json(&body).map_err(|e| {
                e.errors
                    .into_iter()
                    .map(|mut f| {
                        if let Some(rest) = f.field.strip_prefix("design") {
                            f.field = format!("{design}{rest}");
                        }
                        f
                    })
                    .collect::<Vec<_>>()
            })
        };
        let new = part("design");
        let old = part("old_design");
        // The options' problems are the same in both: say them once.
        let mut seen = std::collections::BTreeSet::new();
        for e in [&new, &old]
            .into_iter()
            .filter_map(|r| r.as_ref().err())
            .flatten()
        {
            if seen.insert((e.field.clone(), e.message.clone())) {
                errors.push(e.clone());
            }
        }
        match (new, old) {
            (Ok(new), Ok(old)) if errors.is_empty() => Ok(DiffRequest {
                new,
                old,
                check,
                options_json: options.as_object().cloned().unwrap_or_default(),
            }),
            _ => Err(InputError { errors }),
        }
    }
}

/// One design of the two, as the diff names it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Side {
    pub name: String,
    /// SHA-256 of the design as submitted.
    pub sha256: String,
    pub length_m: f64,
}

/// One rule in both checks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RuleChange {
    pub rule: String,
    pub limit: Option<f64>,
    pub unit: &'static str,
    pub old: RuleState,
    pub new: RuleState,
    /// New margin minus old (positive: more room).
    pub margin_change: Option<f64>,
}

/// A rule's state in one check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RuleState {
    pub worst: Option<f64>,
    pub worst_at_m: Option<f64>,
    pub margin: Option<f64>,
    pub status: &'static str,
}

/// A danger zone in either check, and what became of it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZoneChange {
    /// `appeared`, `disappeared`, `moved` or `unchanged`.
    pub change: &'static str,
    pub kind: &'static str,
    pub rule: &'static str,
    /// Its stretch in the old check and in the new (m), where it is there.
    pub old_from_m: Option<f64>,
    pub old_to_m: Option<f64>,
    pub new_from_m: Option<f64>,
    pub new_to_m: Option<f64>,
    /// The old stretch carried to the new chute by the alignment (m).
    pub old_on_new_from_m: Option<f64>,
    pub old_on_new_to_m: Option<f64>,
    pub old_severity: Option<crate::safety::Severity>,
    pub new_severity: Option<crate::safety::Severity>,
}

/// A verdict in one check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VerdictState {
    pub outcome: &'static str,
    pub headline: String,
    pub cases_failed: usize,
    pub cases_run: usize,
}

/// Both checks compared.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckDiff {
    pub old_verdict: VerdictState,
    pub new_verdict: VerdictState,
    pub rules: Vec<RuleChange>,
    pub zones: Vec<ZoneChange>,
}

/// The result document of a diff.
#[derive(Debug, Clone, Serialize)]
pub struct DiffResult {
    pub model_revision: u32,
    pub old: Side,
    pub new: Side,
    pub geometry: GeometryDiff,
    /// Both checks compared: present when asked for.
    pub check: Option<CheckDiff>,
    /// Both checks in full (for the report and the page's overlay); not
    /// serialised in the result, which points at them by content.
    #[serde(skip)]
    pub checks: Option<(CheckResult, CheckResult)>,
    /// Per 0.5 m of each chute, the worst filtered G of the population
    /// (the G curves the page overlays), when checked.
    pub g_envelope: Option<Envelopes>,
}

/// The two G envelopes, each along its own chute: per bin its start and
/// the highest filtered G of the population there (null where no ride
/// reached it).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Envelopes {
    pub old_from_m: Vec<f64>,
    pub old_g_filtered: Vec<Option<f64>>,
    pub new_from_m: Vec<f64>,
    pub new_g_filtered: Vec<Option<f64>>,
}

fn side(r: &CheckRequest) -> Side {
    Side {
        name: r.design.name.clone(),
        sha256: r.submitted_sha256.clone(),
        length_m: (r.design.axis.length_m() * 1e3).round() / 1e3,
    }
}

/// Runs the diff: the geometry, then both checks when asked (the old one
/// first; `obs` hears each).
pub fn run(req: &DiffRequest, obs: &mut dyn Observer) -> Result<DiffResult, RunError> {
    run_on(Rides::Pool(None), req, obs)
}

/// [`run`] with the checks' rides where `rides` says (the service's fair
/// scheduler).
pub fn run_on(
    rides: Rides<'_>,
    req: &DiffRequest,
    obs: &mut dyn Observer,
) -> Result<DiffResult, RunError> {
    let alignment = align::compare(&req.old.design.axis, &req.new.design.axis);
    let mut out = DiffResult {
        model_revision: crate::revision::MODEL_REVISION,
        old: side(&req.old),
        new: side(&req.new),
        geometry: alignment.diff.clone(),
        check: None,
        checks: None,
        g_envelope: None,
    };
    if req.check {
        // Each check's progress as its half of the diff's, so that what a
        // client polls never runs backwards.
        let old = check::run_on(rides, &req.old, &mut Share::new(obs, 0.0, 0.5))?;
        let new = check::run_on(rides, &req.new, &mut Share::new(obs, 0.5, 0.5))?;
        out.check = Some(compare_checks(&old, &new, &alignment));
        out.g_envelope = Some(Envelopes {
            old_from_m: old.envelope.from_m.clone(),
            old_g_filtered: old.envelope.g_filtered.value.clone(),
            new_from_m: new.envelope.from_m.clone(),
            new_g_filtered: new.envelope.g_filtered.value.clone(),
        });
        out.checks = Some((old, new));
    }
    Ok(out)
}

fn verdict(r: &CheckResult) -> VerdictState {
    VerdictState {
        outcome: r.verdict.outcome,
        headline: r.verdict.headline.clone(),
        cases_failed: r.verdict.cases_failed,
        cases_run: r.verdict.cases_run,
    }
}

/// Zones of one kind whose stretches (the old one carried to the new
/// chute) overlap or lie this close are the same zone (m).
const SAME_ZONE_M: f64 = 1.0;
/// A matched zone whose ends moved by more than this has moved (m).
const MOVED_ZONE_M: f64 = 0.5;

/// Compares two checks of the two designs.
pub fn compare_checks(old: &CheckResult, new: &CheckResult, al: &Alignment) -> CheckDiff {
    let rules = new
        .rule_table
        .iter()
        .map(|n| {
            let o = old.rule_table.iter().find(|o| o.rule == n.rule);
            let state = |r: Option<&check::rule_table::RuleRow>| RuleState {
                worst: r.and_then(|r| r.worst),
                worst_at_m: r.and_then(|r| r.worst_at_m),
                margin: r.and_then(|r| r.margin),
                status: r.map_or("absent", |r| r.status),
            };
            RuleChange {
                rule: n.rule.clone(),
                limit: n.limit,
                unit: n.unit,
                old: state(o),
                new: state(Some(n)),
                margin_change: n
                    .margin
                    .zip(o.and_then(|o| o.margin))
                    .map(|(a, b)| ((a - b) * 1e6).round() / 1e6 + 0.0),
            }
        })
        .collect();
    let r3 = |x: f64| (x * 1e3).round() / 1e3 + 0.0;
    let mut taken = vec![false; new.danger_zones.len()];
    let mut zones = Vec::new();
    for o in &old.danger_zones {
        let (a, b) = (r3(al.to_new(o.zone.from_m)), r3(al.to_new(o.zone.to_m)));
        let found = new.danger_zones.iter().enumerate().find(|(k, n)| {
            !taken[*k]
                && n.zone.kind == o.zone.kind
                && n.zone.from_m <= b + SAME_ZONE_M
                && n.zone.to_m >= a - SAME_ZONE_M
        });
        let mut z = ZoneChange {
            change: "disappeared",
            kind: o.zone.kind,
            rule: o.zone.rule,
            old_from_m: Some(o.zone.from_m),
            old_to_m: Some(o.zone.to_m),
            new_from_m: None,
            new_to_m: None,
            old_on_new_from_m: Some(a),
            old_on_new_to_m: Some(b),
            old_severity: Some(o.zone.severity),
            new_severity: None,
        };
        if let Some((k, n)) = found {
            taken[k] = true;
            z.change = if (n.zone.from_m - a).abs() > MOVED_ZONE_M
                || (n.zone.to_m - b).abs() > MOVED_ZONE_M
            {
                "moved"
            } else {
                "unchanged"
            };
            z.new_from_m = Some(n.zone.from_m);
            z.new_to_m = Some(n.zone.to_m);
            z.new_severity = Some(n.zone.severity);
        }
        zones.push(z);
    }
    for (k, n) in new.danger_zones.iter().enumerate() {
        if !taken[k] {
            zones.push(ZoneChange {
                change: "appeared",
                kind: n.zone.kind,
                rule: n.zone.rule,
                old_from_m: None,
                old_to_m: None,
                new_from_m: Some(n.zone.from_m),
                new_to_m: Some(n.zone.to_m),
                old_on_new_from_m: None,
                old_on_new_to_m: None,
                old_severity: None,
                new_severity: Some(n.zone.severity),
            });
        }
    }
    CheckDiff {
        old_verdict: verdict(old),
        new_verdict: verdict(new),
        rules,
        zones,
    }
}

impl DiffResult {
    /// The human summary, as the command line prints it.
    pub fn summary(&self) -> String {
        let g = &self.geometry;
        let mut s = format!(
            "{} ({:.2} m) -> {} ({:.2} m): ",
            self.old.name, g.old_length_m, self.new.name, g.new_length_m
        );
        if g.same_shape {
            s.push_str("the same axis and cross-sections\n");
        } else {
            s.push_str(&format!(
                "{} changed stretch{}, {} moved; {:.1} m of the new chute unchanged in shape\n",
                g.changed.len(),
                if g.changed.len() == 1 { "" } else { "es" },
                g.moved.len(),
                g.unchanged_m
            ));
        }
        for c in &g.changed {
            s.push_str(&format!("  changed: {}\n", c.description));
        }
        for m in &g.moved {
            s.push_str(&format!(
                "  moved: old {:.1}-{:.1} m is new {:.1}-{:.1} m ({:+.1} m along the chute, up to {:.2} m in space), same shape\n",
                m.old_from_m, m.old_to_m, m.new_from_m, m.new_to_m, m.shift_m, m.max_offset_m
            ));
        }
        if let Some(c) = &self.check {
            s.push_str(&format!(
                "  verdict: {} -> {}\n",
                c.old_verdict.headline, c.new_verdict.headline
            ));
            for r in &c.rules {
                let f = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3}"));
                s.push_str(&format!(
                    "  rule {}: worst {} -> {} {}, margin {} -> {} ({} -> {})\n",
                    r.rule,
                    f(r.old.worst),
                    f(r.new.worst),
                    r.unit,
                    f(r.old.margin),
                    f(r.new.margin),
                    r.old.status,
                    r.new.status
                ));
            }
            for z in &c.zones {
                let at = |a: Option<f64>, b: Option<f64>| match (a, b) {
                    (Some(a), Some(b)) => format!("{a:.1}-{b:.1} m"),
                    _ => "-".into(),
                };
                s.push_str(&format!(
                    "  zone {} {}: old {} -> new {}\n",
                    z.kind,
                    z.change,
                    at(z.old_from_m, z.old_to_m),
                    at(z.new_from_m, z.new_to_m)
                ));
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Records every fraction heard.
    struct Heard(Vec<f64>);

    impl Observer for Heard {
        fn progress(&mut self, fraction: f64) -> bool {
            self.0.push(fraction);
            true
        }
    }

    #[test]
    fn a_checked_diffs_progress_runs_from_0_to_1_and_never_back() {
        let design = |len: f64| {
            json!({"tube_radius_m": 0.5,
                   "start": {"position_m": [0, 0, 10], "heading_deg": 0, "slope_deg": -12},
                   "elements": [{"type": "straight", "length_m": len}]})
        };
        let body = json!({"design": design(12.0), "old_design": design(10.0), "check": true,
            "options": {"riders": ["adult"], "friction": [0.06], "start_speed_mps": [1]}});
        let req = DiffRequest::from_json(&body).expect("a valid request");
        let mut heard = Heard(Vec::new());
        let r = run(&req, &mut heard).expect("the diff runs");
        assert!(r.check.is_some());
        let h = &heard.0;
        assert!(h.len() >= 2, "{h:?}");
        assert!(h.windows(2).all(|w| w[1] >= w[0]), "{h:?}");
        assert!(h.iter().any(|&f| f > 0.0 && f <= 0.5), "{h:?}");
        assert_eq!(h.last().copied(), Some(1.0), "{h:?}");
        // A 2 m longer straight: 2 m added, nothing else.
        let g = &r.geometry;
        assert_eq!(g.changed.len(), 1, "{g:?}");
        assert!(
            (g.changed[0].new_to_m - g.changed[0].new_from_m - 2.0).abs() < 0.15,
            "{g:?}"
        );
    }
}
