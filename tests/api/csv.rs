//! CAD centrelines posted as `text/csv` to `POST /api/v1/geometry`: read by
//! the service's one CSV reader, answered with the design read, errors
//! naming the line or the field, under the JSON bodies' body policy.

use crate::harness::Server;
use crate::http::Response;
use crate::support::example_json;
use serde_json::{Value, json};
use slidecheck::geometry::design;

const CSV: &[(&str, &str)] = &[("Content-Type", "text/csv")];

fn post_csv(s: &Server, path: &str, text: &str) -> Response {
    s.send("POST", path, CSV, Some(text.as_bytes()))
}

/// The fields of a 4xx problem's `errors`, after checking that it is one.
fn problem_fields(r: &Response, status: u16) -> Vec<String> {
    assert_eq!(r.status, status, "{}", r.text());
    assert_eq!(r.header("content-type"), Some("application/problem+json"));
    let p = r.json();
    assert_eq!(p["status"], status);
    p["errors"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|e| e["field"].as_str().map(String::from))
        .collect()
}

/// The helix example's points, as a CAD tool writes them: a header, a
/// comment, and each number written so that it reads back to the same bits.
fn helix() -> (Vec<Value>, String) {
    let d: Value = serde_json::from_str(include_str!("../../examples/designs/helix-points.json"))
        .unwrap_or(Value::Null);
    let points: Vec<[f64; 3]> = d["points"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|p| [0, 1, 2].map(|k| p[k].as_f64().unwrap_or(f64::NAN)))
        .collect();
    let mut csv = String::from("x;y;z\r\n# exported from CAD\r\n");
    for p in &points {
        csv.push_str(&format!("{};{};{}\r\n", p[0], p[1], p[2]));
    }
    (points.iter().map(|p| json!(p)).collect(), csv)
}

#[test]
fn a_csv_centreline_gives_the_geometry_of_the_same_points_as_json() {
    let s = Server::start(|_| {});
    let (points, csv) = helix();
    assert!(points.len() > 100);
    let json_design = json!({"name": "Helix CSV", "tube_radius_m": 0.45, "friction": 0.07,
                             "open_angle_deg": 150, "points": points});
    let from_json = s.post("/api/v1/geometry?step_m=1", &json_design);
    assert_eq!(from_json.status, 200, "{}", from_json.text());
    let from_csv = post_csv(
        &s,
        "/api/v1/geometry?step_m=1&name=Helix%20CSV&tube_radius_m=0.45&friction=0.07&open_angle_deg=150",
        &csv,
    );
    assert_eq!(from_csv.status, 200, "{}", from_csv.text());
    assert_eq!(from_csv.header("content-type"), Some("application/json"));
    let (mut a, b) = (from_csv.json(), from_json.json());
    // The CSV's answer holds the design read: the JSON design, exactly ...
    assert_eq!(a["design"], json_design);
    // ... and otherwise the same answer, samples and audit included.
    a.as_object_mut().map(|o| o.remove("design"));
    assert_eq!(a, b);
    assert_eq!(a["samples"][0]["tube_radius_m"], 0.45);

    // Without the query the design takes the service's defaults, and says
    // nothing it was not given; the samples' friction is the one the
    // check's default model (the full one) rides.
    let bare = post_csv(&s, "/api/v1/geometry", &csv).json();
    assert_eq!(
        bare["design"],
        json!({"name": "CAD centreline", "points": points})
    );
    let first = &bare["samples"][0];
    assert_eq!(first["tube_radius_m"], design::DEFAULT_TUBE_RADIUS_M);
    assert_eq!(first["friction"], design::DEFAULT_FRICTION_FULL);
    assert_eq!(first["open_angle_deg"], design::DEFAULT_OPEN_ANGLE_DEG);

    // The design answered is what a job takes, as it is.
    let job = s.post(
        "/api/v1/simulations?wait=600",
        &json!({"design": bare["design"], "options": {"rider": "child"}}),
    );
    assert_eq!(job.status, 200, "{}", job.text());
    assert_eq!(job.json()["status"], "done");

    // A JSON body's answer does not echo the design, bare or wrapped.
    for body in [
        example_json("family-tube"),
        json!({"design": example_json("family-tube")}),
    ] {
        let g = s.post("/api/v1/geometry", &body);
        assert_eq!(g.status, 200, "{}", g.text());
        assert!(g.json().get("design").is_none());
    }
}

#[test]
fn a_bad_csv_line_or_query_field_is_a_4xx_naming_it() {
    let s = Server::start(|_| {});
    let (_, csv) = helix();
    // A line that is not three numbers, by its line in the file.
    let bad = "x,y,z\n0,0,6\n2,0,5.5\n4,zero,5\n6,0,4.5\n";
    assert_eq!(
        problem_fields(&post_csv(&s, "/api/v1/geometry", bad), 422),
        ["csv line 4"]
    );
    // A point the design reader refuses (a repeat), by its line too.
    let repeat = "0,0,6\n2,0,5.5\n\n2,0,5.5\n6,0,4.5\n8,0,4\n";
    let r = post_csv(&s, "/api/v1/geometry", repeat);
    assert_eq!(problem_fields(&r, 422), ["csv line 4"]);
    assert!(r.text().contains("csv line 2"), "{}", r.text());
    // Too few points, empty, and not UTF-8.
    for text in ["0,0,1\n1,0,0\n", ""] {
        assert_eq!(
            problem_fields(&post_csv(&s, "/api/v1/geometry", text), 422),
            ["csv"]
        );
    }
    let latin1 = b"x,y,z\n0,0,6\n# caf\xe9\n2,0,5\n";
    let r = s.send("POST", "/api/v1/geometry", CSV, Some(latin1));
    assert_eq!(problem_fields(&r, 422), ["csv line 3"]);

    // Query fields go through the design reader and are named by it.
    for (q, field) in [
        ("tube_radius_m=-1", "tube_radius_m"),
        ("tube_radius_m=wide", "tube_radius_m"),
        ("open_angle_deg=200", "open_angle_deg"),
        ("friction=inf", "friction"),
        ("friction=3", "friction"),
    ] {
        let r = post_csv(&s, &format!("/api/v1/geometry?{q}"), &csv);
        assert_eq!(problem_fields(&r, 422), [field], "{q}");
    }
    let long = "n".repeat(201);
    let r = post_csv(&s, &format!("/api/v1/geometry?name={long}"), &csv);
    assert_eq!(problem_fields(&r, 422), ["name"]);
    // A tube too wide for the helix's turns: the lines where it bends too tight.
    let r = post_csv(&s, "/api/v1/geometry?tube_radius_m=4.9", &csv);
    let fields = problem_fields(&r, 422);
    assert!(
        !fields.is_empty() && fields.iter().all(|f| f.starts_with("csv")),
        "{fields:?}"
    );
    // Unknown and badly typed query parameters, and design fields with a
    // JSON body, are 400s naming them.
    for (q, body) in [
        ("colour=red", None),
        ("step_m=0", None),
        ("name=x", Some(example_json("family-tube"))),
        ("friction=0.1", Some(example_json("family-tube"))),
    ] {
        let path = format!("/api/v1/geometry?{q}");
        let r = match &body {
            Some(b) => s.post(&path, b),
            None => post_csv(&s, &path, &csv),
        };
        problem_fields(&r, 400);
        let name = q.split('=').next().unwrap_or("");
        assert!(
            r.json()["detail"]
                .as_str()
                .is_some_and(|d| d.contains(name)),
            "{q}: {}",
            r.text()
        );
    }
}

#[test]
fn csv_bodies_keep_the_body_policy_and_other_types_are_415() {
    let s = Server::start(|c| c.max_body_bytes = 1024);
    let (_, csv) = helix();
    assert!(csv.len() > 1024);
    let r = post_csv(&s, "/api/v1/geometry", &csv);
    assert_eq!(r.status, 413, "{}", r.text());
    for ct in [
        "text/plain",
        "application/x-www-form-urlencoded",
        "text/csv; charset=iso-8859-1",
    ] {
        let r = s.send(
            "POST",
            "/api/v1/geometry",
            &[("Content-Type", ct)],
            Some(b"0,0,1\n"),
        );
        assert_eq!(r.status, 415, "{ct}: {}", r.text());
        assert_eq!(
            r.json()["type"],
            "urn:slidecheck:problem:unsupported-media-type"
        );
    }
    let none = s.send("POST", "/api/v1/geometry", &[], Some(b"0,0,1\n"));
    assert_eq!(none.status, 415);
    assert!(
        none.json()["detail"]
            .as_str()
            .is_some_and(|d| d.contains("text/csv")),
        "{}",
        none.text()
    );
    // The job routes take CSV too, under the same limit.
    let r = post_csv(&s, "/api/v1/simulations", &csv);
    assert_eq!(r.status, 413, "{}", r.text());
    // A CSV within the limit, with a charset, is read.
    let small = "0,0,6\n2,0,5.5\n4,0,5\n6,0,4.5\n";
    let ok = s.send(
        "POST",
        "/api/v1/geometry",
        &[("Content-Type", "text/csv; charset=utf-8")],
        Some(small.as_bytes()),
    );
    assert_eq!(ok.status, 200, "{}", ok.text());
}
