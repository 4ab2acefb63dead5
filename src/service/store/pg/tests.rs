//! The PostgreSQL store against a real server: `SLIDECHECK_TEST_POSTGRES`
//! names an admin URL (`.ci/postgres` starts a throwaway one); each test
//! makes a database of its own there. Without it the tests say so and pass.

use super::*;
use crate::service::jobs::JobKind;
use crate::service::store::{DEFAULT_LEASE, Store, StoreLocation};
use std::time::Duration;

const ENV: &str = "SLIDECHECK_TEST_POSTGRES";

/// The kinds the check lane claims, as the service names them.
fn many_rides() -> Vec<&'static str> {
    crate::service::jobs::JobKind::of_lane(crate::service::queue::Lane::Check)
}

/// A fresh database's URL, or `None` (with the reason printed) when no
/// server is given.
fn fresh() -> Option<String> {
    let Ok(admin) = std::env::var(ENV) else {
        eprintln!("skipped: {ENV} is not set (bash .ci/postgres cargo test runs these)");
        return None;
    };
    let name = format!("u_{}", crate::hash::random_hex(6).ok()?);
    Some(create_database(&admin, &name).unwrap_or_else(|e| panic!("create {name}: {e}")))
}

fn job<'a>(id: &'a str, kind: &'a str, hash: &'a str, client: &'a str) -> NewJob<'a> {
    NewJob {
        id,
        kind: JobKind::parse(kind).unwrap_or(JobKind::UNKNOWN),
        content_hash: hash,
        input: "{\"design\":{\"name\":\"n\"}}",
        design_name: Some("n"),
        design_sha256: None,
        owner: None,
        client,
    }
}

fn new(s: &PgStore, j: &NewJob<'_>, caps: Option<Caps>) -> Result<JobRow, StoreError> {
    match s.enqueue(j, caps)? {
        Enqueued::New(row) => Ok(row),
        other => panic!("{} not stored: {other:?}", j.id),
    }
}

#[test]
fn life_cycle_keys_and_reuse() -> Result<(), StoreError> {
    let Some(url) = fresh() else { return Ok(()) };
    let s = Store::open(&StoreLocation::Postgres(url.clone()), DEFAULT_LEASE)?;
    let Store::Postgres(pg) = &s else {
        unreachable!()
    };
    life_cycle(&s, pg)?;
    damaged_document_runs_again(&s, pg)?;
    keys(&s, pg)?;
    // Retention as a DELETE, with the rows of the jobs it deletes.
    let gone = s.purge_finished_before(i64::MAX, 1)?;
    assert_eq!(gone, 2, "c done and b cancelled");
    assert_eq!(s.get("c")?, None);
    assert_eq!(s.report("c")?, None);
    assert_eq!(s.input("c")?, None);
    Ok(())
}

/// Jobs "a" and "b" (simulations) and "c" (a check) through their life:
/// the same input reused, claimed by their lanes, finished once, "b"
/// cancelled while queued; "a" and "c" end done, "b" cancelled.
fn life_cycle(s: &Store, pg: &PgStore) -> Result<(), StoreError> {
    new(pg, &job("a", "simulation", "h1", "x"), None)?;
    new(pg, &job("c", "check", "h3", "x"), None)?;
    // The same input again: the live job, never a second row.
    assert!(matches!(
        pg.enqueue(&job("a2", "simulation", "h1", "y"), None)?,
        Enqueued::Existing(j) if j.id == "a"
    ));
    assert_eq!(s.design_key("a")?.name.as_deref(), Some("n"));
    let a = pg
        .claim_next(false, &many_rides(), 1)?
        .map(|(j, client)| (j.id, client));
    assert_eq!(
        a,
        Some(("a".into(), "x".into())),
        "a ride for a ride thread"
    );
    assert_eq!(
        pg.claim_next(false, &many_rides(), 1)?,
        None,
        "only a check is left"
    );
    assert!(s.finish_done("a", "{\"r\":1}", Some("[]"), None)?);
    assert!(!s.finish_done("a", "{\"r\":2}", None, None)?, "ended once");
    assert_eq!(s.result("a")?.as_deref(), Some("{\"r\":1}"));
    assert_eq!(s.series("a")?.as_deref(), Some("[]"));
    let c = pg.claim_next(true, &many_rides(), 1)?;
    assert_eq!(c.map(|(j, _)| (j.id, j.attempts)), Some(("c".into(), 1)));
    assert!(s.finish_done("c", "{}", None, Some("<html></html>"))?);
    assert_eq!(s.report("c")?.as_deref(), Some("<html></html>"));
    assert_eq!(s.cancel("a", 0.5)?, None, "a finished job is not cancelled");
    new(pg, &job("b", "simulation", "h2", "x"), None)?;
    assert_eq!(s.cancel("b", 0.25)?, Some(JobStatus::Queued));
    assert_eq!(s.get("b")?.and_then(|j| j.progress), Some(0.25));
    assert_eq!(
        pg.claim_next(false, &many_rides(), 1)?,
        None,
        "a cancelled job is not claimed"
    );
    let counts = s.count_by_status()?;
    assert!(counts.contains(&(JobStatus::Done, 2)), "{counts:?}");
    assert!(counts.contains(&(JobStatus::Cancelled, 1)), "{counts:?}");
    Ok(())
}

/// A flipped byte in job "a"'s stored result is found, and the job is
/// queued again to run from its input.
fn damaged_document_runs_again(s: &Store, pg: &PgStore) -> Result<(), StoreError> {
    // A damaged document is found, and the job runs again from its input.
    pg.with(|c| {
        c.execute(
            "UPDATE results SET result = \
             set_byte(result, length(result) / 2, get_byte(result, length(result) / 2) # 1) \
             WHERE job_id = 'a'",
            &[],
        )
    })?;
    assert!(matches!(
        s.result("a"),
        Err(StoreError::Corrupt { what: "result", .. })
    ));
    assert!(s.requeue_damaged("a")?);
    assert_eq!(s.result("a")?, None);
    Ok(())
}

/// An API key stored, found, revoked once (a second revocation keeps the
/// first time) and listed.
fn keys(s: &Store, pg: &PgStore) -> Result<(), StoreError> {
    assert!(!s.has_keys()?);
    let row = KeyRow {
        id: "k1".into(),
        name: "ci".into(),
        role: Role::Admin,
        created_unix_ms: 5,
        revoked_unix_ms: None,
    };
    s.insert_key(&row, "hash")?;
    assert!(s.has_keys()?);
    assert_eq!(pg.key("k1")?, Some((row.clone(), "hash".into())));
    assert_eq!(
        s.revoke_key("k1", 9)?.and_then(|k| k.revoked_unix_ms),
        Some(9)
    );
    assert_eq!(
        s.revoke_key("k1", 10)?.and_then(|k| k.revoked_unix_ms),
        Some(9)
    );
    assert_eq!(s.keys()?.len(), 1);
    Ok(())
}

#[test]
fn a_job_taken_over_from_a_silent_instance_ends_once() -> Result<(), StoreError> {
    let Some(url) = fresh() else { return Ok(()) };
    let first = PgStore::open(&url, 300)?;
    let second = PgStore::open(&url, 300)?;
    new(&first, &job("j", "simulation", "h", "x"), None)?;
    assert_eq!(
        first
            .claim_next(false, &many_rides(), 1)?
            .map(|(j, _)| j.id)
            .as_deref(),
        Some("j")
    );
    assert_eq!(
        second.take_over_expired()?,
        Vec::<String>::new(),
        "lease holds"
    );
    assert_eq!(first.renew_leases()?, ["j"]);
    // The first instance goes silent past its lease: the second takes over.
    std::thread::sleep(Duration::from_millis(400));
    assert_eq!(second.take_over_expired()?, ["j"]);
    let again = second.claim_next(false, &many_rides(), 1)?;
    assert_eq!(
        again.map(|(j, _)| (j.id, j.attempts)),
        Some(("j".into(), 2))
    );
    // The first comes back: its end is refused, its lease is gone.
    assert_eq!(first.renew_leases()?, Vec::<String>::new());
    assert!(!first.finish_done("j", "{\"by\":1}", None, None)?);
    assert!(!first.fail("j", "{}")?);
    assert!(!first.requeue("j")?);
    assert!(second.finish_done("j", "{\"by\":2}", None, None)?);
    assert_eq!(
        first.document("j", Doc::Result)?.as_deref(),
        Some("{\"by\":2}")
    );
    Ok(())
}

#[test]
fn the_queue_is_fair_between_clients_and_capped() -> Result<(), StoreError> {
    let Some(url) = fresh() else { return Ok(()) };
    let s = PgStore::open(&url, 10_000)?;
    let caps = Caps {
        capacity: 4,
        share: 3,
        check_jobs: 2,
        client_checks: 1,
    };
    for (id, client) in [("a1", "a"), ("a2", "a"), ("a3", "a"), ("b1", "b")] {
        new(&s, &job(id, "simulation", id, client), Some(caps))?;
    }
    assert!(matches!(
        s.enqueue(&job("c1", "simulation", "c1", "c"), Some(caps))?,
        Enqueued::QueueFull
    ));
    let order: Vec<String> =
        std::iter::from_fn(|| s.claim_next(false, &many_rides(), 1).ok().flatten())
            .map(|(j, _)| j.id)
            .collect();
    assert_eq!(order, ["a1", "b1", "a2", "a3"]);
    // A client's checks: one at a time on this instance, the other's meanwhile.
    for (id, client) in [("ca1", "a"), ("ca2", "a"), ("cb1", "b")] {
        new(&s, &job(id, "check", id, client), None)?;
    }
    let checks: Vec<String> =
        std::iter::from_fn(|| s.claim_next(true, &many_rides(), 1).ok().flatten())
            .map(|(j, _)| j.id)
            .collect();
    assert_eq!(
        checks,
        ["cb1", "ca1"],
        "b was served longest ago; ca2 waits for ca1"
    );
    assert!(s.finish_done("ca1", "{}", None, None)?);
    assert_eq!(
        s.claim_next(true, &many_rides(), 1)?
            .map(|(j, _)| j.id)
            .as_deref(),
        Some("ca2")
    );
    new(&s, &job("a4", "simulation", "a4", "a"), Some(caps))?;
    new(&s, &job("a5", "simulation", "a5", "a"), Some(caps))?;
    new(&s, &job("a6", "simulation", "a6", "a"), Some(caps))?;
    assert!(matches!(
        s.enqueue(&job("a7", "simulation", "a7", "a"), Some(caps))?,
        Enqueued::ShareFull
    ));
    Ok(())
}

#[test]
fn a_newer_schema_is_refused_and_ends_are_heard() -> Result<(), StoreError> {
    let Some(url) = fresh() else { return Ok(()) };
    let s = PgStore::open(&url, 10_000)?;
    let mut l = s.listen()?;
    new(&s, &job("n", "simulation", "h", "x"), None)?;
    assert_eq!(s.cancel("n", 0.0)?, Some(JobStatus::Queued));
    let mut heard = Vec::new();
    for _ in 0..20 {
        heard.extend(l.next(Duration::from_millis(100))?);
        if heard.len() >= 2 {
            break;
        }
    }
    assert_eq!(
        heard,
        [
            queue::Notice::Queued {
                kind: Some("simulation".into())
            },
            queue::Notice::Ended {
                status: "cancelled".into(),
                id: "n".into()
            }
        ]
    );
    // Opening again changes nothing; a version from a newer build is refused.
    drop(PgStore::open(&url, 10_000)?);
    s.with(|c| {
        c.execute(
            "INSERT INTO schema_version (version, applied_unix_ms) VALUES (9, 0)",
            &[],
        )
    })?;
    match PgStore::open(&url, 10_000) {
        Err(e @ StoreError::TooNew { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("schema version 9")
                    && msg.contains(&format!("up to version {SCHEMA_VERSION}"))
                    && msg.contains("--database")
                    && !msg.contains("password"),
                "{msg}"
            );
        }
        Err(e) => panic!("refused for the wrong reason: {e}"),
        Ok(_) => panic!("a newer schema was opened"),
    }
    Ok(())
}

/// A database of version 2 (before inputs kept their design's hash) is
/// migrated with its inputs hashed: the design's SHA-256 as the service
/// writes it for a new job, none for a body that does not parse.
#[test]
fn old_inputs_get_their_design_hash() -> Result<(), StoreError> {
    let Some(url) = fresh() else { return Ok(()) };
    let mut c = postgres::Client::connect(&url, postgres::NoTls).map_err(db)?;
    let mut tx = c.transaction().map_err(db)?;
    tx.batch_execute(
        "CREATE TABLE schema_version (version INTEGER PRIMARY KEY, applied_unix_ms BIGINT NOT NULL)",
    )
    .map_err(db)?;
    for (i, (sql, _)) in MIGRATIONS[..2].iter().enumerate() {
        tx.batch_execute(sql).map_err(db)?;
        tx.execute(
            "INSERT INTO schema_version VALUES ($1, 0)",
            &[&(i as i32 + 1)],
        )
        .map_err(db)?;
    }
    tx.batch_execute(
        "INSERT INTO jobs (id, kind, status, content_hash, created_unix_ms) VALUES \
           ('old', 'check', 'done', 'h', 1), ('torn', 'check', 'done', 'h2', 2); \
         INSERT INTO inputs (job_id, body, design_name) VALUES \
           ('old', '{\"design\": {\"points\": [[0, 0, 3]], \"name\": \"Old\"}}', 'Old'), \
           ('torn', '{\"design\": {\"na', NULL);",
    )
    .map_err(db)?;
    tx.commit().map_err(db)?;
    drop(c);
    let s = PgStore::open(&url, 10_000)?;
    let old = s.design_key("old")?;
    assert_eq!(old.name.as_deref(), Some("Old"));
    assert_eq!(
        old.sha256,
        Some(crate::hash::sha256_hex(
            br#"{"name":"Old","points":[[0,0,3]]}"#
        ))
    );
    assert_eq!(s.design_key("torn")?.sha256, None);
    Ok(())
}

#[test]
fn urls_get_another_database_name() {
    assert_eq!(
        with_dbname("postgres://u:p@h:5/postgres", "t_1"),
        "postgres://u:p@h:5/t_1"
    );
    assert_eq!(
        with_dbname("postgres://u@h/x?sslmode=disable", "t_2"),
        "postgres://u@h/t_2?sslmode=disable"
    );
    assert_eq!(with_dbname("postgres://h", "t"), "postgres://h/t");
    let cfg: postgres::Config = "postgres://u:secret@h:7/d".parse().unwrap_or_default();
    assert_eq!(describe(&cfg), "u@h:7/d");
}
