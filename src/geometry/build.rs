//! From a read design to its [`Axis`]: lays the elements end to end with the
//! contract's frame rules, or fits the spline through CAD points, then checks what
//! only the geometry can tell (bends wider than the tube, total length, sections
//! within the axis).

use super::axis::{Axis, Span};
use super::design::{AxisSpec, Element, ElementKind, SectionSpan, Start, element_spans};
use super::limits::MAX_AXIS_LENGTH_M;
use super::segment::{Segment, Shape, VERTICAL_EPS, rotate};
use super::{Section, Vec3, spline};
use crate::input::{InputError, Reader, index, join};

/// Most curvature complaints listed for one CAD axis.
const MAX_CURVATURE_ERRORS: usize = 10;

pub(crate) fn axis(spec: &AxisSpec, defaults: &Section) -> Result<Axis, InputError> {
    match spec {
        AxisSpec::Elements { start, elements } => from_elements(start, elements, defaults),
        AxisSpec::Points { points, sections } => from_points(points, sections, defaults),
    }
}

/// The first tangent and left vector of an element list.
pub(crate) fn start_frame(start: &Start) -> (Vec3, Vec3) {
    let (h, s) = (start.heading_deg.to_radians(), start.slope_deg.to_radians());
    let t = Vec3::new(s.cos() * h.cos(), s.cos() * h.sin(), s.sin());
    let l = Vec3::new(-h.sin(), h.cos(), 0.0);
    (t.normalize(), l)
}

fn from_elements(
    start: &Start,
    elements: &[Element],
    defaults: &Section,
) -> Result<Axis, InputError> {
    let mut r = Reader::new();
    let (mut t, mut carry) = start_frame(start);
    let mut p = start.position_m;
    let mut s0 = 0.0;
    let mut segs = Vec::with_capacity(elements.len());
    let mut starts = Vec::with_capacity(elements.len());
    for (i, el) in elements.iter().enumerate() {
        // The contract's frame: l = normalize(z × t), carried where t is vertical.
        let zx = Vec3::z().cross(&t);
        let l = if zx.norm() > VERTICAL_EPS {
            zx.normalize()
        } else {
            (carry - t * t.dot(&carry)).normalize()
        };
        let u = t.cross(&l);
        let section = el.overrides.apply(defaults);
        starts.push(s0);
        match el.kind {
            ElementKind::Straight { length_m } => {
                segs.push(Segment {
                    s0,
                    len: length_m,
                    shape: Shape::Line { p0: p, t },
                    left0: l,
                });
                p += t * length_m;
                carry = l;
                s0 += length_m;
            }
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
                let turn = turn_deg.to_radians();
                let n = l * turn.cos() + u * turn.sin();
                let c = p + n * bend_radius_m;
                let b = t.cross(&n);
                let angle = angle_deg.to_radians();
                let len = bend_radius_m * angle;
                segs.push(Segment {
                    s0,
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
                });
                p = c + (t * angle.sin() - n * angle.cos()) * bend_radius_m;
                t = (t * angle.cos() + n * angle.sin()).normalize();
                carry = rotate(&l, &b, angle);
                s0 += len;
            }
        }
        if s0 > MAX_AXIS_LENGTH_M {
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

fn from_points(
    points: &[Vec3],
    sections: &[SectionSpan],
    defaults: &Section,
) -> Result<Axis, InputError> {
    let mut r = Reader::new();
    let t0 = (points[1] - points[0]).normalize();
    let zx = Vec3::z().cross(&t0);
    let first_left = if zx.norm() > VERTICAL_EPS {
        zx.normalize()
    } else {
        Vec3::y()
    };
    let segs = spline::fit(points, first_left);
    let length: f64 = segs.iter().map(|g| g.len).sum();
    if !length.is_finite() {
        return Err(InputError::one(
            "points",
            "the curve through these points is degenerate",
        ));
    }
    if length > MAX_AXIS_LENGTH_M {
        return Err(InputError::one(
            "points",
            format!("the axis is {length:.0} m long, over the limit of {MAX_AXIS_LENGTH_M} m"),
        ));
    }
    // Sections: within the axis (1 % slack for CAD tools that measure the polyline).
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
    if r.has_errors() {
        return Err(r.into_error());
    }
    let axis = Axis::new(segs, spans);
    // The tube must not fold into itself on the inside of a bend: the radius of
    // curvature of the spline has to exceed the tube radius, as for a bend.
    let mut bad = 0;
    for (k, g) in axis.segs[1..axis.segs.len() - 1].iter().enumerate() {
        let Shape::Cubic { h, .. } = g.shape else {
            continue;
        };
        let kmax = (0..=8)
            .map(|j| g.cubic_curvature_u(h * j as f64 / 8.0))
            .fold(0.0, f64::max);
        let radius = axis.section_at(g.s0 + 0.5 * g.len).tube_radius_m;
        if kmax * radius >= 1.0 {
            bad += 1;
            if bad <= MAX_CURVATURE_ERRORS {
                r.error(
                    index("points", k),
                    format!(
                        "the curve through the points bends with a radius of {:.3} m between here and the next point (s = {:.2} m), not wider than the tube radius {radius}; smooth or respace the centreline",
                        1.0 / kmax,
                        g.s0
                    ),
                );
            }
        }
    }
    if bad > MAX_CURVATURE_ERRORS {
        r.error(
            "points",
            format!("{bad} intervals bend tighter than the tube in all; the first {MAX_CURVATURE_ERRORS} are listed"),
        );
    }
    r.finish(axis)
}
