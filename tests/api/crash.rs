//! Crashes: `kill -9` of the real binary while jobs of both kinds are queued
//! and running, again and again; and database files left damaged or mid-write.

use crate::harness::{
    Binary, check_sample, id_of, serve_refused, slow_request, sqlite_only, strings,
};
use crate::http;
use crate::support::example_json;
use serde_json::{Value, json};
use std::collections::BTreeSet;
use std::path::Path;
use std::time::Duration;

fn get(bin: &Binary, path: &str) -> http::Response {
    http::get(bin.addr, path).unwrap_or_else(|e| panic!("GET {path}: {e}"))
}

fn post(bin: &Binary, path: &str, body: &Value) -> http::Response {
    http::post_json(bin.addr, path, body).unwrap_or_else(|e| panic!("POST {path}: {e}"))
}

/// The ids a list route gives (newest first).
fn listed(bin: &Binary, collection: &str) -> Vec<String> {
    strings(
        &get(bin, &format!("{collection}?limit=200")).json()["jobs"],
        "id",
    )
}

/// How many of `paths` are `running` now.
fn running(bin: &Binary, paths: &[String]) -> usize {
    paths
        .iter()
        .filter(|p| get(bin, p).json()["status"] == "running")
        .count()
}

#[test]
fn kill_9_again_and_again_while_jobs_run_and_wait_then_each_completes_exactly_once() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let args = ["--workers", "2"];
    let bin = Binary::start(dir.path(), &args);

    // Finished before any crash: their answers must never change.
    let sim = post(
        &bin,
        "/api/v1/simulations?wait=600",
        &json!({"design": example_json("family-tube")}),
    );
    let check = post(
        &bin,
        "/api/v1/checks?wait=600",
        &json!({"design": example_json("family-short")}),
    );
    assert_eq!((sim.status, check.status), (200, 200));
    let finished = [
        format!("/api/v1/simulations/{}", id_of(&sim)),
        format!("/api/v1/simulations/{}/series?format=csv", id_of(&sim)),
        format!("/api/v1/checks/{}", id_of(&check)),
        format!("/api/v1/checks/{}/report", id_of(&check)),
    ];
    let before: Vec<Vec<u8>> = finished.iter().map(|p| get(&bin, p).body).collect();

    // Three slow simulations and three checks: two run, four wait.
    let mut accepted = Vec::new();
    for n in 0..3 {
        let r = post(&bin, "/api/v1/simulations", &slow_request(100 + n));
        assert_eq!(r.status, 202);
        accepted.push(format!("/api/v1/simulations/{}", id_of(&r)));
        let r = post(&bin, "/api/v1/checks", &check_sample(100 + n, 400));
        assert_eq!(r.status, 202);
        accepted.push(format!("/api/v1/checks/{}", id_of(&r)));
    }

    // Kill it three times while two jobs run, restarting in between.
    let mut bin = bin;
    let mut killed_running = 0;
    let mut killed_queued = 0;
    for round in 0..3 {
        let start = std::time::Instant::now();
        while running(&bin, &accepted) < 2 && start.elapsed() < crate::harness::EVENTUALLY {
            std::thread::sleep(Duration::from_millis(20));
        }
        let states: Vec<String> = accepted
            .iter()
            .map(|p| {
                get(&bin, p).json()["status"]
                    .as_str()
                    .unwrap_or_default()
                    .to_string()
            })
            .collect();
        killed_running += states.iter().filter(|s| *s == "running").count();
        killed_queued += states.iter().filter(|s| *s == "queued").count();
        assert!(
            states.iter().any(|s| s == "running"),
            "round {round}: {states:?}"
        );
        bin.kill9();
        bin = Binary::start(dir.path(), &args);
    }
    eprintln!(
        "crash test: 3 kills, {killed_running} running and {killed_queued} queued jobs killed"
    );
    // On PostgreSQL a killed instance's jobs read `running` until their
    // lease runs out (2 s here), and the restarted instance, whose slots
    // they do not take, starts the queued ones meanwhile: fewer are seen
    // queued at the next kill.
    let queued_at_least = if crate::harness::postgres_admin().is_some() {
        1
    } else {
        3
    };
    assert!(
        killed_running >= 3 && killed_queued >= queued_at_least,
        "{killed_running} running, {killed_queued} queued"
    );

    let mut attempts = Vec::new();
    for p in &accepted {
        let doc = get(&bin, &format!("{p}?wait=600")).json();
        assert_eq!(doc["status"], "done", "{p}: {doc}");
        assert!(doc.get("result").is_some());
        attempts.push(doc["attempts"].as_i64().unwrap_or(0));
    }
    let total: i64 = attempts.iter().sum();
    eprintln!(
        "crash test: {} jobs recovered, {total} runs started",
        accepted.len()
    );
    assert!(attempts.iter().all(|&a| a >= 1));
    // Finished results are unchanged, byte for byte.
    for (p, b) in finished.iter().zip(&before) {
        assert_eq!(&get(&bin, p).body, b, "{p}");
    }
    // Exactly the accepted jobs, each once.
    let mut want: BTreeSet<String> = accepted
        .iter()
        .filter_map(|p| p.rsplit('/').next().map(String::from))
        .collect();
    want.insert(id_of(&sim));
    want.insert(id_of(&check));
    let mut got = listed(&bin, "/api/v1/simulations");
    got.extend(listed(&bin, "/api/v1/checks"));
    assert_eq!(got.len(), want.len(), "no job twice: {got:?}");
    assert_eq!(got.into_iter().collect::<BTreeSet<_>>(), want);

    // Done is final: another restart runs nothing again.
    let docs: Vec<Value> = accepted.iter().map(|p| get(&bin, p).json()).collect();
    bin.kill9();
    let bin = Binary::start(dir.path(), &args);
    std::thread::sleep(Duration::from_millis(300));
    for (p, d) in accepted.iter().zip(&docs) {
        let now = get(&bin, p).json();
        assert_eq!(now["attempts"], d["attempts"], "{p}");
        assert_eq!(now["finished_unix_ms"], d["finished_unix_ms"], "{p}");
        assert_eq!(now["result"], d["result"], "{p}");
    }
    let health = get(&bin, "/healthz").json();
    assert_eq!(health["queue_depth"], 0, "{health}");
    bin.kill9();
}

/// A data directory with a few finished jobs, its service stopped gracefully
/// (SQLite folds the WAL into the main file at the last close).
fn used_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let mut bin = Binary::start(dir.path(), &["--workers", "2"]);
    for rider in ["child", "adult", "heavy"] {
        let r = post(
            &bin,
            "/api/v1/simulations?wait=600",
            &json!({"design": example_json("family-tube"), "options": {"rider": rider}}),
        );
        assert_eq!(r.status, 200);
    }
    let pid = i32::try_from(bin.child.id()).unwrap_or_else(|e| panic!("{e}"));
    // SAFETY: a signal to our own child.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
    let _ = bin.child.wait();
    dir
}

fn db(dir: &Path) -> std::path::PathBuf {
    dir.join("slidecheck.sqlite3")
}

fn assert_refused(dir: &Path, what: &str) {
    let (code, err) = serve_refused(dir);
    assert_eq!(code, Some(3), "{what}: {err}");
    let path = db(dir).display().to_string();
    for needle in ["damaged", path.as_str(), "will not start", "restore"] {
        assert!(err.contains(needle), "{what}: {needle:?} not in {err}");
    }
}

#[test]
fn damaged_database_files_are_refused_with_a_clear_message_and_exit_3() {
    if sqlite_only(
        "damages the SQLite file; PostgreSQL's own storage is its server's \
         (damaged documents: stored.rs; an unreachable database: instances.rs)",
    ) {
        return;
    }
    // Garbage where the database was.
    let dir = used_dir();
    let mut garbage = Vec::with_capacity(64 * 1024);
    let mut x: u32 = 12345;
    for _ in 0..64 * 1024 {
        x = x.wrapping_mul(1_103_515_245).wrapping_add(12_345);
        garbage.push((x >> 16) as u8);
    }
    std::fs::write(db(dir.path()), &garbage).unwrap_or_else(|e| panic!("{e}"));
    assert_refused(dir.path(), "garbage");
    assert_eq!(
        std::fs::read(db(dir.path())).unwrap_or_default(),
        garbage,
        "a refused file is left as it was"
    );

    // Cut in half (a copy or a disk that ran out mid-write).
    let dir = used_dir();
    let len = std::fs::metadata(db(dir.path())).map_or(0, |m| m.len());
    assert!(len > 100_000, "three results make a big file: {len}");
    let f = std::fs::OpenOptions::new()
        .write(true)
        .open(db(dir.path()))
        .unwrap_or_else(|e| panic!("{e}"));
    f.set_len(len / 2).unwrap_or_else(|e| panic!("{e}"));
    drop(f);
    assert_refused(dir.path(), "truncated");

    // Cut to nothing: SQLite alone would start an empty store on it.
    let dir = used_dir();
    std::fs::write(db(dir.path()), b"").unwrap_or_else(|e| panic!("{e}"));
    assert_refused(dir.path(), "empty");

    // Pages overwritten in the middle.
    let dir = used_dir();
    let mut bytes = std::fs::read(db(dir.path())).unwrap_or_default();
    let mid = bytes.len() / 2;
    for b in &mut bytes[mid..mid + 8192] {
        *b = 0xA5;
    }
    std::fs::write(db(dir.path()), &bytes).unwrap_or_else(|e| panic!("{e}"));
    assert_refused(dir.path(), "overwritten pages");
}

#[test]
fn a_wal_torn_mid_write_is_recovered_losing_at_most_the_last_transaction() {
    if sqlite_only("tears SQLite's write-ahead log file") {
        return;
    }
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let bin = Binary::start(dir.path(), &["--workers", "1"]);
    let a = post(
        &bin,
        "/api/v1/simulations?wait=600",
        &json!({"design": example_json("family-tube"), "options": {"rider": "child"}}),
    );
    let a_doc = get(&bin, &format!("/api/v1/simulations/{}", id_of(&a))).body;
    let b = post(
        &bin,
        "/api/v1/simulations?wait=600",
        &json!({"design": example_json("family-tube"), "options": {"rider": "heavy"}}),
    );
    assert_eq!((a.status, b.status), (200, 200));
    bin.kill9();
    // The kill left the commits in the WAL; tear its last frame as a crash
    // in the middle of writing it would.
    let wal = dir.path().join("slidecheck.sqlite3-wal");
    let len = std::fs::metadata(&wal).map_or(0, |m| m.len());
    assert!(len > 8192, "kill -9 leaves a WAL: {len} bytes");
    let f = std::fs::OpenOptions::new()
        .write(true)
        .open(&wal)
        .unwrap_or_else(|e| panic!("{e}"));
    f.set_len(len - 1000).unwrap_or_else(|e| panic!("{e}"));
    drop(f);

    let bin = Binary::start(dir.path(), &["--workers", "1"]);
    assert_eq!(
        get(&bin, &format!("/api/v1/simulations/{}", id_of(&a))).body,
        a_doc,
        "an earlier result is intact"
    );
    // b's last commit (its result) may be gone: then it runs again.
    let doc = get(&bin, &format!("/api/v1/simulations/{}?wait=600", id_of(&b))).json();
    assert_eq!(doc["status"], "done", "{doc}");
    assert_eq!(get(&bin, "/healthz").status, 200);
    bin.kill9();
}
