//! Durable storage for jobs, their inputs and results: one type, [`Store`],
//! over two backends, so that the routes and the workers never name an
//! engine.
//!
//! - [`sqlite`]: the embedded default, one file in the data directory, one
//!   process (it holds the directory's lock); nothing to set up.
//! - PostgreSQL (`serve --database postgres://…`): any number of instances
//!   on one database.
//!
//! Both keep the same rows and the same semantics: a job is answered `202`
//! only once its row is committed; reuse by content hash among one owner's
//! jobs; results, series and reports stored zstd-compressed (gzip in older rows) with the
//! SHA-256 of their text ([`packed`]), checked on every read (a changed byte
//! is a [`StoreError::Corrupt`], never a document served wrong); versioned
//! migrations checked at start; retention as a `DELETE`.

/// The suite both backends must pass.
#[cfg(test)]
mod conformance;
/// Compressed, checksummed documents.
pub(crate) mod packed;
/// The PostgreSQL backend, its queue shared by the instances.
pub mod pg;
/// The queue as the job engine sees it, over both backends.
pub mod queue;
/// The embedded SQLite backend.
pub mod sqlite;
/// Job status, the stored row, errors.
mod types;

pub use pg::PgStore;
pub use sqlite::SqliteStore;
pub use types::{DesignKey, JobRow, JobStatus, ListPlace, ListQuery, StoreError, now_unix_ms};

use crate::service::jobs::JobKind;
use crate::service::keys::{self, KeyRow, Refusal};
use std::path::PathBuf;
use std::time::Duration;

/// Where the store is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StoreLocation {
    /// The embedded SQLite database of a data directory.
    Dir(PathBuf),
    /// A PostgreSQL database: a `postgres://` URL (or `key=value` settings).
    Postgres(String),
}

impl StoreLocation {
    /// The database of `url` when given (`serve --database`), else the
    /// data directory `dir`'s.
    pub fn new(url: Option<&str>, dir: &std::path::Path) -> StoreLocation {
        match url.map(str::trim).filter(|u| !u.is_empty()) {
            Some(u) => StoreLocation::Postgres(u.to_string()),
            None => StoreLocation::Dir(dir.to_path_buf()),
        }
    }
}

/// How long a lease on a running job holds without a heartbeat, unless set
/// (`serve --lease-time`).
pub const DEFAULT_LEASE: Duration = Duration::from_secs(10);

/// Writes are failing: why, for `/healthz`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StoreFault {
    /// True for a full disk, false for another storage fault.
    pub full: bool,
    /// The error, without the data directory's path.
    pub detail: String,
}

/// A stored document of a done job.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Doc {
    Result,
    Series,
    Report,
    /// The request body (plain text beside its SHA-256, no codec).
    Input,
}

impl Doc {
    /// Its table, column, checksum column, and its name in errors.
    fn place(self) -> (&'static str, &'static str, &'static str, &'static str) {
        match self {
            Doc::Result => ("results", "result", "result_sha256", "result"),
            Doc::Series => ("results", "series", "series_sha256", "series"),
            Doc::Report => ("reports", "html", "sha256", "report"),
            Doc::Input => ("inputs", "body", "sha256", "input"),
        }
    }
}

/// The error for document `doc` of job `id` found damaged (`reason`), logged.
fn damaged(id: &str, doc: Doc, reason: String) -> StoreError {
    let e = StoreError::Corrupt {
        job: id.to_string(),
        what: doc.place().3,
        reason,
        requeued: false,
    };
    tracing::error!(job = id, error = %e, "stored document damaged");
    e
}

/// The job store: one of the backends.
// One store per service, held once: the variants' sizes do not matter.
#[allow(clippy::large_enum_variant)]
pub enum Store {
    Sqlite(SqliteStore),
    Postgres(PgStore),
}

/// Calls the same method on whichever backend `$store` is.
macro_rules! backend {
    ($store:expr, $b:ident => $call:expr) => {
        match $store {
            Store::Sqlite($b) => $call,
            Store::Postgres($b) => $call,
        }
    };
}

impl Store {
    /// Opens (creating or migrating if needed) the store at `at`, for a
    /// service; on PostgreSQL its leases on running jobs hold for `lease`
    /// without a heartbeat.
    pub fn open(at: &StoreLocation, lease: Duration) -> Result<Store, StoreError> {
        match at {
            StoreLocation::Dir(dir) => Ok(Store::Sqlite(SqliteStore::open(dir)?)),
            StoreLocation::Postgres(url) => {
                let pg = PgStore::open(url, lease.as_millis() as i64)?;
                Ok(Store::Postgres(pg))
            }
        }
    }

    /// Opens the store at `at` beside running services, for the keys table
    /// only (`slidecheck keys`): a data directory's lock is not taken.
    pub fn open_unlocked(at: &StoreLocation) -> Result<Store, StoreError> {
        match at {
            StoreLocation::Dir(dir) => Ok(Store::Sqlite(SqliteStore::open_unlocked(dir)?)),
            StoreLocation::Postgres(_) => Store::open(at, DEFAULT_LEASE),
        }
    }

    /// Stores a new queued job and its input in one transaction, whatever
    /// the queue holds (its owner and client aside: see [`Store::enqueue`]).
    pub fn insert(&self, job: &queue::NewJob<'_>) -> Result<JobRow, StoreError> {
        backend!(self, s => s.insert(job))
    }

    pub fn get(&self, id: &str) -> Result<Option<JobRow>, StoreError> {
        backend!(self, s => s.get(id))
    }

    /// The newest job of `kind` with this input that is queued, running or done.
    pub fn find_reusable(&self, kind: JobKind, hash: &str) -> Result<Option<JobRow>, StoreError> {
        backend!(self, s => s.find_reusable(kind.as_str(), hash))
    }

    /// [`Store::find_reusable`] among the jobs of one owner (`None`: those
    /// submitted without a key), so that reuse never hands one owner
    /// another's job.
    pub fn find_reusable_owned(
        &self,
        kind: JobKind,
        hash: &str,
        owner: Option<&str>,
    ) -> Result<Option<JobRow>, StoreError> {
        backend!(self, s => s.find_reusable_owned(kind.as_str(), hash, owner))
    }

    /// The jobs a list asks for, newest first, each with its place (the
    /// next page starts after the last one's).
    pub fn list(&self, q: &ListQuery<'_>) -> Result<Vec<(JobRow, ListPlace)>, StoreError> {
        backend!(self, s => s.list(q))
    }

    /// The request body a job was submitted with, checked against its
    /// SHA-256 (damage is [`StoreError::Corrupt`]).
    pub fn input(&self, id: &str) -> Result<Option<String>, StoreError> {
        backend!(self, s => s.input(id))
    }

    /// The name and hash of the design a job was submitted with
    /// ([`DesignKey`]), kept beside the input and read without it (a damaged
    /// input leaves them readable); empty when the job has no input.
    pub fn design_key(&self, id: &str) -> Result<DesignKey, StoreError> {
        backend!(self, s => s.design_key(id))
    }

    /// A done job's result document, checked.
    pub fn result(&self, id: &str) -> Result<Option<String>, StoreError> {
        backend!(self, s => s.document(id, Doc::Result))
    }

    /// A done check's HTML report, checked.
    pub fn report(&self, id: &str) -> Result<Option<String>, StoreError> {
        backend!(self, s => s.document(id, Doc::Report))
    }

    /// A done simulation's series, checked.
    pub fn series(&self, id: &str) -> Result<Option<String>, StoreError> {
        backend!(self, s => s.document(id, Doc::Series))
    }

    /// Queued -> running; false when the job is no longer queued (cancelled).
    pub fn mark_running(&self, id: &str) -> Result<bool, StoreError> {
        backend!(self, s => s.mark_running(id))
    }

    /// Running -> done with its result (and a simulation's series or a
    /// check's report), in one transaction; false when it was cancelled
    /// meanwhile (or, on a shared queue, its lease was lost).
    pub fn finish_done(
        &self,
        id: &str,
        result: &str,
        series: Option<&str>,
        report: Option<&str>,
    ) -> Result<bool, StoreError> {
        backend!(self, s => s.finish_done(id, result, series, report))
    }

    /// Running (or queued, for a job that could not start) -> failed with
    /// a problem document.
    pub fn fail(&self, id: &str, problem_json: &str) -> Result<bool, StoreError> {
        backend!(self, s => s.fail(id, problem_json))
    }

    /// Queued or running -> cancelled; the status it had, or `None` when it
    /// had already finished (or does not exist). `progress` (0..1) is what
    /// the job had reached, kept with it.
    pub fn cancel(&self, id: &str, progress: f64) -> Result<Option<JobStatus>, StoreError> {
        backend!(self, s => s.cancel(id, progress))
    }

    /// Done -> queued with its result, series and report deleted, for a job
    /// whose stored documents are damaged: it runs again from its input
    /// (back in the queue, whichever it is).
    pub fn requeue_damaged(&self, id: &str) -> Result<bool, StoreError> {
        backend!(self, s => s.requeue_damaged(id))
    }

    /// Running -> queued, for a job interrupted by shutdown.
    pub fn requeue(&self, id: &str) -> Result<bool, StoreError> {
        backend!(self, s => s.requeue(id))
    }

    /// Deletes finished jobs that ended before `cutoff_unix_ms`, with their
    /// inputs, results and reports, at most `batch` per transaction; returns
    /// how many were deleted.
    pub fn purge_finished_before(
        &self,
        cutoff_unix_ms: i64,
        batch: usize,
    ) -> Result<usize, StoreError> {
        backend!(self, s => s.purge_finished_before(cutoff_unix_ms, batch))
    }

    /// How many jobs are in each status.
    pub fn count_by_status(&self) -> Result<Vec<(JobStatus, i64)>, StoreError> {
        backend!(self, s => s.count_by_status())
    }

    /// Why writes are failing, `None` while they work.
    pub fn write_fault(&self) -> Option<StoreFault> {
        backend!(self, s => s.write_fault())
    }

    /// The owner of job `id`: `None` when there is no such job,
    /// `Some(None)` for a job submitted without a key.
    pub fn owner(&self, id: &str) -> Result<Option<Option<String>>, StoreError> {
        backend!(self, s => s.owner(id))
    }

    /// Gives a new job to key `owner`. Done right after [`Store::insert`],
    /// before the job is queued or answered.
    pub fn claim(&self, id: &str, owner: &str) -> Result<(), StoreError> {
        backend!(self, s => s.claim(id, owner))
    }

    /// True once any API key was created (revoked ones too: revoking the
    /// last key must not open the service).
    pub fn has_keys(&self) -> Result<bool, StoreError> {
        backend!(self, s => s.has_keys())
    }

    /// The live key `presented`, or why it is refused.
    pub fn verify_key(&self, presented: &str) -> Result<Result<KeyRow, Refusal>, StoreError> {
        let Some(id) = keys::id_in(presented) else {
            return Ok(Err(Refusal::Invalid));
        };
        let found = backend!(self, s => s.key(id))?;
        Ok(keys::verify(found, presented))
    }

    /// Stores a new key as its row and the hash of its secret.
    pub fn insert_key(&self, row: &KeyRow, hash: &str) -> Result<(), StoreError> {
        backend!(self, s => s.insert_key(row, hash))
    }

    /// Every key, oldest first.
    pub fn keys(&self) -> Result<Vec<KeyRow>, StoreError> {
        backend!(self, s => s.keys())
    }

    /// Revokes key `id` at `now` unless it already was; its row as it now
    /// is, `None` when there is no such key.
    pub fn revoke_key(&self, id: &str, now: i64) -> Result<Option<KeyRow>, StoreError> {
        backend!(self, s => s.revoke_key(id, now))
    }
}
