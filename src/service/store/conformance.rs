//! One conformance suite, run against both backends through the one
//! interface the job engine uses ([`Store`] and [`super::queue`]): what the
//! engine relies on must hold on SQLite and on PostgreSQL alike. The
//! PostgreSQL run needs `SLIDECHECK_TEST_POSTGRES` (an admin URL; `.ci/postgres`
//! starts a throwaway server), and says so when it is not set.

use super::queue::{Caps, Enqueued, NewJob};
use super::{DEFAULT_LEASE, JobRow, JobStatus, ListQuery, Store, StoreError, StoreLocation};
use crate::service::jobs::JobKind;
use crate::service::queue::Lane;

const CAPS: Caps = Caps {
    capacity: 5,
    share: 3,
    check_jobs: 2,
    client_checks: 1,
};

/// A job id of the service's form for a small number.
fn id(n: u32) -> String {
    format!("{n:024x}")
}

fn new_job<'a>(id: &'a str, kind: JobKind, hash: &'a str, client: &'a str) -> NewJob<'a> {
    NewJob {
        id,
        kind,
        content_hash: hash,
        input: r#"{"design":{"name":"conformance"}}"#,
        design_name: Some("conformance"),
        design_sha256: None,
        owner: None,
        client,
    }
}

fn nobody_holds(_: &str) -> bool {
    false
}

/// Stores `job`; panics unless it is new.
fn enqueue(s: &Store, job: &NewJob<'_>) -> Result<JobRow, StoreError> {
    match s.enqueue(job, CAPS, &nobody_holds)? {
        Enqueued::New(row) => Ok(row),
        other => panic!("{} not queued: {other:?}", job.id),
    }
}

/// The ids `lane` hands out now, in turn, each marked running.
fn claim_all(s: &Store, lane: Lane) -> Vec<String> {
    let mut out = Vec::new();
    while let Some(c) = s.claim_next(lane, CAPS).unwrap_or_else(|e| panic!("{e:?}")) {
        assert_eq!(c.row.status, JobStatus::Running, "{}", c.row.id);
        out.push(c.row.id);
    }
    out
}

/// The tables both backends keep, and the columns only PostgreSQL's have:
/// the shared queue's (whom a job is fair to, the lease) and the order rows
/// were written in (`seq`), which SQLite's `rowid` keeps.
const TABLES: [&str; 5] = ["jobs", "inputs", "results", "reports", "keys"];
const POSTGRES_ONLY: [&str; 5] = [
    "jobs.client",
    "jobs.seq",
    "jobs.lease_owner",
    "jobs.lease_until_ms",
    "keys.seq",
];

/// Every `table.column` of [`TABLES`] on `s`, sorted.
fn schema(s: &Store) -> Result<Vec<String>, StoreError> {
    let mut out = Vec::new();
    for t in TABLES {
        let columns = match s {
            Store::Sqlite(b) => b.table_columns(t)?,
            Store::Postgres(b) => b.table_columns(t)?,
        };
        assert!(!columns.is_empty(), "no table {t}");
        out.extend(columns.into_iter().map(|c| format!("{t}.{c}")));
    }
    out.sort();
    Ok(out)
}

/// The columns as the SQLite store's migrations leave them.
fn sqlite_schema() -> Result<Vec<String>, StoreError> {
    let dir = tempfile::tempdir().map_err(|source| StoreError::Dir {
        path: std::path::PathBuf::new(),
        source,
    })?;
    schema(&Store::open(
        &StoreLocation::Dir(dir.path().to_path_buf()),
        DEFAULT_LEASE,
    )?)
}

/// The whole suite on one empty store.
fn suite(s: &Store) -> Result<(), StoreError> {
    // The same tables and columns, but for PostgreSQL's own: the two
    // migration lists (one per SQL dialect) cannot drift apart.
    let mut own = schema(s)?;
    own.retain(|c| !POSTGRES_ONLY.contains(&c.as_str()));
    assert_eq!(own, sqlite_schema()?);
    assert_eq!(
        s.start_queue(CAPS)?,
        0,
        "an empty store has nothing to queue again"
    );
    caps_and_reuse(s)?;
    lanes_and_turns(s)?;
    ends_and_documents(s)?;
    cancel_and_requeue(s)?;
    lists(s)?;
    Ok(())
}

/// The capacity and the client's share at submission; reuse of a live job
/// of the same kind, input and owner, and never another owner's.
fn caps_and_reuse(s: &Store) -> Result<(), StoreError> {
    let (a1, a2, a3, a4, b1, b2) = (id(1), id(2), id(3), id(4), id(5), id(6));
    for (i, hash) in [(&a1, "h1"), (&a2, "h2"), (&a3, "h3")] {
        enqueue(s, &new_job(i, JobKind::SIMULATION, hash, "a"))?;
    }
    let over_share = s.enqueue(
        &new_job(&a4, JobKind::SIMULATION, "h4", "a"),
        CAPS,
        &nobody_holds,
    )?;
    assert!(matches!(over_share, Enqueued::ShareFull), "{over_share:?}");
    // The same work again: the live job, not a place in the queue.
    let again = s.enqueue(
        &new_job(&a4, JobKind::SIMULATION, "h1", "a"),
        CAPS,
        &nobody_holds,
    )?;
    assert!(
        matches!(&again, Enqueued::Existing(r) if r.id == a1),
        "{again:?}"
    );
    // Another kind with the same hash is other work.
    enqueue(s, &new_job(&b1, JobKind::CHECK, "h1", "b"))?;
    let owned = NewJob {
        owner: Some("key-1"),
        ..new_job(&b2, JobKind::SIMULATION, "h1", "b")
    };
    let row = enqueue(s, &owned)?;
    assert_eq!(s.owner(&row.id)?, Some(Some("key-1".to_string())));
    assert_eq!(s.queue_depth()?, 5);
    let full = s.enqueue(
        &new_job(&id(7), JobKind::SIMULATION, "h7", "c"),
        CAPS,
        &nobody_holds,
    )?;
    assert!(matches!(full, Enqueued::QueueFull), "{full:?}");
    Ok(())
}

/// A lane hands out only its kinds' jobs, the clients in turn; the queue
/// is then empty.
fn lanes_and_turns(s: &Store) -> Result<(), StoreError> {
    // Queued: a1 a2 a3 (client a, rides), b1 (b, check), b2 (b, ride).
    let rides = claim_all(s, Lane::Ride);
    assert_eq!(rides, [id(1), id(6), id(2), id(3)], "a, b, then a's others");
    assert_eq!(claim_all(s, Lane::Check), [id(5)]);
    assert_eq!(s.queue_depth()?, 0);
    let counts = s.count_by_status()?;
    assert!(counts.contains(&(JobStatus::Running, 5)), "{counts:?}");
    Ok(())
}

/// A job's end with its documents, read back checked; a failed job's
/// problem; reuse of a done job.
fn ends_and_documents(s: &Store) -> Result<(), StoreError> {
    assert!(s.finish_done(&id(1), r#"{"ok":1}"#, Some(r#"{"s_m":[0]}"#), None)?);
    assert_eq!(s.result(&id(1))?.as_deref(), Some(r#"{"ok":1}"#));
    assert_eq!(s.series(&id(1))?.as_deref(), Some(r#"{"s_m":[0]}"#));
    assert_eq!(s.report(&id(1))?, None);
    assert!(s.finish_done(&id(5), "{}", None, Some("<p>report</p>"))?);
    assert_eq!(s.report(&id(5))?.as_deref(), Some("<p>report</p>"));
    assert!(s.fail(&id(2), r#"{"status":422}"#)?);
    let failed = s.get(&id(2))?.expect("stored");
    assert_eq!(failed.status, JobStatus::Failed);
    assert_eq!(failed.error_json.as_deref(), Some(r#"{"status":422}"#));
    assert_eq!(s.design_key(&id(2))?.name.as_deref(), Some("conformance"));
    let done = s.enqueue(
        &new_job(&id(8), JobKind::SIMULATION, "h1", "z"),
        CAPS,
        &nobody_holds,
    )?;
    assert!(
        matches!(&done, Enqueued::Existing(r) if r.id == id(1)),
        "{done:?}"
    );
    Ok(())
}

/// A queued job cancelled is never claimed; a damaged done job queued again
/// is claimed again; a running job cancelled cannot store its end.
fn cancel_and_requeue(s: &Store) -> Result<(), StoreError> {
    let (c1, c2) = (id(9), id(10));
    enqueue(s, &new_job(&c1, JobKind::SIMULATION, "h9", "c"))?;
    enqueue(s, &new_job(&c2, JobKind::SIMULATION, "h10", "c"))?;
    assert_eq!(s.cancel(&c1, 0.0)?, Some(JobStatus::Queued));
    assert!(s.requeue_damaged(&id(1))?, "done: queued again");
    assert_eq!(s.result(&id(1))?, None, "its documents are gone");
    let mut again = claim_all(s, Lane::Ride);
    again.sort();
    assert_eq!(
        again,
        [id(1), c2.clone()],
        "the cancelled job is not claimed"
    );
    assert_eq!(s.cancel(&c2, 0.5)?, Some(JobStatus::Running));
    assert!(
        !s.finish_done(&c2, "{}", Some("{}"), None)?,
        "cancelled meanwhile"
    );
    let cancelled = s.get(&c2)?.expect("stored");
    assert_eq!(
        (cancelled.status, cancelled.progress),
        (JobStatus::Cancelled, Some(0.5))
    );
    assert_eq!(s.cancel(&c2, 0.0)?, None, "already finished");
    Ok(())
}

/// Every list filter alone and together, newest first; pages by place that
/// neither repeat nor skip a job, among jobs of one millisecond too.
fn lists(s: &Store) -> Result<(), StoreError> {
    let kind = JobKind::DIFF;
    let ids: Vec<String> = (40..52).map(id).collect();
    let hashes: Vec<String> = (0..4).map(|i| format!("{i:064x}")).collect();
    let name = |i: usize| if i % 3 == 1 { "Speed" } else { "Family" };
    for (i, job) in ids.iter().enumerate() {
        let content = format!("list {i}");
        s.insert(&NewJob {
            design_name: Some(name(i)),
            design_sha256: Some(&hashes[i % 4]),
            ..new_job(job, kind, &content, "l")
        })?;
        if i % 2 == 0 {
            s.claim(job, "key-a")?;
        }
    }
    let all = ListQuery {
        kind,
        status: None,
        owner: None,
        design_name: None,
        design_sha256: None,
        since_ms: None,
        until_ms: None,
        after: None,
        limit: 200,
    };
    let listed = |q: &ListQuery<'_>| -> Result<Vec<String>, StoreError> {
        Ok(s.list(q)?.into_iter().map(|(j, _)| j.id).collect())
    };
    let whole = s.list(&all)?;
    let newest_first: Vec<String> = ids.iter().rev().cloned().collect();
    assert_eq!(
        listed(&all)?,
        newest_first,
        "newest first, ties by order of writing"
    );
    assert!(
        whole
            .windows(2)
            .all(|w| w[0].1.created_unix_ms >= w[1].1.created_unix_ms)
    );
    // Each filter against the same filter applied here.
    let expect = |keep: &dyn Fn(usize) -> bool| -> Vec<String> {
        (0..ids.len())
            .rev()
            .filter(|&i| keep(i))
            .map(|i| ids[i].clone())
            .collect()
    };
    let q = ListQuery {
        design_name: Some("Speed"),
        ..all
    };
    assert_eq!(listed(&q)?, expect(&|i| name(i) == "Speed"));
    let q = ListQuery {
        design_sha256: Some(&hashes[2]),
        ..all
    };
    assert_eq!(listed(&q)?, expect(&|i| i % 4 == 2));
    let q = ListQuery {
        owner: Some("key-a"),
        design_name: Some("Family"),
        design_sha256: Some(&hashes[0]),
        ..all
    };
    assert_eq!(
        listed(&q)?,
        expect(&|i| i % 2 == 0 && name(i) == "Family" && i % 4 == 0)
    );
    assert_eq!(
        listed(&ListQuery {
            design_name: Some("speed"),
            ..all
        })?,
        Vec::<String>::new(),
        "names match exactly"
    );
    // Time bounds: since inclusive, until exclusive.
    let t = whole[whole.len() / 2].1.created_unix_ms;
    let created = |id: &str| {
        whole
            .iter()
            .find(|(j, _)| j.id == id)
            .map(|(j, _)| j.created_unix_ms)
    };
    let since = listed(&ListQuery {
        since_ms: Some(t),
        ..all
    })?;
    let until = listed(&ListQuery {
        until_ms: Some(t),
        ..all
    })?;
    assert!(since.iter().all(|i| created(i) >= Some(t)) && !since.is_empty());
    assert!(until.iter().all(|i| created(i) < Some(t)));
    assert_eq!(
        since.len() + until.len(),
        ids.len(),
        "the two bounds split the list"
    );
    // Pages of 5 after each page's last place: the whole list once.
    let mut paged = Vec::new();
    let mut after = None;
    loop {
        let page = s.list(&ListQuery {
            limit: 5,
            after,
            ..all
        })?;
        paged.extend(page.iter().map(|(j, _)| j.id.clone()));
        match page.last() {
            Some((_, place)) if page.len() == 5 => after = Some(*place),
            _ => break,
        }
    }
    assert_eq!(paged, newest_first);
    // A job written after the first page was read: not on the later pages.
    let first = s.list(&ListQuery { limit: 5, ..all })?;
    s.insert(&new_job(&id(60), kind, "list late", "l"))?;
    let rest = listed(&ListQuery {
        after: first.last().map(|(_, p)| *p),
        ..all
    })?;
    assert_eq!(rest, newest_first[5..].to_vec());
    Ok(())
}

#[test]
fn sqlite_conforms() -> Result<(), StoreError> {
    let dir = tempfile::tempdir().map_err(|source| StoreError::Dir {
        path: std::path::PathBuf::new(),
        source,
    })?;
    let s = Store::open(&StoreLocation::Dir(dir.path().to_path_buf()), DEFAULT_LEASE)?;
    suite(&s)
}

#[test]
fn postgres_conforms() -> Result<(), StoreError> {
    const ENV: &str = "SLIDECHECK_TEST_POSTGRES";
    let Ok(admin) = std::env::var(ENV) else {
        eprintln!("skipped: {ENV} is not set (bash .ci/postgres cargo test runs it)");
        return Ok(());
    };
    let name = format!("c_{}", crate::hash::random_hex(6).unwrap_or_default());
    let url = super::pg::create_database(&admin, &name)?;
    let s = Store::open(&StoreLocation::Postgres(url), DEFAULT_LEASE)?;
    suite(&s)
}
