//! The accept loop: HTTP/1.1 connections served by hyper with a cap on open
//! connections in all and per client address, and a header-read timeout, so
//! that slow clients (slowloris) cannot hold the service; graceful shutdown
//! when `stop` turns true.
//!
//! At either cap the quietest connection (no request in progress, least
//! recently active: see `clients.rs`) of the address, or of the address
//! holding the most, is closed to make room. Only when every such
//! connection is serving a request is the new one answered at once with a
//! 503 problem and closed: waiting in the listen backlog instead would stall
//! every client behind the flood. Each request carries its connection's
//! [`Peer`] address, for the per-address bounds further in.
//!
//! `axum::serve` sets no timer, so hyper's header timeout never fires there;
//! this loop is the same thing with the timer set. The timeout also closes
//! keep-alive connections that stay idle that long between requests. The
//! body's own deadline is the JSON extractor's (`extract.rs`).

use super::clients::{Clients, ConnSlot, Peer, Serving};
use axum::Router;
use axum::body::Body;
use axum::response::Response;
use hyper::body::Incoming;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use std::future::Future;
use std::net::IpAddr;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;
use tokio::net::TcpListener;
use tokio::sync::{OwnedSemaphorePermit, Semaphore, watch};
use tower::ServiceExt;

/// A connection whose writes may stall at most `timeout`: a client that
/// stops reading an answer (its window full, the write pending) is cut then,
/// and the answer's memory freed. Hyper has no write timeout of its own.
struct WriteDeadline {
    inner: tokio::net::TcpStream,
    timeout: Duration,
    stalled: Option<Pin<Box<tokio::time::Sleep>>>,
}

impl tokio::io::AsyncRead for WriteDeadline {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut tokio::io::ReadBuf<'_>,
    ) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.inner).poll_read(cx, buf)
    }
}

impl WriteDeadline {
    /// `written` as it came, but a write that stays pending past the
    /// timeout is an error.
    fn deadline(
        &mut self,
        cx: &mut Context<'_>,
        written: Poll<std::io::Result<usize>>,
    ) -> Poll<std::io::Result<usize>> {
        match written {
            Poll::Pending => {
                let timeout = self.timeout;
                let stall = self
                    .stalled
                    .get_or_insert_with(|| Box::pin(tokio::time::sleep(timeout)));
                if stall.as_mut().poll(cx).is_ready() {
                    return Poll::Ready(Err(std::io::Error::new(
                        std::io::ErrorKind::TimedOut,
                        "the client read nothing for the send timeout",
                    )));
                }
                Poll::Pending
            }
            done => {
                self.stalled = None;
                done
            }
        }
    }
}

impl tokio::io::AsyncWrite for WriteDeadline {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<std::io::Result<usize>> {
        let this = &mut *self;
        let written = Pin::new(&mut this.inner).poll_write(cx, buf);
        this.deadline(cx, written)
    }

    /// Vectored, as the socket is: hyper then queues a body's chunks as they
    /// are instead of copying them into a buffer of its own per connection,
    /// which it keeps at its largest (about 400 KiB) while the connection
    /// lives: 400 idle keep-alive connections that had each received a
    /// large answer held 200 MiB so.
    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[std::io::IoSlice<'_>],
    ) -> Poll<std::io::Result<usize>> {
        let this = &mut *self;
        let written = Pin::new(&mut this.inner).poll_write_vectored(cx, bufs);
        this.deadline(cx, written)
    }

    fn is_write_vectored(&self) -> bool {
        self.inner.is_write_vectored()
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.inner).poll_flush(cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.inner).poll_shutdown(cx)
    }
}

/// How the loop treats connections.
#[derive(Debug, Clone, Copy)]
pub struct ConnLimits {
    /// Time a client has to send a request's headers, and the longest a
    /// keep-alive connection may stay idle.
    pub header_read_timeout: Duration,
    /// Connections open at once; further clients get a 503.
    pub max_connections: usize,
    /// The longest a write to a client may stall (it reads nothing).
    pub send_timeout: Duration,
}

/// The 503 a connection over a cap gets before it is closed.
fn refusal(detail: &str) -> Vec<u8> {
    let body = serde_json::json!({
        "type": "about:blank",
        "title": "Too many connections",
        "status": 503,
        "detail": detail,
    })
    .to_string();
    format!(
        "HTTP/1.1 503 Service Unavailable\r\ncontent-type: application/problem+json\r\n\
         retry-after: 1\r\nconnection: close\r\ncontent-length: {}\r\n\r\n{body}",
        body.len()
    )
    .into_bytes()
}

/// Answers `stream` with `detail` as a 503 if it can do so without waiting,
/// and closes it.
fn refuse(stream: tokio::net::TcpStream, detail: &str) {
    let _ = stream.try_write(&refusal(detail));
    drop(stream);
}

/// Resolves once `stop` is true (or its sender is gone).
pub async fn stopped(stop: &mut watch::Receiver<bool>) {
    let _ = stop.wait_for(|s| *s).await;
}

/// How long a connection that arrives with the service at its cap waits
/// for the connection closed to make room to be gone.
const ROOM_WAIT: Duration = Duration::from_secs(1);

/// Serves `app` on `listener` until `stop` turns true, then lets open
/// connections finish their requests.
pub async fn run(
    listener: TcpListener,
    app: Router,
    limits: ConnLimits,
    clients: Arc<Clients>,
    mut stop: watch::Receiver<bool>,
) {
    let max = limits.max_connections.clamp(1, Semaphore::MAX_PERMITS);
    let slots = Arc::new(Semaphore::new(max));
    while let Some((stream, peer)) = accept(&listener, &mut stop).await {
        let ip: IpAddr = peer.ip().to_canonical();
        let Some((stream, own, slot)) = admit(stream, ip, &clients, &slots, max) else {
            continue;
        };
        let (app, slots, stop) = (app.clone(), slots.clone(), stop.clone());
        tokio::spawn(async move {
            let Some(slot) = room(slot, slots).await else {
                refuse(
                    stream,
                    &format!(
                        "the service has {max} connections open, its most \
                         (--max-connections); try again"
                    ),
                );
                return;
            };
            serve(stream, ip, own, app, limits, stop).await;
            drop(slot);
        });
        // Let the connection just accepted read its first bytes before the
        // next is accepted: a flood arriving faster than connections are
        // scheduled would otherwise push them out before their requests
        // were seen.
        tokio::task::yield_now().await;
    }
    drop(listener);
    // Every connection holds a slot until it has ended: all of them back
    // means all have finished.
    let _ = slots.acquire_many(max as u32).await;
}

/// The next connection, or `None` once `stop` turns true.
async fn accept(
    listener: &TcpListener,
    stop: &mut watch::Receiver<bool>,
) -> Option<(tokio::net::TcpStream, std::net::SocketAddr)> {
    loop {
        tokio::select! {
            r = listener.accept() => match r {
                Ok(accepted) => return Some(accepted),
                Err(e) => {
                    // Out of descriptors or a reset before accept: wait a
                    // little rather than spin.
                    tracing::warn!(error = %e, "accept failed");
                    tokio::time::sleep(Duration::from_millis(50)).await;
                }
            },
            _ = stopped(stop) => return None,
        }
    }
}

/// A place for a connection from `ip` under both caps: its slot among the
/// address's connections, and one of the `max` service-wide `slots`, or
/// `None` for it to wait for when the quietest connection of the address
/// holding the most was closed to make room. When no connection can be
/// closed, `stream` is refused with a 503 and `None` returned.
fn admit(
    stream: tokio::net::TcpStream,
    ip: IpAddr,
    clients: &Arc<Clients>,
    slots: &Arc<Semaphore>,
    max: usize,
) -> Option<(
    tokio::net::TcpStream,
    ConnSlot,
    Option<OwnedSemaphorePermit>,
)> {
    let Some(own) = clients.open(ip) else {
        let per_addr = clients.limits().connections_per_addr;
        tracing::debug!(%ip, "connection refused: the address's connections all serve requests");
        refuse(
            stream,
            &format!(
                "this address has {per_addr} connections open, the most one address may \
                 (--max-connections-per-addr), and every one is serving a request; try again"
            ),
        );
        return None;
    };
    let slot = match slots.clone().try_acquire_owned() {
        Ok(slot) => Some(slot),
        // Full: the quietest connection of the address holding the most
        // is closed, and this one waits a moment for its place.
        Err(_) if clients.evict_from_largest(&own.conn) => None,
        Err(_) => {
            tracing::warn!(%ip, "connection refused: {max} connections open, all serving");
            refuse(
                stream,
                &format!(
                    "the service has {max} connections open, its most (--max-connections), \
                     and every one is serving a request; try again"
                ),
            );
            return None;
        }
    };
    Some((stream, own, slot))
}

/// The connection's service-wide slot: the one it got on arrival, or else
/// one freed within [`ROOM_WAIT`] by the connection closed for it.
async fn room(
    slot: Option<OwnedSemaphorePermit>,
    slots: Arc<Semaphore>,
) -> Option<OwnedSemaphorePermit> {
    match slot {
        Some(s) => Some(s),
        None => match tokio::time::timeout(ROOM_WAIT, slots.acquire_owned()).await {
            Ok(Ok(s)) => Some(s),
            _ => None,
        },
    }
}

/// Serves one connection until it ends, the service stops (its request
/// finishes first), or it is chosen to be closed for room (at once when no
/// request is in progress on it, else after that request).
async fn serve(
    stream: tokio::net::TcpStream,
    ip: IpAddr,
    own: ConnSlot,
    app: Router,
    limits: ConnLimits,
    mut stop: watch::Receiver<bool>,
) {
    let _ = stream.set_nodelay(true);
    let conn = own.conn.clone();
    #[cfg(unix)]
    conn.serve_on(std::os::fd::AsRawFd::as_raw_fd(&stream));
    let service = TowerToHyperService::new(
        app.map_request(move |r: hyper::Request<Incoming>| {
            let mut r = r.map(Body::new);
            r.extensions_mut().insert(Peer(ip));
            r
        })
        .map_future({
            let conn = conn.clone();
            move |fut| {
                // From the headers' arrival until the answer is sent or dropped.
                let serving = conn.serving();
                async move {
                    let res: Response<Body> = fut.await?;
                    Ok::<_, std::convert::Infallible>(res.map(|b| {
                        Body::new(Guarded {
                            inner: b,
                            _serving: serving,
                        })
                    }))
                }
            }
        }),
    );
    let mut builder = hyper::server::conn::http1::Builder::new();
    builder
        .timer(TokioTimer::new())
        .header_read_timeout(limits.header_read_timeout);
    let io = WriteDeadline {
        inner: stream,
        timeout: limits.send_timeout,
        stalled: None,
    };
    let http = builder.serve_connection(TokioIo::new(io), service);
    tokio::pin!(http);
    let mut closing = false;
    loop {
        tokio::select! {
            r = http.as_mut() => {
                if let Err(e) = r {
                    tracing::debug!(error = %e, "connection ended with an error");
                }
                break;
            }
            _ = stopped(&mut stop), if !closing => {
                http.as_mut().graceful_shutdown();
                closing = true;
            }
            _ = conn.evicted(), if !closing => {
                if conn.is_quiet() {
                    tracing::debug!(%ip, "connection closed to make room");
                    break;
                }
                // A request arrived after it was chosen: it is answered,
                // then the connection closes.
                http.as_mut().graceful_shutdown();
                closing = true;
            }
        }
    }
    // The slot goes here, before the connection and its socket at the end
    // of this scope: the socket it names is still open (`Conn::serve_on`).
    drop(own);
}

/// An answer's body that keeps its connection counted as serving until it
/// has been sent or dropped.
struct Guarded {
    inner: Body,
    _serving: Serving,
}

impl hyper::body::Body for Guarded {
    type Data = axum::body::Bytes;
    type Error = axum::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<hyper::body::Frame<Self::Data>, Self::Error>>> {
        Pin::new(&mut self.inner).poll_frame(cx)
    }

    fn is_end_stream(&self) -> bool {
        self.inner.is_end_stream()
    }

    fn size_hint(&self) -> hyper::body::SizeHint {
        self.inner.size_hint()
    }
}
