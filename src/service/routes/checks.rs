//! `/api/v1/checks`: the shared job routes for the acceptance check, and its
//! printable HTML report.

use super::jobdoc::load_done;
use super::{AppState, blocking, jobs, large_answer};
use crate::service::auth::JobId;
use crate::service::extract::Client;
use crate::service::fair::ClientId;
use crate::service::jobs::JobKind;
use crate::service::problem::Problem;
use crate::service::store::Store;
use axum::Router;
use axum::extract::State;
use axum::response::{IntoResponse, Response};
use axum::routing::get;

pub fn router() -> Router<AppState> {
    let extra = Router::new().route("/api/v1/checks/{id}/report", get(report));
    jobs::router(JobKind::Check, extra)
}

/// The self-contained report (inline CSS and SVG, no scripts), as stored
/// when the check finished.
async fn report(
    State(st): State<AppState>,
    JobId(id): JobId,
    Client(client): Client,
) -> Result<Response, Problem> {
    stored_report(st, client, JobKind::Check, id).await
}

/// A done job's stored report (a check's, or a comparison's): a large
/// answer, as a series.
pub(super) async fn stored_report(
    st: AppState,
    client: ClientId,
    kind: JobKind,
    id: String,
) -> Result<Response, Problem> {
    let s = st.clone();
    let lookup = id.clone();
    let job = blocking(move || load_done(&s, kind, &lookup, "the report")).await?;
    let key = format!("report {} {id} run {}", kind.as_str(), job.attempts);
    let s = st.clone();
    let body = large_answer(&st, &client, key, move || {
        let html = s.jobs.document(&id, Store::report)?.ok_or_else(|| {
            Problem::internal(&format!("{} {id} is done but has no report", kind.as_str()))
        })?;
        Ok(html.into_bytes())
    })
    .await?;
    Ok((
        [(
            axum::http::header::CONTENT_TYPE,
            axum::http::HeaderValue::from_static("text/html; charset=utf-8"),
        )],
        body,
    )
        .into_response())
}
