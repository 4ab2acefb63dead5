//! The routes of every job kind under its collection (`/api/v1/simulations`,
//! `/api/v1/checks`, ...): submit (a JSON request, or a CAD centreline as
//! `text/csv`), list, read with `?wait`, cancel, the design a job was
//! submitted with, and the documents its kind stores (series, report). The
//! kind reaches the handlers as an extension.

use super::documents;
use super::jobdoc::{self, JobDoc, WaitQuery, load, wait_for};
use super::{AppState, blocking, large_answer};
use crate::geometry::csv;
use crate::service::auth::{Caller, JobId, WriteAccess};
use crate::service::clients::Peer;
use crate::service::extract::{Client, DesignPayload, Params, Query, RawDesignBody, client_id};
use crate::service::fair::ClientId;
use crate::service::jobs::JobKind;
use crate::service::problem::Problem;
use crate::service::store::{JobRow, JobStatus, ListPlace, ListQuery};
use axum::extract::State;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Extension, Router};
use serde::Deserialize;
use serde_json::Value;

/// Most jobs one list answer holds.
pub const MAX_LIST_LIMIT: usize = 200;
/// Jobs in a list answer by default.
pub const DEFAULT_LIST_LIMIT: usize = 20;

/// The routes of `kind`, with the kind in their extensions: the shared ones,
/// and a route for each document it stores.
pub fn router(kind: JobKind) -> Router<AppState> {
    let base = kind.collection();
    let mut r = Router::new()
        .route(base, get(list).post(submit))
        .route(&format!("{base}/{{id}}"), get(read).delete(cancel))
        .route(&format!("{base}/{{id}}/design"), get(design));
    let docs = kind.documents();
    if docs.series {
        r = r.route(&format!("{base}/{{id}}/series"), get(documents::series));
    }
    if docs.report {
        r = r.route(&format!("{base}/{{id}}/report"), get(documents::report));
    }
    r.layer(Extension(kind))
}

/// The JSON answer with a status and, for a job, its `Location`.
fn job_response(status: StatusCode, doc: &JobDoc) -> Response {
    let mut res = (status, axum::Json(doc)).into_response();
    if let Ok(v) = HeaderValue::from_str(&doc.links.self_) {
        res.headers_mut().insert(header::LOCATION, v);
    }
    res
}

/// A job's document with its result, as [`job_response`] answers it. A done
/// check's or comparison's result may be megabytes (a check of 10,000
/// rides): it is a large answer, built in a turn and sent within the
/// answers' budget, and shared by every answer sending it at once, so that
/// a thousand long polls woken by its end hold one copy, not a thousand
/// (they took the service to 4.7 GB before). Any other job's document is
/// small: built at once, never behind large answers.
async fn job_answer(
    st: &AppState,
    client: &ClientId,
    status: StatusCode,
    job: JobRow,
    reused: Option<bool>,
) -> Result<Response, Problem> {
    let location = format!("{}/{}", job.kind.collection(), job.id);
    let large = job.status == JobStatus::Done && job.kind.info().large_result;
    let job_attempts = job.attempts;
    let build = {
        let s = st.clone();
        move || {
            let mut doc = jobdoc::build(&s, job, true)?;
            doc.reused = reused;
            serde_json::to_vec(&doc).map_err(|e| Problem::internal(&e))
        }
    };
    let body = if large {
        // The run it is of too: a job whose damaged result is computed again
        // is another document.
        let key = format!("job {location} {reused:?} run {}", job_attempts);
        large_answer(st, client, key, build).await?
    } else {
        let bytes = blocking(build).await?;
        st.answers.body(client, bytes).await?
    };
    let mut res = (
        status,
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        )],
        body,
    )
        .into_response();
    if let Ok(v) = HeaderValue::from_str(&location) {
        res.headers_mut().insert(header::LOCATION, v);
    }
    Ok(res)
}

/// Query parameters a submission with a `text/csv` body takes beside the
/// CSV design fields: the options a script most often sets (docs/cad.md);
/// a kind may refuse some ([`crate::service::jobs::kind::KindInfo::csv_refused`]).
const CSV_OPTIONS: [&str; 3] = ["model", "rule_set", "rider"];

/// The request a body asks for, with the text to store: a JSON request as
/// posted (its own bytes), or a CSV centreline read by the one CSV reader
/// with the query's design fields and options, as `{"design": ..,
/// "options": ..}` (stored so, as the job's design).
fn request_of(
    kind: JobKind,
    body: DesignPayload,
    q: &Params,
) -> Result<(Value, Option<String>), Problem> {
    let text = match body {
        // JSON parsed from these bytes is UTF-8 throughout.
        DesignPayload::Json(v, raw) => return Ok((v, String::from_utf8(raw.into()).ok())),
        DesignPayload::Csv(text) => text,
    };
    let (_, design) =
        csv::read_design(&text, &q.design_fields()).map_err(Problem::invalid_input)?;
    let mut options = serde_json::Map::new();
    for k in CSV_OPTIONS {
        if let Some(v) = q.text(k) {
            if let Some((_, why)) = kind.info().csv_refused.iter().find(|(name, _)| *name == k) {
                return Err(Problem::bad_query((*why).into()));
            }
            options.insert(k.into(), Value::String(v.into()));
        }
    }
    Ok((
        serde_json::json!({"design": design, "options": options}),
        None,
    ))
}

async fn submit(
    State(st): State<AppState>,
    Extension(kind): Extension<JobKind>,
    _auth: WriteAccess,
    Extension(caller): Extension<Caller>,
    q: Params,
    peer: Option<Extension<Peer>>,
    raw: RawDesignBody,
) -> Result<Response, Problem> {
    if *st.stopping.borrow() {
        return Err(Problem::unavailable("the service is shutting down".into()));
    }
    let mut allowed = vec!["wait"];
    allowed.extend(CSV_OPTIONS);
    q.deny_unknown(&allowed)?;
    if raw.json_bytes().is_some() {
        q.deny_csv_only(&CSV_OPTIONS)?;
    }
    let wait = WaitQuery {
        wait: q.number("wait", 0.0, f64::MAX)?,
    }
    .duration(st.config.max_wait_s)?;
    // Whom the queue is fair to: the client's API key, else its address.
    let client_id = client_id(Some(&caller), peer.as_ref().map(|p| &p.0));
    let client = client_id.to_string();
    // Before the parse: a body this process knows by its bytes gets its
    // job, and a client holding its share of the queue is refused, at the
    // cost of hashing the bytes (a CSV body's request depends on the query
    // too, and is always parsed).
    let known = match raw.json_bytes() {
        Some(bytes) => {
            let (jobs, client, caller) = (st.jobs.clone(), client.clone(), caller.clone());
            blocking(move || jobs.answer_unparsed(kind, &bytes, &client, caller.owner())).await?
        }
        None => None,
    };
    let sub = match known {
        Some(sub) => sub,
        None => {
            let (body, slot) = raw.parse().await?;
            let jobs = st.jobs.clone();
            let sub = blocking(move || {
                let (request, text) = request_of(kind, body, &q)?;
                jobs.submit(kind, &request, text, &client, caller.owner())
            })
            .await?;
            // The body is stored and gone: free its slot before any `?wait`.
            drop(slot);
            sub
        }
    };
    let reused = sub.reused;
    let job = match wait {
        Some(w) if !sub.job.status.is_final() => {
            wait_for(&st, kind, &sub.job.id, w, peer.map(|p| p.0)).await?
        }
        _ => sub.job,
    };
    let status = if wait.is_some() && job.status.is_final() {
        StatusCode::OK
    } else {
        StatusCode::ACCEPTED
    };
    job_answer(&st, &client_id, status, job, Some(reused)).await
}

async fn read(
    State(st): State<AppState>,
    Extension(kind): Extension<JobKind>,
    JobId(id): JobId,
    Query(q): Query<WaitQuery>,
    peer: Option<Extension<Peer>>,
    Client(client): Client,
) -> Result<Response, Problem> {
    let wait = q.duration(st.config.max_wait_s)?;
    let job = match wait {
        Some(w) => wait_for(&st, kind, &id, w, peer.map(|p| p.0)).await?,
        None => {
            let s = st.clone();
            blocking(move || load(&s, kind, &id)).await?
        }
    };
    job_answer(&st, &client, StatusCode::OK, job, None).await
}

async fn cancel(
    State(st): State<AppState>,
    Extension(kind): Extension<JobKind>,
    _auth: WriteAccess,
    JobId(id): JobId,
) -> Result<Response, Problem> {
    let s = st.clone();
    let doc = blocking(move || {
        // A job of another kind is not found here.
        load(&s, kind, &id)?;
        let job = s.jobs.cancel(&id)?;
        jobdoc::build(&s, job, false)
    })
    .await?;
    Ok(job_response(StatusCode::OK, &doc))
}

/// `GET /api/v1/{kind}s`: `limit`, `status`, `design_name`, `design_sha256`,
/// `since`, `until`, `cursor` (openapi.yaml, `ListJobs`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ListParams {
    limit: Option<usize>,
    status: Option<String>,
    design_name: Option<String>,
    design_sha256: Option<String>,
    since: Option<String>,
    until: Option<String>,
    cursor: Option<String>,
}

/// A list's filters as read and checked: exactly the values the store is
/// asked with.
#[derive(Debug, Default)]
struct ListFilters {
    limit: usize,
    status: Option<JobStatus>,
    design_name: Option<String>,
    design_sha256: Option<String>,
    since_ms: Option<i64>,
    until_ms: Option<i64>,
    after: Option<ListPlace>,
}

/// Longest `design_name` a list filters by (a design's name is at most this
/// long too, or it names no job).
const MAX_NAME_FILTER: usize = 1000;

impl ListParams {
    fn read(self) -> Result<ListFilters, Problem> {
        let limit = self.limit.unwrap_or(DEFAULT_LIST_LIMIT);
        if limit == 0 || limit > MAX_LIST_LIMIT {
            return Err(Problem::bad_query(format!(
                "limit must be between 1 and {MAX_LIST_LIMIT}, got {limit}"
            )));
        }
        let status = match self.status.as_deref() {
            None => None,
            Some(s) => Some(JobStatus::parse(s).ok_or_else(|| {
                Problem::bad_query(format!(
                    "status must be one of queued, running, done, failed, cancelled; got {s}"
                ))
            })?),
        };
        if let Some(n) = &self.design_name
            && (n.is_empty() || n.chars().count() > MAX_NAME_FILTER)
        {
            return Err(Problem::bad_query(format!(
                "design_name must be 1 to {MAX_NAME_FILTER} characters, got {}",
                n.chars().count()
            )));
        }
        let design_sha256 = match self.design_sha256 {
            None => None,
            Some(h) if h.len() == 64 && h.bytes().all(|b| b.is_ascii_hexdigit()) => {
                Some(h.to_ascii_lowercase())
            }
            Some(h) => {
                return Err(Problem::bad_query(format!(
                    "design_sha256 must be a SHA-256 in hex (64 digits 0-9, a-f), got {:?}",
                    clip(&h)
                )));
            }
        };
        let since_ms = self
            .since
            .as_deref()
            .map(|t| time_of("since", t))
            .transpose()?;
        let until_ms = self
            .until
            .as_deref()
            .map(|t| time_of("until", t))
            .transpose()?;
        if let (Some(a), Some(b)) = (since_ms, until_ms)
            && a >= b
        {
            return Err(Problem::bad_query(format!(
                "since ({a} ms) must be before until ({b} ms): the list would be empty"
            )));
        }
        let after = self.cursor.as_deref().map(read_cursor).transpose()?;
        Ok(ListFilters {
            limit,
            status,
            design_name: self.design_name,
            design_sha256,
            since_ms,
            until_ms,
            after,
        })
    }
}

/// At most 80 characters of a refused value, to quote it.
fn clip(v: &str) -> String {
    v.chars().take(80).collect()
}

/// A list's time bound: milliseconds since the Unix epoch, or an RFC 3339
/// time with its offset.
fn time_of(name: &str, text: &str) -> Result<i64, Problem> {
    let t = text.trim();
    if !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit()) {
        return t.parse::<i64>().map_err(|_| {
            Problem::bad_query(format!(
                "{name} is beyond any time a job can have: {}",
                clip(t)
            ))
        });
    }
    crate::time::parse_rfc3339_ms(t).map_err(|why| {
        Problem::bad_query(format!(
            "{name} must be milliseconds since 1970 or an RFC 3339 time; {:?} {why}",
            clip(t)
        ))
    })
}

/// The cursor of the page after `place`: opaque to clients, who pass it
/// back as they got it.
fn cursor_of(place: ListPlace) -> String {
    format!("{}.{}", place.created_unix_ms, place.seq)
}

/// The place a cursor of [`cursor_of`] names, or a 400.
fn read_cursor(text: &str) -> Result<ListPlace, Problem> {
    let bad = || {
        Problem::bad_query(format!(
            "cursor {:?} is not one this service gave: pass a list's next_cursor as it is",
            clip(text)
        ))
    };
    let (ms, seq) = text.split_once('.').ok_or_else(bad)?;
    let number = |t: &str| {
        (!t.is_empty() && t.bytes().all(|b| b.is_ascii_digit()))
            .then(|| t.parse::<i64>().ok())
            .flatten()
            .ok_or_else(bad)
    };
    Ok(ListPlace {
        created_unix_ms: number(ms)?,
        seq: number(seq)?,
    })
}

/// `text` percent-encoded for a query string (RFC 3986: all but the
/// unreserved characters).
fn query_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

impl ListFilters {
    /// The list's own address with `cursor` for the next page: every filter
    /// as it was read.
    fn next_link(&self, base: &str, cursor: &str) -> String {
        let mut q = vec![format!("limit={}", self.limit)];
        if let Some(s) = self.status {
            q.push(format!("status={}", s.as_str()));
        }
        if let Some(n) = &self.design_name {
            q.push(format!("design_name={}", query_escape(n)));
        }
        if let Some(h) = &self.design_sha256 {
            q.push(format!("design_sha256={h}"));
        }
        if let Some(t) = self.since_ms {
            q.push(format!("since={t}"));
        }
        if let Some(t) = self.until_ms {
            q.push(format!("until={t}"));
        }
        q.push(format!("cursor={}", query_escape(cursor)));
        format!("{base}?{}", q.join("&"))
    }
}

/// A client key's list holds its own jobs only (auth.rs).
async fn list(
    State(st): State<AppState>,
    Extension(kind): Extension<JobKind>,
    Extension(caller): Extension<Caller>,
    Query(q): Query<ListParams>,
) -> Result<Response, Problem> {
    let f = q.read()?;
    let s = st.clone();
    let (docs, next, f) = blocking(move || {
        let query = ListQuery {
            kind,
            status: f.status,
            owner: caller.only_own(),
            design_name: f.design_name.as_deref(),
            design_sha256: f.design_sha256.as_deref(),
            since_ms: f.since_ms,
            until_ms: f.until_ms,
            after: f.after,
            limit: f.limit,
        };
        let (rows, next) = s.jobs.list(&query)?;
        let docs = rows
            .into_iter()
            .map(|r| jobdoc::build(&s, r, false))
            .collect::<Result<Vec<_>, _>>()?;
        Ok::<_, Problem>((docs, next, f))
    })
    .await?;
    let next_cursor = next.map(cursor_of);
    let next = next_cursor
        .as_deref()
        .map(|c| f.next_link(kind.collection(), c));
    Ok(axum::Json(JobList {
        jobs: docs,
        limit: f.limit,
        next_cursor,
        links: ListLinks { next },
    })
    .into_response())
}

/// The answer of the list (openapi.yaml, `JobList`).
#[derive(Debug, serde::Serialize)]
struct JobList {
    jobs: Vec<JobDoc>,
    limit: usize,
    /// The `cursor` of the next page; null on the last.
    next_cursor: Option<String>,
    links: ListLinks,
}

/// Where the next page is.
#[derive(Debug, serde::Serialize)]
struct ListLinks {
    /// This list's address with every filter and the next page's cursor;
    /// null on the last page.
    next: Option<String>,
}

/// The design the job was submitted with: its bytes as posted (the review
/// page redraws it, and keeps the text a user wrote), or with
/// `?resolved=true` the resolved design whose hash a check reports as
/// `design_sha256.resolved` (the axis and sections the rides ran on).
/// The `design` member of a stored input, its bytes as stored; or, with
/// `resolved`, the resolved design as JSON.
fn submitted_design(input: &str, resolved: bool) -> Result<Vec<u8>, Problem> {
    #[derive(serde::Deserialize)]
    struct Stored<'a> {
        #[serde(borrow)]
        design: Option<&'a serde_json::value::RawValue>,
    }
    let stored: Stored<'_> = serde_json::from_str(input).map_err(|e| Problem::internal(&e))?;
    let raw = stored.design.map_or("null", |d| d.get());
    if !resolved {
        return Ok(raw.as_bytes().to_vec());
    }
    let value: serde_json::Value = serde_json::from_str(raw).map_err(|e| Problem::internal(&e))?;
    let design = crate::geometry::Design::from_json(&value).map_err(Problem::invalid_input)?;
    serde_json::to_vec(&crate::check::identity::resolved(&design))
        .map_err(|e| Problem::internal(&e))
}

async fn design(
    State(st): State<AppState>,
    Extension(kind): Extension<JobKind>,
    JobId(id): JobId,
    q: Params,
    Client(client): Client,
) -> Result<Response, Problem> {
    q.deny_unknown(&["resolved"])?;
    let resolved = match q.text("resolved") {
        None | Some("false") => false,
        Some("true") => true,
        Some(other) => {
            return Err(Problem::bad_query(format!(
                "resolved must be true or false, got {other:?}"
            )));
        }
    };
    let s = st.clone();
    let lookup = id.clone();
    blocking(move || load(&s, kind, &lookup).map(drop)).await?;
    // The input never changes: one document per job and form.
    let key = format!("design {} {id} {resolved}", kind.as_str());
    let s = st.clone();
    let read = move || {
        let input = s
            .jobs
            .store()
            .input(&id)?
            .ok_or_else(|| Problem::internal(&format!("job {id} has no stored input")))?;
        submitted_design(&input, resolved)
    };
    // Up to the body limit: a large answer, shared while it is sent.
    let body = large_answer(&st, &client, key, read).await?;
    Ok((
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        )],
        body,
    )
        .into_response())
}
