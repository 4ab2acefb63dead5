//! `slidecheck compare` through the real binary: each sample layout from
//! the file to a verdict on the measurement and a calibrated check, the
//! exit codes (0 pass, 1 the measurement fails, 2 bad input), and bad
//! files refused naming the file, line and column.

use super::support::{assert_refused, scratch, slidecheck, slidecheck_with, text};
use serde_json::Value;

const DESIGN: &str = "examples/designs/family-short.json";

fn sample(name: &str) -> String {
    format!("examples/measured/family-short-{name}.csv")
}

/// Runs compare with `extra` flags; the exit code and the JSON.
fn compare(measured: &str, extra: &[&str]) -> (i32, Value, String) {
    let mut args = vec!["compare", DESIGN, "--measured", measured, "--summary"];
    args.extend_from_slice(extra);
    let o = slidecheck(&args);
    let err = text(&o.stderr);
    let code = o.status.code().unwrap_or(-1);
    let v = serde_json::from_slice(&o.stdout).unwrap_or(Value::Null);
    (code, v, err)
}

#[test]
fn the_generic_sample_calibrates_to_its_friction_and_clock() {
    // Made at friction 0.095 against the design's 0.08, the ride starting
    // at 2.5 s on the logger's clock (tests/core/measured.rs, `samples`).
    let (code, v, err) = compare(&sample("generic"), &["--calibrate"]);
    assert_eq!(code, 0, "{err}");
    let run = &v["runs"][0];
    assert_eq!(run["measurement"]["layout"], "generic");
    assert_eq!(run["alignment"]["method"], "xcorr");
    assert_eq!(run["tilt"]["method"], "rest");
    let cal = &v["calibration"];
    let f = cal["parameters"][0]["value"].as_f64().unwrap();
    let off = cal["offsets"][0]["value_s"].as_f64().unwrap();
    println!(
        "generic sample: friction {f:.5} (true 0.095), offset {off:.4} s (true 2.5), tilt {} deg (true 4)",
        run["tilt"]["angle_deg"]
    );
    assert!((f / 0.095 - 1.0).abs() < 0.05, "friction {f}");
    assert!((off - 2.5).abs() < 0.05, "offset {off}");
    assert!((run["tilt"]["angle_deg"].as_f64().unwrap() - 4.0).abs() < 1.0);
    // Calibration lowers the misfit, and the rerun check says what changed.
    assert!(cal["rms_after_g"].as_f64() < cal["rms_before_g"].as_f64());
    let rc = &v["recheck"];
    assert!(
        rc["applied"][0]
            .as_str()
            .unwrap()
            .starts_with("friction values ×"),
        "{rc}"
    );
    let run_out = rc["rules"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["rule"] == "run_out")
        .unwrap();
    // More friction: slower riders, a wider run-out margin.
    assert!(
        run_out["margin_after"].as_f64() > run_out["margin_before"].as_f64(),
        "{run_out}"
    );
    assert_eq!(v["verdict"]["pass"], true);
    assert_eq!(run["measured"]["verdict"]["rule_set"], "en1069-1");
    // The speed column is compared too.
    assert!(
        run["misfit"]
            .as_array()
            .unwrap()
            .iter()
            .any(|m| m["signal"] == "speed_mps")
    );
}

#[test]
fn the_gates_sample_aligns_by_its_gates_and_times_the_ride() {
    let (code, v, err) = compare(&sample("gates"), &[]);
    assert_eq!(code, 0, "{err}");
    let run = &v["runs"][0];
    assert_eq!(run["alignment"]["method"], "gates");
    assert_eq!(run["gates"].as_array().unwrap().len(), 3);
    // Gates at the start and the end time the ride: 12.08 - 2.5 s.
    assert_eq!(run["ride_time"]["measured_s"], 9.58);
    assert!(run["gates"][2]["measured_mean_speed_mps"].as_f64().unwrap() > 5.0);
    assert!(v.get("calibration").is_none());
}

#[test]
fn the_phyphox_sample_reads_with_detected_or_declared_axes() {
    let (code, v, err) = compare(&sample("phyphox"), &[]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("axes were detected as x=-y,y=x,z=z"), "{err}");
    let m = &v["runs"][0]["measurement"];
    assert_eq!(
        (m["layout"].as_str(), m["unit"].as_str()),
        (Some("phyphox"), Some("m/s2"))
    );
    let (code, v, err) = compare(&sample("phyphox"), &["--axes", "x=-y,y=x,z=z"]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("detected"), "{err}");
    assert_eq!(v["runs"][0]["measurement"]["axes_from"], "declared");
    assert!(v["runs"][0]["alignment"]["correlation"].as_f64().unwrap() > 0.5);
}

#[test]
fn a_measurement_over_the_limit_exits_1() {
    // The generic sample with 0.4 s of its middle tripled: above 2.6 g for
    // longer than EN 1069-1's 0.1 s.
    let text = std::fs::read_to_string(sample("generic")).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        if (1400..1480).contains(&i) {
            let f: Vec<&str> = line.split(',').collect();
            let z: f64 = f[3].parse().unwrap();
            out.push_str(&format!(
                "{},{},{},{:.5},{}\n",
                f[0],
                f[1],
                f[2],
                z * 3.0,
                f[4]
            ));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    let path = scratch("measured-over-limit.csv");
    std::fs::write(&path, out).unwrap();
    let (code, v, err) = compare(&path, &["--align", "trigger", "--start-t", "2.5"]);
    assert_eq!(code, 1, "{err}");
    let m = &v["runs"][0]["measured"];
    assert_eq!(m["verdict"]["pass"], false);
    assert!(
        m["danger_zones"]
            .as_array()
            .unwrap()
            .iter()
            .any(|z| z["kind"] == "g_duration")
    );
    // The design itself passes: the verdict is on the measurement.
    assert_eq!(v["runs"][0]["simulated"]["pass"], true);
    assert_eq!(v["verdict"]["runs_failed"], 1);
}

#[test]
fn bad_files_and_flags_are_refused_naming_the_place() {
    let write = |name: &str, body: &str| {
        let p = scratch(name);
        std::fs::write(&p, body).unwrap();
        p
    };
    let rows = |n: usize, rate: f64| -> String {
        (0..n)
            .map(|i| format!("{:.4},0,0,1\n", i as f64 / rate))
            .collect()
    };
    let cases = [
        (
            write(
                "m-nan.csv",
                &format!("t_s,ax_g,ay_g,az_g\n{}0.9,x,0,1\n", rows(90, 100.0)),
            ),
            "line 92, column ax_g: \"x\" is not a number",
        ),
        (
            write(
                "m-back.csv",
                &format!("t_s,ax_g,ay_g,az_g\n{}0.5,0,0,1\n", rows(200, 100.0)),
            ),
            "line 202, column t_s: time 0.5 s is not after",
        ),
        (
            write(
                "m-fields.csv",
                &format!("t_s,ax_g,ay_g,az_g\n{}2.0,0,1\n", rows(200, 100.0)),
            ),
            "line 202: 3 fields, but the header has 4",
        ),
        (
            write(
                "m-slow.csv",
                &format!("t_s,ax_g,ay_g,az_g\n{}", rows(100, 10.0)),
            ),
            "sampling rate is 10.0 Hz",
        ),
        (
            write(
                "m-linear.csv",
                "\"Time (s)\",\"Linear Acceleration x (m/s^2)\",\"Linear Acceleration y (m/s^2)\",\"Linear Acceleration z (m/s^2)\"\n0,0,0,0\n",
            ),
            "line 1, column Linear Acceleration x (m/s^2): phyphox's linear acceleration has gravity taken out",
        ),
        (
            write("m-header.csv", "time,x,y,z\n0,0,0,1\n"),
            "line 1: unknown header",
        ),
        (
            write(
                "m-unit.csv",
                &format!(
                    "t_s,ax,ay,az\n{}",
                    (0..200)
                        .map(|i| format!("{:.3},0,0,4\n", i as f64 / 100.0))
                        .collect::<String>()
                ),
            ),
            "cannot tell the acceleration's unit",
        ),
    ];
    for (path, want) in &cases {
        let o = slidecheck(&["compare", DESIGN, "--measured", path]);
        assert_refused(&o, want);
        assert_refused(&o, &format!("--measured {path}: "));
    }
    let g = sample("generic");
    for (flags, want) in [
        (vec!["--fit", "friction"], "give --calibrate too"),
        (
            vec!["--filter", "bessel"],
            "--filter: unknown filter \"bessel\"",
        ),
        (
            vec!["--calibrate", "--fit", "friction,stiffness"],
            "--fit: \"stiffness\" is not a parameter",
        ),
        (
            vec!["--align", "trigger"],
            "needs the start time (--start-t)",
        ),
        (
            vec!["--align", "trigger", "--start-t", "99"],
            "outside the recording",
        ),
        (
            vec!["--axes", "x=y,y=x,z=z"],
            "--axes: \"x=y,y=x,z=z\" is a mirror image",
        ),
        (
            vec!["--cutoff", "80"],
            "--cutoff: 80 Hz must be at most a quarter of the 200 Hz",
        ),
        (vec!["--align", "gates"], "needs timing gates"),
        (
            vec!["--write-design", "out.json"],
            "--write-design writes the calibrated design: give --calibrate too",
        ),
        (
            vec!["--calibrate", "--write-design", DESIGN],
            "that is the design being compared",
        ),
        (
            vec!["--calibrate", "--write-design", "-"],
            "--write-design -: standard output carries the result",
        ),
    ] {
        let mut args = vec!["compare", DESIGN, "--measured", g.as_str()];
        args.extend(flags.iter().copied());
        assert_refused(&slidecheck(&args), want);
    }
}

#[test]
fn the_practice_filter_is_reported_with_the_verdict() {
    let (code, v, err) = compare(
        &sample("generic"),
        &["--filter", "butterworth4", "--cutoff", "5"],
    );
    assert_eq!(code, 0, "{err}");
    let m = &v["runs"][0]["measured"];
    assert_eq!(m["filter"]["kind"], "butterworth4");
    assert_eq!(m["filter"]["cutoff_hz"], 5.0);
    // A single pass lags: the peak is found a little further down the chute
    // than with the zero-phase filter, never before it. (On the phyphox
    // sample, whose peak stands clear: the generic sample's two bumps at 9
    // and 34 m are within 0.01 g of each other, so a filter's overshoot may
    // pick either.)
    let (_, v, _) = compare(
        &sample("phyphox"),
        &["--filter", "butterworth4", "--cutoff", "5"],
    );
    let (_, z, _) = compare(&sample("phyphox"), &[]);
    let at = |v: &Value| v["runs"][0]["measured"]["max_g_at_m"].as_f64().unwrap();
    assert!(at(&v) >= at(&z) - 0.05, "{} vs {}", at(&v), at(&z));
}

#[test]
fn two_runs_calibrate_together_and_the_other_methods_place_them() {
    // The generic and the gates samples: one friction, an offset for each.
    let o = slidecheck(&[
        "compare",
        DESIGN,
        "--measured",
        &sample("generic"),
        "--measured",
        &sample("gates"),
        "--calibrate",
        "--no-recheck",
        "--summary",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let cal = &v["calibration"];
    let f = cal["parameters"][0]["value"].as_f64().unwrap();
    let offs: Vec<f64> = cal["offsets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["value_s"].as_f64().unwrap())
        .collect();
    println!("two runs: friction {f:.5} (true 0.095), offsets {offs:?} (true 2.5, 2.5)");
    assert!((f / 0.095 - 1.0).abs() < 0.05, "{f}");
    assert!(offs.iter().all(|t| (t - 2.5).abs() < 0.05), "{offs:?}");
    assert!(v.get("recheck").is_none());
    assert_eq!(v["runs"].as_array().unwrap().len(), 2);
    // A trigger with the end: the travel time stretches the ride to fit.
    let (code, v, err) = compare(
        &sample("gates"),
        &["--align", "trigger", "--start-t", "2.5", "--end-t", "12.08"],
    );
    assert_eq!(code, 0, "{err}");
    let a = &v["runs"][0]["alignment"];
    assert_eq!(a["method"], "trigger");
    let stretch = a["stretch"].as_f64().unwrap();
    assert!(
        (stretch - 9.58 / v["runs"][0]["ride_time"]["simulated_s"].as_f64().unwrap()).abs() < 1e-3,
        "{a}"
    );
    assert_eq!(v["runs"][0]["ride_time"]["measured_s"], 9.58);
    // The tilt by fitting the G vectors over the ride, without the rest:
    // against the design's friction the model's misfit leaks into the
    // rotation; against the calibrated model it comes out near the 4°.
    let (code, v, err) = compare(
        &sample("generic"),
        &["--tilt", "fit", "--calibrate", "--no-recheck"],
    );
    assert_eq!(code, 0, "{err}");
    let before = &v["runs"][0]["tilt"];
    let after = &v["runs"][0]["calibrated"]["tilt"];
    println!(
        "tilt by fit: {} deg against the design, {} deg calibrated (true 4)",
        before["angle_deg"], after["angle_deg"]
    );
    assert_eq!(after["method"], "fit");
    assert!(
        (after["angle_deg"].as_f64().unwrap() - 4.0).abs() < 1.0,
        "{after}"
    );
}

/// `sample` with the sensor reading 5 g straight out of the chest from
/// `from` to `to` s on the logger's clock, written to a scratch file.
fn spiked(sample_name: &str, from: f64, to: f64, name: &str) -> String {
    let text = std::fs::read_to_string(sample(sample_name)).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let mut f: Vec<String> = line.split(',').map(str::to_string).collect();
        if i > 0 && (from..=to).contains(&f[0].parse::<f64>().unwrap()) {
            f[3] = "5.00000".into();
        }
        out.push_str(&f.join(","));
        out.push('\n');
    }
    let path = scratch(name);
    std::fs::write(&path, out).unwrap();
    path
}

/// The verdict fails on the spike, for the G rules, with the whole measured
/// ride judged.
fn fails_on_the_spike(code: i32, v: &Value, err: &str, what: &str) {
    assert_eq!(code, 1, "{what}: {err}");
    let m = &v["runs"][0]["measured"];
    assert_eq!(m["verdict"]["pass"], false, "{what}");
    assert_eq!(m["status"], "fail", "{what}");
    assert_eq!(m["coverage"], 1.0, "{what}");
    let kinds: Vec<&str> = m["danger_zones"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|z| z["kind"].as_str())
        .collect();
    assert!(kinds.contains(&"g_limit"), "{what}: {kinds:?}");
    assert!(m["max_g"].as_f64().unwrap() > 4.0, "{what}: {m}");
}

#[test]
fn a_spike_after_the_simulated_end_fails_the_measurement() {
    // The generic sample's real ride ends at 12.08 s; the design's ride
    // (friction 0.08, the rider's 0.095) aligned by its |G| ends before 11.9 s.
    let path = spiked("generic", 11.9, 12.2, "spike-after-end.csv");
    let (code, v, err) = compare(&path, &[]);
    let span = &v["runs"][0]["measured"]["span"];
    let sim_end = v["runs"][0]["alignment"]["offset_s"].as_f64().unwrap()
        + v["runs"][0]["ride_time"]["simulated_s"].as_f64().unwrap();
    assert!(sim_end < 11.9, "the simulated ride ends at {sim_end} s");
    assert!(span["to_t_s"].as_f64().unwrap() >= 12.2, "{span}");
    fails_on_the_spike(code, &v, &err, "xcorr");
    // Placed by the trigger, and by the gates: the same.
    let (code, v, err) = compare(&path, &["--start-t", "2.5"]);
    fails_on_the_spike(code, &v, &err, "trigger");
    let path = spiked("gates", 11.9, 12.2, "spike-after-end-gates.csv");
    let (code, v, err) = compare(&path, &[]);
    fails_on_the_spike(code, &v, &err, "gates");
}

#[test]
fn a_spike_before_a_late_start_trigger_fails_the_measurement() {
    // The rider leaves at 2.5 s; the trigger says 3.2 s: the ride is judged
    // from the end of the rest before it.
    let path = spiked("generic", 2.7, 2.9, "spike-before-start.csv");
    for flags in [
        vec!["--start-t", "3.2"],
        vec!["--start-t", "3.2", "--end-t", "12.08"],
    ] {
        let (code, v, err) = compare(&path, &flags);
        let span = &v["runs"][0]["measured"]["span"];
        assert_eq!(span["start_by"], "rest", "{span}");
        assert!(span["from_t_s"].as_f64().unwrap() <= 2.7, "{span}");
        fails_on_the_spike(code, &v, &err, &format!("{flags:?}"));
    }
}

#[test]
fn a_recording_cut_short_says_what_was_not_judged() {
    // The generic sample stopped at 10 s: of the design's ride, 2.5 to
    // 11.42 s as triggered, 7.5 of 8.92 s are judged.
    let text = std::fs::read_to_string(sample("generic")).unwrap();
    let cut: String = text
        .lines()
        .take_while(|l| {
            l.starts_with('t') || l.split(',').next().unwrap().parse::<f64>().unwrap() <= 10.0
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let path = scratch("cut-short.csv");
    std::fs::write(&path, cut).unwrap();
    let (_, v, err) = compare(&path, &["--start-t", "2.5"]);
    let m = &v["runs"][0]["measured"];
    let coverage = m["coverage"].as_f64().unwrap_or_else(|| panic!("{err}"));
    assert!((coverage - 7.5 / 8.92).abs() < 0.01, "{m}");
    let said = m["verdict"]["warnings"].to_string();
    assert!(
        said.contains("after the recording ends at 10.00 s"),
        "{said}"
    );
    assert_eq!(m["span"]["end_by"], "alignment");
}

/// Every example recording against every example design: against its own
/// (the family tube short) it passes; against every other it is
/// inconclusive (exit 4) or fails, and says why in `warnings`. The figures
/// at each pair's best friction are printed (`--nocapture`), the
/// thresholds' margins.
#[test]
fn each_example_recording_matches_only_its_own_design() {
    println!(
        "recording | design | exit | status | friction | correlation | coverage | |G| rms g | speed rms m/s | start s | ride time ratio"
    );
    for design in [
        "family-short",
        "family-tube",
        "half-pipe",
        "helix-points",
        "speed-slide",
    ] {
        for rec in ["generic", "gates", "phyphox"] {
            let path = format!("examples/designs/{design}.json");
            let o = slidecheck(&["compare", &path, "--measured", &sample(rec), "--summary"]);
            let code = o.status.code().unwrap_or(-1);
            let v: Value = serde_json::from_slice(&o.stdout)
                .unwrap_or_else(|e| panic!("{design} {rec}: {e}: {}", text(&o.stderr)));
            let run = &v["runs"][0];
            let b = &run["design_match"]["best"];
            println!(
                "{rec} | {design} | {code} | {} | {} | {} | {} | {} | {} | {} | {}",
                run["measured"]["status"],
                b["friction"],
                b["correlation"],
                b["coverage"],
                b["g_rms_g"],
                b["speed_rms_mps"],
                b["start_offset_s"],
                b["ride_time_ratio"]
            );
            if design == "family-short" {
                assert_eq!(code, 0, "{rec}: {}", text(&o.stderr));
                assert_eq!(v["verdict"]["status"], "pass");
                assert_eq!(run["design_match"]["matches"], true, "{rec}");
                assert_eq!(run["design_match"]["reasons"], serde_json::json!([]));
                continue;
            }
            assert!(
                [1, 4].contains(&code),
                "{rec} against {design}: exit {code}"
            );
            assert_eq!(
                run["design_match"]["matches"], false,
                "{rec} against {design}"
            );
            assert_ne!(run["measured"]["verdict"]["pass"], true);
            if code == 4 {
                assert_eq!(v["verdict"]["status"], "inconclusive");
                assert_eq!(run["measured"]["status"], "inconclusive");
                assert_eq!(v["verdict"]["runs_inconclusive"], 1);
                let w = v["verdict"]["warnings"].to_string();
                assert!(
                    w.contains("inconclusive: the recording does not match this design"),
                    "{w}"
                );
                assert!(
                    text(&o.stderr).contains("inconclusive"),
                    "{rec} against {design}"
                );
            }
        }
    }
}

/// The X16 sample, its two files one after the other as one recording,
/// reads and passes against its design; a model whose counts per g are not
/// known is refused naming the file, line and tag until --counts-per-g gives
/// them.
#[test]
fn an_x16_recording_split_over_two_files_reads_as_one() {
    let joined: String = ["DATA-001.CSV", "DATA-002.CSV"]
        .iter()
        .map(|f| {
            std::fs::read_to_string(format!("examples/measured/family-short-x16/{f}"))
                .unwrap_or_else(|e| panic!("{f}: {e}"))
        })
        .collect();
    let path = scratch("family-short-x16.csv");
    std::fs::write(&path, &joined).expect("written");
    let (code, v, err) = compare(&path, &[]);
    assert_eq!(code, 0, "{err}");
    let m = &v["runs"][0]["measurement"];
    assert_eq!(m["layout"], "x16", "{m}");
    assert_eq!(m["axes"], "x=-y,y=x,z=z", "{m}");
    assert_eq!(m["duration_s"], 13.26, "{m}");
    let other = scratch("family-short-x16-9.csv");
    std::fs::write(&other, joined.replace("X16-1D", "X16-9")).expect("written");
    let (code, _, err) = compare(&other, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("line 1, column Title") && err.contains("--counts-per-g"),
        "{err}"
    );
    let (code, v, err) = compare(&other, &["--counts-per-g", "2048"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v["verdict"]["status"], "pass", "{v}");
}

/// A commissioning run whose design states a friction far from the truth:
/// made at 0.06 stated 0.10, and at 0.085 stated 0.04 (noise, a clock
/// offset, a tilt); `--calibrate` recovers the friction within 5 % and the
/// clock within 0.05 s, and the result counts the scan's rides.
#[test]
fn calibration_recovers_a_friction_stated_far_off() {
    for (i, (truth, stated, offset)) in [(0.06, "0.10", 2.7), (0.085, "0.04", 4.1)]
        .into_iter()
        .enumerate()
    {
        let text = super::support::synthetic_recording(
            "family-short",
            truth,
            offset,
            [0.0, 1.0, 0.0],
            500 + i as u64,
        );
        let path = scratch(&format!("far-off-{i}.csv"));
        std::fs::write(&path, text).expect("written");
        let (code, v, err) = compare(
            &path,
            &["--friction", stated, "--calibrate", "--no-recheck"],
        );
        assert_eq!(code, 0, "{err}");
        let cal = &v["calibration"];
        let f = cal["parameters"][0]["value"].as_f64().unwrap_or(f64::NAN);
        let off = cal["offsets"][0]["value_s"].as_f64().unwrap_or(f64::NAN);
        println!(
            "CLI: true {truth} stated {stated}: friction {f:.5}, offset {off:.4} s (true {offset}), {} rides ({} of the scan)",
            cal["rides"], cal["scan"]["rides"]
        );
        assert!((f / truth - 1.0).abs() < 0.05, "friction {f} for {truth}");
        assert!((off - offset).abs() < 0.05, "offset {off} for {offset}");
        assert_eq!(cal["scan"]["rides"], 16, "{}", cal["scan"]);
    }
}

/// `slidecheck compare DESIGN --measured RUN --calibrate --write-design` (the
/// date pinned), with `extra` flags: the result and the design written.
fn write_design(design: &str, run: &str, tag: &str, extra: &[&str]) -> (Value, Value, String) {
    let out = scratch(&format!("{tag}.json"));
    let mut args = vec![
        "compare",
        design,
        "--measured",
        run,
        "--summary",
        "--calibrate",
        "--write-design",
        &out,
    ];
    args.extend_from_slice(extra);
    let o = slidecheck_with(&args, &[("SOURCE_DATE_EPOCH", "1700000000")], None);
    assert_eq!(o.status.code(), Some(0), "{tag}: {}", text(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let written: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    (v, written, out)
}

/// `slidecheck check FILE --json` with `extra` flags: the result.
fn check_file(file: &str, extra: &[&str]) -> Value {
    let mut args = vec!["check", file, "--json"];
    args.extend_from_slice(extra);
    let o = slidecheck(&args);
    assert!(
        o.status.code() == Some(0) || o.status.code() == Some(1),
        "{}",
        text(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The check `c` gives the comparison's recheck on `side` (`before` or
/// `after`): its verdict, and every rule's worst value and status.
fn assert_checks_as(c: &Value, rc: &Value, side: &str, what: &str) {
    for k in ["pass", "cases_run", "cases_failed", "reasons"] {
        assert_eq!(c["verdict"][k], rc[side][k], "{what}, {side}: {k}");
    }
    for r in rc["rules"].as_array().unwrap() {
        let got = c["rule_table"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["rule"] == r["rule"])
            .unwrap();
        for (field, of) in [("worst", "worst"), ("status", "status")] {
            assert_eq!(
                got[field],
                r[format!("{of}_{side}")],
                "{what}, {side}: {} {field}",
                r["rule"]
            );
        }
    }
}

/// The design as calibrated, checked again with no options, gives the
/// calibrated check's verdict, rule by rule: the check reads the fitted
/// friction back from `metadata.calibration` and spreads its default grid
/// about it. With the check options the provenance records it gives the
/// same. The report's first page says the check was rerun with calibrated
/// values and by how much.
#[test]
fn the_written_design_checked_again_gives_the_calibrated_checks_verdict() {
    let report = scratch("calibrated.html");
    let g = sample("generic");
    let (v, written, out) = write_design(DESIGN, &g, "calibrated", &["--report", &report]);
    let fitted = &v["calibration"]["parameters"][0];
    let f = fitted["value"].as_f64().unwrap();
    assert_eq!(written["friction"].as_f64(), Some((f * 1e4).round() / 1e4));
    let prov = &written["metadata"]["calibration"];
    assert_eq!(prov["date"], "2023-11-14T22:13:20Z");
    assert_eq!(prov["parameters"][0], *fitted);
    assert_eq!(prov["recordings"][0]["name"], "family-short-generic.csv");
    let csv = std::fs::read_to_string(&g).unwrap();
    assert_eq!(
        prov["recordings"][0]["sha256"],
        slidecheck::hash::sha256_hex(csv.as_bytes())
    );
    assert_eq!(prov["model_revision"], v["model_revision"]);
    assert_eq!(prov["rms_after_g"], v["calibration"]["rms_after_g"]);
    assert_eq!(prov["check"]["verdict"], v["recheck"]["after"]);
    let opts = scratch("calibrated-options.json");
    std::fs::write(&opts, prov["check"]["options"].to_string()).unwrap();
    let rc = &v["recheck"];
    let plain = check_file(&out, &[]);
    assert_checks_as(&plain, rc, "after", "no options");
    assert_checks_as(
        &check_file(&out, &["--options", &opts]),
        rc,
        "after",
        "check.options",
    );
    let pf = &plain["population_friction"];
    assert_eq!(pf["from"], "design.metadata.calibration", "{pf}");
    assert_eq!(pf["measured"]["value"], fitted["value"], "{pf}");
    assert_eq!(pf["measured"]["date"], "2023-11-14T22:13:20Z", "{pf}");
    assert_eq!(pf["measured"]["recordings"], 1, "{pf}");
    assert_eq!(pf["values"], prov["check"]["options"]["friction"], "{pf}");
    // The summary for people says so too.
    let o = slidecheck(&["check", &out]);
    let said = text(&o.stdout);
    assert!(
        said.contains("  friction: the design's measured ")
            && said.contains(
                "(metadata.calibration, 2023-11-14, 1 recording) spread as the model's grid: "
            ),
        "{said}"
    );
    // The design compared, with its options' own grid, is the check before.
    assert_checks_as(
        &check_file(DESIGN, &[]),
        rc,
        "before",
        "the design compared",
    );
    println!(
        "written friction {}, checked with no options: grid {} (recheck after {})",
        written["friction"], pf["values"], rc["after"]
    );
    let html = std::fs::read_to_string(&report).unwrap();
    let top = &html[..html.find("<h2").unwrap()];
    assert!(top.contains("Rerun with calibrated values."), "{top}");
    assert!(
        top.contains(&format!("friction 0.0800 → {f:.4} ± ")),
        "{top}"
    );
    assert!(top.contains("(+18."), "{top}");
    assert!(top.contains("family-short-generic.csv"), "{top}");
}

/// A design stated at friction 0.10 whose slide measures 0.06 (a synthetic
/// run, as `calibration_recovers_a_friction_stated_far_off`): the
/// calibrated check's grid is the model's 0.04, 0.06, 0.09 moved to the
/// fitted friction (not scaled by fitted over stated, which put it at
/// 0.024-0.054), and the design written, checked with no options, rides
/// that grid and gives that check's verdict, rule by rule; its report says
/// where the friction came from.
#[test]
fn a_design_stated_far_off_is_checked_about_its_measured_friction() {
    let mut d: Value = serde_json::from_str(&std::fs::read_to_string(DESIGN).unwrap()).unwrap();
    d["friction"] = 0.10.into();
    let stated = scratch("far-off-stated.json");
    std::fs::write(&stated, d.to_string()).unwrap();
    let run = scratch("far-off-stated-run.csv");
    let rec = super::support::synthetic_recording("family-short", 0.06, 2.7, [0.0, 1.0, 0.0], 500);
    std::fs::write(&run, rec).expect("written");
    let (v, written, out) = write_design(&stated, &run, "far-off-written", &[]);
    let f = v["calibration"]["parameters"][0]["value"].as_f64().unwrap();
    assert!((f / 0.06 - 1.0).abs() < 0.05, "friction {f}");
    let rc = &v["recheck"];
    let centred: Vec<f64> = [0.04, 0.06, 0.09].iter().map(|x| x * f / 0.06).collect();
    let near = |grid: &Value, what: &str| {
        let got: Vec<f64> = grid
            .as_array()
            .unwrap_or_else(|| panic!("{what}: {grid}"))
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(got.len(), 3, "{what}: {got:?}");
        for (g, w) in got.iter().zip(&centred) {
            assert!((g - w).abs() < 1e-4, "{what}: {got:?} against {centred:?}");
        }
    };
    near(
        &written["metadata"]["calibration"]["check"]["options"]["friction"],
        "check.options",
    );
    let report = scratch("far-off-written.html");
    let c = check_file(&out, &["--report", &report]);
    assert_checks_as(&c, rc, "after", "far off, no options");
    near(&c["population_friction"]["values"], "the check's grid");
    let mut grid: Vec<f64> = c["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["friction"].as_f64().unwrap())
        .collect();
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    near(&serde_json::json!(grid), "the cases' friction");
    assert_eq!(
        c["population_friction"]["from"],
        "design.metadata.calibration"
    );
    let html = std::fs::read_to_string(&report).unwrap();
    let line = format!("the design&#39;s measured {f:.4} ± ");
    assert!(html.contains(&line), "{line}");
    assert!(
        html.contains(
            "(metadata.calibration, 2023-11-14, 1 recording) spread as the model&#39;s grid: "
        ),
        "no friction line"
    );
    println!(
        "stated 0.10, fitted {f:.5}: {} ; the written design checked: {}, {} of {} fail",
        rc["applied"][0],
        c["population_friction"]["values"],
        c["verdict"]["cases_failed"],
        c["verdict"]["cases_run"]
    );
}

/// A design whose metadata is not an object is refused before the
/// comparison runs, naming --write-design.
#[test]
fn a_design_whose_metadata_is_not_an_object_is_not_written() {
    let mut d: Value = serde_json::from_str(&std::fs::read_to_string(DESIGN).unwrap()).unwrap();
    d["metadata"] = "drawing 12 rev B".into();
    let p = scratch("metadata-text.json");
    std::fs::write(&p, d.to_string()).unwrap();
    let out = scratch("metadata-text-out.json");
    let _ = std::fs::remove_file(&out);
    let g = sample("generic");
    let o = slidecheck(&[
        "compare",
        &p,
        "--measured",
        &g,
        "--calibrate",
        "--write-design",
        &out,
    ]);
    assert_refused(
        &o,
        "--write-design: the design's metadata is a string, not an object",
    );
    assert!(!std::path::Path::new(&out).exists());
}

/// A light and a heavy rider's runs, each named by `--run-rider` (a preset,
/// a mass): calibrated to one friction (the samples' 0.095 within 5 %),
/// each judged with its rider, the verdict on the worst and the report's
/// runs table; a mass out of range and a `--run-rider` count that is not
/// one per run are refused with exit 2, naming the flag.
#[test]
fn runs_of_several_riders_calibrate_together() {
    let report = scratch("two-riders.html");
    // The child's and the heavy rider's samples with `extra`.
    let two = |extra: &[&str]| {
        let heavy = sample("heavy");
        let mut args = vec!["--measured", heavy.as_str()];
        args.extend_from_slice(extra);
        compare(&sample("child"), &args)
    };
    let (code, v, err) = two(&[
        "--run-rider",
        "child",
        "--run-rider",
        "120",
        "--calibrate",
        "--no-recheck",
        "--report",
        &report,
    ]);
    assert_eq!(code, 0, "{err}");
    let f = v["calibration"]["parameters"][0]["value"]
        .as_f64()
        .unwrap_or(f64::NAN);
    println!(
        "CLI, child and 120 kg: friction {f:.5} (true 0.095), {} rides",
        v["calibration"]["rides"]
    );
    assert!((f / 0.095 - 1.0).abs() < 0.05, "{f}");
    assert_eq!(v["runs"][0]["rider"]["name"], "child");
    assert_eq!(v["runs"][1]["rider"]["mass_kg"], 120.0);
    assert_eq!(v["verdict"]["runs"], 2);
    assert_eq!(v["verdict"]["status"], "pass");
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(html.contains("<table class=\"runs\">"), "no runs table");
    assert!(
        html.contains("120.0 kg (measured[1].mass_kg)"),
        "no mass row"
    );
    let (code, _, err) = two(&["--run-rider", "child", "--run-rider", "300"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--run-rider of --measured examples/measured/family-short-heavy.csv")
            && err.contains("between 20 and 150"),
        "{err}"
    );
    let (code, _, err) = two(&["--run-rider", "child"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--run-rider is given 1 times for 2 --measured"),
        "{err}"
    );
}
