//! The job engine: submission (validate, deduplicate, store with the
//! queue's caps), the job threads claiming by lane, progress, cancel,
//! recovery after a restart and shutdown, over either store through one
//! interface ([`crate::service::store::queue`]). Storage is the truth for a
//! job's status; progress lives here.
//!
//! A job has a [`JobKind`] ([`kind`]): a type with its request parser,
//! canonical text and runner; everything else is the engine's, the same for
//! every kind.

/// The acceptance-check job: request within the service's caps, run, report.
pub mod check;
/// The job threads' loop, the heartbeat and the listener.
mod claims;
/// Measured runs against a design: the comparison job.
pub mod comparison;
/// Two revisions of a design compared: the diff job.
pub mod diff;
/// A job kind of the unit tests only.
#[cfg(test)]
mod echo;
/// The job kinds, their content hash and what a run leaves.
pub mod kind;
/// The simulation job: request, run.
pub mod simulation;
/// The worker threads and their observer.
mod worker;

pub use kind::JobKind;

use super::config::Config;
use super::gate::RideGate;
use super::metrics::{Gauges, Metrics};
use super::problem::Problem;
use super::queue::Lane;
use super::store::queue::{Caps, Enqueued, NewJob};
use super::store::{self, JobRow, JobStatus, ListPlace, ListQuery, Store, StoreError};
use crate::input::FieldError;
use serde_json::Value;
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use tokio::sync::broadcast;
pub use worker::JobCtl;
use worker::Stop;

/// Why the job service could not start.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    #[error("storage: {0}")]
    Store(#[from] StoreError),
    #[error("cannot start the worker threads: {0}")]
    Threads(std::io::Error),
}

/// The per-job caps.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Wall-clock cap per simulation job (s).
    pub job_wall_time_s: f64,
    /// Cap per check job (s): on the time its rides held the workers over
    /// the number of workers, the time it would take alone (time spent
    /// waiting for turns behind other clients' rides does not count).
    pub check_wall_time_s: f64,
    /// Cap on `options.max_time_s` (s).
    pub max_sim_time_s: f64,
    /// Most rides in one check.
    pub max_check_rides: usize,
}

impl Limits {
    /// Reports `options.max_time_s` above the service's cap.
    pub fn cap_sim_time(&self, o: &crate::sim::SimOptions, errors: &mut Vec<FieldError>) {
        if o.max_time_s > self.max_sim_time_s {
            errors.push(FieldError {
                field: "options.max_time_s".into(),
                message: format!(
                    "must be at most {} s on this service, got {}",
                    self.max_sim_time_s, o.max_time_s
                ),
            });
        }
    }
}

/// What the workers and the handlers share.
pub struct Shared {
    store: Store,
    /// The queue's bounds, checked by the store at submission and claim.
    caps: Caps,
    /// Set when the service starts stopping: the job threads end.
    closed: AtomicBool,
    running: Mutex<HashMap<String, Arc<JobCtl>>>,
    metrics: Arc<Metrics>,
    limits: Limits,
    /// Turns at the CPU, ride by ride, fair between clients: every ride
    /// (a single ride's job, or one ride of a check) takes one.
    gate: RideGate,
    busy: AtomicUsize,
    /// The id of every job that ends; `?wait` listens.
    finished: broadcast::Sender<String>,
    /// Jobs that ended `failed` but whose end could not be stored yet (a
    /// full disk): id -> (problem JSON, end time). Answered from here, and
    /// written by the flusher thread once storage takes writes again.
    unstored: Mutex<HashMap<String, (String, i64)>>,
    /// Wake-ups of the idle job threads.
    turns: claims::Turns,
    /// JSON bodies this process accepted lately, by their bytes.
    known: Mutex<KnownBodies>,
}

/// The JSON bodies this process accepted lately: the SHA-256 of a body's
/// kind and bytes -> the content hash of the request it holds. A body sent
/// again byte for byte is found here before it is parsed, and so answered
/// with its job, or refused, for the cost of hashing its bytes.
#[derive(Default)]
struct KnownBodies {
    hashes: HashMap<[u8; 32], String>,
    /// The keys in the order they came, the oldest forgotten first.
    order: std::collections::VecDeque<[u8; 32]>,
}

/// Bodies remembered: a few hundred KiB of keys and hashes.
const KNOWN_BODIES: usize = 4096;

impl KnownBodies {
    fn key(kind: JobKind, bytes: &[u8]) -> [u8; 32] {
        let mut h = Sha256::new();
        h.update(kind.as_str().as_bytes());
        h.update([0]);
        h.update(bytes);
        h.finalize().into()
    }

    fn remember(&mut self, key: [u8; 32], hash: &str) {
        if self.hashes.insert(key, hash.to_string()).is_none() {
            self.order.push_back(key);
            while self.order.len() > KNOWN_BODIES {
                if let Some(old) = self.order.pop_front() {
                    self.hashes.remove(&old);
                }
            }
        }
    }
}

/// Ends remembered for slow listeners; beyond it they are told they lagged.
const ENDED_BACKLOG: usize = 1024;

impl Shared {
    fn is_closed(&self) -> bool {
        self.closed.load(Ordering::SeqCst)
    }

    fn announce_end(&self, id: &str) {
        // No listener is not an error.
        let _ = self.finished.send(id.to_string());
    }

    fn lock_running(&self) -> MutexGuard<'_, HashMap<String, Arc<JobCtl>>> {
        self.running.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn lock_unstored(&self) -> MutexGuard<'_, HashMap<String, (String, i64)>> {
        self.unstored.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// The answer to a submission.
#[derive(Debug)]
pub struct Submitted {
    pub job: JobRow,
    /// True when an identical earlier job was returned instead of a new one.
    pub reused: bool,
}

/// The job service: see the module docs.
pub struct Jobs {
    shared: Arc<Shared>,
    threads: Mutex<Vec<JoinHandle<()>>>,
    workers: usize,
}

static ID_COUNTER: AtomicU64 = AtomicU64::new(0);

/// The length of a job id: [`new_id`]'s 12 bytes in hex.
pub const ID_LEN: usize = 24;

/// Whether `s` has the form of a job id: [`ID_LEN`] lower-case hex digits,
/// as [`new_id`] makes them (and as every stored job has had).
pub fn is_job_id(s: &str) -> bool {
    s.len() == ID_LEN
        && s.bytes()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
}

/// A fresh job id: [`ID_LEN`] hex digits from the time, a counter, the
/// process and the input.
fn new_id(hash: &str) -> String {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let mut h = Sha256::new();
    h.update(nanos.to_le_bytes());
    h.update(ID_COUNTER.fetch_add(1, Ordering::Relaxed).to_le_bytes());
    h.update(std::process::id().to_le_bytes());
    h.update(hash.as_bytes());
    crate::hash::hex(&h.finalize()[..12])
}

impl Jobs {
    /// Opens the job service over `store`: every accepted job that had not
    /// finished is queued again, then the workers start.
    pub fn start(store: Store, config: &Config, metrics: Arc<Metrics>) -> Result<Jobs, StartError> {
        // `check_jobs` checks may run at once, each on a job thread of its
        // own besides the `workers` that stay for single rides; the CPU is
        // shared by the gate's turns.
        let share = ((config.queue_capacity as f64 * config.queue_share).ceil() as usize).max(1);
        let caps = Caps {
            capacity: config.queue_capacity,
            share,
            check_jobs: config.check_jobs,
            client_checks: config.client_checks,
        };
        let requeued = store.start_queue(caps)?;
        if requeued > 0 {
            tracing::info!(jobs = requeued, "re-queueing unfinished jobs");
        }
        let shared = Arc::new(Shared {
            store,
            caps,
            closed: AtomicBool::new(false),
            running: Mutex::new(HashMap::new()),
            metrics,
            limits: Limits {
                job_wall_time_s: config.job_wall_time_s,
                check_wall_time_s: config.check_wall_time_s,
                max_sim_time_s: config
                    .max_sim_time_s
                    .min(crate::sim::options::MAX_MAX_TIME_S),
                max_check_rides: config.max_check_rides,
            },
            gate: RideGate::new(config.workers.max(1)),
            busy: AtomicUsize::new(0),
            finished: broadcast::channel(ENDED_BACKLOG).0,
            unstored: Mutex::new(HashMap::new()),
            turns: claims::Turns::default(),
            known: Mutex::new(KnownBodies::default()),
        });
        let workers = config.workers.max(1);
        // `workers` threads for single rides, `check_jobs` for checks.
        let lanes = std::iter::repeat_n(("worker", Lane::Ride), workers).chain(
            std::iter::repeat_n(("check", Lane::Check), config.check_jobs.max(1)),
        );
        let mut threads = lanes
            .enumerate()
            .map(|(i, (name, lane))| {
                let sh = shared.clone();
                std::thread::Builder::new()
                    .name(format!("slidecheck-{name}-{i}"))
                    .spawn(move || claims::work(&sh, lane))
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(StartError::Threads)?;
        let sh = shared.clone();
        threads.push(
            std::thread::Builder::new()
                .name("slidecheck-flusher".into())
                .spawn(move || worker::flush_unstored(&sh))
                .map_err(StartError::Threads)?,
        );
        threads.extend(claims::start_threads(&shared).map_err(StartError::Threads)?);
        Ok(Jobs {
            shared,
            threads: Mutex::new(threads),
            workers,
        })
    }

    pub fn store(&self) -> &Store {
        &self.shared.store
    }

    pub fn limits(&self) -> Limits {
        self.shared.limits
    }

    /// Validates, then returns an identical stored job of the same `owner`
    /// (an API key's id; `None` without one) or queues a new one owned by it.
    /// Blocking (storage); call it off the async threads.
    /// `client` (its API key, else its address) is whom the queue is fair to.
    /// `text` is the body as sent, stored as the job's input so that its
    /// design is answered as submitted; `None` stores `body` written out.
    pub fn submit(
        &self,
        kind: JobKind,
        body: &Value,
        text: Option<String>,
        client: &str,
        owner: Option<&str>,
    ) -> Result<Submitted, Problem> {
        let resolved = kind
            .resolved(body, &self.shared.limits)
            .map_err(Problem::invalid_input)?;
        let hash = kind.content_hash(&resolved);
        let store = &self.shared.store;
        // While the disk is full, the room left is kept for the ends of the
        // jobs already accepted.
        if store.write_fault().is_some_and(|f| f.full) {
            return Err(Problem::storage_full());
        }
        let id = new_id(&hash);
        // Only a body kept as sent is known by its bytes.
        let as_sent = text.is_some();
        let input = text.unwrap_or_else(|| body.to_string());
        let design_sha256 = store::packed::design_sha256(body);
        let new = NewJob {
            id: &id,
            kind,
            content_hash: &hash,
            input: &input,
            design_name: store::packed::design_name(body),
            design_sha256: design_sha256.as_deref(),
            owner,
            client,
        };
        let caps = self.shared.caps;
        let held = |id: &str| self.shared.lock_running().contains_key(id);
        let enqueued = store.enqueue(&new, caps, &held)?;
        if as_sent && matches!(enqueued, Enqueued::New(_) | Enqueued::Existing(_)) {
            let key = KnownBodies::key(kind, input.as_bytes());
            self.shared
                .known
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .remember(key, &hash);
        }
        match enqueued {
            Enqueued::New(job) => {
                self.shared.turns.wake(Some(kind.lane()));
                Ok(Submitted { job, reused: false })
            }
            Enqueued::Existing(job) => Ok(Submitted { job, reused: true }),
            Enqueued::QueueFull => {
                Err(Problem::queue_full(caps.capacity, self.retry_after_s(kind)))
            }
            Enqueued::ShareFull => Err(Problem::queue_share_full(
                caps.share,
                self.retry_after_s(kind),
            )),
        }
    }

    /// What a JSON body sent as `bytes` gets before it is parsed, if that can
    /// be told from its bytes: the live job of the same owner when this
    /// process accepted these very bytes before (the same answer
    /// [`Jobs::submit`] would give), else a 429 when `client` holds its share
    /// of the queue already. `None`: parse it and [`Jobs::submit`]. Blocking
    /// (storage); call it off the async threads.
    pub fn answer_unparsed(
        &self,
        kind: JobKind,
        bytes: &[u8],
        client: &str,
        owner: Option<&str>,
    ) -> Result<Option<Submitted>, Problem> {
        let key = KnownBodies::key(kind, bytes);
        let known = self
            .shared
            .known
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .hashes
            .get(&key)
            .cloned();
        let store = &self.shared.store;
        if let Some(hash) = known {
            let held = |id: &str| self.shared.lock_running().contains_key(id);
            if let Some(job) = store.reusable(kind, &hash, owner, &held)? {
                return Ok(Some(Submitted { job, reused: true }));
            }
        }
        let caps = self.shared.caps;
        if store.share_full(client, caps)? {
            return Err(Problem::queue_share_full(
                caps.share,
                self.retry_after_s(kind),
            ));
        }
        Ok(None)
    }

    /// When to submit again (s) while the queue is full: it drains at the
    /// pool's pace, its length times the mean job time over the workers,
    /// within 1..60 s.
    fn retry_after_s(&self, kind: JobKind) -> u64 {
        let queued = self
            .shared
            .store
            .queue_depth()
            .unwrap_or(self.shared.caps.capacity);
        let mean_s = self.shared.metrics.mean_job_s(kind.as_str()).unwrap_or(1.0);
        let drain_s = queued as f64 * mean_s / self.workers as f64;
        drain_s.ceil().clamp(1.0, 60.0) as u64
    }

    /// A done job's stored document, read by `read` (`Store::result`,
    /// `Store::series` or `Store::report`). A damaged one is an error, and
    /// the job is queued to run again from its stored input, so that the
    /// next read finds it queued, then done with a sound result.
    pub fn document(
        &self,
        id: &str,
        read: impl FnOnce(&Store, &str) -> Result<Option<String>, StoreError>,
    ) -> Result<Option<String>, StoreError> {
        let sh = &self.shared;
        match read(&sh.store, id) {
            Err(StoreError::Corrupt {
                job, what, reason, ..
            }) => {
                let requeued = sh.store.requeue_damaged(&job)?;
                if requeued {
                    tracing::warn!(job = %job, what, "damaged job queued to run again");
                    sh.turns.wake(None);
                }
                Err(StoreError::Corrupt {
                    job,
                    what,
                    reason,
                    requeued,
                })
            }
            other => other,
        }
    }

    /// The job, or `None` when there is no such id. A job that failed
    /// while its end could not be stored is answered `failed` from memory.
    pub fn get(&self, id: &str) -> Result<Option<JobRow>, StoreError> {
        let mut row = self.shared.store.get(id)?;
        if let Some(job) = row.as_mut() {
            self.with_unstored_end(job);
        }
        Ok(row)
    }

    /// The jobs `q` asks for, newest first, as [`Jobs::get`] answers each,
    /// and the place the next page starts after (`None`: there are no more).
    /// While some ends are only in memory, the status is filtered after
    /// they are applied (a page may then hold fewer than `q.limit`).
    pub fn list(&self, q: &ListQuery<'_>) -> Result<(Vec<JobRow>, Option<ListPlace>), StoreError> {
        let status = q.status;
        let stored = ListQuery {
            status: status.filter(|_| self.shared.lock_unstored().is_empty()),
            // One more than asked: whether a next page exists.
            limit: q.limit + 1,
            ..*q
        };
        let mut rows = self.shared.store.list(&stored)?;
        let next = (rows.len() > q.limit).then(|| {
            rows.truncate(q.limit);
            rows.last().map(|(_, place)| *place)
        });
        let mut rows: Vec<JobRow> = rows.into_iter().map(|(j, _)| j).collect();
        rows.iter_mut().for_each(|j| self.with_unstored_end(j));
        rows.retain(|j| status.is_none_or(|s| s == j.status));
        Ok((rows, next.flatten()))
    }

    /// `job` as failed when its end is only in memory (not yet stored).
    fn with_unstored_end(&self, job: &mut JobRow) {
        if !job.status.is_final()
            && let Some((problem, at)) = self.shared.lock_unstored().get(&job.id)
        {
            job.status = JobStatus::Failed;
            job.error_json = Some(problem.clone());
            job.finished_unix_ms = Some(*at);
        }
    }

    /// 0..1: the fraction of the chute covered (a simulation) or of the
    /// rides done (a check); for a cancelled job, what it had reached.
    pub fn progress(&self, job: &JobRow) -> f64 {
        match job.status {
            JobStatus::Done => 1.0,
            JobStatus::Cancelled => job.progress.unwrap_or(0.0),
            JobStatus::Running => self
                .shared
                .lock_running()
                .get(&job.id)
                .map_or(0.0, |c| c.progress()),
            _ => 0.0,
        }
    }

    /// Cancels a queued or running job; a finished one is a 409.
    pub fn cancel(&self, id: &str) -> Result<JobRow, Problem> {
        let sh = &self.shared;
        // What a running job had reached, kept with it once cancelled.
        let reached = sh.lock_running().get(id).map_or(0.0, |c| c.progress());
        let was = sh.store.cancel(id, reached)?;
        let job = sh.store.get(id)?;
        match (was, &job) {
            (Some(JobStatus::Queued), Some(job)) => {
                sh.announce_end(id);
                sh.metrics
                    .job_finished(job.kind.as_str(), "cancelled", 0.0, 0.0);
            }
            (Some(_), _) => {
                if let Some(ctl) = sh.lock_running().get(id) {
                    ctl.request_stop(Stop::Cancel);
                }
            }
            _ => {}
        }
        match job {
            None => Err(Problem::not_found(format!("no job with id {id}"))),
            Some(job) if job.status == JobStatus::Cancelled => Ok(job),
            Some(job) => Err(Problem::conflict(format!(
                "job {id} is already {}; only queued or running jobs can be cancelled",
                job.status.as_str()
            ))),
        }
    }

    /// The ids of jobs as they end (a lagging receiver should re-read).
    pub fn subscribe(&self) -> broadcast::Receiver<String> {
        self.shared.finished.subscribe()
    }

    /// Why storage writes fail, `None` while they work (see
    /// [`Store::write_fault`]). Blocking.
    pub fn storage_fault(&self) -> Option<super::store::StoreFault> {
        self.shared.store.write_fault()
    }

    /// The gauges for `/metrics` and `/healthz`.
    pub fn gauges(&self) -> Result<Gauges, StoreError> {
        let counts = self.shared.store.count_by_status()?;
        // A shared queue's depth is its queued jobs, across instances.
        let queue_depth = self.shared.store.queue_depth()?;
        Ok(Gauges {
            jobs_by_status: counts.into_iter().map(|(s, n)| (s.as_str(), n)).collect(),
            queue_depth,
            queue_capacity: self.shared.caps.capacity,
            workers: self.workers,
            workers_busy: self.shared.busy.load(Ordering::Relaxed),
            connections_closed_for_room: 0,
            storage_degraded: self.storage_fault().is_some(),
        })
    }

    /// Stops taking jobs from the queue, lets running jobs finish for up to
    /// `grace`, then stops the rest and puts them back to `queued`; returns
    /// when every worker has ended. Jobs still queued stay queued in storage.
    /// Blocking.
    pub fn shutdown(&self, grace: Duration) {
        let sh = &self.shared;
        sh.closed.store(true, Ordering::SeqCst);
        sh.store.close_queue();
        sh.turns.wake(None);
        let deadline = Instant::now() + grace;
        while sh.busy.load(Ordering::Relaxed) > 0 && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(10));
        }
        let stopped = {
            let running = sh.lock_running();
            for ctl in running.values() {
                ctl.request_stop(Stop::Shutdown);
            }
            running.len()
        };
        if stopped > 0 {
            tracing::warn!(
                jobs = stopped,
                "shutdown grace over; running jobs re-queued"
            );
        }
        let threads = std::mem::take(&mut *self.threads.lock().unwrap_or_else(|p| p.into_inner()));
        for t in threads {
            if t.join().is_err() {
                tracing::error!("a worker thread panicked");
            }
        }
    }
}
