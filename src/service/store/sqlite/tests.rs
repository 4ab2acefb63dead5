//! The store against a real SQLite file: life cycle, restart, cancel.

use super::*;
use crate::service::jobs::JobKind;

/// A job of `kind` with an empty input, owned by nobody.
fn bare<'a>(id: &'a str, kind: JobKind, hash: &'a str) -> NewJob<'a> {
    NewJob {
        id,
        kind,
        content_hash: hash,
        input: "{}",
        design_name: None,
        design_sha256: None,
        owner: None,
        client: "",
    }
}

#[test]
fn life_cycle_and_recovery() -> Result<(), StoreError> {
    let dir = tempfile::tempdir().map_err(|source| StoreError::Dir {
        path: PathBuf::new(),
        source,
    })?;
    let s = SqliteStore::open(dir.path())?;
    s.insert(&bare("a", JobKind::SIMULATION, "h1"))?;
    s.insert(&bare("b", JobKind::SIMULATION, "h2"))?;
    assert!(s.mark_running("a")?);
    assert!(!s.mark_running("a")?, "already running");
    assert!(s.finish_done("a", "{\"r\":1}", Some("[]"), None)?);
    assert_eq!(s.document("a", Doc::Result)?.as_deref(), Some("{\"r\":1}"));
    assert_eq!(s.document("a", Doc::Report)?, None);
    s.insert(&bare("c", JobKind::CHECK, "h3"))?;
    assert!(s.mark_running("c")?);
    assert!(s.finish_done("c", "{}", None, Some("<html></html>"))?);
    assert_eq!(
        s.document("c", Doc::Report)?.as_deref(),
        Some("<html></html>")
    );
    assert_eq!(s.document("c", Doc::Series)?, None);
    assert_eq!(s.cancel("a", 0.5)?, None, "a finished job is not cancelled");
    assert!(s.mark_running("b")?);
    drop(s);
    // A new process finds b unfinished and a still done.
    let s = SqliteStore::open(dir.path())?;
    let again = s.recover_unfinished()?;
    assert_eq!(again.len(), 1);
    assert_eq!(again[0].id, "b");
    assert_eq!(again[0].status, JobStatus::Queued);
    assert_eq!(again[0].attempts, 1);
    assert_eq!(
        s.find_reusable("simulation", "h1")?.map(|j| j.id),
        Some("a".into())
    );
    assert_eq!(s.cancel("b", 0.25)?, Some(JobStatus::Queued));
    assert!(!s.mark_running("b")?, "a cancelled job does not start");
    assert_eq!(s.get("a")?.and_then(|j| j.progress), None);
    let counts = s.count_by_status()?;
    assert!(counts.contains(&(JobStatus::Done, 2)));
    assert!(counts.contains(&(JobStatus::Cancelled, 1)));
    drop(s);
    // The progress reached is kept across a restart.
    let s = SqliteStore::open(dir.path())?;
    assert_eq!(s.get("b")?.and_then(|j| j.progress), Some(0.25));
    Ok(())
}

/// The schema as slidecheck wrote it before migrations were versioned
/// (version 2: `user_version` 2, no `progress` column).
const SCHEMA_V2: &str = "
CREATE TABLE jobs (id TEXT PRIMARY KEY, kind TEXT NOT NULL, status TEXT NOT NULL,
    content_hash TEXT NOT NULL, created_unix_ms INTEGER NOT NULL, started_unix_ms INTEGER,
    finished_unix_ms INTEGER, attempts INTEGER NOT NULL DEFAULT 0, error_json TEXT);
CREATE INDEX jobs_by_hash ON jobs (kind, content_hash);
CREATE INDEX jobs_by_created ON jobs (kind, created_unix_ms);
CREATE INDEX jobs_by_status ON jobs (status);
CREATE INDEX jobs_by_finished ON jobs (finished_unix_ms);
CREATE TABLE inputs (job_id TEXT PRIMARY KEY REFERENCES jobs (id), body TEXT NOT NULL);
CREATE TABLE results (job_id TEXT PRIMARY KEY REFERENCES jobs (id), result TEXT NOT NULL, series TEXT);
CREATE TABLE reports (job_id TEXT PRIMARY KEY REFERENCES jobs (id), html TEXT NOT NULL);
INSERT INTO jobs (id, kind, status, content_hash, created_unix_ms, finished_unix_ms)
    VALUES ('old', 'simulation', 'done', 'h', 1, 2);
INSERT INTO inputs VALUES ('old', '{\"design\": {\"name\": \"Old\"}}');
INSERT INTO results VALUES ('old', '{\"r\":1}', '[1,2]');
INSERT INTO reports VALUES ('old', '<p>old</p>');
INSERT INTO jobs (id, kind, status, content_hash, created_unix_ms, finished_unix_ms)
    VALUES ('torn', 'simulation', 'done', 'h', 1, 2);
INSERT INTO inputs VALUES ('torn', '{\"design\": {\"na');
INSERT INTO results VALUES ('torn', '{\"r\":', NULL);
PRAGMA user_version = 2;
";

#[test]
fn older_schemas_are_migrated_and_newer_ones_refused() -> Result<(), StoreError> {
    let dir = tempfile::tempdir().map_err(|source| StoreError::Dir {
        path: PathBuf::new(),
        source,
    })?;
    let file = dir.path().join("slidecheck.sqlite3");
    Connection::open(&file)
        .and_then(|c| c.execute_batch(SCHEMA_V2))
        .map_err(db)?;
    let s = SqliteStore::open(dir.path())?;
    // Its job is kept, every document of it packed and checked (no row is
    // left plain), its input given its checksum and design name.
    assert_eq!(
        s.document("old", Doc::Result)?.as_deref(),
        Some("{\"r\":1}")
    );
    assert_eq!(s.document("old", Doc::Series)?.as_deref(), Some("[1,2]"));
    assert_eq!(
        s.document("old", Doc::Report)?.as_deref(),
        Some("<p>old</p>")
    );
    assert_eq!(
        s.input("old")?.as_deref(),
        Some("{\"design\": {\"name\": \"Old\"}}")
    );
    assert_eq!(s.design_key("old")?.name.as_deref(), Some("Old"));
    // The design's hash as the service writes it now: the `design` member
    // as canonical JSON.
    assert_eq!(
        s.design_key("old")?.sha256,
        Some(crate::hash::sha256_hex(br#"{"name":"Old"}"#))
    );
    let plain: i64 = s.read(|c| {
        c.query_row(
            "SELECT (SELECT count(*) FROM results WHERE codec IS NULL) + \
             (SELECT count(*) FROM reports WHERE codec IS NULL)",
            [],
            |r| r.get(0),
        )
    })?;
    assert_eq!(plain, 1, "only the torn result is left unpacked");
    // What was damaged before the migration reads as damaged after it.
    for e in [s.document("torn", Doc::Result), s.input("torn")] {
        assert!(matches!(e, Err(StoreError::Corrupt { .. })), "{e:?}");
    }
    assert_eq!(s.design_key("torn")?, DesignKey::default());
    // It can be cancelled-with-progress like a new one.
    s.insert(&bare("new", JobKind::CHECK, "h2"))?;
    assert_eq!(s.cancel("new", 0.5)?, Some(JobStatus::Queued));
    assert_eq!(s.get("new")?.and_then(|j| j.progress), Some(0.5));
    let version: i64 = s.read(|c| c.query_row("PRAGMA user_version", [], |r| r.get(0)))?;
    assert_eq!(version, SCHEMA_VERSION as i64);
    drop(s);
    // A newer slidecheck's database is refused, naming both versions.
    Connection::open(&file)
        .and_then(|c| c.execute_batch("PRAGMA user_version = 9;"))
        .map_err(db)?;
    match SqliteStore::open(dir.path()) {
        Err(e @ StoreError::TooNew { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("schema version 9")
                    && msg.contains(&format!("up to version {SCHEMA_VERSION}")),
                "{msg}"
            );
        }
        Err(e) => panic!("refused for the wrong reason: {e}"),
        Ok(_) => panic!("a newer schema was opened"),
    }
    Ok(())
}

#[test]
fn the_migrations_are_valid() {
    assert_eq!(migrations().validate(), Ok(()));
    let mut c = Connection::open_in_memory().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(migrations().to_latest(&mut c), Ok(()));
    let version: i64 = c
        .query_row("PRAGMA user_version", [], |r| r.get(0))
        .unwrap_or_default();
    assert_eq!(version, SCHEMA_VERSION as i64, "SCHEMA_VERSION counts them");
}

#[test]
fn one_store_per_directory() -> Result<(), StoreError> {
    let dir = tempfile::tempdir().map_err(|source| StoreError::Dir {
        path: PathBuf::new(),
        source,
    })?;
    let first = SqliteStore::open(dir.path())?;
    assert!(matches!(
        SqliteStore::open(dir.path()),
        Err(StoreError::InUse(_))
    ));
    drop(first);
    assert!(
        SqliteStore::open(dir.path()).is_ok(),
        "the lock goes with the store"
    );
    Ok(())
}
