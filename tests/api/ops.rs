//! Operations and the read-only routes: health, metrics, examples, the
//! geometry preview, the bearer token, CORS and gzip.

use crate::harness::{Server, id_of, strings};
use crate::support::example_json;
use serde_json::json;

#[test]
fn health_metrics_and_the_openapi_document() {
    let s = Server::start(|_| {});
    let h = s.get("/healthz");
    assert_eq!(h.status, 200);
    assert_eq!(h.json()["status"], "ok");
    assert_eq!(h.json()["workers"], 2);

    let done = s.post(
        "/api/v1/simulations?wait=600",
        &json!({"design": example_json("family-tube")}),
    );
    assert_eq!(done.json()["status"], "done");
    // Unknown routes, in the API and out of it, are answered and counted.
    assert_eq!(s.get("/api/v1/nothing-here").status, 404);
    assert_eq!(s.get("/no/such/page").status, 404);
    // The job's end is counted just after it is stored: a waiter woken by
    // the store (PostgreSQL's notice, on another connection) can read the
    // metrics a moment before the worker has counted it.
    let finished = "slidecheck_jobs_finished_total{kind=\"simulation\",status=\"done\"} 1";
    let start = std::time::Instant::now();
    let m = loop {
        let m = s.get("/metrics");
        if m.text().lines().any(|l| l == finished) || start.elapsed() > crate::harness::EVENTUALLY {
            break m;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    assert_eq!(m.status, 200);
    assert!(
        m.header("content-type")
            .is_some_and(|c| c.starts_with("text/plain"))
    );
    let text = m.text();
    for line in [
        "slidecheck_jobs{status=\"done\"} 1",
        "slidecheck_jobs{status=\"queued\"} 0",
        "slidecheck_queue_depth 0",
        "slidecheck_jobs_finished_total{kind=\"simulation\",status=\"done\"} 1",
        "slidecheck_simulation_seconds_count{kind=\"simulation\"} 1",
        "slidecheck_job_duration_seconds_count{kind=\"simulation\"} 1",
        "slidecheck_job_duration_seconds_count{kind=\"check\"} 0",
        "slidecheck_http_requests_total{method=\"GET\",route=\"unmatched\",status=\"404\"} 2",
        concat!(
            "slidecheck_build_info{version=\"",
            env!("CARGO_PKG_VERSION"),
            "\"} 1"
        ),
        "slidecheck_http_requests_total{method=\"POST\",route=\"/api/v1/simulations\",status=\"200\"} 1",
        "slidecheck_http_request_duration_seconds_count{method=\"GET\",route=\"/healthz\"} 1",
    ] {
        assert!(text.lines().any(|l| l == line), "{line} missing in\n{text}");
    }

    let y = s.get("/openapi.yaml");
    assert_eq!(y.status, 200);
    assert_eq!(y.header("content-type"), Some("application/yaml"));
    assert!(y.text().starts_with("openapi: 3.1"));
    let root = s.get("/");
    assert_eq!(root.status, 200);
    assert!(root.text().contains("/openapi.yaml"));
}

#[test]
fn examples_are_listed_and_post_as_they_are() {
    let s = Server::start(|_| {});
    let list = s.get("/api/v1/examples").json();
    let names = strings(&list["examples"], "name");
    assert_eq!(
        names,
        [
            "family-tube",
            "family-short",
            "speed-slide",
            "helix-points",
            "half-pipe"
        ]
    );
    for n in names {
        let d = s.get(&format!("/api/v1/examples/{n}"));
        assert_eq!(d.status, 200);
        let g = s.post("/api/v1/geometry", &d.json());
        assert_eq!(g.status, 200, "{n}: {}", g.text());
    }
    assert_eq!(
        s.get("/api/v1/examples/family-tube").json(),
        example_json("family-tube")
    );
}

#[test]
fn geometry_preview_samples_the_axis() {
    let s = Server::start(|_| {});
    let g = s.post("/api/v1/geometry?step_m=1", &example_json("family-tube"));
    assert_eq!(g.status, 200, "{}", g.text());
    let doc = g.json();
    let len = doc["length_m"].as_f64().unwrap_or(0.0);
    assert!(
        (len - 90.962).abs() < 0.01,
        "the CLI's slide_length_m, got {len}"
    );
    let samples = doc["samples"].as_array().cloned().unwrap_or_default();
    assert!(samples.len() >= 91, "{}", samples.len());
    assert_eq!(samples[0]["s_m"], 0.0);
    assert!((samples[samples.len() - 1]["s_m"].as_f64().unwrap_or(0.0) - len).abs() < 1e-9);
    assert_eq!(samples[0]["point_m"], json!([0.0, 0.0, 12.0]));
    assert!(doc["joints_m"].as_array().is_some_and(|j| !j.is_empty()));
    // The family tube enters its bends without transition curves.
    let audit = doc["audit"].as_array().cloned().unwrap_or_default();
    assert!(
        audit.iter().any(|f| f["kind"] == "curvature_jump"),
        "{audit:?}"
    );
    assert!(
        audit
            .iter()
            .all(|f| f["message"].as_str().is_some_and(|m| !m.is_empty()))
    );
    // Wrapped the same.
    let w = s
        .post(
            "/api/v1/geometry?step_m=1",
            &json!({"design": example_json("family-tube")}),
        )
        .json();
    assert_eq!(w, doc);
}

#[test]
fn a_large_cad_geometry_is_capped_and_its_joints_paged() {
    let s = Server::start(|_| {});
    // A 100,000-point helix (a joint per point): 2.7 MB of JSON.
    let n = 100_000;
    let points: Vec<serde_json::Value> = (0..n)
        .map(|i| {
            let t = f64::from(i) / f64::from(n) * 6.0 * std::f64::consts::PI;
            json!([8.0 * t.cos(), 8.0 * t.sin(), 40.0 - 4e-4 * f64::from(i)])
        })
        .collect();
    let design = json!({"name": "big", "points": points});
    let g = s.post("/api/v1/geometry", &design);
    assert_eq!(g.status, 200, "{}", g.text());
    let bytes = g.body.len();
    let doc = g.json();
    let total = doc["joints_total"].as_u64().unwrap_or(0);
    let joints = doc["joints_m"].as_array().map_or(0, Vec::len);
    let samples = doc["samples"].as_array().map_or(0, Vec::len);
    println!("100k points: {bytes} bytes, {samples} samples, {joints} of {total} joints");
    // Before: 31 MB, every joint sampled and listed.
    assert!(bytes < 8_000_000, "{bytes} bytes");
    assert!(total > 90_000 && joints == 20_000, "{joints} of {total}");
    assert_eq!(doc["samples_at_joints"], false);
    assert!(samples <= 20_001, "{samples}");
    // The next page starts at the first joint left out, and the pages
    // together list every joint once.
    let mut listed = joints as u64;
    let mut next = doc["joints_next_from_m"].as_f64();
    let mut pages = 1;
    while let Some(from) = next {
        let p = s.post(&format!("/api/v1/geometry?from_m={from}"), &design);
        assert_eq!(p.status, 200, "{}", p.text());
        let d = p.json();
        assert_eq!(d["from_m"].as_f64(), Some(from));
        assert_eq!(d["joints_m"][0].as_f64(), Some(from));
        assert_eq!(d["samples"][0]["s_m"].as_f64(), Some(from));
        listed += d["joints_m"].as_array().map_or(0, Vec::len) as u64;
        next = d["joints_next_from_m"].as_f64();
        pages += 1;
        assert!(pages <= 10, "paging ends");
    }
    assert_eq!(listed, total, "{pages} pages");
    // A range past the end is refused, naming the parameter.
    let bad = s.post("/api/v1/geometry?from_m=500", &design);
    assert_eq!(bad.status, 400);
    assert!(
        bad.text().contains("from_m must be below"),
        "{}",
        bad.text()
    );
    let bad = s.post("/api/v1/geometry?from_m=20&to_m=10", &design);
    assert_eq!(bad.status, 400);
    assert!(bad.text().contains("to_m must be above"), "{}", bad.text());
}

#[test]
fn a_token_guards_the_write_routes_only() {
    let s = Server::start(|c| c.api_token = Some("s3cret".into()));
    let body = json!({"design": example_json("family-tube")}).to_string();
    let post = |auth: Option<&str>| {
        let mut h = vec![("Content-Type", "application/json")];
        if let Some(a) = auth {
            h.push(("Authorization", a));
        }
        s.send("POST", "/api/v1/simulations", &h, Some(body.as_bytes()))
    };
    let none = post(None);
    assert_eq!(none.status, 401);
    assert_eq!(
        none.header("www-authenticate"),
        Some("Bearer realm=\"slidecheck\"")
    );
    assert_eq!(post(Some("Bearer wrong")).status, 401);
    assert_eq!(post(Some("Basic czNjcmV0")).status, 401);
    let ok = post(Some("Bearer s3cret"));
    assert_eq!(ok.status, 202);
    let path = format!("/api/v1/simulations/{}", id_of(&ok));
    assert_eq!(s.get(&path).status, 200, "reads stay open");
    assert_eq!(s.send("DELETE", &path, &[], None).status, 401);
    assert_eq!(
        s.post("/api/v1/geometry", &example_json("family-tube"))
            .status,
        200
    );
}

#[test]
fn cors_when_configured_and_gzip_when_asked() {
    let s = Server::start(|c| c.cors_origins = vec!["https://review.example".into()]);
    let pre = s.send(
        "OPTIONS",
        "/api/v1/simulations",
        &[
            ("Origin", "https://review.example"),
            ("Access-Control-Request-Method", "POST"),
            ("Access-Control-Request-Headers", "content-type"),
        ],
        None,
    );
    assert!(pre.status < 300, "{}", pre.status);
    assert_eq!(
        pre.header("access-control-allow-origin"),
        Some("https://review.example")
    );
    let other = s.send(
        "GET",
        "/healthz",
        &[("Origin", "https://elsewhere.example")],
        None,
    );
    assert_eq!(other.header("access-control-allow-origin"), None);

    let plain = Server::start(|_| {});
    let r = plain.send(
        "GET",
        "/healthz",
        &[("Origin", "https://review.example")],
        None,
    );
    assert_eq!(
        r.header("access-control-allow-origin"),
        None,
        "off by default"
    );

    let z = plain.send("GET", "/openapi.yaml", &[("Accept-Encoding", "gzip")], None);
    assert_eq!(z.header("content-encoding"), Some("gzip"));
    assert!(z.body.starts_with(&[0x1f, 0x8b]), "a gzip stream");
    let y = plain.get("/openapi.yaml");
    assert!(
        z.body.len() * 2 < y.body.len(),
        "{} vs {}",
        z.body.len(),
        y.body.len()
    );
    // A large answer sent in chunks (the geometry) gzipped whole, as a
    // browser asks for it: the encoder polls the body past its end.
    let design = example_json("family-tube").to_string();
    let json = [("Content-Type", "application/json")];
    let gz = [
        ("Content-Type", "application/json"),
        ("Accept-Encoding", "gzip"),
    ];
    let flat = plain.send("POST", "/api/v1/geometry", &json, Some(design.as_bytes()));
    let zipped = plain.send("POST", "/api/v1/geometry", &gz, Some(design.as_bytes()));
    assert_eq!((flat.status, zipped.status), (200, 200));
    assert_eq!(zipped.header("content-encoding"), Some("gzip"));
    let mut unzipped = Vec::new();
    std::io::Read::read_to_end(
        &mut flate2::read::GzDecoder::new(zipped.body.as_slice()),
        &mut unzipped,
    )
    .unwrap_or_else(|e| panic!("a whole gzip stream: {e}"));
    assert_eq!(unzipped, flat.body);
}

#[test]
fn the_review_page_is_served_from_the_static_directory() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let web = dir.path().join("web");
    std::fs::create_dir_all(&web).unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(web.join("index.html"), "<h1>review</h1>").unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(web.join("app.js"), "export {};").unwrap_or_else(|e| panic!("{e}"));
    let s = Server::start(|c| c.static_dir = web.clone());
    assert_eq!(s.get("/").text(), "<h1>review</h1>");
    let js = s.get("/app.js");
    assert_eq!(js.status, 200);
    assert!(
        js.header("content-type")
            .is_some_and(|c| c.contains("javascript"))
    );
    let missing = s.get("/nope.js");
    assert_eq!(missing.status, 404);
    assert_eq!(
        missing.header("content-type"),
        Some("application/problem+json")
    );
    assert_eq!(s.get("/healthz").status, 200, "the API still answers");
}
