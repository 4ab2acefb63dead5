//! Docs that cannot drift from the code: every `[default: ..]` that a
//! command's `--help` shows, every `default:` of the options in
//! `openapi.yaml` and the limits its description states, and the option
//! defaults of `docs/contract.md`, each equal to the value the code uses:
//! the defaults the service publishes (`GET /api/v1/defaults`, the page's
//! source), the service's own configuration and the library's constants.

use crate::support::slidecheck;
use serde_json::Value;
use slidecheck::service::config::Config;
use std::collections::BTreeMap;

/// `--flag` to the text of its `[default: ..]`, for every flag of `args`'
/// help that shows one.
fn help_defaults(args: &[&str]) -> BTreeMap<String, String> {
    let mut cmd = args.to_vec();
    cmd.push("--help");
    let out = slidecheck(&cmd);
    assert!(out.status.success(), "{args:?} --help");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    let mut found = BTreeMap::new();
    for line in text.lines() {
        let Some((_, rest)) = line.split_once("[default: ") else {
            continue;
        };
        let flag = line
            .split_whitespace()
            .find(|w| w.starts_with("--"))
            .map(|w| w.trim_end_matches(',').to_string())
            .unwrap_or_else(|| panic!("no flag on {line:?}"));
        let value = rest.split(']').next().unwrap_or_default().to_string();
        found.insert(flag, value);
    }
    found
}

/// The defaults the service publishes.
fn published() -> Value {
    let d = slidecheck::service::routes::defaults::build().unwrap_or_else(|e| panic!("{e}"));
    serde_json::to_value(d).unwrap_or_else(|e| panic!("{e}"))
}

fn num(v: &Value) -> String {
    v.as_f64()
        .map(|x| x.to_string())
        .unwrap_or_else(|| panic!("{v} is not a number"))
}

fn list(v: &Value) -> String {
    v.as_array()
        .unwrap_or_else(|| panic!("{v} is not a list"))
        .iter()
        .map(|x| match x {
            Value::String(s) => s.clone(),
            other => num(other),
        })
        .collect::<Vec<_>>()
        .join(",")
}

/// What the option flags of `simulate`, `check` and `compare` must show.
fn option_flag_defaults() -> BTreeMap<&'static str, String> {
    use slidecheck::check::population::{
        DEFAULT_SAMPLE_MASS_KG, DEFAULT_SAMPLE_SEED, DEFAULT_SAMPLE_START_SPEED_MPS,
        default_sample_friction,
    };
    use slidecheck::sim::options::Model;
    let d = published();
    let o = &d["options"];
    let default_set = d["default_rule_set"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    let cutoff = d["rule_sets"]
        .as_array()
        .and_then(|sets| sets.iter().find(|s| s["id"] == default_set.as_str()))
        .map(|s| num(&s["filter_cutoff_hz"]))
        .unwrap_or_else(|| panic!("the default rule set is published"));
    assert_eq!(
        o["model"], "full",
        "the notes below name the seed as the other model"
    );
    let span = |(a, b): (f64, f64)| format!("{a}:{b}");
    BTreeMap::from([
        (
            "--model",
            o["model"].as_str().unwrap_or_default().to_string(),
        ),
        (
            "--rider",
            o["rider"].as_str().unwrap_or_default().to_string(),
        ),
        ("--step", o["step"].as_str().unwrap_or_default().to_string()),
        ("--start-speed", num(&o["start_speed_mps"])),
        ("--dt", num(&o["dt_s"])),
        ("--max-time", num(&o["max_time_s"])),
        ("--start-s", num(&o["start_s_m"])),
        ("--sample-interval", num(&o["sample_interval_s"])),
        (
            "--g-filter",
            format!("the rule set's, {cutoff} for {default_set}"),
        ),
        ("--rule-set", default_set.clone()),
        ("--riders", list(&d["check"]["riders"])),
        (
            "--friction",
            format!(
                "{} ({} with --model seed)",
                list(&d["check"]["friction"]),
                list(&d["check"]["seed_friction"])
            ),
        ),
        ("--start-speeds", list(&d["check"]["start_speed_mps"])),
        ("--bin", num(&d["check"]["bin_m"])),
        ("--gap", num(&d["check"]["dispatch_gap_m"])),
        ("--wall-margin", num(&d["check"]["wall_margin_m"])),
        ("--seed", DEFAULT_SAMPLE_SEED.to_string()),
        ("--mass-range", span(DEFAULT_SAMPLE_MASS_KG)),
        (
            "--friction-range",
            format!(
                "{} ({} with --model seed)",
                span(default_sample_friction(Model::Full)),
                span(default_sample_friction(Model::Seed))
            ),
        ),
        ("--speed-range", span(DEFAULT_SAMPLE_START_SPEED_MPS)),
        ("--tube-radius", num(&d["design"]["tube_radius_m"])),
        ("--open-angle", num(&d["design"]["open_angle_deg"])),
        ("--units", "m".into()),
        ("--up-axis", "z".into()),
        (
            "--max-input-bytes",
            Config::default().max_body_bytes.to_string(),
        ),
    ])
}

/// Defaults that are a rule, not a value: each flag with the words its help
/// must start with.
const PROSE: &[(&str, &str)] = &[
    ("--format", "by extension"),
    ("--name", "the file's stem"),
    ("--smoothing", "the coordinates' rounding step"),
    ("--align", "auto"),
    ("--tilt", "auto"),
    ("--accel-units", "from the header"),
    ("--axes", "the generic layout's"),
    // Held to the code by the_x16_scales_the_help_names_are_the_codes.
    (
        "--counts-per-g",
        "2048 for the X16-1D and X16-5 at low gain",
    ),
    ("--static-dir", "./static"),
    ("--workers", "the number of cores"),
];

fn assert_flags(args: &[&str], want: &BTreeMap<&str, String>) {
    let shown = help_defaults(args);
    assert!(!shown.is_empty(), "{args:?} shows no defaults");
    for (flag, value) in &shown {
        if let Some(start) = PROSE.iter().find(|(f, _)| f == flag).map(|(_, s)| s) {
            assert!(value.starts_with(start), "{args:?} {flag}: {value:?}");
            continue;
        }
        let expected = want.get(flag.as_str()).unwrap_or_else(|| {
            panic!("{args:?} {flag} shows [default: {value}]: no code value to hold it to")
        });
        assert_eq!(value, expected, "{args:?} {flag}");
    }
}

#[test]
fn every_default_the_help_shows_is_the_codes() {
    let options = option_flag_defaults();
    for cmd in ["simulate", "check"] {
        assert_flags(&[cmd], &options);
    }
    let filter = slidecheck::measured::filter::Filter::default();
    let mut compare = options.clone();
    compare.insert("--filter", filter.kind.as_str().to_string());
    compare.insert("--cutoff", filter.cutoff_hz.to_string());
    compare.insert("--fit", "friction".into());
    assert_flags(&["compare"], &compare);

    let c = Config::default();
    // `./slidecheck-data` as the help writes it.
    let data = format!("./{}", c.data_dir.display());
    let serve = BTreeMap::from([
        ("--addr", c.addr.clone()),
        ("--data", data.clone()),
        ("--lease-time", c.lease_s.to_string()),
        ("--queue-capacity", c.queue_capacity.to_string()),
        ("--queue-share", c.queue_share.to_string()),
        ("--check-jobs", c.check_jobs.to_string()),
        ("--client-checks", c.client_checks.to_string()),
        ("--max-body-bytes", c.max_body_bytes.to_string()),
        ("--job-wall-time", c.job_wall_time_s.to_string()),
        ("--check-wall-time", c.check_wall_time_s.to_string()),
        ("--max-check-rides", c.max_check_rides.to_string()),
        ("--max-wait", c.max_wait_s.to_string()),
        ("--shutdown-grace", c.shutdown_grace_s.to_string()),
        ("--drain", c.drain_s.to_string()),
        ("--header-read-timeout", c.header_read_timeout_s.to_string()),
        ("--body-read-timeout", c.body_read_timeout_s.to_string()),
        ("--min-body-rate", c.min_body_rate_bps.to_string()),
        ("--send-timeout", c.send_timeout_s.to_string()),
        ("--max-answer-memory", c.max_answer_memory_mib.to_string()),
        ("--max-connections", c.max_connections.to_string()),
        (
            "--max-connections-per-addr",
            c.max_connections_per_addr.to_string(),
        ),
        ("--max-waiters-per-addr", c.max_waiters_per_addr.to_string()),
        ("--max-parallel-bodies", c.max_parallel_bodies.to_string()),
        ("--retention-days", c.retention_days.to_string()),
    ]);
    assert_flags(&["serve"], &serve);
    for keys in ["list", "create", "revoke"] {
        assert_flags(&["keys", keys], &BTreeMap::from([("--data", data.clone())]));
    }
    assert_flags(
        &["healthcheck"],
        &BTreeMap::from([
            ("--addr", c.addr.clone()),
            ("--timeout", "5".into()),
            // `/healthz`, as before the other probes existed.
            ("--probe", "health".into()),
        ]),
    );
}

fn openapi() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/openapi.yaml");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_yaml_ng::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// With thousands separated by `sep`, as the prose writes them.
fn grouped(n: usize, sep: &str) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push_str(sep);
        }
        out.push(c);
    }
    out
}

#[test]
fn the_openapi_defaults_and_stated_limits_are_the_codes() {
    let spec = openapi();
    let d = published();
    let c = Config::default();
    // The options' schema defaults.
    let schemas = &spec["components"]["schemas"];
    let mut checked = 0;
    for (name, field, schema) in ["Options", "CheckOptions"].iter().flat_map(|name| {
        let props = schemas[*name]["properties"].as_object();
        assert!(
            props.is_some(),
            "openapi.yaml has components.schemas.{name}"
        );
        props
            .into_iter()
            .flatten()
            .map(move |(f, s)| (*name, f.clone(), s.clone()))
    }) {
        let Some(default) = schema.get("default") else {
            continue;
        };
        let code = match field.as_str() {
            "friction" | "start_speed_mps" if name == "CheckOptions" => d["check"][&field].clone(),
            "rule_set" => d["default_rule_set"].clone(),
            "bin_m" | "dispatch_gap_m" | "wall_margin_m" => d["check"][&field].clone(),
            _ => d["options"][&field].clone(),
        };
        assert!(
            !code.is_null(),
            "{name}.{field}: the code publishes no default"
        );
        let same = match (default.as_f64(), code.as_f64()) {
            (Some(a), Some(b)) => a == b,
            _ => default == &code,
        };
        assert!(
            same,
            "{name}.{field}: openapi.yaml says {default}, the code {code}"
        );
        checked += 1;
    }
    assert!(checked >= 8, "{checked} option defaults checked");

    // The limits its description states, as it writes them.
    let text = spec["info"]["description"].as_str().unwrap_or_default();
    let text = text.split_whitespace().collect::<Vec<_>>().join(" ");
    let mib = c.max_body_bytes / (1024 * 1024);
    for phrase in [
        format!("at most the service's cap, {} s by default", c.max_wait_s),
        format!("bodies up to {mib} MiB"),
        format!("the limit ({mib} MiB by default)"),
        format!("sent within {} s of their headers", c.body_read_timeout_s),
        format!("headers within {} s", c.header_read_timeout_s),
        format!(
            "at most {} bodies read and parsed at once",
            c.max_parallel_bodies
        ),
        format!("{} open connections", grouped(c.max_connections, ",")),
        format!(
            "{} from one address",
            grouped(c.max_connections_per_addr, ",")
        ),
        format!("of at most {} rides", grouped(c.max_check_rides, " ")),
        format!(
            "wall time {} s per simulation and {} s per check",
            c.job_wall_time_s, c.check_wall_time_s
        ),
        format!("{} jobs waiting", c.queue_capacity),
        format!("at most {} s of simulated time", c.max_sim_time_s),
    ] {
        assert!(
            text.contains(&phrase),
            "openapi.yaml's description lacks {phrase:?}"
        );
    }
}

#[test]
fn the_contracts_option_defaults_are_the_codes() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/contract.md");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let d = published();
    let o = &d["options"];
    // The simulation options table: `| `field` | flag | unit | default | range |`.
    let section = text
        .split("## Simulation options")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .unwrap_or_else(|| panic!("docs/contract.md has a section Simulation options"));
    let mut checked = 0;
    for line in section.lines() {
        let line = line.replace("\\|", "/");
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 6 {
            continue;
        }
        let field = cells[1].trim_matches('`');
        let code = &o[field];
        if code.is_null() || field == "models" {
            continue;
        }
        let shown = cells[4].trim_matches('`').trim_matches('"');
        if field == "g_filter_hz" {
            assert!(shown.starts_with("the rule set's"), "{field}: {shown}");
            continue;
        }
        match code {
            Value::String(s) => assert_eq!(shown, s, "docs/contract.md's default of `{field}`"),
            other => assert_eq!(
                shown.parse::<f64>().ok(),
                other.as_f64(),
                "docs/contract.md's default of `{field}`: {shown}"
            ),
        }
        checked += 1;
    }
    assert!(
        checked >= 7,
        "{checked} option defaults checked in docs/contract.md"
    );
    // What is built is not listed as reserved.
    let reserved = text.split("## Reserved names").nth(1).unwrap_or_default();
    for claim in [
        "not implemented",
        "None of them",
        "exists in the code today",
    ] {
        assert!(
            !reserved.contains(claim),
            "docs/contract.md's reserved names: {claim:?}"
        );
    }
}

/// The X16 scales `compare --counts-per-g` names as its default are the
/// reader's.
#[test]
fn the_x16_scales_the_help_names_are_the_codes() {
    assert_eq!(
        slidecheck::measured::x16::KNOWN_SCALES,
        [("x16-1d", 2048.0), ("x16-5", 2048.0)]
    );
}

/// Each command's own help opens with the line the top-level help lists it
/// by (a command's flags are built only when it runs, and its flags'
/// doc comment must not replace that line), and the commands under `keys`
/// are reached by `help` as by their own `--help`.
#[test]
fn each_commands_help_opens_with_its_line_in_the_list() {
    let top = slidecheck(&["--help"]);
    assert!(top.status.success());
    let top = String::from_utf8_lossy(&top.stdout).to_string();
    let listed: Vec<(String, String)> = top
        .lines()
        .skip_while(|l| *l != "Commands:")
        .skip(1)
        .take_while(|l| !l.is_empty())
        .filter_map(|l| {
            let (name, about) = l.trim().split_once(' ')?;
            Some((name.to_string(), about.trim().to_string()))
        })
        .filter(|(name, _)| name != "help")
        .collect();
    assert!(listed.len() >= 9, "{top}");
    for (name, about) in &listed {
        for flag in ["-h", "--help"] {
            let out = slidecheck(&[name, flag]);
            assert!(out.status.success(), "{name} {flag}");
            let text = String::from_utf8_lossy(&out.stdout).to_string();
            let first = text.lines().next().unwrap_or_default();
            assert!(
                about.starts_with(first) && !first.is_empty(),
                "{name} {flag} opens with {first:?}, listed as {about:?}"
            );
        }
    }
    for sub in ["create", "list", "revoke"] {
        let by_help = slidecheck(&["help", "keys", sub]);
        let own = slidecheck(&["keys", sub, "--help"]);
        assert!(
            by_help.status.success() && own.status.success(),
            "keys {sub}"
        );
        assert_eq!(by_help.stdout, own.stdout, "help keys {sub}");
    }
}
