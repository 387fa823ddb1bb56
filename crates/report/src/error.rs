//! The crate's error type.

use std::path::PathBuf;

/// What can go wrong while plotting or writing a report.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The drawing library failed (a backend or font error); the message says how.
    #[error("plotting failed: {0}")]
    Plot(String),
    /// A file could not be written.
    #[error("writing {}: {message}", path.display())]
    Io {
        /// The file that was being written.
        path: PathBuf,
        /// The operating system's message.
        message: String,
    },
    /// A figure could not be drawn; `message` is the drawing library's reason.
    #[error("drawing {name}: {message}")]
    Drawing {
        /// The figure's name (its file stem).
        name: String,
        /// Why it could not be drawn.
        message: String,
    },
    /// There is nothing to draw; the text names what is missing.
    #[error("nothing to plot: {0}")]
    Empty(&'static str),
    /// Two inputs that must have the same length do not.
    #[error("{what} has {got} values, expected {expected}")]
    LengthMismatch {
        /// Which input is the wrong length.
        what: String,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
    /// A coordinate list that must be finite and strictly increasing is not.
    #[error("{what} must be finite and strictly increasing, but value {index} is {value}")]
    NotIncreasing {
        /// Which list (`"xs"` or `"ys"`).
        what: &'static str,
        /// The index of the first offending value.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A coordinate on a log axis is not positive.
    #[error("{what} is on a log axis, so it must be positive, but value {index} is {value}")]
    NonPositive {
        /// Which list (`"xs"` or `"ys"`).
        what: &'static str,
        /// The index of the first offending value.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// An explicit axis or colour range is not a finite interval with `lo < hi`
    /// (and `lo > 0` on a log scale).
    #[error("{what} range ({lo}, {hi}) must be finite with lo < hi{}", if *log { " and lo > 0 (log scale)" } else { "" })]
    InvalidRange {
        /// Which range (`"x"`, `"y"` or `"colour"`).
        what: &'static str,
        /// The lower end given.
        lo: f64,
        /// The upper end given.
        hi: f64,
        /// Whether the range is on a log scale.
        log: bool,
    },
    /// The requested image size is outside what the plots support.
    #[error("image size {width}×{height} px is outside {min}..={max} px per side")]
    Size {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
        /// Smallest supported side in pixels.
        min: u32,
        /// Largest supported side in pixels.
        max: u32,
    },
    /// A categorical heat map holds a value that is not a category index.
    #[error("cell {index} holds {value}, which is not a category index in 0..{count}")]
    Category {
        /// The row-major index of the cell.
        index: usize,
        /// The value found.
        value: f64,
        /// The number of category names.
        count: usize,
    },
    /// A cell of a heat map names a reason for its gap that the map does not list.
    #[error("cell {index} names gap reason {reason}, which is not an index in 0..{count}")]
    GapReason {
        /// The row-major index of the cell.
        index: usize,
        /// The reason index found.
        reason: usize,
        /// The number of reasons.
        count: usize,
    },
}
