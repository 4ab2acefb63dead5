//! The design document (docs/contract.md, "The design (JSON)") read into a validated
//! [`Design`]: every field checked once, here, with its path in every message.

use super::axis::{Axis, Span};
use super::build;
use super::cad::{CadFrame, POINTS_ONLY_FIELDS, PointsFit, RoundingStep};
use super::limits::*;
use super::{MeasuredFriction, Section, Vec3};
use crate::input::{InputError, Num, Reader, index, join};
use serde_json::{Map, Value};

/// Tube radius where a design gives none (m): the typical Ø 1 m tube.
pub const DEFAULT_TUBE_RADIUS_M: f64 = 0.5;
/// Open angle where a design gives none (degrees): a closed tube.
pub const DEFAULT_OPEN_ANGLE_DEG: f64 = 180.0;
/// Friction where a design gives none: wetted fibreglass. Not published; see
/// docs/model.md, "The rider", for why 0.08. The seed model's.
pub const DEFAULT_FRICTION: f64 = 0.08;
/// The full model's friction where a design gives none: a body on wetted
/// fibreglass with water flowing. No measurement is published; the
/// validation set's two body slides with published ride times need 0.066
/// (LUBIDU, 25 s on average) and 0.045 (Scharbeutz, 25.9 s by a first-time
/// rider) in the full model; 0.06 lies between (docs/validation.md).
pub const DEFAULT_FRICTION_FULL: f64 = 0.06;

/// The name of a design that gives none.
pub const UNNAMED: &str = "unnamed design";

/// Where an element list starts.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    pub position_m: Vec3,
    /// Azimuth of the first tangent, counter-clockwise from +x (degrees).
    pub heading_deg: f64,
    /// Angle of the first tangent to the horizontal, negative going down (degrees).
    pub slope_deg: f64,
}

/// Per-element or per-section overrides of the design's defaults.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    pub tube_radius_m: Option<f64>,
    pub open_angle_deg: Option<f64>,
    pub friction: Option<f64>,
    pub water_flow_lps: Option<f64>,
}

impl Overrides {
    pub(crate) fn apply(&self, base: &Section) -> Section {
        Section {
            tube_radius_m: self.tube_radius_m.unwrap_or(base.tube_radius_m),
            open_angle_rad: self
                .open_angle_deg
                .map_or(base.open_angle_rad, f64::to_radians),
            friction: self.friction.unwrap_or(base.friction),
            friction_is_default: self.friction.is_none() && base.friction_is_default,
            water_flow_lps: self.water_flow_lps.or(base.water_flow_lps),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum ElementKind {
    Straight {
        length_m: f64,
    },
    Bend {
        bend_radius_m: f64,
        angle_deg: f64,
        turn_deg: f64,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    pub kind: ElementKind,
    pub overrides: Overrides,
}

/// A `sections` entry for a CAD axis.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionSpan {
    pub from_m: f64,
    pub to_m: f64,
    pub overrides: Overrides,
}

#[derive(Debug, Clone, PartialEq)]
pub enum AxisSpec {
    Elements {
        start: Start,
        elements: Vec<Element>,
    },
    Points {
        /// In metres, z up, as [`CadFrame::to_world`] turns them.
        points: Vec<Vec3>,
        sections: Vec<SectionSpan>,
        frame: CadFrame,
    },
}

/// A validated design with its axis built.
#[derive(Debug, Clone)]
pub struct Design {
    pub name: String,
    /// The design's `description`, shown in the check's report.
    pub description: Option<String>,
    /// The design's `metadata` as given (CAD file, revision, ...): kept,
    /// never read by the physics; the check's report lists it.
    pub metadata: Option<Value>,
    /// The friction its `metadata.calibration` records as measured, where
    /// slidecheck wrote that block ([`super::measured_friction`]): the
    /// check's default population friction is spread about it.
    pub measured_friction: Option<MeasuredFriction>,
    /// The vehicle the slide is built for (`vehicle`: body, tube or raft),
    /// where the design says: a check's default riders are that vehicle's.
    pub vehicle: Option<crate::rider::Vehicle>,
    /// The top-level defaults.
    pub defaults: Section,
    pub spec: AxisSpec,
    pub axis: Axis,
    /// For a points design: how the axis was fitted to the points.
    pub points_fit: Option<PointsFit>,
    /// `axis` with the full model's default friction where the design gives
    /// none, made by the first full-model ride that needs it and kept, so
    /// that every later ride shares it and what it has worked out (the
    /// water's profile).
    full_axis: std::sync::OnceLock<Axis>,
}

const TOP_FIELDS: &[&str] = &[
    "name",
    "description",
    "metadata",
    "tube_radius_m",
    "open_angle_deg",
    "friction",
    "water_flow_lps",
    "start",
    "elements",
    "points",
    "sections",
    "units",
    "up_axis",
    "smoothing_m",
    "vehicle",
];
const START_FIELDS: &[&str] = &["position_m", "heading_deg", "slope_deg"];
const STRAIGHT_FIELDS: &[&str] = &[
    "type",
    "length_m",
    "tube_radius_m",
    "open_angle_deg",
    "friction",
    "water_flow_lps",
];
const BEND_FIELDS: &[&str] = &[
    "type",
    "bend_radius_m",
    "angle_deg",
    "turn_deg",
    "tube_radius_m",
    "open_angle_deg",
    "friction",
    "water_flow_lps",
];
const SECTION_FIELDS: &[&str] = &[
    "from_m",
    "to_m",
    "tube_radius_m",
    "open_angle_deg",
    "friction",
    "water_flow_lps",
];

impl Design {
    /// The axis a ride of `model` runs on: the full model puts its own
    /// default friction where the design gives none.
    pub fn axis_for(&self, model_is_full: bool) -> std::borrow::Cow<'_, Axis> {
        if model_is_full && self.axis.sections().any(|(_, s)| s.friction_is_default) {
            std::borrow::Cow::Borrowed(
                self.full_axis
                    .get_or_init(|| self.axis.with_default_friction(DEFAULT_FRICTION_FULL)),
            )
        } else {
            std::borrow::Cow::Borrowed(&self.axis)
        }
    }

    /// This design with another axis (a revision's), built and checked as
    /// a design read with it would be: the name, metadata and defaults kept.
    pub fn with_spec(&self, spec: AxisSpec) -> Result<Design, InputError> {
        let (axis, points_fit) = build::axis(&spec, &self.defaults)?;
        Ok(Design {
            spec,
            axis,
            points_fit,
            full_axis: std::sync::OnceLock::new(),
            ..self.clone()
        })
    }

    /// Reads a design from JSON text.
    pub fn from_json_str(text: &str) -> Result<Design, InputError> {
        let v: Value = serde_json::from_str(text)
            .map_err(|e| InputError::one("", format!("not valid JSON: {e}")))?;
        Design::from_json(&v)
    }

    /// Reads and validates a design; every problem is reported at once.
    pub fn from_json(v: &Value) -> Result<Design, InputError> {
        let mut r = Reader::new();
        let Some(obj) = r.object(v, "") else {
            return Err(r.into_error());
        };
        r.deny_unknown(obj, "", TOP_FIELDS);
        let name = read_name(&mut r, obj);
        let description = read_description(&mut r, obj);
        let metadata = obj.get("metadata").filter(|m| !m.is_null()).cloned();
        let measured_friction = super::measured_friction::read(&mut r, metadata.as_ref());
        let vehicle = read_vehicle(&mut r, obj);
        let defaults = design_defaults(&read_overrides(&mut r, obj, ""));
        let spec = read_spec(&mut r, obj);
        if r.has_errors() {
            return Err(r.into_error());
        }
        let Some(spec) = spec else {
            return Err(InputError::one("", "the design has no axis"));
        };
        let (axis, points_fit) = build::axis(&spec, &defaults)?;
        Ok(Design {
            name,
            description,
            metadata,
            measured_friction,
            vehicle,
            defaults,
            spec,
            axis,
            points_fit,
            full_axis: std::sync::OnceLock::new(),
        })
    }
}

/// The design's optional `vehicle`: `"body"`, `"tube"` or `"raft"`.
fn read_vehicle(r: &mut Reader, obj: &Map<String, Value>) -> Option<crate::rider::Vehicle> {
    let v = obj.get("vehicle").filter(|v| !v.is_null())?;
    let named = v.as_str().and_then(crate::rider::Vehicle::parse);
    if named.is_none() {
        r.error("vehicle", "must be \"body\", \"tube\" or \"raft\"");
    }
    named
}

/// The design's `name`, at most [`MAX_NAME_CHARS`] characters; [`UNNAMED`]
/// when it has none.
fn read_name(r: &mut Reader, obj: &Map<String, Value>) -> String {
    match r.opt_str(obj, "", "name") {
        Some(s) if s.chars().count() > MAX_NAME_CHARS => {
            r.error(
                "name",
                format!("must be at most {MAX_NAME_CHARS} characters"),
            );
            String::new()
        }
        Some(s) => s.to_string(),
        None => UNNAMED.to_string(),
    }
}

/// The design's optional `description`, which must be a string.
fn read_description(r: &mut Reader, obj: &Map<String, Value>) -> Option<String> {
    if let Some(d) = obj.get("description")
        && !d.is_string()
        && !d.is_null()
    {
        r.error("description", "must be a string");
    }
    obj.get("description")
        .and_then(Value::as_str)
        .map(str::to_string)
}

/// The section every part of the axis has unless it says otherwise: the
/// design's top-level overrides on the built-in defaults.
fn design_defaults(ov: &Overrides) -> Section {
    Overrides {
        tube_radius_m: Some(ov.tube_radius_m.unwrap_or(DEFAULT_TUBE_RADIUS_M)),
        open_angle_deg: Some(ov.open_angle_deg.unwrap_or(DEFAULT_OPEN_ANGLE_DEG)),
        friction: ov.friction,
        water_flow_lps: ov.water_flow_lps,
    }
    .apply(&Section {
        tube_radius_m: DEFAULT_TUBE_RADIUS_M,
        open_angle_rad: DEFAULT_OPEN_ANGLE_DEG.to_radians(),
        friction: DEFAULT_FRICTION,
        friction_is_default: true,
        water_flow_lps: None,
    })
}

/// The axis as the design gives it: exactly one of `elements` (with a
/// `start`) or `points` (with `sections` and the CAD fields); `None` when it
/// is missing or has errors.
fn read_spec(r: &mut Reader, obj: &Map<String, Value>) -> Option<AxisSpec> {
    let has = |k: &str| obj.get(k).is_some_and(|v| !v.is_null());
    match (has("elements"), has("points")) {
        (true, true) => {
            r.error("", "give exactly one of `elements` or `points`, not both");
            None
        }
        (false, false) => {
            r.error(
                "",
                "give exactly one of `elements` or `points` to define the axis",
            );
            None
        }
        (true, false) => read_elements_spec(r, obj),
        (false, true) => read_points_spec(r, obj),
    }
}

/// An axis of `elements` from a `start`; the fields that belong to `points`
/// are errors.
fn read_elements_spec(r: &mut Reader, obj: &Map<String, Value>) -> Option<AxisSpec> {
    let has = |k: &str| obj.get(k).is_some_and(|v| !v.is_null());
    if has("sections") {
        r.error(
            "sections",
            "only with `points`; elements carry their own overrides",
        );
    }
    for k in POINTS_ONLY_FIELDS.into_iter().filter(|k| has(k)) {
        r.error(k, "only with `points`: it says how to read them");
    }
    let start = read_start(r, obj.get("start"));
    let elements = read_elements(r, &obj["elements"]);
    match (start, elements) {
        (Some(start), Some(elements)) => Some(AxisSpec::Elements { start, elements }),
        _ => None,
    }
}

/// An axis of CAD `points` in their frame, with optional `sections`; a
/// `start` is an error (the points place the axis).
fn read_points_spec(r: &mut Reader, obj: &Map<String, Value>) -> Option<AxisSpec> {
    if obj.get("start").is_some_and(|v| !v.is_null()) {
        r.error(
            "start",
            "only with `elements`; `points` give the axis' position",
        );
    }
    let mut frame = CadFrame::read(r, obj);
    let points = read_points(r, &obj["points"], &mut frame);
    let sections = match obj.get("sections") {
        None | Some(Value::Null) => Some(Vec::new()),
        Some(v) => read_sections(r, v),
    };
    match (points, sections) {
        (Some(points), Some(sections)) => Some(AxisSpec::Points {
            points,
            sections,
            frame,
        }),
        _ => None,
    }
}

fn read_overrides(r: &mut Reader, obj: &Map<String, Value>, path: &str) -> Overrides {
    Overrides {
        tube_radius_m: r.opt_num(
            obj,
            path,
            "tube_radius_m",
            Num::Positive {
                max: MAX_TUBE_RADIUS_M,
            },
        ),
        open_angle_deg: r.opt_num(
            obj,
            path,
            "open_angle_deg",
            Num::RangeExclusiveMin {
                min: 0.0,
                max: 180.0,
            },
        ),
        friction: r.opt_num(
            obj,
            path,
            "friction",
            Num::NonNegative { max: MAX_FRICTION },
        ),
        water_flow_lps: r.opt_num(
            obj,
            path,
            "water_flow_lps",
            Num::NonNegative {
                max: MAX_WATER_FLOW_LPS,
            },
        ),
    }
}

fn read_start(r: &mut Reader, v: Option<&Value>) -> Option<Start> {
    let mut start = Start {
        position_m: Vec3::zeros(),
        heading_deg: 0.0,
        slope_deg: 0.0,
    };
    let Some(v) = v.filter(|v| !v.is_null()) else {
        return Some(start);
    };
    let obj = r.object(v, "start")?;
    r.deny_unknown(obj, "start", START_FIELDS);
    if let Some(p) = obj.get("position_m").filter(|p| !p.is_null())
        && let Some(p) = r.vec3(p, "start.position_m")
    {
        if p.iter().any(|c| c.abs() > MAX_COORDINATE_M) {
            r.error(
                "start.position_m",
                format!("coordinates must be within ±{MAX_COORDINATE_M} m"),
            );
        }
        start.position_m = Vec3::from(p);
    }
    if let Some(h) = r.opt_num(
        obj,
        "start",
        "heading_deg",
        Num::Range {
            min: -3600.0,
            max: 3600.0,
        },
    ) {
        start.heading_deg = h;
    }
    if let Some(s) = r.opt_num(
        obj,
        "start",
        "slope_deg",
        Num::Range {
            min: -90.0,
            max: 90.0,
        },
    ) {
        start.slope_deg = s;
    }
    Some(start)
}

/// The `elements` array: 1 to [`MAX_ELEMENTS`] straights and bends, each
/// with its own overrides. An element with errors is left out (its errors
/// reported).
fn read_elements(r: &mut Reader, v: &Value) -> Option<Vec<Element>> {
    let Value::Array(items) = v else {
        r.error(
            "elements",
            format!(
                "must be an array of elements, got {}",
                crate::input::type_name(v)
            ),
        );
        return None;
    };
    if items.is_empty() {
        r.error("elements", "must hold at least one element");
        return None;
    }
    if items.len() > MAX_ELEMENTS {
        r.error(
            "elements",
            format!(
                "{} elements exceed the limit of {MAX_ELEMENTS}",
                items.len()
            ),
        );
        return None;
    }
    let mut out = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let path = index("elements", i);
        let Some(obj) = r.object(item, &path) else {
            continue;
        };
        let kind = read_element_kind(r, obj, &path);
        let overrides = read_overrides(r, obj, &path);
        if let Some(kind) = kind {
            out.push(Element { kind, overrides });
        }
    }
    Some(out)
}

/// What element `obj` at `path` is, by its `type`: a straight's length or a
/// bend's radius, angle and turn.
fn read_element_kind(r: &mut Reader, obj: &Map<String, Value>, path: &str) -> Option<ElementKind> {
    match obj.get("type") {
        Some(Value::String(t)) if t == "straight" => {
            r.deny_unknown(obj, path, STRAIGHT_FIELDS);
            r.num(
                obj,
                path,
                "length_m",
                Num::Positive {
                    max: MAX_AXIS_LENGTH_M,
                },
            )
            .map(|length_m| ElementKind::Straight { length_m })
        }
        Some(Value::String(t)) if t == "bend" => {
            r.deny_unknown(obj, path, BEND_FIELDS);
            read_bend(r, obj, path)
        }
        Some(Value::String(t)) => {
            r.error(
                join(path, "type"),
                format!("unknown element type \"{t}\"; expected \"straight\" or \"bend\""),
            );
            None
        }
        None | Some(Value::Null) => {
            r.error(join(path, "type"), "is required: \"straight\" or \"bend\"");
            None
        }
        Some(other) => {
            r.error(
                join(path, "type"),
                format!(
                    "must be the string \"straight\" or \"bend\", got {}",
                    crate::input::type_name(other)
                ),
            );
            None
        }
    }
}

/// A bend's required radius, angle and `turn_deg` (which way it bends,
/// about the current tangent).
fn read_bend(r: &mut Reader, obj: &Map<String, Value>, path: &str) -> Option<ElementKind> {
    let radius = r.num(
        obj,
        path,
        "bend_radius_m",
        Num::Positive {
            max: MAX_BEND_RADIUS_M,
        },
    );
    let angle = r.num(
        obj,
        path,
        "angle_deg",
        Num::Positive {
            max: MAX_BEND_ANGLE_DEG,
        },
    );
    let turn = r.num(
        obj,
        path,
        "turn_deg",
        Num::Range {
            min: -3600.0,
            max: 3600.0,
        },
    );
    match (radius, angle, turn) {
        (Some(bend_radius_m), Some(angle_deg), Some(turn_deg)) => Some(ElementKind::Bend {
            bend_radius_m,
            angle_deg,
            turn_deg,
        }),
        _ => None,
    }
}

/// The points in metres, z up; `frame` learns their rounding step.
fn read_points(r: &mut Reader, v: &Value, frame: &mut CadFrame) -> Option<Vec<Vec3>> {
    let Value::Array(items) = v else {
        r.error(
            "points",
            format!(
                "must be an array of [x, y, z] points, got {}",
                crate::input::type_name(v)
            ),
        );
        return None;
    };
    if items.len() < 4 {
        r.error(
            "points",
            format!(
                "needs at least 4 points along the axis, got {}",
                items.len()
            ),
        );
        return None;
    }
    if items.len() > MAX_POINTS {
        r.error(
            "points",
            format!("{} points exceed the limit of {MAX_POINTS}", items.len()),
        );
        return None;
    }
    let mut out: Vec<Vec3> = Vec::with_capacity(items.len());
    let mut reported = 0;
    let mut step = RoundingStep::default();
    for (i, item) in items.iter().enumerate() {
        let path = index("points", i);
        let Some(p) = r.vec3(item, &path) else {
            reported += 1;
            if reported > 20 {
                break;
            }
            continue;
        };
        p.iter().for_each(|&c| step.add(c));
        let p = frame.to_world(p);
        if p.iter().any(|c| c.abs() > MAX_COORDINATE_M) {
            r.error(
                &path,
                format!("coordinates must be within ±{MAX_COORDINATE_M} m"),
            );
        }
        if let Some(prev) = out.last() {
            let gap = (p - prev).norm();
            if gap < MIN_POINT_SPACING_M {
                r.error(
                    &path,
                    format!(
                        "repeats {} ({gap:.2e} m apart); consecutive points must be at least {MIN_POINT_SPACING_M} m apart",
                        index("points", i - 1)
                    ),
                );
            }
        }
        out.push(p);
    }
    frame.rounding_step_m = step.step().map(|s| s * frame.units.metres());
    (out.len() == items.len()).then_some(out)
}

fn read_sections(r: &mut Reader, v: &Value) -> Option<Vec<SectionSpan>> {
    let Value::Array(items) = v else {
        r.error(
            "sections",
            format!("must be an array, got {}", crate::input::type_name(v)),
        );
        return None;
    };
    if items.len() > MAX_SECTIONS {
        r.error(
            "sections",
            format!(
                "{} sections exceed the limit of {MAX_SECTIONS}",
                items.len()
            ),
        );
        return None;
    }
    let mut out: Vec<SectionSpan> = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let path = index("sections", i);
        let Some(obj) = r.object(item, &path) else {
            continue;
        };
        r.deny_unknown(obj, &path, SECTION_FIELDS);
        let from = r.num(
            obj,
            &path,
            "from_m",
            Num::NonNegative {
                max: MAX_AXIS_LENGTH_M,
            },
        );
        let to = r.num(
            obj,
            &path,
            "to_m",
            Num::Positive {
                max: MAX_AXIS_LENGTH_M * 1.01,
            },
        );
        let overrides = read_overrides(r, obj, &path);
        let (Some(from_m), Some(to_m)) = (from, to) else {
            continue;
        };
        if to_m <= from_m {
            r.error(
                join(&path, "to_m"),
                format!("{to_m} must exceed from_m {from_m}"),
            );
            continue;
        }
        if let Some(prev) = out.last()
            && from_m < prev.to_m
        {
            r.error(
                join(&path, "from_m"),
                format!(
                    "{from_m} overlaps the previous section, which ends at {}; sections must be in order and not overlap",
                    prev.to_m
                ),
            );
            continue;
        }
        out.push(SectionSpan {
            from_m,
            to_m,
            overrides,
        });
    }
    Some(out)
}

/// Spans of cross-section properties for an element list: one per element.
pub(crate) fn element_spans(elements: &[Element], starts: &[f64], defaults: &Section) -> Vec<Span> {
    let mut spans: Vec<Span> = Vec::with_capacity(elements.len());
    for (i, (el, &s0)) in elements.iter().zip(starts).enumerate() {
        let section = el.overrides.apply(defaults);
        if spans.last().is_some_and(|sp| sp.section == section) {
            continue;
        }
        spans.push(Span {
            s_from: if i == 0 { f64::NEG_INFINITY } else { s0 },
            section,
        });
    }
    spans
}
