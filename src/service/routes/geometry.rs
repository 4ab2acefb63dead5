//! `POST /api/v1/geometry`: the validated axis sampled for drawing and the
//! design audit, answered at once without simulating.

use super::{AppState, blocking};
use crate::geometry::audit::{Finding, audit};
use crate::geometry::{AxisSample, Design};
use crate::input::InputError;
use crate::service::extract::{JsonBody, Query, check_range};
use crate::service::problem::Problem;
use axum::routing::post;
use axum::{Json, Router};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// Default spacing of the samples (m).
pub const DEFAULT_STEP_M: f64 = 0.5;
/// Most samples in one answer; a finer step on a long axis is widened to fit.
pub const MAX_SAMPLES: f64 = 20_000.0;

pub fn router() -> Router<AppState> {
    Router::new().route("/api/v1/geometry", post(geometry))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GeometryQuery {
    step_m: Option<f64>,
}

/// The answer (openapi.yaml, `Geometry`).
#[derive(Debug, Serialize)]
pub struct Geometry {
    pub name: String,
    pub length_m: f64,
    pub drop_m: f64,
    /// The spacing used (m): the one asked for, or wider to stay within the sample cap.
    pub step_m: f64,
    /// Chute lengths of the joints between elements (m).
    pub joints_m: Vec<f64>,
    pub samples: Vec<AxisSample>,
    /// The design audit's findings (curvature jumps, self-proximity, slope
    /// profile), in order along the chute.
    pub audit: Vec<Finding>,
}

/// A bare design, or `{"design": {..}}`; paths in errors follow the body.
fn read_design(body: &Value) -> Result<Design, InputError> {
    let wrapped = body.as_object().filter(|o| {
        o.contains_key("design") && !o.contains_key("elements") && !o.contains_key("points")
    });
    match wrapped {
        Some(o) => {
            if let Some(k) = o.keys().find(|k| *k != "design") {
                return Err(InputError::one(
                    k.clone(),
                    "unknown field; expected only design",
                ));
            }
            Design::from_json(&o["design"]).map_err(|e| e.prefixed("design"))
        }
        None => Design::from_json(body),
    }
}

async fn geometry(
    Query(q): Query<GeometryQuery>,
    JsonBody(body, _slot): JsonBody,
) -> Result<Json<Geometry>, Problem> {
    let step = check_range("step_m", q.step_m.unwrap_or(DEFAULT_STEP_M), 0.01, 1000.0)?;
    let geo = blocking(move || {
        let design = read_design(&body).map_err(Problem::invalid_input)?;
        let axis = &design.axis;
        let step_m = step.max(axis.length_m() / MAX_SAMPLES);
        Ok(Geometry {
            name: design.name.clone(),
            length_m: axis.length_m(),
            drop_m: axis.drop_m(),
            step_m,
            joints_m: axis.joints().collect(),
            samples: axis.sample(step_m),
            audit: audit(&design),
        })
    })
    .await?;
    Ok(Json(geo))
}
