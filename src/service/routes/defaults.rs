//! `GET /api/v1/defaults`: what a client needs to know without retyping it:
//! the design and simulation defaults, the rider presets, the acceptance
//! check's grid, the built-in rule sets with their G limits, the danger-zone
//! kinds and the G colour scale. Every value comes from the library's
//! constants and the built-in rule sets, read once.

use super::AppState;
use crate::check::population::{
    DEFAULT_FRICTION, DEFAULT_RIDERS, DEFAULT_START_SPEEDS_MPS, default_friction,
};
use crate::check::request::{DEFAULT_BIN_M, DEFAULT_DISPATCH_GAP_M};
use crate::geometry::audit::DEFAULT_WALL_MARGIN_M;
use crate::geometry::design::{
    DEFAULT_FRICTION as DESIGN_FRICTION, DEFAULT_FRICTION_FULL, DEFAULT_OPEN_ANGLE_DEG,
    DEFAULT_TUBE_RADIUS_M,
};
use crate::report::colour::{self, ColourScale};
use crate::rider::{PRESETS, Rider};
use crate::safety::rulebook::{BUILT_IN, DEFAULT_ID, RuleBook};
use crate::safety::zones::{ZoneKind, ZoneKindInfo};
use crate::service::problem::Problem;
use crate::sim::SimOptions;
use crate::sim::options::Model;
use axum::Router;
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use serde::Serialize;
use std::sync::OnceLock;

/// How the answer may be kept: stored, but revalidated on every use (its
/// `ETag`, answered `304` while unchanged). It changes only with the
/// service's build, but a page of a new build must never be paired with an
/// older build's defaults kept for a while (its colour scale or zone kinds
/// missing).
pub const CACHE_CONTROL: &str = "no-cache";

pub fn router() -> Router<AppState> {
    Router::new().route("/api/v1/defaults", get(defaults))
}

/// The answer (openapi.yaml, `Defaults`).
#[derive(Debug, Clone, Serialize)]
pub struct Defaults {
    /// The service's version: the answer is the same for the same version.
    pub version: &'static str,
    /// What a design takes where it gives none.
    pub design: DesignDefaults,
    /// What a simulation takes where its `options` give none.
    pub options: OptionDefaults,
    /// The rider presets, by name.
    pub riders: Vec<RiderPreset>,
    /// The acceptance check's default population and settings.
    pub check: CheckDefaults,
    /// The id of the rule set a job is judged by unless it names another.
    pub default_rule_set: &'static str,
    /// The built-in rule sets.
    pub rule_sets: Vec<BuiltInRuleSet>,
    /// Every kind of danger zone: its name, family, whether it is a G level
    /// and what its figures mean (the page shows them as the report does).
    pub zone_kinds: Vec<ZoneKindInfo>,
    /// The G colour scale the report draws, as data the page applies to
    /// whatever limits a result was judged by (`report::colour`).
    pub colour_scale: ColourScale,
}

#[derive(Debug, Clone, Serialize)]
pub struct DesignDefaults {
    pub tube_radius_m: f64,
    pub open_angle_deg: f64,
    /// The default model's friction where a design gives none.
    pub friction: f64,
    /// ... in each model.
    pub friction_by_model: ByModel,
}

/// A default that differs between the models.
#[derive(Debug, Clone, Serialize)]
pub struct ByModel {
    pub full: f64,
    pub seed: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct OptionDefaults {
    /// The ride model, and the models there are.
    pub model: &'static str,
    pub models: Vec<&'static str>,
    pub rider: String,
    pub start_speed_mps: f64,
    pub start_s_m: f64,
    pub dt_s: f64,
    pub g_filter_hz: f64,
    pub max_time_s: f64,
    pub sample_interval_s: f64,
    /// The full model's time step, and the steps there are (the seed model
    /// always steps at `dt_s`).
    pub step: &'static str,
    pub steps: Vec<&'static str>,
}

#[derive(Debug, Clone, Serialize)]
pub struct RiderPreset {
    pub name: String,
    pub mass_kg: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct CheckDefaults {
    pub riders: Vec<&'static str>,
    /// The default model's friction grid.
    pub friction: Vec<f64>,
    /// The seed model's.
    pub seed_friction: Vec<f64>,
    pub start_speed_mps: Vec<f64>,
    /// Rides in the default grid (riders x friction x push-off speeds).
    pub cases: usize,
    pub bin_m: f64,
    pub dispatch_gap_m: f64,
    pub wall_margin_m: f64,
    /// The riders a check rides by default on a design built for each
    /// vehicle (`design.vehicle`), those of them that fit its chute.
    pub vehicle_riders: std::collections::BTreeMap<&'static str, &'static [&'static str]>,
}

/// A built-in rule set as a result names it, with the cut-off it judges G after.
#[derive(Debug, Clone, Serialize)]
pub struct BuiltInRuleSet {
    pub id: String,
    pub standard: String,
    pub version: String,
    pub title: String,
    pub informative: bool,
    /// The safe and never-exceed G levels (g); null for a body-axis set,
    /// which judges envelopes of G against duration instead.
    pub g_safe_g: Option<f64>,
    pub g_never_g: Option<f64>,
    pub filter_cutoff_hz: f64,
}

/// Builds the answer from the library's constants and built-in rule sets.
pub fn build() -> Result<Defaults, String> {
    let sim = SimOptions::default();
    let riders = PRESETS
        .iter()
        .map(|name| {
            Rider::preset(name)
                .map(|r| RiderPreset {
                    name: r.name,
                    mass_kg: r.mass_kg,
                })
                .ok_or_else(|| format!("the preset {name} is missing"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let rule_sets = BUILT_IN
        .iter()
        .map(|(id, text)| {
            let (book, applied) =
                RuleBook::from_toml(text, &[]).map_err(|e| format!("built-in {id}: {e}"))?;
            let info = book.info(applied);
            Ok(BuiltInRuleSet {
                id: info.id,
                standard: info.standard,
                version: info.version,
                title: info.title,
                informative: info.informative,
                g_safe_g: info.g_safe_g,
                g_never_g: info.g_never_g,
                filter_cutoff_hz: book.filter_cutoff_hz(),
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok(Defaults {
        version: env!("CARGO_PKG_VERSION"),
        design: DesignDefaults {
            tube_radius_m: DEFAULT_TUBE_RADIUS_M,
            open_angle_deg: DEFAULT_OPEN_ANGLE_DEG,
            friction: match sim.model {
                Model::Full => DEFAULT_FRICTION_FULL,
                Model::Seed => DESIGN_FRICTION,
            },
            friction_by_model: ByModel {
                full: DEFAULT_FRICTION_FULL,
                seed: DESIGN_FRICTION,
            },
        },
        options: OptionDefaults {
            model: sim.model.as_str(),
            models: Model::ALL.iter().map(|m| m.as_str()).collect(),
            rider: sim.rider.name,
            start_speed_mps: sim.start_speed_mps,
            start_s_m: sim.start_s_m,
            dt_s: sim.dt_s,
            g_filter_hz: sim.g_filter_hz,
            max_time_s: sim.max_time_s,
            sample_interval_s: sim.sample_interval_s,
            step: if sim.fixed_step { "fixed" } else { "adaptive" },
            steps: crate::sim::options::STEPS.to_vec(),
        },
        riders,
        check: CheckDefaults {
            riders: DEFAULT_RIDERS.to_vec(),
            friction: default_friction(sim.model).to_vec(),
            seed_friction: DEFAULT_FRICTION.to_vec(),
            start_speed_mps: DEFAULT_START_SPEEDS_MPS.to_vec(),
            cases: DEFAULT_RIDERS.len()
                * default_friction(sim.model).len()
                * DEFAULT_START_SPEEDS_MPS.len(),
            bin_m: DEFAULT_BIN_M,
            dispatch_gap_m: DEFAULT_DISPATCH_GAP_M,
            wall_margin_m: DEFAULT_WALL_MARGIN_M,
            vehicle_riders: crate::rider::Vehicle::ALL
                .into_iter()
                .map(|v| (v.as_str(), crate::check::population::vehicle_riders(v)))
                .collect(),
        },
        default_rule_set: DEFAULT_ID,
        rule_sets,
        zone_kinds: ZoneKind::ALL.into_iter().map(ZoneKind::info).collect(),
        colour_scale: colour::scale(),
    })
}

/// The answer as JSON text and its entity tag, built on the first request.
fn body() -> &'static Result<(String, String), String> {
    static BODY: OnceLock<Result<(String, String), String>> = OnceLock::new();
    BODY.get_or_init(|| {
        let text = build().and_then(|d| serde_json::to_string(&d).map_err(|e| e.to_string()))?;
        let tag = format!("\"{}\"", &crate::hash::sha256_hex(text.as_bytes())[..32]);
        Ok((text, tag))
    })
}

async fn defaults(request: HeaderMap) -> Result<Response, Problem> {
    let (text, tag) = body().as_ref().map_err(|e| Problem::internal(e))?;
    let unchanged = request
        .get_all(header::IF_NONE_MATCH)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .any(|t| t.trim() == tag || t.trim() == "*");
    let mut res = if unchanged {
        StatusCode::NOT_MODIFIED.into_response()
    } else {
        let mut res = text.as_str().into_response();
        res.headers_mut().insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        );
        res
    };
    let h = res.headers_mut();
    h.insert(
        header::CACHE_CONTROL,
        HeaderValue::from_static(CACHE_CONTROL),
    );
    if let Ok(v) = HeaderValue::from_str(tag) {
        h.insert(header::ETAG, v);
    }
    Ok(res)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_sets_and_presets_are_all_there() {
        let d = build().unwrap();
        let ids: Vec<&str> = d.rule_sets.iter().map(|r| r.id.as_str()).collect();
        let built_in: Vec<&str> = BUILT_IN.iter().map(|(id, _)| *id).collect();
        assert_eq!(ids, built_in);
        assert!(ids.contains(&d.default_rule_set));
        assert_eq!(d.riders.len(), PRESETS.len());
        assert!(PRESETS.contains(&d.options.rider.as_str()));
        assert_eq!(d.check.cases, 27);
    }
}
