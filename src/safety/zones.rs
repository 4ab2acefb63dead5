//! Danger zones: stretches of the ride that break, or come near, a rule, located
//! in chute length and time. G is judged on the filtered signal at every step.

use super::rules::{Cited, RuleSet, Stall};
use crate::sim::{Outcome, Ride};
use serde::Serialize;

/// What a zone is about (docs/contract.md, "`danger_zones`"; the first six
/// are the contract's from the start).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ZoneKind {
    /// G above the never-exceed limit (4.0 g).
    GLimit,
    /// G above 2.6 g for 0.1 s or longer.
    GDuration,
    /// G above 2.6 g for less than 0.1 s.
    GBrief,
    /// No contact with the wall at all.
    Airborne,
    /// Left an open section over its rim.
    Ejection,
    /// Stopped in the chute.
    Stall,
    /// The rider turned over (body tilt above 90°).
    Rollover,
    /// Exit speed above the run-out limit.
    ExitSpeed,
    /// The ride did not finish within `max_time_s`.
    TimeLimit,
    /// The model left its range (see `Outcome::Diverged`).
    Diverged,
    /// A body-axis G component above its duration envelope (ASTM F2291 style).
    GEnvelope,
}

/// What a zone's figures mean, so that every view shows the same: the
/// report's table, the page's table and markers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// A G level: its peak G and how long it lasted.
    PeakG,
    /// A flight: how long there was no contact.
    NoContact,
    /// Judged at one place on speed: the exit speed, no G, no duration.
    ExitSpeed,
    /// An event over a stretch (a stall, an ejection, a rollover): its
    /// duration, no G.
    Duration,
    /// The ride's end (out of time, or the model out of its range): neither.
    Nothing,
}

/// A zone kind as `GET /api/v1/defaults` publishes it for the page.
#[derive(Debug, Clone, Serialize)]
pub struct ZoneKindInfo {
    pub kind: &'static str,
    /// The name a person reads (`exit speed`, `time limit`).
    pub label: &'static str,
    /// The rule family a milder or stricter form of it belongs to (`g`,
    /// `airborne`), null where it stands alone.
    pub family: Option<&'static str>,
    /// Whether it is a G level: the axis colour shows those, the markers
    /// the others.
    pub g_level: bool,
    pub measure: Measure,
}

impl ZoneKind {
    pub const ALL: [ZoneKind; 11] = [
        ZoneKind::GLimit,
        ZoneKind::GDuration,
        ZoneKind::GBrief,
        ZoneKind::Airborne,
        ZoneKind::Ejection,
        ZoneKind::Stall,
        ZoneKind::Rollover,
        ZoneKind::ExitSpeed,
        ZoneKind::TimeLimit,
        ZoneKind::Diverged,
        ZoneKind::GEnvelope,
    ];

    /// The kind named `s` (its `as_str`).
    pub fn parse(s: &str) -> Option<ZoneKind> {
        ZoneKind::ALL.into_iter().find(|k| k.as_str() == s)
    }

    /// The name a person reads.
    pub fn label(self) -> &'static str {
        match self {
            ZoneKind::GLimit => "G above never-exceed",
            ZoneKind::GDuration => "G too long",
            ZoneKind::GBrief => "G brief",
            ZoneKind::Airborne => "airborne",
            ZoneKind::Ejection => "ejection",
            ZoneKind::Stall => "stall",
            ZoneKind::Rollover => "rollover",
            ZoneKind::ExitSpeed => "exit speed",
            ZoneKind::TimeLimit => "time limit",
            ZoneKind::Diverged => "diverged",
            ZoneKind::GEnvelope => "G envelope",
        }
    }

    /// The rule a zone kind is a milder or stricter form of: the G limits
    /// (`g_brief`, `g_duration`, `g_limit`) are one family, `airborne`
    /// warnings and failures another; other kinds stand alone.
    pub fn family(self) -> Option<&'static str> {
        match self {
            ZoneKind::GBrief | ZoneKind::GDuration | ZoneKind::GLimit => Some("g"),
            ZoneKind::Airborne => Some("airborne"),
            _ => None,
        }
    }

    /// Whether it judges a G level (the axis colour shows those).
    pub fn g_level(self) -> bool {
        self.measure() == Measure::PeakG
    }

    /// What its figures mean.
    pub fn measure(self) -> Measure {
        match self {
            ZoneKind::GLimit | ZoneKind::GDuration | ZoneKind::GBrief | ZoneKind::GEnvelope => {
                Measure::PeakG
            }
            ZoneKind::Airborne => Measure::NoContact,
            ZoneKind::ExitSpeed => Measure::ExitSpeed,
            ZoneKind::Ejection | ZoneKind::Stall | ZoneKind::Rollover => Measure::Duration,
            ZoneKind::TimeLimit | ZoneKind::Diverged => Measure::Nothing,
        }
    }

    /// As published for the page.
    pub fn info(self) -> ZoneKindInfo {
        ZoneKindInfo {
            kind: self.as_str(),
            label: self.label(),
            family: self.family(),
            g_level: self.g_level(),
            measure: self.measure(),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            ZoneKind::GLimit => "g_limit",
            ZoneKind::GDuration => "g_duration",
            ZoneKind::GBrief => "g_brief",
            ZoneKind::Airborne => "airborne",
            ZoneKind::Ejection => "ejection",
            ZoneKind::Stall => "stall",
            ZoneKind::Rollover => "rollover",
            ZoneKind::ExitSpeed => "exit_speed",
            ZoneKind::TimeLimit => "time_limit",
            ZoneKind::Diverged => "diverged",
            ZoneKind::GEnvelope => "g_envelope",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    Warning,
    Fail,
}

/// One danger zone (docs/contract.md, "`danger_zones`").
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DangerZone {
    pub kind: ZoneKind,
    pub severity: Severity,
    /// Chute length where it starts and ends (m).
    pub from_m: f64,
    pub to_m: f64,
    /// Time where it starts and ends (s).
    pub t_from_s: f64,
    pub t_to_s: f64,
    /// Highest filtered G inside it.
    pub peak_g: f64,
    /// Where that peak is (m).
    pub peak_at_m: f64,
    pub duration_s: f64,
    /// The rule-set entry it is judged by (`g_brief`, `airborne`, ...).
    pub rule: &'static str,
    /// One sentence a reviewer can act on.
    pub reason: String,
}

/// Finds every zone of `ride`, G judged on `g_filtered` (one value per step),
/// in order of time (then kind).
pub fn find(ride: &Ride, g_filtered: &[f64], rules: &RuleSet) -> Vec<DangerZone> {
    let mut zones = g_zones(ride, g_filtered, rules);
    zones.extend(airborne_zones(ride, g_filtered, rules));
    zones.extend(rollover_zones(ride, g_filtered, rules));
    zones.extend(outcome_zones(
        ride,
        g_filtered,
        &rules.ejection,
        &rules.stall,
    ));
    zones.extend(exit_speed_zone(ride, g_filtered, rules));
    zones.sort_by(|a, b| a.t_from_s.total_cmp(&b.t_from_s).then(a.kind.cmp(&b.kind)));
    let covered = covered_warnings(
        &zones
            .iter()
            .map(|z| (z.kind.as_str(), z.severity, z.from_m, z.to_m))
            .collect::<Vec<_>>(),
    );
    let mut covered = covered.into_iter();
    zones.retain(|_| !covered.next().unwrap_or(false));
    zones.iter_mut().for_each(DangerZone::keep_on_the_chute);
    zones
}

impl DangerZone {
    /// Places the zone on the chute, which starts at 0 m: a rider's centre
    /// can sit a few millimetres behind the start (one that never moves
    /// settles there), which would read "-0.0 m".
    fn keep_on_the_chute(&mut self) {
        let on = |v: f64| if v > 0.0 { v } else { 0.0 };
        self.from_m = on(self.from_m);
        self.to_m = on(self.to_m);
        self.peak_at_m = on(self.peak_at_m);
    }
}

/// The family of the kind named `kind` ([`ZoneKind::family`]).
fn family(kind: &str) -> Option<&'static str> {
    ZoneKind::parse(kind).and_then(ZoneKind::family)
}

/// Which of `zones` (kind, severity, from_m, to_m) are warnings that a failing
/// zone of the same family covers (their stretches overlap): one stretch, one
/// message, the failing one (a `g_brief` "allowed" beside a `g_limit` over
/// the same metres would contradict it). True where the zone is to go.
pub fn covered_warnings(zones: &[(&str, Severity, f64, f64)]) -> Vec<bool> {
    zones
        .iter()
        .map(|&(kind, sev, from, to)| {
            sev == Severity::Warning
                && family(kind).is_some_and(|f| {
                    zones.iter().any(|&(k, s, a, b)| {
                        s == Severity::Fail && family(k) == Some(f) && from <= b && a <= to
                    })
                })
        })
        .collect()
}

/// The highest of `g` over steps `i..=j` and where it is (the first of equal
/// peaks).
fn peak(g: &[f64], s: &[f64], i: usize, j: usize) -> (f64, f64) {
    (i..=j).fold(
        (f64::MIN, s[i]),
        |m, k| {
            if g[k] > m.0 { (g[k], s[k]) } else { m }
        },
    )
}

/// G above the safe limit (briefly: a warning; for the brief limit's
/// duration or longer: a failure), then above the never-exceed limit.
fn g_zones(ride: &Ride, g_filtered: &[f64], rules: &RuleSet) -> Vec<DangerZone> {
    let (dt, s, end_t) = (ride.dt_s, &ride.steps.s_m, ride.end_t_s);
    let mut zones = Vec::new();
    let safe = rules.g_safe.limit_g;
    let brief_max = rules.g_brief_max_s();
    for run in runs_above(g_filtered, safe, dt, s, end_t) {
        let (pk, at) = peak(g_filtered, s, run.i, run.j);
        let long = run.duration >= brief_max;
        let (kind, severity, rule, reason) = if long {
            (
                ZoneKind::GDuration,
                Severity::Fail,
                "g_brief",
                format!(
                    "G above {safe} g for {:.3} s (peak {pk:.2} g); above {safe} g is allowed only for less than {brief_max} s ({})",
                    run.duration,
                    rules.g_brief.cited.short()
                ),
            )
        } else {
            // Above the never-exceed limit the run also gives a g_limit zone,
            // which covers this one; never call such a peak allowed.
            let verdict = if pk > rules.g_never.limit_g {
                format!(
                    "not allowed, being above the never-exceed {} g",
                    rules.g_never.limit_g
                )
            } else {
                format!("allowed, being shorter than {brief_max} s")
            };
            (
                ZoneKind::GBrief,
                Severity::Warning,
                "g_brief",
                format!(
                    "G above {safe} g for {:.3} s (peak {pk:.2} g): {verdict}",
                    run.duration
                ),
            )
        };
        zones.push(run.zone(kind, severity, pk, at, rule, reason));
    }
    let never = rules.g_never.limit_g;
    for run in runs_above(g_filtered, never, dt, s, end_t) {
        let (pk, at) = peak(g_filtered, s, run.i, run.j);
        let reason = format!(
            "G reached {pk:.2} g, above the never-exceed {never} g for {:.3} s ({})",
            run.duration,
            rules.g_never.cited.short()
        );
        zones.push(run.zone(ZoneKind::GLimit, Severity::Fail, pk, at, "g_never", reason));
    }
    zones
}

/// Stretches with no contact at all, from the report threshold on; a
/// failure when longer than allowed.
fn airborne_zones(ride: &Ride, g_filtered: &[f64], rules: &RuleSet) -> Vec<DangerZone> {
    let (dt, s, end_t) = (ride.dt_s, &ride.steps.s_m, ride.end_t_s);
    let mut zones = Vec::new();
    for (i, j) in no_contact_runs(&ride.steps.contacts) {
        let (t_from, t_to) = airborne_times(i, j, dt, end_t);
        let duration = t_to - t_from;
        if duration >= rules.airborne.report_min_duration_s {
            let (pk, at) = peak(g_filtered, s, i, j);
            let fail = duration > rules.airborne.max_duration_s;
            let reason = format!(
                "no contact with the wall for {duration:.3} s (a warning up to {} s, a failure beyond; {})",
                rules.airborne.max_duration_s,
                rules.airborne.cited.short()
            );
            let (lo, hi) = span(s, i, j);
            zones.push(DangerZone {
                kind: ZoneKind::Airborne,
                severity: if fail {
                    Severity::Fail
                } else {
                    Severity::Warning
                },
                from_m: lo,
                to_m: hi,
                t_from_s: t_from,
                t_to_s: t_to,
                peak_g: pk,
                peak_at_m: at,
                duration_s: duration,
                rule: "airborne",
                reason,
            });
        }
    }
    zones
}

/// The maximal runs of steps `i..=j` with no contact at all.
fn no_contact_runs(c: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        if c[i] != 0 {
            i += 1;
            continue;
        }
        let mut j = i;
        while j + 1 < c.len() && c[j + 1] == 0 {
            j += 1;
        }
        out.push((i, j));
        i = j + 1;
    }
    out
}

/// When a run of steps `i..=j` without contact starts and ends (s): half a
/// step either side, within the ride.
fn airborne_times(i: usize, j: usize, dt: f64, end_t: f64) -> (f64, f64) {
    let t_from = (i as f64 * dt - 0.5 * dt).max(0.0);
    (t_from, (j as f64 * dt + 0.5 * dt).min(end_t.max(t_from)))
}

/// Every flight of `ride` (a run of steps with no contact at all) as the
/// airborne zones measure it: its first and last step and its duration (s).
pub fn flights(ride: &Ride) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
    no_contact_runs(&ride.steps.contacts)
        .into_iter()
        .map(|(i, j)| {
            let (t_from, t_to) = airborne_times(i, j, ride.dt_s, ride.end_t_s);
            (i, j, t_to - t_from)
        })
}

/// The first of the longest of `(duration, at)` pairs.
fn longest(it: impl Iterator<Item = (f64, f64)>) -> Option<(f64, f64)> {
    it.fold(None, |m: Option<(f64, f64)>, x| match m {
        Some(m) if m.0 >= x.0 => Some(m),
        _ => Some(x),
    })
}

/// The longest stretch of `g` above `limit` as the G zones measure it:
/// its duration (s) and where it starts (m); `None` when `g` never exceeds it.
pub fn longest_above(ride: &Ride, g: &[f64], limit: f64) -> Option<(f64, f64)> {
    let runs = runs_above(g, limit, ride.dt_s, &ride.steps.s_m, ride.end_t_s);
    longest(runs.into_iter().map(|r| (r.duration, r.from_m)))
}

/// The longest stretch without contact as the airborne zones measure it,
/// however short: its duration (s) and where it starts (m).
pub fn longest_airborne(ride: &Ride) -> Option<(f64, f64)> {
    let s = &ride.steps.s_m;
    longest(
        no_contact_runs(&ride.steps.contacts)
            .into_iter()
            .map(|(i, j)| {
                let (a, b) = airborne_times(i, j, ride.dt_s, ride.end_t_s);
                (b - a, span(s, i, j).0)
            }),
    )
}

/// Stretches where the rider turned over, judged on the series samples.
fn rollover_zones(ride: &Ride, g_filtered: &[f64], rules: &RuleSet) -> Vec<DangerZone> {
    let (dt, s) = (ride.dt_s, &ride.steps.s_m);
    let ser = &ride.series;
    let max_tilt = rules.rollover.max_tilt_deg;
    let mut zones = Vec::new();
    let mut k = 0;
    while k < ser.len() {
        if ser.body_tilt_deg[k] <= max_tilt {
            k += 1;
            continue;
        }
        let mut m = k;
        while m + 1 < ser.len() && ser.body_tilt_deg[m + 1] > max_tilt {
            m += 1;
        }
        let (lo, hi) = span(&ser.s_m, k, m);
        let worst = ser.body_tilt_deg[k..=m].iter().copied().fold(0.0, f64::max);
        let (i0, i1) = (
            ((ser.t_s[k] / dt) as usize).min(s.len() - 1),
            ((ser.t_s[m] / dt) as usize).min(s.len() - 1),
        );
        let (pk, at) = peak(g_filtered, s, i0, i1);
        zones.push(DangerZone {
            kind: ZoneKind::Rollover,
            severity: rules.rollover.severity,
            from_m: lo,
            to_m: hi,
            t_from_s: ser.t_s[k],
            t_to_s: ser.t_s[m],
            peak_g: pk,
            peak_at_m: at,
            duration_s: ser.t_s[m] - ser.t_s[k],
            rule: "rollover",
            reason: format!(
                "the rider turned over, up to {worst:.0}° from lying on the back (limit {max_tilt}°): loss of riding position"
            ),
        });
        k = m + 1;
    }
    zones
}

/// Leaving the chute faster than the run-out allows.
fn exit_speed_zone(ride: &Ride, g_filtered: &[f64], rules: &RuleSet) -> Option<DangerZone> {
    if ride.outcome != Outcome::Exited {
        return None;
    }
    let v = ride.exit_speed_mps.unwrap_or(0.0);
    let max_v = rules.run_out.max_exit_speed_mps;
    (v > max_v).then(|| {
        end_zone(
            ride,
            g_filtered,
            (ZoneKind::ExitSpeed, "run_out"),
            format!(
                "exit speed {v:.2} m/s exceeds {max_v} m/s into the run-out ({})",
                rules.run_out.cited.short()
            ),
            (ride.slide_length_m, ride.slide_length_m),
            ride.end_t_s,
        )
    })
}

/// The zones every rule set shares, from how the ride ended: ejection, stall,
/// time limit and divergence (all failures).
pub fn outcome_zones(
    ride: &Ride,
    g_filtered: &[f64],
    ejection: &Cited,
    stall: &Stall,
) -> Vec<DangerZone> {
    let mut zones = Vec::new();
    let end_t = ride.end_t_s;
    if let Some(e) = ride.ejection {
        zones.push(end_zone(
            ride,
            g_filtered,
            (ZoneKind::Ejection, "ejection"),
            format!(
                "the rider left the open section over its rim at {:.1} m ({})",
                e.to_m,
                ejection.short()
            ),
            (e.from_m, e.to_m),
            e.t_from_s,
        ));
    }
    if let Some(st) = ride.stall {
        zones.push(end_zone(
            ride,
            g_filtered,
            (ZoneKind::Stall, "stall"),
            format!(
                "the rider stopped near {:.1} m: less than {} m of progress in {} s",
                st.to_m, stall.min_advance_m, stall.window_s
            ),
            (st.from_m, st.to_m),
            st.t_from_s,
        ));
    }
    match ride.outcome {
        Outcome::TimeLimit => zones.push(end_zone(
            ride,
            g_filtered,
            (ZoneKind::TimeLimit, "stall"),
            format!(
                "the ride had not reached the end after {end_t:.1} s, the cap on a ride's time; the rider was at {:.1} m, still moving at {:.1} m/s; a longer ride is judged with a higher max_time_s (--max-time, at most 600 s)",
                ride.end_s_m,
                ride.series.speed_mps.last().copied().unwrap_or(0.0)
            ),
            (ride.end_s_m, ride.end_s_m),
            end_t,
        )),
        Outcome::Diverged => zones.push(end_zone(
            ride,
            g_filtered,
            (ZoneKind::Diverged, "g_never"),
            format!(
                "the rider went through the wall near {:.1} m: forces there are far beyond what the contact model (and a rider) can take",
                ride.end_s_m
            ),
            (ride.end_s_m, ride.end_s_m),
            end_t,
        )),
        Outcome::Exited | Outcome::Stalled | Outcome::Ejected => {}
    }
    zones.iter_mut().for_each(DangerZone::keep_on_the_chute);
    zones
}

/// A failure zone from `t_from` to the end of the ride, over `span_m`.
fn end_zone(
    ride: &Ride,
    g_filtered: &[f64],
    (kind, rule): (ZoneKind, &'static str),
    reason: String,
    (from_m, to_m): (f64, f64),
    t_from: f64,
) -> DangerZone {
    let s = &ride.steps.s_m;
    let n = s.len() - 1;
    let first = ((t_from / ride.dt_s).floor() as usize).min(n);
    let (pk, at) = peak(g_filtered, s, first, n);
    DangerZone {
        kind,
        severity: Severity::Fail,
        from_m,
        to_m,
        t_from_s: t_from,
        t_to_s: ride.end_t_s,
        peak_g: pk,
        peak_at_m: at,
        duration_s: ride.end_t_s - t_from,
        rule,
        reason,
    }
}

/// A maximal run of steps `i..=j` above a threshold, with interpolated crossings.
struct Run {
    i: usize,
    j: usize,
    t_from: f64,
    t_to: f64,
    from_m: f64,
    to_m: f64,
    duration: f64,
}

impl Run {
    fn zone(
        &self,
        kind: ZoneKind,
        severity: Severity,
        peak_g: f64,
        peak_at_m: f64,
        rule: &'static str,
        reason: String,
    ) -> DangerZone {
        DangerZone {
            kind,
            severity,
            from_m: self.from_m,
            to_m: self.to_m,
            t_from_s: self.t_from,
            t_to_s: self.t_to,
            peak_g,
            peak_at_m,
            duration_s: self.duration,
            rule,
            reason,
        }
    }
}

fn span(s: &[f64], i: usize, j: usize) -> (f64, f64) {
    s[i..=j]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

fn runs_above(g: &[f64], limit: f64, dt: f64, s: &[f64], end_t: f64) -> Vec<Run> {
    let mut out = Vec::new();
    let n = g.len();
    let mut i = 0;
    while i < n {
        if g[i] <= limit {
            i += 1;
            continue;
        }
        let mut j = i;
        while j + 1 < n && g[j + 1] > limit {
            j += 1;
        }
        // Linear interpolation of the crossings between neighbouring steps.
        let (t_from, s_from) = if i == 0 {
            (0.0, s[0])
        } else {
            let lam = (limit - g[i - 1]) / (g[i] - g[i - 1]);
            (
                (i as f64 - 1.0 + lam) * dt,
                s[i - 1] + (s[i] - s[i - 1]) * lam,
            )
        };
        let (t_to, s_to) = if j + 1 >= n {
            (end_t.max(j as f64 * dt).min(end_t.max(t_from)), s[j])
        } else {
            let lam = (g[j] - limit) / (g[j] - g[j + 1]);
            ((j as f64 + lam) * dt, s[j] + (s[j + 1] - s[j]) * lam)
        };
        let (lo, hi) = span(s, i, j);
        out.push(Run {
            i,
            j,
            t_from,
            t_to,
            from_m: lo.min(s_from).min(s_to),
            to_m: hi.max(s_from).max(s_to),
            duration: t_to - t_from,
        });
        i = j + 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_zone_kind_reads_back_and_the_g_levels_are_the_g_family_and_envelopes() {
        for k in ZoneKind::ALL {
            assert_eq!(ZoneKind::parse(k.as_str()), Some(k));
            let serde = serde_json::to_value(k).unwrap_or_default();
            assert_eq!(serde, k.as_str());
            assert_eq!(
                k.g_level(),
                k.family() == Some("g") || k == ZoneKind::GEnvelope,
                "{k:?}"
            );
        }
        assert_eq!(ZoneKind::parse("other"), None);
        assert_eq!(ZoneKind::TimeLimit.measure(), Measure::Nothing);
        assert_eq!(ZoneKind::ExitSpeed.measure(), Measure::ExitSpeed);
    }
}
