//! SQLite's queue: in this process's memory ([`JobQueue`], fair between
//! clients), filled from the database at start with every job accepted and
//! not finished, and behind the same calls as the shared queue
//! ([`crate::service::store::queue`]).

use super::SqliteStore;
use crate::service::queue::{Full, JobQueue, Lane};
use crate::service::store::queue::{Caps, ClaimError, Claimed, Enqueued, NewJob};
use crate::service::store::{JobRow, JobStatus, StoreError};
use std::sync::Arc;

impl SqliteStore {
    fn job_queue(&self) -> Option<&Arc<JobQueue>> {
        self.queue.get()
    }

    /// Makes the queue with `caps` and fills it with every accepted job that
    /// had not finished, set back to queued, oldest first; how many.
    pub fn start_queue(&self, caps: Caps) -> Result<usize, StoreError> {
        let unfinished = self.recover_unfinished()?;
        let queue = self.queue.get_or_init(|| {
            Arc::new(JobQueue::new(
                caps.capacity,
                caps.share,
                caps.check_jobs,
                caps.client_checks,
            ))
        });
        for job in &unfinished {
            queue.push_recovered(job.id.clone(), job.kind.lane());
        }
        Ok(unfinished.len())
    }

    /// See [`crate::service::store::Store::enqueue`]: the reusable job of
    /// the owner, else a place in the queue, the job stored (and given to
    /// its owner) and queued.
    pub fn enqueue(
        &self,
        job: &NewJob<'_>,
        held: &dyn Fn(&str) -> bool,
    ) -> Result<Enqueued, StoreError> {
        if let Some(row) = self.reusable(job.kind.as_str(), job.content_hash, job.owner, held)? {
            return Ok(Enqueued::Existing(row));
        }
        let Some(queue) = self.job_queue() else {
            return Ok(Enqueued::QueueFull);
        };
        let slot = match queue.try_reserve(job.client) {
            Ok(slot) => slot,
            Err(Full::Queue) => return Ok(Enqueued::QueueFull),
            Err(Full::Share(_)) => return Ok(Enqueued::ShareFull),
        };
        let row = self.insert(job)?;
        if let Some(owner) = job.owner {
            self.claim(job.id, owner)?;
        }
        slot.push(job.id.to_string(), job.kind.lane());
        Ok(Enqueued::New(row))
    }

    /// The owner's live job of this kind and input: queued, done, or
    /// running and `held` by a worker of this process (a running row no
    /// worker holds has no stored end: it runs again after a restart).
    pub fn reusable(
        &self,
        kind: &str,
        content_hash: &str,
        owner: Option<&str>,
        held: &dyn Fn(&str) -> bool,
    ) -> Result<Option<JobRow>, StoreError> {
        Ok(self
            .find_reusable_owned(kind, content_hash, owner)?
            .filter(|r| r.status != JobStatus::Running || held(&r.id)))
    }

    /// Whether `client` holds its share of the queue's places already.
    pub fn share_full(&self, client: &str) -> bool {
        self.job_queue().is_some_and(|q| q.share_full(client))
    }

    /// The next job of `lane` in the queue's turn, marked running; a job
    /// cancelled while it waited is passed over. A job whose start cannot
    /// be stored goes back in the queue, but on a full disk it is given to
    /// the caller to end `failed` ([`ClaimError::unstartable`]).
    pub fn claim_next(&self, lane: Lane) -> Result<Option<Claimed>, ClaimError> {
        let Some(queue) = self.job_queue() else {
            return Ok(None);
        };
        while let Some((id, lease)) = queue.try_pop(lane) {
            let started = self
                .mark_running(&id)
                .and_then(|ok| if ok { self.get(&id) } else { Ok(None) });
            match started {
                Ok(Some(row)) => {
                    return Ok(Some(Claimed {
                        row,
                        client: lease.client.clone(),
                        lease: Some(lease),
                    }));
                }
                Ok(None) => continue,
                Err(error) if error.is_full() => {
                    return Err(ClaimError {
                        unstartable: Some(id),
                        error,
                    });
                }
                Err(error) => {
                    // Still queued in storage: back in the queue.
                    queue.push_recovered(id, lane);
                    return Err(ClaimError {
                        unstartable: None,
                        error,
                    });
                }
            }
        }
        Ok(None)
    }

    /// Jobs waiting in the queue.
    pub fn queued(&self) -> usize {
        self.job_queue().map_or(0, |q| q.len())
    }

    /// Stops handing out jobs: the service is stopping. Jobs still queued
    /// stay `queued` in storage and run after the next start.
    pub fn close_queue(&self) {
        if let Some(q) = self.job_queue() {
            q.close();
        }
    }

    /// Takes a cancelled job out of the queue.
    pub fn dequeue(&self, id: &str) {
        if let Some(q) = self.job_queue() {
            q.remove(id);
        }
    }

    /// Queues a job set back to `queued` in storage (its stored documents
    /// were damaged) to run again.
    pub fn requeue_in_memory(&self, id: &str, lane: Lane) {
        if let Some(q) = self.job_queue() {
            q.push_recovered(id.to_string(), lane);
        }
    }
}

#[cfg(test)]
impl SqliteStore {
    /// The columns of `table`, in order (the schema conformance test).
    pub(in crate::service::store) fn table_columns(
        &self,
        table: &str,
    ) -> Result<Vec<String>, StoreError> {
        self.read(|c| {
            let mut st = c.prepare(&format!("PRAGMA table_info({table})"))?;
            let names = st.query_map([], |r| r.get::<_, String>(1))?;
            names.collect()
        })
    }
}
