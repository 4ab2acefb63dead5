//! The job service on a queue shared by several instances (the PostgreSQL
//! store, [`crate::service::store::pg::queue`]): submissions stored with the
//! queue's caps checked in the database, workers claiming from it, a
//! heartbeat renewing this instance's leases and taking over those that ran
//! out, and a listener turning the database's notices into the ends `?wait`
//! hears and wake-ups of idle workers.
//!
//! The in-memory queue ([`crate::service::queue`]) is not used for jobs
//! here; only its closed flag says the service is stopping.

use super::worker::{self, Stop};
use super::{JobKind, Jobs, Shared, Submitted};
use crate::service::problem::Problem;
use crate::service::queue::Lane;
use crate::service::store::pg::queue::Notice;
use crate::service::store::pg::{Caps, Enqueued, NewJob, PgStore};
use serde_json::Value;
use std::collections::HashSet;
use std::sync::{Condvar, Mutex};
use std::time::{Duration, Instant};

/// Longest an idle worker waits before it looks at the queue again, even
/// with no notice (one lost with a listener's connection).
const IDLE_POLL: Duration = Duration::from_millis(500);
/// How long the listener waits for notices before it looks at the stop flag.
const LISTEN_TICK: Duration = Duration::from_millis(200);
/// Pause after the database could not be reached.
const RETRY_PAUSE: Duration = Duration::from_secs(1);

/// What this instance's job threads share: wake-ups per lane and the caps.
pub struct Turns {
    /// Wake-ups so far of the ride lane and of the check lane.
    generation: Mutex<[u64; 2]>,
    changed: Condvar,
    caps: Caps,
}

fn slot(lane: Lane) -> usize {
    usize::from(lane == Lane::Check)
}

impl Turns {
    pub fn new(caps: Caps) -> Turns {
        Turns {
            generation: Mutex::new([0; 2]),
            changed: Condvar::new(),
            caps,
        }
    }

    fn seen(&self, lane: Lane) -> u64 {
        self.generation.lock().unwrap_or_else(|p| p.into_inner())[slot(lane)]
    }

    /// Wakes the idle job threads of `lane` (`None`: of both): something
    /// may be queued for them. Only those claim, so that a submission does
    /// not send every idle thread to the database.
    pub fn wake(&self, lane: Option<Lane>) {
        let mut g = self.generation.lock().unwrap_or_else(|p| p.into_inner());
        for l in [Lane::Ride, Lane::Check] {
            if lane.is_none_or(|x| x == l) {
                g[slot(l)] += 1;
            }
        }
        self.changed.notify_all();
    }

    /// Waits for a wake-up of `lane` after `seen`, at most `wait`.
    fn wait(&self, lane: Lane, seen: u64, wait: Duration) {
        let g = self.generation.lock().unwrap_or_else(|p| p.into_inner());
        let _ = self
            .changed
            .wait_timeout_while(g, wait, |g| g[slot(lane)] == seen);
    }
}

/// [`Jobs::submit`] past validation on the shared queue: the live job of
/// the same input and owner, or a new one stored if the queue and the
/// client's share have room.
pub fn submit(
    jobs: &Jobs,
    pg: &PgStore,
    kind: JobKind,
    hash: &str,
    body: &Value,
    client: &str,
    owner: Option<&str>,
) -> Result<Submitted, Problem> {
    if let Some(job) = pg.find_reusable_owned(kind.as_str(), hash, owner)? {
        return Ok(Submitted { job, reused: true });
    }
    let id = super::new_id(hash);
    let input = body.to_string();
    let new = NewJob {
        id: &id,
        kind: kind.as_str(),
        content_hash: hash,
        input: &input,
        design_name: crate::service::store::packed::design_name(body),
        owner,
        client,
    };
    let caps = jobs.shared.turns.caps;
    match pg.enqueue(&new, Some(caps))? {
        Enqueued::New(job) => Ok(Submitted { job, reused: false }),
        Enqueued::Existing(job) => Ok(Submitted { job, reused: true }),
        Enqueued::QueueFull => Err(Problem::queue_full(
            caps.capacity,
            jobs.retry_after_s(kind, caps.capacity),
        )),
        Enqueued::ShareFull => Err(Problem::queue_share_full(
            caps.share,
            jobs.retry_after_s(kind, caps.capacity),
        )),
    }
}

/// One job thread's life on the shared queue: claim jobs of its `lane`,
/// run them, until the service stops.
pub fn work(sh: &Shared, pg: &PgStore, lane: Lane) {
    let turns = &sh.turns;
    let checks = lane == Lane::Check;
    let many_rides = JobKind::of_lane(Lane::Check);
    while !sh.queue.is_closed() {
        let seen = turns.seen(lane);
        match pg.claim_next(checks, &many_rides, turns.caps.client_checks) {
            Ok(Some((job, client))) => {
                worker::run_claimed(sh, job, &client);
                // A client's check slot is free again.
                if checks {
                    turns.wake(Some(Lane::Check));
                }
            }
            Ok(None) => turns.wait(lane, seen, IDLE_POLL),
            Err(e) => {
                tracing::error!(error = %e, "cannot claim a job");
                turns.wait(lane, seen, RETRY_PAUSE);
            }
        }
    }
}

/// The heartbeat thread: every quarter lease, renews this instance's
/// leases (a job of ours no longer held, cancelled or taken over, is
/// stopped) and takes over the jobs of instances whose leases ran out.
pub fn heartbeat(sh: &Shared, pg: &PgStore) {
    let every = pg.lease() / 4;
    let mut last: Option<Instant> = None;
    while !sh.queue.is_closed() {
        std::thread::sleep(Duration::from_millis(50).min(every));
        if last.is_some_and(|t| t.elapsed() < every) {
            continue;
        }
        last = Some(Instant::now());
        // Only jobs claimed before the renewal can be missing from it.
        let before: Vec<_> = sh
            .lock_running()
            .iter()
            .map(|(id, ctl)| (id.clone(), ctl.clone()))
            .collect();
        match pg.renew_leases() {
            Ok(held) => {
                let held: HashSet<String> = held.into_iter().collect();
                for (id, ctl) in before {
                    if !held.contains(&id) {
                        tracing::debug!(job = %id, "no longer held here (ended, cancelled or taken over)");
                        ctl.lose_lease();
                    }
                }
            }
            Err(e) => tracing::warn!(error = %e, "cannot renew the leases of running jobs"),
        }
        match pg.take_over_expired() {
            Ok(ids) if !ids.is_empty() => sh.turns.wake(None),
            Ok(_) => {}
            Err(e) => tracing::warn!(error = %e, "cannot look for jobs whose lease ran out"),
        }
    }
}

/// The listener thread: the database's notices to this instance's `?wait`
/// listeners, idle workers and running jobs (a cancel made elsewhere).
pub fn listen(sh: &Shared, pg: &PgStore) {
    let mut listener = None;
    while !sh.queue.is_closed() {
        let Some(l) = listener.as_mut() else {
            match pg.listen() {
                Ok(l) => {
                    listener = Some(l);
                    // Whatever came while no one listened.
                    sh.turns.wake(None);
                }
                Err(e) => {
                    tracing::warn!(error = %e, "cannot listen to the queue's notices");
                    std::thread::sleep(RETRY_PAUSE);
                }
            }
            continue;
        };
        match l.next(LISTEN_TICK) {
            Ok(notices) => {
                for n in notices {
                    match n {
                        Notice::Queued { kind } => {
                            sh.turns.wake(kind.as_deref().map(super::lane_of));
                        }
                        Notice::Ended { status, id } => {
                            if status == "cancelled"
                                && let Some(ctl) = sh.lock_running().get(&id)
                            {
                                ctl.request_stop(Stop::Cancel);
                            }
                            sh.announce_end(&id);
                        }
                    }
                }
            }
            Err(e) => {
                tracing::warn!(error = %e, "lost the queue's notices; listening again");
                listener = None;
            }
        }
    }
}

/// Starts this instance's heartbeat and listener threads.
pub fn start_threads(
    sh: &std::sync::Arc<Shared>,
) -> std::io::Result<Vec<std::thread::JoinHandle<()>>> {
    let mut out = Vec::new();
    for (name, f) in [
        ("slidecheck-heartbeat", heartbeat as fn(&Shared, &PgStore)),
        ("slidecheck-listener", listen),
    ] {
        let sh = sh.clone();
        out.push(
            std::thread::Builder::new()
                .name(name.into())
                .spawn(move || {
                    if let Some(pg) = sh.store.shared() {
                        f(&sh, pg);
                    }
                })?,
        );
    }
    Ok(out)
}
