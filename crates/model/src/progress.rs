//! Progress of long computations, observed rather than printed (algorithms return
//! data and take an observer; only the binary draws bars). The observer may also stop the
//! work: a computation asks [`Progress::cancelled`] between its steps and, when told yes, ends
//! with its crate's `Cancelled` error instead of a result (the Python module's Ctrl-C).

/// Observes a long computation.
pub trait Progress: Sync {
    /// `done` of `total` steps are finished.
    fn advance(&self, done: usize, total: usize);

    /// Whether the computation should stop now, before its next step (Ctrl-C in the Python
    /// module). A computation that sees `true` returns its `Cancelled` error, never a partial
    /// result. Never, unless an observer says otherwise.
    fn cancelled(&self) -> bool {
        false
    }
}

/// A [`Progress`] that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {
    fn advance(&self, _done: usize, _total: usize) {}
}
