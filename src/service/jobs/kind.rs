//! What a job computes: the kinds, each with its request parser and runner,
//! the content hash that deduplicates them, and what a run leaves behind.

use super::{Limits, check, comparison, simulation};
use crate::input::InputError;
use crate::rides::Rides;
use crate::service::queue::Lane;
use crate::sim::Observer;
use serde_json::Value;

/// What a job computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobKind {
    /// One rider down one design (`/api/v1/simulations`).
    Simulation,
    /// The acceptance check over the rider population (`/api/v1/checks`).
    Check,
    /// Measured runs against a design (`/api/v1/comparisons`).
    Comparison,
}

impl JobKind {
    pub const ALL: [JobKind; 3] = [JobKind::Simulation, JobKind::Check, JobKind::Comparison];

    pub fn as_str(self) -> &'static str {
        match self {
            JobKind::Simulation => "simulation",
            JobKind::Check => "check",
            JobKind::Comparison => "comparison",
        }
    }

    pub fn parse(s: &str) -> Option<JobKind> {
        JobKind::ALL.into_iter().find(|k| k.as_str() == s)
    }

    /// The collection path of the kind's jobs.
    pub fn collection(self) -> &'static str {
        match self {
            JobKind::Simulation => "/api/v1/simulations",
            JobKind::Check => "/api/v1/checks",
            JobKind::Comparison => "/api/v1/comparisons",
        }
    }

    /// The queue lane its jobs wait in: a check and a comparison (many rides
    /// each, taking turns at the workers ride by ride) on the check threads,
    /// a single ride on the ride threads.
    pub fn lane(self) -> Lane {
        match self {
            JobKind::Simulation => Lane::Ride,
            JobKind::Check | JobKind::Comparison => Lane::Check,
        }
    }

    /// The names of the kinds whose jobs wait in `lane`.
    pub fn of_lane(lane: Lane) -> Vec<&'static str> {
        JobKind::ALL
            .into_iter()
            .filter(|k| k.lane() == lane)
            .map(JobKind::as_str)
            .collect()
    }

    /// The wall-clock cap of one job of this kind (s).
    pub fn wall_time_s(self, limits: &Limits) -> f64 {
        match self {
            JobKind::Simulation => limits.job_wall_time_s,
            JobKind::Check | JobKind::Comparison => limits.check_wall_time_s,
        }
    }

    /// Validates `body` and gives the request with every default filled in:
    /// the design as given and the options as read (every field resolved,
    /// the rider and rule set spelt out). Two bodies that ask for the same
    /// work give the same text: `{design}`, `{design, options: {}}` and the
    /// defaults spelt out alike.
    pub fn resolved(self, body: &Value, limits: &Limits) -> Result<String, InputError> {
        let design = body.get("design").map(Value::to_string).unwrap_or_default();
        let options = match self {
            JobKind::Simulation => {
                format!("{:?}", simulation::parse_request(body, limits)?.options)
            }
            JobKind::Check => format!("{:?}", check::parse_request(body, limits)?.options),
            JobKind::Comparison => {
                let r = comparison::parse_request(body, limits)?;
                format!(
                    "{:?}\n{:?} {:?} {:?} {:?} {} {}\n{}\n{}",
                    r.options,
                    r.filter,
                    r.align,
                    r.tilt,
                    r.calibrate,
                    r.recheck,
                    Value::Object(r.check_options.clone()),
                    body.get("measured")
                        .map(Value::to_string)
                        .unwrap_or_default(),
                    Value::Object(r.options_json.clone())
                )
            }
        };
        Ok(format!("{design}\n{options}"))
    }

    /// Runs a stored request.
    pub fn run(
        self,
        input_json: &str,
        limits: &Limits,
        rides: Rides<'_>,
        obs: &mut dyn Observer,
    ) -> Result<Finished, Failure> {
        let body: Value = serde_json::from_str(input_json)
            .map_err(|e| Failure::Input(InputError::one("", format!("stored input: {e}"))))?;
        match self {
            JobKind::Simulation => simulation::run(&body, limits, obs),
            JobKind::Check => check::run(&body, limits, rides, obs),
            JobKind::Comparison => comparison::run(&body, limits, rides, obs),
        }
    }

    /// The key a stored result is reused by: SHA-256 of this build's model
    /// revision ([`crate::revision`]), the kind and the request resolved
    /// ([`JobKind::resolved`]; serde_json's map is sorted, so equal designs
    /// print equally). The same work asked of the same model may reuse a
    /// stored result however its options were spelt; after a model change
    /// it is computed anew.
    pub fn content_hash(self, resolved: &str) -> String {
        self.content_hash_at(crate::revision::MODEL_REVISION, resolved)
    }

    /// [`JobKind::content_hash`] as the build of model revision `revision`
    /// computes it.
    pub fn content_hash_at(self, revision: u32, resolved: &str) -> String {
        let revision = format!("model revision {revision}");
        crate::hash::sha256_hex_lines(&[
            revision.as_bytes(),
            self.as_str().as_bytes(),
            resolved.as_bytes(),
        ])
    }
}

/// What one finished run leaves, each document as the exact text served.
#[derive(Debug)]
pub struct Finished {
    /// The result: a simulation's summary, verdict and zones, or the whole
    /// check result.
    pub result_json: String,
    /// A simulation's series.
    pub series_json: Option<String>,
    /// A check's printable HTML report.
    pub report_html: Option<String>,
    /// Simulated ride time (s), summed over the rides, for the metrics.
    pub ride_time_s: f64,
}

/// Why a run produced no result.
#[derive(Debug)]
pub enum Failure {
    /// The stored input does not validate (or the options do not fit the design).
    Input(InputError),
    /// The observer stopped the run.
    Interrupted,
    /// The result could not be written as JSON.
    Output(String),
    /// The job's stored input is damaged: it cannot run (the problem says
    /// which job and why).
    Damaged(crate::service::problem::Problem),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_read_back_and_hashes_are_of_the_resolved_request() {
        for k in JobKind::ALL {
            assert_eq!(JobKind::parse(k.as_str()), Some(k));
        }
        assert_eq!(JobKind::parse("other"), None);
        let limits = Limits {
            job_wall_time_s: 120.0,
            check_wall_time_s: 300.0,
            max_sim_time_s: 600.0,
            max_check_rides: 100,
        };
        let design =
            r#"{"start": {"slope_deg": -10}, "elements": [{"type": "straight", "length_m": 20}]}"#;
        let reordered =
            r#"{"elements": [{"length_m": 20, "type": "straight"}], "start": {"slope_deg": -10}}"#;
        let body = |d: &str, o: &str| -> Value {
            serde_json::from_str(&format!(r#"{{"design": {d}{o}}}"#)).unwrap_or_default()
        };
        let hash = |k: JobKind, v: &Value| k.content_hash(&k.resolved(v, &limits).expect("valid"));
        let sim = JobKind::Simulation;
        let bare = hash(sim, &body(design, ""));
        // Absent, empty and spelt-out options, and key order: one request.
        for o in [
            r#", "options": {}"#,
            r#", "options": null"#,
            r#", "options": {"dt_s": 0.002, "rider": "adult", "model": "full", "rule_set": "en1069-1"}"#,
        ] {
            assert_eq!(hash(sim, &body(design, o)), bare, "{o}");
        }
        assert_eq!(hash(sim, &body(reordered, "")), bare);
        assert_ne!(
            hash(sim, &body(design, r#", "options": {"dt_s": 0.001}"#)),
            bare
        );
        let check = JobKind::Check;
        assert_ne!(hash(check, &body(design, "")), bare);
        assert_eq!(
            hash(check, &body(design, "")),
            hash(
                check,
                &body(design, r#", "options": {"friction": [0.04, 0.06, 0.09]}"#)
            )
        );
        assert_eq!(bare.len(), 64);
        // Another model revision keys the same request apart.
        let resolved = sim.resolved(&body(design, ""), &limits).expect("valid");
        assert_eq!(
            sim.content_hash_at(crate::revision::MODEL_REVISION, &resolved),
            bare
        );
        assert_ne!(
            sim.content_hash_at(crate::revision::MODEL_REVISION + 1, &resolved),
            bare
        );
    }
}
