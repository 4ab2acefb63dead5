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
        "slidecheck_queue_wait_seconds_count{lane=\"ride\"} 1",
        "slidecheck_queue_wait_seconds_count{lane=\"check\"} 0",
        "slidecheck_storage_degraded 0",
    ] {
        assert!(text.lines().any(|l| l == line), "{line} missing in\n{text}");
    }
    // The process collector's figures, of the process serving (here the
    // test's own).
    let value = |name: &str| -> f64 {
        text.lines()
            .find_map(|l| l.strip_prefix(&format!("{name} ")))
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{name} missing in\n{text}"))
    };
    assert!(value("process_cpu_seconds_total") > 0.0);
    assert!(value("process_resident_memory_bytes") > 1e6);
    assert!(value("process_open_fds") >= 3.0);
    assert!(value("process_max_fds") >= value("process_open_fds"));
    let started = value("process_start_time_seconds");
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64());
    assert!(
        started <= now + 2.0 && started > now - 86_400.0,
        "{started} against {now}"
    );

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
    // Each chute length once: s = 0 is a joint and the start, sampled once.
    let s_m: Vec<f64> = samples.iter().filter_map(|x| x["s_m"].as_f64()).collect();
    assert!(s_m.windows(2).all(|w| w[0] < w[1]), "{:?}", &s_m[..4]);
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
    // partition the axis: each page ends where the next begins, and
    // together they list every joint and every sample once.
    let s_of = |d: &serde_json::Value| -> Vec<f64> {
        d["samples"]
            .as_array()
            .map(|a| a.iter().filter_map(|x| x["s_m"].as_f64()).collect())
            .unwrap_or_default()
    };
    let mut all_s = s_of(&doc);
    let mut all_joints: Vec<f64> = doc["joints_m"]
        .as_array()
        .map(|a| a.iter().filter_map(serde_json::Value::as_f64).collect())
        .unwrap_or_default();
    let mut next = doc["next_from_m"].as_f64();
    assert_eq!(next, doc["joints_next_from_m"].as_f64());
    assert_eq!(
        doc["to_m"].as_f64(),
        next,
        "the first page ends where the next starts"
    );
    let mut pages = 1;
    let mut last = doc;
    while let Some(from) = next {
        let p = s.post(&format!("/api/v1/geometry?from_m={from}"), &design);
        assert_eq!(p.status, 200, "{}", p.text());
        let d = p.json();
        assert_eq!(d["from_m"].as_f64(), Some(from));
        assert_eq!(d["joints_m"][0].as_f64(), Some(from));
        assert_eq!(d["samples"][0]["s_m"].as_f64(), Some(from));
        all_s.extend(s_of(&d));
        all_joints.extend(
            d["joints_m"]
                .as_array()
                .map(|a| {
                    a.iter()
                        .filter_map(serde_json::Value::as_f64)
                        .collect::<Vec<_>>()
                })
                .unwrap_or_default(),
        );
        next = d["next_from_m"].as_f64();
        if let Some(n) = next {
            assert_eq!(d["to_m"].as_f64(), Some(n));
        }
        pages += 1;
        assert!(pages <= 10, "paging ends");
        last = d;
    }
    assert_eq!(all_joints.len() as u64, total, "{pages} pages");
    assert!(
        all_joints.windows(2).all(|w| w[0] < w[1]),
        "each joint on one page"
    );
    assert!(
        all_s.windows(2).all(|w| w[0] < w[1]),
        "each sample on one page, in order"
    );
    assert_eq!(
        last["to_m"], last["length_m"],
        "the last page reaches the end"
    );
    assert_eq!(all_s.last().copied(), last["length_m"].as_f64());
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

/// The preview's audit is the one a check gives for the same options, and
/// its samples' friction the one that model rides: a bare design with the
/// check's defaults (the full model's grid, 0.06 where the design gives
/// none), a check's body with its own options (here the seed model's).
#[test]
fn the_geometry_preview_audits_as_the_check_does() {
    let s = Server::start(|_| {});
    let check_audit = |body: &serde_json::Value| {
        let r = s.post("/api/v1/checks?wait=60", body);
        assert!(r.status == 200 || r.status == 202, "{}", r.text());
        let id = crate::harness::id_of(&r);
        let doc = crate::harness::poll_job(
            s.addr,
            &format!("/api/v1/checks/{id}"),
            crate::harness::EVENTUALLY,
            |st| st == "done",
        );
        assert_eq!(doc["status"], "done", "{doc}");
        doc["result"]["audit"].clone()
    };
    let family = example_json("family-tube");
    let preview = s.post("/api/v1/geometry", &family).json();
    assert_eq!(preview["audit"], check_audit(&json!({"design": family})));
    let text = preview["audit"].to_string();
    // The full model's grid, 0.04-0.09, not the seed's 0.05-0.12.
    assert!(
        text.contains("friction 0.04") && !text.contains("friction 0.05"),
        "{text}"
    );
    let magic: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/real/magic-eye.json"
        ))
        .expect("the Magic Eye example"),
    )
    .expect("JSON");
    // Magic Eye states no friction: the check's full model rides 0.06.
    let bare = s.post("/api/v1/geometry", &magic).json();
    assert!(
        bare["samples"]
            .as_array()
            .is_some_and(|a| !a.is_empty() && a.iter().all(|x| x["friction"] == 0.06)),
        "the full model's friction where the design gives none: {}",
        bare["samples"][0]
    );
    let body = json!({"design": magic, "options": {"model": "seed", "riders": ["adult"], "friction": [0.05, 0.12], "start_speed_mps": [0, 2], "max_time_s": 30}});
    let preview = s.post("/api/v1/geometry", &body);
    assert_eq!(preview.status, 200, "{}", preview.text());
    let preview = preview.json();
    let audit = check_audit(&body);
    assert!(audit.as_array().is_some_and(|a| a.len() > 3), "{audit}");
    assert_eq!(preview["audit"], audit);
    assert!(
        preview["samples"][0]["friction"] == 0.08,
        "{}",
        preview["samples"][0]
    );
    // The options are read as the check reads them.
    let bad = s.post(
        "/api/v1/geometry",
        &json!({"design": example_json("family-tube"), "options": {"friction": [0.05, -1]}}),
    );
    assert_eq!(bad.status, 422, "{}", bad.text());
    assert!(bad.text().contains("options.friction[1]"), "{}", bad.text());
}
