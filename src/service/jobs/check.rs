//! The acceptance-check job: its request read by the check's own parser (the
//! command line's validation and messages) within the service's caps, and one
//! run of it on the service's pool of ride threads.

use super::Limits;
use super::kind::{Documents, Failure, Finished, JobSpec, KindInfo};
use crate::check::{self, CheckRequest};
use crate::input::{FieldError, InputError};
use crate::report::check as html;
use crate::rides::Rides;
use crate::sim::Observer;
use crate::sim::RunError;
use serde_json::Value;

/// Reads `{"design": {..}, "options"?: {..}}`; every problem is reported with
/// its path from the body (`design.elements[3].bend_radius_m`,
/// `options.friction[2]`), the service's caps included.
pub fn parse_request(body: &Value, limits: &Limits) -> Result<CheckRequest, InputError> {
    let req = CheckRequest::from_json(body)?;
    let errors = beyond_caps(&req, limits);
    if errors.is_empty() {
        Ok(req)
    } else {
        Err(InputError { errors })
    }
}

/// What of a check request read lies beyond the service's caps (the
/// population's size, the simulated time) or does not fit its design, with
/// paths under `options`.
pub fn beyond_caps(req: &CheckRequest, limits: &Limits) -> Vec<FieldError> {
    let o = &req.options;
    let mut errors = Vec::new();
    let rides = o.population.len();
    if rides > limits.max_check_rides {
        errors.push(FieldError {
            field: "options".into(),
            message: format!(
                "the population has {rides} rides; this service runs at most {} \
                 per check (max_check_rides)",
                limits.max_check_rides
            ),
        });
    }
    if let Some(h) = o.hints
        && h.given
        && h.max_rides > limits.max_check_rides
    {
        errors.push(FieldError {
            field: "options.hints.max_rides".into(),
            message: format!(
                "{} rides; this service runs at most {} per check (max_check_rides)",
                h.max_rides, limits.max_check_rides
            ),
        });
    }
    limits.cap_sim_time(&o.sim, &mut errors);
    if let Err(e) = o.sim.validate_for(&req.design.axis) {
        errors.extend(e.prefixed("options").errors);
    }
    errors
}

/// The acceptance check over the rider population (`/api/v1/checks`): the
/// result and the printable report.
pub struct Check;

impl JobSpec for Check {
    type Request = CheckRequest;
    const INFO: KindInfo = KindInfo {
        name: "check",
        collection: "/api/v1/checks",
        lane: crate::service::queue::Lane::Check,
        documents: Documents {
            series: false,
            report: true,
        },
        large_result: true,
        csv_refused: &[(
            "rider",
            "rider is for a simulation; a check rides its population (options.riders)",
        )],
    };

    fn parse(body: &Value, limits: &Limits) -> Result<CheckRequest, InputError> {
        parse_request(body, limits)
    }

    /// The options as read (their `Debug` text: every field, resolved, the
    /// population spelt out).
    fn canonical(req: &CheckRequest, _body: &Value) -> String {
        format!("{:?}", req.options)
    }

    fn run(
        mut req: CheckRequest,
        limits: &Limits,
        rides: Rides<'_>,
        obs: &mut dyn Observer,
    ) -> Result<Finished, Failure> {
        // The default cap of hint rides, at most the service's cap on rides.
        if let Some(h) = req.options.hints.as_mut() {
            h.max_rides = h.max_rides.min(limits.max_check_rides);
        }
        let result = check::run_on(rides, &req, obs).map_err(|e| match e {
            RunError::Input(e) => Failure::Input(e.prefixed("options")),
            RunError::Interrupted => Failure::Interrupted,
        })?;
        Ok(Finished {
            result_json: serde_json::to_string(&result)
                .map_err(|e| Failure::Output(e.to_string()))?,
            series_json: None,
            report_html: Some(html::report(&result)),
            ride_time_s: result.cases.iter().map(|c| c.ride_time_s).sum(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn limits() -> Limits {
        Limits {
            job_wall_time_s: 120.0,
            check_wall_time_s: 300.0,
            max_sim_time_s: 300.0,
            max_check_rides: 100,
        }
    }

    #[test]
    fn the_service_caps_are_named_with_their_paths() {
        let design = json!({"start": {"position_m": [0, 0, 5], "heading_deg": 0, "slope_deg": -10},
               "elements": [{"type": "straight", "length_m": 10}]});
        let body = json!({"design": design, "options": {"sample": {"count": 500},
               "max_time_s": 500, "start_s_m": 50}});
        let e = parse_request(&body, &limits())
            .err()
            .map(|e| e.errors)
            .unwrap_or_default();
        let fields: Vec<&str> = e.iter().map(|f| f.field.as_str()).collect();
        assert_eq!(
            fields,
            ["options", "options.max_time_s", "options.start_s_m"]
        );
        assert!(e[0].message.contains("max_check_rides"), "{:?}", e[0]);
        assert!(parse_request(&json!({"design": design}), &limits()).is_ok());
    }
}
