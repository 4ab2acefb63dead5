//! `/api/v1/simulations`: submit, list, read, wait, cancel, and the series as
//! JSON or CSV.

use super::jobdoc::{self, JobDoc, WaitQuery, load, wait_for};
use super::{AppState, blocking};
use crate::service::auth::WriteAccess;
use crate::service::extract::{JsonBody, Query, check_range};
use crate::service::jobs::JobKind;
use crate::service::problem::Problem;
use crate::service::series::Columns;
use crate::service::store::JobStatus;
use axum::Router;
use axum::extract::{Path, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use serde::Deserialize;

/// Most jobs one list answer holds.
pub const MAX_LIST_LIMIT: usize = 200;
/// Jobs in a list answer by default.
pub const DEFAULT_LIST_LIMIT: usize = 20;

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/api/v1/simulations", get(list).post(submit))
        .route("/api/v1/simulations/{id}", get(read).delete(cancel))
        .route("/api/v1/simulations/{id}/series", get(series))
        .route("/api/v1/simulations/{id}/design", get(design))
}

/// The JSON answer with a status and, for a job, its `Location`.
fn job_response(status: StatusCode, doc: &JobDoc) -> Response {
    let mut res = (status, axum::Json(doc)).into_response();
    if let Ok(v) = HeaderValue::from_str(&doc.links.self_) {
        res.headers_mut().insert(header::LOCATION, v);
    }
    res
}

async fn submit(
    State(st): State<AppState>,
    _auth: WriteAccess,
    Query(q): Query<WaitQuery>,
    JsonBody(body): JsonBody,
) -> Result<Response, Problem> {
    if *st.stopping.borrow() {
        return Err(Problem::unavailable("the service is shutting down".into()));
    }
    let wait = q.duration(st.config.max_wait_s)?;
    let jobs = st.jobs.clone();
    let sub = blocking(move || jobs.submit(JobKind::Simulation, &body)).await?;
    let reused = sub.reused;
    let job = match wait {
        Some(w) if !sub.job.status.is_final() => wait_for(&st, &sub.job.id, w).await?,
        _ => sub.job,
    };
    let status = if wait.is_some() && job.status.is_final() {
        StatusCode::OK
    } else {
        StatusCode::ACCEPTED
    };
    let s = st.clone();
    let mut doc = blocking(move || jobdoc::build(&s, job, true)).await?;
    doc.reused = Some(reused);
    Ok(job_response(status, &doc))
}

async fn read(
    State(st): State<AppState>,
    Path(id): Path<String>,
    Query(q): Query<WaitQuery>,
) -> Result<Response, Problem> {
    let wait = q.duration(st.config.max_wait_s)?;
    let job = match wait {
        Some(w) => wait_for(&st, &id, w).await?,
        None => {
            let s = st.clone();
            blocking(move || load(&s, &id)).await?
        }
    };
    let s = st.clone();
    let doc = blocking(move || jobdoc::build(&s, job, true)).await?;
    Ok(job_response(StatusCode::OK, &doc))
}

async fn cancel(
    State(st): State<AppState>,
    _auth: WriteAccess,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let s = st.clone();
    let doc = blocking(move || {
        let job = s.jobs.cancel(&id)?;
        jobdoc::build(&s, job, false)
    })
    .await?;
    Ok(job_response(StatusCode::OK, &doc))
}

/// `GET /api/v1/simulations?limit=N&status=S`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ListQuery {
    limit: Option<usize>,
    status: Option<String>,
}

async fn list(State(st): State<AppState>, Query(q): Query<ListQuery>) -> Result<Response, Problem> {
    let limit = q.limit.unwrap_or(DEFAULT_LIST_LIMIT);
    if limit == 0 || limit > MAX_LIST_LIMIT {
        return Err(Problem::bad_query(format!(
            "limit must be between 1 and {MAX_LIST_LIMIT}, got {limit}"
        )));
    }
    let status = match q.status.as_deref() {
        None => None,
        Some(s) => Some(JobStatus::parse(s).ok_or_else(|| {
            Problem::bad_query(format!(
                "status must be one of queued, running, done, failed, cancelled; got {s}"
            ))
        })?),
    };
    let s = st.clone();
    let docs = blocking(move || {
        let rows = s
            .jobs
            .store()
            .recent(JobKind::Simulation.as_str(), status, limit)?;
        rows.into_iter()
            .map(|r| jobdoc::build(&s, r, false))
            .collect::<Result<Vec<_>, _>>()
    })
    .await?;
    Ok(axum::Json(JobList { jobs: docs, limit }).into_response())
}

/// The answer of the list (openapi.yaml, `JobList`).
#[derive(Debug, serde::Serialize)]
struct JobList {
    jobs: Vec<JobDoc>,
    limit: usize,
}

/// `?format=json|csv&step_m=M`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SeriesQuery {
    format: Option<String>,
    step_m: Option<f64>,
}

async fn series(
    State(st): State<AppState>,
    Path(id): Path<String>,
    Query(q): Query<SeriesQuery>,
) -> Result<Response, Problem> {
    let csv = match q.format.as_deref() {
        None | Some("json") => false,
        Some("csv") => true,
        Some(other) => {
            return Err(Problem::bad_query(format!(
                "format must be json or csv, got {other}"
            )));
        }
    };
    let step_m = q
        .step_m
        .map(|s| check_range("step_m", s, 0.001, 10_000.0))
        .transpose()?;
    let s = st.clone();
    let file = format!("{id}.csv");
    let body = blocking(move || {
        let job = load(&s, &id)?;
        if job.status != JobStatus::Done {
            return Err(Problem::conflict(format!(
                "job {id} is {}; the series exists once it is done",
                job.status.as_str()
            )));
        }
        let text = s
            .jobs
            .store()
            .series(&id)?
            .ok_or_else(|| Problem::internal(&format!("job {id} is done but has no series")))?;
        if !csv && step_m.is_none() {
            return Ok(text);
        }
        let cols = Columns::parse(&text).map_err(|e| Problem::internal(&e))?;
        let cols = match step_m {
            Some(step) => cols.thinned(step),
            None => cols,
        };
        Ok(if csv { cols.to_csv() } else { cols.to_json() })
    })
    .await?;
    let mut res = body.into_response();
    let h = res.headers_mut();
    if csv {
        h.insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("text/csv; charset=utf-8"),
        );
        if let Ok(v) = HeaderValue::from_str(&format!("inline; filename=\"{file}\"")) {
            h.insert(header::CONTENT_DISPOSITION, v);
        }
    } else {
        h.insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        );
    }
    Ok(res)
}

/// The design the job was submitted with, as posted (the review page redraws it).
async fn design(State(st): State<AppState>, Path(id): Path<String>) -> Result<Response, Problem> {
    let s = st.clone();
    let design = blocking(move || {
        load(&s, &id)?;
        let input = s
            .jobs
            .store()
            .input(&id)?
            .ok_or_else(|| Problem::internal(&format!("job {id} has no stored input")))?;
        let mut body: serde_json::Value =
            serde_json::from_str(&input).map_err(|e| Problem::internal(&e))?;
        Ok(body
            .get_mut("design")
            .map(serde_json::Value::take)
            .unwrap_or_default())
    })
    .await?;
    Ok(axum::Json(design).into_response())
}
