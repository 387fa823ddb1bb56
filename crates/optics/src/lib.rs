//! The optical world of uwllf: water, phase functions, light sources, camera and target, and
//! the pool experiment's geometry (the target board, the pool, the pinhole camera's rays).
//!
//! Everything here is in SI units (docs/model.md §1): metres, radians, candela, lux, cd/m², 1/m.
//! Degrees and attenuation lengths appear only in [`units`], the conversions the edges use.
//! The frame is the camera's: camera at the origin, optical axis +z, x right, y up.
//!
//! This crate knows nothing of Duntley's model (that is `uwllf-model`), so the Monte Carlo
//! engine can build on it and stay an independent check on the model.
#![deny(missing_docs)]

pub mod board;
pub mod camera;
pub mod error;
pub mod geometry;
pub mod paper;
pub mod phase;
pub mod pinhole;
pub mod pool;
pub mod scene;
pub mod source;
pub mod target;
pub mod units;
pub mod water;

pub use board::{Board, BoardHit, Pattern};
pub use camera::{Camera, FieldOfView};
pub use error::{Error, OutOfRange};
pub use geometry::{Cone, Ray, UnitVec3, Vec3};
pub use phase::{
    FournierForand, HenyeyGreenstein, PetzoldWater, Phase, PhaseError, PhaseFunction, Tabulated,
};
pub use pinhole::Pinhole;
pub use pool::{Pool, PoolHit};
pub use scene::{Backdrop, Scene};
pub use source::{Aim, Level, LightSource, Pulse};
pub use target::Target;
pub use water::Water;
