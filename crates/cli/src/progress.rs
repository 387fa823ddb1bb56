//! Progress bars on stderr (indicatif), hidden when stderr is not a terminal or with --quiet.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

static QUIET: AtomicBool = AtomicBool::new(false);
static VERBOSE: AtomicBool = AtomicBool::new(false);

/// Sets the global `-q`/`-v` of the command line, once, before the command runs.
pub fn set_verbosity(quiet: bool, verbose: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
    VERBOSE.store(verbose, Ordering::Relaxed);
}

/// Whether `-q` was given: no progress bars.
pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// Whether `-v` was given: more on stderr.
pub fn verbose() -> bool {
    VERBOSE.load(Ordering::Relaxed)
}

/// A bar that the libraries' [`uwllf_model::Progress`] observers drive.
pub struct Bar(ProgressBar);

impl Bar {
    /// A bar for `what`, drawn only on a terminal unless `quiet`.
    pub fn new(what: &str, quiet: bool) -> Self {
        let bar = ProgressBar::with_draw_target(
            None,
            if quiet || self::quiet() || !std::io::stderr().is_terminal() {
                ProgressDrawTarget::hidden()
            } else {
                ProgressDrawTarget::stderr()
            },
        );
        bar.set_style(
            ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} ({eta} left)")
                .expect("a valid template")
                .progress_chars("=> "),
        );
        bar.set_message(what.to_string());
        Bar(bar)
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.0.finish_and_clear();
    }
}

impl uwllf_model::Progress for Bar {
    fn advance(&self, done: usize, total: usize) {
        self.0.set_length(total as u64);
        self.0.set_position(done as u64);
    }
}

impl Bar {
    /// Moves the bar to `done` of `total` and shows `note` (e.g. the running error) beside it.
    pub fn set(&self, done: u64, total: u64, note: &str) {
        self.0.set_length(total);
        self.0.set_position(done);
        self.0.set_message(note.to_string());
    }

    /// Shows `note` beside the bar without moving it (work inside one step).
    pub fn note(&self, note: &str) {
        self.0.set_message(note.to_string());
    }

    /// Steps the bar by one of `total`.
    pub fn tick(&self, total: u64) {
        self.0.set_length(total);
        self.0.inc(1);
    }
}

/// A workflow's stages ([`uwllf_workflow::observer::Observer`]: the design's, the
/// experiment's) as bars, one a stage, cleared when the stage ends.
pub struct Stages;

/// One stage's bar, cleared when dropped.
struct StageBar(Bar);

impl Drop for StageBar {
    fn drop(&mut self) {
        self.0.finish();
    }
}

impl uwllf_model::Progress for StageBar {
    fn advance(&self, done: usize, total: usize) {
        self.0.advance(done, total);
    }
}

impl uwllf_workflow::observer::Stage for StageBar {
    fn note(&self, done: u64, total: u64, note: &str) {
        self.0.set(done, total, note);
    }

    fn message(&self, note: &str) {
        self.0.note(note);
    }
}

impl uwllf_workflow::observer::Observer for Stages {
    fn stage(&self, what: &str) -> Box<dyn uwllf_workflow::observer::Stage + '_> {
        Box::new(StageBar(Bar::new(what, quiet())))
    }
}
