//! The embedded backend: jobs, their inputs and results in one SQLite file
//! in the data directory, run by this one process (it holds the directory's
//! lock), its queue in memory ([`crate::service::queue`]).
//!
//! SQLite in WAL mode with `synchronous = NORMAL`: a commit survives the
//! process being killed (`kill -9`); only an operating-system crash may lose
//! the last commits. A job is answered `202` only after its row is committed.
//!
//! Schema (version 7, see [`migrations`]): `jobs` holds one row per job with
//! its `kind` (`simulation` or `check`) and, once cancelled, the progress it
//! had reached; `inputs` the request body, `results` the result document and
//! a simulation's series, `reports` a check's HTML report. Results, series
//! and reports are the exact text served, zstd-compressed (gzip in older rows) with the SHA-256
//! of the text ([`packed`]), checked on every read: a changed byte is a
//! [`StoreError::Corrupt`], never a document served wrong. An input keeps
//! the SHA-256 of its body, checked the same way, and the design's name
//! and SHA-256 beside it (lists filter by them). Rows written before version 5 (plain text, `codec` NULL) are
//! packed by version 6's migration; after it a NULL codec is damage.

/// A full disk: recognising it, the reserve file, free space.
mod fault;
/// Keys and job owners: scoped lists and reuse, the unlocked store.
mod owners;
/// The queue in memory, behind the engine's calls.
mod queue;

use super::packed;
use super::queue::NewJob;
use super::{
    DesignKey, Doc, JobRow, JobStatus, ListPlace, ListQuery, StoreError, StoreFault, now_unix_ms,
};

use rusqlite::types::ValueRef;
use rusqlite::{Connection, OptionalExtension, params};
use rusqlite_migration::{M, Migrations};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The schema, as versioned migrations (`migrations/*.sql`), applied in order
/// at start by `rusqlite_migration`, which keeps the version in SQLite's
/// `user_version`: a database of version 1 or 2 (before this list existed)
/// is brought up to date in place, one from a newer slidecheck is refused.
fn migrations() -> Migrations<'static> {
    Migrations::new(vec![
        M::up(include_str!("migrations/0001_jobs.sql")),
        M::up(include_str!("migrations/0002_reports.sql")),
        M::up(include_str!("migrations/0003_progress.sql")),
        M::up(include_str!("migrations/0004_keys.sql")),
        M::up(include_str!("migrations/0005_packed.sql")),
        M::up_with_hook(include_str!("migrations/0006_checked.sql"), pack_old_rows),
        M::up_with_hook(
            include_str!("migrations/0007_design_hash.sql"),
            hash_old_designs,
        ),
    ])
}

/// The database file in a data directory.
pub const SQLITE_FILE: &str = "slidecheck.sqlite3";

/// The schema version this build writes (the number of [`migrations`]).
pub const SCHEMA_VERSION: usize = 7;

/// Version 7's hook: every input whose body parses gets its design's
/// SHA-256 (see `migrations/0007_design_hash.sql`), row by row.
fn hash_old_designs(tx: &rusqlite::Transaction<'_>) -> rusqlite_migration::HookResult {
    let ids: Vec<String> = {
        let mut st = tx.prepare("SELECT job_id FROM inputs")?;
        let rows = st.query_map([], |r| r.get(0))?;
        rows.collect::<rusqlite::Result<_>>()?
    };
    for id in ids {
        let body = tx.query_row("SELECT body FROM inputs WHERE job_id = ?1", [&id], |r| {
            Ok(match r.get_ref(0)? {
                ValueRef::Text(b) | ValueRef::Blob(b) => serde_json::from_slice(b).ok(),
                _ => None,
            })
        })?;
        if let Some(sha) = body.as_ref().and_then(packed::design_sha256) {
            tx.execute(
                "UPDATE inputs SET design_sha256 = ?2 WHERE job_id = ?1",
                params![id, sha],
            )?;
        }
    }
    Ok(())
}

/// Version 6's hook: every input gets its checksum and design name, every
/// result, series and report from before version 5 is packed (see
/// `migrations/0006_checked.sql`). Row by row, so that a large store is not
/// held in memory at once.
fn pack_old_rows(tx: &rusqlite::Transaction<'_>) -> rusqlite_migration::HookResult {
    let ids = |sql: &str| -> rusqlite::Result<Vec<String>> {
        let mut st = tx.prepare(sql)?;
        let rows = st.query_map([], |r| r.get(0))?;
        rows.collect()
    };
    let parses = |t: &str| serde_json::from_str::<serde_json::Value>(t).ok();
    // Text as stored (TEXT or BLOB); `None` for NULL, a number or bad UTF-8.
    let text = |v: ValueRef<'_>| match v {
        ValueRef::Text(b) | ValueRef::Blob(b) => String::from_utf8(b.to_vec()).ok(),
        _ => None,
    };
    for id in ids("SELECT job_id FROM inputs")? {
        let body = tx.query_row("SELECT body FROM inputs WHERE job_id = ?1", [&id], |r| {
            Ok(text(r.get_ref(0)?))
        })?;
        if let Some(body) = body
            && let Some(v) = parses(&body)
        {
            tx.execute(
                "UPDATE inputs SET sha256 = ?2, design_name = ?3 WHERE job_id = ?1",
                params![
                    id,
                    crate::hash::sha256_hex(body.as_bytes()),
                    packed::design_name(&v)
                ],
            )?;
        }
    }
    for id in ids("SELECT job_id FROM results WHERE codec IS NULL")? {
        let (result, series, no_series) = tx.query_row(
            "SELECT result, series, series IS NULL FROM results WHERE job_id = ?1",
            [&id],
            |r| {
                Ok((
                    text(r.get_ref(0)?),
                    text(r.get_ref(1)?),
                    r.get::<_, bool>(2)?,
                ))
            },
        )?;
        let Some(result) = result.filter(|t| parses(t).is_some()) else {
            continue;
        };
        let series = series.filter(|t| parses(t).is_some());
        if series.is_none() && !no_series {
            continue;
        }
        let (result, series) = (packed::pack(&result), series.as_deref().map(packed::pack));
        put_results(tx, &id, &result, series.as_ref())?;
    }
    for id in ids("SELECT job_id FROM reports WHERE codec IS NULL")? {
        let html = tx.query_row("SELECT html FROM reports WHERE job_id = ?1", [&id], |r| {
            Ok(text(r.get_ref(0)?))
        })?;
        let Some(html) = html else { continue };
        let p = packed::pack(&html);
        tx.execute(
            "UPDATE reports SET html = ?2, codec = ?3, sha256 = ?4 WHERE job_id = ?1",
            params![id, p.bytes, packed::ZSTD, p.sha256],
        )?;
    }
    Ok(())
}

/// Writes job `id`'s packed result and series, replacing any row it had.
fn put_results(
    tx: &rusqlite::Transaction<'_>,
    id: &str,
    result: &packed::Packed,
    series: Option<&packed::Packed>,
) -> rusqlite::Result<usize> {
    tx.execute(
        "INSERT OR REPLACE INTO results \
         (job_id, result, series, codec, result_sha256, series_sha256) \
         VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
        params![
            id,
            result.bytes,
            series.map(|p| &p.bytes),
            packed::ZSTD,
            result.sha256,
            series.map(|p| &p.sha256)
        ],
    )
}

/// Brings the database on `c` to [`SCHEMA_VERSION`], or says why it cannot.
fn migrate(c: &mut Connection, path: &Path) -> Result<(), StoreError> {
    let migrations = migrations();
    let found: usize = c
        .query_row("PRAGMA user_version", [], |r| r.get::<_, i64>(0))
        .map_err(db)? as usize;
    if found > SCHEMA_VERSION {
        return Err(StoreError::TooNew {
            database: path.display().to_string(),
            found,
            known: SCHEMA_VERSION,
            elsewhere: "another --data directory",
        });
    }
    migrations
        .to_latest(c)
        .map_err(|e| StoreError::Migration(e.to_string()))
}

use super::types::{JOB_COLUMNS as COLUMNS, StoredJob};

/// An engine error as a [`StoreError`].
pub(super) fn db(e: rusqlite::Error) -> StoreError {
    StoreError::Database(Box::new(e))
}

/// The SQLite error inside `e`, if it holds one.
fn sqlite_error(e: &StoreError) -> Option<&rusqlite::Error> {
    match e {
        StoreError::Database(b) => b.downcast_ref::<rusqlite::Error>(),
        _ => None,
    }
}

/// The job store. Writes go through one connection; reads take a connection
/// from a small pool so that reading a result never waits for a writer (WAL).
pub struct SqliteStore {
    /// Held open for its lock: one service per data directory (`None` for
    /// the unlocked store of `slidecheck keys`).
    _lock: Option<std::fs::File>,
    path: PathBuf,
    dir: PathBuf,
    writer: Mutex<Connection>,
    readers: Mutex<Vec<Connection>>,
    /// Why the last write failed, while writes fail (a full disk or another
    /// storage fault); cleared by the next write that works.
    fault: Mutex<Option<StoreFault>>,
    /// The queue, in memory, once the service starts it (`queue.rs`).
    queue: std::sync::OnceLock<std::sync::Arc<crate::service::queue::JobQueue>>,
}

/// An exclusive lock on `dir/lock`, released by the kernel however the
/// process ends (so a `kill -9` never leaves the directory locked). Two
/// services on one directory would both run its queued jobs.
fn lock_dir(dir: &Path) -> Result<std::fs::File, StoreError> {
    let path = dir.join("lock");
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|source| StoreError::Dir {
            path: path.clone(),
            source,
        })?;
    #[cfg(unix)]
    {
        use std::os::fd::AsRawFd;
        // SAFETY: flock on a descriptor this function owns.
        if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
            return Err(StoreError::InUse(dir.to_path_buf()));
        }
    }
    Ok(file)
}

fn open_connection(path: &Path) -> Result<Connection, StoreError> {
    let c = Connection::open(path).map_err(db)?;
    c.busy_timeout(std::time::Duration::from_secs(5))
        .map_err(db)?;
    for (pragma, value) in [
        ("journal_mode", "WAL"),
        ("synchronous", "NORMAL"),
        ("foreign_keys", "ON"),
    ] {
        c.pragma_update(None, pragma, value).map_err(db)?;
    }
    Ok(c)
}

/// `e` as [`StoreError::Full`] when it means the disk holding `dir` is full.
fn full_disk(e: StoreError, dir: &Path) -> StoreError {
    let full = match &e {
        StoreError::Database(_) => sqlite_error(&e).is_some_and(|s| fault::is_full(s, dir)),
        StoreError::Dir { source, .. } => fault::io_is_full(source),
        StoreError::Migration(m) => m.contains("database or disk is full"),
        _ => false,
    };
    if !full {
        return e;
    }
    StoreError::Full {
        path: dir.to_path_buf(),
        free: fault::free_bytes(dir).map_or_else(|| "unknown".into(), |b| b.to_string()),
        cause: match sqlite_error(&e) {
            Some(s) => s.to_string(),
            None => e.to_string(),
        },
    }
}

fn row_to_job(r: &rusqlite::Row<'_>) -> rusqlite::Result<JobRow> {
    Ok(StoredJob {
        id: r.get(0)?,
        kind: r.get(1)?,
        status: r.get(2)?,
        content_hash: r.get(3)?,
        created_unix_ms: r.get(4)?,
        started_unix_ms: r.get(5)?,
        finished_unix_ms: r.get(6)?,
        attempts: r.get(7)?,
        error_json: r.get(8)?,
        progress: r.get(9)?,
    }
    .into_row())
}

impl SqliteStore {
    /// Opens (creating if needed) `dir/slidecheck.sqlite3`. An existing file
    /// that is not a whole, consistent database is refused
    /// ([`StoreError::Damaged`]) rather than opened or replaced.
    ///
    /// A full disk is [`StoreError::Full`] ("disk full", with the path and
    /// the free bytes), however SQLite or the file system reported it.
    pub fn open(dir: &Path) -> Result<SqliteStore, StoreError> {
        SqliteStore::open_unmapped(dir).map_err(|e| full_disk(e, dir))
    }

    fn open_unmapped(dir: &Path) -> Result<SqliteStore, StoreError> {
        std::fs::create_dir_all(dir).map_err(|source| StoreError::Dir {
            path: dir.to_path_buf(),
            source,
        })?;
        let lock = lock_dir(dir)?;
        let path = dir.join(SQLITE_FILE);
        let damaged = |reason: String| StoreError::Damaged {
            path: path.clone(),
            reason,
        };
        let existed = match std::fs::metadata(&path) {
            // SQLite would take an empty file for a new database: a file cut
            // to nothing would silently become an empty store.
            Ok(m) if m.len() < 512 => {
                return Err(damaged(format!(
                    "{} bytes, shorter than any database slidecheck writes",
                    m.len()
                )));
            }
            Ok(_) => true,
            Err(_) => false,
        };
        let as_damage = |e: rusqlite::Error| match e.sqlite_error_code() {
            Some(rusqlite::ErrorCode::NotADatabase | rusqlite::ErrorCode::DatabaseCorrupt) => {
                damaged(e.to_string())
            }
            _ => db(e),
        };
        let writer = open_connection(&path).map_err(|e| match e {
            StoreError::Database(b) => match b.downcast::<rusqlite::Error>() {
                Ok(e) => as_damage(*e),
                Err(b) => StoreError::Database(b),
            },
            other => other,
        })?;
        if existed {
            let check: String = writer
                .query_row("PRAGMA quick_check", [], |r| r.get(0))
                .map_err(as_damage)?;
            if check != "ok" {
                return Err(damaged(format!("quick_check: {check}")));
            }
        }
        let mut writer = writer;
        migrate(&mut writer, &path)?;
        if !fault::make_reserve(dir) {
            tracing::warn!(
                bytes = fault::RESERVE_BYTES,
                "no room for the reserve file that lets jobs be marked failed on a full disk"
            );
        }
        Ok(SqliteStore {
            _lock: Some(lock),
            path,
            dir: dir.to_path_buf(),
            writer: Mutex::new(writer),
            readers: Mutex::new(Vec::new()),
            fault: Mutex::new(None),
            queue: std::sync::OnceLock::new(),
        })
    }

    fn write<T>(
        &self,
        f: impl FnOnce(&mut Connection) -> rusqlite::Result<T>,
    ) -> Result<T, StoreError> {
        let mut c = self.writer.lock().map_err(|_| StoreError::Poisoned)?;
        let out = f(&mut c);
        let mut fault = self.fault.lock().unwrap_or_else(|p| p.into_inner());
        match out {
            Ok(v) => {
                // Healthy again once the reserve is back with as much room
                // again: a small write alone can fit on a disk still full.
                if fault.is_some()
                    && fault::free_bytes(&self.dir)
                        .is_none_or(|b| b >= 2 * fault::RESERVE_BYTES as u64)
                    && fault::make_reserve(&self.dir)
                {
                    *fault = None;
                    tracing::info!("storage writes work again");
                }
                Ok(v)
            }
            Err(e) => {
                let full = fault::is_full(&e, &self.dir);
                let storage = full
                    || matches!(
                        e.sqlite_error_code(),
                        Some(rusqlite::ErrorCode::SystemIoFailure | rusqlite::ErrorCode::ReadOnly)
                    );
                if storage {
                    if fault.is_none() {
                        tracing::error!(error = %e, full, "storage writes fail");
                    }
                    *fault = Some(StoreFault {
                        full,
                        detail: e.to_string(),
                    });
                }
                // Room for the writes that record what could not be stored.
                if full && fault::release_reserve(&self.dir) {
                    tracing::warn!(
                        bytes = fault::RESERVE_BYTES,
                        "disk full: reserve file released"
                    );
                }
                Err(full_disk(db(e), &self.dir))
            }
        }
    }

    /// Why writes are failing, `None` while they work. When they were
    /// failing, one small write is tried first, so that the answer follows
    /// space coming back without waiting for a job to write.
    pub fn write_fault(&self) -> Option<StoreFault> {
        self.fault
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .as_ref()?;
        let _ = self.write(|c| {
            c.execute(
                "INSERT OR REPLACE INTO probe (id, unix_ms) VALUES (1, ?1)",
                [now_unix_ms()],
            )
        });
        self.fault.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }

    fn read<T>(&self, f: impl FnOnce(&Connection) -> rusqlite::Result<T>) -> Result<T, StoreError> {
        let pooled = self.readers.lock().map_err(|_| StoreError::Poisoned)?.pop();
        let c = match pooled {
            Some(c) => c,
            None => open_connection(&self.path)?,
        };
        let out = f(&c);
        if let Ok(mut pool) = self.readers.lock()
            && pool.len() < 8
        {
            pool.push(c);
        }
        out.map_err(db)
    }

    /// Stores a new queued job and its input in one transaction, with the
    /// input's design name and hash beside it for lists.
    pub fn insert(&self, job: &NewJob<'_>) -> Result<JobRow, StoreError> {
        let (id, kind, content_hash, input) = (job.id, job.kind, job.content_hash, job.input);
        let now = now_unix_ms();
        let sha256 = crate::hash::sha256_hex(input.as_bytes());
        self.write(|c| {
            let tx = c.transaction()?;
            tx.execute(
                "INSERT INTO jobs (id, kind, status, content_hash, created_unix_ms) \
                 VALUES (?1, ?2, 'queued', ?3, ?4)",
                params![id, kind.as_str(), content_hash, now],
            )?;
            tx.execute(
                "INSERT INTO inputs (job_id, body, sha256, design_name, design_sha256) \
                 VALUES (?1, ?2, ?3, ?4, ?5)",
                params![id, input, sha256, job.design_name, job.design_sha256],
            )?;
            tx.commit()
        })?;
        Ok(JobRow {
            id: id.to_string(),
            kind,
            status: JobStatus::Queued,
            content_hash: content_hash.to_string(),
            created_unix_ms: now,
            started_unix_ms: None,
            finished_unix_ms: None,
            attempts: 0,
            error_json: None,
            progress: None,
        })
    }

    pub fn get(&self, id: &str) -> Result<Option<JobRow>, StoreError> {
        self.read(|c| {
            c.query_row(
                &format!("SELECT {COLUMNS} FROM jobs WHERE id = ?1"),
                [id],
                row_to_job,
            )
            .optional()
        })
    }

    /// The newest job of `kind` with this input that is queued, running or done.
    pub fn find_reusable(&self, kind: &str, hash: &str) -> Result<Option<JobRow>, StoreError> {
        self.read(|c| {
            c.query_row(
                &format!(
                    "SELECT {COLUMNS} FROM jobs WHERE kind = ?1 AND content_hash = ?2 \
                     AND status IN ('queued', 'running', 'done') \
                     ORDER BY created_unix_ms DESC, rowid DESC LIMIT 1"
                ),
                [kind, hash],
                row_to_job,
            )
            .optional()
        })
    }

    /// See [`crate::service::store::Store::list`]. Every filter is a
    /// parameter that is NULL when unused, so that one statement serves
    /// every list.
    pub fn list(&self, q: &ListQuery<'_>) -> Result<Vec<(JobRow, ListPlace)>, StoreError> {
        let (after_ms, after_seq) = q
            .after
            .map_or((None, None), |p| (Some(p.created_unix_ms), Some(p.seq)));
        self.read(|c| {
            let mut st = c.prepare_cached(&format!(
                "SELECT {COLUMNS}, jobs.rowid FROM jobs \
                 LEFT JOIN inputs ON inputs.job_id = jobs.id \
                 WHERE kind = ?1 AND (?2 IS NULL OR status = ?2) AND (?3 IS NULL OR owner = ?3) \
                 AND (?4 IS NULL OR inputs.design_name = ?4) \
                 AND (?5 IS NULL OR inputs.design_sha256 = ?5) \
                 AND (?6 IS NULL OR created_unix_ms >= ?6) AND (?7 IS NULL OR created_unix_ms < ?7) \
                 AND (?8 IS NULL OR created_unix_ms < ?8 \
                      OR (created_unix_ms = ?8 AND jobs.rowid < ?9)) \
                 ORDER BY created_unix_ms DESC, jobs.rowid DESC LIMIT ?10"
            ))?;
            let rows = st.query_map(
                params![
                    q.kind.as_str(),
                    q.status.map(JobStatus::as_str),
                    q.owner,
                    q.design_name,
                    q.design_sha256,
                    q.since_ms,
                    q.until_ms,
                    after_ms,
                    after_seq,
                    q.limit as i64
                ],
                |r| {
                    let place = ListPlace {
                        created_unix_ms: r.get(4)?,
                        seq: r.get(10)?,
                    };
                    Ok((row_to_job(r)?, place))
                },
            )?;
            rows.collect()
        })
    }

    /// The request body of job `id`, checked against its SHA-256.
    pub fn input(&self, id: &str) -> Result<Option<String>, StoreError> {
        let row = self.read(|c| {
            c.query_row(
                "SELECT body, sha256 FROM inputs WHERE job_id = ?1",
                [id],
                |r| {
                    let body = match r.get_ref(0)? {
                        ValueRef::Text(b) | ValueRef::Blob(b) => b.to_vec(),
                        _ => Vec::new(),
                    };
                    Ok((body, r.get::<_, Option<String>>(1)?))
                },
            )
            .optional()
        })?;
        let Some((body, sha)) = row else {
            return Ok(None);
        };
        packed::checked(body, sha.as_deref())
            .map(Some)
            .map_err(|reason| super::damaged(id, Doc::Input, reason))
    }

    /// The name and hash of the design a job was submitted with, kept
    /// beside the input: a damaged input leaves them readable.
    pub fn design_key(&self, id: &str) -> Result<DesignKey, StoreError> {
        self.read(|c| {
            c.query_row(
                "SELECT design_name, design_sha256 FROM inputs WHERE job_id = ?1",
                [id],
                |r| {
                    Ok(DesignKey {
                        name: r.get(0)?,
                        sha256: r.get(1)?,
                    })
                },
            )
            .optional()
        })
        .map(Option::unwrap_or_default)
    }

    /// Reads one stored document of job `id`, unpacked and checked.
    pub fn document(&self, id: &str, doc: Doc) -> Result<Option<String>, StoreError> {
        let (table, column, sha_column, _) = doc.place();
        let row = self.read(|c| {
            c.query_row(
                &format!("SELECT codec, {column}, {sha_column} FROM {table} WHERE job_id = ?1"),
                [id],
                |r| {
                    let bytes = match r.get_ref(1)? {
                        ValueRef::Null => None,
                        ValueRef::Text(b) | ValueRef::Blob(b) => Some(b.to_vec()),
                        other => Some(format!("{other:?}").into_bytes()),
                    };
                    Ok((
                        r.get::<_, Option<String>>(0)?,
                        bytes,
                        r.get::<_, Option<String>>(2)?,
                    ))
                },
            )
            .optional()
        })?;
        let Some((codec, Some(bytes), sha)) = row else {
            return Ok(None);
        };
        packed::unpack(codec.as_deref(), bytes, sha.as_deref())
            .map(Some)
            .map_err(|reason| super::damaged(id, doc, reason))
    }

    /// Queued -> running; false when the job is no longer queued (cancelled).
    pub fn mark_running(&self, id: &str) -> Result<bool, StoreError> {
        let n = self.write(|c| {
            c.execute(
                "UPDATE jobs SET status = 'running', started_unix_ms = ?2, \
                 attempts = attempts + 1 WHERE id = ?1 AND status = 'queued'",
                params![id, now_unix_ms()],
            )
        })?;
        Ok(n == 1)
    }

    /// Running -> done with its result (and a simulation's series or a
    /// check's report), in one transaction; false when it was cancelled meanwhile.
    pub fn finish_done(
        &self,
        id: &str,
        result: &str,
        series: Option<&str>,
        report: Option<&str>,
    ) -> Result<bool, StoreError> {
        // Compressed before the writer is taken.
        let result = packed::pack(result);
        let series = series.map(packed::pack);
        let report = report.map(packed::pack);
        self.write(|c| {
            let tx = c.transaction()?;
            let n = tx.execute(
                "UPDATE jobs SET status = 'done', finished_unix_ms = ?2 \
                 WHERE id = ?1 AND status = 'running'",
                params![id, now_unix_ms()],
            )?;
            if n == 1 {
                put_results(&tx, id, &result, series.as_ref())?;
                if let Some(html) = &report {
                    tx.execute(
                        "INSERT OR REPLACE INTO reports (job_id, html, codec, sha256) \
                         VALUES (?1, ?2, ?3, ?4)",
                        params![id, html.bytes, packed::ZSTD, html.sha256],
                    )?;
                }
            }
            tx.commit()?;
            Ok(n == 1)
        })
    }

    /// Running (or queued, for a job that could not start) -> failed with
    /// a problem document.
    pub fn fail(&self, id: &str, problem_json: &str) -> Result<bool, StoreError> {
        let n = self.write(|c| {
            c.execute(
                "UPDATE jobs SET status = 'failed', finished_unix_ms = ?2, error_json = ?3 \
                 WHERE id = ?1 AND status IN ('queued', 'running')",
                params![id, now_unix_ms(), problem_json],
            )
        })?;
        Ok(n == 1)
    }

    /// Queued or running -> cancelled; the status it had, or `None` when it
    /// had already finished (or does not exist).
    /// `progress` (0..1) is what the job had reached, kept with it.
    pub fn cancel(&self, id: &str, progress: f64) -> Result<Option<JobStatus>, StoreError> {
        self.write(|c| {
            let tx = c.transaction()?;
            let before: Option<String> = tx
                .query_row("SELECT status FROM jobs WHERE id = ?1", [id], |r| r.get(0))
                .optional()?;
            let before = before.as_deref().and_then(JobStatus::parse);
            let was = match before {
                Some(s @ (JobStatus::Queued | JobStatus::Running)) => {
                    tx.execute(
                        "UPDATE jobs SET status = 'cancelled', finished_unix_ms = ?2, progress = ?3 \
                         WHERE id = ?1",
                        params![id, now_unix_ms(), progress],
                    )?;
                    Some(s)
                }
                _ => None,
            };
            tx.commit()?;
            Ok(was)
        })
        .inspect(|was| {
            // A queued job leaves the in-memory queue too.
            if *was == Some(JobStatus::Queued) {
                self.dequeue(id);
            }
        })
    }

    /// Done -> queued with its result, series and report deleted, for a job
    /// whose stored documents are damaged: it runs again from its input,
    /// back in the in-memory queue.
    pub fn requeue_damaged(&self, id: &str) -> Result<bool, StoreError> {
        let requeued = self.write(|c| {
            let tx = c.transaction()?;
            let n = tx.execute(
                "UPDATE jobs SET status = 'queued', started_unix_ms = NULL, \
                 finished_unix_ms = NULL WHERE id = ?1 AND status = 'done'",
                [id],
            )?;
            if n == 1 {
                tx.execute("DELETE FROM results WHERE job_id = ?1", [id])?;
                tx.execute("DELETE FROM reports WHERE job_id = ?1", [id])?;
            }
            tx.commit()?;
            Ok(n == 1)
        })?;
        if requeued && let Some(job) = self.get(id)? {
            self.requeue_in_memory(id, job.kind.lane());
        }
        Ok(requeued)
    }

    /// Running -> queued, for a job interrupted by shutdown.
    pub fn requeue(&self, id: &str) -> Result<bool, StoreError> {
        let n = self.write(|c| {
            c.execute(
                "UPDATE jobs SET status = 'queued', started_unix_ms = NULL \
                 WHERE id = ?1 AND status = 'running'",
                [id],
            )
        })?;
        Ok(n == 1)
    }

    /// Every job that was accepted and has not finished, oldest first, all set
    /// back to queued: what a restart must run again.
    pub fn recover_unfinished(&self) -> Result<Vec<JobRow>, StoreError> {
        self.write(|c| {
            c.execute(
                "UPDATE jobs SET status = 'queued', started_unix_ms = NULL WHERE status = 'running'",
                [],
            )?;
            let mut st = c.prepare(&format!(
                "SELECT {COLUMNS} FROM jobs WHERE status = 'queued' ORDER BY created_unix_ms, rowid"
            ))?;
            let rows = st.query_map([], row_to_job)?;
            rows.collect()
        })
    }

    /// Deletes finished jobs (done, failed, cancelled) that ended before
    /// `cutoff_unix_ms`, with their inputs, results and reports, at most
    /// `batch` per transaction so that the writer is not held long; returns
    /// how many were deleted.
    pub fn purge_finished_before(
        &self,
        cutoff_unix_ms: i64,
        batch: usize,
    ) -> Result<usize, StoreError> {
        let mut total = 0;
        loop {
            let n = self.write(|c| {
                let tx = c.transaction()?;
                tx.execute(
                    "CREATE TEMP TABLE IF NOT EXISTS doomed (id TEXT PRIMARY KEY)",
                    [],
                )?;
                tx.execute("DELETE FROM doomed", [])?;
                let n = tx.execute(
                    "INSERT INTO doomed SELECT id FROM jobs \
                     WHERE status IN ('done', 'failed', 'cancelled') \
                     AND finished_unix_ms < ?1 LIMIT ?2",
                    params![cutoff_unix_ms, batch as i64],
                )?;
                for table in ["inputs", "results", "reports"] {
                    tx.execute(
                        &format!("DELETE FROM {table} WHERE job_id IN (SELECT id FROM doomed)"),
                        [],
                    )?;
                }
                tx.execute("DELETE FROM jobs WHERE id IN (SELECT id FROM doomed)", [])?;
                tx.commit()?;
                Ok(n)
            })?;
            total += n;
            if n < batch.max(1) {
                return Ok(total);
            }
        }
    }

    /// How many jobs are in each status.
    pub fn count_by_status(&self) -> Result<Vec<(JobStatus, i64)>, StoreError> {
        self.read(|c| {
            let mut st = c.prepare("SELECT status, COUNT(*) FROM jobs GROUP BY status")?;
            let rows = st.query_map([], |r| Ok((r.get::<_, String>(0)?, r.get::<_, i64>(1)?)))?;
            let mut out: Vec<(JobStatus, i64)> = JobStatus::ALL.iter().map(|&s| (s, 0)).collect();
            for row in rows {
                let (s, n) = row?;
                if let Some(slot) = out.iter_mut().find(|(k, _)| k.as_str() == s) {
                    slot.1 = n;
                }
            }
            Ok(out)
        })
    }
}

#[cfg(test)]
mod tests;
