//! Extractors whose every rejection is one of our problems: a JSON body
//! (content type, size limit, read deadline, syntax), path segments and query
//! parameters.

use super::fair::{ClientId, Fair, FairPermit};
use super::problem::Problem;
use crate::geometry::csv::DESIGN_FIELDS;
use crate::input::InputError;
use axum::body::Bytes;
use axum::extract::{FromRequest, FromRequestParts, Request};
use axum::http::{header, request::Parts};
use serde::de::DeserializeOwned;
use serde_json::Value;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

/// A request body that is `application/json` (or `+json`), within the body
/// limit, read within the deadline, and syntactically JSON. What it means is
/// checked by the handler. The permit is one of the body slots
/// ([`BodyPolicy::slots`]); the handler holds it until it is done with the value.
pub struct JsonBody(pub Value, pub BodySlot);

/// One of the body slots, held while a body's value is in use. A large body
/// (its parsed value many times its bytes) hands its freed memory back to
/// the system when the slot is let go: glibc would keep it in its arenas,
/// and a flood of large designs would leave the service hundreds of MiB
/// above its floor.
pub struct BodySlot {
    _permit: FairPermit,
    bytes: usize,
}

/// Bodies below this size are small (bytes): they take a parse slot before
/// any large body waiting, and large bodies leave one slot to them. A
/// design of elements or a CAD export of a few thousand points is small; a
/// dense export of a hundred thousand points is large.
pub const SMALL_BODY_BYTES: usize = 256 * 1024;

/// Whom a request's fair shares (parse slots, answers) belong to: its API
/// key, else its connection's address.
pub fn client_of(ext: &axum::http::Extensions) -> ClientId {
    use crate::service::auth::Caller;
    use crate::service::clients::Peer;
    client_id(ext.get::<Caller>(), ext.get::<Peer>())
}

/// [`client_of`] from the caller and the peer address.
pub fn client_id(
    caller: Option<&crate::service::auth::Caller>,
    peer: Option<&crate::service::clients::Peer>,
) -> ClientId {
    match caller.and_then(|c| c.owner()) {
        Some(key) => Arc::from(format!("key {key}")),
        None => peer.map_or_else(|| Arc::from("(unknown)"), |p| Arc::from(p.0.to_string())),
    }
}

/// [`client_of`] as an extractor.
pub struct Client(pub ClientId);

impl<S: Send + Sync> FromRequestParts<S> for Client {
    type Rejection = std::convert::Infallible;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, Self::Rejection> {
        Ok(Client(client_of(&parts.extensions)))
    }
}

/// Bodies from this size on give memory back when done (bytes).
const BODY_TRIM_AT: usize = 1024 * 1024;

impl Drop for BodySlot {
    fn drop(&mut self) {
        if self.bytes >= BODY_TRIM_AT {
            crate::service::answer::give_back_memory_soon();
        }
    }
}

/// Whether a `Content-Type` names JSON: `application/json` or `application/*+json`,
/// with any parameters (`; charset=utf-8`).
pub fn is_json_content_type(ct: &str) -> bool {
    let essence = ct
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase();
    essence == "application/json"
        || (essence.starts_with("application/") && essence.ends_with("+json"))
}

/// Whether a `Content-Type` names CSV text we can read: `text/csv`, in UTF-8
/// (no `charset`, or `charset=utf-8`). `Err` names a charset we do not read.
pub fn is_csv_content_type(ct: &str) -> Result<bool, String> {
    let mut parts = ct.split(';');
    let essence = parts.next().unwrap_or("").trim().to_ascii_lowercase();
    if essence != "text/csv" {
        return Ok(false);
    }
    for p in parts {
        if let Some((k, v)) = p.split_once('=')
            && k.trim().eq_ignore_ascii_case("charset")
        {
            let v = v.trim().trim_matches('"').to_ascii_lowercase();
            if v != "utf-8" && v != "utf8" && v != "us-ascii" {
                return Err(format!("text/csv must be UTF-8, got charset={v}"));
            }
        }
    }
    Ok(true)
}

/// The request's `Content-Type`, if any (`(not text)` when it is not text).
fn content_type(req: &Request) -> Option<String> {
    req.headers()
        .get(header::CONTENT_TYPE)
        .map(|v| v.to_str().unwrap_or("(not text)").to_string())
}

/// Reads the whole body under the [`BodyPolicy`]: first the bytes, within
/// the limit, the deadline and the minimum rate, their memory counted in the
/// budget of bodies in flight; then a body slot for parsing (waited for at
/// most the read timeout), shared fairly: small bodies first, clients in
/// turn (`fair.rs`). A slow sender therefore holds no slot: slots go only to
/// bodies that have arrived.
async fn read_body<S: Send + Sync>(req: Request, _state: &S) -> Result<(Bytes, BodySlot), Problem> {
    let (bytes, policy, client) = read_bytes(req).await?;
    let slot = parse_slot(&policy, &client, bytes.len()).await?;
    Ok((bytes, slot))
}

/// The first half of [`read_body`]: the bytes, within the limit, the
/// deadline and the minimum rate, with the policy and the client they were
/// read under. No body slot is held yet.
async fn read_bytes(req: Request) -> Result<(Bytes, BodyPolicy, ClientId), Problem> {
    let policy = req
        .extensions()
        .get::<BodyPolicy>()
        .cloned()
        .unwrap_or_default();
    let limit = policy.limit_bytes;
    let declared = req
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    if declared.is_some_and(|n| n > limit as u64) {
        return Err(Problem::payload_too_large(limit));
    }
    let client = client_of(req.extensions());
    let (bytes, _budget) = receive(req.into_body(), &policy).await?;
    Ok((bytes, policy, client))
}

/// The second half of [`read_body`]: a body slot for parsing `len` bytes
/// (waited for at most the read timeout), shared fairly: small bodies first,
/// clients in turn (`fair.rs`).
async fn parse_slot(
    policy: &BodyPolicy,
    client: &ClientId,
    len: usize,
) -> Result<BodySlot, Problem> {
    let large = len >= SMALL_BODY_BYTES;
    let permit = policy
        .slots
        .acquire(client, 1, large, policy.read_timeout)
        .await
        .map_err(|_| {
            Problem::unavailable(format!(
                "{} request bodies are being parsed already (max_parallel_bodies); \
                 none finished within {} s",
                policy.parallel,
                policy.read_timeout.as_secs_f64()
            ))
        })?;
    Ok(BodySlot {
        _permit: permit,
        bytes: len,
    })
}

/// How long a body may take before its rate is judged (s): a slow start
/// (TCP slow start, a client still preparing) is not a slow body.
const RATE_GRACE_S: f64 = 2.0;

/// The body's bytes, received by frame: refused past the limit (413), past
/// the deadline or below the minimum rate once the grace is over (408), and
/// when the bodies in flight already hold the budget (503). Returns the
/// budget the bytes hold, released when the caller is done with them.
async fn receive(
    body: axum::body::Body,
    policy: &BodyPolicy,
) -> Result<(Bytes, Option<OwnedSemaphorePermit>), Problem> {
    use http_body_util::BodyExt;
    let start = tokio::time::Instant::now();
    let deadline = start + policy.read_timeout;
    let mut body = body;
    let mut buf: Vec<u8> = Vec::new();
    let mut held: Option<OwnedSemaphorePermit> = None;
    loop {
        // Wake at least every quarter second to judge the rate.
        let tick = (tokio::time::Instant::now() + Duration::from_millis(250)).min(deadline);
        let frame = match tokio::time::timeout_at(tick, body.frame()).await {
            Ok(None) => break,
            Ok(Some(Ok(f))) => Some(f),
            Ok(Some(Err(e))) => {
                return Err(Problem::malformed_json(format!(
                    "cannot read the body: {e}"
                )));
            }
            Err(_) => None,
        };
        if let Some(data) = frame.and_then(|f| f.into_data().ok()) {
            if buf.len() + data.len() > policy.limit_bytes {
                return Err(Problem::payload_too_large(policy.limit_bytes));
            }
            let kib = (buf.len() + data.len()).div_ceil(1024) - buf.len().div_ceil(1024);
            if kib > 0 {
                let more = tokio::time::timeout_at(
                    deadline,
                    policy.budget.clone().acquire_many_owned(kib as u32),
                )
                .await
                .ok()
                .and_then(Result::ok)
                .ok_or_else(|| {
                    Problem::unavailable(format!(
                        "request bodies in flight hold {} MiB already, the most the service \
                         keeps; try again",
                        policy.budget_kib / 1024
                    ))
                })?;
                match &mut held {
                    Some(h) => h.merge(more),
                    None => held = Some(more),
                }
            }
            buf.extend_from_slice(&data);
        }
        let now = tokio::time::Instant::now();
        if now >= deadline {
            return Err(Problem::request_timeout(policy.read_timeout.as_secs_f64()));
        }
        let elapsed = (now - start).as_secs_f64();
        if policy.min_rate_bps > 0.0
            && elapsed > RATE_GRACE_S
            && (buf.len() as f64) < policy.min_rate_bps * elapsed
        {
            return Err(Problem::body_too_slow(
                buf.len() as f64 / elapsed,
                policy.min_rate_bps,
            ));
        }
    }
    Ok((Bytes::from(buf), held))
}

/// Parses a JSON body off the async threads (8 MiB take tens of milliseconds).
async fn parse_json(bytes: Bytes) -> Result<Value, Problem> {
    if bytes.is_empty() {
        return Err(Problem::malformed_json("the body is empty".into()));
    }
    tokio::task::spawn_blocking(move || serde_json::from_slice::<Value>(&bytes))
        .await
        .map_err(|e| Problem::internal(&e))?
        .map_err(|e| Problem::malformed_json(format!("not valid JSON: {e}")))
}

impl<S: Send + Sync> FromRequest<S> for JsonBody {
    type Rejection = Problem;

    async fn from_request(req: Request, state: &S) -> Result<Self, Problem> {
        match content_type(&req).as_deref() {
            Some(c) if is_json_content_type(c) => {}
            other => return Err(Problem::unsupported_media_type(other)),
        }
        let (bytes, permit) = read_body(req, state).await?;
        Ok(JsonBody(parse_json(bytes).await?, permit))
    }
}

/// What a design body holds: JSON, or a CAD centreline as CSV text.
pub enum DesignPayload {
    /// The body parsed, and its bytes as sent (kept so that a job's design
    /// is answered as it was submitted, keys in the submitter's order).
    Json(Value, Bytes),
    /// The CSV text, checked to be UTF-8.
    Csv(String),
}

/// A body that is JSON (as [`JsonBody`] reads it) or `text/csv` in UTF-8,
/// under the same body limit, deadline and body slots. CSV that is not UTF-8
/// is invalid input naming the line of the first bad byte.
pub struct JsonOrCsvBody(pub DesignPayload, pub BodySlot);

impl<S: Send + Sync> FromRequest<S> for JsonOrCsvBody {
    type Rejection = Problem;

    async fn from_request(req: Request, state: &S) -> Result<Self, Problem> {
        let (payload, slot) = RawDesignBody::from_request(req, state)
            .await?
            .parse()
            .await?;
        Ok(JsonOrCsvBody(payload, slot))
    }
}

/// A [`JsonOrCsvBody`] whose bytes have arrived but are not parsed yet, and
/// that holds no body slot: a handler may answer from the bytes alone (a
/// resubmission it knows, a client past its share) before it pays for the
/// parse with [`RawDesignBody::parse`].
pub struct RawDesignBody {
    bytes: Bytes,
    csv: bool,
    policy: BodyPolicy,
    client: ClientId,
}

impl RawDesignBody {
    /// The body's bytes when it is JSON (`None` for CSV text).
    pub fn json_bytes(&self) -> Option<Bytes> {
        (!self.csv).then(|| self.bytes.clone())
    }

    /// Takes a body slot and parses: JSON syntax, or CSV text checked to be
    /// UTF-8.
    pub async fn parse(self) -> Result<(DesignPayload, BodySlot), Problem> {
        let slot = parse_slot(&self.policy, &self.client, self.bytes.len()).await?;
        let bytes = self.bytes;
        if !self.csv {
            let value = parse_json(bytes.clone()).await?;
            return Ok((DesignPayload::Json(value, bytes), slot));
        }
        match String::from_utf8(bytes.into()) {
            Ok(text) => Ok((DesignPayload::Csv(text), slot)),
            Err(e) => {
                let at = e.utf8_error().valid_up_to();
                let bytes = e.as_bytes();
                let line = 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
                Err(Problem::invalid_input(InputError::one(
                    format!("csv line {line}"),
                    format!("is not UTF-8 text (a bad byte at offset {at} of the body)"),
                )))
            }
        }
    }
}

impl<S: Send + Sync> FromRequest<S> for RawDesignBody {
    type Rejection = Problem;

    async fn from_request(req: Request, _state: &S) -> Result<Self, Problem> {
        const ACCEPTED: &str = "application/json or text/csv";
        let ct = content_type(&req);
        let csv = match ct.as_deref() {
            Some(c) if is_json_content_type(c) => false,
            Some(c) => match is_csv_content_type(c) {
                Ok(true) => true,
                Ok(false) => return Err(Problem::unsupported_media_type_of(Some(c), ACCEPTED)),
                Err(why) => return Err(Problem::unsupported_media_type_detail(why)),
            },
            None => return Err(Problem::unsupported_media_type_of(None, ACCEPTED)),
        };
        let (bytes, policy, client) = read_bytes(req).await?;
        Ok(RawDesignBody {
            bytes,
            csv,
            policy,
            client,
        })
    }
}

/// How request bodies are read, put in the request extensions by the router.
#[derive(Debug, Clone)]
pub struct BodyPolicy {
    /// The body limit (bytes), so that a 413 can name it.
    pub limit_bytes: usize,
    /// Time to wait for a slot, and then to receive the whole body.
    pub read_timeout: Duration,
    /// Bodies read and parsed at once (each up to the limit and its parsed
    /// JSON), shared fairly between clients; large bodies hold all but one.
    pub slots: Arc<Fair>,
    /// The number of slots, for messages.
    pub parallel: usize,
    /// The least a body must arrive at (bytes/s) after a grace of 2 s; 0 = any.
    pub min_rate_bps: f64,
    /// The bytes of bodies still arriving, in KiB permits: bounds their memory.
    pub budget: Arc<Semaphore>,
    pub budget_kib: usize,
}

impl BodyPolicy {
    /// The budget of bodies in flight is four times what the parse slots
    /// may hold (`parallel` bodies at the limit), at least 64 MiB, at most
    /// what a semaphore counts.
    pub fn new(
        limit_bytes: usize,
        read_timeout_s: f64,
        parallel: usize,
        min_rate_bps: f64,
    ) -> BodyPolicy {
        let budget_kib = (limit_bytes.saturating_mul(parallel).saturating_mul(4) / 1024)
            .clamp(64 * 1024, Semaphore::MAX_PERMITS.min(u32::MAX as usize));
        BodyPolicy {
            limit_bytes,
            read_timeout: Duration::from_secs_f64(read_timeout_s),
            slots: Fair::new(
                parallel as u64,
                parallel as u64,
                parallel.saturating_sub(1).max(1) as u64,
            ),
            parallel,
            min_rate_bps,
            budget: Arc::new(Semaphore::new(budget_kib)),
            budget_kib,
        }
    }
}

impl Default for BodyPolicy {
    fn default() -> Self {
        BodyPolicy::new(
            super::config::DEFAULT_MAX_BODY_BYTES,
            super::config::DEFAULT_BODY_READ_TIMEOUT_S,
            super::config::DEFAULT_MAX_PARALLEL_BODIES,
            super::config::DEFAULT_MIN_BODY_RATE_BPS,
        )
    }
}

/// A path segment (`{id}`, `{name}`); one that is not UTF-8 text is a 404
/// problem, like any other unknown id.
pub struct Segment(pub String);

impl<S: Send + Sync> FromRequestParts<S> for Segment {
    type Rejection = Problem;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Problem> {
        axum::extract::Path::<String>::from_request_parts(parts, state)
            .await
            .map(|p| Segment(p.0))
            .map_err(|_| Problem::not_found("no such id: the path is not valid text".into()))
    }
}

/// Query parameters; unknown ones and bad values are a 400 problem.
pub struct Query<T>(pub T);

impl<T: DeserializeOwned, S: Send + Sync> FromRequestParts<S> for Query<T> {
    type Rejection = Problem;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, Problem> {
        axum::extract::Query::<T>::try_from_uri(&parts.uri)
            .map(|q| Query(q.0))
            .map_err(|e| Problem::bad_query(e.body_text()))
    }
}

/// Query parameters as text by name, for routes whose parameters depend on
/// the body: a CSV design takes its design fields ([`DESIGN_FIELDS`]) here.
/// Unknown and repeated names are a 400 problem.
pub struct Params(pub std::collections::BTreeMap<String, String>);

impl<S: Send + Sync> FromRequestParts<S> for Params {
    type Rejection = Problem;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, Problem> {
        let pairs = axum::extract::Query::<Vec<(String, String)>>::try_from_uri(&parts.uri)
            .map_err(|e| Problem::bad_query(e.body_text()))?;
        let mut map = std::collections::BTreeMap::new();
        for (k, v) in pairs.0 {
            if map.insert(k.clone(), v).is_some() {
                return Err(Problem::bad_query(format!("{k} is given twice")));
            }
        }
        Ok(Params(map))
    }
}

impl Params {
    /// A 400 naming the first parameter not in `allowed` or the CSV design fields.
    pub fn deny_unknown(&self, allowed: &[&str]) -> Result<(), Problem> {
        let known = |k: &str| allowed.contains(&k) || DESIGN_FIELDS.iter().any(|(f, _)| *f == k);
        match self.0.keys().find(|k| !known(k)) {
            None => Ok(()),
            Some(k) => {
                let mut all: Vec<&str> = allowed.to_vec();
                all.extend(DESIGN_FIELDS.iter().map(|(f, _)| *f));
                Err(Problem::bad_query(format!(
                    "unknown query parameter {k}; expected one of: {}",
                    all.join(", ")
                )))
            }
        }
    }

    /// A number parameter: finite and within `[min, max]`, or a 400.
    pub fn number(&self, name: &str, min: f64, max: f64) -> Result<Option<f64>, Problem> {
        let Some(raw) = self.0.get(name) else {
            return Ok(None);
        };
        let x = raw
            .trim()
            .parse::<f64>()
            .map_err(|_| Problem::bad_query(format!("{name} must be a number, got {raw:?}")))?;
        check_range(name, x, min, max).map(Some)
    }

    pub fn text(&self, name: &str) -> Option<&str> {
        self.0.get(name).map(String::as_str)
    }

    /// The CSV design fields given, for [`crate::geometry::csv::read_design`].
    pub fn design_fields(&self) -> Vec<(&'static str, &str)> {
        DESIGN_FIELDS
            .iter()
            .filter_map(|(k, _)| self.text(k).map(|v| (*k, v)))
            .collect()
    }

    /// For a JSON body: a 400 naming the first of `csv_only` (and the CSV
    /// design fields) given, which only a CSV body takes.
    pub fn deny_csv_only(&self, csv_only: &[&str]) -> Result<(), Problem> {
        let given = DESIGN_FIELDS
            .iter()
            .map(|(k, _)| *k)
            .chain(csv_only.iter().copied())
            .find(|k| self.0.contains_key(*k));
        match given {
            None => Ok(()),
            Some(k) => Err(Problem::bad_query(format!(
                "{k} is for a text/csv body only; a JSON body carries its own {k}"
            ))),
        }
    }
}

/// A query number that must be finite and within `[min, max]`.
pub fn check_range(name: &str, x: f64, min: f64, max: f64) -> Result<f64, Problem> {
    if x.is_finite() && x >= min && x <= max {
        Ok(x)
    } else {
        Err(Problem::bad_query(format!(
            "{name} must be a number between {min} and {max}, got {x}"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_content_types() {
        assert!(is_json_content_type("application/json"));
        assert!(is_json_content_type("Application/JSON; charset=utf-8"));
        assert!(is_json_content_type("application/vnd.slide+json"));
        assert!(!is_json_content_type("text/plain"));
        assert!(!is_json_content_type("application/jsonx"));
        assert!(!is_json_content_type(""));
    }

    #[test]
    fn csv_content_types() {
        assert_eq!(is_csv_content_type("text/csv"), Ok(true));
        assert_eq!(is_csv_content_type("Text/CSV; charset=UTF-8"), Ok(true));
        assert_eq!(is_csv_content_type("text/csv; header=present"), Ok(true));
        assert_eq!(is_csv_content_type("text/plain"), Ok(false));
        assert_eq!(is_csv_content_type("application/json"), Ok(false));
        assert!(is_csv_content_type("text/csv; charset=latin1").is_err());
    }
}
