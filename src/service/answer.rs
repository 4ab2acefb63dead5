//! Large answers (a series, a geometry, a stored design) in bounded memory:
//! each is counted, by its size in KiB, in one budget of answers in flight,
//! from when it is built until it has been sent or its connection is gone.
//! Its bytes go out in 64 KiB chunks, so that what hyper buffers is one chunk,
//! and the budget is held until the last one is taken. A client that stops
//! reading is cut by the connection's write deadline (`listen.rs`), which
//! frees its part of the budget. Glibc keeps freed memory in its arenas; after
//! a large answer the allocator is asked to give it back to the system, so
//! that the service returns to its floor.

use super::problem::Problem;
use axum::body::{Body, Bytes};
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

/// Bytes per chunk sent.
const CHUNK: usize = 64 * 1024;
/// Answers built at once.
const BUILDING: usize = 2;
/// An answer at least this large gives memory back once it is gone.
const TRIM_AT: usize = 256 * 1024;

/// The budget of answers in flight.
#[derive(Debug)]
pub struct Answers {
    /// Answers being built (read from storage, converted) at once: their
    /// size is known only once read, so few are read at a time.
    building: Arc<Semaphore>,
    budget: Arc<Semaphore>,
    budget_kib: usize,
    wait: Duration,
}

impl Answers {
    /// A budget of `budget_mib` MiB; an answer waits for room at most `wait`.
    pub fn new(budget_mib: usize, wait: Duration) -> Arc<Answers> {
        let budget_kib =
            (budget_mib * 1024).clamp(1024, Semaphore::MAX_PERMITS.min(u32::MAX as usize));
        Arc::new(Answers {
            building: Arc::new(Semaphore::new(BUILDING)),
            budget: Arc::new(Semaphore::new(budget_kib)),
            budget_kib,
            wait,
        })
    }

    /// A turn to build an answer (read it from storage and convert it),
    /// waited for at most the wait; hold it until the answer has its room.
    pub async fn build_turn(&self) -> Result<OwnedSemaphorePermit, Problem> {
        tokio::time::timeout(self.wait, self.building.clone().acquire_owned())
            .await
            .ok()
            .and_then(Result::ok)
            .ok_or_else(|| {
                Problem::unavailable(format!(
                    "{BUILDING} large answers are being built already; try again"
                ))
            })
    }

    /// Room for an answer of `bytes`, waited for at most the wait; an
    /// answer larger than the whole budget takes all of it.
    pub async fn reserve(&self, bytes: usize) -> Result<OwnedSemaphorePermit, Problem> {
        let kib = bytes.div_ceil(1024).clamp(1, self.budget_kib) as u32;
        tokio::time::timeout(self.wait, self.budget.clone().acquire_many_owned(kib))
            .await
            .ok()
            .and_then(Result::ok)
            .ok_or_else(|| {
                Problem::unavailable(format!(
                    "answers being sent hold {} MiB already, the most the service keeps; try again",
                    self.budget_kib / 1024
                ))
            })
    }

    /// `bytes` as a body counted in the budget until it is sent or dropped.
    pub async fn body(&self, bytes: Vec<u8>) -> Result<Body, Problem> {
        let permit = self.reserve(bytes.len()).await?;
        Ok(chunked(bytes, permit))
    }

    /// `bytes` as a body holding `permit` (reserved before they were built,
    /// their building counted too) until it is sent or dropped.
    pub fn body_with(bytes: Vec<u8>, permit: OwnedSemaphorePermit) -> Body {
        chunked(bytes, permit)
    }

    /// MiB the budget holds in all, and free now.
    pub fn budget_mib(&self) -> (usize, usize) {
        (
            self.budget_kib / 1024,
            self.budget.available_permits() / 1024,
        )
    }
}

/// What a chunked answer holds while it is sent.
struct Sending {
    bytes: Bytes,
    at: usize,
    _permit: OwnedSemaphorePermit,
}

impl Drop for Sending {
    fn drop(&mut self) {
        if self.bytes.len() >= TRIM_AT {
            // Drop the bytes first, then hand the freed pages back.
            self.bytes = Bytes::new();
            give_back_memory_soon();
        }
    }
}

fn chunked(bytes: Vec<u8>, permit: OwnedSemaphorePermit) -> Body {
    let state = Sending {
        bytes: Bytes::from(bytes),
        at: 0,
        _permit: permit,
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

    #[tokio::test]
    async fn an_answer_holds_its_budget_until_it_is_sent_or_dropped() {
        let a = Answers::new(1, Duration::from_millis(50));
        let body = a
            .body(vec![7u8; 700 * 1024])
            .await
            .unwrap_or_else(|e| panic!("{e:?}"));
        assert_eq!(
            a.budget_mib(),
            (1, 0),
            "700 KiB of 1 MiB taken (rounded down)"
        );
        // A second 700 KiB answer does not fit: 503 after the wait.
        let e = a.body(vec![1u8; 700 * 1024]).await.err().map(|p| p.status);
        assert_eq!(e, Some(503));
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
            .body(vec![1u8; 900 * 1024])
            .await
            .unwrap_or_else(|e| panic!("{e:?}"));
        drop(dropped);
        assert_eq!(a.budget_mib().1, 1, "dropped unsent: the budget is back");
    }
}
