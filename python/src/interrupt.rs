//! Ctrl-C during long work: the work runs on its own thread with the GIL released while the
//! calling thread, every [`POLL`], takes the GIL back to run Python's signal handlers
//! (`Python::check_signals`). On `KeyboardInterrupt` (or any exception a handler raises) it
//! tells the work to stop through an [`Interrupt`], the libraries' cancellation hook
//! ([`uwllf_model::Progress::cancelled`]), waits for it to end (within one unit of work: a
//! row, a ray, a divergence, a round of paths) and raises the exception; the stopped work's
//! result is dropped, never returned or written as if finished.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::prelude::*;
use uwllf_workflow::observer::{Observer, Stage};

/// How often the calling thread looks for a signal while the work runs.
const POLL: Duration = Duration::from_millis(50);

/// What the work asks to learn whether it should stop: a [`uwllf_model::Progress`] and a
/// workflow [`Observer`] that report nothing but "cancelled" once Ctrl-C is pressed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Interrupt<'a>(&'a AtomicBool);

impl Interrupt<'_> {
    /// Whether the caller asked the work to stop.
    pub(crate) fn is_set(self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// For the Monte Carlo's round reports: stop once the caller asked.
    pub(crate) fn flow(self) -> ControlFlow<()> {
        if self.is_set() { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    }
}

impl uwllf_model::Progress for Interrupt<'_> {
    fn advance(&self, _done: usize, _total: usize) {}

    fn cancelled(&self) -> bool {
        self.is_set()
    }
}

impl Stage for Interrupt<'_> {
    fn note(&self, _done: u64, _total: u64, _note: &str) {}
}

impl Observer for Interrupt<'_> {
    fn stage(&self, _what: &str) -> Box<dyn Stage + '_> {
        Box::new(*self)
    }
}

/// Runs `work` with the GIL released, stopping it on Ctrl-C: returns its result, or the
/// exception a signal handler raised (`KeyboardInterrupt`) once the work has ended. A panic in
/// the work is carried on to the caller (PyO3 raises it as `PanicException`).
pub(crate) fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(Interrupt<'_>) -> T + Send,
) -> PyResult<T> {
    let stop = AtomicBool::new(false);
    let interrupt = Interrupt(&stop);
    std::thread::scope(|scope| {
        let (sender, mut receiver) = mpsc::channel();
        let worker = scope.spawn(move || {
            // The receiver is gone only when the caller has stopped waiting.
            let _ = sender.send(work(interrupt));
        });
        loop {
            let (r, got) = py.detach(move || {
                let got = receiver.recv_timeout(POLL);
                (receiver, got)
            });
            receiver = r;
            match got {
                Ok(value) => return Ok(value),
                Err(mpsc::RecvTimeoutError::Disconnected) => match worker.join() {
                    Err(panic) => std::panic::resume_unwind(panic),
                    Ok(()) => unreachable!("the worker sends its result before it ends"),
                },
                Err(mpsc::RecvTimeoutError::Timeout) => {}
            }
            if let Err(e) = py.check_signals() {
                stop.store(true, Ordering::Relaxed);
                // The result of stopped work (an error or a late finish) is dropped.
                if let Err(panic) = py.detach(move || worker.join()) {
                    std::panic::resume_unwind(panic);
                }
                return Err(e);
            }
        }
    })
}
