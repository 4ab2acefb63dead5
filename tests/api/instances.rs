//! Several instances on one PostgreSQL database (docs/scaling.md): they
//! share the jobs, `?wait` hears ends made by the other, a cancel reaches the
//! instance running the job, and with instances killed by SIGKILL mid-run
//! every accepted job completes exactly once. PostgreSQL only: without
//! `SLIDECHECK_TEST_POSTGRES` each test says why it is skipped.

use crate::harness::{Binary, Server, database_for, id_of, poll_job, postgres_admin};
use crate::http;
use crate::support::example_json;
use serde_json::{Value, json};
use std::collections::{BTreeMap, HashSet};
use std::net::SocketAddr;
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// False (after saying why) when no PostgreSQL server is given.
fn on_postgres() -> bool {
    let on = postgres_admin().is_some();
    if !on {
        eprintln!(
            "skipped: several instances need PostgreSQL; set SLIDECHECK_TEST_POSTGRES \
             (bash .ci/postgres cargo test --release --test api)"
        );
    }
    on
}

/// A second data directory naming the database of `first`: another
/// instance on the same database.
fn beside(first: &Path) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let url = database_for(first).unwrap_or_else(|| panic!("no database"));
    std::fs::write(dir.path().join("postgres-url"), url).unwrap_or_else(|e| panic!("{e}"));
    dir
}

fn connect(dir: &Path) -> postgres::Client {
    let url = database_for(dir).unwrap_or_else(|| panic!("no database"));
    postgres::Client::connect(&url, postgres::NoTls).unwrap_or_else(|e| panic!("connect: {e}"))
}

#[test]
fn two_instances_share_jobs_waits_and_cancels() {
    if !on_postgres() {
        return;
    }
    let a = Server::start(|_| {});
    let b_dir = beside(a.dir.path());
    let b = Server::start_in(b_dir, |_| {});
    // A long check accepted by A, run by either: B sees it, and B's cancel
    // stops it wherever it runs.
    let long = a.post("/api/v1/checks", &crate::harness::slow_check(7));
    assert_eq!(long.status, 202, "{}", long.text());
    let path = format!("/api/v1/checks/{}", id_of(&long));
    let doc = poll_job(b.addr, &path, crate::harness::EVENTUALLY, |s| {
        s == "running"
    });
    assert_eq!(doc["status"], "running", "{doc}");
    let t0 = Instant::now();
    let r = b.send("DELETE", &path, &[], None);
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.json()["status"], "cancelled");
    // No worker still runs it: both instances go idle within the
    // notice's delay.
    let idle = |s: &Server| s.get("/healthz").json()["workers_busy"] == 0;
    while !(idle(&a) && idle(&b)) && t0.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(idle(&a) && idle(&b), "the cancelled check still runs");
    // A job submitted to B is answered to a `?wait` on A when it ends, and
    // the same input to A is the same job (reuse across instances).
    let body = json!({"design": example_json("family-short"), "options": {"dt_s": 0.0002}});
    let queued = b.post("/api/v1/simulations", &body);
    assert_eq!(queued.status, 202);
    let id = id_of(&queued);
    let waited = a.get(&format!("/api/v1/simulations/{id}?wait=600"));
    assert_eq!(waited.json()["status"], "done", "{}", waited.text());
    let again = a.post("/api/v1/simulations", &body);
    assert_eq!(
        (id_of(&again), again.json()["reused"].clone()),
        (id, json!(true))
    );
    // Each lists every job; /healthz counts the shared queue.
    let listed = |s: &Server| s.get("/api/v1/simulations").json()["jobs"].clone();
    assert_eq!(listed(&a), listed(&b));
    assert_eq!(b.get("/healthz").json()["queue_depth"], 0);
}

/// A small simulation (tens of ms), distinct by `n`.
fn small(n: u32) -> Value {
    json!({"design": example_json("family-tube"),
           "options": {"dt_s": 0.0003, "start_speed_mps": 1.0 + f64::from(n) * 1e-3}})
}

/// Counts of the jobs by status, from the database.
fn statuses(c: &mut postgres::Client) -> BTreeMap<String, i64> {
    c.query("SELECT status, COUNT(*) FROM jobs GROUP BY status", &[])
        .unwrap_or_else(|e| panic!("{e}"))
        .iter()
        .map(|r| (r.get(0), r.get(1)))
        .collect()
}

const JOBS: u32 = 500;

#[test]
fn five_hundred_jobs_on_two_instances_one_killed_twice_each_complete_exactly_once() {
    if !on_postgres() {
        return;
    }
    let dirs = [
        tempfile::tempdir().unwrap_or_else(|e| panic!("{e}")),
        tempfile::tempdir().unwrap_or_else(|e| panic!("{e}")),
    ];
    let url = database_for(dirs[0].path()).unwrap_or_else(|| panic!("no database"));
    std::fs::write(dirs[1].path().join("postgres-url"), &url).unwrap_or_else(|e| panic!("{e}"));
    let args = [
        "--workers",
        "2",
        "--queue-capacity",
        "1000",
        "--queue-share",
        "1",
    ];
    let start = |i: usize| Binary::start(dirs[i].path(), &args);
    let mut bins = [start(0), start(1)];
    let addrs: Arc<Mutex<[SocketAddr; 2]>> = Arc::new(Mutex::new([bins[0].addr, bins[1].addr]));

    // Two clients submit across both instances; a refused connection (an
    // instance being killed) is sent to the other. Only 202s count.
    let accepted: Arc<Mutex<Vec<String>>> = Arc::new(Mutex::new(Vec::new()));
    let clients: Vec<_> = (0..2u32)
        .map(|c| {
            let (addrs, accepted) = (addrs.clone(), accepted.clone());
            std::thread::spawn(move || {
                for n in (c..JOBS).step_by(2) {
                    let body = small(n);
                    let mut to = (n % 2) as usize;
                    let t0 = Instant::now();
                    loop {
                        let addr = addrs.lock().map_or_else(|p| p.into_inner()[to], |a| a[to]);
                        match http::post_json(addr, "/api/v1/simulations", &body) {
                            Ok(r) if r.status == 202 || r.status == 200 => {
                                let mut acc = accepted.lock().unwrap_or_else(|p| p.into_inner());
                                acc.push(id_of(&r));
                                break;
                            }
                            Ok(r) => panic!("job {n}: {} {}", r.status, r.text()),
                            Err(_) if t0.elapsed() < Duration::from_secs(60) => {
                                to = 1 - to;
                                std::thread::sleep(Duration::from_millis(20));
                            }
                            Err(e) => panic!("job {n}: {e}"),
                        }
                    }
                }
            })
        })
        .collect();

    // Kill the first instance twice while jobs run, restarting it each time.
    let mut c = connect(dirs[0].path());
    let mut kills = Vec::new();
    let t0 = Instant::now();
    for (victim, after_done) in [(0usize, 60i64), (0, 200)] {
        loop {
            let s = statuses(&mut c);
            let (done, running) = (
                s.get("done").copied().unwrap_or(0),
                s.get("running").copied().unwrap_or(0),
            );
            if done >= after_done && running >= 2 {
                kills.push((victim, done, running));
                break;
            }
            assert!(t0.elapsed() < crate::harness::EVENTUALLY, "stuck: {s:?}");
            std::thread::sleep(Duration::from_millis(10));
        }
        let dead = std::mem::replace(&mut bins[victim], start(victim));
        dead.kill9();
        // The new one is already up; its address replaces the dead one's.
        if let Ok(mut a) = addrs.lock() {
            a[victim] = bins[victim].addr;
        }
    }
    for t in clients {
        t.join().unwrap_or_else(|_| panic!("a client panicked"));
    }
    let accepted = accepted
        .lock()
        .map_or_else(|p| p.into_inner().clone(), |a| a.clone());

    // Every job ends; nothing is left queued or running.
    loop {
        let s = statuses(&mut c);
        if s.keys().all(|k| k == "done") {
            break;
        }
        assert!(
            t0.elapsed() < crate::harness::EVENTUALLY,
            "not all done: {s:?}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let s = statuses(&mut c);
    let wall = t0.elapsed();
    // Every accepted job is there, done, with one result; the database
    // holds no job for an input twice (an answer lost with a killed
    // instance was asked again and reused).
    let distinct: HashSet<&String> = accepted.iter().collect();
    assert_eq!(distinct.len(), JOBS as usize, "one id per input");
    let ids: Vec<&str> = accepted.iter().map(String::as_str).collect();
    let row = c
        .query_one(
            "SELECT COUNT(*) FILTER (WHERE j.status = 'done'), \
                    COUNT(r.job_id), \
                    COUNT(*) FILTER (WHERE j.attempts > 1), \
                    COALESCE(MAX(j.attempts), 0), \
                    (SELECT COUNT(*) FROM jobs), \
                    (SELECT COUNT(*) FROM results), \
                    (SELECT COUNT(DISTINCT content_hash) FROM jobs) \
             FROM jobs j LEFT JOIN results r ON r.job_id = j.id WHERE j.id = ANY($1)",
            &[&ids],
        )
        .unwrap_or_else(|e| panic!("{e}"));
    let n = |i: usize| row.get::<_, i64>(i);
    let (done, with_result, rerun, max_attempts, jobs, results, hashes) =
        (n(0), n(1), n(2), n(3), n(4), n(5), n(6));
    eprintln!(
        "{JOBS} jobs on two instances, killed at {kills:?} (victim, done, running): \
         {done} done, {with_result} with a result, {rerun} run again after a kill \
         (at most {max_attempts} attempts), {jobs} jobs and {results} results stored, \
         {:.1} s; {s:?}",
        wall.as_secs_f64()
    );
    assert_eq!(done, i64::from(JOBS), "none lost");
    assert_eq!(with_result, i64::from(JOBS), "each with its result");
    assert_eq!((jobs, results, hashes), (done, done, done), "none twice");
    assert!(
        rerun >= 2,
        "the kills stopped jobs mid-run, which another finished: {rerun}"
    );
    // Each result is the one its input gives: a sample asked through both.
    for id in accepted.iter().step_by(97) {
        let path = format!("/api/v1/simulations/{id}");
        let one = http::get(bins[0].addr, &path).unwrap_or_else(|e| panic!("{e}"));
        let two = http::get(bins[1].addr, &path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(one.json()["result"], two.json()["result"]);
        assert_eq!(one.json()["result"]["summary"]["outcome"], "exited");
    }
}

#[test]
fn an_unreachable_database_is_refused_at_start_with_a_clear_message() {
    // No server listens on port 1; the password is never printed.
    let out = crate::support::command(&[
        "serve",
        "--addr",
        "127.0.0.1:0",
        "--database",
        "postgres://slide:s3cret@127.0.0.1:1/slides",
    ])
    .output()
    .unwrap_or_else(|e| panic!("{e}"));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("cannot connect to the database slide@127.0.0.1:1/slides"),
        "{err}"
    );
    assert!(!err.contains("s3cret"), "{err}");
}

#[test]
fn compose_yaml_starts_postgres_and_two_instances_on_it() {
    // No Docker engine here: the file is parsed and its shape checked.
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/compose.yaml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut doc: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(&text).unwrap_or_else(|e| panic!("compose.yaml: {e}"));
    doc.apply_merge()
        .unwrap_or_else(|e| panic!("merge keys: {e}"));
    let services = &doc["services"];
    let image = services["postgres"]["image"].as_str().unwrap_or_default();
    assert!(image.starts_with("postgres:15"), "{image}");
    let db = |s: &str| {
        services[s]["environment"]["DATABASE_URL"]
            .as_str()
            .map(String::from)
    };
    let url = db("slidecheck-a").unwrap_or_else(|| panic!("no DATABASE_URL"));
    assert_eq!(
        db("slidecheck-b").as_deref(),
        Some(url.as_str()),
        "one database"
    );
    assert!(
        url.starts_with("postgres://") && url.contains("@postgres:5432/"),
        "{url}"
    );
    for s in ["slidecheck-a", "slidecheck-b"] {
        assert_eq!(
            services[s]["build"].as_str(),
            Some("."),
            "{s} built from the Dockerfile"
        );
        assert_eq!(services[s]["command"][0].as_str(), Some("serve"), "{s}");
        assert_eq!(
            services[s]["depends_on"]["postgres"]["condition"].as_str(),
            Some("service_healthy"),
            "{s}"
        );
    }
    let ports: Vec<&str> = ["slidecheck-a", "slidecheck-b"]
        .iter()
        .filter_map(|s| services[*s]["ports"][0].as_str())
        .collect();
    assert_eq!(ports, ["8081:8080", "8082:8080"]);
}

#[test]
fn keys_made_on_the_command_line_reach_every_instance() {
    if !on_postgres() {
        return;
    }
    let a = Server::start(|_| {});
    let b = Server::start_in(beside(a.dir.path()), |_| {});
    let url = database_for(a.dir.path()).unwrap_or_else(|| panic!("no database"));
    let keys = |args: &[&str]| {
        let out =
            crate::support::command(&[&["keys"], args, &["--database", url.as_str()]].concat())
                .output()
                .unwrap_or_else(|e| panic!("{e}"));
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).trim().to_string()
    };
    let key = keys(&["create", "--name", "pipeline"]);
    assert!(key.starts_with("sck_"), "{key}");
    assert!(keys(&["list"]).contains("pipeline"));
    // Keys mode on both at once; the key works on either.
    for s in [&a, &b] {
        assert_eq!(s.get("/api/v1/simulations").status, 401);
        let auth = format!("Bearer {key}");
        let r = s.send(
            "GET",
            "/api/v1/simulations",
            &[("authorization", auth.as_str())],
            None,
        );
        assert_eq!(r.status, 200, "{}", r.text());
    }
}

/// An instance whose lease on a running job is lost (another instance took
/// the job over) stops its run and says so: its log and its metrics count a
/// lost lease, not a cancelled job (before, it counted the job `cancelled`
/// although it went on and ended `done` elsewhere).
#[test]
fn an_instance_that_loses_its_lease_counts_a_lost_lease_not_a_cancel() {
    if !on_postgres() {
        return;
    }
    let a = Server::start(|c| c.workers = 1);
    let long = a.post("/api/v1/checks", &crate::harness::slow_check(23));
    assert_eq!(long.status, 202, "{}", long.text());
    let id = id_of(&long);
    let path = format!("/api/v1/checks/{id}");
    let doc = poll_job(a.addr, &path, crate::harness::EVENTUALLY, |s| {
        s == "running"
    });
    assert_eq!(doc["status"], "running", "{doc}");
    // The lease given to an instance that is gone and already run out, as
    // when this one was thought dead: this instance's heartbeat no longer
    // holds it, and the next take-over puts the job back in the queue, from
    // which it runs again to its end.
    let mut db = connect(a.dir.path());
    let n = db
        .execute(
            "UPDATE jobs SET lease_owner = 'another-instance', lease_until_ms = 0 \
             WHERE id = $1 AND status = 'running'",
            &[&id],
        )
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(n, 1);
    let done = poll_job(a.addr, &path, crate::harness::EVENTUALLY, |s| s == "done");
    assert_eq!(done["status"], "done", "{done}");
    assert_eq!(done["attempts"], 2, "{done}");
    let metrics = a.get("/metrics").text();
    let line = |name: &str| {
        metrics
            .lines()
            .find(|l| l.starts_with(name))
            .map(str::to_string)
    };
    assert_eq!(
        line("slidecheck_jobs_finished_total{kind=\"check\",status=\"cancelled\"}"),
        None,
        "{metrics}"
    );
    assert_eq!(
        line("slidecheck_leases_lost_total{kind=\"check\"}").as_deref(),
        Some("slidecheck_leases_lost_total{kind=\"check\"} 1"),
        "{metrics}"
    );
    assert_eq!(
        line("slidecheck_jobs_finished_total{kind=\"check\",status=\"done\"}").as_deref(),
        Some("slidecheck_jobs_finished_total{kind=\"check\",status=\"done\"} 1"),
        "{metrics}"
    );
}
