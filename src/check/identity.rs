//! What identifies a check for an inspector: when it ran, and the SHA-256 of
//! the design as submitted and as resolved (the axis and cross-sections the
//! rides ran on), so that the same geometry posted as CSV or as JSON is
//! recognisably the same design.

use crate::geometry::Section;
use crate::geometry::design::{AxisSpec, Design, ElementKind};
use crate::hash::sha256_hex;
use serde_json::{Value, json};

/// The environment variable that pins the check's time (seconds since the
/// Unix epoch), the reproducible-builds convention; the golden set sets it.
pub const SOURCE_DATE_EPOCH: &str = "SOURCE_DATE_EPOCH";

/// The design's two hashes (docs/contract.md, "The check").
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DesignHashes {
    /// The design as submitted: the file's bytes (command line), or the
    /// `design` member's canonical JSON (HTTP, which receives no file).
    pub submitted: String,
    /// The resolved design: [`resolved`] written as canonical JSON.
    pub resolved: String,
}

/// -0 and 0 are one number here.
fn num(x: f64) -> Value {
    json!(x + 0.0)
}

fn section(s: &Section) -> Value {
    json!({
        "tube_radius_m": num(s.tube_radius_m),
        "open_angle_deg": num(s.open_angle_rad.to_degrees()),
        // Null: the design gives none, so each model takes its own default.
        "friction": (!s.friction_is_default).then(|| num(s.friction)),
        "water_flow_lps": s.water_flow_lps.map(num),
    })
}

/// The resolved design: the axis as the rides take it (the element list with
/// its start, or the centreline's points) with every element's or section's
/// cross-section after the design's defaults, and the measured friction
/// where the design records one (a check spreads its population about it),
/// and the vehicle where the design names one (a check's default riders).
/// The name, description and the rest of the metadata are left out: they
/// do not change a ride, and a CSV has none. A design with no measured
/// friction has no `measured_friction` key, so its hash is what it was
/// before the key existed.
pub fn resolved(d: &Design) -> Value {
    let mut v = axis(d);
    if let (Some(m), Some(obj)) = (&d.measured_friction, v.as_object_mut()) {
        obj.insert("measured_friction".into(), num(m.value));
    }
    // The vehicle picks a check's default riders; absent, the key is too,
    // so a design without one keeps its hash.
    if let (Some(vehicle), Some(obj)) = (d.vehicle, v.as_object_mut()) {
        obj.insert("vehicle".into(), vehicle.as_str().into());
    }
    v
}

/// The axis and cross-sections of [`resolved`].
fn axis(d: &Design) -> Value {
    match &d.spec {
        AxisSpec::Elements { start, elements } => json!({
            "axis": "elements",
            "start": {
                "position_m": start.position_m.iter().map(|&c| num(c)).collect::<Vec<_>>(),
                "heading_deg": num(start.heading_deg),
                "slope_deg": num(start.slope_deg),
            },
            "elements": elements.iter().map(|e| {
                let mut v = match e.kind {
                    ElementKind::Straight { length_m } => {
                        json!({"type": "straight", "length_m": num(length_m)})
                    }
                    ElementKind::Bend { bend_radius_m, angle_deg, turn_deg } => json!({
                        "type": "bend", "bend_radius_m": num(bend_radius_m),
                        "angle_deg": num(angle_deg), "turn_deg": num(turn_deg),
                    }),
                };
                v["section"] = section(&e.overrides.apply(&d.defaults));
                v
            }).collect::<Vec<_>>(),
        }),
        AxisSpec::Points {
            points, sections, ..
        } => json!({
            "axis": "points",
            // The tolerance the axis was fitted with: the points alone do not
            // fix the axis. Units and up axis are in the points already.
            "smoothing_m": d.points_fit.as_ref().map(|f| num(f.smoothing_m)),
            "points": points.iter().map(|p| p.iter().map(|&c| num(c)).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "section": section(&d.defaults),
            "sections": sections.iter().map(|s| json!({
                "from_m": num(s.from_m),
                "to_m": num(s.to_m),
                "section": section(&s.overrides.apply(&d.defaults)),
            })).collect::<Vec<_>>(),
        }),
    }
}

/// SHA-256 of [`resolved`] as canonical JSON (keys sorted, no spaces).
pub fn resolved_sha256(d: &Design) -> String {
    sha256_hex(
        serde_json::to_string(&resolved(d))
            .unwrap_or_default()
            .as_bytes(),
    )
}

/// The time of the check, RFC 3339 in UTC to the second: `SOURCE_DATE_EPOCH`
/// when set to a whole number of seconds (so that a report can be made
/// again byte for byte), else the clock.
pub fn checked_at() -> String {
    let pinned = std::env::var(SOURCE_DATE_EPOCH)
        .ok()
        .and_then(|v| v.trim().parse::<i64>().ok());
    let unix_s = pinned.unwrap_or_else(|| {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs() as i64)
    });
    crate::time::rfc3339(unix_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_resolved_hash_ignores_names_and_spelled_out_defaults() {
        let pts = json!([[0, 0, 3], [1, 0, 2.5], [2, 0, 2], [3, 0, 1.5]]);
        let a = Design::from_json(&json!({"name": "a", "points": pts})).unwrap();
        let b = Design::from_json(&json!({"name": "b", "description": "x",
            "tube_radius_m": 0.5, "open_angle_deg": 180, "points": pts}))
        .unwrap();
        let c = Design::from_json(&json!({"points": pts, "tube_radius_m": 0.6})).unwrap();
        assert_eq!(resolved_sha256(&a), resolved_sha256(&b));
        assert_ne!(resolved_sha256(&a), resolved_sha256(&c));
    }
}
