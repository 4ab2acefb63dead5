//! `POST /api/v1/geometry`: the validated axis sampled for drawing and the
//! design audit, answered at once without simulating. The body is a design
//! (JSON), or a CAD centreline as `text/csv` read by the one CSV reader
//! ([`csv::read_design`]); for CSV the answer carries the design it read, so
//! that a client submits what the service understood rather than reading CSV
//! itself.

use super::{AppState, blocking};
use crate::check::{CheckOptions, CheckRequest, audit_of};
use crate::geometry::audit::Finding;
use crate::geometry::csv;
use crate::geometry::{AxisSample, Design};
use crate::input::InputError;
use crate::service::extract::{Client, DesignPayload, JsonOrCsvBody, Params};
use crate::service::problem::Problem;
use crate::sim::options::Model;
use axum::Router;
use axum::extract::State;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use axum::routing::post;
use serde::Serialize;
use serde_json::Value;

/// Default spacing of the samples (m).
pub const DEFAULT_STEP_M: f64 = 0.5;
/// Most samples in one answer; a finer step on a long axis is widened to fit.
pub const MAX_SAMPLES: f64 = 20_000.0;
/// Most joints listed in one answer; past it the answer gives the `from_m`
/// of the next page.
pub const MAX_JOINTS: usize = 20_000;
/// Joints in the range beyond which the samples are spaced evenly rather
/// than also taken at every joint (a CAD spline has a joint per point).
pub const MAX_SAMPLED_JOINTS: usize = 10_000;

pub fn router() -> Router<AppState> {
    Router::new().route("/api/v1/geometry", post(geometry))
}

/// The answer (openapi.yaml, `Geometry`).
#[derive(Debug, Serialize)]
pub struct Geometry {
    pub name: String,
    pub length_m: f64,
    pub drop_m: f64,
    /// The spacing used (m): the one asked for, or wider to stay within the sample cap.
    pub step_m: f64,
    /// The part of the axis answered (m): `?from_m` and `?to_m`, by default
    /// all of it; a page cut at [`MAX_JOINTS`] ends at `next_from_m`.
    pub from_m: f64,
    pub to_m: f64,
    /// Chute lengths of the joints between elements (m) in the range, the
    /// first [`MAX_JOINTS`] of them.
    pub joints_m: Vec<f64>,
    /// How many joints the range holds.
    pub joints_total: usize,
    /// When `joints_m` was cut at [`MAX_JOINTS`]: the `from_m` that lists
    /// the next ones (the same as `next_from_m`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joints_next_from_m: Option<f64>,
    /// Where the range holds more joints than one answer lists: the page
    /// ends before this chute length (`to_m`, which no sample or joint of
    /// this page reaches) and the next page starts at it (`?from_m=`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub next_from_m: Option<f64>,
    /// True when the samples include every joint of the range (at most
    /// [`MAX_SAMPLED_JOINTS`]); else they are evenly spaced.
    pub samples_at_joints: bool,
    pub samples: Vec<AxisSample>,
    /// The design audit's findings (curvature jumps, self-proximity, slope
    /// profile), in order along the chute.
    pub audit: Vec<Finding>,
    /// For a points design: how the axis was fitted to the points
    /// (docs/cad.md); absent for an element design.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub points_fit: Option<crate::geometry::cad::PointsFit>,
    /// For a CSV body, the design document that was read (`name` and
    /// `points` with the query's design fields), ready to submit. Absent for
    /// a JSON body: its client holds the design already, and echoing it
    /// would double a large answer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub design: Option<Value>,
}

/// The range asked for, within an axis `length_m` long.
fn range(from: Option<f64>, to: Option<f64>, length_m: f64) -> Result<(f64, f64), Problem> {
    let (from, to) = (from.unwrap_or(0.0), to.unwrap_or(length_m));
    if from >= length_m {
        return Err(Problem::bad_query(format!(
            "from_m must be below the axis length, {length_m:.2} m, got {from}"
        )));
    }
    if to <= from {
        return Err(Problem::bad_query(format!(
            "to_m must be above from_m ({from}), got {to}"
        )));
    }
    Ok((from, to.min(length_m)))
}

/// A bare design, or a check's body `{"design": {..}, "options"?: {..}}`,
/// read as the check reads it; paths in errors follow the body. The
/// options are the check's (its defaults for a bare design), so that the
/// audit and the samples' friction are the ones the check gives.
fn read_design(body: &Value) -> Result<CheckRequest, InputError> {
    let wrapped = body.as_object().filter(|o| {
        o.contains_key("design") && !o.contains_key("elements") && !o.contains_key("points")
    });
    match wrapped {
        Some(_) => CheckRequest::from_json(body),
        None => {
            let design = Design::from_json(body)?;
            CheckRequest::complete(design, String::new(), CheckOptions::from_json(None)?).map_err(
                |mut e| {
                    for fe in &mut e.errors {
                        if let Some(bare) = fe.field.strip_prefix("design.") {
                            fe.field = bare.to_string();
                        }
                    }
                    e
                },
            )
        }
    }
}

async fn geometry(
    State(st): State<AppState>,
    q: Params,
    Client(client): Client,
    JsonOrCsvBody(body, _slot): JsonOrCsvBody,
) -> Result<Response, Problem> {
    q.deny_unknown(&["step_m", "from_m", "to_m"])?;
    let step = q.number("step_m", 0.01, 1000.0)?.unwrap_or(DEFAULT_STEP_M);
    let from_q = q.number("from_m", 0.0, 1e7)?;
    let to_q = q.number("to_m", 0.0, 1e7)?;
    if let DesignPayload::Json(..) = &body {
        q.deny_csv_only(&[])?;
    }
    let geo = blocking(move || {
        let (req, doc) = match body {
            DesignPayload::Json(v, _) => read_design(&v).map(|d| (d, None)),
            DesignPayload::Csv(text) => {
                csv::read_design(&text, &q.design_fields()).and_then(|(d, doc)| {
                    let options = CheckOptions::from_json(None)?;
                    Ok((
                        CheckRequest::complete(d, String::new(), options)?,
                        Some(doc),
                    ))
                })
            }
        }
        .map_err(Problem::invalid_input)?;
        let design = &req.design;
        // The samples' friction is the one the check's model rides where
        // the design gives none (the full model's 0.06, the seed's 0.08).
        let axis = &*design.axis_for(req.options.sim.model == Model::Full);
        let (from_m, asked_to_m) = range(from_q, to_q, axis.length_m())?;
        let mut in_range: Vec<f64> = axis
            .joints()
            .filter(|j| (from_m..=asked_to_m).contains(j))
            .collect();
        let joints_total = in_range.len();
        // Past MAX_JOINTS the page ends at the first joint it does not
        // list, and the next page starts there: pages partition the axis,
        // each sample and each joint on exactly one of them.
        let next_from_m = in_range.get(MAX_JOINTS).copied().filter(|&j| j > from_m);
        in_range.truncate(MAX_JOINTS);
        let to_m = next_from_m.unwrap_or(asked_to_m);
        if next_from_m.is_some() {
            in_range.retain(|&j| j < to_m);
        }
        let samples_at_joints = in_range.len() <= MAX_SAMPLED_JOINTS;
        // The joints taken as samples count against the cap too.
        let room = MAX_SAMPLES
            - if samples_at_joints {
                in_range.len() as f64
            } else {
                0.0
            };
        let step_m = step.max((to_m - from_m) / room.max(1.0));
        let mut samples = axis.sample_range(from_m, to_m, step_m, samples_at_joints);
        if next_from_m.is_some() {
            // `to_m` is the next page's first sample.
            samples.pop();
        }
        let joints_m = in_range;
        Ok(Geometry {
            name: design.name.clone(),
            length_m: axis.length_m(),
            drop_m: axis.drop_m(),
            step_m,
            from_m,
            to_m,
            joints_m,
            joints_total,
            joints_next_from_m: next_from_m,
            next_from_m,
            samples_at_joints,
            samples,
            audit: audit_of(design, &req.options),
            points_fit: design.points_fit.clone(),
            design: doc,
        })
        // Written here, under the body's parse slot: a few at once at most.
        .and_then(|g| serde_json::to_vec(&g).map_err(|e| Problem::internal(&e)))
    })
    .await?;
    let body = st.answers.body(&client, geo).await?;
    Ok((
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        )],
        body,
    )
        .into_response())
}
