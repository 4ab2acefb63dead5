//! `/api/v1/checks`: the shared job routes for the acceptance check, and its
//! printable HTML report.

use super::jobdoc::load_done;
use super::{AppState, blocking, jobs};
use crate::service::extract::Segment;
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
async fn report(State(st): State<AppState>, Segment(id): Segment) -> Result<Response, Problem> {
    stored_report(st, JobKind::Check, id).await
}

/// A done job's stored report (a check's, or a comparison's).
pub(super) async fn stored_report(
    st: AppState,
    kind: JobKind,
    id: String,
) -> Result<Response, Problem> {
    let html = blocking(move || {
        load_done(&st, kind, &id, "the report")?;
        st.jobs.document(&id, Store::report)?.ok_or_else(|| {
            Problem::internal(&format!("{} {id} is done but has no report", kind.as_str()))
        })
    })
    .await?;
    Ok(Html(html).into_response())
}
