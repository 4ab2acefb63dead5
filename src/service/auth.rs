//! Who may do what (docs/security.md). Three modes, chosen per request:
//!
//! - **open** (no key was ever created, no `--require-keys`): no credential
//!   is asked for, except that with `SLIDECHECK_API_TOKEN` set the write
//!   routes need that token (the legacy mode; reads stay open in it);
//! - **keys** (once any key exists, or `--require-keys`): every `/api/v1`
//!   route but `defaults` and `examples` needs a key (or the legacy token,
//!   which then acts as an admin); a client key sees, lists and cancels only
//!   the jobs it submitted, others' answer 404 as if they did not exist; an
//!   admin key sees all.
//!
//! [`gate`] decides, once per request, and leaves a [`Caller`] for the
//! handlers; [`WriteAccess`] keeps the legacy token on the write routes.

use super::keys::Refusal;
use super::problem::Problem;
use super::routes::{AppState, blocking};
use crate::service::jobs::JobKind;
use axum::extract::{FromRequestParts, MatchedPath, Path, Request, State};
use axum::http::{HeaderMap, header, request::Parts};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use sha2::{Digest, Sha256};
use std::sync::atomic::{AtomicBool, Ordering};

/// Who is asking, as [`gate`] found out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Caller {
    /// Open mode: anyone, who sees every job.
    Anyone,
    /// Keys mode, with the legacy `SLIDECHECK_API_TOKEN`: sees every job.
    Token,
    /// Keys mode, with a key.
    Key { id: String, admin: bool },
}

impl Caller {
    /// The owner a job this caller submits gets (`None`: no key).
    pub fn owner(&self) -> Option<&str> {
        match self {
            Caller::Key { id, .. } => Some(id),
            _ => None,
        }
    }

    /// The key whose jobs alone this caller sees, or `None` when it sees all.
    pub fn only_own(&self) -> Option<&str> {
        match self {
            Caller::Key { id, admin: false } => Some(id),
            _ => None,
        }
    }
}

/// Whether keys mode is on: `--require-keys`, or a key exists (remembered
/// once seen: keys are revoked, never deleted).
#[derive(Debug, Default)]
pub struct KeysMode {
    required: bool,
    seen: AtomicBool,
}

impl KeysMode {
    pub fn new(required: bool) -> KeysMode {
        KeysMode {
            required,
            seen: AtomicBool::new(false),
        }
    }

    /// On, or not yet: asks the store while no key has been seen. Blocking.
    fn on(&self, st: &AppState) -> Result<bool, Problem> {
        if self.required || self.seen.load(Ordering::Relaxed) {
            return Ok(true);
        }
        let any = st.jobs.store().has_keys()?;
        if any {
            self.seen.store(true, Ordering::Relaxed);
        }
        Ok(any)
    }
}

/// Routes under `/api/` anyone may read in keys mode: the defaults and the
/// example designs (what the page needs before a key is typed in). Decided
/// on the route the router matched, not on the raw path: `route` is the
/// matched template (`/api/v1/examples/{name}`), `None` for a path no route
/// matches, which is public only outside `/api/` (the page's files).
fn is_public(route: Option<&str>, raw_path: &str) -> bool {
    match route {
        Some(r) => {
            !r.starts_with("/api/")
                || matches!(
                    r,
                    "/api/v1/defaults" | "/api/v1/examples" | "/api/v1/examples/{name}"
                )
        }
        None => !raw_path.starts_with("/api/"),
    }
}

fn bearer_of(headers: &HeaderMap) -> Option<String> {
    headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(bearer)
        .map(String::from)
}

/// The caller of a protected route in keys mode, or the 401 refusing it.
/// Blocking.
fn identify(st: &AppState, given: Option<&str>) -> Result<Caller, Problem> {
    let Some(given) = given else {
        return Err(Problem::unauthorized(
            "this endpoint needs an API key: `Authorization: Bearer sck_...` \
             (create one with `slidecheck keys create`)",
        ));
    };
    if let Some(token) = st.config.api_token.as_deref()
        && constant_time_eq(given, token)
    {
        return Ok(Caller::Token);
    }
    match st.jobs.store().verify_key(given)? {
        Ok(k) => Ok(Caller::Key {
            id: k.id,
            admin: k.role == super::keys::Role::Admin,
        }),
        Err(Refusal::Revoked) => Err(Problem::unauthorized("this API key was revoked")),
        Err(Refusal::Invalid) => Err(Problem::unauthorized("the API key is not valid")),
    }
}

/// The middleware: finds the [`Caller`] and refuses with 401 a protected
/// route in keys mode without a live key. Whether the caller may see the job
/// a route names is decided by [`JobId`], on the id the handler uses.
pub async fn gate(State(st): State<AppState>, mut req: Request, next: Next) -> Response {
    let route = req.extensions().get::<MatchedPath>().map(|m| m.as_str());
    if is_public(route, req.uri().path()) {
        req.extensions_mut().insert(Caller::Anyone);
        return next.run(req).await;
    }
    let given = bearer_of(req.headers());
    let decided = blocking(move || {
        if !st.keys_mode.on(&st)? {
            return Ok(Caller::Anyone);
        }
        identify(&st, given.as_deref())
    })
    .await;
    match decided {
        Ok(caller) => {
            req.extensions_mut().insert(caller);
            next.run(req).await
        }
        Err(p) => p.into_response(),
    }
}

/// Proof that the request may write: keys mode let it through [`gate`],
/// or there is no legacy token, or it gave the right one.
pub struct WriteAccess;

/// Compares two secrets in time that does not depend on where they differ or
/// on their lengths: both are hashed, then every byte of the digests is compared.
pub fn constant_time_eq(a: &str, b: &str) -> bool {
    let (ha, hb) = (Sha256::digest(a.as_bytes()), Sha256::digest(b.as_bytes()));
    ha.iter()
        .zip(hb.iter())
        .fold(0u8, |acc, (x, y)| acc | (x ^ y))
        == 0
}

/// The token of an `Authorization: Bearer <token>` header (scheme case-insensitive).
pub fn bearer(value: &str) -> Option<&str> {
    let (scheme, token) = value.trim().split_once(' ')?;
    scheme
        .eq_ignore_ascii_case("bearer")
        .then(|| token.trim())
        .filter(|t| !t.is_empty())
}

impl FromRequestParts<AppState> for WriteAccess {
    type Rejection = Problem;

    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, Problem> {
        if matches!(
            parts.extensions.get::<Caller>(),
            Some(Caller::Token | Caller::Key { .. })
        ) {
            return Ok(WriteAccess);
        }
        let Some(expected) = state.config.api_token.as_deref() else {
            return Ok(WriteAccess);
        };
        match bearer_of(&parts.headers) {
            None => Err(Problem::unauthorized(
                "this endpoint needs an `Authorization: Bearer <token>` header",
            )),
            Some(t) if constant_time_eq(&t, expected) => Ok(WriteAccess),
            Some(_) => Err(Problem::unauthorized("the bearer token is not valid")),
        }
    }
}

/// The job a route's `{id}` names, as its handler will use it: the path
/// segment decoded once (by the router's `Path`), its form checked (a job id
/// is [`crate::service::jobs::ID_LEN`] lower-case hex digits), and the
/// caller allowed to see it. A client key sees only its own jobs: the owner
/// is looked up on this very id, and a lookup that finds no job, or a job of
/// another owner, is the same 404 as an id that does not exist. Callers that
/// see every job (open mode, the legacy token, an admin key) pass once the
/// form holds; the handler's own lookup answers 404 for an unknown id.
#[derive(Debug, Clone)]
pub struct JobId(pub String);

/// The 404 for job `id` of `kind` that the caller may not know of.
fn no_such_job(kind: Option<JobKind>, id: &str) -> Problem {
    let kind = kind.map_or("such", JobKind::as_str);
    if crate::service::jobs::is_job_id(id) {
        Problem::not_found(format!("no {kind} job with id {id}"))
    } else {
        Problem::not_found(format!(
            "no {kind} job with id {:?}: a job id is {} lower-case hex digits",
            id.chars().take(64).collect::<String>(),
            crate::service::jobs::ID_LEN
        ))
    }
}

impl FromRequestParts<AppState> for JobId {
    type Rejection = Problem;

    async fn from_request_parts(parts: &mut Parts, st: &AppState) -> Result<Self, Problem> {
        let kind = parts.extensions.get::<JobKind>().copied();
        let id = Path::<String>::from_request_parts(parts, st)
            .await
            .map_err(|_| Problem::not_found("no such job: the id is not valid text".into()))?
            .0;
        if !crate::service::jobs::is_job_id(&id) {
            return Err(no_such_job(kind, &id));
        }
        // The gate leaves a caller on every route; none here is a fault of
        // wiring, and it denies.
        let Some(caller) = parts.extensions.get::<Caller>().cloned() else {
            tracing::error!("a job route was reached without a caller");
            return Err(no_such_job(kind, &id));
        };
        let Some(own) = caller.only_own().map(str::to_string) else {
            return Ok(JobId(id));
        };
        let s = st.clone();
        let lookup = id.clone();
        let owner = blocking(move || Ok(s.jobs.store().owner(&lookup)?)).await?;
        match owner {
            Some(Some(o)) if o == own => Ok(JobId(id)),
            _ => Err(no_such_job(kind, &id)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bearer_tokens() {
        assert_eq!(bearer("Bearer abc"), Some("abc"));
        assert_eq!(bearer("bearer  abc "), Some("abc"));
        assert_eq!(bearer("Basic abc"), None);
        assert_eq!(bearer("Bearer "), None);
        assert!(constant_time_eq("secret", "secret"));
        assert!(!constant_time_eq("secret", "secreT"));
        assert!(!constant_time_eq("secret", "secret2"));
    }

    #[test]
    fn public_routes_are_named_by_their_template() {
        for (route, raw) in [
            (None, "/"),
            (Some("/healthz"), "/healthz"),
            (None, "/js/api.js"),
            (Some("/api/v1/defaults"), "/api/v1/defaults"),
            (Some("/api/v1/examples/{name}"), "/api/v1/examples/x"),
        ] {
            assert!(is_public(route, raw), "{raw}");
        }
        for (route, raw) in [
            (Some("/api/v1/simulations"), "/api/v1/simulations"),
            (Some("/api/v1/geometry"), "/api/v1/geometry"),
            (None, "/api/v1/defaults/x"),
            // A raw path that looks public but routes elsewhere.
            (
                Some("/api/v1/simulations/{id}"),
                "/api/v1/examples/../simulations/x",
            ),
            (None, "/api/v1/examples/../simulations/x/y"),
        ] {
            assert!(!is_public(route, raw), "{raw}");
        }
    }
}
