//! The PostgreSQL backend (`serve --database postgres://…`): any number of
//! instances on one database, the queue in the database too ([`queue`]).
//!
//! The sync `postgres` crate (rust-postgres, the engine's most used Rust
//! client): the service's store calls are blocking and run on blocking
//! threads, as SQLite's do, so no async bridge is needed. Its connections
//! are kept in a small fixed pool ([`pool`]). No TLS: the service talks to
//! its database on a private network or a unix socket (docs/scaling.md).
//!
//! Migrations are versioned ([`MIGRATIONS`], `migrations/*.sql`), applied
//! at start in one transaction under an advisory lock (instances starting
//! together migrate once), the version kept in `schema_version`; a database
//! of a newer schema than this build knows is refused.

/// The small fixed pool of connections.
mod pool;
/// The queue shared by the instances: claims, leases, takeover, notices.
pub mod queue;

use super::packed;
use super::{DesignKey, Doc, JobRow, JobStatus, ListPlace, ListQuery, StoreError, StoreFault};
use crate::service::keys::{KeyRow, Role};
use pool::Pool;
use postgres::error::SqlState;
use postgres::{GenericClient, Row};
use std::sync::Mutex;

/// A migration's step in Rust, run in its transaction after its SQL: what
/// SQL cannot compute (a hash of canonical JSON).
type Hook = fn(&mut postgres::Transaction<'_>) -> Result<(), postgres::Error>;

/// The schema, as versioned migrations applied in order.
const MIGRATIONS: &[(&str, Option<Hook>)] = &[
    (include_str!("migrations/0001_schema.sql"), None),
    (include_str!("migrations/0002_input_checksums.sql"), None),
    (
        include_str!("migrations/0003_design_hash.sql"),
        Some(hash_old_designs),
    ),
];

/// Version 3's hook: every input whose body parses gets its design's
/// SHA-256 (see `migrations/0003_design_hash.sql`), a row at a time.
fn hash_old_designs(tx: &mut postgres::Transaction<'_>) -> Result<(), postgres::Error> {
    let ids: Vec<String> = tx
        .query("SELECT job_id FROM inputs", &[])?
        .iter()
        .map(|r| r.get(0))
        .collect();
    for id in ids {
        let row = tx.query_one("SELECT body FROM inputs WHERE job_id = $1", &[&id])?;
        let body: String = row.get(0);
        let sha = serde_json::from_str::<serde_json::Value>(&body)
            .ok()
            .as_ref()
            .and_then(packed::design_sha256);
        if let Some(sha) = sha {
            tx.execute(
                "UPDATE inputs SET design_sha256 = $2 WHERE job_id = $1",
                &[&id, &sha],
            )?;
        }
    }
    Ok(())
}

/// The schema version this build writes.
pub const SCHEMA_VERSION: usize = MIGRATIONS.len();

/// Key of the advisory lock migrations are applied under.
const MIGRATION_LOCK: i64 = 0x5C1D_EC4E_0001;

/// Channel of the job ends (payload `STATUS ID`).
pub const ENDS_CHANNEL: &str = "slidecheck_ends";
/// Channel of jobs queued (payload the job's kind, empty for several of
/// any kind): idle job threads of that lane look.
pub const QUEUED_CHANNEL: &str = "slidecheck_queued";

pub(super) use super::types::JOB_COLUMNS as COLUMNS;
use super::types::StoredJob;

/// An engine error as a [`StoreError`].
pub(super) fn db(e: postgres::Error) -> StoreError {
    StoreError::Database(Box::new(e))
}

fn row_to_job(r: &Row) -> Result<JobRow, postgres::Error> {
    Ok(StoredJob {
        id: r.try_get(0)?,
        kind: r.try_get(1)?,
        status: r.try_get(2)?,
        content_hash: r.try_get(3)?,
        created_unix_ms: r.try_get(4)?,
        started_unix_ms: r.try_get(5)?,
        finished_unix_ms: r.try_get(6)?,
        attempts: r.try_get(7)?,
        error_json: r.try_get(8)?,
        progress: r.try_get(9)?,
    }
    .into_row())
}

fn row_to_key(r: &Row) -> Result<KeyRow, postgres::Error> {
    Ok(KeyRow {
        id: r.try_get(0)?,
        name: r.try_get(1)?,
        role: Role::parse(r.try_get(2)?),
        created_unix_ms: r.try_get(3)?,
        revoked_unix_ms: r.try_get(4)?,
    })
}

const KEY_COLUMNS: &str = "id, name, role, created_unix_ms, revoked_unix_ms";

pub use super::queue::{Caps, Enqueued, NewJob};

/// The job store on PostgreSQL.
pub struct PgStore {
    pool: Pool,
    /// The database, without its password, for messages.
    name: String,
    /// This instance's id: the owner of the leases it takes.
    instance: String,
    /// How long a lease holds without a heartbeat (ms).
    lease_ms: i64,
    fault: Mutex<Option<StoreFault>>,
}

/// The database of `cfg` as `user@host:port/dbname`, never its password.
pub fn describe(cfg: &postgres::Config) -> String {
    let host = cfg
        .get_hosts()
        .first()
        .map(|h| match h {
            postgres::config::Host::Tcp(s) => s.clone(),
            #[cfg(unix)]
            postgres::config::Host::Unix(p) => p.display().to_string(),
        })
        .unwrap_or_else(|| "localhost".into());
    let port = cfg.get_ports().first().copied().unwrap_or(5432);
    format!(
        "{}@{host}:{port}/{}",
        cfg.get_user().unwrap_or("?"),
        cfg.get_dbname().or(cfg.get_user()).unwrap_or("?")
    )
}

/// A fresh instance id: the host's name and 8 random bytes in hex.
fn new_instance_id() -> String {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    let hex = crate::hash::random_hex(8).unwrap_or_default();
    format!("{}-{}-{hex}", host.trim(), std::process::id())
}

/// Brings the database to [`SCHEMA_VERSION`], or says why it cannot.
fn migrate(c: &mut postgres::Client, name: &str) -> Result<usize, StoreError> {
    let mut tx = c.transaction().map_err(db)?;
    tx.execute("SELECT pg_advisory_xact_lock($1)", &[&MIGRATION_LOCK])
        .map_err(db)?;
    tx.batch_execute(
        "CREATE TABLE IF NOT EXISTS schema_version (
             version INTEGER PRIMARY KEY,
             applied_unix_ms BIGINT NOT NULL
         )",
    )
    .map_err(db)?;
    let found: i32 = tx
        .query_one("SELECT COALESCE(MAX(version), 0) FROM schema_version", &[])
        .map_err(db)?
        .get(0);
    let found = found.max(0) as usize;
    if found > SCHEMA_VERSION {
        return Err(StoreError::TooNew {
            database: name.to_string(),
            found,
            known: SCHEMA_VERSION,
            elsewhere: "another --database",
        });
    }
    for (i, (sql, hook)) in MIGRATIONS.iter().enumerate().skip(found) {
        let version = (i + 1) as i32;
        let failed = |e: postgres::Error| StoreError::Migration(format!("version {version}: {e}"));
        tx.batch_execute(sql).map_err(failed)?;
        if let Some(hook) = hook {
            hook(&mut tx).map_err(failed)?;
        }
        tx.execute(
            "INSERT INTO schema_version (version, applied_unix_ms) \
             VALUES ($1, (extract(epoch FROM now()) * 1000)::BIGINT)",
            &[&version],
        )
        .map_err(db)?;
    }
    tx.commit().map_err(db)?;
    Ok(found)
}

impl PgStore {
    /// Connects to `url` (a `postgres://` URL or `key=value` settings),
    /// migrates, and gives this instance a fresh id; `lease_ms` is how long
    /// its leases hold without a heartbeat.
    pub fn open(url: &str, lease_ms: i64) -> Result<PgStore, StoreError> {
        let mut cfg: postgres::Config = url.parse().map_err(|e| StoreError::Connect {
            database: "(the --database URL)".into(),
            cause: format!("not a PostgreSQL URL: {e}"),
        })?;
        if cfg.get_application_name().is_none() {
            cfg.application_name("slidecheck");
        }
        if cfg.get_options().is_none() {
            // The server's NOTICEs (a migration's "already exists,
            // skipping") would be logged at info on every start.
            cfg.options("-c client_min_messages=warning");
        }
        if cfg.get_connect_timeout().is_none() {
            cfg.connect_timeout(std::time::Duration::from_secs(10));
        }
        let name = describe(&cfg);
        let pool = Pool::new(cfg, name.clone());
        {
            let mut c = pool.get()?;
            let before = migrate(&mut c, &name)?;
            if before < SCHEMA_VERSION {
                tracing::info!(
                    database = %name,
                    from = before,
                    to = SCHEMA_VERSION,
                    "database schema brought up to date"
                );
            }
        }
        Ok(PgStore {
            pool,
            name,
            instance: new_instance_id(),
            lease_ms: lease_ms.max(1),
            fault: Mutex::new(None),
        })
    }

    /// The database, without its password.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// This instance's id, the owner of its leases.
    pub fn instance(&self) -> &str {
        &self.instance
    }

    /// Runs `f` on a pooled connection; a failure that means the database
    /// cannot take writes (a full disk, a lost connection) is remembered
    /// for `/healthz` until a write works again.
    fn with<T>(
        &self,
        f: impl FnOnce(&mut postgres::Client) -> Result<T, postgres::Error>,
    ) -> Result<T, StoreError> {
        let mut c = match self.pool.get() {
            Ok(c) => c,
            Err(e) => {
                self.note_fault(false, e.to_string());
                return Err(e);
            }
        };
        let out = f(&mut c);
        match out {
            Ok(v) => {
                let mut fault = self.fault.lock().unwrap_or_else(|p| p.into_inner());
                if fault.take().is_some() {
                    tracing::info!("storage writes work again");
                }
                Ok(v)
            }
            Err(e) => {
                // A full disk or a lost connection, not a refused statement.
                let full = e.code() == Some(&SqlState::DISK_FULL);
                if full || e.is_closed() {
                    self.note_fault(full, e.to_string());
                }
                if full {
                    return Err(StoreError::Full {
                        path: self.name.clone().into(),
                        free: "unknown".into(),
                        cause: e.to_string(),
                    });
                }
                Err(db(e))
            }
        }
    }

    fn note_fault(&self, full: bool, detail: String) {
        let mut fault = self.fault.lock().unwrap_or_else(|p| p.into_inner());
        if fault.is_none() {
            tracing::error!(error = %detail, full, "storage writes fail");
        }
        *fault = Some(StoreFault { full, detail });
    }

    /// Why writes are failing, `None` while they work; when they were
    /// failing, one small write is tried first.
    pub fn write_fault(&self) -> Option<StoreFault> {
        self.fault
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .as_ref()?;
        let _ = self.with(|c| {
            c.execute(
                "INSERT INTO probe (id, unix_ms) VALUES (1, slidecheck_now_ms()) \
                 ON CONFLICT (id) DO UPDATE SET unix_ms = excluded.unix_ms",
                &[],
            )
        });
        self.fault.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }

    /// Stores a new queued job and its input, whatever the queue holds.
    pub fn insert(&self, job: &NewJob<'_>) -> Result<JobRow, StoreError> {
        let job = NewJob {
            owner: None,
            client: "",
            ..*job
        };
        match self.enqueue(&job, None)? {
            Enqueued::New(row) | Enqueued::Existing(row) => Ok(row),
            Enqueued::QueueFull | Enqueued::ShareFull => unreachable!("no caps were given"),
        }
    }

    /// Stores a new queued job, with its owner, in one transaction: the live
    /// job with the same input and owner when there is one (looked for
    /// first), else refused when the queue or the client's share is full
    /// (`caps`). Submissions of all
    /// instances take turns here (an advisory lock) so that the caps hold.
    pub fn enqueue(&self, job: &NewJob<'_>, caps: Option<Caps>) -> Result<Enqueued, StoreError> {
        self.with(|c| {
            let mut tx = c.transaction()?;
            if let Some(caps) = caps {
                tx.execute("SELECT pg_advisory_xact_lock($1)", &[&queue::SUBMIT_LOCK])?;
                // Reuse before the caps: the same work asked again takes no
                // place, however full the queue is.
                if let Some(row) =
                    find_reusable(&mut tx, job.kind.as_str(), job.content_hash, job.owner)?
                {
                    return Ok(Enqueued::Existing(row));
                }
                let r = tx.query_one(
                    "SELECT COUNT(*), COUNT(*) FILTER (WHERE client = $1) \
                     FROM jobs WHERE status = 'queued'",
                    &[&job.client],
                )?;
                let (all, mine): (i64, i64) = (r.get(0), r.get(1));
                if all as usize >= caps.capacity {
                    return Ok(Enqueued::QueueFull);
                }
                if mine as usize >= caps.share {
                    return Ok(Enqueued::ShareFull);
                }
            }
            let inserted = tx.query_opt(
                &format!(
                    "INSERT INTO jobs (id, kind, status, content_hash, owner, client, \
                     created_unix_ms) VALUES ($1, $2, 'queued', $3, $4, $5, slidecheck_now_ms()) \
                     ON CONFLICT DO NOTHING RETURNING {COLUMNS}"
                ),
                &[
                    &job.id,
                    &job.kind.as_str(),
                    &job.content_hash,
                    &job.owner,
                    &job.client,
                ],
            )?;
            let Some(row) = inserted else {
                drop(tx);
                return Ok(
                    match find_reusable(c, job.kind.as_str(), job.content_hash, job.owner)? {
                        Some(row) => Enqueued::Existing(row),
                        // Gone again meanwhile (cancelled): not worth a retry.
                        None => Enqueued::QueueFull,
                    },
                );
            };
            tx.execute(
                "INSERT INTO inputs (job_id, body, design_name, sha256, design_sha256) \
                 VALUES ($1, $2, $3, $4, $5)",
                &[
                    &job.id,
                    &job.input,
                    &job.design_name,
                    &crate::hash::sha256_hex(job.input.as_bytes()),
                    &job.design_sha256,
                ],
            )?;
            tx.execute(
                "SELECT pg_notify($1, $2)",
                &[&QUEUED_CHANNEL, &job.kind.as_str()],
            )?;
            tx.commit()?;
            Ok(Enqueued::New(row_to_job(&row)?))
        })
    }

    pub fn get(&self, id: &str) -> Result<Option<JobRow>, StoreError> {
        if !storable(id) {
            return Ok(None);
        }
        self.with(|c| {
            c.query_opt(&format!("SELECT {COLUMNS} FROM jobs WHERE id = $1"), &[&id])?
                .as_ref()
                .map(row_to_job)
                .transpose()
        })
    }

    /// The live job of `kind` with this input, whoever owns it.
    pub fn find_reusable(&self, kind: &str, hash: &str) -> Result<Option<JobRow>, StoreError> {
        self.with(|c| {
            c.query_opt(
                &format!(
                    "SELECT {COLUMNS} FROM jobs WHERE kind = $1 AND content_hash = $2 \
                     AND status IN ('queued', 'running', 'done') \
                     ORDER BY created_unix_ms DESC, seq DESC LIMIT 1"
                ),
                &[&kind, &hash],
            )?
            .as_ref()
            .map(row_to_job)
            .transpose()
        })
    }

    /// The live job of `kind` with this input and owner (at most one: the
    /// unique index `jobs_reusable`).
    pub fn find_reusable_owned(
        &self,
        kind: &str,
        hash: &str,
        owner: Option<&str>,
    ) -> Result<Option<JobRow>, StoreError> {
        self.with(|c| find_reusable(c, kind, hash, owner))
    }

    /// See [`super::Store::list`]: one statement, each filter a parameter
    /// that is NULL when unused.
    pub fn list(&self, q: &ListQuery<'_>) -> Result<Vec<(JobRow, ListPlace)>, StoreError> {
        let status = q.status.map(JobStatus::as_str);
        let (after_ms, after_seq) = q
            .after
            .map_or((None, None), |p| (Some(p.created_unix_ms), Some(p.seq)));
        let rows = self.with(|c| {
            c.query(
                &format!(
                    "SELECT {COLUMNS}, jobs.seq FROM jobs \
                     LEFT JOIN inputs ON inputs.job_id = jobs.id \
                     WHERE kind = $1 AND ($2::TEXT IS NULL OR status = $2) \
                     AND ($3::TEXT IS NULL OR owner = $3) \
                     AND ($4::TEXT IS NULL OR inputs.design_name = $4) \
                     AND ($5::TEXT IS NULL OR inputs.design_sha256 = $5) \
                     AND ($6::BIGINT IS NULL OR created_unix_ms >= $6) \
                     AND ($7::BIGINT IS NULL OR created_unix_ms < $7) \
                     AND ($8::BIGINT IS NULL OR created_unix_ms < $8 \
                          OR (created_unix_ms = $8 AND jobs.seq < $9)) \
                     ORDER BY created_unix_ms DESC, jobs.seq DESC LIMIT $10"
                ),
                &[
                    &q.kind.as_str(),
                    &status,
                    &q.owner,
                    &q.design_name,
                    &q.design_sha256,
                    &q.since_ms,
                    &q.until_ms,
                    &after_ms,
                    &after_seq,
                    &(q.limit as i64),
                ],
            )
        })?;
        rows.iter()
            .map(|r| {
                let place = ListPlace {
                    created_unix_ms: r.try_get(4)?,
                    seq: r.try_get(10)?,
                };
                Ok((row_to_job(r)?, place))
            })
            .collect::<Result<_, postgres::Error>>()
            .map_err(db)
    }

    /// The request body of job `id`, checked against its SHA-256.
    pub fn input(&self, id: &str) -> Result<Option<String>, StoreError> {
        let row = self
            .with(|c| c.query_opt("SELECT body, sha256 FROM inputs WHERE job_id = $1", &[&id]))?;
        let Some(row) = row else { return Ok(None) };
        let body: String = row.try_get(0).map_err(db)?;
        let sha: Option<String> = row.try_get(1).map_err(db)?;
        packed::checked(body.into_bytes(), sha.as_deref())
            .map(Some)
            .map_err(|reason| super::damaged(id, Doc::Input, reason))
    }

    pub fn design_key(&self, id: &str) -> Result<DesignKey, StoreError> {
        self.with(|c| {
            Ok(c.query_opt(
                "SELECT design_name, design_sha256 FROM inputs WHERE job_id = $1",
                &[&id],
            )?
            .map(|r| DesignKey {
                name: r.get(0),
                sha256: r.get(1),
            })
            .unwrap_or_default())
        })
    }

    /// Reads one stored document of job `id`, unpacked and checked.
    pub fn document(&self, id: &str, doc: Doc) -> Result<Option<String>, StoreError> {
        let (table, column, sha_column, _) = doc.place();
        let row = self.with(|c| {
            c.query_opt(
                &format!("SELECT codec, {column}, {sha_column} FROM {table} WHERE job_id = $1"),
                &[&id],
            )
        })?;
        let Some(row) = row else { return Ok(None) };
        let (codec, bytes, sha): (String, Option<Vec<u8>>, Option<String>) =
            (row.get(0), row.get(1), row.get(2));
        let Some(bytes) = bytes else { return Ok(None) };
        packed::unpack(Some(&codec), bytes, sha.as_deref())
            .map(Some)
            .map_err(|reason| super::damaged(id, doc, reason))
    }

    /// Queued -> running under this instance's lease; false when the job is
    /// no longer queued.
    pub fn mark_running(&self, id: &str) -> Result<bool, StoreError> {
        let n = self.with(|c| {
            c.execute(
                "UPDATE jobs SET status = 'running', started_unix_ms = slidecheck_now_ms(), \
                 attempts = attempts + 1, lease_owner = $2, \
                 lease_until_ms = slidecheck_now_ms() + $3 \
                 WHERE id = $1 AND status = 'queued'",
                &[&id, &self.instance, &self.lease_ms],
            )
        })?;
        Ok(n == 1)
    }

    /// Running -> done with its result, in one transaction, only while this
    /// instance holds the job's lease: a job taken over by another instance
    /// (this one was thought dead) ends once, by the one holding it.
    pub fn finish_done(
        &self,
        id: &str,
        result: &str,
        series: Option<&str>,
        report: Option<&str>,
    ) -> Result<bool, StoreError> {
        let result = packed::pack(result);
        let series = series.map(packed::pack);
        let report = report.map(packed::pack);
        self.with(|c| {
            let mut tx = c.transaction()?;
            let n = tx.execute(
                "UPDATE jobs SET status = 'done', finished_unix_ms = slidecheck_now_ms(), \
                 lease_owner = NULL, lease_until_ms = NULL \
                 WHERE id = $1 AND status = 'running' AND lease_owner = $2",
                &[&id, &self.instance],
            )?;
            if n != 1 {
                return Ok(false);
            }
            tx.execute(
                "INSERT INTO results (job_id, result, series, codec, result_sha256, \
                 series_sha256) VALUES ($1, $2, $3, $4, $5, $6)",
                &[
                    &id,
                    &result.bytes,
                    &series.as_ref().map(|p| &p.bytes),
                    &packed::ZSTD,
                    &result.sha256,
                    &series.as_ref().map(|p| &p.sha256),
                ],
            )?;
            if let Some(html) = &report {
                tx.execute(
                    "INSERT INTO reports (job_id, html, codec, sha256) VALUES ($1, $2, $3, $4)",
                    &[&id, &html.bytes, &packed::ZSTD, &html.sha256],
                )?;
            }
            notify_end(&mut tx, "done", id)?;
            tx.commit()?;
            Ok(true)
        })
    }

    /// Queued, or running under this instance's lease -> failed.
    pub fn fail(&self, id: &str, problem_json: &str) -> Result<bool, StoreError> {
        self.with(|c| {
            let mut tx = c.transaction()?;
            let n = tx.execute(
                "UPDATE jobs SET status = 'failed', finished_unix_ms = slidecheck_now_ms(), \
                 error_json = $3, lease_owner = NULL, lease_until_ms = NULL WHERE id = $1 \
                 AND (status = 'queued' OR (status = 'running' AND lease_owner = $2))",
                &[&id, &self.instance, &problem_json],
            )?;
            if n == 1 {
                notify_end(&mut tx, "failed", id)?;
            }
            tx.commit()?;
            Ok(n == 1)
        })
    }

    /// Queued or running (on any instance) -> cancelled; the status it had.
    /// The instance running it hears of it through the ends channel.
    pub fn cancel(&self, id: &str, progress: f64) -> Result<Option<JobStatus>, StoreError> {
        if !storable(id) {
            return Ok(None);
        }
        self.with(|c| {
            let mut tx = c.transaction()?;
            let before: Option<String> = tx
                .query_opt("SELECT status FROM jobs WHERE id = $1 FOR UPDATE", &[&id])?
                .map(|r| r.get(0));
            let was = match before.as_deref().and_then(JobStatus::parse) {
                Some(s @ (JobStatus::Queued | JobStatus::Running)) => {
                    tx.execute(
                        "UPDATE jobs SET status = 'cancelled', \
                         finished_unix_ms = slidecheck_now_ms(), progress = $2, \
                         lease_owner = NULL, lease_until_ms = NULL WHERE id = $1",
                        &[&id, &progress],
                    )?;
                    notify_end(&mut tx, "cancelled", id)?;
                    Some(s)
                }
                _ => None,
            };
            tx.commit()?;
            Ok(was)
        })
    }

    /// Done -> queued with its documents deleted (they were damaged).
    pub fn requeue_damaged(&self, id: &str) -> Result<bool, StoreError> {
        self.with(|c| {
            let mut tx = c.transaction()?;
            let n = tx.execute(
                "UPDATE jobs SET status = 'queued', started_unix_ms = NULL, \
                 finished_unix_ms = NULL WHERE id = $1 AND status = 'done'",
                &[&id],
            )?;
            if n == 1 {
                tx.execute("DELETE FROM results WHERE job_id = $1", &[&id])?;
                tx.execute("DELETE FROM reports WHERE job_id = $1", &[&id])?;
                tx.execute("SELECT pg_notify($1, '')", &[&QUEUED_CHANNEL])?;
            }
            tx.commit()?;
            Ok(n == 1)
        })
    }

    /// Running under this instance's lease -> queued (shutdown).
    pub fn requeue(&self, id: &str) -> Result<bool, StoreError> {
        self.with(|c| {
            let mut tx = c.transaction()?;
            let n = tx.execute(
                "UPDATE jobs SET status = 'queued', started_unix_ms = NULL, \
                 lease_owner = NULL, lease_until_ms = NULL \
                 WHERE id = $1 AND status = 'running' AND lease_owner = $2",
                &[&id, &self.instance],
            )?;
            if n == 1 {
                tx.execute("SELECT pg_notify($1, '')", &[&QUEUED_CHANNEL])?;
            }
            tx.commit()?;
            Ok(n == 1)
        })
    }

    /// At start: the jobs of instances that died (their leases ran out) are
    /// queued again. Nothing is handed to this process: the queue is the
    /// database's, and its workers claim from it.
    pub fn recover_unfinished(&self) -> Result<Vec<JobRow>, StoreError> {
        let taken = self.take_over_expired()?;
        if !taken.is_empty() {
            tracing::info!(
                jobs = taken.len(),
                "re-queued jobs of instances that stopped"
            );
        }
        Ok(Vec::new())
    }

    /// Deletes finished jobs that ended before `cutoff_unix_ms` (their
    /// inputs, results and reports go with them: `ON DELETE CASCADE`), at
    /// most `batch` per statement.
    pub fn purge_finished_before(
        &self,
        cutoff_unix_ms: i64,
        batch: usize,
    ) -> Result<usize, StoreError> {
        let mut total = 0;
        loop {
            let n = self.with(|c| {
                c.execute(
                    "DELETE FROM jobs WHERE id IN (SELECT id FROM jobs \
                     WHERE status IN ('done', 'failed', 'cancelled') \
                     AND finished_unix_ms < $1 LIMIT $2)",
                    &[&cutoff_unix_ms, &(batch as i64)],
                )
            })? as usize;
            total += n;
            if n < batch.max(1) {
                return Ok(total);
            }
        }
    }

    pub fn count_by_status(&self) -> Result<Vec<(JobStatus, i64)>, StoreError> {
        let rows =
            self.with(|c| c.query("SELECT status, COUNT(*) FROM jobs GROUP BY status", &[]))?;
        let mut out: Vec<(JobStatus, i64)> = JobStatus::ALL.iter().map(|&s| (s, 0)).collect();
        for r in rows {
            let s: String = r.get(0);
            if let Some(slot) = out.iter_mut().find(|(k, _)| k.as_str() == s) {
                slot.1 = r.get(1);
            }
        }
        Ok(out)
    }

    pub fn owner(&self, id: &str) -> Result<Option<Option<String>>, StoreError> {
        if !storable(id) {
            return Ok(None);
        }
        self.with(|c| {
            Ok(c.query_opt("SELECT owner FROM jobs WHERE id = $1", &[&id])?
                .map(|r| r.get(0)))
        })
    }

    pub fn claim(&self, id: &str, owner: &str) -> Result<(), StoreError> {
        self.with(|c| c.execute("UPDATE jobs SET owner = $2 WHERE id = $1", &[&id, &owner]))?;
        Ok(())
    }

    pub fn has_keys(&self) -> Result<bool, StoreError> {
        self.with(|c| {
            Ok(c.query_one("SELECT EXISTS (SELECT 1 FROM keys)", &[])?
                .get(0))
        })
    }

    pub fn key(&self, id: &str) -> Result<Option<(KeyRow, String)>, StoreError> {
        self.with(|c| {
            c.query_opt(
                &format!("SELECT {KEY_COLUMNS}, hash FROM keys WHERE id = $1"),
                &[&id],
            )?
            .map(|r| Ok((row_to_key(&r)?, r.try_get(5)?)))
            .transpose()
        })
    }

    pub fn insert_key(&self, row: &KeyRow, hash: &str) -> Result<(), StoreError> {
        self.with(|c| {
            c.execute(
                "INSERT INTO keys (id, name, role, hash, created_unix_ms) \
                 VALUES ($1, $2, $3, $4, $5)",
                &[
                    &row.id,
                    &row.name,
                    &row.role.as_str(),
                    &hash,
                    &row.created_unix_ms,
                ],
            )
        })?;
        Ok(())
    }

    pub fn keys(&self) -> Result<Vec<KeyRow>, StoreError> {
        self.with(|c| {
            c.query(
                &format!("SELECT {KEY_COLUMNS} FROM keys ORDER BY created_unix_ms, seq"),
                &[],
            )?
            .iter()
            .map(row_to_key)
            .collect()
        })
    }

    pub fn revoke_key(&self, id: &str, now: i64) -> Result<Option<KeyRow>, StoreError> {
        self.with(|c| {
            c.execute(
                "UPDATE keys SET revoked_unix_ms = $2 WHERE id = $1 AND revoked_unix_ms IS NULL",
                &[&id, &now],
            )?;
            c.query_opt(
                &format!("SELECT {KEY_COLUMNS} FROM keys WHERE id = $1"),
                &[&id],
            )?
            .as_ref()
            .map(row_to_key)
            .transpose()
        })
    }
}

/// False for text PostgreSQL cannot hold (a NUL character): no job has
/// such an id, so a path naming one finds nothing (SQLite looks it up).
fn storable(id: &str) -> bool {
    !id.contains('\0')
}

fn find_reusable(
    c: &mut impl GenericClient,
    kind: &str,
    hash: &str,
    owner: Option<&str>,
) -> Result<Option<JobRow>, postgres::Error> {
    c.query_opt(
        &format!(
            "SELECT {COLUMNS} FROM jobs WHERE kind = $1 AND content_hash = $2 \
             AND owner IS NOT DISTINCT FROM $3 AND status IN ('queued', 'running', 'done') \
             ORDER BY created_unix_ms DESC, seq DESC LIMIT 1"
        ),
        &[&kind, &hash, &owner],
    )?
    .as_ref()
    .map(row_to_job)
    .transpose()
}

/// Tells every instance (at commit) that job `id` ended `status`.
fn notify_end(
    tx: &mut postgres::Transaction<'_>,
    status: &str,
    id: &str,
) -> Result<(), postgres::Error> {
    tx.execute(
        "SELECT pg_notify($1, $2)",
        &[&ENDS_CHANNEL, &format!("{status} {id}")],
    )?;
    Ok(())
}

/// `url` with its database name replaced by `name` (a `postgres://` URL).
pub fn with_dbname(url: &str, name: &str) -> String {
    let (base, query) = match url.split_once('?') {
        Some((b, q)) => (b, format!("?{q}")),
        None => (url, String::new()),
    };
    let scheme_end = base.find("://").map_or(0, |i| i + 3);
    let base = match base[scheme_end..].find('/') {
        Some(i) => &base[..scheme_end + i],
        None => base,
    };
    format!("{base}/{name}{query}")
}

/// Creates the empty database `name` through `admin_url` (a `postgres://`
/// URL of a role that may create databases); its URL. For the tests and
/// benchmarks, which give each service a database of its own.
pub fn create_database(admin_url: &str, name: &str) -> Result<String, StoreError> {
    if !name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_') {
        return Err(StoreError::Migration(format!(
            "not a plain database name: {name}"
        )));
    }
    let mut c = postgres::Client::connect(admin_url, postgres::NoTls).map_err(db)?;
    c.batch_execute(&format!("CREATE DATABASE {name}"))
        .map_err(db)?;
    Ok(with_dbname(admin_url, name))
}

/// Drops database `name` through `admin_url`, closing its connections.
pub fn drop_database(admin_url: &str, name: &str) -> Result<(), StoreError> {
    if !name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_') {
        return Err(StoreError::Migration(format!(
            "not a plain database name: {name}"
        )));
    }
    let mut c = postgres::Client::connect(admin_url, postgres::NoTls).map_err(db)?;
    c.batch_execute(&format!("DROP DATABASE IF EXISTS {name} WITH (FORCE)"))
        .map_err(db)
}

#[cfg(test)]
mod tests;
