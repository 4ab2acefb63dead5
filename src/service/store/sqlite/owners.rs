//! The store's side of API keys and job ownership (schema version 4): who
//! owns a job, reuse scoped to one owner, the keys table, and
//! the unlocked store `slidecheck keys` uses.

use super::{COLUMNS, JobRow, SqliteStore, StoreError, migrate, open_connection, row_to_job};
use crate::service::keys::{KeyRow, Role};
use rusqlite::{OptionalExtension, params};
use std::path::Path;
use std::sync::Mutex;

fn row_to_key(r: &rusqlite::Row<'_>) -> rusqlite::Result<KeyRow> {
    Ok(KeyRow {
        id: r.get(0)?,
        name: r.get(1)?,
        role: Role::parse(&r.get::<_, String>(2)?),
        created_unix_ms: r.get(3)?,
        revoked_unix_ms: r.get(4)?,
    })
}

const KEY_COLUMNS: &str = "id, name, role, created_unix_ms, revoked_unix_ms";

impl SqliteStore {
    /// The store of `dir/slidecheck.sqlite3` without the directory's lock,
    /// so that it works beside a running service (SQLite lets two processes
    /// share a WAL database). For the keys table only: running jobs stays
    /// with the one service holding the lock.
    pub fn open_unlocked(dir: &Path) -> Result<SqliteStore, StoreError> {
        std::fs::create_dir_all(dir).map_err(|source| StoreError::Dir {
            path: dir.to_path_buf(),
            source,
        })?;
        let path = dir.join(super::SQLITE_FILE);
        let mut c = open_connection(&path)?;
        migrate(&mut c, &path)?;
        Ok(SqliteStore {
            _lock: None,
            path,
            dir: dir.to_path_buf(),
            writer: Mutex::new(c),
            readers: Mutex::new(Vec::new()),
            fault: Mutex::new(None),
            queue: std::sync::OnceLock::new(),
        })
    }

    /// True once any API key was created (revoked ones too).
    pub fn has_keys(&self) -> Result<bool, StoreError> {
        self.read(|c| c.query_row("SELECT EXISTS (SELECT 1 FROM keys)", [], |r| r.get(0)))
    }

    /// Key `id` with the SHA-256 of its secret, if there is one.
    pub fn key(&self, id: &str) -> Result<Option<(KeyRow, String)>, StoreError> {
        self.read(|c| {
            c.query_row(
                &format!("SELECT {KEY_COLUMNS}, hash FROM keys WHERE id = ?1"),
                [id],
                |r| Ok((row_to_key(r)?, r.get::<_, String>(5)?)),
            )
            .optional()
        })
    }

    /// Stores a new key as its row and the hash of its secret.
    pub fn insert_key(&self, row: &KeyRow, hash: &str) -> Result<(), StoreError> {
        self.write(|c| {
            c.execute(
                "INSERT INTO keys (id, name, role, hash, created_unix_ms) \
                 VALUES (?1, ?2, ?3, ?4, ?5)",
                params![
                    row.id,
                    row.name,
                    row.role.as_str(),
                    hash,
                    row.created_unix_ms
                ],
            )
        })?;
        Ok(())
    }

    /// Every key, oldest first.
    pub fn keys(&self) -> Result<Vec<KeyRow>, StoreError> {
        self.read(|c| {
            let mut st = c.prepare(&format!(
                "SELECT {KEY_COLUMNS} FROM keys ORDER BY created_unix_ms, rowid"
            ))?;
            let rows = st.query_map([], row_to_key)?;
            rows.collect()
        })
    }

    /// Revokes key `id` at `now` unless it already was; its row as it now
    /// is, `None` when there is no such key.
    pub fn revoke_key(&self, id: &str, now: i64) -> Result<Option<KeyRow>, StoreError> {
        self.write(|c| {
            c.execute(
                "UPDATE keys SET revoked_unix_ms = ?2 WHERE id = ?1 AND revoked_unix_ms IS NULL",
                params![id, now],
            )?;
            c.query_row(
                &format!("SELECT {KEY_COLUMNS} FROM keys WHERE id = ?1"),
                [id],
                row_to_key,
            )
            .optional()
        })
    }

    /// The owner of job `id`: `None` when there is no such job,
    /// `Some(None)` for a job submitted without a key.
    pub fn owner(&self, id: &str) -> Result<Option<Option<String>>, StoreError> {
        self.read(|c| {
            c.query_row("SELECT owner FROM jobs WHERE id = ?1", [id], |r| r.get(0))
                .optional()
        })
    }

    /// Gives a new job to key `owner`. Done right after [`SqliteStore::insert`],
    /// before the job is queued or answered: if the process dies between the
    /// two, the job is left owned by no key, which only an admin sees.
    pub fn claim(&self, id: &str, owner: &str) -> Result<(), StoreError> {
        self.write(|c| {
            c.execute(
                "UPDATE jobs SET owner = ?2 WHERE id = ?1",
                params![id, owner],
            )
        })?;
        Ok(())
    }

    /// [`SqliteStore::find_reusable`] among the jobs of one owner (`None`: those
    /// submitted without a key), so that reuse never hands one owner
    /// another's job.
    pub fn find_reusable_owned(
        &self,
        kind: &str,
        hash: &str,
        owner: Option<&str>,
    ) -> Result<Option<JobRow>, StoreError> {
        self.read(|c| {
            c.query_row(
                &format!(
                    "SELECT {COLUMNS} FROM jobs WHERE kind = ?1 AND content_hash = ?2 \
                     AND owner IS ?3 AND status IN ('queued', 'running', 'done') \
                     ORDER BY created_unix_ms DESC, rowid DESC LIMIT 1"
                ),
                params![kind, hash, owner],
                row_to_job,
            )
            .optional()
        })
    }
}
