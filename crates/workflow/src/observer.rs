//! What a workflow reports as it runs: the one progress observer of the design
//! (docs/model.md §8), the Monte Carlo checks and the experiment (docs/model.md §9). A
//! workflow begins each stage (`sweep`, `verify`, `images`, `curves`) with
//! [`Observer::stage`] and reports its progress to the [`Stage`] it gets back, a
//! [`uwllf_model::Progress`] with notes; the fronts draw it (the `uwllf` binary as progress
//! bars), and nothing here prints.

use uwllf_model::Progress;

/// One stage of a workflow as it runs, ended when dropped.
pub trait Stage: Progress {
    /// `done` of `total` with a note beside it (the Monte Carlo's paths and error).
    fn note(&self, done: u64, total: u64, note: &str);

    /// A note on the work inside one step, without moving the count (a transport image's
    /// rows). Ignored unless the front shows it.
    fn message(&self, _note: &str) {}
}

/// What a workflow reports as it goes: each stage begins with [`Observer::stage`] and reports
/// its progress to what it returns.
pub trait Observer: Sync {
    /// The stage `what` begins.
    fn stage(&self, what: &str) -> Box<dyn Stage + '_>;
}

/// An [`Observer`] that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {
    fn advance(&self, _done: usize, _total: usize) {}
}

impl Stage for Silent {
    fn note(&self, _done: u64, _total: u64, _note: &str) {}
}

impl Observer for Silent {
    fn stage(&self, _what: &str) -> Box<dyn Stage + '_> {
        Box::new(Silent)
    }
}

/// A [`Stage`] seen as the [`Progress`] the libraries take (without trait upcasting, which
/// the crate's minimum Rust does not have).
pub(crate) struct Advance<'a>(pub(crate) &'a dyn Stage);

impl Progress for Advance<'_> {
    fn advance(&self, done: usize, total: usize) {
        self.0.advance(done, total);
    }

    fn cancelled(&self) -> bool {
        self.0.cancelled()
    }
}
