//! Answers in bounded memory, fairly shared between clients (`fair.rs`).
//!
//! - **Small answers** (up to [`SMALL_ANSWER_BYTES`]: a job document of a
//!   simulation, one of a job not yet done) are built at once and counted in
//!   a budget of their own, so that they never queue behind large ones.
//! - **Large answers** (a series, a check's result, a report, a geometry, a
//!   stored design) take a turn to be built (read from storage, converted;
//!   [`BUILDING`] at once, clients in turn) and room, by their size in KiB,
//!   in the budget of large answers, a client holding at most a quarter of
//!   it at once (unless it holds none), from when it is built until it has
//!   been sent or its connection is gone.
//! - **A stored document many clients ask for at once** (a thousand long
//!   polls woken by a check's end, a flood reading one series) is built
//!   once and its bytes shared by every answer that is sending it, counted
//!   once in the budget ([`Answers::shared`]).
//!
//! Bytes go out in 64 KiB chunks, so that what hyper buffers is one chunk,
//! and the budget is held until the last one is taken. A client that stops
//! reading is cut by the connection's write deadline (`listen.rs`), which
//! frees its part of the budget. Glibc keeps freed memory in its arenas;
//! after a large answer the allocator is asked to give it back to the
//! system, so that the service returns to its floor.

use super::fair::{ClientId, Fair, FairPermit};
use super::problem::Problem;
use axum::body::{Body, Bytes};
use std::collections::HashMap;
use std::future::Future;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, Weak};
use std::time::Duration;

/// Bytes per chunk sent.
const CHUNK: usize = 64 * 1024;
/// Large answers built at once.
pub const BUILDING: usize = 2;
/// An answer at least this large gives memory back once it is gone.
const TRIM_AT: usize = 256 * 1024;
/// Answers up to this size are small (bytes).
pub const SMALL_ANSWER_BYTES: usize = 256 * 1024;
/// The budget of small answers (MiB): 128 of them at their largest.
const SMALL_BUDGET_MIB: usize = 32;
/// The part of a budget one client may hold at once.
const CLIENT_SHARE: u64 = 4;

/// The budgets of answers in flight.
#[derive(Debug)]
pub struct Answers {
    /// Large answers being built (read from storage, converted) at once:
    /// their size is known only once read, so few are read at a time.
    building: Arc<Fair>,
    /// Large answers being sent, in KiB.
    budget: Arc<Fair>,
    budget_kib: usize,
    /// Small answers being sent, in KiB.
    small: Arc<Fair>,
    /// The shared documents being sent, by key.
    shared: Mutex<HashMap<String, Arc<Entry>>>,
    wait: Duration,
}

/// One shared document: the bytes being sent, and the last build's failure.
#[derive(Debug, Default)]
struct Entry {
    built: tokio::sync::Mutex<Built>,
    /// Builds that have ended, successful or not.
    ended: AtomicU64,
    /// Requests for it now (building, waiting for the build, or taking it).
    askers: AtomicU64,
    /// Whether a keeper holds the document for late askers.
    kept: std::sync::atomic::AtomicBool,
}

impl Entry {
    /// Keeps `doc` for [`SHARED_LINGER`] unless it is kept already.
    fn keep(self: &Arc<Entry>, doc: &Arc<SharedDoc>) {
        if self.kept.swap(true, Ordering::AcqRel) {
            return;
        }
        let (entry, doc) = (self.clone(), doc.clone());
        tokio::spawn(async move {
            tokio::time::sleep(SHARED_LINGER).await;
            entry.kept.store(false, Ordering::Release);
            drop(doc);
        });
    }
}

/// Counts a request for an [`Entry`] while it lasts.
struct Asking(Arc<Entry>);

impl Asking {
    fn new(e: &Arc<Entry>) -> Asking {
        e.askers.fetch_add(1, Ordering::AcqRel);
        Asking(e.clone())
    }
}

impl Drop for Asking {
    fn drop(&mut self) {
        self.0.askers.fetch_sub(1, Ordering::AcqRel);
    }
}

#[derive(Debug, Default)]
struct Built {
    doc: Weak<SharedDoc>,
    failed: Option<Problem>,
}

/// Bytes shared by every answer sending them, with their room in the budget.
#[derive(Debug)]
struct SharedDoc {
    bytes: Bytes,
    _permit: FairPermit,
}

impl Drop for SharedDoc {
    fn drop(&mut self) {
        if self.bytes.len() >= TRIM_AT {
            self.bytes = Bytes::new();
            give_back_memory_soon();
        }
    }
}

/// Shared documents kept in the map before the finished ones are dropped.
const SHARED_PRUNE_AT: usize = 64;

/// How long a shared document that several requests asked for at once is
/// kept, for the requests still arriving for it (a thousand long polls do
/// not all wake in the same millisecond, and an answer the kernel takes
/// whole is gone at once). It stays counted in the budget meanwhile. A
/// document asked for by one request at a time is not kept: the next read
/// is from the store, checked again.
const SHARED_LINGER: Duration = Duration::from_secs(5);

impl Answers {
    /// A budget of `budget_mib` MiB for large answers; an answer waits for
    /// its turn and its room at most `wait`.
    pub fn new(budget_mib: usize, wait: Duration) -> Arc<Answers> {
        let budget_kib = (budget_mib * 1024).clamp(1024, u32::MAX as usize);
        let small_kib = (SMALL_BUDGET_MIB * 1024) as u64;
        Arc::new(Answers {
            building: Fair::new(BUILDING as u64, BUILDING as u64, BUILDING as u64),
            budget: Fair::new(
                budget_kib as u64,
                budget_kib as u64 / CLIENT_SHARE,
                budget_kib as u64,
            ),
            budget_kib,
            small: Fair::new(small_kib, small_kib / CLIENT_SHARE, small_kib),
            shared: Mutex::new(HashMap::new()),
            wait,
        })
    }

    /// A turn to build a large answer (read it from storage and convert it),
    /// waited for at most the wait; hold it until the answer has its room.
    pub async fn build_turn(&self, client: &ClientId) -> Result<FairPermit, Problem> {
        self.building
            .acquire(client, 1, true, self.wait)
            .await
            .map_err(|_| {
                Problem::unavailable(format!(
                    "{BUILDING} large answers are being built already; try again"
                ))
            })
    }

    /// Room for an answer of `bytes` for `client`, waited for at most the
    /// wait: in the small answers' budget up to [`SMALL_ANSWER_BYTES`], else
    /// in the large ones', where an answer larger than the whole budget
    /// takes all of it.
    pub async fn reserve(&self, client: &ClientId, bytes: usize) -> Result<FairPermit, Problem> {
        let kib = bytes.div_ceil(1024).max(1) as u64;
        let (pool, which, mib) = if bytes <= SMALL_ANSWER_BYTES {
            (&self.small, "small", SMALL_BUDGET_MIB)
        } else {
            (&self.budget, "large", self.budget_kib / 1024)
        };
        pool.acquire(client, kib, false, self.wait)
            .await
            .map_err(|_| {
                Problem::unavailable(format!(
                    "{which} answers being sent hold {mib} MiB already, the most the service \
                     keeps (or this client's share of it); try again"
                ))
            })
    }

    /// `bytes` as a body counted in the budget until it is sent or dropped.
    pub async fn body(&self, client: &ClientId, bytes: Vec<u8>) -> Result<Body, Problem> {
        let permit = self.reserve(client, bytes.len()).await?;
        Ok(chunked(Bytes::from(bytes), Held::Own(permit)))
    }

    /// `bytes` as a body holding `permit` (reserved before they were built,
    /// their building counted too) until it is sent or dropped.
    pub fn body_with(bytes: Vec<u8>, permit: FairPermit) -> Body {
        chunked(Bytes::from(bytes), Held::Own(permit))
    }

    /// The stored document `key` names, as a body: built by `build` (which
    /// takes its turn and its room, and gives the bytes with their permit),
    /// or, while an earlier answer of the same document is still being
    /// sent, or is kept because several asked for it at once (for
    /// [`SHARED_LINGER`]), those very bytes. Requests that arrive while it is being built
    /// wait for that build, and share its failure too, rather than each
    /// trying again in turn.
    pub async fn shared<F, Fut>(&self, key: String, build: F) -> Result<Body, Problem>
    where
        F: FnOnce() -> Fut,
        Fut: Future<Output = Result<(Vec<u8>, FairPermit), Problem>>,
    {
        let entry = {
            let mut map = self.shared.lock().unwrap_or_else(|p| p.into_inner());
            if map.len() >= SHARED_PRUNE_AT {
                map.retain(|_, e| Arc::strong_count(e) > 1 || e.is_live());
            }
            map.entry(key).or_default().clone()
        };
        let _asking = Asking::new(&entry);
        let ended_before = entry.ended.load(Ordering::Acquire);
        let mut built = entry.built.lock().await;
        if let Some(doc) = built.doc.upgrade() {
            entry.keep(&doc);
            return Ok(chunked(doc.bytes.clone(), Held::Shared(doc)));
        }
        if entry.ended.load(Ordering::Acquire) > ended_before
            && let Some(p) = &built.failed
        {
            return Err(p.clone());
        }
        let made = build().await;
        entry.ended.fetch_add(1, Ordering::AcqRel);
        match made {
            Ok((bytes, permit)) => {
                let doc = Arc::new(SharedDoc {
                    bytes: Bytes::from(bytes),
                    _permit: permit,
                });
                *built = Built {
                    doc: Arc::downgrade(&doc),
                    failed: None,
                };
                if entry.askers.load(Ordering::Acquire) > 1 {
                    entry.keep(&doc);
                }
                Ok(chunked(doc.bytes.clone(), Held::Shared(doc)))
            }
            Err(p) => {
                built.failed = Some(p.clone());
                Err(p)
            }
        }
    }

    /// MiB the large answers' budget holds in all, and free now.
    pub fn budget_mib(&self) -> (usize, usize) {
        (self.budget_kib / 1024, self.budget.free() as usize / 1024)
    }
}

impl Entry {
    /// Whether its document is still being sent.
    fn is_live(&self) -> bool {
        self.built
            .try_lock()
            .map_or(true, |b| b.doc.strong_count() > 0)
    }
}

/// What an answer being sent holds in the budget.
#[derive(Debug)]
enum Held {
    Own(#[allow(dead_code)] FairPermit),
    Shared(#[allow(dead_code)] Arc<SharedDoc>),
}

/// What a chunked answer holds while it is sent.
struct Sending {
    bytes: Bytes,
    at: usize,
    _held: Held,
}

impl Drop for Sending {
    fn drop(&mut self) {
        // A shared document gives memory back when its last answer is gone.
        if self.bytes.len() >= TRIM_AT && matches!(self._held, Held::Own(_)) {
            // Drop the bytes first, then hand the freed pages back.
            self.bytes = Bytes::new();
            give_back_memory_soon();
        }
    }
}

fn chunked(bytes: Bytes, held: Held) -> Body {
    let state = Sending {
        bytes,
        at: 0,
        _held: held,
    };
    use futures_util::StreamExt;
    // Fused: a layer around the body (the gzip encoder) may poll it again
    // after its end, which an unfold stream does not allow.
    let stream = futures_util::stream::unfold(state, |mut s| async move {
        if s.at >= s.bytes.len() {
            return None;
        }
        let end = (s.at + CHUNK).min(s.bytes.len());
        let chunk = s.bytes.slice(s.at..end);
        s.at = end;
        Some((Ok::<_, std::convert::Infallible>(chunk), s))
    })
    .fuse();
    Body::from_stream(stream)
}

/// Asks for [`give_back_memory`] shortly, from a thread of its own: after
/// the frees still under way (a request's value, its answer) are done, and
/// once for many asks in a burst (at most every [`TRIM_PAUSE`]).
pub fn give_back_memory_soon() {
    static ASKED: std::sync::OnceLock<std::sync::mpsc::SyncSender<()>> = std::sync::OnceLock::new();
    let tx = ASKED.get_or_init(|| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<()>(1);
        let spawned = std::thread::Builder::new()
            .name("slidecheck-trim".into())
            .spawn(move || {
                while rx.recv().is_ok() {
                    std::thread::sleep(TRIM_PAUSE);
                    // Asks during the pause are covered by this trim.
                    while rx.try_recv().is_ok() {}
                    give_back_memory();
                }
            });
        if spawned.is_err() {
            tracing::warn!("cannot start the thread that gives memory back");
        }
        tx
    });
    // Full: a trim is due already.
    let _ = tx.try_send(());
}

/// The pause before a trim asked for by [`give_back_memory_soon`].
const TRIM_PAUSE: Duration = Duration::from_millis(200);

/// Asks the allocator to return free memory to the system (glibc keeps it
/// in its arenas otherwise: the issue saw 4.4 GB held after a flood).
pub fn give_back_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only releases free memory; it is thread-safe.
    unsafe {
        libc::malloc_trim(0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use http_body_util::BodyExt;

    fn client(s: &str) -> ClientId {
        Arc::from(s)
    }

    #[tokio::test]
    async fn an_answer_holds_its_budget_until_it_is_sent_or_dropped() {
        let a = Answers::new(1, Duration::from_millis(50));
        let c = client("a");
        let body = a
            .body(&c, vec![7u8; 700 * 1024])
            .await
            .unwrap_or_else(|e| panic!("{e:?}"));
        assert_eq!(
            a.budget_mib(),
            (1, 0),
            "700 KiB of 1 MiB taken (rounded down)"
        );
        // A second 700 KiB answer does not fit: 503 after the wait.
        let e = a
            .body(&client("b"), vec![1u8; 700 * 1024])
            .await
            .err()
            .map(|p| p.status);
        assert_eq!(e, Some(503));
        // A small answer has a budget of its own.
        let small = a.body(&client("b"), vec![1u8; 10 * 1024]).await;
        assert!(small.is_ok(), "a small answer is not behind the large");
        // Sent in 64 KiB chunks, whole.
        let got = body
            .collect()
            .await
            .unwrap_or_else(|e| panic!("{e}"))
            .to_bytes();
        assert_eq!(got.len(), 700 * 1024);
        assert!(got.iter().all(|&b| b == 7));
        assert_eq!(a.budget_mib().1, 1, "sent: the budget is back");
        let dropped = a
            .body(&c, vec![1u8; 900 * 1024])
            .await
            .unwrap_or_else(|e| panic!("{e:?}"));
        drop(dropped);
        assert_eq!(a.budget_mib().1, 1, "dropped unsent: the budget is back");
    }

    #[tokio::test]
    async fn a_client_holds_at_most_a_quarter_of_the_large_budget() {
        let a = Answers::new(4, Duration::from_millis(50));
        let c = client("greedy");
        let first = a.body(&c, vec![0u8; 700 * 1024]).await;
        assert!(first.is_ok());
        // 700 + 700 KiB is past a quarter of 4 MiB: the client waits, then 503.
        let second = a.body(&c, vec![0u8; 700 * 1024]).await;
        assert_eq!(second.err().map(|p| p.status), Some(503));
        // Another client has room.
        assert!(
            a.body(&client("other"), vec![0u8; 700 * 1024])
                .await
                .is_ok()
        );
    }

    #[tokio::test(start_paused = true)]
    async fn a_document_many_ask_for_is_built_once_and_its_bytes_shared() {
        let a = Answers::new(8, Duration::from_secs(5));
        let builds = Arc::new(AtomicU64::new(0));
        let build = |n: u8| {
            let (a, builds) = (a.clone(), builds.clone());
            async move {
                let inner = a.clone();
                a.shared("doc x".into(), || async move {
                    builds.fetch_add(1, Ordering::SeqCst);
                    // Slow enough that the others arrive while it builds.
                    tokio::time::sleep(Duration::from_millis(100)).await;
                    let c = client("builder");
                    let permit = inner.reserve(&c, 3 << 20).await?;
                    Ok((vec![n; 3 << 20], permit))
                })
                .await
            }
        };
        let bodies: Vec<Body> = futures_util::future::join_all((0..50).map(build))
            .await
            .into_iter()
            .map(|b| b.unwrap_or_else(|e| panic!("{e:?}")))
            .collect();
        assert_eq!(builds.load(Ordering::SeqCst), 1, "built once");
        assert_eq!(a.budget_mib().1, 5, "3 MiB counted once of 8");
        let first = bodies.into_iter().next().map(|b| b.collect());
        let got = first
            .unwrap_or_else(|| panic!("a body"))
            .await
            .unwrap_or_else(|e| panic!("{e}"))
            .to_bytes();
        assert_eq!(got.len(), 3 << 20);
        // Every answer gone: kept a while for late askers, then the budget
        // is back and the next ask builds anew.
        assert_eq!(a.budget_mib().1, 5, "kept for those still coming");
        tokio::time::sleep(SHARED_LINGER + Duration::from_millis(10)).await;
        assert_eq!(a.budget_mib().1, 8);
        let again = build(9).await.unwrap_or_else(|e| panic!("{e:?}"));
        assert_eq!(builds.load(Ordering::SeqCst), 2);
        drop(again);
        // Asked for by one at a time, it is not kept: each read is a build.
        let third = build(10).await.unwrap_or_else(|e| panic!("{e:?}"));
        drop(third);
        assert_eq!(builds.load(Ordering::SeqCst), 3);
    }

    #[tokio::test]
    async fn those_waiting_for_a_build_that_fails_share_its_failure() {
        let a = Answers::new(8, Duration::from_secs(5));
        let builds = Arc::new(AtomicU64::new(0));
        let fails = (0..20).map(|_| {
            let (a, builds) = (a.clone(), builds.clone());
            async move {
                a.shared("doc y".into(), || async move {
                    builds.fetch_add(1, Ordering::SeqCst);
                    tokio::time::sleep(Duration::from_millis(100)).await;
                    Err::<(Vec<u8>, FairPermit), _>(Problem::unavailable("full".into()))
                })
                .await
                .err()
                .map(|p| p.status)
            }
        });
        let got = futures_util::future::join_all(fails).await;
        assert!(got.iter().all(|s| *s == Some(503)), "{got:?}");
        assert_eq!(
            builds.load(Ordering::SeqCst),
            1,
            "one build, one failure for all"
        );
    }
}
