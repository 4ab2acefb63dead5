//! `/api/v1/examples`: the example designs, embedded in the binary so that it
//! works from any directory.

use super::AppState;
use crate::service::extract::Segment;
use crate::service::problem::Problem;

use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use serde_json::{Value, json};

/// (name, design JSON).
pub const EXAMPLES: &[(&str, &str)] = &[
    (
        "family-tube",
        include_str!("../../../examples/designs/family-tube.json"),
    ),
    (
        "family-short",
        include_str!("../../../examples/designs/family-short.json"),
    ),
    (
        "speed-slide",
        include_str!("../../../examples/designs/speed-slide.json"),
    ),
    (
        "helix-points",
        include_str!("../../../examples/designs/helix-points.json"),
    ),
    (
        "half-pipe",
        include_str!("../../../examples/designs/half-pipe.json"),
    ),
];

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/api/v1/examples", get(list))
        .route("/api/v1/examples/{name}", get(one))
}

async fn list() -> Json<Value> {
    let items: Vec<Value> = EXAMPLES
        .iter()
        .map(|(name, text)| {
            let v: Value = serde_json::from_str(text).unwrap_or(Value::Null);
            json!({
                "name": name,
                "title": v.get("name").cloned().unwrap_or(Value::Null),
                "description": v.get("description").cloned().unwrap_or(Value::Null),
                "href": format!("/api/v1/examples/{name}"),
            })
        })
        .collect();
    Json(json!({ "examples": items }))
}

async fn one(Segment(name): Segment) -> Result<Response, Problem> {
    let name = name.strip_suffix(".json").unwrap_or(&name);
    let (_, text) = EXAMPLES.iter().find(|(n, _)| *n == name).ok_or_else(|| {
        let names: Vec<&str> = EXAMPLES.iter().map(|e| e.0).collect();
        Problem::not_found(format!(
            "no example named {name}; there are {}",
            names.join(", ")
        ))
    })?;
    let mut res = (*text).into_response();
    res.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/json"),
    );
    Ok(res)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Design;

    #[test]
    fn every_file_in_examples_designs_is_offered() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/designs");
        let mut files: Vec<String> = std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter_map(|e| {
                e.file_name()
                    .to_str()?
                    .strip_suffix(".json")
                    .map(String::from)
            })
            .collect();
        files.sort();
        let mut offered: Vec<String> = EXAMPLES.iter().map(|e| e.0.to_string()).collect();
        offered.sort();
        assert!(!files.is_empty());
        assert_eq!(files, offered);
    }

    #[test]
    fn every_example_is_a_valid_design() {
        for (name, text) in EXAMPLES {
            assert!(Design::from_json_str(text).is_ok(), "{name}");
        }
    }
}
