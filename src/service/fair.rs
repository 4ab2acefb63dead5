//! Fair shares of a bounded resource between clients: the parse slots of
//! request bodies, the turns to build large answers, and the memory budget
//! of answers being sent.
//!
//! A [`Fair`] holds `capacity` units. A request asks for some units for a
//! client (its API key, else its address) and waits, at most a given time,
//! until they are granted. Whenever units come back they go to the waiting
//! requests in this order:
//!
//! 1. small requests before large ones (a small body or answer is quick, and
//!    must not queue behind a flood of large ones);
//! 2. clients in turn (round robin): a client with many requests takes
//!    turns with one that has a single request, instead of queueing them
//!    all ahead of it; within a client, its oldest request first.
//!
//! A request that would take its client past its `share` (unless the client
//! holds nothing), or large requests past `large_max` in all, is passed
//! over for the next; the first in order that needs more room than is free
//! waits for it, and those behind it wait too, so that a large request is
//! not starved by a stream of smaller ones that keep fitting.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;
use tokio::sync::oneshot;

/// Who a share belongs to: an API key's id, else the client's address.
pub type ClientId = Arc<str>;

/// A bounded resource shared fairly: see the module docs.
#[derive(Debug)]
pub struct Fair {
    capacity: u64,
    share: u64,
    large_max: u64,
    state: Mutex<State>,
}

#[derive(Debug)]
struct Waiter {
    seq: u64,
    client: ClientId,
    units: u64,
    large: bool,
    granted: Option<oneshot::Sender<()>>,
}

#[derive(Debug, Default)]
struct State {
    free: u64,
    large_held: u64,
    held: HashMap<ClientId, u64>,
    /// Waiting requests, oldest first.
    waiting: Vec<Waiter>,
    /// Clients with waiting requests, in the order they are served.
    turn: std::collections::VecDeque<ClientId>,
    next_seq: u64,
}

impl State {
    /// Takes waiter `i` out, and its client out of the turn when it has no
    /// other waiting request.
    fn remove(&mut self, i: usize) -> Waiter {
        let w = self.waiting.remove(i);
        if !self.waiting.iter().any(|o| o.client == w.client) {
            self.turn.retain(|c| *c != w.client);
        }
        w
    }
}

/// Why a request got nothing: its wait ran out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TimedOut;

/// Units granted to one client, given back on drop.
#[derive(Debug)]
pub struct FairPermit {
    fair: Arc<Fair>,
    client: ClientId,
    units: u64,
    large: bool,
}

impl Drop for FairPermit {
    fn drop(&mut self) {
        let mut s = self.fair.lock();
        self.fair
            .give_back(&mut s, &self.client, self.units, self.large);
        self.fair.grant_waiting(&mut s);
    }
}

impl FairPermit {
    /// The units this permit holds.
    pub fn units(&self) -> u64 {
        self.units
    }
}

enum Fit {
    Fits,
    /// Past the client's share or the large requests' bound: pass over it.
    OverShare,
    /// Not enough free: it, and those behind it, wait.
    NoRoom,
}

impl Fair {
    /// `capacity` units (at least 1); a client holds at most `share` of them
    /// unless it holds nothing; large requests hold at most `large_max` in all.
    pub fn new(capacity: u64, share: u64, large_max: u64) -> Arc<Fair> {
        let capacity = capacity.max(1);
        Arc::new(Fair {
            capacity,
            share: share.clamp(1, capacity),
            large_max: large_max.clamp(1, capacity),
            state: Mutex::new(State {
                free: capacity,
                ..State::default()
            }),
        })
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // Counters and a list, each update whole: a panic elsewhere cannot
        // leave them torn.
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    pub fn capacity(&self) -> u64 {
        self.capacity
    }

    /// Units free now.
    pub fn free(&self) -> u64 {
        self.lock().free
    }

    /// Units `client` holds now.
    pub fn held_by(&self, client: &str) -> u64 {
        self.lock().held.get(client).copied().unwrap_or(0)
    }

    fn fit(&self, s: &State, w: &Waiter) -> Fit {
        let held = s.held.get(&w.client).copied().unwrap_or(0);
        if held > 0 && held + w.units > self.share {
            return Fit::OverShare;
        }
        if w.large && s.large_held > 0 && s.large_held + w.units > self.large_max {
            return Fit::OverShare;
        }
        if w.units > s.free {
            return Fit::NoRoom;
        }
        Fit::Fits
    }

    fn take(s: &mut State, client: &ClientId, units: u64, large: bool) {
        s.free -= units;
        *s.held.entry(client.clone()).or_default() += units;
        if large {
            s.large_held += units;
        }
    }

    fn give_back(&self, s: &mut State, client: &str, units: u64, large: bool) {
        s.free = (s.free + units).min(self.capacity);
        if let Some(h) = s.held.get_mut(client) {
            *h = h.saturating_sub(units);
            if *h == 0 {
                s.held.remove(client);
            }
        }
        if large {
            s.large_held = s.large_held.saturating_sub(units);
        }
    }

    /// The next waiting request to grant, in the order of the module docs;
    /// `None` when none fits now.
    fn next_grant(&self, s: &State) -> Option<usize> {
        for large in [false, true] {
            for client in &s.turn {
                let Some(i) = s
                    .waiting
                    .iter()
                    .position(|w| w.client == *client && w.large == large)
                else {
                    continue;
                };
                match self.fit(s, &s.waiting[i]) {
                    Fit::Fits => return Some(i),
                    Fit::OverShare => continue,
                    Fit::NoRoom => return None,
                }
            }
        }
        None
    }

    /// Grants waiting requests while they fit; a client served goes to the
    /// back of the turn.
    fn grant_waiting(&self, s: &mut State) {
        while let Some(i) = self.next_grant(s) {
            let mut w = s.remove(i);
            if s.waiting.iter().any(|o| o.client == w.client) {
                s.turn.retain(|c| *c != w.client);
                s.turn.push_back(w.client.clone());
            }
            Fair::take(s, &w.client, w.units, w.large);
            let told = w.granted.take().is_some_and(|tx| tx.send(()).is_ok());
            if !told {
                // Its request is gone: the units were never its.
                self.give_back(s, &w.client, w.units, w.large);
            }
        }
    }

    /// `units` for `client` (a large request when `large`), waited for at
    /// most `wait`. A request for more than the whole capacity asks for all
    /// of it.
    pub async fn acquire(
        self: &Arc<Self>,
        client: &ClientId,
        units: u64,
        large: bool,
        wait: Duration,
    ) -> Result<FairPermit, TimedOut> {
        let units = units.clamp(1, self.capacity);
        let (tx, rx) = oneshot::channel();
        let seq = {
            let mut s = self.lock();
            let seq = s.next_seq;
            s.next_seq += 1;
            if !s.turn.contains(client) {
                s.turn.push_back(client.clone());
            }
            s.waiting.push(Waiter {
                seq,
                client: client.clone(),
                units,
                large,
                granted: Some(tx),
            });
            self.grant_waiting(&mut s);
            seq
        };
        let mut pending = Pending {
            fair: self.clone(),
            seq,
            client: client.clone(),
            units,
            large,
            settled: false,
        };
        match tokio::time::timeout(wait, rx).await {
            Ok(Ok(())) => {
                pending.settled = true;
                Ok(FairPermit {
                    fair: self.clone(),
                    client: client.clone(),
                    units,
                    large,
                })
            }
            // Timed out (the drop of `pending` takes the request back, or
            // gives back a grant that came just now).
            _ => Err(TimedOut),
        }
    }
}

/// A request not yet settled: dropped (timed out, or its caller gone) it
/// leaves the queue, or gives back what was granted to it meanwhile.
struct Pending {
    fair: Arc<Fair>,
    seq: u64,
    client: ClientId,
    units: u64,
    large: bool,
    settled: bool,
}

impl Drop for Pending {
    fn drop(&mut self) {
        if self.settled {
            return;
        }
        let mut s = self.fair.lock();
        if let Some(i) = s.waiting.iter().position(|w| w.seq == self.seq) {
            s.remove(i);
        } else {
            self.fair
                .give_back(&mut s, &self.client, self.units, self.large);
        }
        self.fair.grant_waiting(&mut s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id(s: &str) -> ClientId {
        Arc::from(s)
    }

    const NOW: Duration = Duration::from_millis(1);
    const LONG: Duration = Duration::from_secs(30);

    async fn take(f: &Arc<Fair>, c: &str, units: u64, large: bool) -> FairPermit {
        f.acquire(&id(c), units, large, NOW)
            .await
            .unwrap_or_else(|_| panic!("{c} {units} at once"))
    }

    /// Spawns a waiter that reports `tag` once granted and holds its units
    /// until the test ends.
    fn waiter(
        f: &Arc<Fair>,
        c: &'static str,
        units: u64,
        large: bool,
        tag: &'static str,
        tx: &tokio::sync::mpsc::UnboundedSender<(&'static str, FairPermit)>,
    ) {
        let (f, tx) = (f.clone(), tx.clone());
        tokio::spawn(async move {
            if let Ok(p) = f.acquire(&id(c), units, large, LONG).await {
                let _ = tx.send((tag, p));
            }
        });
    }

    async fn settle() {
        for _ in 0..20 {
            tokio::task::yield_now().await;
        }
    }

    #[tokio::test]
    async fn small_requests_go_first_and_large_ones_leave_room_for_them() {
        let f = Fair::new(4, 4, 3);
        let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel();
        // Three large ones fill what large requests may hold; a fourth waits
        // although a unit is free: that unit is for small ones.
        let held: Vec<_> = vec![
            take(&f, "a", 1, true).await,
            take(&f, "b", 1, true).await,
            take(&f, "c", 1, true).await,
        ];
        waiter(&f, "d", 1, true, "large-d", &tx);
        settle().await;
        assert!(rx.try_recv().is_err(), "the fourth large one waits");
        let small = take(&f, "e", 1, false).await;
        // A large one ends: the waiting large one goes, and after a small
        // one ends, a small one waiting goes before a large one.
        drop(held);
        let (tag, _d) = rx.recv().await.unwrap_or_else(|| panic!("granted"));
        assert_eq!(tag, "large-d");
        let busy: Vec<_> = vec![take(&f, "x", 1, true).await, take(&f, "y", 1, true).await];
        waiter(&f, "z", 1, true, "large-z", &tx);
        settle().await;
        waiter(&f, "s", 1, false, "small-s", &tx);
        settle().await;
        drop(small);
        let (tag, _s) = rx.recv().await.unwrap_or_else(|| panic!("granted"));
        assert_eq!(tag, "small-s", "small before large");
        drop(busy);
        let (tag, _z) = rx.recv().await.unwrap_or_else(|| panic!("granted"));
        assert_eq!(tag, "large-z");
    }

    #[tokio::test]
    async fn a_client_with_many_requests_takes_turns_with_one_that_has_one() {
        let f = Fair::new(1, 1, 1);
        let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel();
        let first = take(&f, "many", 1, true).await;
        for tag in ["many-1", "many-2", "many-3"] {
            waiter(&f, "many", 1, true, tag, &tx);
            settle().await;
        }
        waiter(&f, "one", 1, true, "one-1", &tx);
        settle().await;
        let mut order = Vec::new();
        let mut holding = first;
        for _ in 0..4 {
            drop(holding);
            let (tag, p) = rx.recv().await.unwrap_or_else(|| panic!("granted"));
            order.push(tag);
            holding = p;
        }
        assert_eq!(order, ["many-1", "one-1", "many-2", "many-3"]);
    }

    #[tokio::test]
    async fn a_client_holds_at_most_its_share_and_a_timeout_gives_everything_back() {
        let f = Fair::new(100, 25, 100);
        let a1 = take(&f, "a", 20, true).await;
        // Past a's share: waits (and times out), while b gets room at once.
        let over = f
            .acquire(&id("a"), 10, true, Duration::from_millis(20))
            .await;
        assert_eq!(over.err(), Some(TimedOut));
        let b = take(&f, "b", 60, true).await;
        assert_eq!(f.free(), 20);
        // A request larger than a whole share is granted to a client that
        // holds nothing.
        drop(b);
        let c = take(&f, "c", 70, true).await;
        assert_eq!((f.held_by("a"), f.held_by("c")), (20, 70));
        drop((a1, c));
        assert_eq!(f.free(), 100, "every unit came back");
        assert_eq!(f.lock().waiting.len(), 0);
        // A request for more than the capacity takes all of it.
        let all = take(&f, "d", 1_000, true).await;
        assert_eq!((all.units(), f.free()), (100, 0));
    }

    #[tokio::test]
    async fn a_caller_that_goes_away_while_waiting_leaves_nothing_held() {
        let f = Fair::new(1, 1, 1);
        let held = take(&f, "a", 1, true).await;
        let f2 = f.clone();
        let gone = tokio::spawn(async move { f2.acquire(&id("b"), 1, true, LONG).await });
        settle().await;
        gone.abort();
        let _ = gone.await;
        drop(held);
        assert_eq!(f.free(), 1);
        assert!(f.lock().waiting.is_empty());
    }
}
