//! Turns at the CPU, fair between clients, ride by ride.
//!
//! The service computes at most `permits` rides at once (one per worker).
//! Every ride asks for a turn first: a single ride for its whole run, each
//! ride of a check for that ride alone. A turn that ends goes to the next
//! client in turn that waits (round robin), and within a client to its
//! longest waiting ride. So three checks of 10,000 rides from one client and
//! one small check from another share the workers half and half, ride by
//! ride, instead of the small one waiting for the big ones to end; and a
//! single ride waits for at most one ride to end.
//!
//! A waiting ride costs a parked thread and nothing else.

use crate::service::jobs::JobCtl;
use std::collections::{HashMap, HashSet, VecDeque};
use std::sync::{Condvar, Mutex, MutexGuard};

#[derive(Debug, Default)]
struct State {
    free: usize,
    /// Each client's waiting tickets, oldest first.
    waiting: HashMap<String, VecDeque<u64>>,
    /// Clients with waiting tickets, in the order they are served.
    turn: VecDeque<String>,
    /// Tickets given a turn and not yet woken.
    granted: HashSet<u64>,
    next_ticket: u64,
}

/// The fair scheduler of rides: see the module docs.
#[derive(Debug)]
pub struct RideGate {
    state: Mutex<State>,
    woken: Condvar,
    permits: usize,
}

impl RideGate {
    /// `permits` rides at once (at least one).
    pub fn new(permits: usize) -> RideGate {
        let permits = permits.max(1);
        RideGate {
            state: Mutex::new(State {
                free: permits,
                ..State::default()
            }),
            woken: Condvar::new(),
            permits,
        }
    }

    /// How many rides run at once.
    pub fn permits(&self) -> usize {
        self.permits
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // Plain maps and counters, each update whole: a panic elsewhere
        // cannot leave them torn.
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Waits for a turn for `client`.
    pub fn acquire(&self, client: &str) {
        let mut s = self.lock();
        if s.free > 0 && s.turn.is_empty() {
            s.free -= 1;
            return;
        }
        let ticket = s.next_ticket;
        s.next_ticket += 1;
        let q = s.waiting.entry(client.to_string()).or_default();
        let first = q.is_empty();
        q.push_back(ticket);
        if first {
            s.turn.push_back(client.to_string());
        }
        // Clients wait only while no turn is free (`hand_on` gives every
        // free turn to a waiter), so this ticket waits for a release.
        while !s.granted.remove(&ticket) {
            s = self.woken.wait(s).unwrap_or_else(|p| p.into_inner());
        }
    }

    /// Ends a turn: the next client in turn that waits gets it.
    pub fn release(&self) {
        let mut s = self.lock();
        s.free += 1;
        if Self::hand_on(&mut s) {
            drop(s);
            self.woken.notify_all();
        }
    }

    /// Gives free turns to waiting tickets, clients in turn; true when one
    /// was given.
    fn hand_on(s: &mut State) -> bool {
        let mut gave = false;
        while s.free > 0 {
            let Some(client) = s.turn.pop_front() else {
                break;
            };
            let Some(q) = s.waiting.get_mut(&client) else {
                continue;
            };
            let Some(ticket) = q.pop_front() else {
                s.waiting.remove(&client);
                continue;
            };
            if q.is_empty() {
                s.waiting.remove(&client);
            } else {
                s.turn.push_back(client);
            }
            s.free -= 1;
            s.granted.insert(ticket);
            gave = true;
        }
        gave
    }

    /// The gate as one job of `client` sees it: each turn is counted in
    /// the job's busy time while it is held (its wall-time cap counts
    /// turns, not waits).
    pub fn for_job<'a>(&'a self, client: &'a str, ctl: &'a JobCtl) -> JobGate<'a> {
        JobGate {
            gate: self,
            client,
            ctl,
        }
    }
}

/// One job's turns at the [`RideGate`].
pub struct JobGate<'a> {
    gate: &'a RideGate,
    client: &'a str,
    ctl: &'a JobCtl,
}

impl crate::rides::Gate for JobGate<'_> {
    fn acquire(&self, alongside: usize) {
        self.gate.acquire(self.client);
        self.ctl.turn_began(alongside);
    }

    fn release(&self) {
        self.ctl.turn_ended();
        self.gate.release();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use std::sync::mpsc;
    use std::time::Duration;

    /// Parks a thread on a turn for `client`; it reports `tag` when served,
    /// then holds the turn until told to release.
    fn waiter(
        gate: &Arc<RideGate>,
        client: &'static str,
        tag: &'static str,
        served: &mpsc::Sender<&'static str>,
    ) -> mpsc::Sender<()> {
        let (go, wait_go) = mpsc::channel::<()>();
        let (gate, served) = (gate.clone(), served.clone());
        std::thread::spawn(move || {
            gate.acquire(client);
            let _ = served.send(tag);
            let _ = wait_go.recv();
            gate.release();
        });
        go
    }

    fn settle() {
        std::thread::sleep(Duration::from_millis(30));
    }

    #[test]
    fn turns_go_to_clients_in_turn_then_oldest_first() {
        let gate = Arc::new(RideGate::new(1));
        let (tx, rx) = mpsc::channel();
        let first = waiter(&gate, "big", "big-0", &tx);
        assert_eq!(rx.recv_timeout(Duration::from_secs(5)), Ok("big-0"));
        // While big-0 runs: three more of big's, then one of small's.
        let mut release = HashMap::from([("big-0", first)]);
        for tag in ["big-1", "big-2", "big-3"] {
            release.insert(tag, waiter(&gate, "big", tag, &tx));
            settle();
        }
        release.insert("small-0", waiter(&gate, "small", "small-0", &tx));
        settle();
        let mut order = Vec::new();
        let mut holding = "big-0";
        for _ in 0..4 {
            // End the turn held now; the next one is served.
            let _ = release.get(holding).map(|r| r.send(()));
            holding = rx.recv_timeout(Duration::from_secs(5)).unwrap_or("none");
            order.push(holding);
        }
        assert_eq!(order, ["big-1", "small-0", "big-2", "big-3"]);
        let _ = release.get(holding).map(|r| r.send(()));
    }

    #[test]
    fn at_most_permits_turns_are_held_at_once() {
        let gate = Arc::new(RideGate::new(2));
        let held = Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let most = Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let threads: Vec<_> = (0..8)
            .map(|i| {
                let (gate, held, most) = (gate.clone(), held.clone(), most.clone());
                std::thread::spawn(move || {
                    let client = if i % 2 == 0 { "a" } else { "b" };
                    for _ in 0..20 {
                        gate.acquire(client);
                        let now = held.fetch_add(1, Ordering::SeqCst) + 1;
                        most.fetch_max(now, Ordering::SeqCst);
                        std::thread::sleep(Duration::from_micros(200));
                        held.fetch_sub(1, Ordering::SeqCst);
                        gate.release();
                    }
                })
            })
            .collect();
        for t in threads {
            assert!(t.join().is_ok());
        }
        assert_eq!(most.load(Ordering::SeqCst), 2);
        assert_eq!(gate.lock().free, 2, "every turn came back");
    }

    use std::sync::atomic::Ordering;
}
