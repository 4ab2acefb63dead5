//! `/api/v1/simulations`: the shared job routes, and the series as JSON or CSV.

use super::jobdoc::load_done;
use super::{AppState, blocking, jobs};
use crate::service::answer::Answers;
use crate::service::auth::JobId;
use crate::service::extract::{Query, check_range};
use crate::service::jobs::JobKind;
use crate::service::problem::Problem;
use crate::service::series::Columns;
use crate::service::store::Store;
use axum::Router;
use axum::extract::State;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use serde::Deserialize;

pub fn router() -> Router<AppState> {
    let extra = Router::new().route("/api/v1/simulations/{id}/series", get(series));
    jobs::router(JobKind::Simulation, extra)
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
    JobId(id): JobId,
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
    // A turn to read and convert: the stored text's size is known only once read.
    let turn = st.answers.build_turn().await?;
    let text = blocking(move || {
        load_done(&s, JobKind::Simulation, &id, "the series")?;
        s.jobs
            .document(&id, Store::series)?
            .ok_or_else(|| Problem::internal(&format!("job {id} is done but has no series")))
    })
    .await?;
    // Room in the answers' budget for the stored text and what is made of it
    // (the columns and the answer: about twice the text), held until sent.
    let converts = csv || step_m.is_some();
    let permit = st
        .answers
        .reserve(text.len() * if converts { 3 } else { 1 })
        .await?;
    let body = blocking(move || {
        if !converts {
            return Ok(text);
        }
        let cols = Columns::parse(&text).map_err(|e| Problem::internal(&e))?;
        drop(text);
        let cols = match step_m {
            Some(step) => cols.thinned(step),
            None => cols,
        };
        Ok(if csv { cols.to_csv() } else { cols.to_json() })
    })
    .await?;
    drop(turn);
    let mut res = Answers::body_with(body.into_bytes(), permit).into_response();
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
