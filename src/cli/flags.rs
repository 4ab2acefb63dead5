//! The one flag table: each flag of `simulate` and `check` with the options
//! field it sets, declared once. The table builds the flags' clap arguments,
//! turns what was given into the same `options` object that HTTP takes, and
//! names the flag in a message about a field.

use super::{Invalid, read_text};
use clap::{Arg, ArgAction, ArgMatches, Command};
use serde_json::{Map, Value, json};
use slidecheck::check::population::{
    DEFAULT_RIDERS, DEFAULT_SAMPLE_MASS_KG, DEFAULT_SAMPLE_SEED, DEFAULT_SAMPLE_START_SPEED_MPS,
    DEFAULT_START_SPEEDS_MPS, default_friction, default_sample_friction,
};
use slidecheck::check::request::{DEFAULT_BIN_M, DEFAULT_DISPATCH_GAP_M};
use slidecheck::geometry::audit::DEFAULT_WALL_MARGIN_M;
use slidecheck::rider::PRESETS;
use slidecheck::safety::rulebook::{DEFAULT_ID, RuleBook};
use slidecheck::sim::SimOptions;
use slidecheck::sim::options::Model;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// The commands that take option flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cmd {
    Simulate,
    Check,
}

/// How a flag's text becomes the field's JSON value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// A number.
    Number,
    /// A whole number.
    Count,
    /// `a,b,c` as a list, `FROM:TO:STEP` as a range.
    List,
    /// `FROM:TO`.
    Span,
    /// A string as given.
    Text,
    /// The contents of the named file.
    FileText,
    /// A preset name, or a rider JSON file read in.
    Rider,
    /// Comma-separated presets and rider files.
    Riders,
    /// `PATH=VALUE`, repeatable, into an object.
    Limits,
}

/// One flag.
#[derive(Debug)]
struct Flag {
    long: &'static str,
    /// The options field, dotted when nested (`sample.count`).
    field: &'static str,
    kind: Kind,
    cmds: &'static [Cmd],
    value_name: &'static str,
    help: &'static str,
    /// The value the field takes when neither the flag nor `--options`
    /// gives it, written from the library's own defaults (so the help
    /// cannot state another): shown as `[default: ..]`.
    default: Option<fn() -> String>,
}

const SIM: &[Cmd] = &[Cmd::Simulate];
const CHECK: &[Cmd] = &[Cmd::Check];
const BOTH: &[Cmd] = &[Cmd::Simulate, Cmd::Check];

/// Numbers as a list flag takes them: `0.05,0.08,0.12`.
fn numbers(v: &[f64]) -> String {
    v.iter().map(f64::to_string).collect::<Vec<_>>().join(",")
}

fn sim() -> SimOptions {
    SimOptions::default()
}

/// A default that differs between the models: the default model's, then the
/// other's.
fn by_model(f: fn(Model) -> String) -> String {
    let model = sim().model;
    let other: Vec<String> = Model::ALL
        .iter()
        .filter(|&&m| m != model)
        .map(|&m| format!("{} with --model {}", f(m), m.as_str()))
        .collect();
    format!("{} ({})", f(model), other.join(", "))
}

/// The default rule set's G filter cut-off (Hz).
fn rule_set_cutoff() -> String {
    RuleBook::built_in_toml(DEFAULT_ID)
        .and_then(|t| RuleBook::from_toml(t, &[]).ok())
        .map_or_else(String::new, |(b, _)| {
            format!("the rule set's, {} for {DEFAULT_ID}", b.filter_cutoff_hz())
        })
}

#[rustfmt::skip]
const FLAGS: &[Flag] = &[
    Flag { long: "model", field: "model", kind: Kind::Text, cmds: BOTH, value_name: "MODEL",
        help: "Ride model: `full` (the seed's contact and friction with air drag, the water's flow and bracing) or `seed` (the seed paper's passive rider, no air, no water)",
        default: Some(|| sim().model.as_str().to_string()) },
    Flag { long: "rider", field: "rider", kind: Kind::Rider, cmds: SIM, value_name: "RIDER",
        help: "A rider preset or a rider JSON file",
        default: Some(|| sim().rider.name) },
    Flag { long: "start-speed", field: "start_speed_mps", kind: Kind::Number, cmds: SIM, value_name: "MPS",
        help: "Push-off speed along the tangent (m/s)",
        default: Some(|| sim().start_speed_mps.to_string()) },
    Flag { long: "friction", field: "friction", kind: Kind::Number, cmds: SIM, value_name: "MU",
        help: "Friction coefficient overriding the design's everywhere",
        default: None },
    Flag { long: "riders", field: "riders", kind: Kind::Riders, cmds: CHECK, value_name: "LIST",
        help: "Riders: presets and rider JSON files, comma-separated; without it the design's `vehicle` picks them (tube: tube,double-tube, those that fit the chute; raft: raft), else the body presets",
        default: Some(|| DEFAULT_RIDERS.join(",")) },
    Flag { long: "friction", field: "friction", kind: Kind::List, cmds: CHECK, value_name: "LIST",
        help: "Friction values: `0.05,0.08,0.12` or `FROM:TO:STEP`; without it the model's grid, spread about the design's measured friction where its metadata.calibration (compare --write-design) records one",
        default: Some(|| by_model(|m| numbers(default_friction(m)))) },
    Flag { long: "start-speeds", field: "start_speed_mps", kind: Kind::List, cmds: CHECK, value_name: "LIST",
        help: "Push-off speeds (m/s): `0,1,2` or `FROM:TO:STEP`",
        default: Some(|| numbers(DEFAULT_START_SPEEDS_MPS)) },
    Flag { long: "sample", field: "sample.count", kind: Kind::Count, cmds: CHECK, value_name: "N",
        help: "Instead of the grid, a random sample of N riders (mass, friction, push-off)",
        default: None },
    Flag { long: "seed", field: "sample.seed", kind: Kind::Count, cmds: CHECK, value_name: "SEED",
        help: "Seed of the random sample",
        default: Some(|| DEFAULT_SAMPLE_SEED.to_string()) },
    Flag { long: "mass-range", field: "sample.mass_kg", kind: Kind::Span, cmds: CHECK, value_name: "FROM:TO",
        help: "Sampled rider mass (kg), `FROM:TO`",
        default: Some(|| { let (a, b) = DEFAULT_SAMPLE_MASS_KG; format!("{a}:{b}") }) },
    Flag { long: "friction-range", field: "sample.friction", kind: Kind::Span, cmds: CHECK, value_name: "FROM:TO",
        help: "Sampled friction, `FROM:TO`",
        default: Some(|| by_model(|m| { let (a, b) = default_sample_friction(m); format!("{a}:{b}") })) },
    Flag { long: "speed-range", field: "sample.start_speed_mps", kind: Kind::Span, cmds: CHECK, value_name: "FROM:TO",
        help: "Sampled push-off speed (m/s), `FROM:TO`",
        default: Some(|| { let (a, b) = DEFAULT_SAMPLE_START_SPEED_MPS; format!("{a}:{b}") }) },
    Flag { long: "rule-set", field: "rule_set", kind: Kind::Text, cmds: BOTH, value_name: "ID",
        help: "Built-in rule set: en1069-1 or astm-f2291 (informative)",
        default: Some(|| DEFAULT_ID.to_string()) },
    Flag { long: "rules", field: "rules_toml", kind: Kind::FileText, cmds: BOTH, value_name: "FILE",
        help: "A rule-set TOML file instead of a built-in one",
        default: None },
    Flag { long: "limit", field: "limits", kind: Kind::Limits, cmds: BOTH, value_name: "PATH=VALUE",
        help: "Override one limit of the rule set, by its dotted path (repeatable)",
        default: None },
    Flag { long: "bin", field: "bin_m", kind: Kind::Number, cmds: CHECK, value_name: "M",
        help: "Width of the envelope bins along the chute (m)",
        default: Some(|| DEFAULT_BIN_M.to_string()) },
    Flag { long: "gap", field: "dispatch_gap_m", kind: Kind::Number, cmds: CHECK, value_name: "M",
        help: "Safety gap between consecutive riders for the dispatch interval (m)",
        default: Some(|| DEFAULT_DISPATCH_GAP_M.to_string()) },
    Flag { long: "wall-margin", field: "wall_margin_m", kind: Kind::Number, cmds: CHECK, value_name: "M",
        help: "The audit's clearance between parts of the tube beyond two radii (m)",
        default: Some(|| DEFAULT_WALL_MARGIN_M.to_string()) },
    Flag { long: "dt", field: "dt_s", kind: Kind::Number, cmds: BOTH, value_name: "S",
        help: "Integration step (s)",
        default: Some(|| sim().dt_s.to_string()) },
    Flag { long: "g-filter", field: "g_filter_hz", kind: Kind::Number, cmds: BOTH, value_name: "HZ",
        help: "G low-pass cut-off (Hz), 0 = none",
        default: Some(rule_set_cutoff) },
    Flag { long: "max-time", field: "max_time_s", kind: Kind::Number, cmds: BOTH, value_name: "S",
        help: "Cap on simulated time per ride (s)",
        default: Some(|| sim().max_time_s.to_string()) },
    Flag { long: "start-s", field: "start_s_m", kind: Kind::Number, cmds: BOTH, value_name: "M",
        help: "Chute length where the rider's centre of mass starts (m)",
        default: Some(|| sim().start_s_m.to_string()) },
    Flag { long: "sample-interval", field: "sample_interval_s", kind: Kind::Number, cmds: BOTH, value_name: "S",
        help: "Interval between series samples (s)",
        default: Some(|| sim().sample_interval_s.to_string()) },
    Flag { long: "step", field: "step", kind: Kind::Text, cmds: BOTH, value_name: "STEP",
        help: "The full model's time step: adaptive (by its error, recorded every --dt) or fixed (every --dt); the seed model's is fixed",
        default: Some(|| if sim().fixed_step { "fixed" } else { "adaptive" }.to_string()) },
];

fn flags(cmd: Cmd) -> impl Iterator<Item = &'static Flag> {
    FLAGS.iter().filter(move |f| f.cmds.contains(&cmd))
}

/// The flags of `cmd` added to its clap command.
/// Whether this run shows the flags' help (`--help`, the manual page, the
/// completion scripts): their defaults are worked out only then, since the
/// G filter's parses the default rule set (1.3 M instructions, half of a
/// bare start, that a ride or `--version` would pay for nothing).
static HELP_SHOWN: AtomicBool = AtomicBool::new(false);

/// Says whether this run shows the flags' help; call before the command is
/// built (`Cli::parse`, `Cli::command`).
pub fn show_help_defaults(shown: bool) {
    HELP_SHOWN.store(shown, Ordering::Relaxed);
}

/// Whether `args` (the command line after the program) ask for help.
pub fn asks_for_help(args: impl IntoIterator<Item = std::ffi::OsString>) -> bool {
    args.into_iter()
        .any(|a| a == "-h" || a == "--help" || a == "help")
}

fn augment(mut c: Command, cmd: Cmd) -> Command {
    let with_defaults = HELP_SHOWN.load(Ordering::Relaxed);
    for f in flags(cmd) {
        let mut help = f.help.to_string();
        if matches!(f.kind, Kind::Rider | Kind::Riders) {
            help.push_str(&format!(" (presets: {})", PRESETS.join(", ")));
        }
        if let Some(d) = f.default.filter(|_| with_defaults) {
            help.push_str(&format!(" [default: {}]", d()));
        }
        let arg = Arg::new(f.long)
            .long(f.long)
            .value_name(f.value_name)
            .help(help);
        c = c.arg(match f.kind {
            Kind::Number => arg.value_parser(clap::value_parser!(f64)),
            Kind::Count => arg.value_parser(clap::value_parser!(u64)),
            Kind::Limits => arg.action(ArgAction::Append),
            _ => arg,
        });
    }
    c
}

/// The option flags of a command as clap arguments (`C` is [`SIMULATE`] or
/// [`CHECK`]), for `#[command(flatten)]`.
#[derive(Debug, Clone)]
pub struct OptionFlags<const C: u8>(pub Given);

/// `OptionFlags<SIMULATE>`: the flags of `simulate`.
pub const SIMULATE: u8 = 0;
/// `OptionFlags<CHECK>`: the flags of `check`.
pub const CHECK_CMD: u8 = 1;

const fn cmd_of(c: u8) -> Cmd {
    if c == SIMULATE {
        Cmd::Simulate
    } else {
        Cmd::Check
    }
}

impl<const C: u8> clap::FromArgMatches for OptionFlags<C> {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        Ok(Self(Given::from_matches(cmd_of(C), m)))
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

impl<const C: u8> clap::Args for OptionFlags<C> {
    fn augment_args(c: Command) -> Command {
        augment(c, cmd_of(C))
    }

    fn augment_args_for_update(c: Command) -> Command {
        augment(c, cmd_of(C))
    }
}

/// A flag as given.
#[derive(Debug, Clone)]
enum Raw {
    Number(f64),
    Count(u64),
    Texts(Vec<String>),
}

/// The option flags given to one command, in table order.
#[derive(Debug, Clone)]
pub struct Given {
    cmd: Cmd,
    values: Vec<(&'static Flag, Raw)>,
}

impl Given {
    pub fn from_matches(cmd: Cmd, m: &ArgMatches) -> Given {
        let values = flags(cmd)
            .filter_map(|f| {
                let raw = match f.kind {
                    Kind::Number => Raw::Number(*m.get_one::<f64>(f.long)?),
                    Kind::Count => Raw::Count(*m.get_one::<u64>(f.long)?),
                    _ => Raw::Texts(m.get_many::<String>(f.long)?.cloned().collect()),
                };
                Some((f, raw))
            })
            .collect();
        Given { cmd, values }
    }

    /// Whether the flag that sets `field` was given.
    pub fn has(&self, field: &str) -> bool {
        self.values.iter().any(|(f, _)| f.field == field)
    }

    /// The options object the flags make (files named by them read in).
    pub fn options(&self) -> Result<Map<String, Value>, Invalid> {
        let mut o = Map::new();
        for (f, raw) in &self.values {
            let v = value(f, raw)?;
            match f.field.split_once('.') {
                Some((outer, inner)) => {
                    let entry = o.entry(outer).or_insert_with(|| json!({}));
                    entry[inner] = v;
                }
                None => {
                    o.insert(f.field.into(), v);
                }
            }
        }
        Ok(o)
    }

    /// The flag that sets the options field `field` (`dt_s`, `friction[2]`,
    /// `sample.count`, `rider.mass_kg`), for messages; `--options` otherwise.
    pub fn flag_of(&self, field: &str) -> String {
        let sets = |f: &Flag| {
            [".", "["]
                .iter()
                .any(|sep| field == f.field || field.starts_with(&format!("{}{sep}", f.field)))
                || f.field
                    .split_once('.')
                    .is_some_and(|(outer, _)| outer == field)
        };
        flags(self.cmd)
            .find(|f| sets(f))
            .map_or("--options".into(), |f| format!("--{}", f.long))
    }
}

fn value(f: &Flag, raw: &Raw) -> Result<Value, Invalid> {
    let flag = format!("--{}", f.long);
    let texts = match raw {
        Raw::Number(x) => return Ok((*x).into()),
        Raw::Count(n) => return Ok((*n).into()),
        Raw::Texts(t) => t,
    };
    let one = texts.last().map(String::as_str).unwrap_or_default();
    match f.kind {
        Kind::List => list(&flag, one),
        Kind::Span => span(&flag, one),
        Kind::Text => Ok(Value::String(one.into())),
        Kind::FileText => Ok(Value::String(read_text(Path::new(one))?)),
        Kind::Rider => rider(&flag, one),
        Kind::Riders => one
            .split(',')
            .map(|r| rider(&flag, r))
            .collect::<Result<_, _>>()
            .map(Value::Array),
        Kind::Limits => {
            let mut m = Map::new();
            for l in texts {
                let Some((path, v)) = l.split_once('=') else {
                    return Err(Invalid(format!(
                        "{flag} {l}: give PATH=VALUE, e.g. g_never.limit_g=4.5"
                    )));
                };
                m.insert(path.trim().into(), number(&flag, v)?.into());
            }
            Ok(Value::Object(m))
        }
        // Read by clap as numbers, never as text (`Given::from_matches`).
        Kind::Number | Kind::Count => Err(Invalid(format!("{flag} {one}: not a number"))),
    }
}

fn number(flag: &str, s: &str) -> Result<f64, Invalid> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| Invalid(format!("{flag} {s}: `{}` is not a number", s.trim())))
}

/// `a,b,c` as a list, `FROM:TO:STEP` as a range.
fn list(flag: &str, s: &str) -> Result<Value, Invalid> {
    let parts: Vec<&str> = s.split(':').collect();
    match parts.as_slice() {
        [from, to, step] => Ok(
            json!({"from": number(flag, from)?, "to": number(flag, to)?, "step": number(flag, step)?}),
        ),
        [_] => s
            .split(',')
            .map(|x| number(flag, x).map(Value::from))
            .collect::<Result<Vec<_>, _>>()
            .map(Value::Array),
        _ => Err(Invalid(format!(
            "{flag} {s}: give `a,b,c` or `FROM:TO:STEP`"
        ))),
    }
}

fn span(flag: &str, s: &str) -> Result<Value, Invalid> {
    match s.split(':').collect::<Vec<_>>().as_slice() {
        [from, to] => Ok(json!({"from": number(flag, from)?, "to": number(flag, to)?})),
        _ => Err(Invalid(format!("{flag} {s}: give `FROM:TO`"))),
    }
}

/// A preset's name, or the JSON of a rider file.
/// A rider flag's value: a preset's name, or a rider JSON file's content.
pub fn rider(flag: &str, item: &str) -> Result<Value, Invalid> {
    let item = item.trim();
    if PRESETS.contains(&item) {
        return Ok(Value::String(item.into()));
    }
    let path = Path::new(item);
    if !path.exists() {
        return Err(Invalid(format!(
            "{flag} {item}: neither a preset ({}) nor a readable file",
            PRESETS.join(", ")
        )));
    }
    serde_json::from_str(&read_text(path)?)
        .map_err(|e| Invalid(format!("{flag} {item}: not valid JSON: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_flag_is_declared_once_per_command_and_named_back() {
        for cmd in [Cmd::Simulate, Cmd::Check] {
            let all: Vec<&Flag> = flags(cmd).collect();
            for (i, f) in all.iter().enumerate() {
                let twice = all[i + 1..]
                    .iter()
                    .any(|g| g.long == f.long || g.field == f.field);
                assert!(!twice, "--{} or {} declared twice", f.long, f.field);
                let given = Given {
                    cmd,
                    values: Vec::new(),
                };
                assert_eq!(given.flag_of(f.field), format!("--{}", f.long));
            }
        }
        let check = Given {
            cmd: Cmd::Check,
            values: Vec::new(),
        };
        assert_eq!(check.flag_of("friction[2]"), "--friction");
        assert_eq!(check.flag_of("sample"), "--sample");
        assert_eq!(check.flag_of("riders[1].mass_kg"), "--riders");
        assert_eq!(check.flag_of("limits.g_never.limit_g"), "--limit");
        assert_eq!(check.flag_of("rider"), "--options");
    }
}
