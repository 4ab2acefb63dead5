//! The queue shared by every instance on one database.
//!
//! - A worker claims the next job with `SELECT … FOR UPDATE SKIP LOCKED`:
//!   the oldest queued job of the client served least recently (a turn
//!   number in `queue_clients`), so that the queue is fair between clients
//!   as the in-memory one is; concurrent claims skip each other's rows.
//! - The claim writes a lease: this instance's id and an expiry on the
//!   database's clock. The instance's heartbeat renews its leases; an
//!   instance that dies stops renewing, and any instance's sweep
//!   ([`PgStore::take_over_expired`]) puts its jobs back in the queue.
//! - A job's end is stored only by its lease holder (a conditional
//!   `UPDATE`, see [`PgStore::finish_done`]): a job taken over from an
//!   instance thought dead ends once, with one result.
//! - Job ends and new jobs are announced with `NOTIFY` ([`super::ENDS_CHANNEL`],
//!   [`super::QUEUED_CHANNEL`]); each instance's [`Listener`] hears them
//!   (`?wait`, idle workers, a cancel of a job running here).

use super::{COLUMNS, PgStore, QUEUED_CHANNEL, db, row_to_job};
use crate::service::store::{JobRow, StoreError};
use std::time::Duration;

/// Key of the advisory lock submissions take in turn (the queue's caps).
pub const SUBMIT_LOCK: i64 = 0x5C1D_EC4E_0002;
/// First key of the advisory lock an instance's check claims take in turn
/// (the second is the instance's).
const CHECK_CLAIM_LOCK: i32 = 0x5C1D_0003;

/// A notice from another instance (or this one), as the listener hears it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Notice {
    /// Job `id` ended with `status`.
    Ended { status: String, id: String },
    /// A job of `kind` was queued (`None`: jobs of any kind): idle job
    /// threads of its lane look.
    Queued { kind: Option<String> },
}

impl PgStore {
    /// How long a lease holds without a heartbeat.
    pub fn lease(&self) -> Duration {
        Duration::from_millis(self.lease_ms as u64)
    }

    /// Takes the next job for this instance, running under its lease, with
    /// the client it is fair to; `None` when nothing is queued. `checks`:
    /// a job of one of the `many_rides` kinds (for a check thread; the
    /// service's check lane), else of another kind (a single ride); a
    /// client's jobs of many rides only while this instance runs fewer than
    /// `client_checks` of them.
    pub fn claim_next(
        &self,
        checks: bool,
        many_rides: &[&str],
        client_checks: usize,
    ) -> Result<Option<(JobRow, String)>, StoreError> {
        self.with(|c| {
            let mut tx = c.transaction()?;
            if checks {
                // This instance's check claims take turns, so that two of
                // them cannot both count a client below its cap.
                tx.execute(
                    "SELECT pg_advisory_xact_lock($1, hashtext($2))",
                    &[&CHECK_CLAIM_LOCK, &self.instance],
                )?;
            }
            let row = tx.query_opt(
                &format!(
                    "WITH next AS (
                         SELECT j.id FROM jobs j
                         LEFT JOIN queue_clients q ON q.client = j.client
                         WHERE j.status = 'queued' AND (j.kind = ANY($5)) = $2
                         AND (NOT $2 OR (SELECT COUNT(*) FROM jobs r
                              WHERE r.status = 'running' AND r.kind = ANY($5)
                              AND r.client = j.client AND r.lease_owner = $1) < $4)
                         ORDER BY COALESCE(q.served, 0), j.seq
                         LIMIT 1
                         FOR UPDATE OF j SKIP LOCKED
                     )
                     UPDATE jobs SET status = 'running', started_unix_ms = slidecheck_now_ms(),
                         attempts = attempts + 1, lease_owner = $1,
                         lease_until_ms = slidecheck_now_ms() + $3
                     FROM next WHERE jobs.id = next.id
                     RETURNING {}, jobs.client",
                    COLUMNS
                        .split(", ")
                        .map(|c| format!("jobs.{c}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                &[
                    &self.instance,
                    &checks,
                    &self.lease_ms,
                    &(client_checks as i64),
                    &many_rides,
                ],
            )?;
            let Some(row) = row else {
                return Ok(None);
            };
            let client: String = row.get(10);
            tx.execute(
                "INSERT INTO queue_clients (client, served) VALUES ($1, nextval('queue_turns')) \
                 ON CONFLICT (client) DO UPDATE SET served = excluded.served",
                &[&client],
            )?;
            tx.commit()?;
            Ok(Some((row_to_job(&row)?, client)))
        })
    }

    /// Renews this instance's leases; the ids of the jobs it still holds
    /// (a job cancelled or taken over meanwhile is not among them).
    pub fn renew_leases(&self) -> Result<Vec<String>, StoreError> {
        let rows = self.with(|c| {
            c.query(
                "UPDATE jobs SET lease_until_ms = slidecheck_now_ms() + $2 \
                 WHERE status = 'running' AND lease_owner = $1 RETURNING id",
                &[&self.instance, &self.lease_ms],
            )
        })?;
        Ok(rows.iter().map(|r| r.get(0)).collect())
    }

    /// Puts the running jobs whose lease ran out (their instance died or
    /// lost the database for longer than a lease) back in the queue; their
    /// ids.
    pub fn take_over_expired(&self) -> Result<Vec<String>, StoreError> {
        let ids: Vec<String> = self.with(|c| {
            let mut tx = c.transaction()?;
            let rows = tx.query(
                "UPDATE jobs SET status = 'queued', started_unix_ms = NULL, \
                 lease_owner = NULL, lease_until_ms = NULL \
                 WHERE status = 'running' AND lease_until_ms < slidecheck_now_ms() \
                 RETURNING id",
                &[],
            )?;
            if !rows.is_empty() {
                tx.execute("SELECT pg_notify($1, '')", &[&QUEUED_CHANNEL])?;
            }
            tx.commit()?;
            Ok(rows.iter().map(|r| r.get(0)).collect())
        })?;
        if !ids.is_empty() {
            tracing::warn!(jobs = ids.len(), "took over jobs whose lease ran out");
        }
        Ok(ids)
    }

    /// Jobs queued, across all instances.
    pub fn queued(&self) -> Result<usize, StoreError> {
        self.with(|c| {
            let n: i64 = c
                .query_one("SELECT COUNT(*) FROM jobs WHERE status = 'queued'", &[])?
                .get(0);
            Ok(n as usize)
        })
    }

    /// Jobs of `client` queued, across all instances.
    pub fn queued_by(&self, client: &str) -> Result<usize, StoreError> {
        self.with(|c| {
            let n: i64 = c
                .query_one(
                    "SELECT COUNT(*) FROM jobs WHERE status = 'queued' AND client = $1",
                    &[&client],
                )?
                .get(0);
            Ok(n as usize)
        })
    }

    /// A connection listening to the queue's channels.
    pub fn listen(&self) -> Result<Listener, StoreError> {
        let mut client = self.pool.connect()?;
        client
            .batch_execute(&format!(
                "LISTEN {}; LISTEN {}",
                super::ENDS_CHANNEL,
                QUEUED_CHANNEL
            ))
            .map_err(db)?;
        Ok(Listener {
            client: Some(client),
        })
    }
}

/// A connection of its own that hears the queue's notices.
pub struct Listener {
    client: Option<postgres::Client>,
}

impl Listener {
    /// The notices heard within `wait` (none when nothing came); an error
    /// when the connection is lost (make a new listener).
    pub fn next(&mut self, wait: Duration) -> Result<Vec<Notice>, StoreError> {
        let Some(client) = self.client.as_mut() else {
            return Ok(Vec::new());
        };
        use postgres::fallible_iterator::FallibleIterator;
        let mut notes = client.notifications();
        let first = notes.timeout_iter(wait).next().map_err(db)?;
        let mut out: Vec<Notice> = first.iter().map(notice).collect();
        if first.is_some() {
            // What came with it is taken without waiting again.
            let mut more = notes.iter();
            while let Some(n) = more.next().map_err(db)? {
                out.push(notice(&n));
            }
        }
        Ok(out)
    }
}

fn notice(n: &postgres::Notification) -> Notice {
    if n.channel() == QUEUED_CHANNEL {
        let kind = Some(n.payload()).filter(|k| !k.is_empty());
        return Notice::Queued {
            kind: kind.map(String::from),
        };
    }
    let (status, id) = n.payload().split_once(' ').unwrap_or(("", n.payload()));
    Notice::Ended {
        status: status.to_string(),
        id: id.to_string(),
    }
}

impl Drop for Listener {
    fn drop(&mut self) {
        if let Some(c) = self.client.take() {
            super::pool::drop_off_runtime(vec![c]);
        }
    }
}

#[cfg(test)]
impl PgStore {
    /// The columns of `table`, in order (the schema conformance test).
    pub(in crate::service::store) fn table_columns(
        &self,
        table: &str,
    ) -> Result<Vec<String>, StoreError> {
        let rows = self.with(|c| {
            c.query(
                "SELECT column_name::TEXT FROM information_schema.columns \
                 WHERE table_schema = current_schema() AND table_name = $1 \
                 ORDER BY ordinal_position",
                &[&table],
            )
        })?;
        Ok(rows.iter().map(|r| r.get(0)).collect())
    }
}
