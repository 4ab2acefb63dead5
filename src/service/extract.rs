//! Extractors whose every rejection is one of our problems: a JSON body
//! (content type, size limit, syntax) and query parameters.

use super::problem::Problem;
use axum::body::Bytes;
use axum::extract::{FromRequest, FromRequestParts, Request};
use axum::http::{header, request::Parts};
use serde::de::DeserializeOwned;
use serde_json::Value;

/// A request body that is `application/json` (or `+json`), within the body
/// limit, and syntactically JSON. What it means is checked by the handler.
pub struct JsonBody(pub Value);

/// Whether a `Content-Type` names JSON: `application/json` or `application/*+json`,
/// with any parameters (`; charset=utf-8`).
pub fn is_json_content_type(ct: &str) -> bool {
    let essence = ct
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase();
    essence == "application/json"
        || (essence.starts_with("application/") && essence.ends_with("+json"))
}

impl<S: Send + Sync> FromRequest<S> for JsonBody {
    type Rejection = Problem;

    async fn from_request(req: Request, state: &S) -> Result<Self, Problem> {
        let ct = req
            .headers()
            .get(header::CONTENT_TYPE)
            .map(|v| v.to_str().unwrap_or("(not text)").to_string());
        match ct.as_deref() {
            Some(c) if is_json_content_type(c) => {}
            other => return Err(Problem::unsupported_media_type(other)),
        }
        let limit = req
            .extensions()
            .get::<BodyLimit>()
            .map_or(usize::MAX, |l| l.0);
        let bytes = Bytes::from_request(req, state).await.map_err(|e| {
            if e.status() == axum::http::StatusCode::PAYLOAD_TOO_LARGE {
                Problem::payload_too_large(limit)
            } else {
                Problem::malformed_json(format!("cannot read the body: {e}"))
            }
        })?;
        if bytes.is_empty() {
            return Err(Problem::malformed_json("the body is empty".into()));
        }
        serde_json::from_slice(&bytes)
            .map(JsonBody)
            .map_err(|e| Problem::malformed_json(format!("not valid JSON: {e}")))
    }
}

/// The body limit in force, put in the request extensions by the router so
/// that a 413 can name it.
#[derive(Debug, Clone, Copy)]
pub struct BodyLimit(pub usize);

/// Query parameters; unknown ones and bad values are a 400 problem.
pub struct Query<T>(pub T);

impl<T: DeserializeOwned, S: Send + Sync> FromRequestParts<S> for Query<T> {
    type Rejection = Problem;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, Problem> {
        axum::extract::Query::<T>::try_from_uri(&parts.uri)
            .map(|q| Query(q.0))
            .map_err(|e| Problem::bad_query(e.body_text()))
    }
}

/// A query number that must be finite and within `[min, max]`.
pub fn check_range(name: &str, x: f64, min: f64, max: f64) -> Result<f64, Problem> {
    if x.is_finite() && x >= min && x <= max {
        Ok(x)
    } else {
        Err(Problem::bad_query(format!(
            "{name} must be a number between {min} and {max}, got {x}"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_content_types() {
        assert!(is_json_content_type("application/json"));
        assert!(is_json_content_type("Application/JSON; charset=utf-8"));
        assert!(is_json_content_type("application/vnd.slide+json"));
        assert!(!is_json_content_type("text/plain"));
        assert!(!is_json_content_type("application/jsonx"));
        assert!(!is_json_content_type(""));
    }
}
