//! The job document every job route answers with, and `?wait=S`: holding a
//! request until the job ends, for at most the configured cap.

use super::{AppState, blocking};
use crate::ride::round_to;
use crate::service::clients::{Held, Peer};
use crate::service::extract::check_range;
use crate::service::jobs::JobKind;
use crate::service::problem::Problem;
use crate::service::store::{JobRow, JobStatus, Store};
use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;
use std::time::Duration;
use tokio::sync::broadcast;

/// `GET /api/v1/simulations/{id}`, `GET /api/v1/checks/{id}` and friends
/// (openapi.yaml, `Job` and `CheckJob`).
#[derive(Debug, Serialize)]
pub struct JobDoc {
    pub id: String,
    pub kind: &'static str,
    /// The name of the design submitted (`unnamed design` when it gives none).
    pub design_name: String,
    /// SHA-256 of the submitted `design` as canonical JSON (keys sorted, no
    /// spaces): its result's `design.sha256`, what lists filter by. Null for
    /// a job stored without one (an input that no longer parses).
    pub design_sha256: Option<String>,
    /// `queued`, `running`, `done`, `failed` or `cancelled`.
    pub status: &'static str,
    /// 0..1: the fraction of the chute covered (a simulation) or of the
    /// rides done (a check).
    pub progress: f64,
    pub created_unix_ms: i64,
    pub started_unix_ms: Option<i64>,
    pub finished_unix_ms: Option<i64>,
    /// Runs started (a restart runs an unfinished job again).
    pub attempts: i64,
    /// On a submission: true when an identical earlier job was returned.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reused: Option<bool>,
    /// Once done: a simulation's summary, verdict and danger zones, or the
    /// check result, exactly as stored.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub result: Option<Box<RawValue>>,
    /// Once failed: a problem document saying why.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<Box<RawValue>>,
    pub links: Links,
}

/// Where to read more about a job.
#[derive(Debug, Serialize)]
pub struct Links {
    #[serde(rename = "self")]
    pub self_: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub series: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub series_csv: Option<String>,
    /// A done job's HTML report (a check's, a comparison's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub report: Option<String>,
}

fn raw(text: Option<String>) -> Option<Box<RawValue>> {
    text.and_then(|t| RawValue::from_string(t).ok())
}

/// The document of a stored job; reads the result when `with_result` and done.
/// Blocking.
pub fn build(st: &AppState, job: JobRow, with_result: bool) -> Result<JobDoc, Problem> {
    let base = format!("{}/{}", job.kind.collection(), job.id);
    let done = job.status == JobStatus::Done;
    let docs = job.kind.documents();
    let (sim, check) = (done && docs.series, done && docs.report);
    let result = if with_result && done {
        raw(st.jobs.document(&job.id, Store::result)?)
    } else {
        None
    };
    let design = st.jobs.store().design_key(&job.id)?;
    Ok(JobDoc {
        design_name: design
            .name
            .unwrap_or_else(|| crate::geometry::design::UNNAMED.to_string()),
        design_sha256: design.sha256,
        progress: round_to(st.jobs.progress(&job), 1e4).unwrap_or(0.0),
        id: job.id,
        kind: job.kind.as_str(),
        status: job.status.as_str(),
        created_unix_ms: job.created_unix_ms,
        started_unix_ms: job.started_unix_ms,
        finished_unix_ms: job.finished_unix_ms,
        attempts: job.attempts,
        reused: None,
        result,
        error: raw(job.error_json),
        links: Links {
            series: sim.then(|| format!("{base}/series")),
            series_csv: sim.then(|| format!("{base}/series?format=csv")),
            report: check.then(|| format!("{base}/report")),
            self_: base,
        },
    })
}

/// `?wait=S`: seconds to hold the answer until the job ends (capped).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaitQuery {
    pub wait: Option<f64>,
}

impl WaitQuery {
    /// The wait asked for, checked and cut to the cap.
    pub fn duration(&self, max_wait_s: f64) -> Result<Option<Duration>, Problem> {
        match self.wait {
            None => Ok(None),
            Some(w) => {
                let w = check_range("wait", w, 0.0, f64::MAX)?;
                Ok(Some(Duration::from_secs_f64(w.min(max_wait_s))))
            }
        }
    }
}

/// Loads a job of `kind`, 404 when there is none with that id (a job of the
/// other kind is not found either). Blocking.
pub fn load(st: &AppState, kind: JobKind, id: &str) -> Result<JobRow, Problem> {
    st.jobs
        .get(id)?
        .filter(|j| j.kind == kind)
        .ok_or_else(|| Problem::not_found(format!("no {} job with id {id}", kind.as_str())))
}

/// Loads a done job of `kind`; 409 naming `what` while it is not done. Blocking.
pub fn load_done(st: &AppState, kind: JobKind, id: &str, what: &str) -> Result<JobRow, Problem> {
    let job = load(st, kind, id)?;
    if job.status != JobStatus::Done {
        return Err(Problem::conflict(format!(
            "job {id} is {}; {what} exists once it is done",
            job.status.as_str()
        )));
    }
    Ok(job)
}

/// The job once it has ended, or as it is when `wait` runs out or the
/// service starts stopping. A client address already holding its share of
/// long polls (`--max-waiters-per-addr`) gets the job as it is, at once.
pub async fn wait_for(
    st: &AppState,
    kind: JobKind,
    id: &str,
    wait: Duration,
    peer: Option<Peer>,
) -> Result<JobRow, Problem> {
    let _slot = match peer {
        Some(Peer(ip)) => match st.clients.take(ip, Held::Waiter) {
            Some(slot) => Some(slot),
            None => {
                tracing::debug!(%ip, "?wait answered at once: the address holds its share");
                let (s, i) = (st.clone(), id.to_string());
                return blocking(move || load(&s, kind, &i)).await;
            }
        },
        None => None,
    };
    let deadline = tokio::time::Instant::now() + wait;
    // Listen before reading, so that an end between the two is not missed.
    let mut ended = st.jobs.subscribe();
    let mut stopping = st.stopping.clone();
    loop {
        let (s, i) = (st.clone(), id.to_string());
        let job = blocking(move || load(&s, kind, &i)).await?;
        if job.status.is_final() || *stopping.borrow() {
            return Ok(job);
        }
        // Until this job ends (or the listener lagged and must re-read).
        loop {
            tokio::select! {
                r = ended.recv() => match r {
                    Ok(e) if e == id => break,
                    Ok(_) => continue,
                    Err(broadcast::error::RecvError::Lagged(_)) => break,
                    Err(broadcast::error::RecvError::Closed) => return Ok(job),
                },
                _ = stopping.changed() => return Ok(job),
                _ = tokio::time::sleep_until(deadline) => return Ok(job),
            }
        }
    }
}
