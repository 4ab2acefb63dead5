//! A huge comparison (a 480,000-row log against a 600 s ride) is bounded: it
//! stops at its wall-time cap, a DELETE stops its CPU at once while another
//! client's ride is served beside it, and a shutdown does not wait for it
//! past the grace. Before, one Pearson correlation per lag took minutes of
//! CPU inside one turn, asking no observer.

use crate::harness::{Binary, Server, id_of, poll_doc};
use crate::http;
use serde_json::{Value, json};
use std::time::{Duration, Instant};

const CMPS: &str = "/api/v1/comparisons";
/// Rows of the huge log (4,800 s at 100 Hz).
const ROWS: usize = 480_000;
/// The body limit the huge request needs (about 8 MB of CSV).
const BODY_BYTES: usize = 32 * 1024 * 1024;

/// A 5 km straight at -4.9°, where the adult creeps at about 4 m/s: the
/// ride lasts the whole 600 s cap (60,000 points of the 0.01 s grid).
fn long_design() -> Value {
    json!({"name": "Long run", "tube_radius_m": 0.5, "friction": 0.08,
        "start": {"position_m": [0, 0, 500], "heading_deg": 0, "slope_deg": -4.9},
        "elements": [{"type": "straight", "length_m": 5000}]})
}

/// A log of [`ROWS`] samples at 100 Hz, each row as short as the generic
/// layout allows: |G| wobbling about 1 g with a period of a few seconds.
fn huge_log() -> String {
    let mut csv = String::with_capacity(ROWS * 18);
    csv.push_str("t_s,ax_g,ay_g,az_g\n");
    let levels = ["1", "1.1", "1.2", "1.1", "1", "0.9", "0.8", "0.9"];
    for i in 0..ROWS {
        let az = levels[(i / 37 + i / 301) % levels.len()];
        csv.push_str(&format!("{}.{:02},0,0,{az}\n", i / 100, i % 100));
    }
    csv
}

/// The huge comparison, aligned by cross-correlation and calibrated (so
/// that it runs for minutes whatever the alignment costs).
fn huge_body() -> Value {
    json!({"design": long_design(), "options": {"max_time_s": 600},
        "measured": [{"csv": huge_log(), "name": "huge.csv"}],
        "comparison": {"align": "xcorr", "calibrate": ["friction"]}})
}

/// The CPU time the process `pid` has used (s): user and system, from
/// `/proc/PID/stat`.
fn cpu_s(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    // The fields after the command name (which is in parentheses).
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    // SAFETY: sysconf only reads its argument.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) }.max(1) as f64;
    // utime and stime are fields 14 and 15, 12 and 13 after the name.
    (ticks(11) + ticks(12)) / hz
}

/// Polls `path` until the job is no longer queued (or `limit` passes).
fn until_running(addr: std::net::SocketAddr, path: &str, limit: Duration) -> Value {
    poll_doc(addr, path, limit, |d| d["status"] != "queued")
}

#[test]
fn a_huge_comparison_fails_at_its_wall_time_cap_instead_of_running_on() {
    let s = Server::start(|c| {
        c.workers = 1;
        c.check_wall_time_s = 3.0;
        c.max_body_bytes = BODY_BYTES;
    });
    let t0 = Instant::now();
    let r = s.post(CMPS, &huge_body());
    assert_eq!(r.status, 202, "{}", r.text());
    let path = format!("{CMPS}/{}", id_of(&r));
    // A 3 s cap: the job must end within a minute and a half even on a
    // machine four times slower (it ends within seconds here).
    let doc = poll_doc(s.addr, &path, crate::harness::EVENTUALLY, |d| {
        !matches!(d["status"].as_str(), Some("queued" | "running"))
    });
    println!(
        "the huge comparison with a 3 s cap: {} after {:.1} s",
        doc["status"],
        t0.elapsed().as_secs_f64()
    );
    assert_eq!(doc["status"], "failed", "{doc}");
    assert_eq!(
        doc["error"]["type"], "urn:slidecheck:problem:wall-time-exceeded",
        "{doc}"
    );
}

#[test]
fn a_cancelled_huge_comparison_stops_its_cpu_and_another_clients_ride_is_served_beside_it() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let bytes = BODY_BYTES.to_string();
    let bin = Binary::start(dir.path(), &["--workers", "1", "--max-body-bytes", &bytes]);
    let pid = bin.child.id();
    let r = http::request_from(2, bin.addr, "POST", CMPS, Some(&huge_body()))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.status, 202, "{}", r.text());
    let path = format!("{CMPS}/{}", id_of(&r));
    // Running and inside its turns (its ride has reported progress).
    let doc = poll_doc(bin.addr, &path, crate::harness::EVENTUALLY, |d| {
        d["progress"].as_f64() > Some(0.0)
    });
    assert_eq!(doc["status"], "running", "{doc}");

    // Another client's small ride on the one worker: served while the
    // comparison runs (before, it waited for the whole alignment's turn).
    let ride = json!({"design": crate::support::example_json("family-short"),
        "options": {"rider": "child"}});
    let t0 = Instant::now();
    let r = http::request_from(
        3,
        bin.addr,
        "POST",
        "/api/v1/simulations?wait=600",
        Some(&ride),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let ride_s = t0.elapsed().as_secs_f64();
    assert_eq!(r.json()["status"], "done", "{}", r.text());
    let during = http::get(bin.addr, &path)
        .unwrap_or_else(|e| panic!("{e}"))
        .json();
    assert_eq!(during["status"], "running", "{during}");

    let cancelled =
        http::request(bin.addr, "DELETE", &path, &[], None).unwrap_or_else(|e| panic!("{e}"));
    let at_delete = (Instant::now(), cpu_s(pid));
    assert_eq!(cancelled.status, 200, "{}", cancelled.text());
    assert_eq!(cancelled.json()["status"], "cancelled");
    // The CPU stops: some 1 s in which the process used under 0.1 s, within
    // 30 s of the DELETE (a computation still running uses a whole core
    // then, or a quarter of one on a machine four times slower).
    let mut last = at_delete;
    let stopped = loop {
        std::thread::sleep(Duration::from_millis(1000));
        let now = (Instant::now(), cpu_s(pid));
        if now.1 - last.1 < 0.1 {
            break Some(last.0.duration_since(at_delete.0));
        }
        if now.0.duration_since(at_delete.0) > Duration::from_secs(30) {
            break None;
        }
        last = now;
    };
    println!(
        "a ride beside the huge comparison: {ride_s:.3} s; its CPU stopped growing within \
         {stopped:?} of the DELETE, {:.2} s of CPU after it",
        last.1 - at_delete.1
    );
    assert!(
        stopped.is_some(),
        "still computing 30 s after the DELETE: {:.1} s of CPU",
        cpu_s(pid) - at_delete.1
    );
    let doc = http::get(bin.addr, &path)
        .unwrap_or_else(|e| panic!("{e}"))
        .json();
    assert_eq!(doc["status"], "cancelled", "{doc}");
}

#[test]
fn a_huge_comparison_does_not_keep_the_process_past_the_shutdown_grace() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let bytes = BODY_BYTES.to_string();
    let mut bin = Binary::start(
        dir.path(),
        &[
            "--workers",
            "1",
            "--max-body-bytes",
            &bytes,
            "--shutdown-grace",
            "1",
        ],
    );
    let r = http::post_json(bin.addr, CMPS, &huge_body()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.status, 202, "{}", r.text());
    let path = format!("{CMPS}/{}", id_of(&r));
    let doc = until_running(bin.addr, &path, crate::harness::EVENTUALLY);
    assert_eq!(doc["status"], "running", "{doc}");
    let pid = i32::try_from(bin.child.id()).unwrap_or_else(|e| panic!("{e}"));
    // SAFETY: sending a signal to our own child process.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
    let start = Instant::now();
    // A 1 s grace, then the job is stopped: 30 s leaves room for a machine
    // four times slower.
    let status = loop {
        if let Some(s) = bin.child.try_wait().unwrap_or_else(|e| panic!("{e}")) {
            break Some(s);
        }
        if start.elapsed() > Duration::from_secs(30) {
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    println!(
        "exit {:.2} s after SIGTERM with a 1 s grace",
        start.elapsed().as_secs_f64()
    );
    let status = status.unwrap_or_else(|| panic!("still running 30 s after SIGTERM"));
    assert!(status.success(), "{status:?}");
}
