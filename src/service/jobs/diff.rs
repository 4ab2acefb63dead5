//! The diff job (`POST /api/v1/diffs`): two revisions of a design compared,
//! read by the diff's own parser (the command line's validation and
//! messages) within the service's caps; its result JSON and its printable
//! report.

use super::Limits;
use super::kind::{Documents, Failure, Finished, JobSpec, KindInfo};
use crate::diff::{self, DiffRequest};
use crate::input::{FieldError, InputError};
use crate::report::diff as html;
use crate::rides::Rides;
use crate::sim::{Observer, RunError};
use serde_json::Value;

/// Reads `{"design": NEW, "old_design": OLD, "check"?: bool, "options"?:
/// {..}}`; every problem with its path from the body, the service's caps
/// (as for a check, on each design's) included.
pub fn parse_request(body: &Value, limits: &Limits) -> Result<DiffRequest, InputError> {
    let req = DiffRequest::from_json(body)?;
    let mut errors: Vec<FieldError> = Vec::new();
    if req.check {
        // The options are the same for both: a problem is said once.
        for part in [&req.new, &req.old] {
            for f in super::check::beyond_caps(part, limits) {
                if !errors.contains(&f) {
                    errors.push(f);
                }
            }
        }
    }
    if errors.is_empty() {
        Ok(req)
    } else {
        Err(InputError { errors })
    }
}

/// Two revisions of a design compared (`/api/v1/diffs`): the result and the
/// printable report.
pub struct Diff;

impl JobSpec for Diff {
    type Request = DiffRequest;
    const INFO: KindInfo = KindInfo {
        name: "diff",
        collection: "/api/v1/diffs",
        lane: crate::service::queue::Lane::Check,
        documents: Documents {
            series: false,
            report: true,
        },
        large_result: true,
        csv_refused: &[(
            "rider",
            "rider is for a simulation; a diff's checks ride their population (options.riders)",
        )],
    };

    fn parse(body: &Value, limits: &Limits) -> Result<DiffRequest, InputError> {
        parse_request(body, limits)
    }

    /// Whether both are checked, the options as read (as a check's, the
    /// population spelt out) and the old design as given; the new design
    /// is added by [`crate::service::jobs::JobKind::resolved`].
    fn canonical(req: &DiffRequest, body: &Value) -> String {
        format!(
            "{}\n{:?}\n{}",
            req.check,
            req.new.options,
            body.get("old_design")
                .map(Value::to_string)
                .unwrap_or_default()
        )
    }

    fn run(
        req: DiffRequest,
        _limits: &Limits,
        rides: Rides<'_>,
        obs: &mut dyn Observer,
    ) -> Result<Finished, Failure> {
        let result = diff::run_on(rides, &req, obs).map_err(|e| match e {
            RunError::Input(e) => Failure::Input(e.prefixed("options")),
            RunError::Interrupted => Failure::Interrupted,
        })?;
        let ride_time_s = result.checks.as_ref().map_or(0.0, |(o, n)| {
            o.cases.iter().chain(&n.cases).map(|c| c.ride_time_s).sum()
        });
        Ok(Finished {
            result_json: serde_json::to_string(&result)
                .map_err(|e| Failure::Output(e.to_string()))?,
            series_json: None,
            report_html: Some(html::report(&result)),
            ride_time_s,
        })
    }
}
