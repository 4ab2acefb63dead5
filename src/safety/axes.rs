//! Body-axis rule sets in the style of ASTM F2291: each component of the G-load
//! in the rider's body frame (the series `gx`, `gy`, `gz`), low-passed, against
//! a duration envelope (`rules/astm-f2291.toml` is built in; informative only,
//! F2291 excludes water slides).
//!
//! # Judging a signal against an envelope, exactly
//! A level `a` is *sustained* for a duration `d` when the component stays at or
//! above `a` for `d` without a break. The envelope allows level `a` for `d` only
//! if `a <= limit(d)`, with `limit` non-increasing in `d`. For sample `i` let
//! `w_i` be the widest run of samples around `i` that are all at or above
//! `x[i]` (bounded by the nearest strictly smaller samples on either side, found
//! for every `i` at once with a monotone stack in O(n)); the level `x[i]` is then
//! sustained for `w_i · dt`. Since `limit` is non-increasing, the signal breaks
//! the envelope exactly when some `x[i] > limit(w_i · dt)`: checking every
//! level-duration pair the signal holds costs O(n), not O(n²).

use super::filter::zero_phase_lowpass;
use super::rules::{Cited, Filter, RuleSetError, Stall};
use super::zones::{DangerZone, Severity, ZoneKind};
use crate::sim::Series;
use serde::{Deserialize, Serialize};

/// The built-in ASTM F2291-style set, as shipped in `rules/astm-f2291.toml`.
pub const ASTM_F2291_TOML: &str = include_str!("../../rules/astm-f2291.toml");

/// Which body-frame series a rule judges.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Component {
    Gx,
    Gy,
    Gz,
}

/// Which sign of the component a rule judges.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    Positive,
    Negative,
    /// The magnitude, either sign.
    Both,
}

/// One duration envelope.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Envelope {
    /// Name used in messages and overrides (`gz_positive`).
    pub id: String,
    pub component: Component,
    pub direction: Direction,
    /// `[duration_s, limit_g]` in increasing duration, limits not increasing.
    pub points: Vec<[f64; 2]>,
    #[serde(flatten)]
    pub cited: Cited,
}

/// A body-axis rule set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisRuleSet {
    pub id: String,
    pub standard: String,
    /// The standard's edition, where the set names one.
    #[serde(default)]
    pub edition: Option<String>,
    pub version: String,
    pub title: String,
    /// True when the set is a second opinion outside its standard's scope.
    pub informative: bool,
    pub filter: Filter,
    pub envelope: Vec<Envelope>,
    pub ejection: Cited,
    pub stall: Stall,
}

impl Envelope {
    /// The level allowed for `duration_s` (g): linear between points, held
    /// beyond both ends.
    pub fn limit_g(&self, duration_s: f64) -> f64 {
        let p = &self.points;
        let first = p[0];
        if duration_s <= first[0] {
            return first[1];
        }
        for w in p.windows(2) {
            let ([d0, g0], [d1, g1]) = (w[0], w[1]);
            if duration_s <= d1 {
                let lam = if d1 > d0 {
                    (duration_s - d0) / (d1 - d0)
                } else {
                    1.0
                };
                return g0 + (g1 - g0) * lam;
            }
        }
        p[p.len() - 1][1]
    }

    /// The rule name written into zones (`DangerZone::rule` is static).
    pub fn rule_name(&self) -> &'static str {
        use Component::*;
        use Direction::*;
        match (self.component, self.direction) {
            (Gx, Positive) => "gx_positive",
            (Gx, Negative) => "gx_negative",
            (Gx, Both) => "gx",
            (Gy, Positive) => "gy_positive",
            (Gy, Negative) => "gy_negative",
            (Gy, Both) => "gy",
            (Gz, Positive) => "gz_positive",
            (Gz, Negative) => "gz_negative",
            (Gz, Both) => "gz",
        }
    }

    /// The judged signal: the component's chosen sign as a non-negative level.
    pub(crate) fn signal(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .map(|&v| match self.direction {
                Direction::Positive => v.max(0.0),
                Direction::Negative => (-v).max(0.0),
                Direction::Both => v.abs(),
            })
            .collect()
    }
}

impl AxisRuleSet {
    /// Reads and checks a body-axis rule set.
    pub fn from_toml(text: &str) -> Result<AxisRuleSet, RuleSetError> {
        Self::checked(toml::from_str(text).map_err(RuleSetError::document)?)
    }

    /// Reads and checks a body-axis rule set from the JSON form of its TOML,
    /// as the build writes it for the built-in sets.
    pub fn from_json(text: &str) -> Result<AxisRuleSet, RuleSetError> {
        Self::checked(serde_json::from_str(text).map_err(RuleSetError::document)?)
    }

    /// `rs` if its limits, envelopes and citations are sound.
    fn checked(rs: AxisRuleSet) -> Result<AxisRuleSet, RuleSetError> {
        if !(rs.filter.cutoff_hz.is_finite() && rs.filter.cutoff_hz >= 0.0) {
            return Err(RuleSetError::at(
                "filter.cutoff_hz",
                "must be a number >= 0",
            ));
        }
        if rs.envelope.is_empty() {
            return Err(RuleSetError::at(
                "envelope",
                "needs at least one [[envelope]]",
            ));
        }
        for (path, c) in [
            ("filter", &rs.filter.cited),
            ("ejection", &rs.ejection),
            ("stall", &rs.stall.cited),
        ] {
            c.check(path)?;
        }
        for e in &rs.envelope {
            e.cited.check(&format!("envelope.{}", e.id))?;
        }
        for e in &rs.envelope {
            // Paths as an override names them: an envelope by its id.
            let at = format!("envelope.{}.points", e.id);
            if e.points.is_empty() {
                return Err(RuleSetError::at(at, "must hold at least one point"));
            }
            let mut last = (0.0, f64::INFINITY);
            for (k, &[d, g]) in e.points.iter().enumerate() {
                if !(d.is_finite() && d > 0.0 && g.is_finite() && g > 0.0) {
                    return Err(RuleSetError::at(
                        format!("{at}.{k}"),
                        "duration and limit must be positive numbers",
                    ));
                }
                if d < last.0 || g > last.1 {
                    return Err(RuleSetError::at(
                        format!("{at}.{k}"),
                        "durations must increase and limits must not",
                    ));
                }
                last = (d, g);
            }
        }
        if !(rs.stall.window_s.is_finite() && rs.stall.window_s > 0.0) {
            return Err(RuleSetError::at(
                "stall.window_s",
                "must be a positive number",
            ));
        }
        if !(rs.stall.min_advance_m.is_finite() && rs.stall.min_advance_m >= 0.0) {
            return Err(RuleSetError::at(
                "stall.min_advance_m",
                "must be a number >= 0",
            ));
        }
        Ok(rs)
    }

    /// The built-in set.
    pub fn astm_f2291() -> Result<AxisRuleSet, RuleSetError> {
        AxisRuleSet::from_toml(ASTM_F2291_TOML)
    }

    /// Zones where a filtered body-axis component breaks its envelope, judged on
    /// the series (sampled every `interval_s`).
    pub fn envelope_zones(&self, series: &Series, interval_s: f64) -> Vec<DangerZone> {
        let fs = 1.0 / interval_s;
        let mut zones = Vec::new();
        for env in &self.envelope {
            let raw = match env.component {
                Component::Gx => &series.gx,
                Component::Gy => &series.gy,
                Component::Gz => &series.gz,
            };
            let filtered = zero_phase_lowpass(raw, fs, self.filter.cutoff_hz);
            let x = env.signal(&filtered);
            zones.extend(
                breaches(&x, interval_s, env)
                    .into_iter()
                    .map(|b| b.zone(series, env, &self.standard)),
            );
        }
        zones
    }
}

/// A stretch of samples `lo..=hi` where the envelope is broken; the worst
/// breach inside is level `level_g` (at sample `at`) sustained `duration_s`
/// against `limit_g`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Breach {
    pub lo: usize,
    pub hi: usize,
    /// The sample holding the worst level.
    pub at: usize,
    pub level_g: f64,
    pub duration_s: f64,
    pub limit_g: f64,
}

/// Every breach of `env` by the non-negative signal `x` sampled every `dt`
/// seconds, overlapping ones merged (module docs).
pub fn breaches(x: &[f64], dt: f64, env: &Envelope) -> Vec<Breach> {
    let n = x.len();
    // Nearest strictly smaller sample on each side (n / none = the ends).
    let mut left = vec![0usize; n];
    let mut right = vec![n; n];
    let mut stack: Vec<usize> = Vec::with_capacity(n);
    for i in 0..n {
        while stack.last().is_some_and(|&j| x[j] >= x[i]) {
            stack.pop();
        }
        left[i] = stack.last().map_or(0, |&j| j + 1);
        stack.push(i);
    }
    stack.clear();
    for i in (0..n).rev() {
        while stack.last().is_some_and(|&j| x[j] >= x[i]) {
            stack.pop();
        }
        right[i] = stack.last().map_or(n, |&j| j);
        stack.push(i);
    }
    let mut found: Vec<Breach> = Vec::new();
    for i in 0..n {
        let duration_s = (right[i] - left[i]) as f64 * dt;
        let limit_g = env.limit_g(duration_s);
        if x[i] > limit_g {
            found.push(Breach {
                at: i,
                lo: left[i],
                hi: right[i] - 1,
                level_g: x[i],
                duration_s,
                limit_g,
            });
        }
    }
    // One zone per stretch: breaches overlapping or less than MERGE_S apart.
    found.sort_by_key(|b| b.lo);
    let near = (MERGE_S / dt).round() as usize;
    let mut out: Vec<Breach> = Vec::new();
    for b in found {
        match out.last_mut() {
            Some(prev) if b.lo <= prev.hi + near => {
                let (lo, hi) = (prev.lo, prev.hi.max(b.hi));
                if b.level_g / b.limit_g > prev.level_g / prev.limit_g {
                    *prev = b;
                }
                prev.lo = lo;
                prev.hi = hi;
            }
            _ => out.push(b),
        }
    }
    out
}

/// Breaches closer than this in time are one zone (s).
pub const MERGE_S: f64 = 0.25;

impl Breach {
    fn zone(&self, series: &Series, env: &Envelope, standard: &str) -> DangerZone {
        let s = &series.s_m[self.lo..=self.hi];
        let (from_m, to_m) = s
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let sign = match env.direction {
            Direction::Positive => "+",
            Direction::Negative => "-",
            Direction::Both => "|",
        };
        let name = format!(
            "{sign}{:?}{}",
            env.component,
            if sign == "|" { "|" } else { "" }
        );
        DangerZone {
            kind: ZoneKind::GEnvelope,
            severity: Severity::Fail,
            from_m,
            to_m,
            t_from_s: series.t_s[self.lo],
            t_to_s: series.t_s[self.hi],
            peak_g: self.level_g,
            peak_at_m: series.s_m[self.at],
            duration_s: self.duration_s,
            rule: env.rule_name(),
            reason: format!(
                "{name} held {:.2} g for {:.2} s, above the {:.2} g allowed for that long ({}; {}, confidence {})",
                self.level_g,
                self.duration_s,
                self.limit_g,
                standard,
                env.cited.short(),
                env.cited.confidence
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gz_plus() -> Envelope {
        AxisRuleSet::astm_f2291().unwrap().envelope.remove(0)
    }

    #[test]
    fn limit_follows_the_rohde_points() {
        let e = gz_plus();
        assert_eq!(e.limit_g(0.5), 6.0);
        assert!((e.limit_g(1.5) - 5.0).abs() < 1e-12);
        assert_eq!(e.limit_g(3.0), 4.0);
        assert!((e.limit_g(4.5) - 3.5).abs() < 1e-12);
        assert_eq!(e.limit_g(30.0), 2.0);
    }

    #[test]
    fn a_plateau_breaks_only_when_held_too_long() {
        let e = gz_plus();
        let dt = 0.01;
        // 3.5 g for 3 s is inside (4 g allowed for 2-4 s)...
        let ok: Vec<f64> = (0..600)
            .map(|i| if (100..400).contains(&i) { 3.5 } else { 1.0 })
            .collect();
        assert!(breaches(&ok, dt, &e).is_empty());
        // ... 3.5 g for 6 s is not (3 g allowed for 5-11.8 s).
        let bad: Vec<f64> = (0..900)
            .map(|i| if (100..700).contains(&i) { 3.5 } else { 1.0 })
            .collect();
        let b = breaches(&bad, dt, &e);
        assert_eq!(b.len(), 1);
        assert_eq!((b[0].lo, b[0].hi), (100, 699));
        assert!((b[0].duration_s - 6.0).abs() < 1e-9);
        assert_eq!(b[0].limit_g, 3.0);
    }

    #[test]
    fn the_stack_agrees_with_brute_force() {
        // Against every window directly: the level a window holds is its minimum.
        let e = Envelope {
            points: vec![[0.05, 2.0], [0.2, 1.2]],
            ..gz_plus()
        };
        let dt = 0.01;
        let x: Vec<f64> = (0..200)
            .map(|i| 1.0 + (i as f64 * 0.37).sin().abs() * 1.3)
            .collect();
        let mut brute = false;
        for a in 0..x.len() {
            let mut m = f64::INFINITY;
            for (w, &v) in x[a..].iter().enumerate() {
                m = m.min(v);
                brute |= m > e.limit_g((w + 1) as f64 * dt);
            }
        }
        assert!(brute, "the test signal must break the envelope");
        assert_eq!(!breaches(&x, dt, &e).is_empty(), brute);
        let calm: Vec<f64> = x.iter().map(|v| v.min(1.19)).collect();
        assert!(breaches(&calm, dt, &e).is_empty());
    }
}
