//! CAD pipelines posting centrelines: dense exports
//! rounded to 1 mm or 0.1 mm, smoothed by default within their rounding step;
//! CSV to the job routes with the design fields in the query; units and up
//! axis; design names on jobs; zones located in x, y, z and by CAD point.

use crate::harness::Server;
use crate::http::Response;
use crate::support::{cad_export, example};
use serde_json::{Value, json};

const CSV: &[(&str, &str)] = &[("Content-Type", "text/csv")];

fn post_csv(s: &Server, path: &str, text: &str) -> Response {
    s.send("POST", path, CSV, Some(text.as_bytes()))
}

/// The messages of a 422 problem's `errors`, by field.
fn errors(r: &Response) -> Vec<(String, String)> {
    let text: String = r.text().chars().take(600).collect();
    assert_eq!(r.status, 422, "{text}");
    r.json()["errors"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|e| {
            let s = |k: &str| e[k].as_str().unwrap_or_default().to_string();
            (s("field"), s("message"))
        })
        .collect()
}

#[test]
fn dense_exports_at_1_mm_and_0_1_mm_pass_smoothed_within_their_rounding_step() {
    let s = Server::start(|_| {});
    // 5,216 points along the family tube (91 m: 1.7 cm apart) at 1 mm and
    // along the speed slide (52 m: 1 cm apart) at 0.1 mm, as a CAD pipeline
    // exported them; interpolated, the rounding noise bent the curve tighter
    // than the tube.
    for (name, decimals, step) in [("family-tube", 3, 1e-3), ("speed-slide", 4, 1e-4)] {
        let (csv, _) = cad_export(name, 5216, decimals);
        let g = post_csv(&s, "/api/v1/geometry?name=dense", &csv);
        let text: String = g.text().chars().take(600).collect();
        assert_eq!(g.status, 200, "{name}: {text}");
        let fit = &g.json()["points_fit"];
        assert_eq!(fit["smoothing"], "default", "{fit}");
        let tol = fit["smoothing_m"].as_f64().unwrap_or(0.0);
        assert!((tol - step).abs() < 1e-12, "{fit}");
        assert!((fit["rounding_step_m"].as_f64().unwrap_or(0.0) - step).abs() < 1e-12);
        let dev = fit["max_deviation_m"].as_f64().unwrap_or(f64::NAN);
        // Within the tolerance, and not trivially: the rounding itself moves
        // points by up to 0.87 steps.
        assert!(dev <= tol && dev > 0.3 * step, "{fit}");
        let audit = g.json()["audit"].clone();
        assert!(
            audit
                .as_array()
                .into_iter()
                .flatten()
                .any(|f| f["kind"] == "points_fit" && f["value"] == fit["max_deviation_m"]),
            "{audit}"
        );
        // The smoothed axis is the design's: its length within 1 cm of the
        // element design's (a polyline of 1.7 cm chords is 0.3 mm short).
        let length = g.json()["length_m"].as_f64().unwrap_or(0.0);
        assert!(
            (length - example(name).axis.length_m()).abs() < 0.01,
            "{length}"
        );

        // Interpolated (smoothing_m=0) the noise is refused, and the error
        // says it is noise and which smoothing_m removes it.
        let r = post_csv(&s, "/api/v1/geometry?smoothing_m=0", &csv);
        let e = errors(&r);
        let (field, message) = &e[0];
        assert!(field.starts_with("csv line "), "{field}");
        assert!(
            message.contains(&format!("rounding noise at {step} m"))
                && message.contains("set smoothing_m to"),
            "{message}"
        );
    }
}

#[test]
fn a_real_bend_tighter_than_the_tube_still_fails_and_says_so() {
    let s = Server::start(|_| {});
    // A quarter turn of radius 0.4 m in a 0.5 m tube, 2 cm apart at 1 mm.
    let mut csv = String::from("x,y,z\n");
    for i in 0..=30 {
        csv.push_str(&format!(
            "{:.3},0,{:.3}\n",
            -0.6 + 0.02 * i as f64,
            3.0 - 0.01 * i as f64
        ));
    }
    for i in 1..=31 {
        let a = std::f64::consts::FRAC_PI_2 * i as f64 / 31.0;
        csv.push_str(&format!(
            "{:.3},{:.3},{:.3}\n",
            0.4 * a.sin(),
            0.4 - 0.4 * a.cos(),
            2.7 - 0.01 * i as f64
        ));
    }
    for i in 1..=30 {
        csv.push_str(&format!(
            "0.400,{:.3},{:.3}\n",
            0.4 + 0.02 * i as f64,
            2.39 - 0.01 * i as f64
        ));
    }
    let e = errors(&post_csv(&s, "/api/v1/geometry", &csv));
    assert!(!e.is_empty());
    for (field, message) in &e {
        assert!(field.starts_with("csv"), "{field}");
        if field != "csv" {
            assert!(
                message.contains("a real bend tighter than the tube"),
                "{message}"
            );
            assert!(message.contains("tube_radius_m"), "{message}");
        }
    }
    // A narrower tube takes it.
    let g = post_csv(&s, "/api/v1/geometry?tube_radius_m=0.3", &csv);
    assert_eq!(g.status, 200, "{}", g.text());
}

#[test]
fn csv_goes_to_simulations_and_checks_and_the_job_keeps_the_design_read() {
    let s = Server::start(|_| {});
    let (csv, _) = cad_export("family-short", 2000, 3);
    let query = "name=Family%20CAD&tube_radius_m=0.5&friction=0.07&model=seed";
    let g = post_csv(
        &s,
        &format!("/api/v1/geometry?{query}").replace("&model=seed", ""),
        &csv,
    );
    assert_eq!(g.status, 200, "{}", g.text());
    let read = g.json()["design"].clone();

    let sim = post_csv(
        &s,
        &format!("/api/v1/simulations?wait=600&{query}&rider=child"),
        &csv,
    );
    assert_eq!(sim.status, 200, "{}", sim.text());
    let job = sim.json();
    assert_eq!(job["status"], "done", "{job}");
    assert_eq!(job["design_name"], "Family CAD");
    let result = &job["result"];
    assert_eq!(result["summary"]["rider"], "child");
    assert_eq!(result["summary"]["model"], "seed");
    assert_eq!(result["points_fit"]["smoothing"], "default");
    assert!(
        result["points_fit"]["max_deviation_m"]
            .as_f64()
            .unwrap_or(1.0)
            <= 1e-3
    );
    // The job's design is the design read, the same the geometry answered.
    let id = job["id"].as_str().unwrap_or_default();
    let design = s.get(&format!("/api/v1/simulations/{id}/design")).json();
    assert_eq!(design, read);
    // The same CSV as JSON is the same job.
    let again = s.post(
        "/api/v1/simulations",
        &json!({"design": read, "options": {"rider": "child", "model": "seed"}}),
    );
    assert_eq!(again.json()["reused"], true, "{}", again.text());
    assert_eq!(again.json()["id"], job["id"]);

    // A check, named in its list.
    let check = post_csv(&s, &format!("/api/v1/checks?wait=600&{query}"), &csv);
    assert_eq!(check.status, 200, "{}", check.text());
    assert_eq!(check.json()["design_name"], "Family CAD");
    let list = s.get("/api/v1/checks").json();
    assert_eq!(list["jobs"][0]["design_name"], "Family CAD", "{list}");
    let sims = s.get("/api/v1/simulations").json();
    assert_eq!(sims["jobs"][0]["design_name"], "Family CAD", "{sims}");
    // A JSON design without a name is named as the reader names it.
    let unnamed = s.post(
        "/api/v1/simulations",
        &json!({"design": {"start": {"slope_deg": -20}, "elements": [{"type": "straight", "length_m": 5}]}}),
    );
    assert_eq!(
        unnamed.json()["design_name"],
        "unnamed design",
        "{}",
        unnamed.text()
    );

    // Errors: a bad line by its line, a decimal comma with a hint, a query
    // field by name, a rider for a check, CSV fields with a JSON body.
    let e = errors(&post_csv(
        &s,
        "/api/v1/simulations",
        "x,y,z\n0,0,3\n1,0,2\n2,0\n3,0,1\n",
    ));
    assert_eq!(e[0].0, "csv line 4");
    let e = errors(&post_csv(&s, "/api/v1/checks", "0;0;3\n1,5;0;2,5\n"));
    assert_eq!(e[0].0, "csv line 2");
    assert!(e[0].1.contains("decimal comma"), "{}", e[0].1);
    let e = errors(&post_csv(&s, "/api/v1/simulations?units=inch", &csv));
    assert_eq!(e[0].0, "units");
    for (path, body) in [
        ("/api/v1/checks?rider=child", None),
        (
            "/api/v1/simulations?units=mm",
            Some(json!({"design": read})),
        ),
        (
            "/api/v1/simulations?model=seed",
            Some(json!({"design": read})),
        ),
        ("/api/v1/simulations?colour=red", None),
    ] {
        let r = match &body {
            Some(b) => s.post(path, b),
            None => post_csv(&s, path, &csv),
        };
        assert_eq!(r.status, 400, "{path}: {}", r.text());
        let name = path.split(['?', '=']).nth(1).unwrap_or_default();
        assert!(
            r.json()["detail"]
                .as_str()
                .is_some_and(|d| d.contains(name)),
            "{}",
            r.text()
        );
    }
}

#[test]
fn units_and_up_axis_are_read_and_a_wrong_guess_gets_a_hint() {
    let s = Server::start(|_| {});
    let (_, points) = cad_export("family-short", 400, 3);
    let write = |f: &dyn Fn(&[f64; 3]) -> String| -> String {
        points.iter().map(|p| f(p) + "\n").collect()
    };
    let metres = write(&|p| format!("{:.3},{:.3},{:.3}", p[0], p[1], p[2]));
    // The same points in millimetres, y up (x, z, -y), and in feet.
    let mm_y_up = write(&|p| format!("{:.0} {:.0} {:.0}", p[0] * 1e3, p[2] * 1e3, -p[1] * 1e3));
    let samples = |r: &Response| -> Vec<Value> {
        assert_eq!(r.status, 200, "{}", r.text());
        r.json()["samples"].as_array().cloned().unwrap_or_default()
    };
    let a = samples(&post_csv(&s, "/api/v1/geometry?step_m=1", &metres));
    let b = post_csv(&s, "/api/v1/geometry?step_m=1&units=mm&up_axis=y", &mm_y_up);
    assert_eq!(b.json()["points_fit"]["units"], "mm");
    assert_eq!(b.json()["points_fit"]["up_axis"], "y");
    let b = samples(&b);
    assert_eq!(a.len(), b.len());
    // 1 mm in both: the same rounded points, to the float error of the
    // unit conversion (1e-9 m).
    for (p, q) in a.iter().zip(&b) {
        for k in 0..3 {
            let (x, y) = (p["point_m"][k].as_f64(), q["point_m"][k].as_f64());
            assert!(
                (x.unwrap_or(0.0) - y.unwrap_or(1.0)).abs() < 1e-9,
                "{p} {q}"
            );
        }
    }
    // Millimetres read as metres: refused over the length limit, saying so.
    let e = errors(&post_csv(&s, "/api/v1/geometry?up_axis=y", &mm_y_up));
    assert!(
        e[0].1.contains("looks like millimetres") && e[0].1.contains("units"),
        "{e:?}"
    );
    // A short slide in millimetres read as metres passes, with the hint.
    let short: String = (0..40)
        .map(|i| format!("{},0,{}\n", i * 60, 2400 - i * 60))
        .collect::<Vec<_>>()
        .concat();
    let g = post_csv(&s, "/api/v1/geometry", &short);
    assert_eq!(g.status, 200, "{}", g.text());
    let hints = g.json()["points_fit"]["hints"].clone();
    assert!(
        hints[0]
            .as_str()
            .is_some_and(|h| h.contains("looks like millimetres")),
        "{hints}"
    );
    // Upside down: y-up points read as z-up, and the points in reverse order.
    let reversed: String = metres.lines().rev().map(|l| format!("{l}\n")).collect();
    for (path, body) in [
        ("/api/v1/geometry", &reversed),
        ("/api/v1/geometry?up_axis=y", &metres),
    ] {
        let g = post_csv(&s, path, body);
        assert_eq!(g.status, 200, "{path}: {}", g.text());
        let j = g.json();
        let hints = &j["points_fit"]["hints"];
        assert!(
            hints[0]
                .as_str()
                .is_some_and(|h| h.contains("upside down or reversed")),
            "{path}: {hints}"
        );
        assert!(
            j["audit"]
                .as_array()
                .into_iter()
                .flatten()
                .any(|f| f["kind"] == "points_hint" && f["severity"] == "warning"),
            "{path}"
        );
    }
    // In a simulation result too.
    let sim = post_csv(&s, "/api/v1/simulations?wait=600&model=seed", &reversed);
    let hints = &sim.json()["result"]["points_fit"]["hints"];
    assert!(
        hints[0].as_str().is_some_and(|h| h.contains("upside down")),
        "{}",
        sim.text()
    );
}

#[test]
fn zones_carry_their_ends_in_x_y_z_and_the_nearest_cad_point() {
    let s = Server::start(|_| {});
    // The speed slide brakes hard into its run-out: G zones. As elements,
    // the zones' ends in x, y, z; as a CAD export, the nearest point too.
    let (csv, points) = cad_export("speed-slide", 3000, 6);
    let sim = post_csv(&s, "/api/v1/simulations?wait=600&model=seed", &csv);
    assert_eq!(sim.status, 200, "{}", sim.text());
    let zones = sim.json()["result"]["danger_zones"].clone();
    let zones = zones.as_array().cloned().unwrap_or_default();
    assert!(!zones.is_empty(), "{}", sim.text());
    let g = post_csv(&s, "/api/v1/geometry?step_m=0.01", &csv).json();
    let samples = g["samples"].as_array().cloned().unwrap_or_default();
    let spacing = g["length_m"].as_f64().unwrap_or(0.0) / 2999.0;
    for z in &zones {
        for (end, xyz, index) in [
            ("from_m", "from_xyz_m", "from_point_index"),
            ("to_m", "to_xyz_m", "to_point_index"),
        ] {
            let s_m = z[end].as_f64().unwrap_or(f64::NAN);
            let p: Vec<f64> = (0..3)
                .map(|k| z[xyz][k].as_f64().unwrap_or(f64::NAN))
                .collect();
            // The axis point at that chute length: the nearest 1 cm sample
            // is within 5 mm of it along the chute.
            let near = samples
                .iter()
                .min_by(|a, b| {
                    let d = |v: &Value| (v["s_m"].as_f64().unwrap_or(0.0) - s_m).abs();
                    d(a).total_cmp(&d(b))
                })
                .cloned()
                .unwrap_or_default();
            for k in 0..3 {
                let q = near["point_m"][k].as_f64().unwrap_or(0.0);
                assert!(
                    (p[k] - q).abs() < 0.006,
                    "{z}: {xyz} {p:?} vs sample {near}"
                );
            }
            // The CAD point it names lies within a spacing of that point.
            let i = z[index].as_u64().unwrap_or(u64::MAX) as usize;
            let cad = points.get(i).copied().unwrap_or([f64::NAN; 3]);
            let d = (0..3).map(|k| (cad[k] - p[k]).powi(2)).sum::<f64>().sqrt();
            assert!(d <= spacing, "{z}: points[{i}] is {d} m from {xyz}");
        }
    }
    // An element design's zones have x, y, z but no point index.
    let el = s.post(
        "/api/v1/simulations?wait=600",
        &json!({"design": crate::support::example_json("speed-slide"), "options": {"model": "seed"}}),
    );
    let z = &el.json()["result"]["danger_zones"][0];
    assert!(
        z["from_xyz_m"].is_array() && z["to_xyz_m"].is_array(),
        "{z}"
    );
    assert!(z.get("from_point_index").is_none(), "{z}");
}
