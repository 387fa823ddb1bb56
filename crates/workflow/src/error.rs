//! The crate's error type.

/// What can go wrong in a workflow. Messages are lower-case and name the option or file,
/// the value and its unit.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An option outside its range (a bad argument): the message names the option, the value
    /// and its unit.
    #[error("{0}")]
    InvalidOption(String),
    /// A scenario file that cannot be read or resolved (file, line, key, value and unit).
    #[error(transparent)]
    Scenario(#[from] uwllf_scenario::ScenarioError),
    /// The suite directory or its `suite.toml` cannot be read, or names its scenarios wrongly.
    #[error("{0}")]
    Suite(String),
    /// The model or the Monte Carlo engine refused the scene; `context` says which step.
    #[error("{context}: {message}")]
    Model {
        /// The step that failed (`the model, multiple`, `the target at 5 m`).
        context: String,
        /// The library's reason.
        message: String,
    },
    /// The model refused a scene, a range or a configuration, in its own words (the
    /// experiment's steps, whose place the message already names).
    #[error(transparent)]
    Refused(uwllf_model::Error),
    /// The design method refused its problem or a point (a sweep bound, a light source unit).
    #[error(transparent)]
    Design(#[from] uwllf_design::Error),
    /// A scene refused by the optics (a configured lamp, a board's distance).
    #[error(transparent)]
    Optics(#[from] uwllf_optics::Error),
    /// The renderer or the simulated experiment refused a scene, a plan or a file.
    #[error(transparent)]
    Render(#[from] uwllf_render::RenderError),
    /// An input that cannot be read or used (a plan file, a manifest): the message names it.
    #[error("{0}")]
    Input(String),
    /// The caller stopped the work before it finished (Ctrl-C in the Python module); nothing
    /// was written as if it had.
    #[error("stopped before it finished")]
    Cancelled,
    /// A figure could not be drawn.
    #[error(transparent)]
    Drawing(#[from] uwllf_report::Error),
    /// The output directory cannot be used: locked by another run, not uwllf's, or holding a
    /// run with other options.
    #[error("{0}")]
    OutputDir(String),
    /// A file or directory could not be read or written; `what` names the step and the path.
    #[error("{what}: {error}")]
    Io {
        /// What was being done, with the path (`writing out/suite.csv`).
        what: String,
        /// The operating system's reason.
        error: std::io::Error,
    },
    /// A file uwllf wrote that cannot be read back (a run record, a table).
    #[error("{}: {message}", path.display())]
    Record {
        /// The file.
        path: std::path::PathBuf,
        /// Why it cannot be read.
        message: String,
    },
}

impl Error {
    /// [`Error::Model`] from a step and the library's error.
    pub(crate) fn model(context: impl Into<String>, e: impl std::fmt::Display) -> Self {
        Error::Model { context: context.into(), message: e.to_string() }
    }
}

/// `e` and every error under it, joined by `: ` (what the binary prints of a chain).
pub(crate) fn chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut next = e.source();
    while let Some(s) = next {
        text.push_str(": ");
        text.push_str(&s.to_string());
        next = s.source();
    }
    text
}

impl From<uwllf_model::Error> for Error {
    fn from(e: uwllf_model::Error) -> Self {
        Error::model("the model", e)
    }
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Names the step and path of an I/O error.
pub(crate) trait IoContext<T> {
    /// The error as [`Error::Io`] with `what`.
    fn io(self, what: impl FnOnce() -> String) -> Result<T>;
}

impl<T> IoContext<T> for std::io::Result<T> {
    fn io(self, what: impl FnOnce() -> String) -> Result<T> {
        self.map_err(|error| Error::Io { what: what(), error })
    }
}

/// Writes `bytes` to `path` atomically ([`uwllf_fsio::write_atomic`]): a reader sees the
/// old file or the whole new one.
pub(crate) fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    uwllf_fsio::write_atomic(path, bytes).map_err(|e| Error::Io {
        what: format!("writing {}", path.display()),
        error: std::io::Error::other(e.to_string()),
    })
}
