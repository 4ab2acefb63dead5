//! The queue as the job engine sees it, one interface over both backends:
//! a new job stored with the queue's caps checked, the next job of a lane
//! claimed (and marked running), leases renewed and taken over, notices
//! heard. SQLite keeps its queue in this process's memory
//! ([`crate::service::queue::JobQueue`], filled from the database at start);
//! PostgreSQL keeps it in the database, shared by every instance
//! ([`super::pg::queue`]). The engine ([`crate::service::jobs`]) does not ask
//! which.

use super::{JobRow, Store, StoreError};
use crate::service::jobs::JobKind;
use crate::service::queue::{Lane, Lease};
use std::time::Duration;

/// A new job, as [`Store::enqueue`] stores it.
pub struct NewJob<'a> {
    pub id: &'a str,
    pub kind: JobKind,
    pub content_hash: &'a str,
    pub input: &'a str,
    /// `design.name` of the input, when it is a string.
    pub design_name: Option<&'a str>,
    /// SHA-256 of the input's `design` as canonical JSON
    /// ([`super::packed::design_sha256`]).
    pub design_sha256: Option<&'a str>,
    pub owner: Option<&'a str>,
    /// Whom the queue is fair to.
    pub client: &'a str,
}

/// The queue's bounds.
#[derive(Debug, Clone, Copy)]
pub struct Caps {
    /// Jobs that may be queued in all (at submission).
    pub capacity: usize,
    /// Jobs one client may have queued (at submission).
    pub share: usize,
    /// Jobs of many rides this process runs at once (at claim; on a shared
    /// queue, the instance's check threads bound them).
    pub check_jobs: usize,
    /// Jobs of many rides of one client this process runs at once (at claim).
    pub client_checks: usize,
}

/// What [`Store::enqueue`] did.
#[derive(Debug)]
pub enum Enqueued {
    /// Stored and queued.
    New(JobRow),
    /// A live job with the same input and owner was there: that one.
    Existing(JobRow),
    /// The queue holds `capacity` jobs.
    QueueFull,
    /// The client holds its share.
    ShareFull,
}

/// A job claimed by [`Store::claim_next`]: running under this process, with
/// the client it is fair to.
pub struct Claimed {
    pub row: JobRow,
    pub client: String,
    /// Held until the job has run: the in-memory queue's count of the
    /// client's running jobs of many rides (`None` on a shared queue, which
    /// counts running rows).
    pub lease: Option<Lease>,
}

/// Why [`Store::claim_next`] took no job.
#[derive(Debug)]
pub struct ClaimError {
    /// The job taken from the queue whose start could not be stored on a
    /// full disk: it ends `failed` rather than wait (`None`: any job taken
    /// is back in the queue).
    pub unstartable: Option<String>,
    pub error: StoreError,
}

/// A notice heard on a shared queue (another instance's, or this one's).
pub use super::pg::queue::Notice;

/// Where notices of a shared queue are heard.
pub use super::pg::queue::Listener;

impl Store {
    /// Starts the queue with `caps`: SQLite's is filled with every accepted
    /// job that had not finished (set back to queued), oldest first;
    /// PostgreSQL's jobs whose lease ran out are taken over. How many jobs
    /// were queued again.
    pub fn start_queue(&self, caps: Caps) -> Result<usize, StoreError> {
        match self {
            Store::Sqlite(s) => s.start_queue(caps),
            Store::Postgres(p) => p.take_over_expired().map(|ids| ids.len()),
        }
    }

    /// The live job of the same kind, input and owner, or `job` stored and
    /// queued if the queue and the client's share have room. `held`: whether
    /// a running job is held by a worker of this process (on a store of
    /// one process, a running row no worker holds has no stored end and is
    /// not reused: it runs again after a restart).
    pub fn enqueue(
        &self,
        job: &NewJob<'_>,
        caps: Caps,
        held: &dyn Fn(&str) -> bool,
    ) -> Result<Enqueued, StoreError> {
        match self {
            Store::Sqlite(s) => s.enqueue(job, held),
            Store::Postgres(p) => p.enqueue(job, Some(caps)),
        }
    }

    /// The live job of the same kind, input and owner that
    /// [`Store::enqueue`] would answer with (`held` as there), or `None`.
    pub fn reusable(
        &self,
        kind: JobKind,
        content_hash: &str,
        owner: Option<&str>,
        held: &dyn Fn(&str) -> bool,
    ) -> Result<Option<JobRow>, StoreError> {
        match self {
            Store::Sqlite(s) => s.reusable(kind.as_str(), content_hash, owner, held),
            Store::Postgres(p) => p.find_reusable_owned(kind.as_str(), content_hash, owner),
        }
    }

    /// The next job of `lane` in the queue's turn, marked running (on a
    /// shared queue under this instance's lease); `None` when there is none.
    pub fn claim_next(&self, lane: Lane, caps: Caps) -> Result<Option<Claimed>, ClaimError> {
        match self {
            Store::Sqlite(s) => s.claim_next(lane),
            Store::Postgres(p) => {
                let many_rides = JobKind::of_lane(Lane::Check);
                p.claim_next(lane == Lane::Check, &many_rides, caps.client_checks)
                    .map(|c| {
                        c.map(|(row, client)| Claimed {
                            row,
                            client,
                            lease: None,
                        })
                    })
                    .map_err(|error| ClaimError {
                        unstartable: None,
                        error,
                    })
            }
        }
    }

    /// How long a lease on a running job holds without renewal; `None` for
    /// a store of one process, whose jobs hold no leases.
    pub fn lease(&self) -> Option<Duration> {
        match self {
            Store::Sqlite(_) => None,
            Store::Postgres(p) => Some(p.lease()),
        }
    }

    /// Renews this process's leases: the ids of the jobs it still holds (a
    /// job cancelled or taken over meanwhile is not among them). Empty
    /// without leases.
    pub fn renew_leases(&self) -> Result<Vec<String>, StoreError> {
        match self {
            Store::Sqlite(_) => Ok(Vec::new()),
            Store::Postgres(p) => p.renew_leases(),
        }
    }

    /// Puts the running jobs whose lease ran out back in the queue; their ids.
    pub fn take_over_expired(&self) -> Result<Vec<String>, StoreError> {
        match self {
            Store::Sqlite(_) => Ok(Vec::new()),
            Store::Postgres(p) => p.take_over_expired(),
        }
    }

    /// A listener to the notices of other processes on the same queue;
    /// `None` when no other process shares it.
    pub fn listen(&self) -> Result<Option<Listener>, StoreError> {
        match self {
            Store::Sqlite(_) => Ok(None),
            Store::Postgres(p) => p.listen().map(Some),
        }
    }

    /// Whether `client` holds its share of the queue's places already (on a
    /// shared queue, counted across instances): new work from it would be
    /// refused.
    pub fn share_full(&self, client: &str, caps: Caps) -> Result<bool, StoreError> {
        match self {
            Store::Sqlite(s) => Ok(s.share_full(client)),
            Store::Postgres(p) => Ok(p.queued_by(client)? >= caps.share),
        }
    }

    /// Jobs waiting in the queue (a shared queue's across instances).
    pub fn queue_depth(&self) -> Result<usize, StoreError> {
        match self {
            Store::Sqlite(s) => Ok(s.queued()),
            Store::Postgres(p) => p.queued(),
        }
    }

    /// Stops handing out jobs of an in-memory queue (the service is
    /// stopping); a shared queue's stay for the other instances.
    pub fn close_queue(&self) {
        if let Store::Sqlite(s) = self {
            s.close_queue();
        }
    }
}
