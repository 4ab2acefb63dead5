//! What each client address holds: open connections and `?wait` long polls,
//! each bounded per address so that one client (or one host's many
//! connections) cannot take what the others need. An address holding
//! nothing is forgotten, so the map is never larger than the connections
//! open.
//!
//! An address at its connection bound is not simply refused: every local
//! client shares 127.0.0.1, and one process's idle or half-sent connections
//! would shut all the others out. Instead the address's connection that has
//! been quiet longest (idle between requests, or still sending its first
//! request's headers: no request in progress) is closed to make room, least
//! recently active first. Only an address whose every connection is serving
//! a request is refused. A slowloris flood therefore churns its own
//! connections, while a normal request, whose headers arrive at once and
//! make its connection busy, is served. The same choice makes room when the
//! whole service is at its cap: the quietest connection of the address
//! holding the most goes.

use std::collections::HashMap;
use std::net::IpAddr;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;
use tokio::sync::Notify;

/// What one address may hold at once; 0 = no bound.
#[derive(Debug, Clone, Copy)]
pub struct ClientLimits {
    pub connections_per_addr: usize,
    pub waiters_per_addr: usize,
}

/// What a slot counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Held {
    Connection,
    Waiter,
}

/// One open connection: whether it is serving a request, since when it has
/// been quiet, and the signal that closes it to make room.
#[derive(Debug)]
pub struct Conn {
    id: u64,
    /// Requests in progress (HTTP/1.1: 0 or 1), from the headers' arrival
    /// until the answer is sent or dropped.
    busy: AtomicU32,
    /// When it last became quiet (accepted, or its last answer sent), in ms
    /// since [`Clients`] was made.
    quiet_since_ms: AtomicU64,
    /// Chosen to be closed.
    evicted: AtomicBool,
    evict: Notify,
    epoch: Instant,
}

impl Conn {
    fn now_ms(&self) -> u64 {
        self.epoch.elapsed().as_millis() as u64
    }

    /// No request in progress: idle between requests, or still sending one's headers.
    pub fn is_quiet(&self) -> bool {
        self.busy.load(Ordering::Acquire) == 0
    }

    /// Resolves once the connection was chosen to be closed for room.
    pub async fn evicted(&self) {
        if self.evicted.load(Ordering::Acquire) {
            return;
        }
        self.evict.notified().await;
    }

    /// A request has arrived on it; quiet again when the guard is dropped
    /// (its answer sent, or the request abandoned).
    pub fn serving(self: &Arc<Self>) -> Serving {
        self.busy.fetch_add(1, Ordering::AcqRel);
        Serving(self.clone())
    }
}

/// A request in progress on a [`Conn`].
#[derive(Debug)]
pub struct Serving(Arc<Conn>);

impl Drop for Serving {
    fn drop(&mut self) {
        self.0
            .quiet_since_ms
            .store(self.0.now_ms(), Ordering::Release);
        self.0.busy.fetch_sub(1, Ordering::AcqRel);
    }
}

#[derive(Debug, Default)]
struct Counts {
    /// The address's open connections not chosen to be closed.
    connections: Vec<Arc<Conn>>,
    waiters: usize,
}

/// The peer address of a request's connection (set by the accept loop).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Peer(pub IpAddr);

/// Every address's counts.
#[derive(Debug)]
pub struct Clients {
    limits: ClientLimits,
    held: Mutex<HashMap<IpAddr, Counts>>,
    next_id: AtomicU64,
    /// Connections closed to make room (for `/metrics`).
    evictions: AtomicU64,
    epoch: Instant,
}

/// One waiter of one address, given back on drop.
#[derive(Debug)]
pub struct Slot {
    clients: Arc<Clients>,
    ip: IpAddr,
}

impl Drop for Slot {
    fn drop(&mut self) {
        let mut held = self.clients.lock();
        if let Some(c) = held.get_mut(&self.ip) {
            c.waiters = c.waiters.saturating_sub(1);
        }
        forget_if_empty(&mut held, self.ip);
    }
}

/// One open connection of one address, its place given back on drop.
#[derive(Debug)]
pub struct ConnSlot {
    clients: Arc<Clients>,
    ip: IpAddr,
    pub conn: Arc<Conn>,
}

impl Drop for ConnSlot {
    fn drop(&mut self) {
        let mut held = self.clients.lock();
        if let Some(c) = held.get_mut(&self.ip) {
            c.connections.retain(|k| k.id != self.conn.id);
        }
        forget_if_empty(&mut held, self.ip);
    }
}

fn forget_if_empty(held: &mut HashMap<IpAddr, Counts>, ip: IpAddr) {
    if held
        .get(&ip)
        .is_some_and(|c| c.connections.is_empty() && c.waiters == 0)
    {
        held.remove(&ip);
    }
}

/// Closes the quietest of `conns` (the least recently active with no
/// request in progress), taking it out of the list; false when every one is
/// serving a request.
fn evict_quietest(conns: &mut Vec<Arc<Conn>>) -> bool {
    let victim = conns
        .iter()
        .enumerate()
        .filter(|(_, c)| c.is_quiet())
        .min_by_key(|(_, c)| (c.quiet_since_ms.load(Ordering::Acquire), c.id))
        .map(|(i, _)| i);
    let Some(i) = victim else {
        return false;
    };
    let c = conns.swap_remove(i);
    c.evicted.store(true, Ordering::Release);
    c.evict.notify_one();
    true
}

impl Clients {
    pub fn new(limits: ClientLimits) -> Arc<Clients> {
        Arc::new(Clients {
            limits,
            held: Mutex::new(HashMap::new()),
            next_id: AtomicU64::new(0),
            evictions: AtomicU64::new(0),
            epoch: Instant::now(),
        })
    }

    pub fn limits(&self) -> ClientLimits {
        self.limits
    }

    fn lock(&self) -> MutexGuard<'_, HashMap<IpAddr, Counts>> {
        // Counting cannot leave the map half-updated: a poisoned lock's data is fine.
        self.held.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// One more long poll for `ip`, or `None` when it already holds its bound.
    pub fn take(self: &Arc<Self>, ip: IpAddr, what: Held) -> Option<Slot> {
        debug_assert_eq!(what, Held::Waiter, "connections are opened with `open`");
        let bound = self.limits.waiters_per_addr;
        let mut held = self.lock();
        let c = held.entry(ip).or_default();
        if bound != 0 && c.waiters >= bound {
            return None;
        }
        c.waiters += 1;
        Some(Slot {
            clients: self.clone(),
            ip,
        })
    }

    /// A new connection from `ip`. At the address's bound, its quietest
    /// connection is closed to make room; `None` when every one of them is
    /// serving a request.
    pub fn open(self: &Arc<Self>, ip: IpAddr) -> Option<ConnSlot> {
        let bound = self.limits.connections_per_addr;
        let mut held = self.lock();
        let c = held.entry(ip).or_default();
        if bound != 0 && c.connections.len() >= bound {
            if !evict_quietest(&mut c.connections) {
                forget_if_empty(&mut held, ip);
                return None;
            }
            self.evictions.fetch_add(1, Ordering::Relaxed);
        }
        let conn = Arc::new(Conn {
            id: self.next_id.fetch_add(1, Ordering::Relaxed),
            busy: AtomicU32::new(0),
            quiet_since_ms: AtomicU64::new(self.epoch.elapsed().as_millis() as u64),
            evicted: AtomicBool::new(false),
            evict: Notify::new(),
            epoch: self.epoch,
        });
        c.connections.push(conn.clone());
        Some(ConnSlot {
            clients: self.clone(),
            ip,
            conn,
        })
    }

    /// Makes room in the whole service: closes the quietest connection of
    /// the address holding the most (other than the connection `except`,
    /// the one room is made for); false when none is quiet.
    pub fn evict_from_largest(&self, except: &Conn) -> bool {
        let mut held = self.lock();
        let mut order: Vec<(&IpAddr, usize)> = held
            .iter()
            .map(|(ip, c)| (ip, c.connections.len()))
            .collect();
        order.sort_by_key(|(_, n)| std::cmp::Reverse(*n));
        let order: Vec<IpAddr> = order.into_iter().map(|(ip, _)| *ip).collect();
        for ip in order {
            let Some(c) = held.get_mut(&ip) else {
                continue;
            };
            let mine = c.connections.iter().position(|k| k.id == except.id);
            let kept = mine.map(|i| c.connections.swap_remove(i));
            let evicted = evict_quietest(&mut c.connections);
            if let Some(k) = kept {
                c.connections.push(k);
            }
            if evicted {
                self.evictions.fetch_add(1, Ordering::Relaxed);
                return true;
            }
        }
        false
    }

    /// How many `what` `ip` holds now (connections chosen to be closed and
    /// still closing not counted).
    pub fn holding(&self, ip: IpAddr, what: Held) -> usize {
        self.lock().get(&ip).map_or(0, |c| match what {
            Held::Connection => c.connections.len(),
            Held::Waiter => c.waiters,
        })
    }

    /// Addresses holding anything.
    pub fn addresses(&self) -> usize {
        self.lock().len()
    }

    /// Connections closed to make room since the start.
    pub fn evictions(&self) -> u64 {
        self.evictions.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ip(s: &str) -> IpAddr {
        s.parse().unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn each_address_is_bounded_alone_and_forgotten_when_it_holds_nothing() {
        let c = Clients::new(ClientLimits {
            connections_per_addr: 2,
            waiters_per_addr: 1,
        });
        let (a, b) = (ip("127.0.0.2"), ip("127.0.0.3"));
        let w = c.take(a, Held::Waiter);
        assert!(w.is_some() && c.take(a, Held::Waiter).is_none());
        assert!(c.take(b, Held::Waiter).is_some(), "b is not a");
        let a1 = c.open(a);
        let a2 = c.open(a);
        assert_eq!(c.holding(a, Held::Connection), 2);
        drop((a1, a2, w));
        assert_eq!(c.addresses(), 0, "nothing held, nothing kept");
        let open = Clients::new(ClientLimits {
            connections_per_addr: 0,
            waiters_per_addr: 0,
        });
        let many: Vec<_> = (0..1000).filter_map(|_| open.open(a)).collect();
        assert_eq!(many.len(), 1000, "0 is no bound");
        assert_eq!(open.evictions(), 0);
    }

    #[test]
    fn at_its_bound_an_address_loses_its_quietest_connection_and_only_busy_ones_refuse() {
        let c = Clients::new(ClientLimits {
            connections_per_addr: 3,
            waiters_per_addr: 0,
        });
        let a = ip("127.0.0.2");
        let first = c.open(a).unwrap_or_else(|| panic!("first"));
        let second = c.open(a).unwrap_or_else(|| panic!("second"));
        let third = c.open(a).unwrap_or_else(|| panic!("third"));
        // The first serves a request, and so is not quiet; the second was
        // quiet longest of the rest.
        let busy = first.conn.serving();
        let fourth = c.open(a).unwrap_or_else(|| panic!("room made"));
        assert!(
            second.conn.evicted.load(Ordering::Acquire),
            "the quietest went"
        );
        assert!(!first.conn.evicted.load(Ordering::Acquire));
        assert!(!third.conn.evicted.load(Ordering::Acquire));
        assert_eq!(c.holding(a, Held::Connection), 3);
        // The evicted one's slot going does not take another's place.
        drop(second);
        assert_eq!(c.holding(a, Held::Connection), 3);
        // All three busy: refused.
        let (_b3, _b4) = (third.conn.serving(), fourth.conn.serving());
        assert!(c.open(a).is_none(), "every connection serves a request");
        assert_eq!(c.evictions(), 1);
        // A request ends: that connection is quiet again, and goes next.
        drop(busy);
        let fifth = c.open(a);
        assert!(fifth.is_some() && first.conn.evicted.load(Ordering::Acquire));
    }

    #[test]
    fn the_whole_service_makes_room_from_the_address_holding_most() {
        let c = Clients::new(ClientLimits {
            connections_per_addr: 0,
            waiters_per_addr: 0,
        });
        let (a, b) = (ip("127.0.0.2"), ip("127.0.0.3"));
        let many: Vec<_> = (0..5).filter_map(|_| c.open(a)).collect();
        let few: Vec<_> = (0..2).filter_map(|_| c.open(b)).collect();
        let new = c.open(b).unwrap_or_else(|| panic!("new"));
        assert!(c.evict_from_largest(&new.conn));
        assert!(many[0].conn.evicted.load(Ordering::Acquire), "a's oldest");
        assert!(few.iter().all(|k| !k.conn.evicted.load(Ordering::Acquire)));
        assert!(!new.conn.evicted.load(Ordering::Acquire));
        assert_eq!(c.holding(a, Held::Connection), 4);
    }
}
