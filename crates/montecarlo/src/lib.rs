//! Monte Carlo photon transport in the scene of `uwllf-optics` (issue: Monte Carlo), the
//! independent check on the analytic model: it depends on the optics crate only, never on
//! `uwllf-model`.
//!
//! - [`sampling`]: the phase functions' samplers (docs/model.md §1), on a tabulated inverse CDF
//!   (`inverse_cdf`, looked up through a guide table, `guide`) for the peaked ones;
//! - [`glow`]: sampling a lamp's forward glow (phase-weighted equiangular distances,
//!   glow-directed directions);
//! - [`scene`]: water, lamps and the renderer's surfaces (docs/model.md §3, §9);
//! - [`tracer`]: backward path tracing with next-event estimation, equiangular,
//!   phase-weighted and free-flight distances combined by MIS, lamp- and glow-directed
//!   directions, roulette;
//! - [`light_tracing`]: photons from the lamps scored on a line of sight, and the combined
//!   estimator that splits the light paths between it and the backward tracer (the
//!   cross-check);
//! - [`estimate`]: means, standard errors and the keyed random streams;
//! - [`ghost`]: the light a target board would hide, measured on the open water's paths;
//! - [`line_of_sight`]: the axis or one pixel, the quantities of Eq. 7;
//! - [`image`]: the luminance image and its standard-error image;
//! - [`region`]: the mean luminance of an image region estimated directly (`--regions-only`);
//! - [`single_scatter`]: the direct beam scattered once, by a plain equiangular estimator
//!   kept apart from the tracer as a cross-check.
#![deny(missing_docs)]

pub mod error;
pub mod estimate;
pub mod ghost;
pub mod glow;
mod guide;
pub mod image;
mod inverse_cdf;
pub mod light_tracing;
pub mod line_of_sight;
pub mod region;
pub mod sampling;
pub mod scene;
pub mod single_scatter;
pub mod tracer;

pub use error::McError;
pub use estimate::Estimate;
pub use line_of_sight::{LineOfSightEstimate, RayEstimate};
pub use scene::McScene;
pub use tracer::{Strategies, Tally, TraceSettings, Tracer};
