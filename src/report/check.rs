//! The printable report of a check: one self-contained HTML page (inline CSS
//! and SVG, no scripts, nothing fetched) that an inspector can file. It shows
//! what `--json` gives, for people.

use super::inspect;
use super::svg::{self, Mark};
use crate::check::result::{CaseResult, CheckResult, CheckZone, case_number};
use crate::geometry::audit::FindingSeverity;
use crate::safety::zones::Measure;
use crate::safety::{RuleSet, Severity, ZoneKind};
use std::fmt::Write;

/// Escapes text for HTML content and attribute values.
pub fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

pub const STYLE: &str = "body{font-family:system-ui,sans-serif;max-width:60rem;margin:1.5rem auto;padding:0 1rem;color:#222;font-size:14px}\
h1{font-size:1.5rem;margin-bottom:.2rem}h2{font-size:1.15rem;border-bottom:1px solid #ccc;margin-top:1.6rem}\
table{border-collapse:collapse;width:100%;margin:.4rem 0}td,th{border:1px solid #ccc;padding:.2rem .4rem;text-align:left;vertical-align:top}\
th{background:#f3f3f3}.pass{color:#1b5e20}.fail{color:#b71c1c}.badge{display:inline-block;padding:.2rem .7rem;border-radius:.3rem;color:#fff;font-weight:bold}\
.badge.pass{background:#2e7d32}.badge.fail{background:#c62828}.badge.informative{background:#455a64}.badge.inconclusive{background:#e65100}.inconclusive{color:#e65100}.mono{font-family:ui-monospace,monospace;font-size:12px;word-break:break-all}\
svg{max-width:100%;height:auto;display:block;margin:.5rem 0}.note{color:#555;font-size:12px}\
.rules td,.rules th{font-size:12px}table.cases{table-layout:fixed}.cases td,.cases th{font-size:10px;padding:.1rem .2rem;overflow-wrap:anywhere;hyphens:auto}.cases th:first-child{width:1.8rem}.rules tr.cite td{color:#555;font-size:11px;border-top:none}.rules tbody.rule{break-inside:avoid}table.hints{table-layout:fixed}.hints td,.hints th{font-size:11px;overflow-wrap:anywhere}.hints tr.cite td{color:#444;border-top:none}.hints tbody.hint{break-inside:avoid}.approval{break-inside:avoid}.approval td{height:2.2rem;width:70%}.approval td.tall{height:5rem}\
.secno{color:#555;margin-right:.3rem}nav.contents ol{list-style:none;padding-left:0;columns:2;font-size:12px;margin:.2rem 0}nav.contents li{break-inside:avoid}nav.contents a{color:inherit;text-decoration:none}@media (max-width:600px){nav.contents ol{columns:1}}nav.contents h2{margin-top:1rem}\
p{orphans:3;widows:3}section.identifiers{break-inside:avoid}\
@media print{body{margin:0;max-width:none}h2{break-after:avoid}tr,svg{break-inside:avoid}}";

/// The report for `r`.
pub fn report(r: &CheckResult) -> String {
    report_with(r, None, None)
}

/// The report for `r` with `notice` (HTML, as the comparison's "rerun with
/// calibrated values") under the verdict at the top of the first page, and
/// `extra` (a section's HTML, as the comparison's "Measured against
/// design") after the rule table.
pub fn report_with(r: &CheckResult, notice: Option<&str>, extra: Option<&str>) -> String {
    let mut h = String::new();
    let name = esc(&r.design.name);
    let (verdict, class) = match r.verdict.outcome {
        "pass" => ("PASS", "pass"),
        "fail" => ("FAIL", "fail"),
        _ => ("INFORMATIVE", "informative"),
    };
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>slidecheck: {name}: {verdict}</title><style>{STYLE}{}</style></head><body>",
        inspect::page_css(r)
    );
    // The headline after its first word, which the badge shows.
    let headline = r
        .verdict
        .headline
        .split_once(": ")
        .map_or(r.verdict.headline.as_str(), |(_, rest)| rest);
    let _ = write!(
        h,
        "<h1>{}: {name}</h1><p class=\"headline\"><span class=\"badge {class}\">{verdict}</span> {}. {} of {} cases fail. Rule set: {}{}. Checked {}.</p>",
        if r.rule_set.informative {
            "Informative check"
        } else {
            "Acceptance check"
        },
        esc(headline),
        r.verdict.cases_failed,
        r.verdict.cases_run,
        inspect::rule_set_line(r),
        if r.rule_set.overrides.is_empty() {
            ""
        } else {
            " (limits changed by the user)"
        },
        esc(&r.checked_at)
    );
    if let Some(n) = notice {
        h.push_str(n);
    }
    let contents_at = h.len();
    let body_from = h.len();
    inspect::identification(&mut h, r);
    verdict_section(&mut h, r);
    inspect::rule_table(&mut h, r);
    if let Some(x) = extra {
        h.push_str(x);
    }
    pictures(&mut h, r);
    budget_section(&mut h, r);
    zones_section(&mut h, r);
    hints_section(&mut h, r);
    dispatch_section(&mut h, r);
    audit_section(&mut h, r);
    cases_section(&mut h, &r.cases);
    inspect::approval(&mut h);
    inspect::identifiers(&mut h, r);
    let (numbered, contents) = number_sections(&h[body_from..]);
    h.truncate(body_from);
    h.insert_str(contents_at, &contents);
    h.push_str(&numbered);
    h.push_str("</body></html>\n");
    h
}

/// Numbers every `<h2>` of `body` in order ("3 Rules applied"; a heading
/// that starts "Appendix: " is lettered, "A Identifiers"), gives each an id
/// and returns the body with the numbers and the contents list that links
/// to them. The list names sections, not pages: Chromium, which prints the
/// report, does not implement CSS `target-counter()`, and a page number
/// guessed here could be wrong on another printer's paper; every printed
/// page says "page x of y" at its foot.
pub fn number_sections(body: &str) -> (String, String) {
    let mut out = String::with_capacity(body.len() + 256);
    let mut entries = Vec::new();
    let (mut number, mut letter) = (0usize, b'A');
    let mut rest = body;
    while let Some(at) = rest.find("<h2>") {
        let Some(len) = rest[at..].find("</h2>") else {
            break;
        };
        let title = &rest[at + 4..at + len];
        let (label, title) = match title.strip_prefix("Appendix: ") {
            Some(t) => {
                let l = format!("Appendix {}", letter as char);
                letter += 1;
                (l, t)
            }
            None => {
                number += 1;
                (number.to_string(), title)
            }
        };
        let id = format!("sec-{}", label.rsplit(' ').next().unwrap_or(&label));
        out.push_str(&rest[..at]);
        let _ = write!(
            out,
            "<h2 id=\"{id}\"><span class=\"secno\">{label}</span> {title}</h2>"
        );
        entries.push((id, label, title.to_string()));
        rest = &rest[at + len + 5..];
    }
    out.push_str(rest);
    let mut contents =
        String::from("<nav class=\"contents\"><h2 class=\"contents\">Contents</h2><ol>");
    for (id, label, title) in &entries {
        let _ = write!(
            contents,
            "<li><a href=\"#{id}\"><span class=\"secno\">{label}</span> {title}</a></li>"
        );
    }
    contents.push_str("</ol></nav>");
    (out, contents)
}

fn verdict_section(h: &mut String, r: &CheckResult) {
    let v = &r.verdict;
    h.push_str("<h2>Verdict</h2>");
    if v.reasons.is_empty() {
        h.push_str("<p class=\"pass\">No ride of the population breaks a rule.</p>");
    } else {
        h.push_str("<p class=\"fail\">Fails, because:</p><ol>");
        for line in &v.reasons {
            let _ = write!(h, "<li>{}</li>", esc(line));
        }
        h.push_str("</ol>");
    }
    if r.danger_zones.iter().any(|z| z.zone.kind == "rollover") {
        h.push_str("<p class=\"note\">Rollover is a warning: the three-sphere rider model turns over more readily than a real body after big swings (a known limit of the model). While turned over its back no longer meets the wall, so body-axis components (-Gz in particular) there describe the model more than a rider.</p>");
    }
    if !v.warnings.is_empty() {
        h.push_str("<p>Warnings (do not fail the check):</p><ul>");
        for line in &v.warnings {
            let _ = write!(h, "<li>{}</li>", esc(line));
        }
        h.push_str("</ul>");
    }
}

fn pictures(h: &mut String, r: &CheckResult) {
    let e = &r.envelope;
    // A body-axis set has no single G limits: colour by the built-in EN set's,
    // as the review page does.
    let (safe, never) = match (r.rule_set.g_safe_g, r.rule_set.g_never_g) {
        (Some(safe), Some(never)) => (safe, never),
        _ => {
            let en = RuleSet::en1069();
            (en.g_safe.limit_g, en.g_never.limit_g)
        }
    };
    let marks: Vec<Mark> = r
        .danger_zones
        .iter()
        .filter(|z| z.zone.severity == Severity::Fail)
        .map(|z| Mark {
            from_m: z.zone.from_m,
            to_m: z.zone.to_m,
            label: esc(&format!(
                "{} at {:.1}-{:.1} m",
                z.zone.kind, z.zone.from_m, z.zone.to_m
            )),
        })
        .collect();
    h.push_str("<h2>The axis from above, coloured by the worst G of the population</h2>");
    let air: Vec<(f64, f64)> = r
        .danger_zones
        .iter()
        .filter(|z| z.zone.kind == ZoneKind::Airborne.as_str())
        .map(|z| (z.zone.from_m, z.zone.to_m))
        .collect();
    h.push_str(&svg::top_view(e, &marks, &air, safe, never));
    if !marks.is_empty() {
        h.push_str("<p class=\"note\">Dashed rings: failing zones, numbered as in the danger-zone table.</p>");
    }
    h.push_str("<h2>The envelope along the chute (worst case over the population per bin)</h2>");
    let xs: Vec<f64> = e
        .from_m
        .iter()
        .zip(&e.to_m)
        .map(|(a, b)| 0.5 * (a + b))
        .collect();
    let safe_l = format!("{safe} g");
    let never_l = format!("{never} g");
    h.push_str(&svg::chart(
        "Filtered G",
        "g",
        &xs,
        &e.g_filtered.value,
        &[(safe, &safe_l), (never, &never_l)],
    ));
    h.push_str(&svg::chart("Speed", "m/s", &xs, &e.speed_mps.value, &[]));
    h.push_str(&svg::chart(
        "Height on the wall",
        "degrees from the bottom",
        &xs,
        &e.wall_angle_deg.value,
        &[(90.0, "90°")],
    ));
    h.push_str(&svg::chart(
        "Time without contact in the bin",
        "s",
        &xs,
        &e.airborne_s.value,
        &[],
    ));
}

/// The full model's water and energy budget of the representative case.
fn budget_section(h: &mut String, r: &CheckResult) {
    let Some(b) = &r.budget else {
        return;
    };
    let _ = write!(
        h,
        "<h2>Water and energy along the chute (case {}: {})</h2>",
        case_number(b.case),
        esc(&b.label)
    );
    let kj = |v: &[f64]| v.iter().map(|x| x / 1000.0).collect::<Vec<_>>();
    h.push_str(&svg::lines_chart(
        "Water speed",
        "m/s",
        &b.s_m,
        &[("water", "#00897b", &b.water_speed_mps)],
    ));
    let (pot, kin) = (kj(&b.released_potential_j), kj(&b.energy_kinetic_j));
    let (fr, air, water) = (
        kj(&b.loss_friction_j),
        kj(&b.loss_air_j),
        kj(&b.loss_water_j),
    );
    h.push_str(&svg::lines_chart(
        "Energy budget since the start",
        "kJ",
        &b.s_m,
        &[
            ("potential released", "#6d4c41", &pot),
            ("kinetic", "#1565c0", &kin),
            ("friction", "#c62828", &fr),
            ("air", "#7b1fa2", &air),
            ("water", "#00897b", &water),
        ],
    ));
    h.push_str("<p class=\"note\">What the drop released (with the start's kinetic energy) is the kinetic energy plus what friction with the contacts' damping, the air and the water have taken; the water's loss is negative where it carried the rider.</p>");
}

fn case_label(cases: &[CaseResult], i: usize) -> String {
    cases.get(i).map_or_else(
        || format!("case {}", case_number(i)),
        |c| format!("#{} {}", case_number(i), esc(&c.label())),
    )
}

fn zones_section(h: &mut String, r: &CheckResult) {
    h.push_str("<h2>Danger zones</h2>");
    if r.danger_zones.is_empty() {
        h.push_str("<p>None.</p>");
        return;
    }
    h.push_str("<table class=\"zones\"><tr><th>#</th><th>kind</th><th>severity</th><th>where (m)</th><th>worst</th><th>duration (s)</th><th>governing case</th><th>cases</th><th>reason</th></tr>");
    let fails = r
        .danger_zones
        .iter()
        .filter(|z| z.zone.severity == Severity::Fail)
        .count();
    for (i, z) in r.danger_zones.iter().enumerate() {
        zone_row(h, r, z, (i < fails).then_some(i + 1));
    }
    h.push_str("</table>");
}

/// What would pass, where the check was asked for hints: one row per
/// failing zone, numbered as the zones table numbers them.
fn hints_section(h: &mut String, r: &CheckResult) {
    let Some(hints) = &r.hints else { return };
    h.push_str("<h2>What would pass</h2>");
    let _ = write!(
        h,
        "<p>For each failing zone, the one design parameter that governs it was searched by riding the zone's governing case, and the whole check was run again with the value found ({} rides of at most {}{}). Each row is one change on its own; changes are not meant to be combined without checking again. A points design has no parameter to change: its rows are closed-form estimates of the local radius, not ridden.</p>",
        hints.rides,
        hints.max_rides,
        if hints.capped {
            "; the cap cut the search short"
        } else {
            ""
        }
    );
    if hints.items.is_empty() {
        h.push_str("<p>No zone fails: nothing to search.</p>");
        return;
    }
    h.push_str("<table class=\"hints\"><tr><th>zone</th><th>where (m)</th><th>field</th><th>now</th><th>needed</th><th>found</th><th>the check then</th></tr>");
    for hint in &hints.items {
        let num = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x} m"));
        let found = match hint.finding {
            "passes" => "passes",
            "passes_governing_case" => "passes the governing case only",
            "none_in_range" => "no value in range",
            "capped" => "cut short by the cap",
            "estimate" => "estimate",
            _ => "no parameter",
        };
        let then = hint.check_then.as_ref().map_or("-".to_string(), |t| {
            if t.pass {
                "passes".to_string()
            } else if t.failing_rules.is_empty() {
                t.outcome.to_string()
            } else {
                format!(
                    "fails on {}",
                    t.failing_rules
                        .iter()
                        .map(|x| crate::check::result::rule_label(x))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        });
        let _ = write!(
            h,
            "<tbody class=\"hint\"><tr><td>{}</td><td>{:.1}-{:.1}</td><td>{}</td><td>{}</td><td>{}</td><td>{found}</td><td>{}</td></tr><tr class=\"cite\"><td colspan=\"7\">{}</td></tr></tbody>",
            hint.zone + 1,
            hint.from_m,
            hint.to_m,
            hint.field
                .as_deref()
                .map_or("-".to_string(), |f| format!("<code>{}</code>", esc(f))),
            num(hint.value),
            num(hint.needed),
            esc(&then),
            esc(&hint.text)
        );
    }
    h.push_str("</table>");
}

/// What a zone is measured by, in its own unit: the exit speed for the
/// run-out, the time without contact for airborne stretches, the peak G for
/// the G zones; and its duration, blank for what happens at one point.
fn zone_measure(r: &CheckResult, z: &CheckZone) -> (String, String) {
    let duration = format!("{:.3}", z.zone.duration_s);
    let measure = ZoneKind::parse(z.zone.kind).map_or(Measure::PeakG, ZoneKind::measure);
    match measure {
        Measure::ExitSpeed => (
            r.cases
                .get(z.case)
                .and_then(|c| c.exit_speed_mps)
                .map_or("-".into(), |v| format!("exit speed {v:.2} m/s")),
            "-".into(),
        ),
        Measure::Nothing => ("-".into(), "-".into()),
        Measure::NoContact => (format!("no contact {duration} s"), duration),
        Measure::Duration => ("-".into(), duration),
        Measure::PeakG => (format!("peak {:.2} g", z.zone.peak_g), duration),
    }
}

fn zone_row(h: &mut String, r: &CheckResult, z: &CheckZone, number: Option<usize>) {
    let sev = match z.zone.severity {
        Severity::Fail => "<span class=\"fail\">fail</span>",
        Severity::Warning => "warning",
    };
    let (worst, duration) = zone_measure(r, z);
    let _ = write!(
        h,
        "<tr data-zone-kind=\"{}\"><td>{}</td><td>{}</td><td>{sev}</td><td>{:.1}-{:.1}</td><td>{worst}</td><td>{duration}</td><td>{}</td><td>{} of {}</td><td>{}</td></tr>",
        z.zone.kind,
        number.map_or(String::new(), |n| n.to_string()),
        z.zone.kind,
        z.zone.from_m,
        z.zone.to_m,
        case_label(&r.cases, z.case),
        z.cases.len(),
        r.cases.len(),
        esc(&z.zone.reason)
    );
}

fn dispatch_section(h: &mut String, r: &CheckResult) {
    let d = &r.dispatch;
    h.push_str("<h2>Dispatch interval</h2>");
    match d.interval_s {
        Some(t) => {
            let _ = write!(
                h,
                "<p><strong>{t:.2} s</strong> at least between two riders, so that no rider comes within {} m (centre of mass to centre of mass, along the chute) of the one ahead. Set by {} ahead of {} behind, near {:.1} m.</p>",
                d.gap_m,
                d.leader_case
                    .map_or("?".into(), |i| case_label(&r.cases, i)),
                d.follower_case
                    .map_or("?".into(), |i| case_label(&r.cases, i)),
                d.binding_at_m.unwrap_or(0.0)
            );
        }
        None => {
            let _ = write!(
                h,
                "<p class=\"fail\"><strong>No safe interval</strong>: {} stops in the chute near {:.1} m and blocks it for every rider behind.{}</p>",
                d.blocked_by_case
                    .map_or("a rider".into(), |i| case_label(&r.cases, i)),
                d.blocked_at_m.unwrap_or(0.0),
                d.interval_without_stops_s
                    .map_or(String::new(), |t| format!(
                        " Among the riders who get out, the interval would be {t:.2} s."
                    ))
            );
        }
    }
    let _ = write!(
        h,
        "<p class=\"note\">Method: {} (position grid {:.3} m).</p>",
        esc(d.method),
        d.resolution_m
    );
}

fn audit_section(h: &mut String, r: &CheckResult) {
    h.push_str("<h2>Design audit (geometry, before any ride)</h2>");
    if r.audit.is_empty() {
        h.push_str("<p>No findings.</p>");
        return;
    }
    h.push_str("<table><tr><th>kind</th><th>severity</th><th>where (m)</th><th>finding</th></tr>");
    for f in &r.audit {
        let other = match (f.other_from_m, f.other_to_m) {
            (Some(a), Some(b)) => format!(" and {a:.1}-{b:.1}"),
            _ => String::new(),
        };
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{:.1}-{:.1}{other}</td><td>{}</td></tr>",
            f.kind.as_str(),
            match f.severity {
                FindingSeverity::Info => "info",
                FindingSeverity::Warning => "warning",
            },
            f.from_m,
            f.to_m,
            esc(&f.message)
        );
    }
    h.push_str("</table>");
}

fn cases_section(h: &mut String, cases: &[CaseResult]) {
    let _ = write!(h, "<h2>The cases run ({})</h2>", cases.len());
    let rep = crate::check::representative(cases.len());
    if let Some(c) = cases.get(rep) {
        let (lo, hi) = cases.iter().fold((f64::INFINITY, 0.0f64), |(a, b), c| {
            (a.min(c.mean_speed_mps), b.max(c.max_speed_mps))
        });
        let _ = write!(
            h,
            "<p>Speeds as a timed sliding test reports them (average: the chute length ridden over the ride time). Representative case {} ({}): average {:.2} m/s, maximum {:.2} m/s. Over all cases: average from {lo:.2} m/s, maximum up to {hi:.2} m/s.</p>",
            case_number(rep),
            esc(&c.label()),
            c.mean_speed_mps,
            c.max_speed_mps
        );
    }
    h.push_str("<table class=\"cases\"><tr><th>#</th><th>rider</th><th>mass (kg)</th><th>friction</th><th>push-off (m/s)</th><th>outcome</th><th>time (s)</th><th>average speed (m/s)</th><th>max speed (m/s)</th><th>exit (m/s)</th><th>max G at (m)</th><th>result</th></tr>");
    for (i, c) in cases.iter().enumerate() {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{:.1}</td><td>{:.4}</td><td>{:.2}</td><td>{}</td><td>{:.2}</td><td>{:.2}</td><td>{:.2}</td><td>{}</td><td>{:.2} at {:.1}</td><td>{}</td></tr>",
            case_number(i),
            esc(&c.rider),
            c.mass_kg,
            c.friction,
            c.start_speed_mps,
            c.outcome,
            c.ride_time_s,
            c.mean_speed_mps,
            c.max_speed_mps,
            c.exit_speed_mps.map_or("-".into(), |v| format!("{v:.2}")),
            c.max_g,
            c.max_g_at_m,
            if c.pass {
                "<span class=\"pass\">pass</span>".to_string()
            } else {
                format!("<span class=\"fail\">fail ({})</span>", c.fails)
            }
        );
    }
    h.push_str("</table>");
}
