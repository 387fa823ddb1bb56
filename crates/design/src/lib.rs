//! The design method of the layered light field (paper Section II-B, Figure 2; docs/model.md §8).
//!
//! 1. Model energy and contrast (`uwllf-model`).
//! 2. Simplify at the design range: all parameters fixed but the swept source's divergence
//!    `φ` and intensity `I`. `E_Rsum` is affine in `I` (linear for a lone source) and, for a
//!    lone source, `C` does not depend on `I` — the [`problem`] exploits both: one model
//!    evaluation per `φ` serves every `I`.
//! 3. [`sweep`] `φ` and `I` over bounds, keep the feasible region (the thresholds times the
//!    design's [`margin`]s), and let a [`policy`] choose the point (`φ_A`, `I_A`).
//! 4. Split `I_A` over lens light sources in arrays ([`light_source`], Eq. 10).
//!
//! Algorithms return data and report progress through a [`Progress`] observer; they never
//! print.
#![deny(missing_docs)]

pub mod edge;
pub mod error;
pub mod light_source;
pub mod margin;
pub mod policy;
pub mod problem;
pub mod sweep;
pub mod water_range;

pub use edge::Edge;
pub use error::Error;
pub use light_source::{SourceDesign, Unit, design_source, smallest_source};
pub use margin::Margins;
pub use policy::{Choice, Coverage, Policy};
pub use problem::{DesignProblem, Response};
pub use sweep::{Cell, Depth, FeasibleRegion, SweepBounds};
pub use water_range::{Interval, WaterRange, WaterSample};

pub use uwllf_model::progress::{Progress, Silent};
