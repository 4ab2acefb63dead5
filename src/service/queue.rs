//! The bounded queue between the HTTP handlers and the worker threads, fair
//! between clients.
//!
//! A submission first reserves a place ([`JobQueue::try_reserve`]), then
//! commits the job to storage, then fills the place with its id: a full queue
//! is refused before anything is written, and a worker never sees an id that
//! is not yet stored. Jobs recovered after a restart were accepted already, so
//! they go in whatever the capacity.
//!
//! Fairness:
//! - each client (its API key, else its address) may hold at most `share`
//!   of the places, queued and reserved together;
//! - workers take clients in turn (round robin), each client's own jobs in
//!   the order it sent them: a client with 100 queued jobs does not make
//!   another's one job wait behind them;
//! - at most `check_slots` acceptance checks run at once, at most
//!   `client_checks` of them one client's: a client with ten checks queued
//!   leaves slots for others' checks. Running checks and single rides share
//!   the CPU ride by ride through [`crate::service::gate`], so a running
//!   check costs its rides' turns, not a worker, and a 5 ms ride never waits
//!   behind checks of minutes.

use std::collections::{HashMap, VecDeque};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};

/// Why a place was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Full {
    /// Every place is taken.
    Queue,
    /// This client holds its share of the places already.
    Share(usize),
}

/// Which kind of job it is, for the check slots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lane {
    /// One ride: any worker.
    Ride,
    /// An acceptance check: at most `check_slots` at once, `client_checks`
    /// of one client.
    Check,
}

impl Lane {
    /// Its name in the metrics (`lane` label).
    pub fn as_str(self) -> &'static str {
        match self {
            Lane::Ride => "ride",
            Lane::Check => "check",
        }
    }
}

#[derive(Debug)]
struct Item {
    id: String,
    lane: Lane,
}

#[derive(Debug, Default)]
struct State {
    /// Each client's queued jobs, oldest first.
    queued: HashMap<String, VecDeque<Item>>,
    /// Clients with queued jobs, in the order they are served.
    turn: VecDeque<String>,
    /// Places reserved and not yet filled, in all and per client.
    reserved: usize,
    reserved_by: HashMap<String, usize>,
    len: usize,
    checks_running: usize,
    checks_running_by: HashMap<String, usize>,
    closed: bool,
}

impl State {
    fn held_by(&self, client: &str) -> usize {
        self.queued.get(client).map_or(0, VecDeque::len)
            + self.reserved_by.get(client).copied().unwrap_or(0)
    }

    fn unreserve(&mut self, client: &str) {
        self.reserved -= 1;
        if let Some(n) = self.reserved_by.get_mut(client) {
            *n -= 1;
            if *n == 0 {
                self.reserved_by.remove(client);
            }
        }
    }

    fn enqueue(&mut self, client: &str, item: Item) {
        let q = self.queued.entry(client.to_string()).or_default();
        if q.is_empty() {
            self.turn.push_back(client.to_string());
        }
        q.push_back(item);
        self.len += 1;
    }

    /// The next job of `lane` in turn that may start now, and its client,
    /// moved to the back. A client's jobs of one lane keep their order.
    fn next(
        &mut self,
        lane: Lane,
        check_slots: usize,
        client_checks: usize,
    ) -> Option<(String, Item)> {
        for k in 0..self.turn.len() {
            let client = self.turn[k].clone();
            let may_start = lane == Lane::Ride
                || (self.checks_running < check_slots
                    && self.checks_running_by.get(&client).copied().unwrap_or(0) < client_checks);
            let Some(q) = self.queued.get_mut(&client) else {
                continue;
            };
            let pick = if may_start {
                q.iter().position(|i| i.lane == lane)
            } else {
                None
            };
            let Some(item) = pick.and_then(|p| q.remove(p)) else {
                continue;
            };
            let emptied = q.is_empty();
            self.turn.remove(k);
            if emptied {
                self.queued.remove(&client);
            } else {
                self.turn.push_back(client.clone());
            }
            self.len -= 1;
            if item.lane == Lane::Check {
                self.checks_running += 1;
                *self.checks_running_by.entry(client.clone()).or_default() += 1;
            }
            return Some((client, item));
        }
        None
    }
}

/// A bounded multi-producer, multi-consumer queue of job ids, fair between
/// clients.
#[derive(Debug)]
pub struct JobQueue {
    state: Mutex<State>,
    ready: Condvar,
    capacity: usize,
    share: usize,
    check_slots: usize,
    client_checks: usize,
}

/// A reserved place in the queue; released if dropped unfilled.
#[must_use]
pub struct Slot<'q> {
    queue: &'q JobQueue,
    client: String,
    filled: bool,
}

/// A job taken from the queue, with the client it counts under; a check's
/// lease frees its check slot when the worker drops it.
#[must_use]
pub struct Lease {
    pub client: String,
    queue: Option<Arc<JobQueue>>,
}

impl Drop for Lease {
    fn drop(&mut self) {
        if let Some(q) = self.queue.take() {
            let mut s = q.lock();
            s.checks_running -= 1;
            if let Some(n) = s.checks_running_by.get_mut(&self.client) {
                *n -= 1;
                if *n == 0 {
                    s.checks_running_by.remove(&self.client);
                }
            }
            drop(s);
            q.ready.notify_all();
        }
    }
}

/// The client that recovered jobs (accepted before a restart) count under.
pub const RECOVERED: &str = "(recovered)";

impl JobQueue {
    /// `capacity` places in all, at most `share` per client; at most
    /// `check_slots` checks running at once, `client_checks` of one client.
    pub fn new(
        capacity: usize,
        share: usize,
        check_slots: usize,
        client_checks: usize,
    ) -> JobQueue {
        JobQueue {
            state: Mutex::new(State::default()),
            ready: Condvar::new(),
            capacity: capacity.max(1),
            share: share.clamp(1, capacity.max(1)),
            check_slots: check_slots.max(1),
            client_checks: client_checks.clamp(1, check_slots.max(1)),
        }
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // Plain maps and deques: a panic elsewhere cannot leave them torn.
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Whether `client` holds its share of the places already (a
    /// submission of new work from it would be refused).
    pub fn share_full(&self, client: &str) -> bool {
        self.lock().held_by(client) >= self.share
    }

    /// A place in the queue for `client`, or why not.
    pub fn try_reserve(&self, client: &str) -> Result<Slot<'_>, Full> {
        let mut s = self.lock();
        if s.closed || s.len + s.reserved >= self.capacity {
            return Err(Full::Queue);
        }
        if s.held_by(client) >= self.share {
            return Err(Full::Share(self.share));
        }
        s.reserved += 1;
        *s.reserved_by.entry(client.to_string()).or_default() += 1;
        Ok(Slot {
            queue: self,
            client: client.to_string(),
            filled: false,
        })
    }

    /// Enqueues an accepted job regardless of capacity (recovery).
    pub fn push_recovered(&self, id: String, lane: Lane) {
        self.lock().enqueue(RECOVERED, Item { id, lane });
        self.ready.notify_all();
    }

    /// The next id of `lane` in turn, waiting for one; `None` once the queue
    /// is closed (the tests' blocking taker; the service's job threads use
    /// [`JobQueue::try_pop`] and wake-ups of their own).
    #[cfg(test)]
    pub fn pop(self: &Arc<Self>, lane: Lane) -> Option<(String, Lease)> {
        let mut s = self.lock();
        loop {
            if s.closed {
                return None;
            }
            if let Some(taken) = self.take(&mut s, lane) {
                return Some(taken);
            }
            s = self.ready.wait(s).unwrap_or_else(|p| p.into_inner());
        }
    }

    /// The next id of `lane` in turn, `None` when there is none (or the
    /// queue is closed): for a caller that waits for wake-ups of its own.
    pub fn try_pop(self: &Arc<Self>, lane: Lane) -> Option<(String, Lease)> {
        let mut s = self.lock();
        if s.closed {
            return None;
        }
        self.take(&mut s, lane)
    }

    fn take(self: &Arc<Self>, s: &mut State, lane: Lane) -> Option<(String, Lease)> {
        let (client, item) = s.next(lane, self.check_slots, self.client_checks)?;
        let lease = Lease {
            client,
            queue: (item.lane == Lane::Check).then(|| self.clone()),
        };
        Some((item.id, lease))
    }

    /// Takes a queued id out (a cancel); true when it was there.
    pub fn remove(&self, id: &str) -> bool {
        let mut s = self.lock();
        let Some(client) = s
            .queued
            .iter()
            .find(|(_, q)| q.iter().any(|i| i.id == id))
            .map(|(c, _)| c.clone())
        else {
            return false;
        };
        if let Some(q) = s.queued.get_mut(&client) {
            q.retain(|i| i.id != id);
            if q.is_empty() {
                s.queued.remove(&client);
                s.turn.retain(|c| c != &client);
            }
        }
        s.len -= 1;
        true
    }

    /// Ids waiting, not counting reservations.
    pub fn len(&self) -> usize {
        self.lock().len
    }

    /// Stops handing out ids: workers finish their job and return. Ids still
    /// queued stay `queued` in storage and run after the next start.
    pub fn close(&self) {
        self.lock().closed = true;
        self.ready.notify_all();
    }
}

impl Slot<'_> {
    /// Fills the reserved place.
    pub fn push(mut self, id: String, lane: Lane) {
        {
            let mut s = self.queue.lock();
            s.unreserve(&self.client);
            s.enqueue(&self.client, Item { id, lane });
        }
        self.filled = true;
        self.queue.ready.notify_all();
    }
}

impl Drop for Slot<'_> {
    fn drop(&mut self) {
        if !self.filled {
            self.queue.lock().unreserve(&self.client);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reservations_count_against_capacity_and_are_released() {
        let q = Arc::new(JobQueue::new(2, 2, 1, 1));
        let a = q.try_reserve("a");
        let b = q.try_reserve("a");
        assert!(a.is_ok() && b.is_ok());
        assert!(q.try_reserve("b").is_err(), "two reserved of two");
        drop(b);
        let c = q.try_reserve("a");
        assert!(c.is_ok(), "a dropped reservation frees its place");
        if let (Ok(a), Ok(c)) = (a, c) {
            a.push("x".into(), Lane::Ride);
            c.push("y".into(), Lane::Ride);
        }
        assert_eq!(q.len(), 2);
        assert_eq!(q.try_reserve("c").err(), Some(Full::Queue));
        assert!(q.remove("x"));
        assert_eq!(q.pop(Lane::Ride).map(|(id, _)| id).as_deref(), Some("y"));
        q.push_recovered("r1".into(), Lane::Ride);
        q.push_recovered("r2".into(), Lane::Ride);
        q.push_recovered("r3".into(), Lane::Ride);
        assert_eq!(q.len(), 3, "recovered jobs ignore the capacity");
        q.close();
        assert!(q.pop(Lane::Ride).is_none());
    }

    #[test]
    fn pop_waits_for_a_push_from_another_thread() {
        let q = Arc::new(JobQueue::new(4, 4, 1, 1));
        let q2 = q.clone();
        let t = std::thread::spawn(move || q2.pop(Lane::Ride).map(|(id, _)| id));
        std::thread::sleep(std::time::Duration::from_millis(20));
        q.push_recovered("late".into(), Lane::Ride);
        assert_eq!(t.join().ok().flatten().as_deref(), Some("late"));
    }

    fn fill(q: &JobQueue, client: &str, ids: &[(&str, Lane)]) {
        for (id, lane) in ids {
            match q.try_reserve(client) {
                Ok(slot) => slot.push((*id).to_string(), *lane),
                Err(e) => panic!("{client} {id}: {e:?}"),
            }
        }
    }

    #[test]
    fn clients_take_turns_and_each_holds_its_share_at_most() {
        let q = Arc::new(JobQueue::new(10, 4, 1, 1));
        let r = Lane::Ride;
        fill(&q, "big", &[("b1", r), ("b2", r), ("b3", r), ("b4", r)]);
        assert_eq!(q.try_reserve("big").err(), Some(Full::Share(4)));
        fill(&q, "small", &[("s1", r)]);
        fill(&q, "other", &[("o1", r), ("o2", r)]);
        let order: Vec<String> = (0..7)
            .filter_map(|_| q.pop(Lane::Ride).map(|(id, _)| id))
            .collect();
        assert_eq!(order, ["b1", "s1", "o1", "b2", "o2", "b3", "b4"]);
    }

    #[test]
    fn rides_and_checks_are_taken_apart_and_a_ride_never_waits_behind_checks() {
        let q = Arc::new(JobQueue::new(10, 10, 1, 1));
        let c = Lane::Check;
        fill(&q, "big", &[("c1", c), ("c2", c), ("c3", c)]);
        let (first, lease) = q.pop(Lane::Check).expect("a job");
        assert_eq!(first, "c1");
        fill(&q, "big", &[("ride", Lane::Ride)]);
        // A ride thread takes the ride, although sent after the checks.
        let (next, _) = q.pop(Lane::Ride).expect("a job");
        assert_eq!(next, "ride");
        // c2 may not start while c1 holds the one check slot.
        let q2 = q.clone();
        let t = std::thread::spawn(move || q2.pop(Lane::Check).map(|(id, _)| id));
        std::thread::sleep(std::time::Duration::from_millis(30));
        assert!(!t.is_finished(), "c2 waits for the slot");
        drop(lease);
        assert_eq!(t.join().ok().flatten().as_deref(), Some("c2"));
    }

    #[test]
    fn a_client_runs_its_share_of_the_check_slots_and_leaves_the_rest() {
        // Four check slots, two per client: big's ten checks leave two for
        // small's, which it sent after them.
        let q = Arc::new(JobQueue::new(20, 20, 4, 2));
        let c = Lane::Check;
        let big: Vec<String> = (0..10).map(|i| format!("b{i}")).collect();
        for id in &big {
            fill(&q, "big", &[(id.as_str(), c)]);
        }
        let (b0, l0) = q.pop(c).expect("a job");
        let (b1, _l1) = q.pop(c).expect("a job");
        assert_eq!((b0.as_str(), b1.as_str()), ("b0", "b1"));
        assert_eq!(l0.client, "big");
        fill(&q, "small", &[("s0", c), ("s1", c), ("s2", c)]);
        let (s0, l2) = q.pop(c).expect("a job");
        let (s1, _l3) = q.pop(c).expect("a job");
        assert_eq!((s0.as_str(), s1.as_str()), ("s0", "s1"));
        assert_eq!(l2.client, "small");
        // All four slots taken: a ride may still start.
        fill(&q, "small", &[("ride", Lane::Ride)]);
        assert_eq!(q.pop(Lane::Ride).map(|(id, _)| id).as_deref(), Some("ride"));
        drop(l0);
        // big's slot is free again, and only big may take it.
        assert_eq!(q.pop(c).map(|(id, _)| id).as_deref(), Some("b2"));
    }
}
