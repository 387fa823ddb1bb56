//! Errors of the renderer: each names the quantity, its value and its unit.

/// A render that cannot be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// The model refused something.
    #[error(transparent)]
    Model(#[from] uwllf_model::Error),
    /// An image file could not be written or read.
    #[error(transparent)]
    Image(#[from] crate::image_io::ImageError),
    /// A resolution of 0 or beyond the limit.
    #[error("resolution {width} × {height} px is outside 1 … {max} px a side")]
    Resolution {
        /// Columns.
        width: u32,
        /// Rows.
        height: u32,
        /// The limit.
        max: u32,
    },
    /// An impossible geometry, in words with the numbers.
    #[error("impossible geometry: {0}")]
    Geometry(String),
    /// A manifest row the analysis would refuse (never for a validated plan).
    #[error("the manifest's line {line} ({image}): {message}")]
    Manifest {
        /// 1-based line.
        line: usize,
        /// Its image.
        image: String,
        /// What is wrong.
        message: String,
    },
    /// Photon transport failed (in words).
    #[error("photon transport: {0}")]
    Transport(String),
    /// A setting out of range.
    #[error(transparent)]
    OutOfRange(#[from] uwllf_optics::OutOfRange),
    /// The caller asked the render to stop ([`uwllf_model::Progress::cancelled`]).
    #[error("cancelled")]
    Cancelled,
}
