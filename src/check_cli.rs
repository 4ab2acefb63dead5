//! `slidecheck check`: flags become the same `options` object the HTTP API
//! takes, so the command line and the service validate (and answer) alike.

use crate::{Invalid, design_value, read_text};
use clap::Args;
use serde_json::{Map, Value, json};
use slidecheck::check::{self, CheckRequest, html};
use slidecheck::input::InputError;
use slidecheck::sim::NoObserver;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args)]
pub struct CheckArgs {
    /// The design JSON file (`-` reads standard input), or a CAD centreline
    /// `.csv` (x,y,z per line).
    design: PathBuf,
    /// Print the whole result as JSON instead of a summary.
    #[arg(long)]
    json: bool,
    /// Indent the JSON.
    #[arg(long)]
    pretty: bool,
    /// Write the printable HTML report to FILE.
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// A JSON options object, as in `POST /api/v1/checks`; flags override it.
    #[arg(long, value_name = "FILE")]
    options: Option<PathBuf>,
    /// Built-in rule set: en1069-1 (default) or astm-f2291 (informative).
    #[arg(long, value_name = "ID")]
    rule_set: Option<String>,
    /// A rule-set TOML file instead of a built-in one.
    #[arg(long, value_name = "FILE")]
    rules: Option<PathBuf>,
    /// Override one limit of the rule set, by its dotted path (repeatable).
    #[arg(long, value_name = "PATH=VALUE")]
    limit: Vec<String>,
    /// Riders: presets and rider JSON files, comma-separated [default: child,adult,heavy].
    #[arg(long, value_name = "LIST")]
    riders: Option<String>,
    /// Friction values: `0.05,0.08,0.12` or `FROM:TO:STEP` [default: 0.05,0.08,0.12].
    #[arg(long, value_name = "LIST")]
    friction: Option<String>,
    /// Push-off speeds (m/s): `0,1,2` or `FROM:TO:STEP` [default: 0,1,2].
    #[arg(long, value_name = "LIST")]
    start_speeds: Option<String>,
    /// Instead of the grid, a random sample of N riders (mass, friction, push-off).
    #[arg(long, value_name = "N")]
    sample: Option<u64>,
    /// Seed of the random sample [default: 0].
    #[arg(long, value_name = "SEED")]
    seed: Option<u64>,
    /// Sampled rider mass (kg), `FROM:TO` [default: 25:120].
    #[arg(long, value_name = "FROM:TO")]
    mass_range: Option<String>,
    /// Sampled friction, `FROM:TO` [default: 0.05:0.12].
    #[arg(long, value_name = "FROM:TO")]
    friction_range: Option<String>,
    /// Sampled push-off speed (m/s), `FROM:TO` [default: 0:2].
    #[arg(long, value_name = "FROM:TO")]
    speed_range: Option<String>,
    /// Width of the envelope bins along the chute (m) [default: 0.5].
    #[arg(long, value_name = "M")]
    bin: Option<f64>,
    /// Safety gap between consecutive riders for the dispatch interval (m) [default: 5].
    #[arg(long, value_name = "M")]
    gap: Option<f64>,
    /// The audit's clearance between parts of the tube beyond two radii (m) [default: 0.2].
    #[arg(long, value_name = "M")]
    wall_margin: Option<f64>,
    /// Integration step (s) [default: 0.002].
    #[arg(long, value_name = "S")]
    dt: Option<f64>,
    /// G low-pass cut-off (Hz), 0 = none [default: the rule set's, 5].
    #[arg(long, value_name = "HZ")]
    g_filter: Option<f64>,
    /// Cap on simulated time per ride (s) [default: 120].
    #[arg(long, value_name = "S")]
    max_time: Option<f64>,
    /// Chute length where every rider starts (m) [default: 0].
    #[arg(long, value_name = "M")]
    start_s: Option<f64>,
    /// Interval between series samples (s) [default: 0.01].
    #[arg(long, value_name = "S")]
    sample_interval: Option<f64>,
}

/// The flag for each options field, for messages.
const FLAGS: &[(&str, &str)] = &[
    ("riders", "--riders"),
    ("friction", "--friction"),
    ("start_speed_mps", "--start-speeds"),
    ("sample.count", "--sample"),
    ("sample.seed", "--seed"),
    ("sample.mass_kg", "--mass-range"),
    ("sample.friction", "--friction-range"),
    ("sample.start_speed_mps", "--speed-range"),
    ("sample", "--sample"),
    ("rule_set", "--rule-set"),
    ("rules_toml", "--rules"),
    ("limits", "--limit"),
    ("bin_m", "--bin"),
    ("dispatch_gap_m", "--gap"),
    ("wall_margin_m", "--wall-margin"),
    ("dt_s", "--dt"),
    ("g_filter_hz", "--g-filter"),
    ("max_time_s", "--max-time"),
    ("start_s_m", "--start-s"),
    ("sample_interval_s", "--sample-interval"),
];

fn flag_of(options_field: &str) -> &'static str {
    FLAGS
        .iter()
        .find(|(f, _)| {
            options_field == *f
                || options_field.starts_with(&format!("{f}."))
                || options_field.starts_with(&format!("{f}["))
        })
        .map_or("--options", |(_, flag)| flag)
}

fn errors(design: &Path, e: &InputError) -> Invalid {
    let mut d = Vec::new();
    let mut o = Vec::new();
    for fe in &e.errors {
        if let Some(f) = fe
            .field
            .strip_prefix("design.")
            .or((fe.field == "design").then_some(""))
        {
            d.push(format!(
                "  {}",
                if f.is_empty() {
                    fe.message.clone()
                } else {
                    format!("{f}: {}", fe.message)
                }
            ));
        } else {
            let f = fe.field.strip_prefix("options.").unwrap_or(&fe.field);
            o.push(format!("  {} ({}): {}", flag_of(f), fe.field, fe.message));
        }
    }
    let mut msg = String::new();
    if !d.is_empty() {
        msg.push_str(&format!(
            "invalid design {}:\n{}",
            design.display(),
            d.join("\n")
        ));
    }
    if !o.is_empty() {
        if !msg.is_empty() {
            msg.push('\n');
        }
        msg.push_str(&format!("invalid options:\n{}", o.join("\n")));
    }
    Invalid(msg)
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

fn rider(item: &str) -> Result<Value, Invalid> {
    let item = item.trim();
    if slidecheck::rider::PRESETS.contains(&item) {
        return Ok(Value::String(item.into()));
    }
    let path = Path::new(item);
    if !path.exists() {
        return Err(Invalid(format!(
            "--riders {item}: neither a preset (adult, child, heavy) nor a readable file"
        )));
    }
    serde_json::from_str(&read_text(path)?)
        .map_err(|e| Invalid(format!("--riders {item}: not valid JSON: {e}")))
}

impl CheckArgs {
    fn options(&self) -> Result<Value, Invalid> {
        let mut o: Map<String, Value> = match &self.options {
            None => Map::new(),
            Some(p) => match serde_json::from_str(&read_text(p)?) {
                Ok(Value::Object(m)) => m,
                Ok(_) => {
                    return Err(Invalid(format!(
                        "--options {}: must hold a JSON object",
                        p.display()
                    )));
                }
                Err(e) => {
                    return Err(Invalid(format!(
                        "--options {}: not valid JSON: {e}",
                        p.display()
                    )));
                }
            },
        };
        // A population flag replaces the file's population of the other kind.
        if self.sample.is_some() {
            for k in ["riders", "friction", "start_speed_mps"] {
                o.remove(k);
            }
        } else if self.riders.is_some() || self.friction.is_some() || self.start_speeds.is_some() {
            o.remove("sample");
        }
        let mut set = |k: &str, v: Value| {
            o.insert(k.into(), v);
        };
        if let Some(r) = &self.riders {
            set(
                "riders",
                Value::Array(r.split(',').map(rider).collect::<Result<_, _>>()?),
            );
        }
        if let Some(f) = &self.friction {
            set("friction", list("--friction", f)?);
        }
        if let Some(v) = &self.start_speeds {
            set("start_speed_mps", list("--start-speeds", v)?);
        }
        if let Some(n) = self.sample {
            let mut s = json!({"count": n, "seed": self.seed.unwrap_or(0)});
            for (key, flag, v) in [
                ("mass_kg", "--mass-range", &self.mass_range),
                ("friction", "--friction-range", &self.friction_range),
                ("start_speed_mps", "--speed-range", &self.speed_range),
            ] {
                if let Some(v) = v {
                    s[key] = span(flag, v)?;
                }
            }
            set("sample", s);
        } else if self.seed.is_some()
            || self.mass_range.is_some()
            || self.friction_range.is_some()
            || self.speed_range.is_some()
        {
            return Err(Invalid(
                "--seed, --mass-range, --friction-range and --speed-range need --sample N".into(),
            ));
        }
        if let Some(id) = &self.rule_set {
            set("rule_set", Value::String(id.clone()));
        }
        if let Some(p) = &self.rules {
            set("rules_toml", Value::String(read_text(p)?));
        }
        if !self.limit.is_empty() {
            let mut m = Map::new();
            for l in &self.limit {
                let Some((path, v)) = l.split_once('=') else {
                    return Err(Invalid(format!(
                        "--limit {l}: give PATH=VALUE, e.g. g_never.limit_g=4.5"
                    )));
                };
                m.insert(path.trim().into(), number("--limit", v)?.into());
            }
            set("limits", Value::Object(m));
        }
        for (key, v) in [
            ("bin_m", self.bin),
            ("dispatch_gap_m", self.gap),
            ("wall_margin_m", self.wall_margin),
            ("dt_s", self.dt),
            ("g_filter_hz", self.g_filter),
            ("max_time_s", self.max_time),
            ("start_s_m", self.start_s),
            ("sample_interval_s", self.sample_interval),
        ] {
            if let Some(v) = v {
                set(key, v.into());
            }
        }
        Ok(Value::Object(o))
    }
}

/// Runs the check; the exit code is the verdict.
pub fn check(a: &CheckArgs) -> Result<ExitCode, Invalid> {
    let design = design_value(&a.design)?;
    let body = json!({"design": design, "options": a.options()?});
    let req = CheckRequest::from_json(&body).map_err(|e| errors(&a.design, &e))?;
    let result = match check::run(&req, &mut NoObserver) {
        Ok(r) => r,
        Err(check::CheckError::Input(e)) => return Err(errors(&a.design, &e.prefixed("options"))),
        Err(check::CheckError::Interrupted) => {
            return Err(Invalid("the check was interrupted".into()));
        }
    };
    if let Some(p) = &a.report {
        std::fs::write(p, html::report(&result))
            .map_err(|e| Invalid(format!("cannot write the report {}: {e}", p.display())))?;
    }
    if a.json {
        let json = if a.pretty {
            serde_json::to_string_pretty(&result)
        } else {
            serde_json::to_string(&result)
        }
        .map_err(|e| Invalid(format!("cannot write the result: {e}")))?;
        println!("{json}");
    } else {
        print!("{}", summary(&result));
    }
    Ok(if result.verdict.pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The human summary on stdout.
fn summary(r: &check::CheckResult) -> String {
    let v = &r.verdict;
    let mut s = format!(
        "{}: {} under {} ({} {}{}): {} of {} cases fail\n",
        r.design.name,
        if v.pass { "PASS" } else { "FAIL" },
        v.standard,
        v.rule_set,
        v.rule_set_version,
        if v.modified { ", limits modified" } else { "" },
        v.cases_failed,
        v.cases_run
    );
    for line in &v.reasons {
        s.push_str(&format!("  fail: {line}\n"));
    }
    for line in &v.warnings {
        s.push_str(&format!("  warning: {line}\n"));
    }
    let d = &r.dispatch;
    match d.interval_s {
        Some(t) => s.push_str(&format!(
            "  dispatch interval: {t:.2} s (gap {} m; case {} ahead of case {})\n",
            d.gap_m,
            d.leader_case.unwrap_or(0),
            d.follower_case.unwrap_or(0)
        )),
        None => s.push_str(&format!(
            "  dispatch interval: none, case {} stops near {:.1} m and blocks the chute\n",
            d.blocked_by_case.unwrap_or(0),
            d.blocked_at_m.unwrap_or(0.0)
        )),
    }
    s
}
