//! `/api/v1/checks`: the shared job routes for the acceptance check, and its
//! printable HTML report.

use super::jobdoc::load_done;
use super::{AppState, blocking, jobs};
use crate::service::auth::JobId;
use crate::service::jobs::JobKind;
use crate::service::problem::Problem;
use crate::service::store::Store;
use axum::Router;
use axum::extract::State;
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;

pub fn router() -> Router<AppState> {
    let extra = Router::new().route("/api/v1/checks/{id}/report", get(report));
    jobs::router(JobKind::Check, extra)
}

/// The self-contained report (inline CSS and SVG, no scripts), as stored
/// when the check finished.
async fn report(State(st): State<AppState>, JobId(id): JobId) -> Result<Response, Problem> {
    stored_report(st, JobKind::Check, id).await
}

/// A done job's stored report (a check's, or a comparison's), read in a
/// build turn and sent within the answers' budget, as a series.
pub(super) async fn stored_report(
    st: AppState,
    kind: JobKind,
    id: String,
) -> Result<Response, Problem> {
    let s = st.clone();
    let turn = st.answers.build_turn().await?;
    let html = blocking(move || {
        load_done(&s, kind, &id, "the report")?;
        s.jobs.document(&id, Store::report)?.ok_or_else(|| {
            Problem::internal(&format!("{} {id} is done but has no report", kind.as_str()))
        })
    })
    .await?;
    let body = st.answers.body(html.into_bytes()).await?;
    drop(turn);
    Ok(Html(body).into_response())
}
