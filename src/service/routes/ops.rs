//! Operations: `/healthz`, `/livez`, `/readyz`, `/metrics`, `/openapi.yaml`, and the review page
//! from the static directory at `/` (a short placeholder when there is none).

use super::{AppState, blocking};
use crate::service::problem::Problem;
use axum::extract::State;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use serde_json::json;
use std::path::Path;
use tower_http::services::ServeDir;

/// The HTTP contract, served as written.
pub const OPENAPI_YAML: &str = include_str!("../../../openapi.yaml");

const PLACEHOLDER: &str = "<!doctype html><html><head><meta charset=\"utf-8\"><title>slidecheck</title></head>\
<body><h1>slidecheck</h1><p>The review page is not installed here (no <code>index.html</code> in the \
static folder). Start the service with <code>--static-dir DIR</code> (or <code>SLIDECHECK_STATIC_DIR</code>) \
naming the repository's <code>static</code> folder. The API works without it and is described in <a href=\"/openapi.yaml\">openapi.yaml</a>; \
example designs are at <a href=\"/api/v1/examples\">/api/v1/examples</a>.</p></body></html>";

pub fn router(static_dir: &Path) -> Router<AppState> {
    let r = Router::new()
        .route("/healthz", get(healthz))
        .route("/livez", get(livez))
        .route("/readyz", get(readyz))
        .route("/metrics", get(metrics))
        .route("/openapi.yaml", get(openapi));
    if static_dir.join("index.html").is_file() {
        r
    } else {
        r.route("/", get(|| async { Html(PLACEHOLDER) }))
    }
}

/// Unknown paths: files of the review page when it is there, else a 404 problem.
pub fn with_fallback(app: Router, static_dir: &Path) -> Router {
    let not_found = || async {
        Problem::not_found("no such route; the API is described at /openapi.yaml".into())
    };
    if static_dir.join("index.html").is_file() {
        app.fallback_service(ServeDir::new(static_dir).fallback(
            axum::handler::HandlerWithoutStateExt::into_service(not_found),
        ))
    } else {
        app.fallback(not_found)
    }
}

/// `ok` (200); `stopping` or `degraded` (503) while storage writes fail,
/// with `storage` saying why (`full`: the disk is full) and `storage_detail`.
async fn healthz(State(st): State<AppState>) -> Response {
    let stopping = *st.stopping.borrow();
    let jobs = st.jobs.clone();
    match blocking(move || Ok((jobs.gauges()?, jobs.storage_fault()))).await {
        Ok((g, fault)) => {
            let status = if stopping {
                "stopping"
            } else if fault.is_some() {
                "degraded"
            } else {
                "ok"
            };
            let code = if status == "ok" {
                StatusCode::OK
            } else {
                StatusCode::SERVICE_UNAVAILABLE
            };
            let mut body = json!({
                "status": status,
                "version": env!("CARGO_PKG_VERSION"),
                "workers": g.workers,
                "workers_busy": g.workers_busy,
                "queue_depth": g.queue_depth,
                "queue_capacity": g.queue_capacity,
                "storage": match &fault {
                    None => "ok",
                    Some(f) if f.full => "full",
                    Some(_) => "failing",
                },
            });
            if let Some(f) = fault {
                body["storage_detail"] = json!(f.detail);
            }
            (code, Json(body)).into_response()
        }
        Err(p) => {
            Problem::unavailable(format!("storage is not answering ({})", p.title)).into_response()
        }
    }
}

/// The process answers: 200 whatever storage does, without asking it (a
/// liveness probe restarts a service that fails it, and a restart mends no
/// disk); 503 `stopping` once the shutdown has begun.
async fn livez(State(st): State<AppState>) -> Response {
    let stopping = *st.stopping.borrow();
    let (code, status) = if stopping {
        (StatusCode::SERVICE_UNAVAILABLE, "stopping")
    } else {
        (StatusCode::OK, "ok")
    };
    (code, Json(json!({"status": status}))).into_response()
}

/// Whether to send this instance requests: 200 `ready` when storage answers
/// and takes writes (the workers start before the service listens); 503
/// with the reason otherwise:
/// `draining` from SIGTERM on (for the drain time, while every other route
/// still answers), `stopping`, `storage_full`, `storage_failing` or
/// `storage_unreachable`, with `detail`.
async fn readyz(State(st): State<AppState>) -> Response {
    let not_ready = |status: &str, detail: String| {
        (
            StatusCode::SERVICE_UNAVAILABLE,
            Json(json!({"status": status, "detail": detail})),
        )
            .into_response()
    };
    if *st.stopping.borrow() {
        return not_ready("stopping", "the service is shutting down".into());
    }
    if *st.draining.borrow() {
        return not_ready(
            "draining",
            "the service was asked to stop and takes requests only until its drain time is over"
                .into(),
        );
    }
    let jobs = st.jobs.clone();
    match blocking(move || Ok((jobs.gauges()?, jobs.storage_fault()))).await {
        Ok((_, Some(f))) => {
            let status = if f.full {
                "storage_full"
            } else {
                "storage_failing"
            };
            not_ready(status, f.detail)
        }
        Ok((g, None)) => (
            StatusCode::OK,
            Json(json!({
                "status": "ready",
                "workers": g.workers,
                "queue_depth": g.queue_depth,
                "queue_capacity": g.queue_capacity,
            })),
        )
            .into_response(),
        Err(p) => not_ready(
            "storage_unreachable",
            format!("storage is not answering ({})", p.title),
        ),
    }
}

async fn metrics(State(st): State<AppState>) -> Result<Response, Problem> {
    let s = st.clone();
    let text = blocking(move || {
        let mut g = s.jobs.gauges()?;
        g.connections_closed_for_room = s.clients.evictions();
        Ok(s.metrics.render(&g))
    })
    .await?;
    let mut res = text.into_response();
    res.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("text/plain; version=0.0.4; charset=utf-8"),
    );
    Ok(res)
}

async fn openapi() -> Response {
    let mut res = OPENAPI_YAML.into_response();
    res.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/yaml"),
    );
    res
}
