//! Inline SVG pictures for the report: the axis seen from above coloured by the
//! worst-case G, and line charts of the envelope against chute length. Plain
//! strings, no scripts, so the report prints and archives as it is.

use super::check::esc;
use super::colour::{self, AIRBORNE, g_colour};
use crate::check::envelope::EnvelopeOut;
use std::fmt::Write;

/// A marked stretch of the chute (a failing zone), for the top view.
pub struct Mark {
    pub from_m: f64,
    pub to_m: f64,
    /// Shown on hover; already HTML-escaped.
    pub label: String,
}

/// The axis from above (north up), each bin coloured by its worst G (on the
/// page's scale, [`colour`]), the stretches flown without contact (`air`,
/// from-to in m) in the airborne colour, failing stretches ringed, and a
/// legend marking the safe and never-exceed limits.
pub fn top_view(
    env: &EnvelopeOut,
    marks: &[Mark],
    air: &[(f64, f64)],
    safe: f64,
    never: f64,
) -> String {
    let (w, h_max, pad) = (640.0, 420.0, 20.0);
    let f = Frame::fit(env, w, h_max, pad);
    let h = f.h;
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {h}" width="{w}" height="{h}" role="img" aria-label="top view of the axis coloured by worst-case G">"#
    );
    axis_lines(&mut s, env, &f, air, safe, never);
    mark_rings(&mut s, env, &f, marks, w);
    start_and_end(&mut s, env, &f, w);
    legend(&mut s, h - 45.0, w, safe, never);
    let _ = write!(
        s,
        r#"<text x="{:.0}" y="{:.0}" font-size="11" text-anchor="end">north up; {:.0} m across</text>"#,
        w - pad,
        h - 52.0,
        (w - 2.0 * pad) / f.scale
    );
    s.push_str("</svg>");
    s
}

/// Where the top view draws the plan: one scale for x and y, north up.
struct Frame {
    pad: f64,
    x0: f64,
    y1: f64,
    scale: f64,
    /// The picture's height.
    h: f64,
}

impl Frame {
    /// The largest scale that fits the axis's plan into `w` across and
    /// `h_max` high less the legend's room, and the height it then needs.
    fn fit(env: &EnvelopeOut, w: f64, h_max: f64, pad: f64) -> Frame {
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for k in 0..env.x_m.len() {
            x0 = x0.min(env.x_m[k]);
            x1 = x1.max(env.x_m[k]);
            y0 = y0.min(env.y_m[k]);
            y1 = y1.max(env.y_m[k]);
        }
        let sx = (w - 2.0 * pad) / (x1 - x0).max(1.0);
        let sy = (h_max - 60.0 - 2.0 * pad) / (y1 - y0).max(1.0);
        let scale = sx.min(sy);
        // As tall as the axis needs (a slide straight in plan is a line), with
        // room for the legend.
        let h = ((y1 - y0).max(0.0) * scale + 2.0 * pad + 90.0).clamp(150.0, h_max);
        Frame {
            pad,
            x0,
            y1,
            scale,
            h,
        }
    }

    /// The picture's x of plan x (m).
    fn px(&self, x: f64) -> f64 {
        self.pad + (x - self.x0) * self.scale
    }

    /// The picture's y of plan y (m), y growing downwards.
    fn py(&self, y: f64) -> f64 {
        self.pad + (self.y1 - y) * self.scale
    }
}

/// The axis bin by bin, each line coloured by its worst G, or in the
/// airborne colour where the rider flew.
fn axis_lines(
    s: &mut String,
    env: &EnvelopeOut,
    f: &Frame,
    air: &[(f64, f64)],
    safe: f64,
    never: f64,
) {
    for k in 1..env.x_m.len() {
        let g = env.g_filtered.value[k].or(env.g_filtered.value[k - 1]);
        let mid = (env.from_m[k] + env.to_m[k]) / 2.0;
        let flown = air.iter().any(|&(a, b)| mid >= a && mid <= b);
        let colour = match g {
            _ if flown => AIRBORNE.to_string(),
            Some(g) => g_colour(g, safe, never),
            None => colour::NO_DATA.to_string(),
        };
        let class = if flown { r#" class="airborne""# } else { "" };
        let _ = write!(
            s,
            r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{colour}" stroke-width="5" stroke-linecap="round"{class}/>"#,
            f.px(env.x_m[k - 1]),
            f.py(env.y_m[k - 1]),
            f.px(env.x_m[k]),
            f.py(env.y_m[k]),
        );
    }
}

/// A dashed ring round each marked stretch, its label on hover, and the
/// rings' numbers placed apart ([`ring_labels`]).
fn mark_rings(s: &mut String, env: &EnvelopeOut, f: &Frame, marks: &[Mark], w: f64) {
    let n = env.x_m.len();
    let at = |m: f64| {
        let k = env
            .from_m
            .partition_point(|&f| f <= m)
            .saturating_sub(1)
            .min(n - 1);
        (f.px(env.x_m[k]), f.py(env.y_m[k]))
    };
    let rings: Vec<(f64, f64, f64)> = marks
        .iter()
        .map(|m| {
            let (a, b) = (at(m.from_m), at(m.to_m));
            let r = 8.0 + ((a.0 - b.0).hypot(a.1 - b.1) / 2.0);
            ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0, r)
        })
        .collect();
    for ((cx, cy, r), m) in rings.iter().zip(marks) {
        let _ = write!(
            s,
            r##"<circle cx="{cx:.1}" cy="{cy:.1}" r="{r:.1}" fill="none" stroke="#6e001e" stroke-width="1.5" stroke-dasharray="3 2"><title>{}</title></circle>"##,
            m.label
        );
    }
    for (x, y, text) in ring_labels(&rings, w) {
        let _ = write!(
            s,
            r##"<text x="{x:.1}" y="{y:.1}" font-size="11" fill="#6e001e" class="ring-label">{text}</text>"##
        );
    }
}

/// The start (a dot) and the end (a square, its word inside the picture's
/// right edge).
fn start_and_end(s: &mut String, env: &EnvelopeOut, f: &Frame, w: f64) {
    let n = env.x_m.len();
    if n > 0 {
        let (sx, sy) = (f.px(env.x_m[0]), f.py(env.y_m[0]));
        let _ = write!(
            s,
            r#"<circle cx="{sx:.1}" cy="{sy:.1}" r="5" fill="black"/><text x="{:.1}" y="{:.1}" font-size="11">start</text>"#,
            sx + 7.0,
            sy + 4.0
        );
    }
    if n > 1 {
        let (ex, ey) = (f.px(env.x_m[n - 1]), f.py(env.y_m[n - 1]));
        let _ = write!(
            s,
            r#"<rect x="{:.1}" y="{:.1}" width="8" height="8" fill="black"/><text x="{:.1}" y="{:.1}" font-size="11"{}>end</text>"#,
            ex - 4.0,
            ey - 4.0,
            if ex + 30.0 > w { ex - 7.0 } else { ex + 7.0 },
            ey + 16.0,
            if ex + 30.0 > w {
                r#" text-anchor="end""#
            } else {
                ""
            }
        );
    }
}

/// Labels for the rings (centre x, y, radius; numbered from 1) that do not
/// overlap: rings of nearly one place share a label (`1, 2`), and a label
/// that would overlap one placed before moves down until it does not.
pub fn ring_labels(rings: &[(f64, f64, f64)], width: f64) -> Vec<(f64, f64, String)> {
    // Groups of rings whose centres lie within half the smaller radius.
    let mut groups: Vec<(usize, Vec<usize>)> = Vec::new();
    for (i, &(x, y, r)) in rings.iter().enumerate() {
        let near = groups.iter_mut().find(|(k, _)| {
            let (gx, gy, gr) = rings[*k];
            (x - gx).hypot(y - gy) <= 0.5 * r.min(gr)
        });
        match near {
            Some((_, members)) => members.push(i),
            None => groups.push((i, vec![i])),
        }
    }
    let (line_h, char_w) = (12.0, 6.5);
    let mut placed: Vec<(f64, f64, f64)> = Vec::new(); // x, baseline y, width
    let mut out = Vec::new();
    for (k, members) in groups {
        let r = members.iter().map(|&i| rings[i].2).fold(0.0, f64::max);
        let (cx, cy, _) = rings[k];
        let text = members
            .iter()
            .map(|i| (i + 1).to_string())
            .collect::<Vec<_>>()
            .join(", ");
        let tw = char_w * text.len() as f64;
        let x = (cx + r + 2.0).min(width - tw - 2.0);
        let mut y = (cy - r).max(line_h);
        while placed
            .iter()
            .any(|&(px, py, pw)| x < px + pw && px < x + tw && (y - py).abs() < line_h)
        {
            y += line_h;
        }
        placed.push((x, y, tw));
        out.push((x, y, text));
    }
    out
}

/// The scale as on the page: its gradient with 0 g, the safe and
/// never-exceed limits and the top of the scale marked, and the airborne colour.
fn legend(s: &mut String, top: f64, w: f64, safe: f64, never: f64) {
    let (x0, width, gmax) = (40.0, w - 80.0, colour::scale_max(never));
    let _ = write!(s, r#"<defs><linearGradient id="gscale">"#);
    for (g, c) in colour::stops(safe, never) {
        let _ = write!(
            s,
            r#"<stop offset="{:.2}%" stop-color="{}"/>"#,
            g / gmax * 100.0,
            colour::css_of(c)
        );
    }
    let _ = write!(
        s,
        r#"</linearGradient></defs><rect x="{x0:.1}" y="{top:.1}" width="{width:.1}" height="10" fill="url(#gscale)"/>"#
    );
    let fmt = |g: f64| format!("{}", (g * 100.0).round() / 100.0);
    for (g, label, anchor) in [
        (0.0, "0 g".to_string(), "start"),
        (safe, format!("{} g safe", fmt(safe)), "middle"),
        (never, format!("{} g never", fmt(never)), "middle"),
        (gmax, format!("≥ {} g", fmt(gmax)), "end"),
    ] {
        let x = x0 + width * g / gmax;
        let _ = write!(
            s,
            r#"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="black"/><text x="{x:.1}" y="{:.1}" font-size="11" text-anchor="{anchor}">{label}</text>"#,
            top - 3.0,
            top + 13.0,
            top + 26.0
        );
    }
    let _ = write!(
        s,
        r#"<rect x="{:.1}" y="{:.1}" width="16" height="8" fill="{AIRBORNE}"/><text x="{:.1}" y="{:.1}" font-size="11">airborne: no contact</text>"#,
        x0,
        top - 16.0,
        x0 + 20.0,
        top - 8.5
    );
}

/// An axis' span from 0, padded to 1 where the data give none (a constant
/// series, all zeros, one point): a zero range would put every tick on
/// one spot.
fn padded(span: f64) -> f64 {
    if span.is_finite() && span > 1e-6 {
        span
    } else {
        1.0
    }
}

/// A tick step of 1, 2 or 5 times a power of ten giving about five ticks.
fn tick_step(span: f64) -> f64 {
    let raw = (span / 5.0).max(1e-9);
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&v| v >= raw)
        .unwrap_or(10.0 * p)
}

/// A line chart of `ys` (null where no ride was) against `xs` (m), with
/// horizontal reference lines.
pub fn chart(
    title: &str,
    unit: &str,
    xs: &[f64],
    ys: &[Option<f64>],
    refs: &[(f64, &str)],
) -> String {
    let (w, h) = (640.0, 210.0);
    let (l, r, t, b) = (50.0, 15.0, 24.0, 30.0);
    let x_max = padded(xs.last().copied().unwrap_or(0.0));
    let y_max = padded(
        ys.iter()
            .flatten()
            .copied()
            .chain(refs.iter().map(|r| r.0))
            .fold(0.0f64, f64::max)
            * 1.08,
    );
    let px = |x: f64| l + (w - l - r) * x / x_max;
    let py = |y: f64| h - b - (h - t - b) * y / y_max;
    let mut s = chart_frame(title, unit, (w, h), (l, r, t, b));
    let xs_step = tick_step(x_max);
    let mut x = 0.0;
    while x <= x_max + 1e-9 {
        let _ = write!(
            s,
            r##"<line x1="{0:.1}" y1="{1:.1}" x2="{0:.1}" y2="{2:.1}" stroke="#ddd"/><text x="{0:.1}" y="{3:.1}" font-size="10" text-anchor="middle">{4}</text>"##,
            px(x),
            t,
            h - b,
            h - b + 12.0,
            (x * 1e6).round() / 1e6
        );
        x += xs_step;
    }
    x_label(&mut s, w - r, h - 4.0);
    let ys_step = tick_step(y_max);
    let mut y = 0.0;
    while y <= y_max + 1e-9 {
        y_grid(&mut s, (l, w - r), py(y), (y * 1e6).round() / 1e6);
        y += ys_step;
    }
    for (v, label) in refs {
        let _ = write!(
            s,
            r##"<line x1="{l}" y1="{0:.1}" x2="{1:.1}" y2="{0:.1}" stroke="#c62828" stroke-dasharray="5 3"/><text x="{1:.1}" y="{2:.1}" font-size="10" text-anchor="end" fill="#c62828">{label}</text>"##,
            py(*v),
            w - r - 2.0,
            py(*v) - 3.0
        );
    }
    // One polyline per stretch the population reached.
    let mut run: Vec<String> = Vec::new();
    let flush = |run: &mut Vec<String>, s: &mut String| {
        if run.len() > 1 {
            let _ = write!(
                s,
                r##"<polyline fill="none" stroke="#1565c0" stroke-width="1.6" points="{}"/>"##,
                run.join(" ")
            );
        }
        run.clear();
    };
    for (x, y) in xs.iter().zip(ys) {
        match y {
            Some(y) => run.push(format!("{:.1},{:.1}", px(*x), py(*y))),
            None => flush(&mut run, &mut s),
        }
    }
    flush(&mut run, &mut s);
    s.push_str("</svg>");
    s
}

/// A horizontal grid line across the plot (`x0` to `x1`) at height `py`,
/// labelled `value` at its left.
fn y_grid(s: &mut String, (x0, x1): (f64, f64), py: f64, value: f64) {
    let _ = write!(
        s,
        r##"<line x1="{x0}" y1="{py:.1}" x2="{x1:.1}" y2="{py:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" font-size="10" text-anchor="end">{value}</text>"##,
        x0 - 4.0,
        py + 3.0
    );
}

/// The x axis's name, ending at (`x`, `y`).
fn x_label(s: &mut String, x: f64, y: f64) {
    let _ = write!(
        s,
        r#"<text x="{x:.1}" y="{y:.1}" font-size="10" text-anchor="end">chute length (m)</text>"#
    );
}

/// A chart's opening: the SVG element of `size`, its title and the plot
/// area's frame inside the margins (left, right, top, bottom).
fn chart_frame(
    title: &str,
    unit: &str,
    (w, h): (f64, f64),
    (l, r, t, b): (f64, f64, f64, f64),
) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {h}" width="{w}" height="{h}" role="img" aria-label="{title}"><text x="{l}" y="15" font-size="13" font-weight="bold">{title} ({unit})</text><rect x="{l}" y="{t}" width="{:.1}" height="{:.1}" fill="none" stroke="#999"/>"##,
        w - l - r,
        h - t - b
    );
    s
}

/// A chart of several lines against chute length, with a legend; the y axis
/// spans the lines' range and 0 (values may be negative).
pub fn lines_chart(title: &str, unit: &str, xs: &[f64], lines: &[(&str, &str, &[f64])]) -> String {
    let (w, h) = (640.0, 230.0);
    let (l, r, t, b) = (56.0, 15.0, 40.0, 30.0);
    let x_max = padded(xs.last().copied().unwrap_or(0.0));
    let all = lines.iter().flat_map(|(_, _, v)| v.iter().copied());
    let (lo, hi) = all.fold((0.0f64, 0.0f64), |(a, b), y| (a.min(y), b.max(y)));
    let lo = lo * 1.08;
    let hi = lo + padded(hi * 1.08 - lo);
    let px = |x: f64| l + (w - l - r) * x / x_max;
    let py = |y: f64| h - b - (h - t - b) * (y - lo) / (hi - lo);
    let mut s = chart_frame(title, unit, (w, h), (l, r, t, b));
    let step = tick_step(x_max);
    let mut x = 0.0;
    while x <= x_max + 1e-9 {
        let _ = write!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="10" text-anchor="middle">{}</text>"##,
            px(x),
            h - b + 12.0,
            (x * 1e6).round() / 1e6
        );
        x += step;
    }
    x_label(&mut s, w - r, h - 4.0);
    let ys = tick_step(hi - lo);
    let mut y = (lo / ys).ceil() * ys;
    while y <= hi + 1e-9 {
        y_grid(&mut s, (l, w - r), py(y), (y * 1e6).round() / 1e6 + 0.0);
        y += ys;
    }
    let mut lx = l;
    for (name, colour, v) in lines {
        let pts: Vec<String> = xs
            .iter()
            .zip(v.iter())
            .map(|(x, y)| format!("{:.1},{:.1}", px(*x), py(*y)))
            .collect();
        let _ = write!(
            s,
            r##"<polyline fill="none" stroke="{colour}" stroke-width="1.6" points="{}"/><line x1="{lx:.1}" y1="30" x2="{:.1}" y2="30" stroke="{colour}" stroke-width="2"/><text x="{:.1}" y="33" font-size="10">{}</text>"##,
            pts.join(" "),
            lx + 14.0,
            lx + 18.0,
            esc(name)
        );
        lx += 30.0 + 5.5 * name.len() as f64;
    }
    s.push_str("</svg>");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_series_gets_a_padded_axis() {
        let xs = [0.0, 1.0, 2.0];
        let svg = chart("t", "s", &xs, &[Some(0.0); 3], &[]);
        // Ticks 0, 0.2, ..., 1 on the y axis, not a pile at 0.
        assert!(
            svg.contains(">0.2</text>") && svg.contains(">1</text>"),
            "{svg}"
        );
        let svg = lines_chart("t", "kJ", &xs, &[("a", "#000", &[0.0; 3])]);
        assert!(svg.contains(">0.2</text>"), "{svg}");
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
    }

    #[test]
    fn ring_labels_do_not_overlap() {
        // Two rings on one spot (a g_duration and its g_limit), and two
        // close ones whose labels would sit on each other.
        let rings = [
            (100.0, 100.0, 20.0),
            (101.0, 101.0, 15.0),
            (100.0, 110.0, 8.0),
            (100.0, 140.0, 8.0),
        ];
        let labels = ring_labels(&rings, 640.0);
        assert_eq!(labels[0].2, "1, 2");
        for (i, a) in labels.iter().enumerate() {
            for b in &labels[i + 1..] {
                let wa = 6.5 * a.2.len() as f64;
                let wb = 6.5 * b.2.len() as f64;
                let apart = a.0 + wa <= b.0 || b.0 + wb <= a.0 || (a.1 - b.1).abs() >= 12.0;
                assert!(apart, "{a:?} overlaps {b:?}");
            }
        }
    }

    #[test]
    fn ticks_are_round() {
        assert_eq!(tick_step(91.0), 20.0);
        assert_eq!(tick_step(4.2), 1.0);
        assert_eq!(tick_step(0.3), 0.1);
    }
}
