//! The worker threads: take an id from the queue, run the job with an
//! observer that reports progress and enforces cancel, shutdown and the
//! wall-time cap, and store what came out.

use super::Shared;
use super::kind::{Failure, Finished, JobKind};
use crate::rides::{Gate, Rides};
use crate::service::problem::Problem;
use crate::service::queue::Lane;
use crate::service::store::{JobRow, JobStatus, StoreError, now_unix_ms};
use crate::sim::Observer;
use axum::http::StatusCode;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicU8, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::ThreadId;
use std::time::{Duration, Instant};

/// Why a running job was asked to stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Stop {
    None = 0,
    /// `DELETE`: the job is already `cancelled` in storage.
    Cancel = 1,
    /// The service is stopping: the job goes back to `queued`.
    Shutdown = 2,
    /// A shared queue's lease on the job is no longer this instance's: it
    /// was cancelled, taken over or ended elsewhere (which, is read back).
    Lost = 3,
}

/// Shared between a running job and the handlers.
#[derive(Debug, Default)]
pub struct JobCtl {
    progress_bits: AtomicU64,
    stop: AtomicU8,
    /// The job's share of the workers' time in turns that have ended (ns,
    /// summed): each turn's length over the rides it ran beside.
    busy_ns: AtomicU64,
    /// The turns held now: the thread holding each (a ride runs on the
    /// thread that took its turn), when it began and beside how many.
    open: Mutex<Vec<(ThreadId, Instant, u32)>>,
}

impl JobCtl {
    fn open_turns(&self) -> MutexGuard<'_, Vec<(ThreadId, Instant, u32)>> {
        // Each update is one push or one removal: never torn by a panic.
        self.open.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The calling thread took a turn, one of `alongside` rides of this job
    /// running side by side.
    pub fn turn_began(&self, alongside: usize) {
        let n = u32::try_from(alongside.max(1)).unwrap_or(u32::MAX);
        self.open_turns()
            .push((std::thread::current().id(), Instant::now(), n));
    }

    /// The calling thread's turn ended: its share is added to the busy time.
    pub fn turn_ended(&self) {
        let me = std::thread::current().id();
        let mut open = self.open_turns();
        if let Some(i) = open.iter().position(|t| t.0 == me) {
            let (_, since, n) = open.swap_remove(i);
            drop(open);
            let ns = u64::try_from((since.elapsed() / n).as_nanos()).unwrap_or(u64::MAX);
            self.busy_ns.fetch_add(ns, Ordering::Relaxed);
        }
    }

    /// The time the job would have taken alone so far: its ended turns'
    /// shares and those of the turns it holds now, counted as they run (a
    /// long turn reaches the wall-time cap while it is held, not after).
    fn busy(&self) -> Duration {
        let held: Duration = self
            .open_turns()
            .iter()
            .map(|(_, since, n)| since.elapsed() / *n)
            .sum();
        Duration::from_nanos(self.busy_ns.load(Ordering::Relaxed)) + held
    }

    pub fn progress(&self) -> f64 {
        f64::from_bits(self.progress_bits.load(Ordering::Relaxed))
    }

    pub fn request_stop(&self, why: Stop) {
        self.stop.store(why as u8, Ordering::Relaxed);
    }

    /// Stops the job for a lost lease, unless it is stopping already.
    pub fn lose_lease(&self) {
        let _ = self.stop.compare_exchange(
            Stop::None as u8,
            Stop::Lost as u8,
            Ordering::Relaxed,
            Ordering::Relaxed,
        );
    }

    fn stop(&self) -> Stop {
        match self.stop.load(Ordering::Relaxed) {
            1 => Stop::Cancel,
            2 => Stop::Shutdown,
            3 => Stop::Lost,
            _ => Stop::None,
        }
    }
}

/// Reports progress and stops the job when asked to or past its time cap (a
/// stop with no [`Stop`] request is the cap).
struct JobObserver<'a> {
    ctl: &'a JobCtl,
    clock: Clock,
}

/// What a job's time cap is measured on.
enum Clock {
    /// A single ride holds one turn throughout: the wall clock from its
    /// turn's start.
    Wall { deadline: Instant },
    /// A check or a comparison: its rides' turns, each over the rides it ran
    /// beside (the time the job would take alone; waits for turns do not
    /// count), the turns held now included.
    Turns { cap: Duration },
}

impl Observer for JobObserver<'_> {
    fn progress(&mut self, fraction: f64) -> bool {
        self.ctl
            .progress_bits
            .store(fraction.to_bits(), Ordering::Relaxed);
        if self.ctl.stop() != Stop::None {
            return false;
        }
        match self.clock {
            Clock::Wall { deadline } => Instant::now() < deadline,
            Clock::Turns { cap } => self.ctl.busy() < cap,
        }
    }
}

/// Niceness of the worker threads: simulations yield the CPU to the threads
/// answering HTTP, so reading a result stays fast while every worker is busy.
#[cfg_attr(not(target_os = "linux"), allow(dead_code))]
const WORKER_NICE: i32 = 10;

/// Lowers the calling thread's scheduling priority (Linux: per thread).
pub(super) fn lower_priority() {
    #[cfg(target_os = "linux")]
    // SAFETY: setpriority only reads its arguments; who = 0 is this thread.
    unsafe {
        if libc::setpriority(libc::PRIO_PROCESS, 0, WORKER_NICE) != 0 {
            tracing::debug!("could not lower the worker thread's priority");
        }
    }
}

/// How often the flusher looks at the stop flag (ms).
const FLUSH_TICK_MS: u64 = 100;
/// Pause of the flusher after a write that still failed (ms).
const MAX_FLUSH_PAUSE_MS: u64 = 2000;

/// A job whose end could not be stored (its result on a full disk): marked
/// `failed` with a problem saying so, which needs only a small write (the
/// store released its reserve file for it). Tried again with back-off while
/// it fails, the end is kept in memory (answered from there) and written by
/// [`flush_unstored`], so the job never stays `running`.
pub(super) fn fail_unstored(sh: &Shared, id: &str, e: &StoreError, what: &str) -> JobStatus {
    let p = if e.is_full() {
        Problem::new(
            StatusCode::INSUFFICIENT_STORAGE,
            "storage-full",
            "Storage full",
            format!(
                "{what}: the disk holding the service's data is full; submit the job \
                 again once space is freed"
            ),
        )
    } else {
        Problem::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "storage-error",
            "Storage error",
            format!("{what}; the cause is in the log"),
        )
    };
    match sh.store.fail(id, &p.to_json()) {
        Ok(true) => {
            tracing::warn!(job = id, what, "job failed on a storage fault");
            JobStatus::Failed
        }
        Ok(false) => JobStatus::Cancelled,
        Err(e) => {
            tracing::error!(job = id, error = %e, "cannot mark a job failed; kept in memory");
            sh.lock_unstored()
                .insert(id.to_string(), (p.to_json(), now_unix_ms()));
            JobStatus::Failed
        }
    }
}

/// The flusher thread: until the service stops, writes the ends of jobs
/// that failed while storage took no writes, with back-off while it still
/// takes none. A job whose end is never written (the service stops first)
/// is `running` in storage and runs again after the next start.
pub fn flush_unstored(sh: &Shared) {
    let mut pause_ms = FLUSH_TICK_MS;
    while !sh.is_closed() {
        std::thread::sleep(Duration::from_millis(FLUSH_TICK_MS));
        pause_ms = pause_ms.saturating_sub(FLUSH_TICK_MS);
        if pause_ms > 0 {
            continue;
        }
        let pending: Vec<(String, String)> = sh
            .lock_unstored()
            .iter()
            .map(|(id, (p, _))| (id.clone(), p.clone()))
            .collect();
        pause_ms = FLUSH_TICK_MS;
        for (id, problem) in pending {
            match sh.store.fail(&id, &problem) {
                Ok(_) => {
                    sh.lock_unstored().remove(&id);
                    tracing::info!(job = %id, "a failed job's end is stored");
                }
                Err(e) => {
                    tracing::debug!(job = %id, error = %e, "still cannot store a job's end");
                    pause_ms = MAX_FLUSH_PAUSE_MS;
                    break;
                }
            }
        }
    }
}

/// A job claimed from the queue, already marked running (on a shared queue,
/// under this instance's lease).
pub fn run_claimed(sh: &Shared, row: JobRow, client: &str) {
    let ctl = Arc::new(JobCtl::default());
    sh.lock_running().insert(row.id.clone(), ctl.clone());
    // Claimed (marked running) before its control was here: a shutdown in
    // between asked no stop of it, so it is stopped now, and put back in
    // the queue, rather than run to its end past the shutdown. The shutdown
    // sets the flag before it looks at the running jobs, under their lock.
    if sh.is_closed() {
        ctl.request_stop(Stop::Shutdown);
    }
    // From the submission to this run's start (a job run again after a
    // restart counts from its submission).
    let started_ms = row
        .started_unix_ms
        .unwrap_or_else(crate::service::store::now_unix_ms);
    let wait_s = (started_ms - row.created_unix_ms).max(0) as f64 / 1e3;
    sh.metrics.job_started(row.kind.lane().as_str(), wait_s);
    run_row(sh, &row.id, &row, &ctl, Instant::now(), client);
}

/// Runs job `id` of `client`, marked running as `row`, and stores what
/// came out.
fn run_row(sh: &Shared, id: &str, row: &JobRow, ctl: &Arc<JobCtl>, started: Instant, client: &str) {
    sh.busy.fetch_add(1, Ordering::Relaxed);
    tracing::info!(job = id, kind = %row.kind, attempt = row.attempts, "job started");
    let wall_cap_s = row.kind.wall_time_s(&sh.limits);
    let outcome = execute(sh, id, row.kind, ctl, client, wall_cap_s);
    let stop = ctl.stop();
    let wall_s = started.elapsed().as_secs_f64();
    let (status, ride_s, stored) = store_end(sh, id, row, outcome, stop, wall_cap_s);
    let (status, ours) = settle(sh, id, row, status, stored, wall_s);
    {
        // This run's control only: a job taken over from this instance may
        // already run here again under a control of its own.
        let mut running = sh.lock_running();
        if running.get(id).is_some_and(|c| Arc::ptr_eq(c, ctl)) {
            running.remove(id);
        }
    }
    sh.busy.fetch_sub(1, Ordering::Relaxed);
    if ours && status.is_final() {
        sh.metrics
            .job_finished(row.kind.as_str(), status.as_str(), wall_s, ride_s);
    }
    sh.announce_end(id);
}

/// Runs the stored input of job `id` under its caps: a job of many rides
/// with each ride under a turn of the fair gate and its cap counted on those
/// turns, a single ride under one turn and a wall-clock deadline. A panic is
/// a failure of the job, not of the worker.
fn execute(
    sh: &Shared,
    id: &str,
    kind: JobKind,
    ctl: &Arc<JobCtl>,
    client: &str,
    wall_cap_s: f64,
) -> Result<Finished, Failure> {
    let gate = sh.gate.for_job(client, ctl);
    match sh.store.input(id) {
        Ok(Some(input)) if kind.lane() == Lane::Check => {
            let mut obs = JobObserver {
                ctl,
                clock: Clock::Turns {
                    cap: Duration::from_secs_f64(wall_cap_s),
                },
            };
            let rides = Rides::Gated {
                threads: sh.gate.permits(),
                gate: &gate,
            };
            catch_unwind(AssertUnwindSafe(|| {
                kind.run(&input, &sh.limits, rides, &mut obs)
            }))
            .unwrap_or_else(|_| Err(Failure::Output("the job panicked".into())))
        }
        Ok(Some(input)) => {
            // One turn for the whole ride.
            gate.acquire(1);
            let mut obs = JobObserver {
                ctl,
                clock: Clock::Wall {
                    deadline: Instant::now() + Duration::from_secs_f64(wall_cap_s),
                },
            };
            let out = catch_unwind(AssertUnwindSafe(|| {
                kind.run(&input, &sh.limits, Rides::Pool(None), &mut obs)
            }))
            .unwrap_or_else(|_| Err(Failure::Output("the job panicked".into())));
            gate.release();
            out
        }
        Ok(None) => Err(Failure::Output("the job has no stored input".into())),
        Err(e @ StoreError::Corrupt { .. }) => Err(Failure::Damaged(Problem::from(e))),
        Err(e) => Err(Failure::Output(e.to_string())),
    }
}

/// Stores how the run ended: the result, a failure as its problem, a
/// cancel, or the job put back in the queue at shutdown. Gives the status
/// meant, the ride time for the metrics, and whether the end was stored
/// (false: no longer this instance's to store).
fn store_end(
    sh: &Shared,
    id: &str,
    row: &JobRow,
    outcome: Result<Finished, Failure>,
    stop: Stop,
    wall_cap_s: f64,
) -> (JobStatus, f64, Result<bool, StoreError>) {
    match outcome {
        Ok(f) => (
            JobStatus::Done,
            f.ride_time_s,
            sh.store.finish_done(
                id,
                &f.result_json,
                f.series_json.as_deref(),
                f.report_html.as_deref(),
            ),
        ),
        Err(Failure::Interrupted) if stop == Stop::Cancel => (JobStatus::Cancelled, 0.0, Ok(true)),
        // Neither cancelled nor ended here: what became of it is read back.
        Err(Failure::Interrupted) if stop == Stop::Lost => (JobStatus::Running, 0.0, Ok(false)),
        Err(Failure::Interrupted) if stop == Stop::Shutdown => {
            (JobStatus::Queued, 0.0, sh.store.requeue(id))
        }
        Err(Failure::Interrupted) => {
            let p = Problem::new(
                StatusCode::UNPROCESSABLE_ENTITY,
                "wall-time-exceeded",
                "Wall-time cap exceeded",
                format!(
                    "the job ran longer than the service's cap of {wall_cap_s} s for a {} \
                     (job_wall_time_s / check_wall_time_s); raise dt_s, lower max_time_s \
                     or, for a check, ask for fewer rides",
                    row.kind
                ),
            );
            (JobStatus::Failed, 0.0, sh.store.fail(id, &p.to_json()))
        }
        Err(Failure::Input(e)) => {
            let p = Problem::invalid_input(e);
            (JobStatus::Failed, 0.0, sh.store.fail(id, &p.to_json()))
        }
        Err(Failure::Damaged(p)) => (JobStatus::Failed, 0.0, sh.store.fail(id, &p.to_json())),
        Err(Failure::Output(cause)) => {
            tracing::error!(job = id, %cause, "job failed inside the service");
            let p = Problem::new(
                StatusCode::INTERNAL_SERVER_ERROR,
                "internal",
                "Internal error",
                "the job failed inside the service; the cause is in its log".into(),
            );
            (JobStatus::Failed, 0.0, sh.store.fail(id, &p.to_json()))
        }
    }
}

/// The job's status once its end was (or was not) stored, and whether this
/// run's end is this instance's to count: not when its lease was lost and
/// the job went on (or ended) elsewhere.
fn settle(
    sh: &Shared,
    id: &str,
    row: &JobRow,
    status: JobStatus,
    stored: Result<bool, StoreError>,
    wall_s: f64,
) -> (JobStatus, bool) {
    match stored {
        Ok(true) => {
            tracing::info!(job = id, status = status.as_str(), wall_s, "job ended");
            (status, true)
        }
        // Its end was not stored: cancelled meanwhile, or (a shared queue)
        // no longer held here. The status is read back to tell which.
        Ok(false) => match sh.store.get(id).map(|j| j.map(|j| j.status)) {
            Ok(Some(JobStatus::Cancelled)) => {
                tracing::info!(job = id, "job was cancelled while running");
                (JobStatus::Cancelled, true)
            }
            now => {
                let now = match &now {
                    Ok(Some(s)) => s.as_str(),
                    Ok(None) => "gone",
                    Err(_) => "unknown (storage error)",
                };
                tracing::warn!(
                    job = id,
                    status_now = now,
                    wall_s,
                    "lease lost: the job was taken over or ended by another instance; \
                     this run's end is not stored"
                );
                sh.metrics.lease_lost(row.kind.as_str());
                (JobStatus::Running, false)
            }
        },
        // A job stopped by shutdown stays `running` in storage: the next
        // start runs it again.
        Err(e) if status == JobStatus::Queued => {
            tracing::error!(job = id, error = %e, "cannot put a stopped job back in the queue");
            (JobStatus::Running, true)
        }
        Err(e) => {
            tracing::error!(job = id, error = %e, "cannot store a job's end");
            let status = fail_unstored(
                sh,
                id,
                &e,
                "the job ran, but its result could not be stored",
            );
            (status, true)
        }
    }
}
