//! The analytic model of the underwater wide-area layered light field (paper Section II,
//! Eq. 1–7; docs/model.md §2–7).
//!
//! - [`beam_spread`]: Duntley's beam-spread irradiance `E_src` of one source (docs/model.md §4).
//! - [`illuminance`]: the illuminance the camera receives from the target, `E_Rd`, `E_Rs`,
//!   `E_Rsum` (Eq. 3–5), summed over sources and per level (Eq. 1).
//! - [`path`]: the path luminance `L(a, b)` of the line of sight (Eq. 6), split at every cone
//!   entry and exit.
//! - [`contrast`]: the apparent contrast `C` (Eq. 7, and Eq. 2 at an arbitrary point).
//! - [`layer`]: the five levels by range in attenuation lengths (docs/model.md §2).
//! - [`detection`]: thresholds, detection distance and depth of field (docs/model.md §7).
//! - [`field`]: `E_Tsum` and `C` over a grid of points (Eq. 1–2 as a field, Figure 1), filled
//!   by [`adaptive_grid`] where the values bend.
//! - [`record`]: results as flat records with unit-suffixed keys (the CLI's JSON, Python's dicts).
//! - [`Model`] ties them together for one [`uwllf_optics::Scene`].
#![deny(missing_docs)]

pub mod adaptive_grid;
pub mod beam_spread;
pub mod contrast;
pub mod detection;
pub mod error;
pub mod field;
pub mod illuminance;
pub mod layer;
pub mod model;
pub mod multiple;
pub mod path;
pub mod per_level;
pub mod progress;
pub mod quadrature;
pub mod record;
pub mod scattering;
pub mod warning;

pub use adaptive_grid::Fill;
pub use beam_spread::{Beam, Spread};
pub use contrast::Evaluation;
pub use detection::{Detection, DetectionSettings, Limit, Thresholds};
pub use error::Error;
pub use field::{Field, FieldGrid, FieldMethod, FieldPoint};
pub use layer::Levels;
pub use model::{Model, ModelOptions};
pub use per_level::PerLevel;
pub use progress::{Progress, Silent};
pub use scattering::Scattering;
pub use warning::Warning;
