//! A small fixed pool of PostgreSQL connections: at most [`MAX_CONNECTIONS`]
//! open per instance, made as needed, a broken one dropped. A caller waits
//! for a free connection rather than opening more, so that many instances
//! stay within the server's `max_connections`.

use super::super::StoreError;
use std::ops::{Deref, DerefMut};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

/// Connections one instance opens at most (besides its listener's).
pub const MAX_CONNECTIONS: usize = 12;
/// Longest wait for a free connection before the call fails.
const WAIT: Duration = Duration::from_secs(30);

pub struct Pool {
    cfg: postgres::Config,
    name: String,
    state: Mutex<State>,
    freed: Condvar,
}

struct State {
    idle: Vec<postgres::Client>,
    /// Open connections, idle or lent.
    open: usize,
}

/// A connection lent from the pool, given back when dropped.
pub struct Lent<'p> {
    pool: &'p Pool,
    client: Option<postgres::Client>,
}

impl Pool {
    pub fn new(cfg: postgres::Config, name: String) -> Pool {
        Pool {
            cfg,
            name,
            state: Mutex::new(State {
                idle: Vec::new(),
                open: 0,
            }),
            freed: Condvar::new(),
        }
    }

    /// A new connection outside the pool (the listener's).
    pub fn connect(&self) -> Result<postgres::Client, StoreError> {
        self.cfg
            .connect(postgres::NoTls)
            .map_err(|e| StoreError::Connect {
                database: self.name.clone(),
                cause: e.to_string(),
            })
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// An idle connection, a new one while fewer than [`MAX_CONNECTIONS`]
    /// are open, else the next one given back.
    pub fn get(&self) -> Result<Lent<'_>, StoreError> {
        let mut st = self.lock();
        let deadline = std::time::Instant::now() + WAIT;
        loop {
            while let Some(c) = st.idle.pop() {
                if c.is_closed() {
                    st.open -= 1;
                    continue;
                }
                return Ok(Lent {
                    pool: self,
                    client: Some(c),
                });
            }
            if st.open < MAX_CONNECTIONS {
                st.open += 1;
                drop(st);
                return match self.connect() {
                    Ok(c) => Ok(Lent {
                        pool: self,
                        client: Some(c),
                    }),
                    Err(e) => {
                        self.lock().open -= 1;
                        self.freed.notify_one();
                        Err(e)
                    }
                };
            }
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            if left.is_zero() {
                return Err(StoreError::Connect {
                    database: self.name.clone(),
                    cause: format!("all {MAX_CONNECTIONS} connections busy for {WAIT:?}"),
                });
            }
            st = self
                .freed
                .wait_timeout(st, left)
                .unwrap_or_else(|p| p.into_inner())
                .0;
        }
    }
}

impl Deref for Lent<'_> {
    type Target = postgres::Client;
    fn deref(&self) -> &postgres::Client {
        self.client.as_ref().unwrap_or_else(|| unreachable!())
    }
}

impl DerefMut for Lent<'_> {
    fn deref_mut(&mut self) -> &mut postgres::Client {
        self.client.as_mut().unwrap_or_else(|| unreachable!())
    }
}

impl Drop for Lent<'_> {
    fn drop(&mut self) {
        let Some(c) = self.client.take() else { return };
        let mut st = self.pool.lock();
        if c.is_closed() {
            st.open -= 1;
            drop(st);
            drop_off_runtime(vec![c]);
        } else {
            st.idle.push(c);
        }
        self.pool.freed.notify_one();
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        let idle = std::mem::take(&mut self.lock().idle);
        drop_off_runtime(idle);
    }
}

/// Closes `clients` on a thread of their own: closing a sync client blocks
/// on its connection, which must not happen on an async runtime's thread
/// (the store may be dropped by the last task holding the service).
pub fn drop_off_runtime(clients: Vec<postgres::Client>) {
    if clients.is_empty() {
        return;
    }
    if tokio::runtime::Handle::try_current().is_err() {
        drop(clients);
        return;
    }
    let _ = std::thread::Builder::new()
        .name("slidecheck-pg-close".into())
        .spawn(move || drop(clients));
}
