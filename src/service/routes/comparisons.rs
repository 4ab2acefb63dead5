//! `/api/v1/comparisons`: the shared job routes for measured runs against a
//! design (docs/measured.md), and the printable HTML report.

use super::checks::stored_report;
use super::{AppState, jobs};
use crate::service::auth::JobId;
use crate::service::jobs::JobKind;
use crate::service::problem::Problem;
use axum::Router;
use axum::extract::State;
use axum::response::Response;
use axum::routing::get;

pub fn router() -> Router<AppState> {
    let extra = Router::new().route("/api/v1/comparisons/{id}/report", get(report));
    jobs::router(JobKind::Comparison, extra)
}

/// The report: the calibrated check's with the section "Measured against
/// design", or the section alone without a recheck.
async fn report(State(st): State<AppState>, JobId(id): JobId) -> Result<Response, Problem> {
    stored_report(st, JobKind::Comparison, id).await
}
