//! The simulation job: its request read with the same validation as the
//! command line, and one run of it.

use super::kind::{Failure, Finished};
use crate::geometry::Design;
use crate::input::{FieldError, InputError, type_name};
use crate::report::{self, SeriesOut};
use crate::safety::RuleSet;
use crate::sim::{Observer, RunError, SimOptions};
use serde_json::Value;

/// A validated `POST /api/v1/simulations` body.
#[derive(Debug)]
pub struct SimulationRequest {
    pub design: Design,
    pub options: SimOptions,
}

/// Reads `{"design": {..}, "options": {..}}`; every problem is reported with
/// its path from the body (`design.elements[3].bend_radius_m`, `options.dt_s`).
/// `max_sim_time_s` is the service's cap on `options.max_time_s`.
pub fn parse_request(body: &Value, max_sim_time_s: f64) -> Result<SimulationRequest, InputError> {
    let Some(obj) = body.as_object() else {
        return Err(InputError::one(
            "",
            format!(
                "must be an object {{\"design\": {{..}}, \"options\": {{..}}}}, got {}",
                type_name(body)
            ),
        ));
    };
    let mut errors: Vec<FieldError> = obj
        .keys()
        .filter(|k| *k != "design" && *k != "options")
        .map(|k| FieldError {
            field: k.clone(),
            message: "unknown field; expected one of: design, options".into(),
        })
        .collect();
    let design = match obj.get("design").filter(|d| !d.is_null()) {
        None => {
            errors.push(FieldError {
                field: "design".into(),
                message: "is required".into(),
            });
            None
        }
        Some(d) => Design::from_json(d)
            .map_err(|e| errors.extend(e.prefixed("design").errors))
            .ok(),
    };
    let options = SimOptions::from_json(obj.get("options"))
        .map_err(|e| errors.extend(e.prefixed("options").errors))
        .ok();
    if let Some(o) = &options
        && o.max_time_s > max_sim_time_s
    {
        errors.push(FieldError {
            field: "options.max_time_s".into(),
            message: format!(
                "must be at most {max_sim_time_s} s on this service, got {}",
                o.max_time_s
            ),
        });
    }
    if let (Some(d), Some(o)) = (&design, &options)
        && let Err(e) = o.validate_for(&d.axis)
    {
        errors.extend(e.prefixed("options").errors);
    }
    match (design, options) {
        (Some(design), Some(options)) if errors.is_empty() => {
            Ok(SimulationRequest { design, options })
        }
        _ => Err(InputError { errors }),
    }
}

/// Runs a stored request against the EN 1069-1 rule set.
pub fn run(body: &Value, max_sim_time_s: f64, obs: &mut dyn Observer) -> Result<Finished, Failure> {
    let req = parse_request(body, max_sim_time_s).map_err(Failure::Input)?;
    let rules = RuleSet::en1069();
    let (_, mut result) =
        report::simulate(&req.design, &req.options, &rules, obs).map_err(|e| match e {
            RunError::Input(e) => Failure::Input(e.prefixed("options")),
            RunError::Interrupted => Failure::Interrupted,
        })?;
    let series = result
        .series
        .take()
        .unwrap_or(SeriesOut(Default::default()));
    let out = |e: serde_json::Error| Failure::Output(e.to_string());
    Ok(Finished {
        result_json: serde_json::to_string(&result).map_err(out)?,
        series_json: Some(serde_json::to_string(&series).map_err(out)?),
        report_html: None,
        ride_time_s: result.summary.ride_time_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn design() -> Value {
        json!({"start": {"position_m": [0, 0, 5], "heading_deg": 0, "slope_deg": -10},
               "elements": [{"type": "straight", "length_m": 10}]})
    }

    #[test]
    fn errors_carry_paths_from_the_body() {
        let body = json!({"design": {"elements": [{"type": "bend", "bend_radius_m": 0.2,
            "angle_deg": 90}]}, "options": {"rider": "giant", "dt_s": "x"}, "extra": 1});
        let e = parse_request(&body, 600.0)
            .err()
            .map(|e| e.errors)
            .unwrap_or_default();
        let fields: Vec<&str> = e.iter().map(|f| f.field.as_str()).collect();
        assert!(fields.contains(&"extra"), "{fields:?}");
        assert!(fields.contains(&"options.rider"), "{fields:?}");
        assert!(fields.contains(&"options.dt_s"), "{fields:?}");
        assert!(
            fields.iter().any(|f| f.starts_with("design.")),
            "{fields:?}"
        );
    }

    #[test]
    fn service_cap_and_start_beyond_the_end_are_refused() {
        let body = json!({"design": design(), "options": {"max_time_s": 500, "start_s_m": 50}});
        let e = parse_request(&body, 300.0)
            .err()
            .map(|e| e.errors)
            .unwrap_or_default();
        let fields: Vec<&str> = e.iter().map(|f| f.field.as_str()).collect();
        assert_eq!(fields, ["options.max_time_s", "options.start_s_m"]);
    }
}
