//! Images of what the camera sees (issue: renderer; docs/model.md §4–6, §9): a pinhole camera over the
//! scene of the model (sources, water, target board, pool walls), the scene luminance of each
//! pixel (surface plus path, split at the cones as the model is), a sensor model, image files,
//! and the simulated pool experiment of Table 3.
#![deny(missing_docs)]

pub mod blur;
/// The target board (in `uwllf-optics`, shared with the Monte Carlo engine).
pub use uwllf_optics::board;
pub mod error;
pub mod experiment;
/// Image files (the `uwllf-imageio` crate, shared with the image analysis).
pub use uwllf_imageio as image_io;
/// The pinhole camera (in `uwllf-optics`).
pub use uwllf_optics::pinhole;
/// The pool (in `uwllf-optics`).
pub use uwllf_optics::pool;
pub mod render;
pub mod sensor;

pub use board::{Board, Pattern};
pub use error::RenderError;
pub use pinhole::Pinhole;
pub use pool::Pool;
pub use render::{ForwardScatter, PathMethod, RenderScene, RenderSettings, SceneImage, render, target_mask};
