//! The workflows of uwllf as library calls that return data and never print: the design
//! method end to end with its report ([`design`], `uwllf design`; docs/model.md §8), the check of
//! the analytic model against Monte Carlo on one scenario ([`check`], `uwllf validate`), the
//! validation suite over many ([`suite`], `uwllf validate --suite`), resumable configuration
//! by configuration and spread over machines by `uwllf.distributed`, the experiment
//! ([`experiment`], `uwllf experiment`; docs/model.md §9: simulate a plan, analyse its images,
//! the closed loop, the curves without images, the comparison with the paper), the renderer's
//! and sensor's settings of an image ([`imaging`]), the run directories they write
//! ([`staging`], [`lock`], [`resume`]), and the figures the reports share ([`figures`],
//! [`layered`]).
//! Progress goes to an [`observer::Observer`] (or a [`uwllf_model::Progress`]); the fronts
//! (the `uwllf` binary, the Python module) draw it.
//!
//! Dependencies go one way: this crate uses `uwllf-optics`, `uwllf-model`, `uwllf-design`,
//! `uwllf-render`, `uwllf-lab`, `uwllf-imageio`, `uwllf-montecarlo`, `uwllf-scenario` and
//! `uwllf-report`, and the fronts use it.

#![deny(missing_docs)]

pub mod check;
pub mod design;
mod error;
pub mod experiment;
pub mod figures;
pub mod geometry;
pub mod imaging;
pub mod layered;
pub mod lock;
pub mod observer;
pub mod paths;
pub mod regions;
pub mod resume;
pub mod staging;
pub mod suite;
pub mod table;
pub mod transport;

pub use error::{Error, Result};
