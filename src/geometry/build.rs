//! From a read design to its [`Axis`]: lays the elements end to end with the
//! contract's frame rules, or fits the spline through CAD points, then checks what
//! only the geometry can tell (bends wider than the tube, total length, sections
//! within the axis).

use super::axis::{Axis, Span};
use super::cad::{CadFrame, PointsFit, Units};
use super::design::{AxisSpec, Element, ElementKind, SectionSpan, Start, element_spans};
use super::limits::MAX_AXIS_LENGTH_M;
use super::segment::{Segment, Shape, VERTICAL_EPS, rotate};
use super::{Section, Vec3, smooth, spline};
use crate::input::{InputError, Reader, index, join};

/// Most curvature complaints listed for one CAD axis.
const MAX_CURVATURE_ERRORS: usize = 10;

/// The axis of `spec`, and for CAD points how it was fitted to them.
pub(crate) fn axis(
    spec: &AxisSpec,
    defaults: &Section,
) -> Result<(Axis, Option<PointsFit>), InputError> {
    match spec {
        AxisSpec::Elements { start, elements } => {
            from_elements(start, elements, defaults).map(|a| (a, None))
        }
        AxisSpec::Points {
            points,
            sections,
            frame,
        } => from_points(points, sections, frame, defaults).map(|(a, f)| (a, Some(f))),
    }
}

/// The first tangent and left vector of an element list.
pub(crate) fn start_frame(start: &Start) -> (Vec3, Vec3) {
    let (h, s) = (start.heading_deg.to_radians(), start.slope_deg.to_radians());
    let t = Vec3::new(s.cos() * h.cos(), s.cos() * h.sin(), s.sin());
    let l = Vec3::new(-h.sin(), h.cos(), 0.0);
    (t.normalize(), l)
}

/// The elements laid end to end from `start`, each with its section; errors
/// for a bend no wider than its tube and for an axis over the length limit.
fn from_elements(
    start: &Start,
    elements: &[Element],
    defaults: &Section,
) -> Result<Axis, InputError> {
    let mut r = Reader::new();
    let (t, carry) = start_frame(start);
    let mut at = Cursor {
        p: start.position_m,
        t,
        carry,
        s0: 0.0,
    };
    let mut segs = Vec::with_capacity(elements.len());
    let mut starts = Vec::with_capacity(elements.len());
    for (i, el) in elements.iter().enumerate() {
        let (l, u) = at.frame();
        let section = el.overrides.apply(defaults);
        starts.push(at.s0);
        match el.kind {
            ElementKind::Straight { length_m } => segs.push(at.straight(length_m, l)),
            ElementKind::Bend {
                bend_radius_m,
                angle_deg,
                turn_deg,
            } => {
                if bend_radius_m <= section.tube_radius_m {
                    r.error(
                        join(&index("elements", i), "bend_radius_m"),
                        format!(
                            "{bend_radius_m} must exceed the tube radius {}",
                            section.tube_radius_m
                        ),
                    );
                }
                segs.push(at.bend(l, u, bend_radius_m, angle_deg, turn_deg));
            }
        }
        if at.s0 > MAX_AXIS_LENGTH_M {
            r.error(
                "elements",
                format!(
                    "the axis is longer than the limit of {MAX_AXIS_LENGTH_M} m (reached at {})",
                    index("elements", i)
                ),
            );
            break;
        }
    }
    if r.has_errors() {
        return Err(r.into_error());
    }
    let spans = element_spans(elements, &starts, defaults);
    Ok(Axis::new(segs, spans))
}

/// Where the next element starts: its point, tangent, the left vector carried
/// through vertical stretches, and the chute length so far.
struct Cursor {
    p: Vec3,
    t: Vec3,
    carry: Vec3,
    s0: f64,
}

impl Cursor {
    /// The contract's frame at the cursor, left and up: l = normalize(z × t),
    /// carried where t is vertical, u = t × l.
    fn frame(&self) -> (Vec3, Vec3) {
        let t = self.t;
        let zx = Vec3::z().cross(&t);
        let l = if zx.norm() > VERTICAL_EPS {
            zx.normalize()
        } else {
            (self.carry - t * t.dot(&self.carry)).normalize()
        };
        let u = t.cross(&l);
        (l, u)
    }

    /// A straight of `length_m` along the tangent, the cursor moved to its end.
    fn straight(&mut self, length_m: f64, l: Vec3) -> Segment {
        let seg = Segment {
            s0: self.s0,
            len: length_m,
            shape: Shape::Line {
                p0: self.p,
                t: self.t,
            },
            left0: l,
        };
        self.p += self.t * length_m;
        self.carry = l;
        self.s0 += length_m;
        seg
    }

    /// A bend of `bend_radius_m` through `angle_deg`, bending towards
    /// cos(turn)·l + sin(turn)·u, the cursor moved to its end.
    fn bend(
        &mut self,
        l: Vec3,
        u: Vec3,
        bend_radius_m: f64,
        angle_deg: f64,
        turn_deg: f64,
    ) -> Segment {
        let (p, t) = (self.p, self.t);
        let turn = turn_deg.to_radians();
        let n = l * turn.cos() + u * turn.sin();
        let c = p + n * bend_radius_m;
        let b = t.cross(&n);
        let angle = angle_deg.to_radians();
        let len = bend_radius_m * angle;
        let seg = Segment {
            s0: self.s0,
            len,
            shape: Shape::Arc {
                c,
                r: bend_radius_m,
                n0: n,
                t0: t,
                b,
                angle,
                end_dir: (angle.cos(), angle.sin()),
            },
            left0: l,
        };
        self.p = c + (t * angle.sin() - n * angle.cos()) * bend_radius_m;
        self.t = (t * angle.cos() + n * angle.sin()).normalize();
        self.carry = rotate(&l, &b, angle);
        self.s0 += len;
        seg
    }
}

/// The spline through (`tol_m` = 0) or within `tol_m` of `points`: its
/// pieces, the largest deviation from a point and that point's index.
fn fit_points(points: &[Vec3], tol_m: f64) -> (Vec<Segment>, f64, usize) {
    let first_left = |p: &[Vec3]| {
        let t0 = (p[1] - p[0]).normalize();
        let zx = Vec3::z().cross(&t0);
        if zx.norm() > VERTICAL_EPS {
            zx.normalize()
        } else {
            Vec3::y()
        }
    };
    if tol_m <= 0.0 {
        return (spline::fit(points, first_left(points)), 0.0, 0);
    }
    let s = smooth::smooth(points, tol_m);
    let segs = spline::segments(&s.values, &s.h, &s.second, first_left(&s.values));
    (segs, s.max_deviation_m, s.max_deviation_at)
}

fn from_points(
    points: &[Vec3],
    sections: &[SectionSpan],
    frame: &CadFrame,
    defaults: &Section,
) -> Result<(Axis, PointsFit), InputError> {
    let mut r = Reader::new();
    let (tol, smoothing) = frame.smoothing_for(points);
    let (segs, max_dev, max_dev_at) = fit_points(points, tol);
    let length: f64 = segs.iter().map(|g| g.len).sum();
    if !length.is_finite() {
        return Err(InputError::one(
            "points",
            "the curve through these points is degenerate",
        ));
    }
    if length > MAX_AXIS_LENGTH_M {
        let hint = if frame.units == Units::M && length / 1000.0 <= MAX_AXIS_LENGTH_M {
            format!(
                "; looks like millimetres ({:.1} m if so): set units to \"mm\"",
                length / 1000.0
            )
        } else {
            String::new()
        };
        return Err(InputError::one(
            "points",
            format!(
                "the axis is {length:.0} m long, over the limit of {MAX_AXIS_LENGTH_M} m{hint}"
            ),
        ));
    }
    let spans = section_spans(&mut r, sections, defaults, length);
    if r.has_errors() {
        return Err(r.into_error());
    }
    let axis = Axis::new(segs, spans.clone());
    let tight = tight_bends(&axis);
    if !tight.is_empty() {
        let fix = bend_fix(points, frame, tol, &spans);
        for b in tight.iter().take(MAX_CURVATURE_ERRORS) {
            r.error(
                index("points", b.interval),
                format!(
                    "the curve through the points bends with a radius of {:.3} m between here and the next point (s = {:.2} m), not wider than the tube radius {}; {fix}",
                    b.radius_m, b.s_m, b.tube_radius_m
                ),
            );
        }
        if tight.len() > MAX_CURVATURE_ERRORS {
            r.error(
                "points",
                format!(
                    "{} intervals bend tighter than the tube in all; the first {MAX_CURVATURE_ERRORS} are listed",
                    tight.len()
                ),
            );
        }
        return Err(r.into_error());
    }
    let fit = PointsFit {
        units: frame.units.as_str(),
        up_axis: frame.up_axis.as_str(),
        rounding_step_m: frame.rounding_step_m,
        smoothing_m: tol,
        smoothing,
        max_deviation_m: max_dev,
        max_deviation_point: max_dev_at,
        hints: super::cad::hints(&axis, frame),
    };
    Ok((axis, fit))
}

/// The cross-section spans of a CAD axis `length` m long from its `sections`
/// (within the axis, with 1 % slack for CAD tools that measure the polyline).
fn section_spans(
    r: &mut Reader,
    sections: &[SectionSpan],
    defaults: &Section,
    length: f64,
) -> Vec<Span> {
    let mut spans = vec![Span {
        s_from: f64::NEG_INFINITY,
        section: *defaults,
    }];
    for (i, sec) in sections.iter().enumerate() {
        let path = index("sections", i);
        if sec.from_m >= length {
            r.error(
                join(&path, "from_m"),
                format!(
                    "{} is beyond the end of the axis ({length:.3} m)",
                    sec.from_m
                ),
            );
            continue;
        }
        if sec.to_m > length * 1.01 {
            r.error(
                join(&path, "to_m"),
                format!("{} is beyond the end of the axis ({length:.3} m)", sec.to_m),
            );
            continue;
        }
        let section = sec.overrides.apply(defaults);
        let from = if i == 0 && sec.from_m <= 0.0 {
            f64::NEG_INFINITY
        } else {
            sec.from_m
        };
        if spans.last().is_some_and(|sp| sp.s_from >= from) {
            spans.pop();
        }
        spans.push(Span {
            s_from: from,
            section,
        });
        let next_from = sections.get(i + 1).map(|n| n.from_m);
        if sec.to_m < length && next_from != Some(sec.to_m) {
            spans.push(Span {
                s_from: sec.to_m,
                section: *defaults,
            });
        }
    }
    spans
}

/// An interval of a CAD axis that bends tighter than its tube.
struct TightBend {
    /// The point the interval starts at.
    interval: usize,
    radius_m: f64,
    s_m: f64,
    tube_radius_m: f64,
}

/// The intervals where the radius of curvature of the spline does not exceed
/// the tube radius: the tube would fold into itself on the inside of the bend,
/// as for a bend element.
fn tight_bends(axis: &Axis) -> Vec<TightBend> {
    let mut out = Vec::new();
    for (k, g) in axis.segs[1..axis.segs.len() - 1].iter().enumerate() {
        let Shape::Cubic { h, .. } = g.shape else {
            continue;
        };
        let kmax = (0..=8)
            .map(|j| g.cubic_curvature_u(h * j as f64 / 8.0))
            .fold(0.0, f64::max);
        let radius = axis.section_at(g.s0 + 0.5 * g.len).tube_radius_m;
        if kmax * radius >= 1.0 {
            out.push(TightBend {
                interval: k,
                radius_m: 1.0 / kmax,
                s_m: g.s0,
                tube_radius_m: radius,
            });
        }
    }
    out
}

/// Largest smoothing the fix for a tight bend may suggest (m): noise is
/// smoothed within a few rounding steps; a bend that needs more is in the design.
const MAX_SUGGESTED_SMOOTHING_M: f64 = 0.01;

/// Which fix applies to a CAD axis that bends tighter than its tube, fitted
/// with `tol` m: a fit within a few rounding steps (at least 1 mm, at most
/// [`MAX_SUGGESTED_SMOOTHING_M`]) that bends no tighter says it is noise,
/// and which `smoothing_m` removes it; else the bend is real.
fn bend_fix(points: &[Vec3], frame: &CadFrame, tol: f64, spans: &[Span]) -> String {
    let step = frame.rounding_step_m.unwrap_or(0.0);
    let trial = (3.0 * step)
        .max(2.0 * tol)
        .clamp(1e-3, MAX_SUGGESTED_SMOOTHING_M);
    let trial = (trial * 1e9).round() / 1e9;
    let real = format!(
        "a real bend tighter than the tube (a fit within {} m of the points does not widen it): widen the bend in the design or set a smaller tube_radius_m",
        trial.max(tol)
    );
    if trial <= tol {
        return real;
    }
    let (segs, dev, _) = fit_points(points, trial);
    if !tight_bends(&Axis::new(segs, spans.to_vec())).is_empty() {
        return real;
    }
    let noise = match frame.rounding_step_m {
        Some(q) => format!("rounding noise at {q} m (the coordinates' step)"),
        None => "noise in the points".to_string(),
    };
    format!(
        "this looks like {noise}: set smoothing_m to {trial} (fitted within {trial} m, the axis passes at most {dev:.2e} m from a point and bends no tighter than the tube)"
    )
}
