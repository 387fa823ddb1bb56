//! The experiment of docs/model.md §9 (the paper's Section III, Table 3) as library calls that
//! return data and never print:
//!
//! - [`simulate`]: a plan rendered into a resumable run directory (images, masks,
//!   manifest.csv), by the renderer or by photon transport ([`transport`]), or by transport's
//!   target and background regions only;
//! - [`analyze`]: pool images of a manifest to contrast, detection distance and depth of field
//!   per configuration ([`measure`] reads and measures each image), with the model's prediction
//!   beside each and the paper's Figures 6(b), 7 and 8 ([`figures`]);
//! - [`closed_loop`]: a simulation analysed and held against the model;
//! - [`curves`]: the plan's contrast and received-illuminance curves without images, by the
//!   model or by line-of-sight Monte Carlo, resumable by divergence.
//! - [`compare`]: a transport curves run set beside the paper's stated results and the model's
//!   curves on the same plan, its report written into the run.
//!
//! Each takes a request (the options, as a front translates its arguments) and an
//! [`Observer`](crate::observer::Observer), and returns what it found; the fronts format it.

pub mod analyze;
pub mod closed_loop;
pub mod compare;
pub mod curves;
pub mod figures;
pub mod measure;
pub mod plan;
pub mod simulate;
pub mod transport;

use uwllf_model::Model;
use uwllf_scenario::Loaded;

use crate::error::{Error, Result};

pub use plan::{plan, plan_record};

/// What makes the experiment's luminance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Engine {
    /// Monte Carlo photon transport (`curves`: on the axis, as `uwllf validate`; `simulate`:
    /// every pixel of the image, or its target and ring regions).
    MonteCarlo,
    /// The analytic model (Duntley's or the multiple-scattering model).
    Model,
}

impl Engine {
    /// The name in outputs and option records (`montecarlo`, `model`).
    pub fn name(self) -> &'static str {
        match self {
            Engine::MonteCarlo => "montecarlo",
            Engine::Model => "model",
        }
    }
}

/// The model of `loaded`'s rig in one configuration of the plan: its designed source, and the
/// sources identical to it, at `fraction` and `divergence_deg`, as the simulator lights it
/// ([`uwllf_render::experiment::configured_scene`]).
pub fn model_for(loaded: &Loaded, fraction: f64, divergence_deg: f64) -> Result<Model> {
    let r = &loaded.resolved;
    let scene = uwllf_render::experiment::configured_scene(
        &r.scene,
        r.design.source_index,
        fraction,
        divergence_deg.to_radians(),
    )?;
    Model::new(scene, r.options).map_err(Error::Refused)
}

/// The scenario as a run's option record shows it: its name and the fingerprint of the
/// resolved file, so that a resume on an edited scenario starts over.
pub fn scenario_record(loaded: &Loaded) -> String {
    let scenario = uwllf_scenario::to_toml(&loaded.resolved.filled);
    format!("{} (resolved, fingerprint {})", loaded.resolved.name, uwllf_scenario::fingerprint(&scenario))
}
