//! Errors of the Monte Carlo engine: each names the quantity, its value and its unit.

use uwllf_optics::Vec3;

/// A run that cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum McError {
    /// No light in the scene.
    #[error("the scene has no light sources: there is nothing to transport")]
    NoSources,
    /// The camera or a lamp outside the pool's water.
    #[error("{what} at ({x}, {y}, {z}) m is outside the pool", x = position_m.x, y = position_m.y, z = position_m.z)]
    OutsidePool {
        /// What is outside.
        what: String,
        /// Where [m].
        position_m: Vec3,
    },
    /// A setting out of range.
    #[error(transparent)]
    OutOfRange(#[from] uwllf_optics::OutOfRange),
    /// Neither distance-sampling strategy is on: the water's light would never be estimated.
    #[error("strategies: at least one of equiangular and free-flight distance sampling must be on")]
    NoDistanceStrategy,
}
