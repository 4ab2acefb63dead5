//! The storage's own types: job status, the stored row, errors, time. None
//! of them names a database library: the backends (SQLite, PostgreSQL) wrap
//! their engine's errors in [`StoreError::Database`].

use crate::service::jobs::JobKind;
use std::path::PathBuf;
use std::time::{SystemTime, UNIX_EPOCH};

/// What can go wrong in storage: always the service's fault, never the user's.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The engine's own error (its type is the backend's business; the
    /// backend that made it may look inside with `downcast_ref`).
    #[error("database: {0}")]
    Database(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// The database server cannot be reached or refused the connection.
    #[error("cannot connect to the database {database}: {cause}")]
    Connect { database: String, cause: String },
    #[error("data directory {path}: {source}")]
    Dir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("a storage lock was poisoned by a panic")]
    Poisoned,
    #[error("{0} is in use by another slidecheck serve; give each instance its own --data")]
    InUse(PathBuf),
    #[error(
        "the database {path} is damaged ({reason}); slidecheck will not start on it, so \
         nothing in it is lost silently. Keep a copy of the file, then restore it from a \
         backup, or save what SQLite can still read with `sqlite3 {path} .recover | sqlite3 \
         recovered.sqlite3` and put that in its place, or move it aside to start with an \
         empty store"
    )]
    Damaged { path: PathBuf, reason: String },
    #[error(
        "the database {database} has schema version {found}, written by a newer slidecheck (this \
         one knows up to version {known}); run that version, or give this one {elsewhere}"
    )]
    TooNew {
        /// The SQLite file, or the PostgreSQL database (without its password).
        database: String,
        found: usize,
        known: usize,
        /// Where else to start: another `--data` directory or `--database`.
        elsewhere: &'static str,
    },
    #[error("the database's schema could not be brought up to date: {0}")]
    Migration(String),
    #[error(
        "disk full: the disk holding {path} has {free} bytes free ({cause}); free space \
         there, or give --data a directory on another disk"
    )]
    Full {
        path: PathBuf,
        /// Free bytes when it was found, as text (`unknown` when not known).
        free: String,
        cause: String,
    },
    #[error("the stored {what} of job {job} is damaged: {reason}")]
    Corrupt {
        job: String,
        what: &'static str,
        reason: String,
        /// True once the job has been queued to run again from its input.
        requeued: bool,
    },
}

impl StoreError {
    /// True when the database file itself is unusable (not a bug, not busy).
    pub fn is_damaged(&self) -> bool {
        matches!(self, StoreError::Damaged { .. })
    }

    /// True when the disk holding the data directory is full.
    pub fn is_full(&self) -> bool {
        matches!(self, StoreError::Full { .. })
    }
}

/// Where a job is in its life cycle (docs/contract.md, "HTTP").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobStatus {
    Queued,
    Running,
    Done,
    Failed,
    Cancelled,
}

impl JobStatus {
    pub const ALL: [JobStatus; 5] = [
        JobStatus::Queued,
        JobStatus::Running,
        JobStatus::Done,
        JobStatus::Failed,
        JobStatus::Cancelled,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            JobStatus::Queued => "queued",
            JobStatus::Running => "running",
            JobStatus::Done => "done",
            JobStatus::Failed => "failed",
            JobStatus::Cancelled => "cancelled",
        }
    }

    pub fn parse(s: &str) -> Option<JobStatus> {
        JobStatus::ALL.into_iter().find(|j| j.as_str() == s)
    }

    /// Done, failed or cancelled: nothing more will happen to the job.
    pub fn is_final(self) -> bool {
        matches!(
            self,
            JobStatus::Done | JobStatus::Failed | JobStatus::Cancelled
        )
    }
}

/// One job as stored (without its input and result, which can be large).
#[derive(Debug, Clone, PartialEq)]
pub struct JobRow {
    pub id: String,
    /// What it computes; a kind this build does not serve (written by a
    /// newer build on a shared database) reads as [`JobKind::UNKNOWN`].
    pub kind: JobKind,
    pub status: JobStatus,
    /// SHA-256 of the canonical input, for deduplication.
    pub content_hash: String,
    pub created_unix_ms: i64,
    pub started_unix_ms: Option<i64>,
    pub finished_unix_ms: Option<i64>,
    /// How many times a worker has started the job (a restart re-runs it).
    pub attempts: i64,
    /// The problem document of a failed job.
    pub error_json: Option<String>,
    /// The progress (0..1) a cancelled job had reached; `None` otherwise.
    pub progress: Option<f64>,
}

/// The jobs table's columns, as every backend selects them: in the order of
/// [`StoredJob`]'s fields.
pub(super) const JOB_COLUMNS: &str = "id, kind, status, content_hash, created_unix_ms, \
                                      started_unix_ms, finished_unix_ms, attempts, error_json, progress";

/// A job's columns as a backend read them ([`JOB_COLUMNS`], in order), before
/// their text is given meaning: one mapping to [`JobRow`] for both backends.
pub(super) struct StoredJob {
    pub id: String,
    pub kind: String,
    pub status: String,
    pub content_hash: String,
    pub created_unix_ms: i64,
    pub started_unix_ms: Option<i64>,
    pub finished_unix_ms: Option<i64>,
    pub attempts: i64,
    pub error_json: Option<String>,
    pub progress: Option<f64>,
}

impl StoredJob {
    pub fn into_row(self) -> JobRow {
        JobRow {
            id: self.id,
            kind: JobKind::parse(&self.kind).unwrap_or(JobKind::UNKNOWN),
            // An unknown status can only come from a newer schema; treat it
            // as failed.
            status: JobStatus::parse(&self.status).unwrap_or(JobStatus::Failed),
            content_hash: self.content_hash,
            created_unix_ms: self.created_unix_ms,
            started_unix_ms: self.started_unix_ms,
            finished_unix_ms: self.finished_unix_ms,
            attempts: self.attempts,
            error_json: self.error_json,
            progress: self.progress,
        }
    }
}

/// Milliseconds since the Unix epoch.
pub fn now_unix_ms() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as i64)
}

/// What a job's input says of its design, kept beside it.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct DesignKey {
    /// `design.name`, when it is a string.
    pub name: Option<String>,
    /// SHA-256 of the `design` member as canonical JSON.
    pub sha256: Option<String>,
}

/// A place in a job list, newest first: the job's creation time and its
/// order of writing (SQLite's `rowid`, PostgreSQL's `seq`), which breaks
/// ties between jobs of one millisecond. A list asked for from a place
/// answers the jobs after it, so that pages neither repeat nor skip a job
/// however many are submitted meanwhile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ListPlace {
    pub created_unix_ms: i64,
    pub seq: i64,
}

/// What a job list asks for: jobs of `kind`, newest first, each filter
/// left out when `None`.
#[derive(Debug, Clone, Copy)]
pub struct ListQuery<'a> {
    pub kind: JobKind,
    pub status: Option<JobStatus>,
    /// Only this key's jobs.
    pub owner: Option<&'a str>,
    /// `design.name` exactly.
    pub design_name: Option<&'a str>,
    /// The design's SHA-256 ([`DesignKey::sha256`]), lower-case hex.
    pub design_sha256: Option<&'a str>,
    /// Created at or after (ms since the Unix epoch).
    pub since_ms: Option<i64>,
    /// Created before (ms since the Unix epoch).
    pub until_ms: Option<i64>,
    /// Only the jobs after this place.
    pub after: Option<ListPlace>,
    pub limit: usize,
}
