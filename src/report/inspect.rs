//! The inspector's parts of the report: what was checked (when, by which
//! software, the design's hashes, description and metadata), the rule table
//! with its citations, the print furniture (page headers and footers) and the
//! approval block.

use super::check::esc;
use crate::check::result::{CheckResult, case_number};
use crate::check::rule_table::RuleRow;
use crate::geometry::MeasuredFriction;
use std::fmt::Write;

/// `s` as a CSS string literal: everything but letters, digits and spaces
/// escaped, so that no design name can close the string or the style element.
pub fn css_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        if c.is_ascii_alphanumeric() || c == ' ' {
            out.push(c);
        } else {
            let _ = write!(out, "\\{:x} ", c as u32);
        }
    }
    out.push('"');
    out
}

/// The printed page: the printer's paper (A4 and Letter both fit the
/// report's widest table) with 18 mm and 14 mm margins, the design and the
/// date at the top, the verdict and page x of y at the bottom (CSS margin
/// boxes, which Chromium prints since 131).
pub fn page_css(r: &CheckResult) -> String {
    let top = css_string(&format!("slidecheck acceptance check: {}", r.design.name));
    let date = css_string(&format!("checked {}", r.checked_at));
    let verdict = css_string(match r.verdict.outcome {
        "pass" => "PASS",
        "fail" => "FAIL",
        _ => "INFORMATIVE",
    });
    format!(
        "@page{{margin:18mm 14mm 18mm 14mm;\
@top-left{{content:{top};font:9px system-ui,sans-serif;color:#555}}\
@top-right{{content:{date};font:9px system-ui,sans-serif;color:#555}}\
@bottom-left{{content:{verdict};font:9px system-ui,sans-serif;color:#555}}\
@bottom-center{{content:\"page \" counter(page) \" of \" counter(pages);font:9px system-ui,sans-serif;color:#555}}}}"
    )
}

/// The rule set named as what it is: slidecheck's rule file (its revision)
/// applying an edition of a standard.
pub fn rule_set_line(r: &CheckResult) -> String {
    let rs = &r.rule_set;
    let applies = rs.edition.as_deref().unwrap_or(&rs.standard);
    format!(
        "{} {}, revision {}, after {}",
        if rs.built_in {
            "slidecheck's rule set"
        } else {
            "the rule file"
        },
        esc(&rs.id),
        esc(&rs.version),
        esc(applies)
    )
}

fn row(h: &mut String, k: &str, v: &str) {
    let _ = write!(h, "<tr><th>{k}</th><td>{v}</td></tr>");
}

fn mono(s: &str) -> String {
    format!("<span class=\"mono\">{}</span>", esc(s))
}

/// A metadata value as text: strings as they are, anything else as compact
/// JSON, cut at 300 characters (the design file holds the rest).
fn meta_value(v: &serde_json::Value) -> String {
    let text = match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    if text.chars().count() > 300 {
        let cut: String = text.chars().take(300).collect();
        format!("{cut}… (cut here; see the design file)")
    } else {
        text
    }
}

/// "What was checked": the identification an inspector files.
pub fn identification(h: &mut String, r: &CheckResult) {
    let s = &r.settings;
    h.push_str("<h2>What was checked</h2><table class=\"ident\">");
    row(h, "Design", &esc(&r.design.name));
    if let Some(d) = &r.design.description {
        row(h, "Description", &esc(d));
    }
    if let Some(m) = &r.design.metadata {
        row(h, "Metadata", &metadata_text(m));
    }
    row(h, "Checked at (UTC)", &esc(&r.checked_at));
    row(
        h,
        "Software",
        &format!(
            "{} version {}",
            esc(r.software.name),
            esc(r.software.version)
        ),
    );
    hash_rows(h, r);
    row(
        h,
        "Length, drop",
        &format!(
            "{:.2} m along the axis, {:.2} m drop",
            r.design.slide_length_m, r.design.drop_m
        ),
    );
    row(h, "Rule set", &rule_set_text(r));
    row(h, "Population", &population_text(r));
    row(h, "Friction", &friction_text(r));
    if s.model == "full" {
        row(
            h,
            "Model accuracy",
            &esc(&crate::validation::ACCURACY.text()),
        );
    }
    row(
        h,
        "Ride settings",
        &format!(
            "{} model, step {} s, G low-pass {} Hz, time cap {} s, start at {} m, samples every {} s; envelope bins {} m",
            s.model, s.dt_s, s.g_filter_hz, s.max_time_s, s.start_s_m, s.sample_interval_s, s.bin_m
        ),
    );
    h.push_str("</table>");
}

/// The design's metadata as HTML: an object's fields one a line, anything
/// else as one value.
fn metadata_text(m: &serde_json::Value) -> String {
    match m.as_object() {
        Some(obj) if obj.is_empty() => "(empty)".to_string(),
        Some(obj) => obj
            .iter()
            .map(|(k, v)| format!("<b>{}</b>: {}", esc(k), esc(&meta_value(v))))
            .collect::<Vec<_>>()
            .join("<br>"),
        None => esc(&meta_value(m)),
    }
}

/// The rows of the design's three hashes: as submitted, as resolved and of
/// its canonical JSON.
/// The one hash a filed report cites: the design as submitted.
fn hash_rows(h: &mut String, r: &CheckResult) {
    row(
        h,
        "SHA-256 to cite (the design as submitted; the other identifiers are in the appendix)",
        &mono(&r.design_sha256.submitted),
    );
}

/// The appendix of identifiers: every hash the result carries and what each
/// covers.
pub fn identifiers(h: &mut String, r: &CheckResult) {
    h.push_str(
        "<section class=\"identifiers\"><h2>Appendix: Identifiers</h2><table class=\"ident\">",
    );
    row(
        h,
        "SHA-256 of the design as submitted (cited on page 1)",
        &format!(
            "{}<br><span class=\"note\">the file's bytes as given to the command line (<code>sha256sum FILE</code> gives it), or the canonical JSON of the request's <code>design</code> over HTTP</span>",
            mono(&r.design_sha256.submitted)
        ),
    );
    row(
        h,
        "SHA-256 of the resolved design",
        &format!(
            "{}<br><span class=\"note\">the axis and cross-sections ridden, after CSV reading and defaults: the same for the same geometry posted as CSV or JSON</span>",
            mono(&r.design_sha256.resolved)
        ),
    );
    row(
        h,
        "SHA-256 of the design's canonical JSON",
        &format!(
            "{}<br><span class=\"note\">the design as slidecheck reads it, keys sorted: name, description and metadata included</span>",
            mono(&r.design.sha256)
        ),
    );
    h.push_str("</table>");
    let _ = write!(
        h,
        "<p class=\"note\">Made by {} {} on {} from the design with SHA-256 {} (as submitted). The same result as JSON: <code>slidecheck check DESIGN --json</code>.</p></section>",
        r.software.name,
        r.software.version,
        esc(&r.checked_at),
        r.design_sha256.submitted
    );
}

/// The rule set as HTML: what it applies and its title, whether it is
/// informative only, and each limit overridden.
fn rule_set_text(r: &CheckResult) -> String {
    let rs = &r.rule_set;
    let mut rules = format!("{}: {}", rule_set_line(r), esc(&rs.title));
    rules.push_str(" <span class=\"note\">(the revision is the rule file's own, not an edition of the standard)</span>");
    if rs.informative {
        rules.push_str(
            " <strong>Informative only</strong>: the standard's scope excludes water slides.",
        );
    }
    for o in &rs.overrides {
        let _ = write!(
            rules,
            "<br>override: {} = {} (was {})",
            esc(&o.path),
            o.value,
            o.was
        );
    }
    rules
}

/// The population ridden: the seeded sample, or the grid of cases.
fn population_text(r: &CheckResult) -> String {
    let s = &r.settings;
    match (s.sample_count, s.sample_seed) {
        (Some(n), Some(seed)) => format!("random sample of {n} riders (seed {seed})"),
        _ => format!(
            "grid of {} cases (numbered from 1): every rider at every friction and push-off speed",
            r.cases.len()
        ),
    }
}

/// The population's friction as HTML: [`population_friction`], and the
/// note of a calibration not read.
fn friction_text(r: &CheckResult) -> String {
    let mut text = esc(&population_friction(r));
    if let Some(n) = &r.population_friction.note {
        let _ = write!(text, "<br><span class=\"note\">{}</span>", esc(n));
    }
    text
}

/// The population's friction in words: where it comes from and its values,
/// with the measured friction's sigma, date and recordings where the
/// default is spread about one.
pub fn population_friction(r: &CheckResult) -> String {
    let pf = &r.population_friction;
    let spread = if pf.values.is_some() {
        "grid"
    } else {
        "sample range"
    };
    let values = match (&pf.values, &pf.range) {
        (Some(v), _) => v
            .iter()
            .map(|f| format!("{f:.4}"))
            .collect::<Vec<_>>()
            .join(", "),
        (None, Some(rg)) => format!("{:.4}-{:.4}", rg.from, rg.to),
        (None, None) => String::new(),
    };
    let measured = |m: &MeasuredFriction, whence: &str| {
        let sigma = m.sigma.map_or(String::new(), |s| format!(" ± {s:.4}"));
        let date = m
            .date
            .as_deref()
            .map_or(String::new(), |d| format!(", {}", d.get(..10).unwrap_or(d)));
        let n = m.recordings;
        format!(
            "{:.4}{sigma} ({whence}{date}, {n} recording{})",
            m.value,
            if n == 1 { "" } else { "s" }
        )
    };
    match (pf.from, pf.measured.as_ref()) {
        ("design.metadata.calibration", Some(m)) => format!(
            "the design's measured {} spread as the model's {spread}: {values}",
            measured(m, "metadata.calibration")
        ),
        ("calibration", Some(m)) => format!(
            "the fitted {} spread as the model's {spread}: {values}",
            measured(m, "this calibration")
        ),
        ("options", _) => format!(
            "the options' own {spread} (nominal {:.4}): {values}",
            pf.nominal
        ),
        _ => format!(
            "the {} model's default {spread} about its {:.4}: {values}",
            r.settings.model, pf.nominal
        ),
    }
}

/// A number of the table in its unit, with its sign when asked.
fn value(v: Option<f64>, unit: &str, signed: bool) -> String {
    match v {
        None => "-".into(),
        Some(v) => {
            let digits = if unit == "rides" { 0 } else { 3 };
            let sep = if unit == "°" { "" } else { " " };
            if signed {
                format!("{v:+.digits$}{sep}{unit}")
            } else {
                format!("{v:.digits$}{sep}{unit}")
            }
        }
    }
}

/// The citation of a rule: source, the standard's clause (or that none was
/// verified), the confidence the rule file records.
fn citation(r: &CheckResult, row: &RuleRow) -> String {
    format!(
        "Kind: {}. Source: {}. Confidence: {}.",
        esc(&crate::check::basis_text(&r.rule_set, row)),
        esc(&row.source),
        esc(&row.confidence)
    )
}

/// "Rules applied": one row per rule of the set, passed ones too.
pub fn rule_table(h: &mut String, r: &CheckResult) {
    h.push_str("<h2>Rules applied</h2><p class=\"note\">Every rule of the set, with the worst value over all cases, where along the chute and in which case, and the margin left (limit minus worst; negative where broken).</p>");
    h.push_str("<table class=\"rules\"><tr><th>rule</th><th>requirement</th><th>limit</th><th>worst</th><th>where (m)</th><th>case</th><th>margin</th><th>result</th></tr>");
    for row in &r.rule_table {
        let result = match row.status {
            "fail" => "<span class=\"fail\">fail</span>".to_string(),
            "pass" => "<span class=\"pass\">pass</span>".to_string(),
            "exceeded" => "exceeded (judged by g_brief)".to_string(),
            other => other.to_string(),
        };
        let _ = write!(
            h,
            "<tbody class=\"rule\"><tr data-rule=\"{}\"><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{result}</td></tr><tr class=\"cite\"><td colspan=\"8\">{}</td></tr></tbody>",
            esc(&row.rule),
            esc(&row.rule),
            esc(&row.requirement),
            value(row.limit, row.unit, false),
            value(row.worst, row.unit, false),
            row.worst_at_m.map_or("-".into(), |m| format!("{m:.1}")),
            row.case.map_or("-".into(), |c| case_number(c).to_string()),
            value(row.margin, row.unit, true),
            citation(r, row)
        );
    }
    h.push_str("</table>");
}

/// The approval block: lines for the inspector to fill in by hand.
pub fn approval(h: &mut String) {
    h.push_str("<section class=\"approval\"><h2>Approval</h2><table><tr><th>Decision</th><td>&#9744; accepted &nbsp; &#9744; rejected &nbsp; &#9744; accepted with conditions</td></tr><tr><th>Conditions</th><td class=\"tall\"></td></tr><tr><th>Checked by (name)</th><td></td></tr><tr><th>Role</th><td></td></tr><tr><th>Date</th><td></td></tr><tr><th>Signature</th><td></td></tr><tr><th>Remarks</th><td class=\"tall\"></td></tr></table></section>");
}
