//! The printable report of a diff: one self-contained HTML page (inline CSS
//! and SVG, no scripts) with the stretches that changed, and, where both
//! designs were checked, the verdicts, every rule's worst value and margin
//! in both, the zones that appeared, disappeared or moved, and both G
//! envelopes on one chart.

use super::check::{STYLE, esc, number_sections};
use crate::diff::{DiffResult, Envelopes};
use std::fmt::Write;

fn num(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".into(), |v| format!("{v:.digits$}"))
}

/// The report for `r`.
pub fn report(r: &DiffResult) -> String {
    let mut h = String::new();
    let (old, new) = (esc(&r.old.name), esc(&r.new.name));
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>slidecheck: {old} against {new}</title><style>{STYLE}@page{{margin:18mm 14mm}}</style></head><body><h1>What changed: {old} to {new}</h1>"
    );
    let contents_at = h.len();
    section(&mut h, r);
    let (body, contents) = number_sections(&h[contents_at..]);
    h.truncate(contents_at);
    h.push_str(&contents);
    h.push_str(&body);
    let _ = writeln!(
        h,
        "<p class=\"note\">Made by slidecheck (model revision {}). The same result as JSON: <code>slidecheck diff OLD NEW --json</code>.</p></body></html>",
        r.model_revision
    );
    h
}

/// The comparison's sections (HTML), as the report and the page show them.
pub fn section(h: &mut String, r: &DiffResult) {
    let g = &r.geometry;
    h.push_str("<h2>The two designs</h2><table class=\"ident\">");
    let _ = write!(
        h,
        "<tr><th></th><th>old</th><th>new</th></tr><tr><th>Design</th><td>{}</td><td>{}</td></tr><tr><th>SHA-256 (as submitted)</th><td class=\"mono\">{}</td><td class=\"mono\">{}</td></tr><tr><th>Length along the axis</th><td>{:.2} m</td><td>{:.2} m</td></tr></table>",
        esc(&r.old.name),
        esc(&r.new.name),
        r.old.sha256,
        r.new.sha256,
        g.old_length_m,
        g.new_length_m
    );
    h.push_str("<h2>Where the chute changed</h2>");
    let _ = write!(
        h,
        "<p class=\"note\">The two axes compared every {:.2} m by their shape there (slope, curvature, bank, tube radius and opening), aligned so that a stretch moved along the chute is matched where it now is. {:.1} m of the new chute has the old one's shape.</p>",
        g.sample_m, g.unchanged_m
    );
    if g.same_shape {
        h.push_str("<p class=\"pass\">The same axis and cross-sections.</p>");
    } else if g.changed.is_empty() {
        h.push_str("<p>No stretch changed shape.</p>");
    } else {
        h.push_str("<table class=\"diff\"><tr><th>old (m)</th><th>new (m)</th><th>what</th><th>largest displacement</th></tr>");
        for c in &g.changed {
            let _ = write!(
                h,
                "<tr><td>{:.1}-{:.1}</td><td>{:.1}-{:.1}</td><td>{}</td><td>{:.2} m</td></tr>",
                c.old_from_m,
                c.old_to_m,
                c.new_from_m,
                c.new_to_m,
                c.what.join(", ").replace('_', " "),
                c.max_displacement_m
            );
        }
        h.push_str("</table>");
    }
    if !g.moved.is_empty() {
        h.push_str("<p>Stretches of the same shape that now lie elsewhere:</p><table class=\"diff\"><tr><th>old (m)</th><th>new (m)</th><th>along the chute</th><th>in space, up to</th></tr>");
        for m in &g.moved {
            let _ = write!(
                h,
                "<tr><td>{:.1}-{:.1}</td><td>{:.1}-{:.1}</td><td>{:+.2} m</td><td>{:.2} m</td></tr>",
                m.old_from_m, m.old_to_m, m.new_from_m, m.new_to_m, m.shift_m, m.max_offset_m
            );
        }
        h.push_str("</table>");
    }
    let Some(c) = &r.check else {
        h.push_str("<p class=\"note\">The designs were not checked (<code>--check</code> or <code>\"check\": true</code> checks both and compares them rule by rule).</p>");
        return;
    };
    h.push_str("<h2>Verdicts</h2><table class=\"ident\">");
    for (label, v) in [("old", &c.old_verdict), ("new", &c.new_verdict)] {
        let _ = write!(
            h,
            "<tr><th>{label}</th><td class=\"{}\">{} ({} of {} cases fail)</td></tr>",
            if v.outcome == "fail" || v.outcome == "outside" {
                "fail"
            } else {
                "pass"
            },
            esc(&v.headline),
            v.cases_failed,
            v.cases_run
        );
    }
    h.push_str("</table><h2>Rule by rule</h2><table class=\"rules\"><tr><th>rule</th><th>limit</th><th>worst, old</th><th>worst, new</th><th>margin, old</th><th>margin, new</th><th>change</th><th>result</th></tr>");
    for x in &c.rules {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{} {}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{} &rarr; {}</td></tr>",
            esc(&x.rule),
            num(x.limit, 3),
            x.unit,
            num(x.old.worst, 3),
            num(x.new.worst, 3),
            num(x.old.margin, 3),
            num(x.new.margin, 3),
            x.margin_change.map_or("-".into(), |v| if v.abs() < 5e-4 {
                "0.000".into()
            } else {
                format!("{v:+.3}")
            }),
            x.old.status,
            x.new.status
        );
    }
    h.push_str("</table><h2>Danger zones</h2>");
    if c.zones.is_empty() {
        h.push_str("<p class=\"pass\">Neither design has a danger zone.</p>");
    } else {
        h.push_str("<table class=\"diff\"><tr><th>zone</th><th>change</th><th>old (m)</th><th>old, on the new chute (m)</th><th>new (m)</th></tr>");
        let at = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => format!("{a:.1}-{b:.1}"),
            _ => "-".into(),
        };
        for z in &c.zones {
            let _ = write!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                z.kind,
                z.change,
                at(z.old_from_m, z.old_to_m),
                at(z.old_on_new_from_m, z.old_on_new_to_m),
                at(z.new_from_m, z.new_to_m)
            );
        }
        h.push_str("</table>");
    }
    if let Some(e) = &r.g_envelope {
        h.push_str("<h2>G along the chute, both designs</h2>");
        h.push_str(&g_chart(e));
    }
}

/// Both designs' worst filtered G per bin, each against its own chute
/// length, on one chart (old dashed grey, new solid).
fn g_chart(e: &Envelopes) -> String {
    let (w, hgt) = (640.0, 220.0);
    let (l, r, t, b) = (50.0, 15.0, 28.0, 30.0);
    let x_max = e
        .old_from_m
        .last()
        .copied()
        .unwrap_or(0.0)
        .max(e.new_from_m.last().copied().unwrap_or(0.0))
        .max(1.0);
    let y_max = e
        .old_g_filtered
        .iter()
        .chain(&e.new_g_filtered)
        .flatten()
        .copied()
        .fold(4.0f64, f64::max)
        * 1.1;
    let px = |x: f64| l + (w - l - r) * x / x_max;
    let py = |y: f64| hgt - b - (hgt - t - b) * y / y_max;
    let mut s = format!(
        "<svg viewBox=\"0 0 {w} {hgt}\" role=\"img\" aria-label=\"Filtered G along the chute, old and new\" data-chart=\"diff-g\"><text x=\"{l}\" y=\"16\" font-size=\"12\">Worst filtered G per 0.5 m (g): old dashed, new solid</text><rect x=\"{l}\" y=\"{t}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#999\"/>",
        w - l - r,
        hgt - t - b
    );
    let mut g = 0.0;
    while g <= y_max {
        let _ = write!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"end\">{g:.0}</text>",
            l - 4.0,
            py(g) + 3.0
        );
        g += 2.0;
    }
    for (g, label) in [(2.6, "2.6 g"), (4.0, "4 g")] {
        let _ = write!(
            s,
            "<line x1=\"{l}\" x2=\"{:.1}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#c62828\" stroke-dasharray=\"2 3\"/><text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"end\">{label}</text>",
            w - r,
            w - r - 2.0,
            py(g) - 2.0,
            y = py(g)
        );
    }
    let mut x = 0.0;
    let step = if x_max > 500.0 {
        100.0
    } else if x_max > 100.0 {
        50.0
    } else {
        20.0
    };
    while x <= x_max + 1e-9 {
        let _ = write!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"middle\">{x:.0}</text>",
            px(x),
            hgt - b + 13.0
        );
        x += step;
    }
    let _ = write!(
        s,
        "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"middle\">chute length (m)</text>",
        l + (w - l - r) / 2.0,
        hgt - 3.0
    );
    for (xs, ys, style) in [
        (
            &e.old_from_m,
            &e.old_g_filtered,
            "stroke=\"#777\" stroke-dasharray=\"5 3\"",
        ),
        (&e.new_from_m, &e.new_g_filtered, "stroke=\"#1565c0\""),
    ] {
        let pts: Vec<String> = xs
            .iter()
            .zip(ys.iter())
            .filter_map(|(x, y)| y.map(|y| format!("{:.1},{:.1}", px(*x), py(y))))
            .collect();
        let _ = write!(
            s,
            "<polyline fill=\"none\" stroke-width=\"1.5\" {style} points=\"{}\"/>",
            pts.join(" ")
        );
    }
    s.push_str("</svg>");
    s
}
