//! Where a job's rides run, and the turns they take: every use case that
//! rides many times (the check, a comparison's calibration and recheck) is
//! given a [`Rides`] and rides through it, on rayon alone or, in the
//! service, each ride under a turn of its fair scheduler
//! (`src/service/gate.rs`), so that rides of different jobs interleave.

/// Takes turns at the CPU for a check's rides: the service's fair scheduler
/// between clients and jobs (`src/service/gate.rs`).
pub trait Gate: Sync {
    /// Blocks until one more ride of this check may run; `alongside` is how
    /// many of its rides may run side by side now (1 for a ride taken alone,
    /// the thread count for a check's rides), so that a turn can be counted
    /// as the share of the job's time it is.
    fn acquire(&self, alongside: usize);
    /// That ride has ended.
    fn release(&self);
}

/// Where a check's rides run.
#[derive(Clone, Copy)]
pub enum Rides<'a> {
    /// On rayon: this pool, or the global one.
    Pool(Option<&'a rayon::ThreadPool>),
    /// On `threads` threads of the check's own (inheriting the caller's
    /// scheduling priority), each ride taken under a turn of `gate`: rides of
    /// different checks interleave ride by ride however many run at once.
    Gated { threads: usize, gate: &'a dyn Gate },
}

impl Rides<'_> {
    /// Runs one ride, `f`, on the calling thread: under a turn of the gate
    /// where there is one (a comparison's calibration rides one at a time).
    pub fn one<T>(&self, f: impl FnOnce() -> T) -> T {
        self.turn(1, f)
    }

    /// Runs `f` on the calling thread under a turn, one of `alongside`
    /// rides of the job running side by side.
    pub(crate) fn turn<T>(&self, alongside: usize, f: impl FnOnce() -> T) -> T {
        /// Gives the turn back however `f` ends (a panic included).
        struct Turn<'g>(&'g dyn Gate);
        impl Drop for Turn<'_> {
            fn drop(&mut self) {
                self.0.release();
            }
        }
        match self {
            Rides::Pool(_) => f(),
            Rides::Gated { gate, .. } => {
                gate.acquire(alongside);
                let _turn = Turn(*gate);
                f()
            }
        }
    }
}
