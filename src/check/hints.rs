//! What would pass: for each failing zone of a check, the one design
//! parameter that governs it, searched by riding the zone's governing case
//! for the nearest value that makes that zone pass, and the whole check run
//! once more with that value to say what would still fail.
//!
//! Which parameter governs a zone (an element design):
//! - a G zone or a rollover: the bend the zone's peak lies in, else the
//!   nearest bend before it (a rider still swinging after a tight bend);
//!   its `bend_radius_m`, searched upwards;
//! - an airborne or ejection zone: the bend where the flight starts or the
//!   nearest before it (a crest, or the bend that throws the rider up the
//!   wall); its `bend_radius_m`, upwards;
//! - the exit speed: the run-out, the last element when it is a straight;
//!   its `length_m`, upwards;
//! - a stall: the start's height, by the first element when it is a
//!   straight going down: its `length_m`, upwards (every metre raises the
//!   start by the sine of its slope).
//!
//! The search assumes that once a value passes every larger one does (a
//! wider bend is gentler, a longer run-out brakes more): it rides the top of
//! the range first (if that fails, no value in the range passes), then
//! halves the interval, and rides the value it reports, rounded up, once
//! more to be sure. A points design has no parameter to change: for its G
//! and airborne zones the hint is the local radius the closed forms ask for
//! at the governing case's speed, an estimate that is not ridden.

use super::population::Case;
use super::request::CheckRequest;
use super::result::{CheckResult, CheckZone, case_number, rule_label};
use crate::geometry::Design;
use crate::geometry::design::{AxisSpec, ElementKind};
use crate::rides::Rides;
use crate::safety::{DangerZone, Severity, ZoneKind};
use crate::sim::{self, Observer, RunError, Share};
use serde::Serialize;
use std::collections::HashMap;

/// Rides the hints may take by default, their own and the checks run again.
pub const DEFAULT_HINT_RIDES: usize = 1000;
/// Most rides the hints may be given.
pub const MAX_HINT_RIDES: usize = 10_000;

/// The hints asked for with a check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HintOptions {
    /// Rides the hints may take in all.
    pub max_rides: usize,
    /// Whether the request gave `max_rides` (else it is the default, which
    /// a service with a lower cap on rides lowers to its cap).
    pub given: bool,
}

/// Every failing zone's hint and what the search cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hints {
    pub max_rides: usize,
    /// Rides taken: the searches' and the checks run again.
    pub rides: usize,
    /// True when the cap cut a search or a check short.
    pub capped: bool,
    pub items: Vec<Hint>,
}

/// One failing zone's hint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hint {
    /// The zone's index in the check's `danger_zones`.
    pub zone: usize,
    pub kind: &'static str,
    pub rule: &'static str,
    pub from_m: f64,
    pub to_m: f64,
    /// The governing case (its index in `cases`), the one ridden.
    pub case: usize,
    /// The design field searched (`elements[3].bend_radius_m`); null when
    /// none governs the zone.
    pub field: Option<String>,
    /// The element it belongs to and where that element lies now (m).
    pub element: Option<usize>,
    pub element_from_m: Option<f64>,
    pub element_to_m: Option<f64>,
    /// Its value in the design (for a points design: the local radius).
    pub value: Option<f64>,
    /// The nearest value found that passes (the smallest: every hint asks
    /// for more); for a points design the estimate.
    pub needed: Option<f64>,
    /// The top of the range searched.
    pub searched_to: Option<f64>,
    /// `passes` (ridden and found, the zone passing in the whole check run
    /// again), `passes_governing_case` (found for the cases searched, but
    /// another still fails there up to the top of the range),
    /// `none_in_range` (the top of every range tried fails too), `capped`
    /// (the ride cap stopped the search),
    /// `estimate` (a points design: closed form, not ridden) or
    /// `no_parameter` (nothing to search; `text` says why).
    pub finding: &'static str,
    /// The whole check with `needed` applied, where it was run.
    pub check_then: Option<Then>,
    /// Whether the zone passes in that whole check (every case), where it
    /// was run.
    pub zone_passes_check: Option<bool>,
    /// Rides this hint took (those shared with an earlier hint not counted).
    pub rides: usize,
    /// The hint in one sentence.
    pub text: String,
}

/// The check run again with a hint applied.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Then {
    pub outcome: &'static str,
    pub pass: bool,
    /// The rules that would still fail.
    pub failing_rules: Vec<String>,
    pub headline: String,
}

/// What a zone's hint changes.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Knob {
    element: usize,
    param: Param,
    value: f64,
    top: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Param {
    Radius,
    Length,
}

impl Param {
    fn name(self) -> &'static str {
        match self {
            Param::Radius => "bend_radius_m",
            Param::Length => "length_m",
        }
    }

    /// How fine the search is at `value`, and the step its answer is
    /// rounded up to (m).
    fn tolerance(self, value: f64) -> f64 {
        match self {
            Param::Radius => (0.01 * value).max(0.05),
            Param::Length => 0.1,
        }
    }
}

/// Where each element lies along the chute (m), from its spec.
fn element_ranges(spec: &AxisSpec) -> Vec<(f64, f64)> {
    let AxisSpec::Elements { elements, .. } = spec else {
        return Vec::new();
    };
    let mut s = 0.0;
    elements
        .iter()
        .map(|e| {
            let len = match e.kind {
                ElementKind::Straight { length_m } => length_m,
                ElementKind::Bend {
                    bend_radius_m,
                    angle_deg,
                    ..
                } => bend_radius_m * angle_deg.to_radians(),
            };
            let r = (s, s + len);
            s += len;
            r
        })
        .collect()
}

/// The parameters that may govern `zone` in an element design, the likeliest
/// first (for a bend: the one the zone lies in, then up to two before it),
/// or why none does.
fn knobs_for(design: &Design, zone: &CheckZone) -> Result<Vec<Knob>, String> {
    let AxisSpec::Elements { elements, start } = &design.spec else {
        return Err("a points design has no parameter to search".into());
    };
    let ranges = element_ranges(&design.spec);
    let kind = ZoneKind::parse(zone.zone.kind).unwrap_or(ZoneKind::Diverged);
    let at = match kind.measure() {
        crate::safety::zones::Measure::PeakG => zone.zone.peak_at_m,
        _ => zone.zone.from_m,
    };
    let bends_at = || -> Vec<usize> {
        let is_bend = |i: &usize| matches!(elements[*i].kind, ElementKind::Bend { .. });
        let within =
            (0..elements.len()).find(|&i| is_bend(&i) && ranges[i].0 <= at && at <= ranges[i].1);
        let before = (0..elements.len())
            .rev()
            .filter(|i| is_bend(i) && ranges[*i].1 <= at && Some(*i) != within);
        within.into_iter().chain(before).take(3).collect()
    };
    let radius = |i: usize| -> Result<Knob, String> {
        let ElementKind::Bend { bend_radius_m, .. } = elements[i].kind else {
            return Err("not a bend".into());
        };
        Ok(Knob {
            element: i,
            param: Param::Radius,
            value: bend_radius_m,
            top: (10.0 * bend_radius_m)
                .min(bend_radius_m + 50.0)
                .min(10_000.0),
        })
    };
    let straight = |i: usize, what: &str| -> Result<Knob, String> {
        match elements[i].kind {
            ElementKind::Straight { length_m } => Ok(Knob {
                element: i,
                param: Param::Length,
                value: length_m,
                top: (length_m + 50.0).min(5_000.0),
            }),
            ElementKind::Bend { .. } => Err(format!(
                "{what} is a bend (elements[{i}]), not a straight whose length could change"
            )),
        }
    };
    match kind {
        ZoneKind::GLimit
        | ZoneKind::GDuration
        | ZoneKind::GBrief
        | ZoneKind::GEnvelope
        | ZoneKind::Rollover
        | ZoneKind::Airborne
        | ZoneKind::Ejection => {
            let bends = bends_at();
            if bends.is_empty() {
                return Err(format!(
                    "no bend lies at or before {at:.1} m: the zone is not governed by a bend"
                ));
            }
            bends.into_iter().map(radius).collect()
        }
        ZoneKind::ExitSpeed => straight(elements.len() - 1, "the run-out").map(|k| vec![k]),
        ZoneKind::Stall if start.slope_deg < 0.0 => {
            straight(0, "the first element").map(|k| vec![k])
        }
        ZoneKind::Stall => {
            Err("the first element does not go down, so its length does not raise the start".into())
        }
        ZoneKind::TimeLimit | ZoneKind::Diverged => Err(format!(
            "a {} has no one parameter that governs it",
            kind.label()
        )),
    }
}

/// `design` with `knob` set to `value`, read again as a new design would be
/// (so that a value the design rules refuse is refused).
fn with_value(design: &Design, knob: &Knob, value: f64) -> Option<Design> {
    let AxisSpec::Elements { start, elements } = &design.spec else {
        return None;
    };
    let mut elements = elements.clone();
    match (&mut elements[knob.element].kind, knob.param) {
        (ElementKind::Bend { bend_radius_m, .. }, Param::Radius) => *bend_radius_m = value,
        (ElementKind::Straight { length_m }, Param::Length) => *length_m = value,
        _ => return None,
    }
    design
        .with_spec(AxisSpec::Elements {
            start: start.clone(),
            elements,
        })
        .ok()
}

/// `s` on the chute of the design as given, carried to the chute where
/// element `e` is `(from, to)` long instead: unchanged before it, stretched
/// within it, shifted after it.
fn carried(s: f64, old: (f64, f64), new: (f64, f64)) -> f64 {
    if s <= old.0 {
        s
    } else if s <= old.1 {
        new.0 + (s - old.0) * (new.1 - new.0) / (old.1 - old.0).max(1e-12)
    } else {
        s + (new.1 - old.1)
    }
}

/// Margin about a zone's stretch within which a zone of its kind in a
/// changed design is the same zone (m).
const SAME_ZONE_M: f64 = 1.0;

/// A check run again: its verdict and its zones.
type Rechecked = (Then, Vec<CheckZone>);

/// The searches' shared state: the rides taken, their cache, the cap.
struct Search<'a> {
    req: &'a CheckRequest,
    /// The check of `req` the hints are for.
    result: &'a CheckResult,
    rides: Rides<'a>,
    cases: Vec<Case>,
    max_rides: usize,
    used: usize,
    capped: bool,
    /// Zones of a case's ride of the design with a knob at a value.
    ridden: HashMap<(usize, Param, u64, usize), Option<Vec<DangerZone>>>,
    /// The check run again with a knob at a value: its verdict and zones.
    checked: HashMap<(usize, Param, u64), Option<Rechecked>>,
    obs: &'a mut dyn Observer,
    stopped: bool,
}

impl Search<'_> {
    fn tick(&mut self, n: usize) {
        self.used += n;
        let f = (self.used as f64 / self.max_rides as f64).min(1.0);
        if !self.obs.progress(f) {
            self.stopped = true;
        }
    }

    /// The zones of the governing case's ride with `knob` at `value`; `None`
    /// when the cap is reached, the value is refused or the ride fails.
    fn zones(&mut self, knob: &Knob, value: f64, case: usize) -> Option<Vec<DangerZone>> {
        let key = (knob.element, knob.param, value.to_bits(), case);
        if let Some(z) = self.ridden.get(&key) {
            return z.clone();
        }
        if self.used >= self.max_rides || self.stopped {
            self.capped = true;
            return None;
        }
        let design = with_value(&self.req.design, knob, value);
        let out = design.and_then(|d| {
            let opts = self.req.options.ride_options(&self.cases[case]);
            let ride = self
                .rides
                .one(|| sim::run(&d.axis, &opts, &mut sim::NoObserver))
                .ok()?;
            Some(self.req.options.rules.judge(&ride, &opts).zones)
        });
        self.tick(1);
        self.ridden.insert(key, out.clone());
        out
    }

    /// Whether `zone` passes in case `case`'s ride with `knob` at `value`
    /// (`None`: not known).
    fn passes(&mut self, zone: &CheckZone, case: usize, knob: &Knob, value: f64) -> Option<bool> {
        let zones = self.zones(knob, value, case)?;
        let stretch = self.stretch(zone, knob, value)?;
        Some(!zones.iter().any(|z| {
            z.kind.as_str() == zone.zone.kind
                && z.severity == Severity::Fail
                && same_place((z.from_m, z.to_m), stretch)
        }))
    }

    /// Where `zone` lies on the chute of the design with `knob` at `value`:
    /// carried past the changed element, and for a zone within it the
    /// whole element.
    fn stretch(&self, zone: &CheckZone, knob: &Knob, value: f64) -> Option<(f64, f64)> {
        let old = element_ranges(&self.req.design.spec)[knob.element];
        let new = with_value(&self.req.design, knob, value)
            .map(|d| element_ranges(&d.spec)[knob.element])?;
        let (mut from, mut to) = (
            carried(zone.zone.from_m, old, new),
            carried(zone.zone.to_m, old, new),
        );
        if zone.zone.from_m <= old.1 && zone.zone.to_m >= old.0 {
            from = from.min(new.0);
            to = to.max(new.1);
        }
        Some((from, to))
    }

    /// The check run again with `knob` at `value`, if the cap leaves room
    /// for all its rides: its verdict and its zones.
    fn check_with(&mut self, knob: &Knob, value: f64) -> Option<Rechecked> {
        let key = (knob.element, knob.param, value.to_bits());
        if let Some(t) = self.checked.get(&key) {
            return t.clone();
        }
        let n = self.cases.len();
        if self.used + n > self.max_rides || self.stopped {
            self.capped = true;
            return None;
        }
        let design = with_value(&self.req.design, knob, value)?;
        let mut req = self.req.clone();
        req.design = design;
        req.options.hints = None;
        let from = self.used as f64 / self.max_rides as f64;
        let share = n as f64 / self.max_rides as f64;
        let result = super::run_on(self.rides, &req, &mut Share::new(self.obs, from, share));
        self.tick(n);
        let then = result.ok().map(|r| {
            let then = Then {
                outcome: r.verdict.outcome,
                pass: r.verdict.pass,
                failing_rules: r
                    .verdict
                    .failing_rules
                    .iter()
                    .map(|f| f.rule.clone())
                    .collect(),
                headline: r.verdict.headline,
            };
            (then, r.danger_zones)
        });
        self.checked.insert(key, then.clone());
        then
    }
}

/// Whether two stretches of chute are one zone's (m).
fn same_place(a: (f64, f64), b: (f64, f64)) -> bool {
    a.0 <= b.1 + SAME_ZONE_M && a.1 >= b.0 - SAME_ZONE_M
}

/// The hints of a check's failing zones: `result` is the check of `req`.
/// `obs` hears the fraction of the ride cap used and may stop the search.
pub fn hints(
    req: &CheckRequest,
    result: &CheckResult,
    options: HintOptions,
    rides: Rides<'_>,
    obs: &mut dyn Observer,
) -> Result<Hints, RunError> {
    let mut s = Search {
        req,
        result,
        rides,
        cases: req.options.population.cases(),
        max_rides: options.max_rides.max(1),
        used: 0,
        capped: false,
        ridden: HashMap::new(),
        checked: HashMap::new(),
        obs,
        stopped: false,
    };
    let mut items = Vec::new();
    for (i, zone) in result.danger_zones.iter().enumerate() {
        if zone.zone.severity != Severity::Fail {
            continue;
        }
        let before = s.used;
        let mut hint = match knobs_for(&req.design, zone) {
            Ok(knobs) => search(&mut s, zone, &knobs),
            Err(why) => match &req.design.spec {
                AxisSpec::Points { .. } => estimate(&mut s, result, zone, &why),
                AxisSpec::Elements { .. } => no_parameter(zone, why),
            },
        };
        hint.zone = i;
        hint.rides = s.used - before;
        items.push(hint);
        if s.stopped {
            return Err(RunError::Interrupted);
        }
    }
    s.obs.progress(1.0);
    Ok(Hints {
        max_rides: s.max_rides,
        rides: s.used,
        capped: s.capped,
        items,
    })
}

/// A hint with the zone's own fields and nothing found yet.
fn blank(zone: &CheckZone, finding: &'static str, text: String) -> Hint {
    Hint {
        zone: 0,
        kind: zone.zone.kind,
        rule: zone.zone.rule,
        from_m: zone.zone.from_m,
        to_m: zone.zone.to_m,
        case: zone.case,
        field: None,
        element: None,
        element_from_m: None,
        element_to_m: None,
        value: None,
        needed: None,
        searched_to: None,
        finding,
        check_then: None,
        zone_passes_check: None,
        rides: 0,
        text,
    }
}

fn no_parameter(zone: &CheckZone, why: String) -> Hint {
    let text = format!(
        "{} at {:.1}-{:.1} m: no hint: {why}",
        label(zone),
        zone.zone.from_m,
        zone.zone.to_m
    );
    blank(zone, "no_parameter", text)
}

/// `G above never-exceed (g_never)`.
fn label(zone: &CheckZone) -> String {
    let kind = ZoneKind::parse(zone.zone.kind).map_or(zone.zone.kind, ZoneKind::label);
    format!("{kind} ({})", zone.zone.rule)
}

/// `x` rounded up to a multiple of `step`, printed without noise.
fn round_up(x: f64, step: f64) -> f64 {
    let n = (x / step - 1e-9).ceil();
    (n * step * 1e6).round() / 1e6
}

/// What one knob's search found.
enum Found {
    /// The smallest value found at which the zone passes in every case the
    /// search rode; whether it passes in the whole check run again (`None`:
    /// not run), with that check.
    Passes(f64, Option<(Then, bool)>),
    /// The top of the range fails.
    NoneInRange,
    /// The cap stopped the search; the interval it had narrowed to.
    Capped(Option<(f64, f64)>),
}

/// Most times a search starts again for a case that the check run again
/// still finds failing in the zone.
const ROUNDS: usize = 4;

/// Searches `knob` for the smallest value at which `zone` passes: in its
/// governing case first, then, while the check run again finds the zone
/// failing in another case, in that one from the value found.
fn search_knob(s: &mut Search<'_>, zone: &CheckZone, knob: &Knob) -> Found {
    let mut case = zone.case;
    let mut lo = knob.value;
    let mut last = None;
    for _ in 0..ROUNDS {
        match s.passes(zone, case, knob, knob.top) {
            None => return Found::Capped(None),
            Some(false) if last.is_none() => return Found::NoneInRange,
            Some(false) => break,
            Some(true) => {}
        }
        let mut hi = knob.top;
        while hi - lo > knob.param.tolerance(lo) {
            let mid = 0.5 * (lo + hi);
            match s.passes(zone, case, knob, mid) {
                Some(true) => hi = mid,
                Some(false) => lo = mid,
                None => return Found::Capped(Some((lo, hi))),
            }
        }
        // The answer rounded up to 0.1 m, ridden once more to be sure.
        let rounded = round_up(hi, 0.1).min(knob.top);
        let needed = match s.passes(zone, case, knob, rounded) {
            Some(true) => rounded,
            _ => hi,
        };
        let Some((then, zones)) = s.check_with(knob, needed) else {
            return Found::Passes(needed, None);
        };
        let stretch = s.stretch(zone, knob, needed);
        let still = zones.iter().find(|z| {
            z.zone.kind == zone.zone.kind
                && z.zone.severity == Severity::Fail
                && stretch.is_some_and(|st| same_place((z.zone.from_m, z.zone.to_m), st))
        });
        last = Some((needed, then.clone(), still.is_none()));
        match still {
            Some(z) if z.case != case || needed < knob.top => {
                case = z.case;
                lo = needed;
            }
            _ => break,
        }
    }
    match last {
        Some((needed, then, passes)) => Found::Passes(needed, Some((then, passes))),
        None => Found::Capped(None),
    }
}

/// The hint of an element design's zone: each knob in turn until one
/// passes.
fn search(s: &mut Search<'_>, zone: &CheckZone, knobs: &[Knob]) -> Hint {
    let mut tried = Vec::new();
    for knob in knobs {
        let found = search_knob(s, zone, knob);
        let (e_from, e_to) = element_ranges(&s.req.design.spec)[knob.element];
        let kind = match knob.param {
            Param::Radius => "bend",
            Param::Length => "straight",
        };
        let p = knob.param.name();
        let head = format!(
            "{} at {:.1}-{:.1} m (case {}): elements[{}] ({kind}, {e_from:.1}-{e_to:.1} m)",
            label(zone),
            zone.zone.from_m,
            zone.zone.to_m,
            case_number(zone.case),
            knob.element
        );
        let mut hint = blank(zone, "capped", String::new());
        hint.field = Some(format!("elements[{}].{p}", knob.element));
        hint.element = Some(knob.element);
        hint.element_from_m = Some(e_from);
        hint.element_to_m = Some(e_to);
        hint.value = Some(knob.value);
        hint.searched_to = Some(knob.top);
        match found {
            Found::NoneInRange => {
                tried.push(format!(
                    "elements[{}].{p} up to {} m",
                    knob.element, knob.top
                ));
                continue;
            }
            Found::Capped(range) => {
                hint.text = match range {
                    Some((lo, hi)) => {
                        hint.needed = Some(hi);
                        format!(
                            "{head}: {p} {} → between {lo:.2} and {hi:.2} m passes (the ride cap \
                             stopped the search there)",
                            knob.value
                        )
                    }
                    None => format!("{head}: the ride cap stopped the search"),
                };
                return hint;
            }
            Found::Passes(needed, then) => {
                hint.needed = Some(needed);
                hint.finding = "passes";
                let after = match &then {
                    None => "the whole check was not run again (the ride cap)".to_string(),
                    Some((t, zone_passes)) => {
                        let verdict = if t.pass {
                            "the check then passes".to_string()
                        } else if t.failing_rules.is_empty() {
                            format!("the check is then {}", t.outcome)
                        } else {
                            format!(
                                "the check then fails on {}",
                                t.failing_rules
                                    .iter()
                                    .map(|r| rule_label(r))
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            )
                        };
                        if *zone_passes {
                            verdict
                        } else {
                            hint.finding = "passes_governing_case";
                            format!(
                                "{verdict}, and this zone still fails in another case: no value \
                                 up to {} m clears it for every rider",
                                knob.top
                            )
                        }
                    }
                };
                hint.zone_passes_check = then.as_ref().map(|(_, p)| *p);
                hint.check_then = then.map(|(t, _)| t);
                hint.text = format!(
                    "{head}: {p} {} → at least {needed} m passes it; {after}",
                    knob.value
                );
                return hint;
            }
        }
    }
    let mut hint = blank(zone, "none_in_range", String::new());
    if let Some(k) = knobs.first() {
        hint.field = Some(format!("elements[{}].{}", k.element, k.param.name()));
        hint.element = Some(k.element);
        hint.value = Some(k.value);
        hint.searched_to = Some(k.top);
    }
    let why = match (ZoneKind::parse(zone.zone.kind), knobs.first()) {
        (Some(ZoneKind::ExitSpeed), Some(k)) => run_out_reason(s, zone, k),
        _ => "the zone is not governed by one of these alone".to_string(),
    };
    hint.text = format!(
        "{} at {:.1}-{:.1} m (case {}): no value passes it: tried {}; {why}",
        label(zone),
        zone.zone.from_m,
        zone.zone.to_m,
        case_number(zone.case),
        tried.join(", ")
    );
    hint
}

/// Why no run-out length brings the exit speed down, in closed form: on a
/// straight of slope θ (down) with friction μ a rider slows only where
/// μ·cos θ > sin θ; a level run-out stops the excess in
/// L = (v² − v_max²) / (2·g·μ), with the air's and the water's drag aside
/// (they only shorten it).
fn run_out_reason(s: &Search<'_>, zone: &CheckZone, knob: &Knob) -> String {
    let (from, _) = element_ranges(&s.req.design.spec)[knob.element];
    let down = (-s.req.design.axis.tangent_at(from).z).asin().to_degrees();
    let mu = s.cases[zone.case].friction;
    let friction_deg = mu.atan().to_degrees();
    let v = s.result.cases[zone.case].exit_speed_mps.unwrap_or(0.0);
    let level = s
        .result
        .rule_set
        .max_exit_speed_mps
        .filter(|&max| mu > 0.0 && v > max)
        .map(|max| (v * v - max * max) / (2.0 * crate::math::G * mu));
    let level = level.map_or(String::new(), |l| {
        format!(
            "; a level run-out would need about {:.1} m at friction {mu} from the exit speed \
             {v:.1} m/s ((v² − v_max²)/(2gμ), drag aside)",
            round_up(l, 0.1)
        )
    });
    if down > friction_deg {
        format!(
            "the run-out slopes {down:.1}° down, steeper than the friction angle atan({mu}) = \
             {friction_deg:.1}°, so a rider gains speed along it whatever its length: flatten it \
             (a sag bend before it){level}"
        )
    } else {
        format!(
            "the run-out slopes {down:.1}° down, yet no length up to the range's top helps{level}"
        )
    }
}

/// A points design's G or airborne zone: the local radius the closed forms
/// ask for at the governing case's speed. G in a bend is taken as the
/// centripetal part v²/(gR) and the rest of the peak (gravity's share and
/// the wall's) held as it is: sqrt((v²/gR)² + c²) ≤ limit gives R. A rider
/// stays on the wall over a crest while v²/R is below gravity's normal
/// share g·cos(slope): R ≥ v²/(g·cos(slope)).
fn estimate(s: &mut Search<'_>, result: &CheckResult, zone: &CheckZone, why: &str) -> Hint {
    let kind = ZoneKind::parse(zone.zone.kind).unwrap_or(ZoneKind::Diverged);
    let axis = &s.req.design.axis;
    let (from, to) = (zone.zone.from_m, zone.zone.to_m.max(zone.zone.from_m));
    let n = (((to - from) / 0.05).ceil() as usize).clamp(1, 2000);
    let kappa = (0..=n)
        .map(|k| axis.curvature_at(from + (to - from) * k as f64 / n as f64))
        .fold(0.0_f64, f64::max);
    let local = (kappa > 0.0).then(|| 1.0 / kappa);
    let limit = match kind {
        ZoneKind::GLimit => result.rule_set.g_never_g,
        ZoneKind::GDuration | ZoneKind::GBrief | ZoneKind::GEnvelope => result.rule_set.g_safe_g,
        _ => None,
    };
    let at = if kind == ZoneKind::Airborne {
        zone.zone.from_m
    } else {
        zone.zone.peak_at_m
    };
    let head = format!(
        "{} at {:.1}-{:.1} m (case {}), points design",
        label(zone),
        zone.zone.from_m,
        zone.zone.to_m,
        case_number(zone.case)
    );
    let (Some(r), true) = (local, kind.g_level() || kind == ZoneKind::Airborne) else {
        return no_parameter(
            zone,
            format!("{why}, and no closed form gives a radius here"),
        );
    };
    // The governing case's speed at the zone: one ride.
    let speed = if s.used < s.max_rides && !s.stopped {
        let opts = s.req.options.ride_options(&s.cases[zone.case]);
        let ride = s
            .rides
            .one(|| sim::run(&s.req.design.axis, &opts, &mut sim::NoObserver));
        s.tick(1);
        ride.ok().and_then(|ride| {
            let se = &ride.series;
            (0..se.len())
                .min_by(|&a, &b| (se.s_m[a] - at).abs().total_cmp(&(se.s_m[b] - at).abs()))
                .map(|k| se.speed_mps[k])
        })
    } else {
        s.capped = true;
        None
    };
    let mut hint = blank(zone, "estimate", String::new());
    hint.value = Some((r * 1e3).round() / 1e3);
    let Some(v) = speed else {
        hint.finding = "capped";
        hint.text =
            format!("{head}: local radius {r:.2} m; the ride cap left no ride for the speed");
        return hint;
    };
    let g = crate::math::G;
    let needed = if kind == ZoneKind::Airborne {
        let slope = axis.tangent_at(at).z.asin();
        let normal = g * slope.cos();
        Some(v * v / normal)
    } else {
        limit.and_then(|l| {
            let centripetal = v * v / (g * r);
            let rest2 = (zone.zone.peak_g.powi(2) - centripetal.powi(2)).max(0.0);
            (l * l > rest2).then(|| v * v / (g * (l * l - rest2).sqrt()))
        })
    };
    match needed {
        Some(n) => {
            let n = round_up(n, 0.1);
            hint.needed = Some(n);
            hint.text = format!(
                "{head}: local radius {r:.2} m; at the governing case's {v:.1} m/s the closed form \
                 asks for at least {n} m (an estimate, not ridden: {why})"
            );
        }
        None => {
            hint.text = format!(
                "{head}: local radius {r:.2} m; at {v:.1} m/s no radius brings the peak under the \
                 limit by the closed form: the load is not the bend's alone"
            );
        }
    }
    hint
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_are_carried_past_a_changed_element() {
        let (old, new) = ((10.0, 14.0), (10.0, 18.0));
        assert_eq!(carried(5.0, old, new), 5.0);
        assert_eq!(carried(12.0, old, new), 14.0);
        assert_eq!(carried(20.0, old, new), 24.0);
    }

    #[test]
    fn answers_are_rounded_up_to_the_step() {
        assert_eq!(round_up(3.31, 0.1), 3.4);
        assert_eq!(round_up(3.4, 0.1), 3.4);
        assert_eq!(round_up(0.04, 0.1), 0.1);
    }
}
