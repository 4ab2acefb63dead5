//! Simulation options (docs/contract.md, "Simulation options"), their defaults and
//! limits, read from the `options` object of a request or from command-line flags.

use crate::geometry::Axis;
use crate::input::{InputError, Num, Reader};
use crate::rider::Rider;
use serde_json::Value;

/// Default integration step (s): the seed's, and stable with margin.
pub const DEFAULT_DT_S: f64 = 0.002;
/// Default cap on simulated time (s).
pub const DEFAULT_MAX_TIME_S: f64 = 120.0;
/// Largest `max_time_s` accepted (s).
pub const MAX_MAX_TIME_S: f64 = 600.0;
/// Default interval between series samples (s).
pub const DEFAULT_SAMPLE_INTERVAL_S: f64 = 0.01;
/// Default G low-pass cut-off (Hz): amusement-ride practice (docs/model.md,
/// "G-load and the filter"); a rule set's own cut-off takes its place.
pub const DEFAULT_G_FILTER_HZ: f64 = 5.0;
/// Default push-off speed along the tangent (m/s).
pub const DEFAULT_START_SPEED_MPS: f64 = 1.0;
/// Smallest and largest integration step accepted (s).
pub const DT_RANGE_S: (f64, f64) = (1e-5, 0.01);
/// Most integration steps in one ride (`max_time_s / dt_s`); bounds memory.
pub const MAX_STEPS: f64 = 2_000_000.0;
/// Most series samples in one ride (`max_time_s / sample_interval_s`).
pub const MAX_SAMPLES: f64 = 100_000.0;
/// A rider whose chute position has not advanced by [`STALL_MIN_ADVANCE_M`] for
/// this long (s) has stalled: stopped, or sliding to and fro in a dip. The
/// default; a rule set's `stall` limits take its place.
pub const STALL_WINDOW_S: f64 = 2.0;
/// See [`STALL_WINDOW_S`] (m).
pub const STALL_MIN_ADVANCE_M: f64 = 0.1;

/// Which ride model (docs/model.md, "Models").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Model {
    /// The seed paper's: a passive rider of three contact spheres in a dry
    /// tube, no air; its results are what they were before the full model.
    Seed,
    /// The default: what real slides add to the seed's model (air drag,
    /// flowing water, a rider who holds position on soft tissue, tubes and
    /// rafts), validated against real slides (docs/validation.md).
    #[default]
    Full,
}

impl Model {
    pub const ALL: [Model; 2] = [Model::Full, Model::Seed];

    pub fn as_str(self) -> &'static str {
        match self {
            Model::Full => "full",
            Model::Seed => "seed",
        }
    }

    pub fn parse(s: &str) -> Option<Model> {
        Model::ALL.into_iter().find(|m| m.as_str() == s)
    }
}

/// Everything a ride needs besides the design.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// The ride model.
    pub model: Model,
    pub rider: Rider,
    /// Cut-off of the zero-phase low-pass applied to G (Hz); 0 = none.
    pub g_filter_hz: f64,
    /// Chute length where the centre of mass starts (m), in `[0, length)`.
    pub start_s_m: f64,
    /// Push-off speed along the tangent (m/s).
    pub start_speed_mps: f64,
    /// Integration step (s).
    pub dt_s: f64,
    /// Cap on simulated time (s); the outcome is `time_limit` when reached.
    pub max_time_s: f64,
    /// Friction coefficient that overrides the design's everywhere.
    pub friction: Option<f64>,
    /// Interval between series samples (s), whatever `dt_s` is.
    pub sample_interval_s: f64,
    /// The stall test: less than `stall_min_advance_m` (m) of progress along
    /// the chute in `stall_window_s` (s) ends the ride as stalled. Not options
    /// of their own: they come from the rule set judging the ride.
    pub stall_window_s: f64,
    pub stall_min_advance_m: f64,
    /// The share of the water's drag a rider faster than the water feels
    /// ([`super::water::PLANING_FACTOR`] by default). Not an option of the
    /// request: nothing reads it from user JSON or writes it into a result;
    /// it is a knob for fitting the model to the validation set
    /// ([`crate::validation`]) without recompiling.
    pub planing_factor: f64,
    /// Whether the full model steps at `dt_s` throughout (`options.step`
    /// `"fixed"`) instead of by its error (`"adaptive"`, the default); the
    /// seed model always does. The fixed step is the reference the adaptive
    /// step's error is stated against (docs/model.md, "The time step").
    pub fixed_step: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            model: Model::default(),
            rider: Rider::preset("adult").expect("the adult preset exists"),
            g_filter_hz: DEFAULT_G_FILTER_HZ,
            start_s_m: 0.0,
            start_speed_mps: DEFAULT_START_SPEED_MPS,
            dt_s: DEFAULT_DT_S,
            max_time_s: DEFAULT_MAX_TIME_S,
            friction: None,
            sample_interval_s: DEFAULT_SAMPLE_INTERVAL_S,
            stall_window_s: STALL_WINDOW_S,
            stall_min_advance_m: STALL_MIN_ADVANCE_M,
            planing_factor: super::water::PLANING_FACTOR,
            fixed_step: false,
        }
    }
}

/// Option field names, as in the `options` object.
pub const OPTION_FIELDS: &[&str] = &[
    "model",
    "rider",
    "g_filter_hz",
    "start_s_m",
    "start_speed_mps",
    "dt_s",
    "max_time_s",
    "friction",
    "sample_interval_s",
    "step",
];

/// The values of `options.step`.
pub const STEPS: [&str; 2] = ["adaptive", "fixed"];

impl SimOptions {
    /// Reads an `options` object (absent fields take their defaults), then
    /// checks it with [`SimOptions::validate`]. Paths are relative (`dt_s`).
    pub fn from_json(v: Option<&Value>) -> Result<SimOptions, InputError> {
        let mut o = SimOptions::default();
        let Some(v) = v.filter(|v| !v.is_null()) else {
            return Ok(o);
        };
        let mut r = Reader::new();
        let Some(obj) = r.object(v, "") else {
            return Err(r.into_error());
        };
        r.deny_unknown(obj, "", OPTION_FIELDS);
        let mut rider_err = None;
        if let Some(rv) = obj.get("rider").filter(|v| !v.is_null()) {
            match Rider::from_json(rv, "rider") {
                Ok(rider) => o.rider = rider,
                Err(e) => rider_err = Some(e),
            }
        }
        if let Some(m) = r.opt_str(obj, "", "model") {
            match Model::parse(m) {
                Some(m) => o.model = m,
                None => r.error(
                    "model",
                    format!("unknown model \"{m}\"; expected \"full\" or \"seed\""),
                ),
            }
        }
        if let Some(step) = r.opt_str(obj, "", "step") {
            match step {
                "fixed" => o.fixed_step = true,
                "adaptive" if o.model == Model::Seed => r.error(
                    "step",
                    "the seed model steps at dt_s throughout: \"fixed\" or absent".to_string(),
                ),
                "adaptive" => o.fixed_step = false,
                other => r.error(
                    "step",
                    format!("unknown step \"{other}\"; expected \"adaptive\" or \"fixed\""),
                ),
            }
        }
        // The seed model's steps are fixed whatever was asked: one request.
        if o.model == Model::Seed {
            o.fixed_step = true;
        }
        let big = Num::NonNegative { max: f64::MAX };
        if let Some(x) = r.opt_num(obj, "", "g_filter_hz", big) {
            o.g_filter_hz = x;
        }
        if let Some(x) = r.opt_num(obj, "", "start_s_m", big) {
            o.start_s_m = x;
        }
        if let Some(x) = r.opt_num(obj, "", "start_speed_mps", big) {
            o.start_speed_mps = x;
        }
        if let Some(x) = r.opt_num(obj, "", "dt_s", Num::Positive { max: f64::MAX }) {
            o.dt_s = x;
        }
        if let Some(x) = r.opt_num(obj, "", "max_time_s", Num::Positive { max: f64::MAX }) {
            o.max_time_s = x;
        }
        if let Some(x) = r.opt_num(obj, "", "friction", big) {
            o.friction = Some(x);
        }
        if let Some(x) = r.opt_num(
            obj,
            "",
            "sample_interval_s",
            Num::Positive { max: f64::MAX },
        ) {
            o.sample_interval_s = x;
        }
        let mut errors = r.finish(()).err().map(|e| e.errors).unwrap_or_default();
        if let Some(e) = rider_err {
            errors.extend(e.errors);
        }
        if let Err(e) = o.validate() {
            // Only the ranges not already reported as type errors.
            for fe in e.errors {
                if !errors.iter().any(|x| x.field == fe.field) {
                    errors.push(fe);
                }
            }
        }
        if errors.is_empty() {
            Ok(o)
        } else {
            Err(InputError { errors })
        }
    }

    /// Checks ranges and the documented limits (README.md, "Limits").
    pub fn validate(&self) -> Result<(), InputError> {
        let mut r = Reader::new();
        self.check_ranges(&mut r);
        if r.has_errors() {
            return Err(r.into_error());
        }
        self.check_combinations(&mut r);
        r.finish(())
    }

    /// Each option within its own range, errors into `r`.
    fn check_ranges(&self, r: &mut Reader) {
        let mut check = |field: &str, x: f64, rule: Num| {
            r.num_value(&serde_json::json!(x), field, rule);
        };
        check(
            "dt_s",
            self.dt_s,
            Num::Range {
                min: DT_RANGE_S.0,
                max: DT_RANGE_S.1,
            },
        );
        check(
            "max_time_s",
            self.max_time_s,
            Num::Positive {
                max: MAX_MAX_TIME_S,
            },
        );
        check(
            "start_speed_mps",
            self.start_speed_mps,
            Num::NonNegative { max: 30.0 },
        );
        check(
            "start_s_m",
            self.start_s_m,
            Num::NonNegative { max: 5000.0 },
        );
        check(
            "g_filter_hz",
            self.g_filter_hz,
            Num::NonNegative { max: 50.0 },
        );
        check(
            "sample_interval_s",
            self.sample_interval_s,
            Num::Range {
                min: 0.001,
                max: 1.0,
            },
        );
        if let Some(f) = self.friction {
            check(
                "friction",
                f,
                Num::NonNegative {
                    max: crate::geometry::limits::MAX_FRICTION,
                },
            );
        }
    }

    /// The options that limit one another, errors into `r`: the steps and
    /// samples a ride may take, the samples no finer than the steps, the G
    /// filter well below the step rate. Only meaningful once every option is
    /// in range.
    fn check_combinations(&self, r: &mut Reader) {
        if self.max_time_s / self.dt_s > MAX_STEPS {
            r.error(
                "dt_s",
                format!(
                    "{} s with max_time_s {} makes {:.0} steps, over the limit of {MAX_STEPS}; raise dt_s or lower max_time_s",
                    self.dt_s,
                    self.max_time_s,
                    self.max_time_s / self.dt_s
                ),
            );
        }
        if self.max_time_s / self.sample_interval_s > MAX_SAMPLES {
            r.error(
                "sample_interval_s",
                format!(
                    "{} s with max_time_s {} makes over {MAX_SAMPLES} samples; raise sample_interval_s",
                    self.sample_interval_s, self.max_time_s
                ),
            );
        }
        if self.sample_interval_s < self.dt_s {
            r.error(
                "sample_interval_s",
                format!(
                    "{} s must not be shorter than dt_s {} s",
                    self.sample_interval_s, self.dt_s
                ),
            );
        }
        if self.g_filter_hz > 0.0 && self.g_filter_hz * self.dt_s > 0.25 {
            r.error(
                "g_filter_hz",
                format!(
                    "{} Hz must be below a quarter of the step rate 1/dt_s = {:.0} Hz",
                    self.g_filter_hz,
                    1.0 / self.dt_s
                ),
            );
        }
    }

    /// Checks what depends on the axis: the start lies on it.
    pub fn validate_for(&self, axis: &Axis) -> Result<(), InputError> {
        if self.start_s_m >= axis.length_m() {
            return Err(InputError::one(
                "start_s_m",
                format!(
                    "{} m is not before the end of the axis ({:.3} m)",
                    self.start_s_m,
                    axis.length_m()
                ),
            ));
        }
        Ok(())
    }
}
