//! The HTTP routes, each module with its own `router()`, merged here with the
//! layers every route shares: tracing, CORS, gzip, the body limit, metrics,
//! and problem answers for unknown routes and methods.

/// `GET /api/v1/defaults`: defaults, rider presets and built-in rule sets.
pub mod defaults;
/// A done job's series and report.
mod documents;
/// `/api/v1/examples`: the example designs, embedded.
pub mod examples;
/// `POST /api/v1/geometry`: the axis sampled for drawing.
mod geometry;
/// The job document and waiting for a job to end.
pub mod jobdoc;
/// The routes of every job kind: submit, list, read, cancel, design, and the
/// documents it stores.
pub mod jobs;
/// `/healthz`, `/metrics`, `/openapi.yaml` and the review page.
mod ops;

use super::config::Config;
use super::extract::BodyPolicy;
use super::fair::ClientId;
use super::jobs::Jobs;
use super::metrics::Metrics;
use super::problem::Problem;
use super::{auth, hosts};
use crate::service::problem::REQUEST_ID;
use axum::extract::{DefaultBodyLimit, MatchedPath, Request, State};
use axum::http::{HeaderValue, Method, header};
use axum::middleware::{self, Next};
use axum::response::IntoResponse;
use axum::response::Response;
use axum::{Extension, Router};
use std::sync::Arc;
use std::time::Instant;
use tokio::sync::watch;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::compression::CompressionLayer;
use tower_http::cors::{AllowOrigin, Any, CorsLayer};
use tower_http::request_id::{
    MakeRequestId, PropagateRequestIdLayer, RequestId, SetRequestIdLayer,
};
use tower_http::trace::TraceLayer;

/// What every handler can reach.
#[derive(Clone)]
pub struct AppState {
    pub jobs: Arc<Jobs>,
    pub config: Arc<Config>,
    pub metrics: Arc<Metrics>,
    /// What each client address holds (connections, long polls).
    pub clients: Arc<crate::service::clients::Clients>,
    /// The memory budget of large answers being sent.
    pub answers: Arc<crate::service::answer::Answers>,
    /// Becomes true when the service starts shutting down.
    pub stopping: watch::Receiver<bool>,
    /// Becomes true on SIGTERM, before the drain time and the shutdown:
    /// `/readyz` then fails.
    pub draining: watch::Receiver<bool>,
    /// Whether API keys are required (docs/security.md).
    pub keys_mode: Arc<crate::service::auth::KeysMode>,
    /// The `Host` values answered; `None` = no check.
    pub hosts: Option<Arc<crate::service::hosts::AllowedHosts>>,
}

/// Runs blocking work (storage, parsing large designs) off the async threads.
pub async fn blocking<T, F>(f: F) -> Result<T, Problem>
where
    T: Send + 'static,
    F: FnOnce() -> Result<T, Problem> + Send + 'static,
{
    tokio::task::spawn_blocking(f)
        .await
        .unwrap_or_else(|e| Err(Problem::internal(&e)))
}

/// A large answer (`answer.rs`) built off the async threads by `build`, in
/// a turn of `client`'s, counted in its budget, and shared under `key` with
/// every request for the same document while it is being sent. `key` names
/// the document exactly (its route, job and query), and the caller has
/// checked that `client` may see it.
pub async fn large_answer<F>(
    st: &AppState,
    client: &ClientId,
    key: String,
    build: F,
) -> Result<axum::body::Body, Problem>
where
    F: FnOnce() -> Result<Vec<u8>, Problem> + Send + 'static,
{
    st.answers
        .shared(key, || async {
            let turn = st.answers.build_turn(client).await?;
            let bytes = blocking(build).await?;
            let permit = st.answers.reserve(client, bytes.len()).await?;
            drop(turn);
            Ok((bytes, permit))
        })
        .await
}

/// The whole application.
pub fn router(state: AppState) -> Router {
    let config = state.config.clone();
    let hosts = state.hosts.clone();
    let kinds = super::jobs::kind::REGISTERED
        .iter()
        .fold(Router::new(), |r, &kind| r.merge(jobs::router(kind)));
    let api = kinds
        .merge(geometry::router())
        .merge(defaults::router())
        .merge(examples::router())
        .merge(ops::router(&config.static_dir))
        .method_not_allowed_fallback(|| async { Problem::method_not_allowed() })
        .layer(DefaultBodyLimit::max(config.max_body_bytes))
        .layer(Extension(BodyPolicy::new(
            config.max_body_bytes,
            config.body_read_timeout_s,
            config.max_parallel_bodies,
            config.min_body_rate_bps,
        )))
        .with_state(state.clone());
    // Metrics around the routes and the fallback alike: a 404 counts too
    // (as route "unmatched").
    let app = ops::with_fallback(api, &config.static_dir)
        .layer(middleware::from_fn_with_state(state.clone(), auth::gate))
        .layer(middleware::from_fn_with_state(state, record_metrics));
    let app = with_panic_answer(app)
        .layer(middleware::from_fn(request_id_scope))
        .layer(CompressionLayer::new().gzip(true))
        .layer(
            TraceLayer::new_for_http().make_span_with(|req: &axum::http::Request<_>| {
                tracing::info_span!(
                    "request",
                    method = %req.method(),
                    uri = %req.uri(),
                    request_id = %request_id_of(req.headers()),
                )
            }),
        )
        .layer(PropagateRequestIdLayer::x_request_id())
        .layer(SetRequestIdLayer::x_request_id(RequestIds::new()));
    let app = match cors(&config.cors_origins) {
        Some(c) => app.layer(c),
        None => app,
    };
    // Outermost: a refused Host and a CORS answer get the headers too.
    let app = match hosts {
        Some(h) => app.layer(middleware::from_fn_with_state(h, hosts::check_host)),
        None => app,
    };
    app.layer(middleware::from_fn(hosts::security_headers))
}

/// Makes an `x-request-id` for a request that brings none: this process's
/// start (ms, hex) and a counter, unique within the service's life.
#[derive(Clone)]
struct RequestIds {
    start: u64,
    next: Arc<std::sync::atomic::AtomicU64>,
}

impl RequestIds {
    fn new() -> RequestIds {
        let start = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_millis() as u64);
        RequestIds {
            start,
            next: Arc::default(),
        }
    }
}

impl MakeRequestId for RequestIds {
    fn make_request_id<B>(&mut self, _: &axum::http::Request<B>) -> Option<RequestId> {
        let n = self.next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        axum::http::HeaderValue::from_str(&format!("{:x}-{n:x}", self.start))
            .ok()
            .map(RequestId::new)
    }
}

/// The request's id as the log and the problems name it: the
/// `x-request-id` header if it is at most 128 visible characters, else
/// empty.
fn request_id_of(h: &axum::http::HeaderMap) -> String {
    h.get("x-request-id")
        .and_then(|v| v.to_str().ok())
        .filter(|s| s.len() <= 128 && s.chars().all(|c| c.is_ascii_graphic()))
        .unwrap_or_default()
        .to_string()
}

/// Runs the handler with its request's id at hand for the problems it
/// answers ([`REQUEST_ID`]).
async fn request_id_scope(req: axum::extract::Request, next: middleware::Next) -> Response {
    let id = request_id_of(req.headers());
    REQUEST_ID.scope(id, next.run(req)).await
}

/// `app` with a panic in any handler answered as a `500` problem (the cause
/// logged, never shown) instead of a dropped connection.
fn with_panic_answer(app: Router) -> Router {
    app.layer(CatchPanicLayer::custom(
        |cause: Box<dyn std::any::Any + Send>| {
            let text = cause
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| cause.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            Problem::internal(&format!("panic in a handler: {text}")).into_response()
        },
    ))
}

/// The CORS layer for the configured origins, if any.
fn cors(origins: &[String]) -> Option<CorsLayer> {
    if origins.is_empty() {
        return None;
    }
    let base = CorsLayer::new()
        .allow_methods([Method::GET, Method::POST, Method::DELETE, Method::OPTIONS])
        .allow_headers([header::CONTENT_TYPE, header::AUTHORIZATION])
        .expose_headers([header::LOCATION, header::RETRY_AFTER]);
    if origins.iter().any(|o| o == "*") {
        return Some(base.allow_origin(Any));
    }
    let list: Vec<HeaderValue> = origins
        .iter()
        .filter_map(|o| match HeaderValue::from_str(o) {
            Ok(v) => Some(v),
            Err(_) => {
                tracing::warn!(origin = %o, "ignoring a CORS origin that is not a header value");
                None
            }
        })
        .collect();
    Some(base.allow_origin(AllowOrigin::list(list)))
}

/// Counts every request and its latency by route template.
async fn record_metrics(State(st): State<AppState>, req: Request, next: Next) -> Response {
    let start = Instant::now();
    // Known methods only, so that clients cannot grow the label set.
    let method = match *req.method() {
        Method::GET
        | Method::HEAD
        | Method::POST
        | Method::PUT
        | Method::DELETE
        | Method::OPTIONS
        | Method::PATCH => req.method().to_string(),
        _ => "other".to_string(),
    };
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map_or_else(|| "unmatched".to_string(), |m| m.as_str().to_string());
    let res = next.run(req).await;
    st.metrics.request(
        &method,
        &route,
        res.status().as_u16(),
        start.elapsed().as_secs_f64(),
    );
    res
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::body::Body;
    use axum::http::Request;
    use tower::ServiceExt;

    async fn boom() -> &'static str {
        panic!("the secret cause")
    }

    /// A handler that panics answers a 500 problem, naming no cause (the
    /// cause goes to the log), and the service goes on answering.
    #[tokio::test]
    async fn a_panic_in_a_handler_is_a_500_problem() {
        let app = with_panic_answer(
            Router::new()
                .route("/boom", axum::routing::get(boom))
                .route("/fine", axum::routing::get(|| async { "ok" })),
        );
        let r = app
            .clone()
            .oneshot(Request::get("/boom").body(Body::empty()).expect("request"))
            .await
            .expect("an answer");
        assert_eq!(r.status(), 500);
        assert_eq!(
            r.headers()
                .get("content-type")
                .map(|v| v.to_str().unwrap_or("")),
            Some("application/problem+json")
        );
        let body = axum::body::to_bytes(r.into_body(), 1 << 16)
            .await
            .expect("body");
        let text = String::from_utf8_lossy(&body);
        assert!(
            text.contains("\"status\":500") && !text.contains("secret"),
            "{text}"
        );
        let ok = app
            .oneshot(Request::get("/fine").body(Body::empty()).expect("request"))
            .await
            .expect("an answer");
        assert_eq!(ok.status(), 200);
    }
}
