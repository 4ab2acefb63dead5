//! Overload: a burst of thousands of concurrent submissions to the real
//! binary on loopback. Every request is answered (202 or 429 with
//! Retry-After), memory stays within a stated bound, and the service is
//! healthy afterwards.

use crate::harness::Binary;
use crate::http;
use crate::support::{example_json, text};
use serde_json::json;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::Duration;

/// Submissions in the burst, all sent before any answer is read.
const BURST: usize = 2000;
/// The stated bound on the service's peak resident memory during the burst
/// (MiB): generous; the measured peak is printed (README, "Limits").
const PEAK_RSS_BOUND_MIB: u64 = 512;

#[test]
fn a_burst_of_thousands_of_submissions_is_answered_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let bin = Binary::start(dir.path(), &["--workers", "2"]);
    let idle_kib = bin.peak_rss_kib();
    let d = example_json("family-short");
    // Open every connection and send every request first: they are all in
    // flight at once.
    let mut conns: Vec<TcpStream> = (0..BURST)
        .map(|n| {
            // A step of 0.1 ms makes each ride about 30 ms of work, so that two
            // workers drain far slower than submissions arrive and the queue
            // overflows (at the default step a ride takes 1.5 ms, and a burst
            // on a quiet host was all accepted).
            let body = json!({"design": d, "options": {"dt_s": 1e-4,
                "start_speed_mps": 1.0 + n as f64 * 1e-4}})
            .to_string();
            let head = format!(
                "POST /api/v1/simulations HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\
                 Content-Type: application/json\r\nContent-Length: {}\r\n\r\n",
                body.len()
            );
            // From 40 loopback addresses, 50 each: within the connections
            // one address may hold (--max-connections-per-addr, 64).
            let from = 10 + (n % 40) as u8;
            let mut c =
                http::connect_from(from, bin.addr).unwrap_or_else(|e| panic!("connect {n}: {e}"));
            c.set_read_timeout(Some(Duration::from_secs(120)))
                .unwrap_or_else(|e| panic!("{e}"));
            c.write_all(head.as_bytes())
                .and_then(|()| c.write_all(body.as_bytes()))
                .unwrap_or_else(|e| panic!("send {n}: {e}"));
            c
        })
        .collect();
    // Every answer the contract allows under overload: accepted, the queue
    // full (429), or, on a machine too slow to parse the burst within the
    // body timeout, the service busy (503); both refusals say when to retry.
    let (mut accepted, mut refused, mut busy) = (0, 0, 0);
    for (n, c) in conns.iter_mut().enumerate() {
        let mut raw = Vec::new();
        c.read_to_end(&mut raw)
            .unwrap_or_else(|e| panic!("answer {n}: {e}"));
        let text = text(&raw);
        let status = text.split(' ').nth(1).unwrap_or("none");
        let retry = || {
            let after = text
                .lines()
                .find_map(|l| l.strip_prefix("retry-after: "))
                .and_then(|v| v.trim().parse::<u64>().ok());
            assert!(after.is_some_and(|s| s >= 1), "{text}");
        };
        match status {
            "202" => accepted += 1,
            "429" => {
                retry();
                refused += 1;
            }
            "503" => {
                retry();
                assert!(
                    text.contains("urn:slidecheck:problem:unavailable"),
                    "{text}"
                );
                busy += 1;
            }
            other => panic!("answer {n} was {other}: {text}"),
        }
    }
    drop(conns);
    let peak_kib = bin.peak_rss_kib();
    eprintln!(
        "burst: {BURST} submissions, {accepted} accepted, {refused} refused (429), {busy} busy \
         (503); peak RSS {} MiB (idle {} MiB)",
        peak_kib / 1024,
        idle_kib / 1024
    );
    assert_eq!(accepted + refused + busy, BURST);
    assert!(
        accepted >= 1 && refused + busy >= 1,
        "the burst overflows the queue"
    );
    assert!(
        peak_kib > 0 && peak_kib / 1024 < PEAK_RSS_BOUND_MIB,
        "peak RSS {peak_kib} KiB"
    );
    // Healthy afterwards: it answers at once, the queue drains, a new job runs.
    let health = http::get(bin.addr, "/healthz").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(health.status, 200);
    let start = std::time::Instant::now();
    while http::get(bin.addr, "/healthz")
        .map(|r| r.json()["queue_depth"] != 0)
        .unwrap_or(true)
    {
        assert!(
            start.elapsed() < crate::harness::EVENTUALLY,
            "the queue does not drain"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let r = http::post_json(
        bin.addr,
        "/api/v1/simulations?wait=600",
        &json!({"design": d, "options": {"rider": "child"}}),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.json()["status"], "done");
    bin.kill9();
}
