//! The result document of one ride (docs/contract.md, "The result (JSON)"): its
//! summary, verdict, rule set, danger zones and series, with every number
//! rounded as written out.

use crate::safety::rulebook::RuleSetInfo;
use crate::safety::{DangerZone, Verdict};
use crate::sim::{Ride, Series, SimOptions};
use serde::{Serialize, Serializer};

/// The headline numbers of one ride.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// `exited`, `stalled`, `ejected`, `time_limit` (or `diverged`).
    pub outcome: &'static str,
    #[serde(serialize_with = "round6")]
    pub ride_time_s: f64,
    /// Null unless the outcome is `exited`.
    #[serde(serialize_with = "round6_opt")]
    pub exit_speed_mps: Option<f64>,
    #[serde(serialize_with = "round6")]
    pub max_speed_mps: f64,
    /// Maximum of the filtered G over every step.
    #[serde(serialize_with = "round6")]
    pub max_g: f64,
    #[serde(serialize_with = "round6")]
    pub max_g_at_m: f64,
    /// Maximum of the raw G over every step.
    #[serde(serialize_with = "round6")]
    pub max_g_raw: f64,
    #[serde(serialize_with = "round6")]
    pub max_g_raw_at_m: f64,
    /// Largest rate of change of the filtered G, either way (g/s), and
    /// where: jerk, informative (no rule set carries a limit for it).
    #[serde(serialize_with = "round6")]
    pub max_jerk_g_per_s: f64,
    #[serde(serialize_with = "round6")]
    pub max_jerk_at_m: f64,
    #[serde(serialize_with = "round6")]
    pub slide_length_m: f64,
    /// Height of the start above the end (m).
    #[serde(serialize_with = "round6")]
    pub drop_m: f64,
    /// Total time with no contact at all (s).
    #[serde(serialize_with = "round6")]
    pub airborne_time_s: f64,
    /// Highest the centre of mass climbed the wall, from the bottom (degrees).
    #[serde(serialize_with = "round6")]
    pub max_wall_angle_deg: f64,
    /// Farthest chute position reached (m).
    #[serde(serialize_with = "round6")]
    pub max_s_m: f64,
    pub rider: String,
    pub steps: usize,
    pub dt_s: f64,
    pub g_filter_hz: f64,
    /// The time step: `adaptive` (the full model's default: chosen by its
    /// error, the `steps` recorded every `dt_s` interpolated) or `fixed`.
    pub step: &'static str,
    /// The integrator's steps: `steps` with a fixed step, fewer with the
    /// adaptive one.
    pub integration_steps: usize,
    /// The ride model: `seed` or `full`.
    pub model: &'static str,
    /// The full model's energy budget over the whole ride; absent in the seed
    /// model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<EnergyTotals>,
}

/// Where the rider's energy went, from the start to the end of the ride (J):
/// what the drop released and the start's kinetic energy, against the end's
/// kinetic energy and what the air, the water (negative: given) and friction
/// with the contacts' damping took (docs/contract.md, "`series`").
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnergyTotals {
    #[serde(serialize_with = "round6")]
    pub start_kinetic_j: f64,
    /// Potential energy released, start height less end height (J).
    #[serde(serialize_with = "round6")]
    pub released_potential_j: f64,
    #[serde(serialize_with = "round6")]
    pub end_kinetic_j: f64,
    #[serde(serialize_with = "round6")]
    pub loss_air_j: f64,
    #[serde(serialize_with = "round6")]
    pub loss_water_j: f64,
    #[serde(serialize_with = "round6")]
    pub loss_friction_j: f64,
}

/// One ride's result.
#[derive(Debug, Clone, Serialize)]
pub struct SimulationResult {
    pub summary: Summary,
    pub verdict: Verdict,
    /// The rule set the ride was judged by, with its limits (as a check names it).
    pub rule_set: RuleSetInfo,
    pub danger_zones: Vec<ZoneOut>,
    /// The model revision that computed it ([`crate::revision`]).
    pub model_revision: u32,
    /// For a points design: how the axis was fitted to the points
    /// (docs/cad.md); absent for an element design.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub points_fit: Option<crate::geometry::cad::PointsFit>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub series: Option<SeriesOut>,
}

/// The headline numbers of `ride`, G filtered as `gf` (one value per step).
pub fn summarise(ride: &Ride, gf: &[f64], jerk: &[f64], opts: &SimOptions) -> Summary {
    let s = &ride.steps.s_m;
    let argmax = |v: &[f64]| {
        v.iter().enumerate().fold(
            (0usize, f64::MIN),
            |m, (i, &x)| if x > m.1 { (i, x) } else { m },
        )
    };
    let (i_f, max_g) = argmax(gf);
    let (i_r, max_g_raw) = argmax(&ride.steps.g);
    let steepest: Vec<f64> = jerk.iter().map(|j| j.abs()).collect();
    let (i_j, max_jerk) = argmax(&steepest);
    let airborne = ride.steps.contacts.iter().filter(|&&c| c == 0).count() as f64 * ride.dt_s;
    let max_wall = ride
        .series
        .wall_angle_deg
        .iter()
        .fold(0.0f64, |m, a| m.max(a.abs()));
    Summary {
        outcome: ride.outcome.as_str(),
        ride_time_s: ride.end_t_s,
        exit_speed_mps: ride.exit_speed_mps,
        max_speed_mps: ride.max_speed_mps,
        max_g,
        max_g_at_m: s[i_f],
        max_g_raw,
        max_g_raw_at_m: s[i_r],
        max_jerk_g_per_s: max_jerk.max(0.0),
        max_jerk_at_m: s[i_j.min(s.len() - 1)],
        slide_length_m: ride.slide_length_m,
        drop_m: ride.drop_m,
        airborne_time_s: airborne,
        max_wall_angle_deg: max_wall,
        max_s_m: s.iter().copied().fold(f64::MIN, f64::max),
        rider: opts.rider.name.clone(),
        steps: ride.steps.len() - 1,
        dt_s: ride.dt_s,
        g_filter_hz: opts.g_filter_hz,
        step: if opts.model == crate::sim::options::Model::Seed || opts.fixed_step {
            "fixed"
        } else {
            "adaptive"
        },
        integration_steps: ride.integration_steps,
        energy: ride.energy.map(|(k0, e)| EnergyTotals {
            start_kinetic_j: k0,
            released_potential_j: -e.potential_j,
            end_kinetic_j: e.kinetic_j,
            loss_air_j: e.loss_air_j,
            loss_water_j: e.loss_water_j,
            loss_friction_j: e.loss_friction_j,
        }),
        model: opts.model.as_str(),
    }
}

/// A danger zone as written out (numbers rounded to 6 decimals).
#[derive(Debug, Clone, Serialize)]
pub struct ZoneOut {
    pub kind: &'static str,
    pub severity: crate::safety::Severity,
    #[serde(serialize_with = "round6")]
    pub from_m: f64,
    #[serde(serialize_with = "round6")]
    pub to_m: f64,
    #[serde(serialize_with = "round6")]
    pub t_from_s: f64,
    #[serde(serialize_with = "round6")]
    pub t_to_s: f64,
    #[serde(serialize_with = "round6")]
    pub peak_g: f64,
    #[serde(serialize_with = "round6")]
    pub peak_at_m: f64,
    #[serde(serialize_with = "round6")]
    pub duration_s: f64,
    pub rule: &'static str,
    pub reason: String,
    /// Where the zone starts and ends on the axis, x, y, z (m); filled in by
    /// [`ZoneOut::locate`].
    #[serde(serialize_with = "round6_xyz", skip_serializing_if = "Option::is_none")]
    pub from_xyz_m: Option<[f64; 3]>,
    #[serde(serialize_with = "round6_xyz", skip_serializing_if = "Option::is_none")]
    pub to_xyz_m: Option<[f64; 3]>,
    /// For a points design: the index in `points` of the point nearest
    /// along the chute to the zone's start and end.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub from_point_index: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub to_point_index: Option<usize>,
}

impl ZoneOut {
    /// Adds where the zone lies on `design`'s axis: its ends' x, y, z and,
    /// for CAD points, the nearest point's index.
    pub fn locate(&mut self, design: &crate::geometry::Design) {
        let xyz = |s: f64| -> [f64; 3] { design.axis.point_at(s).into() };
        self.from_xyz_m = Some(xyz(self.from_m));
        self.to_xyz_m = Some(xyz(self.to_m));
        self.from_point_index = crate::geometry::cad::nearest_point(design, self.from_m);
        self.to_point_index = crate::geometry::cad::nearest_point(design, self.to_m);
    }
}

impl From<&DangerZone> for ZoneOut {
    fn from(z: &DangerZone) -> Self {
        ZoneOut {
            kind: z.kind.as_str(),
            severity: z.severity,
            from_m: z.from_m,
            to_m: z.to_m,
            t_from_s: z.t_from_s,
            t_to_s: z.t_to_s,
            peak_g: z.peak_g,
            peak_at_m: z.peak_at_m,
            duration_s: z.duration_s,
            rule: z.rule,
            reason: z.reason.clone(),
            from_xyz_m: None,
            to_xyz_m: None,
            from_point_index: None,
            to_point_index: None,
        }
    }
}

/// The series as written out: every number rounded to 4 decimals (0.1 mm,
/// 0.1 ms, 10⁻⁴ g), which keeps a 60 s ride's JSON small and exact to read.
#[derive(Debug, Clone)]
pub struct SeriesOut(pub Series);

impl Serialize for SeriesOut {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let s = &self.0;
        let cols: [(&str, &Vec<f64>); 16] = [
            ("t_s", &s.t_s),
            ("s_m", &s.s_m),
            ("x_m", &s.x_m),
            ("y_m", &s.y_m),
            ("z_m", &s.z_m),
            ("speed_mps", &s.speed_mps),
            ("g", &s.g),
            ("g_filtered", &s.g_filtered),
            ("roll_deg", &s.roll_deg),
            ("pitch_deg", &s.pitch_deg),
            ("yaw_deg", &s.yaw_deg),
            ("wall_angle_deg", &s.wall_angle_deg),
            ("body_tilt_deg", &s.body_tilt_deg),
            ("gx", &s.gx),
            ("gy", &s.gy),
            ("gz", &s.gz),
        ];
        let mut m = ser.serialize_map(Some(cols.len() + 1))?;
        for (name, v) in cols.iter().take(8) {
            m.serialize_entry(name, &Rounded(v, 1e4))?;
        }
        m.serialize_entry("contacts", &s.contacts)?;
        for (name, v) in cols.iter().skip(8) {
            m.serialize_entry(name, &Rounded(v, 1e4))?;
        }
        for (name, v) in s.full_columns() {
            if !v.is_empty() {
                m.serialize_entry(name, &Rounded(v, 1e4))?;
            }
        }
        // Last, so that a reader by column position meets the columns it knew.
        if !s.jerk_g_per_s.is_empty() {
            m.serialize_entry("jerk_g_per_s", &Rounded(&s.jerk_g_per_s, 1e4))?;
        }
        m.end()
    }
}

struct Rounded<'a>(&'a [f64], f64);

impl Serialize for Rounded<'_> {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        ser.collect_seq(self.0.iter().map(|x| round_to(*x, self.1)))
    }
}

/// `x` rounded to the nearest multiple of `1/scale`; non-finite values (which
/// the model never produces) become null rather than invalid JSON.
pub fn round_to(x: f64, scale: f64) -> Option<f64> {
    x.is_finite().then(|| (x * scale).round() / scale + 0.0)
}

fn round6<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    round_to(*x, 1e6).serialize(s)
}

fn round6_opt<S: Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    x.and_then(|v| round_to(v, 1e6)).serialize(s)
}

fn round6_xyz<S: Serializer>(p: &Option<[f64; 3]>, s: S) -> Result<S::Ok, S::Error> {
    p.map(|p| p.map(|c| round_to(c, 1e6))).serialize(s)
}
