//! CAD centrelines on the command line: `simulate -`
//! and `check -` read CSV from standard input (`--format`, or detected), the
//! CSV design flags, errors by CSV line, the decimal comma, hints.

use crate::support::{cad_export, example_path, slidecheck_with, text};
use serde_json::Value;

fn run(args: &[&str], stdin: &str) -> (i32, String, String) {
    let o = slidecheck_with(args, &[], Some(stdin.as_bytes()));
    (
        o.status.code().unwrap_or(-1),
        text(&o.stdout),
        text(&o.stderr),
    )
}

#[test]
fn simulate_and_check_read_a_csv_centreline_from_standard_input() {
    // A 1 mm export of the short family tube, 1.5 cm apart: smoothed by default.
    let (csv, _) = cad_export("family-short", 2500, 3);
    let (code, out, err) = run(&["simulate", "-", "--summary", "--model", "seed"], &csv);
    assert_eq!(code, 0, "{err}");
    let r: Value = serde_json::from_str(&out).unwrap_or_default();
    assert_eq!(r["summary"]["outcome"], "exited", "{out}");
    assert_eq!(r["points_fit"]["smoothing"], "default");
    assert!(r["points_fit"]["max_deviation_m"].as_f64().unwrap_or(1.0) <= 1e-3);
    // The same with --format csv and flags for the design fields; the
    // result names the design.
    let (code, out, err) = run(
        &[
            "check", "-", "--format", "csv", "--name", "From CAD", "--riders", "adult", "--model",
            "seed",
        ],
        &csv,
    );
    assert!(code == 0 || code == 1, "{err}");
    assert!(out.starts_with("From CAD: "), "{out}");
    // JSON on standard input is detected by its `{`.
    let json = std::fs::read_to_string(example_path("family-short")).unwrap_or_default();
    let (code, out, err) = run(&["simulate", "-", "--summary", "--model", "seed"], &json);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"outcome\""));
    // --smoothing 0: the rounding noise is refused by its line, with the fix.
    let (code, _, err) = run(&["simulate", "-", "--smoothing", "0"], &csv);
    assert_eq!(code, 2);
    assert!(
        err.contains("csv line ") && err.contains("set smoothing_m to"),
        "{err}"
    );
}

#[test]
fn units_and_up_axis_flags_and_bad_csv_are_named() {
    let (_, points) = cad_export("family-short", 300, 3);
    let mm_y_up: String = points
        .iter()
        .map(|p| format!("{:.0};{:.0};{:.0}\n", p[0] * 1e3, p[2] * 1e3, -p[1] * 1e3))
        .collect();
    let metres: String = points
        .iter()
        .map(|p| format!("{:.3},{:.3},{:.3}\n", p[0], p[1], p[2]))
        .collect();
    let summary = |args: &[&str], input: &str| -> Value {
        let (code, out, err) = run(args, input);
        assert_eq!(code, 0, "{args:?}: {err}");
        serde_json::from_str::<Value>(&out).unwrap_or_default()["summary"].clone()
    };
    let a = summary(&["simulate", "-", "--summary", "--model", "seed"], &metres);
    let b = summary(
        &[
            "simulate",
            "-",
            "--summary",
            "--model",
            "seed",
            "--units",
            "mm",
            "--up-axis",
            "y",
        ],
        &mm_y_up,
    );
    // The same points to the float error of the conversion: the same ride
    // to 1e-6 m/s.
    let v = |s: &Value| s["exit_speed_mps"].as_f64().unwrap_or(f64::NAN);
    assert!((v(&a) - v(&b)).abs() < 1e-6, "{a} vs {b}");
    // Millimetres read as metres: refused with the hint.
    let (code, _, err) = run(&["simulate", "-", "--up-axis", "y"], &mm_y_up);
    assert_eq!(code, 2);
    assert!(err.contains("looks like millimetres"), "{err}");
    // Upside down: a hint on standard error, the result printed.
    let reversed: String = metres.lines().rev().map(|l| format!("{l}\n")).collect();
    let (code, _, err) = run(
        &["simulate", "-", "--summary", "--model", "seed"],
        &reversed,
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("hint: ") && err.contains("upside down or reversed"),
        "{err}"
    );
    // A bad line by its line; a decimal comma with its hint; a bad flag value
    // by its flag; CSV flags with a JSON design.
    let (code, _, err) = run(&["simulate", "-"], "x,y,z\n0,0,3\n1,0,2\n2,zero,1\n3,0,0\n");
    assert_eq!(code, 2);
    assert!(err.contains("csv line 4"), "{err}");
    let (code, _, err) = run(&["simulate", "-"], "0;0;3\n1,5;0;2,5\n");
    assert_eq!(code, 2);
    assert!(
        err.contains("csv line 2") && err.contains("decimal comma"),
        "{err}"
    );
    let (code, _, err) = run(&["simulate", "-", "--units", "inch"], &metres);
    assert_eq!(code, 2);
    assert!(err.contains("--units (units)"), "{err}");
    let family = example_path("family-short");
    let (code, _, err) = run(&["simulate", &family, "--smoothing", "0.001"], "");
    assert_eq!(code, 2);
    assert!(err.contains("--smoothing is for a CSV design"), "{err}");
}
