//! The comparison job (`POST /api/v1/comparisons`): measured runs against a
//! design, read by the comparison's own parser (the command line's
//! validation and messages) within the service's caps; one run of it, its
//! result JSON and its printable report.

use super::Limits;
use super::kind::{Failure, Finished};
use crate::input::InputError;
use crate::measured::{ComparisonRequest, study};
use crate::report::measured as html;
use crate::rides::Rides;
use crate::sim::Observer;
use crate::sim::RunError;
use serde_json::Value;

/// Reads the request; every problem with its path from the body
/// (`measured[0].csv`, `comparison.filter`, `options.dt_s`), the service's
/// caps included.
pub fn parse_request(body: &Value, limits: &Limits) -> Result<ComparisonRequest, InputError> {
    let req = ComparisonRequest::from_json(body)?;
    super::simulation::ride_within_caps(limits, &req.options.sim, &req.design)?;
    Ok(req)
}

/// Runs a stored request, its rides where `rides` says.
pub fn run(
    body: &Value,
    limits: &Limits,
    rides: Rides<'_>,
    obs: &mut dyn Observer,
) -> Result<Finished, Failure> {
    let req = parse_request(body, limits).map_err(Failure::Input)?;
    let result = study::run_on(rides, &req, obs).map_err(|e| match e {
        RunError::Input(e) => Failure::Input(e),
        RunError::Interrupted => Failure::Interrupted,
    })?;
    Ok(Finished {
        result_json: serde_json::to_string(&result).map_err(|e| Failure::Output(e.to_string()))?,
        series_json: None,
        report_html: Some(html::report(&result)),
        ride_time_s: result
            .runs
            .iter()
            .map(|r| r.comparison.ride_time.simulated_s)
            .sum(),
    })
}
