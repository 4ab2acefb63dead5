//! The store against a real SQLite file: life cycle, restart, cancel.

use super::*;

#[test]
fn life_cycle_and_recovery() -> Result<(), StoreError> {
    let dir = tempfile::tempdir().map_err(|source| StoreError::Dir {
        path: PathBuf::new(),
        source,
    })?;
    let s = Store::open(dir.path())?;
    s.insert("a", "simulation", "h1", "{}")?;
    s.insert("b", "simulation", "h2", "{}")?;
    assert!(s.mark_running("a")?);
    assert!(!s.mark_running("a")?, "already running");
    assert!(s.finish_done("a", "{\"r\":1}", Some("[]"), None)?);
    assert_eq!(s.result("a")?.as_deref(), Some("{\"r\":1}"));
    assert_eq!(s.report("a")?, None);
    s.insert("c", "check", "h3", "{}")?;
    assert!(s.mark_running("c")?);
    assert!(s.finish_done("c", "{}", None, Some("<html></html>"))?);
    assert_eq!(s.report("c")?.as_deref(), Some("<html></html>"));
    assert_eq!(s.series("c")?, None);
    assert_eq!(s.cancel("a")?, None, "a finished job is not cancelled");
    assert!(s.mark_running("b")?);
    drop(s);
    // A new process finds b unfinished and a still done.
    let s = Store::open(dir.path())?;
    let again = s.recover_unfinished()?;
    assert_eq!(again.len(), 1);
    assert_eq!(again[0].id, "b");
    assert_eq!(again[0].status, JobStatus::Queued);
    assert_eq!(again[0].attempts, 1);
    assert_eq!(
        s.find_reusable("simulation", "h1")?.map(|j| j.id),
        Some("a".into())
    );
    assert_eq!(s.cancel("b")?, Some(JobStatus::Queued));
    assert!(!s.mark_running("b")?, "a cancelled job does not start");
    let counts = s.count_by_status()?;
    assert!(counts.contains(&(JobStatus::Done, 2)));
    assert!(counts.contains(&(JobStatus::Cancelled, 1)));
    Ok(())
}

#[test]
fn one_store_per_directory() -> Result<(), StoreError> {
    let dir = tempfile::tempdir().map_err(|source| StoreError::Dir {
        path: PathBuf::new(),
        source,
    })?;
    let first = Store::open(dir.path())?;
    assert!(matches!(Store::open(dir.path()), Err(StoreError::InUse(_))));
    drop(first);
    assert!(
        Store::open(dir.path()).is_ok(),
        "the lock goes with the store"
    );
    Ok(())
}
