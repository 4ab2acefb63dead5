//! What a job computes. A job kind is one type implementing [`JobSpec`]
//! (its name, collection, lane, the documents it stores, its typed request
//! with the request's canonical text, and its run); [`JobKind`] is the handle
//! the engine, the routes, the links and the store pass around, and
//! [`REGISTERED`] the kinds this build serves. Adding a kind is one file
//! implementing [`JobSpec`] and one line in [`REGISTERED`]: its routes
//! (`POST`/`GET` the collection, `GET`/`DELETE` a job, its design, and a
//! series or report route when it stores one), its queue lane, storage,
//! reuse and metrics follow.

use super::Limits;
use crate::input::InputError;
use crate::rides::Rides;
use crate::service::queue::Lane;
use crate::sim::Observer;
use serde_json::Value;

/// What a kind is, for the engine and the routes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KindInfo {
    /// Its name, stored with every job and served as the job's `kind`.
    pub name: &'static str,
    /// The collection path of its jobs (`/api/v1/simulations`).
    pub collection: &'static str,
    /// The queue lane its jobs wait in: [`Lane::Check`] for a job of many
    /// rides (taking turns at the workers ride by ride, capped on those
    /// turns), [`Lane::Ride`] for a single ride (capped on the wall clock).
    pub lane: Lane,
    /// What a done job stores beside its result.
    pub documents: Documents,
    /// Whether a done job's result may be megabytes: served as a large
    /// answer, built in a turn and shared while it is sent.
    pub large_result: bool,
    /// Query parameters of a `text/csv` submission this kind refuses, with
    /// why (the others are read as options).
    pub csv_refused: &'static [(&'static str, &'static str)],
}

/// The documents a done job stores beside its result; each has its route
/// under the job (`{collection}/{id}/series`, `{collection}/{id}/report`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Documents {
    /// The time series (JSON, or CSV by `?format=csv`).
    pub series: bool,
    /// A printable HTML report.
    pub report: bool,
}

/// One job kind: a type with its request and its run.
pub trait JobSpec: Send + Sync + 'static {
    /// The request as read, every default filled in.
    type Request;
    const INFO: KindInfo;
    /// Reads and validates a request body within the service's caps; every
    /// problem with its path from the body (`design.elements[3].bend_radius_m`,
    /// `options.dt_s`).
    fn parse(body: &Value, limits: &Limits) -> Result<Self::Request, InputError>;
    /// The request's canonical text: every value that changes the work, as
    /// read (defaults spelt out), so that two bodies asking for the same work
    /// give the same text. The design is added by [`JobKind::resolved`];
    /// `body` is the request as submitted, for bulk inputs kept as posted.
    fn canonical(req: &Self::Request, body: &Value) -> String;
    /// Runs the request, its rides where `rides` says.
    fn run(
        req: Self::Request,
        limits: &Limits,
        rides: Rides<'_>,
        obs: &mut dyn Observer,
    ) -> Result<Finished, Failure>;
}

/// A [`JobSpec`] with its request type erased, for [`JobKind`].
pub trait Kind: Send + Sync + 'static {
    fn info(&self) -> &'static KindInfo;
    fn canonical(&self, body: &Value, limits: &Limits) -> Result<String, InputError>;
    fn run(
        &self,
        body: &Value,
        limits: &Limits,
        rides: Rides<'_>,
        obs: &mut dyn Observer,
    ) -> Result<Finished, Failure>;
}

impl<S: JobSpec> Kind for S {
    fn info(&self) -> &'static KindInfo {
        &S::INFO
    }

    fn canonical(&self, body: &Value, limits: &Limits) -> Result<String, InputError> {
        Ok(S::canonical(&S::parse(body, limits)?, body))
    }

    fn run(
        &self,
        body: &Value,
        limits: &Limits,
        rides: Rides<'_>,
        obs: &mut dyn Observer,
    ) -> Result<Finished, Failure> {
        let req = S::parse(body, limits).map_err(Failure::Input)?;
        S::run(req, limits, rides, obs)
    }
}

/// A registered job kind (compared by name).
#[derive(Clone, Copy)]
pub struct JobKind(&'static dyn Kind);

impl PartialEq for JobKind {
    fn eq(&self, other: &JobKind) -> bool {
        self.as_str() == other.as_str()
    }
}

impl Eq for JobKind {}

impl std::fmt::Debug for JobKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::fmt::Display for JobKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The kinds this build serves, in the order their routes are listed.
#[cfg(not(test))]
pub const REGISTERED: &[JobKind] = &[
    JobKind::SIMULATION,
    JobKind::CHECK,
    JobKind::COMPARISON,
    JobKind::DIFF,
];
/// The kinds this build serves; the unit tests' build adds a small kind of
/// their own ([`super::echo`]) to show that a kind is one file.
#[cfg(test)]
pub const REGISTERED: &[JobKind] = &[
    JobKind::SIMULATION,
    JobKind::CHECK,
    JobKind::COMPARISON,
    JobKind::DIFF,
    JobKind(&super::echo::Echo),
];

impl JobKind {
    /// One rider down one design (`/api/v1/simulations`).
    pub const SIMULATION: JobKind = JobKind(&super::simulation::Simulation);
    /// The acceptance check over the rider population (`/api/v1/checks`).
    pub const CHECK: JobKind = JobKind(&super::check::Check);
    /// Measured runs against a design (`/api/v1/comparisons`).
    pub const COMPARISON: JobKind = JobKind(&super::comparison::Comparison);
    /// Two revisions of a design compared (`/api/v1/diffs`).
    pub const DIFF: JobKind = JobKind(&super::diff::Diff);
    /// A stored job of a kind this build does not serve (a newer build's, on
    /// a shared database): never claimed (claims are by the registered
    /// kinds' names), not listed under any collection, and refused if run.
    pub const UNKNOWN: JobKind = JobKind(&Unknown);

    pub fn info(self) -> &'static KindInfo {
        self.0.info()
    }

    pub fn as_str(self) -> &'static str {
        self.info().name
    }

    /// The registered kind of this name.
    pub fn parse(s: &str) -> Option<JobKind> {
        REGISTERED.iter().copied().find(|k| k.as_str() == s)
    }

    /// The collection path of the kind's jobs.
    pub fn collection(self) -> &'static str {
        self.info().collection
    }

    /// The queue lane its jobs wait in ([`KindInfo::lane`]).
    pub fn lane(self) -> Lane {
        self.info().lane
    }

    pub fn documents(self) -> Documents {
        self.info().documents
    }

    /// The names of the registered kinds whose jobs wait in `lane`.
    pub fn of_lane(lane: Lane) -> Vec<&'static str> {
        REGISTERED
            .iter()
            .filter(|k| k.lane() == lane)
            .map(|k| k.as_str())
            .collect()
    }

    /// The wall-clock cap of one job of this kind (s): a single ride's on
    /// the wall clock, a job of many rides' on its turns at the workers.
    pub fn wall_time_s(self, limits: &Limits) -> f64 {
        match self.lane() {
            Lane::Ride => limits.job_wall_time_s,
            Lane::Check => limits.check_wall_time_s,
        }
    }

    /// Validates `body` and gives the request with every default filled in:
    /// the design as given (serde_json's map is sorted, so equal designs
    /// print equally) and the kind's canonical text of the rest
    /// ([`JobSpec::canonical`]). Two bodies that ask for the same work give
    /// the same text: `{design}`, `{design, options: {}}` and the defaults
    /// spelt out alike.
    pub fn resolved(self, body: &Value, limits: &Limits) -> Result<String, InputError> {
        let canonical = self.0.canonical(body, limits)?;
        let design = body.get("design").map(Value::to_string).unwrap_or_default();
        Ok(format!("{design}\n{canonical}"))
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
        self.0.run(&body, limits, rides, obs)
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

/// [`JobKind::UNKNOWN`].
struct Unknown;

impl Kind for Unknown {
    fn info(&self) -> &'static KindInfo {
        &KindInfo {
            name: "unknown",
            collection: "/api/v1/jobs",
            lane: Lane::Ride,
            documents: Documents {
                series: false,
                report: false,
            },
            large_result: false,
            csv_refused: &[],
        }
    }

    fn canonical(&self, _body: &Value, _limits: &Limits) -> Result<String, InputError> {
        Err(InputError::one(
            "",
            "a job of a kind this build does not serve",
        ))
    }

    fn run(
        &self,
        _body: &Value,
        _limits: &Limits,
        _rides: Rides<'_>,
        _obs: &mut dyn Observer,
    ) -> Result<Finished, Failure> {
        Err(Failure::Output(
            "the job is of a kind this build does not serve".into(),
        ))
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
        for &k in REGISTERED {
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
        let sim = JobKind::SIMULATION;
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
        let check = JobKind::CHECK;
        assert_ne!(hash(check, &body(design, "")), bare);
        assert_eq!(
            hash(check, &body(design, "")),
            hash(
                check,
                &body(
                    design,
                    r#", "options": {"riders": ["child", "adult", "heavy"]}"#
                )
            )
        );
        // The model's friction grid spelt out is the options' own: the
        // result says where its friction came from.
        assert_ne!(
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
