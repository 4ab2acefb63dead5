//! Backpressure, the per-job caps, graceful shutdown, and `kill -9` then
//! restart on the same data directory.

use crate::harness::{Binary, Server, id_of, poll_until, slow_request};
use crate::http;
use crate::support::{assert_refused, example_json, slidecheck};
use serde_json::json;
use std::time::Duration;

#[test]
fn a_full_queue_answers_429_with_retry_after() {
    // One worker and two places: at most three slow jobs are accepted.
    let s = Server::start(|c| {
        c.workers = 1;
        c.queue_capacity = 2;
    });
    let answers: Vec<_> = (0..5)
        .map(|n| s.post("/api/v1/simulations", &slow_request(n)))
        .collect();
    let accepted: Vec<String> = answers
        .iter()
        .filter(|r| r.status == 202)
        .map(id_of)
        .collect();
    let refused: Vec<_> = answers.iter().filter(|r| r.status == 429).collect();
    assert!(accepted.len() <= 3, "{}", accepted.len());
    assert_eq!(accepted.len() + refused.len(), 5, "only 202 or 429");
    let r = refused.first().unwrap_or_else(|| panic!("no 429"));
    assert_eq!(r.header("content-type"), Some("application/problem+json"));
    assert!(
        r.header("retry-after")
            .and_then(|v| v.parse::<u64>().ok())
            .is_some_and(|s| s >= 1)
    );
    assert_eq!(r.json()["type"], "urn:slidecheck:problem:queue-full");
    assert!(
        r.json()["detail"]
            .as_str()
            .is_some_and(|d| d.contains("queue_capacity")),
        "the limit names itself"
    );
    for id in &accepted {
        s.send("DELETE", &format!("/api/v1/simulations/{id}"), &[], None);
    }
    // Places free again once the queue drains.
    let ok = s.post(
        "/api/v1/simulations?wait=600",
        &json!({"design": example_json("family-tube")}),
    );
    assert_eq!(ok.status, 200, "{}", ok.text());
}

#[test]
fn bodies_over_the_limit_are_413() {
    let s = Server::start(|c| c.max_body_bytes = 64 * 1024);
    let mut d = example_json("family-tube");
    d["description"] = json!("x".repeat(70 * 1024));
    let big = json!({"design": d}).to_string();
    let r = s.send(
        "POST",
        "/api/v1/simulations",
        &[("Content-Type", "application/json")],
        Some(big.as_bytes()),
    );
    assert_eq!(r.status, 413, "{}", r.text());
    assert_eq!(r.json()["type"], "urn:slidecheck:problem:payload-too-large");
    assert!(
        r.json()["detail"]
            .as_str()
            .is_some_and(|d| d.contains("65536") && d.contains("max_body_bytes"))
    );
    // Just under the limit is fine.
    let small = json!({"design": example_json("family-tube")}).to_string();
    let r = s.send(
        "POST",
        "/api/v1/geometry",
        &[("Content-Type", "application/json")],
        Some(small.as_bytes()),
    );
    assert_eq!(r.status, 200);
}

#[test]
fn the_wall_time_cap_fails_a_job_that_runs_too_long() {
    let s = Server::start(|c| c.job_wall_time_s = 0.05);
    let r = s.post("/api/v1/simulations?wait=600", &slow_request(0));
    assert_eq!(r.status, 200, "{}", r.text());
    let doc = r.json();
    assert_eq!(doc["status"], "failed");
    assert_eq!(
        doc["error"]["type"],
        "urn:slidecheck:problem:wall-time-exceeded"
    );
    assert!(doc.get("result").is_none());
}

#[test]
fn shutdown_requeues_running_jobs_and_a_restart_finishes_them() {
    let now_ms = || {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_millis() as i64)
    };
    // The stop must reach the ride while it runs (about 1.5 s). On a loaded
    // machine the ride may end first, before the stop even began; that
    // round proves nothing and is made again with new jobs.
    for round in 0..3u32 {
        let s = Server::start(|c| {
            c.workers = 1;
            c.shutdown_grace_s = 0.0;
        });
        let a = id_of(&s.post("/api/v1/simulations", &slow_request(7 + 2 * round)));
        let b = id_of(&s.post("/api/v1/simulations", &slow_request(8 + 2 * round)));
        let st = poll_until(s.addr, &a, crate::harness::EVENTUALLY, |st| st != "queued");
        assert_eq!(st["status"], "running");
        let stop_ms = now_ms();
        let dir = s.stop();

        let s = Server::start_in(dir, |c| c.workers = 2);
        for id in [&a, &b] {
            let doc = s.get(&format!("/api/v1/simulations/{id}?wait=600")).json();
            assert_eq!(doc["status"], "done", "{doc}");
        }
        let doc = s.get(&format!("/api/v1/simulations/{a}")).json();
        let finished_ms = doc["finished_unix_ms"].as_i64().unwrap_or(i64::MAX);
        if doc["attempts"] == 1 && finished_ms < stop_ms {
            eprintln!(
                "round {round}: the ride ended {} ms before the stop began; again",
                stop_ms - finished_ms
            );
            continue;
        }
        assert_eq!(
            doc["attempts"],
            2,
            "stopped once, run again (the stop began {} ms after the first start): {}",
            stop_ms - doc["started_unix_ms"].as_i64().unwrap_or(0),
            doc["status"]
        );
        return;
    }
    panic!("in 3 rounds the ride always ended before the stop began");
}

#[test]
fn after_kill_9_results_are_unchanged_and_unfinished_jobs_run_again() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let bin = Binary::start(dir.path(), &["--workers", "1"]);
    let done = http::post_json(
        bin.addr,
        "/api/v1/simulations?wait=600",
        &json!({"design": example_json("family-tube")}),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(done.status, 200);
    let id = id_of(&done);
    let doc_path = format!("/api/v1/simulations/{id}");
    let series_path = format!("{doc_path}/series?format=csv");
    let before = http::get(bin.addr, &doc_path).unwrap_or_else(|e| panic!("{e}"));
    let series_before = http::get(bin.addr, &series_path).unwrap_or_else(|e| panic!("{e}"));
    let slow: Vec<String> = (20..23)
        .map(|n| {
            let r = http::post_json(bin.addr, "/api/v1/simulations", &slow_request(n))
                .unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(r.status, 202);
            id_of(&r)
        })
        .collect();
    let st = poll_until(bin.addr, &slow[0], crate::harness::EVENTUALLY, |s| {
        s != "queued"
    });
    assert_eq!(st["status"], "running");
    bin.kill9();

    let bin = Binary::start(dir.path(), &["--workers", "2"]);
    let after = http::get(bin.addr, &doc_path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(after.status, 200);
    assert_eq!(after.body, before.body, "the stored result, byte for byte");
    let series_after = http::get(bin.addr, &series_path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(series_after.body, series_before.body);
    let mut attempts = Vec::new();
    for id in &slow {
        let r = http::get(bin.addr, &format!("/api/v1/simulations/{id}?wait=600"))
            .unwrap_or_else(|e| panic!("{e}"));
        let doc = r.json();
        assert_eq!(doc["status"], "done", "{doc}");
        assert_eq!(doc["result"]["summary"]["outcome"], "exited");
        attempts.push(doc["attempts"].as_i64().unwrap_or(0));
    }
    // One worker: the job running at the kill (the first, unless it had
    // just ended and the next begun) ran again; the others ran once.
    assert_eq!(
        (
            attempts.iter().filter(|a| **a == 2).count(),
            attempts.iter().filter(|a| **a == 1).count()
        ),
        (1, 2),
        "attempts {attempts:?}"
    );
    bin.kill9();
}

#[test]
fn sigterm_stops_the_binary_gracefully_and_the_stopped_job_runs_again() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let mut bin = Binary::start(dir.path(), &["--workers", "1", "--shutdown-grace", "0"]);
    // Two jobs on one worker: whichever runs at the signal is stopped.
    let ids: Vec<String> = [60, 61]
        .into_iter()
        .map(|n| {
            id_of(
                &http::post_json(bin.addr, "/api/v1/simulations", &slow_request(n))
                    .unwrap_or_else(|e| panic!("{e}")),
            )
        })
        .collect();
    let st = poll_until(bin.addr, &ids[0], crate::harness::EVENTUALLY, |s| {
        s != "queued"
    });
    assert_eq!(st["status"], "running");
    let pid = i32::try_from(bin.child.id()).unwrap_or_else(|e| panic!("{e}"));
    // SAFETY: sending a signal to our own child process.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(s) = bin.child.try_wait().unwrap_or_else(|e| panic!("{e}")) {
            break s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "no exit after SIGTERM"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(status.success(), "{status:?}");
    drop(bin);

    let bin = Binary::start(dir.path(), &["--workers", "1"]);
    let attempts: Vec<i64> = ids
        .iter()
        .map(|id| {
            let doc = http::get(bin.addr, &format!("/api/v1/simulations/{id}?wait=600"))
                .unwrap_or_else(|e| panic!("{e}"))
                .json();
            assert_eq!(doc["status"], "done", "{doc}");
            doc["attempts"].as_i64().unwrap_or(0)
        })
        .collect();
    // The one running at the signal was put back and ran again.
    let mut sorted = attempts.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, [1, 2], "attempts {attempts:?}");
}

#[test]
fn serve_refuses_settings_that_cannot_work() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let data = dir
        .path()
        .to_str()
        .unwrap_or_else(|| panic!("a UTF-8 path"));
    let out = slidecheck(&[
        "serve",
        "--addr",
        "127.0.0.1:0",
        "--job-wall-time=-1",
        "--data",
        data,
    ]);
    assert_refused(&out, "job_wall_time_s");
    let out = slidecheck(&["serve", "--addr", "not-an-address", "--data", data]);
    assert_refused(&out, "not-an-address");
}
