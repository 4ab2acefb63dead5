//! The job life cycle through HTTP.

use crate::harness::{Server, id_of, poll_until, slow_request, strings};
use crate::support::{example_json, example_text, slidecheck_with};
use serde_json::{Value, json};

#[test]
fn submit_poll_result_and_series_as_json_and_csv() {
    let s = Server::start(|_| {});
    let r = s.post(
        "/api/v1/simulations",
        &json!({"design": example_json("family-tube")}),
    );
    assert_eq!(r.status, 202, "{}", r.text());
    let id = id_of(&r);
    assert_eq!(r.json()["status"], "queued");
    assert_eq!(
        r.header("location"),
        Some(format!("/api/v1/simulations/{id}").as_str())
    );

    let doc = poll_until(s.addr, &id, crate::harness::EVENTUALLY, |st| st == "done");
    assert_eq!(doc["status"], "done", "{doc}");
    assert_eq!(doc["progress"], 1.0);
    let summary = &doc["result"]["summary"];
    assert_eq!(summary["outcome"], "exited");
    assert!(
        summary["exit_speed_mps"].as_f64().is_some_and(|v| v > 5.0),
        "{summary}"
    );
    assert_eq!(doc["result"]["verdict"]["standard"], "EN 1069-1");
    assert!(doc["result"]["danger_zones"].is_array());
    assert!(
        doc["result"].get("series").is_none(),
        "the series has its own route"
    );

    // The result is the command line's, field for field.
    let family = example_text("family-tube");
    let cli = slidecheck_with(
        &["simulate", "-", "--summary"],
        &[],
        Some(family.as_bytes()),
    );
    let cli: Value = serde_json::from_slice(&cli.stdout).unwrap_or(Value::Null);
    assert_eq!(doc["result"], cli);

    let series = s.get(&format!("/api/v1/simulations/{id}/series"));
    assert_eq!(series.status, 200);
    assert_eq!(series.header("content-type"), Some("application/json"));
    let sj = series.json();
    let n = sj["t_s"].as_array().map_or(0, Vec::len);
    assert!(n > 1000, "a 15 s ride sampled every 10 ms, got {n}");
    // Every column is there and as long: the full model's (the default)
    // water and energy budget with the rest.
    for col in slidecheck::service::series::COLUMN_ORDER {
        assert_eq!(sj[col].as_array().map(Vec::len), Some(n), "{col}");
    }

    let csv = s.get(&format!("/api/v1/simulations/{id}/series?format=csv"));
    assert_eq!(csv.status, 200);
    assert!(
        csv.header("content-type")
            .is_some_and(|c| c.starts_with("text/csv"))
    );
    let text = csv.text();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "t_s,s_m,x_m,y_m,z_m,speed_mps,g,g_filtered,contacts,roll_deg,pitch_deg,yaw_deg,wall_angle_deg,body_tilt_deg,gx,gy,gz,water_speed_mps,water_depth_m,water_angle_deg,energy_kinetic_j,energy_potential_j,loss_air_j,loss_water_j,loss_friction_j,jerk_g_per_s"
        )
    );
    assert_eq!(lines.count(), n, "one line per sample");

    // Thinned to 5 m of chute: about 91 m / 5 m samples, first and last kept.
    let thin = s
        .get(&format!("/api/v1/simulations/{id}/series?step_m=5"))
        .json();
    let s_m: Vec<f64> = thin["s_m"]
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default();
    assert!((15..=25).contains(&s_m.len()), "{}", s_m.len());
    assert_eq!(s_m.first(), sj["s_m"][0].as_f64().as_ref());
    assert_eq!(s_m.last(), sj["s_m"][n - 1].as_f64().as_ref());
    assert!(
        s_m.windows(2)
            .take(s_m.len() - 2)
            .all(|w| (w[1] - w[0]).abs() >= 5.0)
    );
    let posted = s.get(&format!("/api/v1/simulations/{id}/design")).json();
    assert_eq!(posted, example_json("family-tube"), "the design as posted");
    let thin_csv = s.get(&format!(
        "/api/v1/simulations/{id}/series?format=csv&step_m=5"
    ));
    assert_eq!(thin_csv.text().lines().count(), s_m.len() + 1);
}

#[test]
fn wait_answers_with_the_result_in_one_call_and_identical_input_is_reused() {
    let s = Server::start(|_| {});
    let body = json!({"design": example_json("family-tube"), "options": {"rider": "child"}});
    let r = s.post("/api/v1/simulations?wait=600", &body);
    assert_eq!(r.status, 200, "done within the wait: {}", r.text());
    assert_eq!(r.json()["status"], "done");
    assert_eq!(r.json()["reused"], false);
    assert_eq!(r.json()["result"]["summary"]["rider"], "child");

    // The same design and options, keys in another order: the stored job.
    let family = example_text("family-tube");
    let again: Value = serde_json::from_str(&format!(
        r#"{{"options": {{"rider": "child"}}, "design": {family}}}"#
    ))
    .unwrap_or(Value::Null);
    let r2 = s.post("/api/v1/simulations", &again);
    assert_eq!(r2.status, 202);
    assert_eq!(id_of(&r2), id_of(&r));
    assert_eq!(r2.json()["reused"], true);
    assert_eq!(r2.json()["result"], r.json()["result"]);

    // The defaults filled in before hashing: no
    // options, empty options and the defaults spelt out are one request.
    let design = example_json("family-tube");
    let first = s.post("/api/v1/simulations?wait=600", &json!({"design": design}));
    assert_eq!(first.json()["reused"], false);
    for options in [
        json!({}),
        json!(null),
        json!({"rider": "adult", "model": "full", "dt_s": 0.002, "start_speed_mps": 1.0,
               "sample_interval_s": 0.01, "max_time_s": 120, "rule_set": "en1069-1"}),
    ] {
        let r = s.post(
            "/api/v1/simulations",
            &json!({"design": design, "options": options}),
        );
        assert_eq!(id_of(&r), id_of(&first), "{options}");
        assert_eq!(r.json()["reused"], true, "{options}");
    }
    let check =
        |o: Value| id_of(&s.post("/api/v1/checks", &json!({"design": design, "options": o})));
    assert_eq!(
        check(json!({})),
        check(json!({"riders": ["child", "adult", "heavy"], "start_speed_mps": [0, 1, 2]}))
    );
    // The model's friction grid spelt out is the options' own, and the
    // result says where its friction came from: another job.
    assert_ne!(
        check(json!({})),
        check(json!({"friction": [0.04, 0.06, 0.09]}))
    );

    // Different options: a new job.
    let r3 = s.post(
        "/api/v1/simulations?wait=600",
        &json!({"design": example_json("family-tube"), "options": {"rider": "heavy"}}),
    );
    assert_ne!(id_of(&r3), id_of(&r));

    // GET with a wait on a finished job answers at once.
    let g = s.get(&format!("/api/v1/simulations/{}?wait=5", id_of(&r)));
    assert_eq!(g.status, 200);
    assert_eq!(g.json()["result"], r.json()["result"]);
}

#[test]
fn cancel_queued_and_running_jobs_and_list_recent() {
    let s = Server::start(|c| c.workers = 1);
    let a = id_of(&s.post("/api/v1/simulations", &slow_request(1)));
    let b = id_of(&s.post("/api/v1/simulations", &slow_request(2)));
    let running = poll_until(s.addr, &a, crate::harness::EVENTUALLY, |st| st != "queued");
    assert_eq!(running["status"], "running");

    let cb = s.send("DELETE", &format!("/api/v1/simulations/{b}"), &[], None);
    assert_eq!(cb.status, 200, "{}", cb.text());
    assert_eq!(cb.json()["status"], "cancelled");
    let ca = s.send("DELETE", &format!("/api/v1/simulations/{a}"), &[], None);
    assert_eq!(ca.status, 200);
    assert_eq!(ca.json()["status"], "cancelled");
    // Cancelling again is idempotent; the worker is free for the next job.
    assert_eq!(
        s.send("DELETE", &format!("/api/v1/simulations/{a}"), &[], None)
            .status,
        200
    );
    let quick = s.post(
        "/api/v1/simulations?wait=600",
        &json!({"design": example_json("family-tube")}),
    );
    assert_eq!(quick.json()["status"], "done");
    // A finished job cannot be cancelled.
    let done = s.send(
        "DELETE",
        &format!("/api/v1/simulations/{}", id_of(&quick)),
        &[],
        None,
    );
    assert_eq!(done.status, 409);
    // Nor has a cancelled one a series.
    assert_eq!(
        s.get(&format!("/api/v1/simulations/{a}/series")).status,
        409
    );

    let list = s.get("/api/v1/simulations?limit=10").json();
    let ids = strings(&list["jobs"], "id");
    assert_eq!(
        ids,
        [id_of(&quick).as_str(), b.as_str(), a.as_str()],
        "newest first"
    );
    let cancelled = s.get("/api/v1/simulations?status=cancelled").json();
    assert_eq!(cancelled["jobs"].as_array().map_or(0, Vec::len), 2);
    assert_eq!(
        s.get("/api/v1/simulations?limit=1").json()["jobs"]
            .as_array()
            .map_or(0, Vec::len),
        1
    );
}

/// A 4 m straight named `name`, made distinct by `n` (its start height).
fn short_design(name: &str, n: usize) -> Value {
    json!({"name": name, "start": {"position_m": [0, 0, 3.0 + n as f64 * 1e-3],
           "heading_deg": 0, "slope_deg": -20},
           "elements": [{"type": "straight", "length_m": 4}]})
}

/// The SHA-256 lists filter by: the design as canonical JSON.
fn design_hash(design: &Value) -> String {
    slidecheck::hash::sha256_hex(design.to_string().as_bytes())
}

#[test]
fn lists_filter_by_design_and_time_and_page_past_200() {
    let s = Server::start(|c| {
        c.queue_capacity = 1000;
        c.queue_share = 1.0;
    });
    const SIMS: &str = "/api/v1/simulations";
    let designs: Vec<Value> = (0..210)
        .map(|n| short_design(if n % 3 == 0 { "Lane B" } else { "Lane A" }, n))
        .collect();
    let ids: Vec<String> = designs
        .iter()
        .map(|d| {
            let r = s.post(SIMS, &json!({"design": d}));
            assert_eq!(r.status, 202, "{}", r.text());
            id_of(&r)
        })
        .collect();
    let newest_first: Vec<String> = ids.iter().rev().cloned().collect();

    // Past 200: a full page with a cursor and a link, then the rest.
    let first = s.get(&format!("{SIMS}?limit=200"));
    assert_eq!(first.status, 200, "{}", first.text());
    let first = first.json();
    assert_eq!(first["jobs"].as_array().map(Vec::len), Some(200));
    let next = first["links"]["next"]
        .as_str()
        .expect("a next page")
        .to_string();
    assert!(next.contains(&format!(
        "cursor={}",
        first["next_cursor"].as_str().unwrap_or("none")
    )));
    let second = s.get(&next).json();
    assert_eq!(second["next_cursor"], Value::Null, "{second}");
    assert_eq!(second["links"]["next"], Value::Null);
    let mut paged = strings(&first["jobs"], "id");
    paged.extend(strings(&second["jobs"], "id"));
    assert_eq!(paged, newest_first, "every job once, newest first");

    // By name (decoded from the query), with pages that keep the filter.
    let b: Vec<String> = (0..210)
        .rev()
        .filter(|n| n % 3 == 0)
        .map(|n| ids[n].clone())
        .collect();
    let mut by_name = Vec::new();
    let mut page = s
        .get(&format!("{SIMS}?design_name=Lane%20B&limit=30"))
        .json();
    loop {
        assert!(
            page["jobs"]
                .as_array()
                .is_some_and(|j| j.iter().all(|j| j["design_name"] == "Lane B"))
        );
        by_name.extend(strings(&page["jobs"], "id"));
        match page["links"]["next"].as_str() {
            Some(next) => {
                assert!(next.contains("design_name=Lane%20B"), "{next}");
                page = s.get(next).json();
            }
            None => break,
        }
    }
    assert_eq!(by_name, b);
    assert_eq!(
        s.get(&format!("{SIMS}?design_name=Lane+B&limit=200"))
            .json()["jobs"]
            .as_array()
            .map(Vec::len),
        Some(70),
        "a + in a query is a space"
    );

    // By the design's hash, which every job gives as design_sha256 and a
    // check's result (and report) as the design's SHA-256, in either case
    // of hex.
    let hash = design_hash(&designs[7]);
    assert_eq!(
        s.get(&format!("{SIMS}/{}", ids[7])).json()["design_sha256"],
        json!(hash)
    );
    let check = s.post("/api/v1/checks?wait=600", &json!({"design": designs[7]}));
    assert_eq!(check.json()["status"], "done", "{}", check.text());
    let result = &check.json()["result"];
    assert_eq!(result["design"]["sha256"], json!(hash));
    assert_eq!(result["design_sha256"]["submitted"], json!(hash));
    let checks = s
        .get(&format!("/api/v1/checks?design_sha256={hash}"))
        .json();
    assert_eq!(strings(&checks["jobs"], "id"), [id_of(&check)]);
    for h in [hash.clone(), hash.to_uppercase()] {
        let found = s.get(&format!("{SIMS}?design_sha256={h}")).json();
        assert_eq!(strings(&found["jobs"], "id"), [ids[7].clone()], "{h}");
    }
    assert_eq!(
        s.get(&format!("{SIMS}?design_sha256={hash}&design_name=Lane%20B"))
            .json()["jobs"],
        json!([]),
        "job 7 is Lane A"
    );

    // By time: since inclusive, until exclusive, in ms or RFC 3339.
    let all = s.get(&format!("{SIMS}?limit=200")).json();
    let created = |j: &Value| j["created_unix_ms"].as_i64().unwrap_or(-1);
    let t = created(&all["jobs"][100]);
    let since = s.get(&format!("{SIMS}?since={t}&limit=200")).json();
    let until_iso = slidecheck::time::rfc3339(t.div_euclid(1000));
    let until = s.get(&format!("{SIMS}?until={until_iso}&limit=200")).json();
    let since_jobs = since["jobs"].as_array().cloned().unwrap_or_default();
    assert!(!since_jobs.is_empty() && since_jobs.iter().all(|j| created(j) >= t));
    let whole_s = t.div_euclid(1000) * 1000;
    assert!(
        until["jobs"]
            .as_array()
            .is_some_and(|j| j.iter().all(|j| created(j) < whole_s))
    );
    let until_ms = s.get(&format!("{SIMS}?until={t}&limit=200")).json();
    assert_eq!(
        since_jobs.len() + until_ms["jobs"].as_array().map_or(0, Vec::len),
        210,
        "since and until split the list"
    );

    // Bad filters: a 400 naming the parameter and the reason.
    for (q, names) in [
        ("design_sha256=abc", "design_sha256 must be a SHA-256"),
        ("cursor=12345", "cursor"),
        ("since=yesterday", "since must be"),
        ("until=2026-02-30T00:00:00Z", "month 2 of 2026 has 28"),
        (
            "since=2000&until=1000",
            "since (2000 ms) must be before until",
        ),
        ("design_name=", "design_name must be"),
    ] {
        let r = s.get(&format!("{SIMS}?{q}"));
        assert_eq!(r.status, 400, "{q}: {}", r.text());
        assert!(r.text().contains(names), "{q}: {}", r.text());
    }
}
