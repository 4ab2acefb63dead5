//! The ride request (`POST /api/v1/simulations`, and what `slidecheck
//! simulate` builds from its flags): `{"design": {..}, "options"?: {..}}`
//! read and validated once, every problem reported with its field path
//! (`design.elements[3].bend_radius_m`, `options.dt_s`, `options.limits.g_never.limit_g`).
//!
//! The envelope (the two parts, the design read and hashed) is shared with
//! the acceptance check's request: [`read_request`].

use crate::geometry::Design;
use crate::input::{FieldError, InputError, Reader};
use crate::safety::choice::{self, RuleChoice};
use crate::sim::SimOptions;
use crate::sim::options::OPTION_FIELDS as SIM_FIELDS;
use serde_json::{Map, Value};

/// Everything a ride needs besides the design.
#[derive(Debug, Clone, PartialEq)]
pub struct RideOptions {
    pub sim: SimOptions,
    /// The rule set the ride is judged by.
    pub rules: RuleChoice,
}

impl RideOptions {
    /// `sim` judged by the default rule set, unchanged.
    pub fn new(sim: SimOptions) -> RideOptions {
        RideOptions {
            sim,
            rules: RuleChoice::default(),
        }
    }

    /// Reads an `options` object (absent fields take their defaults; the
    /// G filter's default is the rule set's cut-off). Paths are relative (`dt_s`).
    pub fn from_json(v: Option<&Value>) -> Result<RideOptions, InputError> {
        let mut r = Reader::new();
        let Some(obj) = r.options(v) else {
            return Err(r.into_error());
        };
        let allowed: Vec<&str> = SIM_FIELDS.iter().chain(&choice::FIELDS).copied().collect();
        r.deny_unknown(obj, "", &allowed);
        let rules = choice::read(&mut r, obj);
        let sim = SimOptions::from_json(Some(&sim_fields(obj, SIM_FIELDS, rules.as_ref())));
        let mut errors = r.finish(()).err().map(|e| e.errors).unwrap_or_default();
        if let Err(e) = &sim {
            errors.extend(e.errors.iter().cloned());
        }
        match (sim, rules) {
            (Ok(sim), Some(rules)) if errors.is_empty() => Ok(RideOptions {
                sim: rules.stall_test(sim),
                rules,
            }),
            _ => Err(InputError { errors }),
        }
    }
}

/// The `keys` of `obj` as an options object for [`SimOptions::from_json`],
/// with the rule set's filter cut-off as the default `g_filter_hz`.
pub fn sim_fields(obj: &Map<String, Value>, keys: &[&str], rules: Option<&RuleChoice>) -> Value {
    let mut sim: Map<String, Value> = keys
        .iter()
        .filter_map(|k| obj.get(*k).map(|v| (k.to_string(), v.clone())))
        .collect();
    if let Some(rules) = rules
        && !sim.contains_key("g_filter_hz")
    {
        sim.insert("g_filter_hz".into(), rules.book.filter_cutoff_hz().into());
    }
    Value::Object(sim)
}

/// A whole ride request.
#[derive(Debug, Clone)]
pub struct RideRequest {
    pub design: Design,
    pub options: RideOptions,
}

impl RideRequest {
    /// Reads `{"design": {..}, "options"?: {..}}`.
    pub fn from_json(v: &Value) -> Result<RideRequest, InputError> {
        let (design, _, options) = read_request(v, RideOptions::from_json)?;
        let sim = &options.sim;
        if let Some(m) = crate::fit::misfit(&sim.rider, &design.axis, sim.start_s_m) {
            return Err(InputError::one("options.rider", m));
        }
        Ok(RideRequest { design, options })
    }
}

/// Reads a whole request body: the envelope, then its options with
/// `read_options` (paths relative to `options`); the design, its SHA-256 and
/// the options, or every problem of both.
pub fn read_request<O>(
    v: &Value,
    read_options: impl FnOnce(Option<&Value>) -> Result<O, InputError>,
) -> Result<(Design, String, O), InputError> {
    let Envelope {
        design,
        options,
        mut errors,
    } = read_envelope(v)?;
    let options = read_options(options)
        .map_err(|e| errors.extend(e.prefixed("options").errors))
        .ok();
    match (design, options) {
        (Some((design, sha256)), Some(options)) if errors.is_empty() => {
            Ok((design, sha256, options))
        }
        _ => Err(InputError { errors }),
    }
}

/// The two parts of a request body, `{"design": {..}, "options"?: {..}}`.
struct Envelope<'v> {
    /// The design read and validated, with the SHA-256 (hex) of its JSON.
    pub design: Option<(Design, String)>,
    /// The options object as given, for the use case to read.
    pub options: Option<&'v Value>,
    /// What is wrong so far: unknown parts, the design's errors (paths from the body).
    pub errors: Vec<FieldError>,
}

/// Reads the envelope of a request body; fails only when the body is not an object.
fn read_envelope(v: &Value) -> Result<Envelope<'_>, InputError> {
    let mut r = Reader::new();
    let Some(obj) = r.object(v, "") else {
        return Err(r.into_error());
    };
    r.deny_unknown(obj, "", &["design", "options"]);
    let mut errors = r.finish(()).err().map(|e| e.errors).unwrap_or_default();
    let design = design_of(obj, &mut errors);
    Ok(Envelope {
        design,
        options: obj.get("options"),
        errors,
    })
}

/// The `design` member of a request body read and validated, with the
/// SHA-256 of its JSON; its problems (paths from the body) added to `errors`.
pub fn design_of(
    obj: &Map<String, Value>,
    errors: &mut Vec<FieldError>,
) -> Option<(Design, String)> {
    match obj.get("design") {
        None | Some(Value::Null) => {
            errors.push(FieldError {
                field: "design".into(),
                message: "is required: the design document".into(),
            });
            None
        }
        Some(d) => match Design::from_json(d) {
            Ok(design) => Some((design, content_hash(d))),
            Err(e) => {
                errors.extend(e.prefixed("design").errors);
                None
            }
        },
    }
}

/// SHA-256 (hex) of `v` written as canonical JSON: serde_json's map keeps keys
/// sorted, so `to_string` is canonical for a given value.
pub fn content_hash(v: &Value) -> String {
    let text = serde_json::to_string(v).unwrap_or_default();
    crate::hash::sha256_hex(text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn fields(body: Value) -> Vec<String> {
        match RideRequest::from_json(&body) {
            Ok(_) => Vec::new(),
            Err(e) => e.errors.into_iter().map(|e| e.field).collect(),
        }
    }

    #[test]
    fn errors_carry_paths_from_the_body() {
        let got = fields(
            json!({"design": {"elements": [{"type": "bend", "bend_radius_m": 0.2,
            "angle_deg": 90}]}, "options": {"rider": "giant", "dt_s": "x",
            "limits": {"g_nope.limit_g": 1}}, "extra": 1}),
        );
        for want in [
            "extra",
            "options.rider",
            "options.dt_s",
            "options.limits.g_nope.limit_g",
        ] {
            assert!(got.iter().any(|f| f == want), "{want} not in {got:?}");
        }
        assert!(got.iter().any(|f| f.starts_with("design.")), "{got:?}");
        assert_eq!(fields(json!([1])), [""]);
        assert_eq!(fields(json!({"options": {}})), ["design"]);
    }

    /// A stall is judged, and the ride ended, by the rule set's stall limits.
    #[test]
    fn the_stall_test_follows_the_rule_set() {
        let flat = json!({"friction": 0.12, "elements": [{"type": "straight", "length_m": 20}],
            "start": {"position_m": [0, 0, 1], "heading_deg": 0, "slope_deg": -1}});
        let stall_of = |options: Value| {
            let req = RideRequest::from_json(&json!({"design": flat, "options": options})).unwrap();
            let (ride, _) =
                crate::ride::run(&req.design, &req.options, &mut crate::sim::NoObserver).unwrap();
            assert_eq!(ride.outcome, crate::sim::Outcome::Stalled);
            let st = ride.stall.unwrap();
            (st.t_to_s - st.t_from_s, req.options.sim.stall_window_s)
        };
        let (held, window) = stall_of(json!({}));
        assert_eq!(window, crate::sim::options::STALL_WINDOW_S);
        // The test fires at the first step at least the window after the
        // last progress: within one step, the full model's adaptive step being
        // at most 10 ms here.
        assert!((held - window).abs() < 0.0101, "{held} s");
        let (held, window) = stall_of(json!({"limits": {"stall.window_s": 5}}));
        assert_eq!(window, 5.0);
        assert!((held - 5.0).abs() < 0.0101, "{held} s");
    }

    #[test]
    fn the_filter_follows_the_rule_set_unless_given() {
        let o = RideOptions::from_json(Some(&json!({"rule_set": "astm-f2291"}))).unwrap();
        assert_eq!(o.sim.g_filter_hz, o.rules.book.filter_cutoff_hz());
        let o = RideOptions::from_json(Some(&json!({"g_filter_hz": 8}))).unwrap();
        assert_eq!(o.sim.g_filter_hz, 8.0);
        assert_eq!(
            RideOptions::from_json(None).unwrap(),
            RideOptions::new(SimOptions::default())
        );
    }
}
