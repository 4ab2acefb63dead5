//! `slidecheck simulate` through the real binary.

use crate::support::{assert_refused, example_path, scratch, slidecheck, slidecheck_with, text};
use serde_json::{Value, json};

#[test]
fn simulate_prints_the_contract_result() {
    let family = example_path("family-tube");
    let o = slidecheck(&["simulate", &family]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in [
        "outcome",
        "ride_time_s",
        "exit_speed_mps",
        "max_speed_mps",
        "max_g",
        "max_g_at_m",
        "max_g_raw",
        "slide_length_m",
        "drop_m",
    ] {
        assert!(r["summary"].get(k).is_some(), "summary.{k} missing");
    }
    assert_eq!(r["summary"]["outcome"], "exited");
    assert_eq!(r["verdict"]["standard"], "EN 1069-1");
    assert!(r["verdict"]["pass"].is_boolean());
    assert!(r["danger_zones"].is_array());
    let series = &r["series"];
    let n = series["t_s"].as_array().unwrap().len();
    for k in [
        "t_s",
        "s_m",
        "x_m",
        "y_m",
        "z_m",
        "speed_mps",
        "g",
        "g_filtered",
        "contacts",
        "roll_deg",
        "pitch_deg",
    ] {
        assert_eq!(series[k].as_array().map(Vec::len), Some(n), "series.{k}");
    }
    // Fixed 0.01 s sampling whatever dt is.
    assert_eq!(series["t_s"][1].as_f64(), Some(0.01));
    assert_eq!(series["t_s"][100].as_f64(), Some(1.0));
}

#[test]
fn summary_flag_leaves_the_series_out_and_flags_reach_the_ride() {
    let family = example_path("family-tube");
    let o = slidecheck(&[
        "simulate",
        &family,
        "--summary",
        "--rider",
        "child",
        "--friction",
        "0.05",
        "--start-speed",
        "2",
        "--dt",
        "0.001",
        "--g-filter",
        "0",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(r.get("series").is_none());
    assert_eq!(r["summary"]["rider"], "child");
    assert_eq!(r["summary"]["dt_s"], 0.001);
    // Without the filter the judged G is the raw G.
    assert_eq!(r["summary"]["max_g"], r["summary"]["max_g_raw"]);
}

#[test]
fn sampling_stays_fixed_for_an_odd_dt() {
    let family = example_path("family-tube");
    let o = slidecheck(&["simulate", &family, "--dt", "0.0017"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    let t = r["series"]["t_s"].as_array().unwrap();
    for (i, x) in t.iter().enumerate().take(500) {
        assert!((x.as_f64().unwrap() - i as f64 * 0.01).abs() < 1e-9);
    }
}

#[test]
fn the_same_input_gives_the_same_bytes() {
    let helix = example_path("helix-points");
    let a = slidecheck(&["simulate", &helix]);
    let b = slidecheck(&["simulate", &helix]);
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout);
}

#[test]
fn invalid_design_exits_2_naming_the_field() {
    let bad = scratch("bad.json");
    std::fs::write(&bad, r#"{"elements": [{"type": "straight", "length_m": 5}, {"type": "bend", "bend_radius_m": 0.3, "angle_deg": 90, "turn_deg": 0}]}"#).unwrap();
    let o = slidecheck(&["simulate", &bad]);
    assert_refused(
        &o,
        "elements[1].bend_radius_m: 0.3 must exceed the tube radius 0.5",
    );
    assert!(o.stdout.is_empty());
    std::fs::write(&bad, "{not json").unwrap();
    let o = slidecheck(&["simulate", &bad]);
    assert_refused(&o, "not valid JSON");
}

#[test]
fn invalid_options_and_files_exit_2() {
    let family = example_path("family-tube");
    let o = slidecheck(&["simulate", &family, "--dt", "0.5"]);
    assert_refused(&o, "--dt (options.dt_s)");
    let o = slidecheck(&["simulate", &family, "--start-s", "5000"]);
    assert_refused(&o, "start_s_m");
    let o = slidecheck(&["simulate", &family, "--rider", "giant"]);
    assert_refused(&o, "--rider giant");
    let o = slidecheck(&["simulate", "no/such/design.json"]);
    assert_refused(&o, "cannot read");
    let o = slidecheck(&["simulate", &family, "--friction", "abc"]);
    assert_eq!(o.status.code(), Some(2));
    // A 1.08 m ring in the 1 m tube: refused before any ride, naming the
    // rider, its width and the tube's.
    let o = slidecheck(&["simulate", &family, "--rider", "tube"]);
    assert_refused(
        &o,
        "--rider (options.rider): the rider \"tube\" (tube) is 1.080 m wide and does not fit the tube's diameter, 1.000 m",
    );
    let o = slidecheck(&["check", &family, "--riders", "adult,raft"]);
    assert_refused(
        &o,
        "--riders (options.riders[1]): the rider \"raft\" (raft) is 2.000 m wide",
    );
}

#[test]
fn custom_rider_from_a_file() {
    let family = example_path("family-tube");
    let rider = scratch("rider.json");
    std::fs::write(&rider, r#"{"name": "teen", "mass_kg": 50, "inertia_kgm2": [0.8, 10, 10.3], "spheres_m": [[0.8, 0, -0.09], [-0.38, 0.13, -0.09], [-0.38, -0.13, -0.09]], "sphere_radius_m": 0.045}"#).unwrap();
    let o = slidecheck(&["simulate", &family, "--summary", "--rider", &rider]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["summary"]["rider"], "teen");
    std::fs::write(&rider, r#"{"mass_kg": -5}"#).unwrap();
    let o = slidecheck(&["simulate", &family, "--rider", &rider]);
    assert_refused(&o, "rider.mass_kg");
}

#[test]
fn every_example_design_simulates() {
    for name in ["family-tube", "speed-slide", "helix-points", "half-pipe"] {
        let path = example_path(name);
        let o = slidecheck(&["simulate", &path, "--summary"]);
        assert!(o.status.success(), "{name}: {}", text(&o.stderr));
        let r: Value = serde_json::from_slice(&o.stdout).unwrap();
        let pass = r["verdict"]["pass"].as_bool().unwrap();
        // The speed slide is the failing example; the rest pass for the adult.
        assert_eq!(pass, name != "speed-slide", "{name}: {}", r["verdict"]);
    }
}

#[test]
fn a_cad_centreline_csv_is_a_design() {
    let csv = scratch("centreline.csv");
    let mut lines = String::from("x,y,z\n");
    for i in 0..60 {
        lines.push_str(&format!(
            "{},0,{}\n",
            i as f64 * 0.5,
            10.0 - i as f64 * 0.05
        ));
    }
    std::fs::write(&csv, &lines).unwrap();
    let o = slidecheck(&["simulate", &csv, "--summary"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        (r["summary"]["slide_length_m"].as_f64().unwrap() - 29.5 * (1.0f64 + 0.01).sqrt()).abs()
            < 1e-3
    );
    std::fs::write(&csv, "0,0,1\n1,0,0.9\nbad line here\n").unwrap();
    let o = slidecheck(&["simulate", &csv]);
    assert_refused(&o, "csv line 3");
}

/// `simulate` takes the rule-set flags of `check` and judges by them; the
/// result names the set and the limits changed.
#[test]
fn simulate_takes_the_rule_set_flags_and_reports_the_set() {
    let speed = &example_path("speed-slide");
    let json = |args: &[&str]| -> Value {
        let o = slidecheck(args);
        assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let kinds = |r: &Value| -> Vec<String> {
        r["danger_zones"]
            .as_array()
            .unwrap()
            .iter()
            .map(|z| z["kind"].as_str().unwrap().to_string())
            .collect()
    };
    // The speed slide's 2.5 m bend goes past 4 g under EN 1069-1 ...
    let en = json(&["simulate", speed, "--summary"]);
    assert_eq!(en["rule_set"]["id"], "en1069-1");
    assert_eq!(en["rule_set"]["g_never_g"], 4.0);
    assert_eq!(en["verdict"]["pass"], false);
    assert!(
        kinds(&en).contains(&"g_limit".to_string()),
        "{:?}",
        kinds(&en)
    );
    // ... not past 9 g, nor 2.6 g for a whole second.
    let loose = json(&[
        "simulate",
        speed,
        "--summary",
        "--limit",
        "g_never.limit_g=9",
        "--limit",
        "g_brief.max_duration_s=1",
    ]);
    assert_eq!(loose["rule_set"]["g_never_g"], 9.0);
    assert_eq!(loose["rule_set"]["overrides"].as_array().unwrap().len(), 2);
    assert_eq!(loose["verdict"]["pass"], true, "{}", loose["verdict"]);
    assert_eq!(
        loose["summary"], en["summary"],
        "the ride itself is the same"
    );
    // The body-axis set judges envelopes, and has no single G limits.
    let astm = json(&["simulate", speed, "--summary", "--rule-set", "astm-f2291"]);
    assert_eq!(astm["rule_set"]["informative"], true);
    assert!(astm["rule_set"]["g_never_g"].is_null());
    assert!(
        kinds(&astm).iter().all(|k| k == "g_envelope"),
        "{:?}",
        kinds(&astm)
    );
    // A rule-set file, and the same options from an --options file.
    let toml = scratch("loose.toml");
    let rules =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/rules/en1069-1.toml"))
            .unwrap()
            .replace("limit_g = 4.0", "limit_g = 9.0");
    std::fs::write(&toml, rules).unwrap();
    let file = json(&["simulate", speed, "--summary", "--rules", &toml]);
    assert_eq!(file["rule_set"]["g_never_g"], 9.0);
    assert!(!kinds(&file).contains(&"g_limit".to_string()));
    let opts = scratch("options.json");
    std::fs::write(
        &opts,
        r#"{"limits": {"g_never.limit_g": 9, "g_brief.max_duration_s": 1}}"#,
    )
    .unwrap();
    let from_file = json(&["simulate", speed, "--summary", "--options", &opts]);
    assert_eq!(from_file, loose);
    // A limit that is not there is refused, naming the flag and the field.
    let o = slidecheck(&["simulate", speed, "--limit", "g_nope.limit_g=1"]);
    assert_refused(&o, "--limit (options.limits.g_nope.limit_g)");
    let _ = std::fs::remove_file(&toml);
    let _ = std::fs::remove_file(&opts);
}

/// `--model` picks the ride model for `simulate` and `check` alike; the
/// result names it, and the full model's air and water slow the rider.
#[test]
fn the_model_flag_picks_the_seed_or_the_full_model() {
    let speed = example_path("speed-slide");
    let summary = |args: &[&str]| -> Value {
        let o = slidecheck(args);
        assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
        serde_json::from_slice::<Value>(&o.stdout).unwrap()["summary"].clone()
    };
    let full = summary(&["simulate", &speed, "--summary"]);
    assert_eq!(full["model"], "full", "the default");
    assert_eq!(
        summary(&["simulate", &speed, "--summary", "--model", "full"]),
        full
    );
    assert!(full["energy"].is_object(), "the full model's budget");
    let seed = summary(&["simulate", &speed, "--summary", "--model", "seed"]);
    assert_eq!(seed["model"], "seed");
    assert!(seed.get("energy").is_none(), "the seed model has none");
    let (vs, vf) = (
        seed["max_speed_mps"].as_f64().unwrap(),
        full["max_speed_mps"].as_f64().unwrap(),
    );
    assert!(
        vf < vs && vf > 0.85 * vs,
        "air and water: {vf} against {vs} m/s"
    );
    let o = slidecheck(&["simulate", &speed, "--model", "fancy"]);
    assert_refused(&o, "--model (options.model)");
    let o = slidecheck(&[
        "check", &speed, "--json", "--model", "full", "--riders", "adult",
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "the speed slide fails in either model"
    );
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["settings"]["model"], "full");
    assert_eq!(r["cases"].as_array().map(Vec::len), Some(9));
}

/// `--exit-code` makes a failing verdict exit 1 (a passing one 0), the result
/// printed either way; without it `simulate` exits 0 whatever the verdict.
#[test]
fn exit_code_makes_a_failing_verdict_exit_1() {
    let speed = example_path("speed-slide");
    let family = example_path("family-short");
    let run = |args: &[&str]| {
        let o = slidecheck(args);
        let v: Value = serde_json::from_slice(&o.stdout).expect("the result is printed");
        (o.status.code(), v["verdict"]["pass"].clone())
    };
    assert_eq!(
        run(&["simulate", &speed, "--summary"]),
        (Some(0), json!(false))
    );
    assert_eq!(
        run(&["simulate", &speed, "--summary", "--exit-code"]),
        (Some(1), json!(false))
    );
    assert_eq!(
        run(&["simulate", &family, "--summary", "--exit-code"]),
        (Some(0), json!(true))
    );
}

#[test]
fn input_is_read_to_the_api_body_limit_and_no_further() {
    // An endless input is refused once past the limit, not read to the end.
    let o = slidecheck(&["simulate", "/dev/zero"]);
    assert_refused(
        &o,
        "/dev/zero is larger than 8388608 bytes, the input limit",
    );
    assert!(text(&o.stderr).contains("--max-input-bytes"));
    let o = slidecheck_with(&["check", "-"], &[], Some(&vec![b' '; 9 * 1024 * 1024]));
    assert_refused(&o, "standard input is larger than 8388608 bytes");
    // The flag moves the limit both ways: the family tube's own file is
    // refused below its size and read at it.
    let family = example_path("family-tube");
    let size = std::fs::metadata(&family).map(|m| m.len()).unwrap_or(0);
    assert!(size > 100, "{size}");
    let below = (size - 1).to_string();
    let o = slidecheck(&[
        "simulate",
        &family,
        "--summary",
        "--max-input-bytes",
        &below,
    ]);
    assert_refused(&o, &format!("is larger than {below} bytes"));
    let at = size.to_string();
    let o = slidecheck(&["simulate", &family, "--summary", "--max-input-bytes", &at]);
    assert!(o.status.success(), "{}", text(&o.stderr));
}

/// The series' jerk is the rate of change of its filtered G: against the
/// central difference of the `g_filtered` samples (every 10 ms, whose
/// error on a 5 Hz-filtered signal is about (2π·5·0.01)²/6 = 1.6 %), within
/// 5 % of the ride's largest jerk; the summary's largest is at least the
/// series' (the series samples what the summary reads every step), and
/// sits on the chute.
#[test]
fn jerk_is_the_rate_of_change_of_the_filtered_g() {
    for model in ["full", "seed"] {
        let o = slidecheck(&["simulate", &example_path("family-short"), "--model", model]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let r: Value = serde_json::from_slice(&o.stdout).unwrap();
        let col = |name: &str| -> Vec<f64> {
            r["series"][name]
                .as_array()
                .unwrap_or_else(|| panic!("{name}"))
                .iter()
                .map(|v| v.as_f64().unwrap_or(f64::NAN))
                .collect()
        };
        let (t, gf, jerk) = (col("t_s"), col("g_filtered"), col("jerk_g_per_s"));
        assert_eq!(jerk.len(), t.len());
        let top = jerk.iter().fold(0.0f64, |m, j| m.max(j.abs()));
        assert!(top > 0.5, "{model}: the ride's G changes: {top} g/s");
        for i in 1..t.len() - 1 {
            let diff = (gf[i + 1] - gf[i - 1]) / (t[i + 1] - t[i - 1]);
            assert!(
                (diff - jerk[i]).abs() <= 0.05 * top + 1e-3,
                "{model} at {} s: {} g/s against the difference {diff}",
                t[i],
                jerk[i]
            );
        }
        let s = &r["summary"];
        let max = s["max_jerk_g_per_s"].as_f64().unwrap_or(f64::NAN);
        assert!(
            max >= top - 1e-4,
            "{model}: summary {max} below the series' {top}"
        );
        let at = s["max_jerk_at_m"].as_f64().unwrap_or(f64::NAN);
        let length = s["slide_length_m"].as_f64().unwrap_or(f64::NAN);
        assert!((0.0..=length + 0.1).contains(&at), "{model}: at {at} m");
    }
}
