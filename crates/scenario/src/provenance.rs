//! What every JSON output carries about where its numbers came from: the program's
//! version, the scenario's name and origin, the scattering and spread options, and (on a
//! single result) the resolved scenario with every default filled in.

use serde::Serialize;

use crate::{Loaded, ScenarioFile};

/// What every JSON output carries about its provenance.
#[derive(Debug, Serialize)]
pub struct Provenance<'a> {
    /// The program's version.
    pub uwllf_version: &'static str,
    /// The scenario's name.
    pub scenario_name: &'a str,
    /// Its file, or the embedded default.
    pub scenario_origin: &'a str,
    /// The scattering model used (docs/multiple-scattering.md).
    pub scattering: &'static str,
    /// The spread option used (docs/model.md §4; the duntley model's only).
    pub spread: &'static str,
    /// The pool the model took, if any (its walls under `multiple`, docs/multiple-scattering.md §5).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pool: Option<PoolRecord>,
}

/// A pool as a result names it: its walls' places \[m\] about the camera and their reflectance.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct PoolRecord {
    /// Left wall \[m\].
    pub x_min_m: f64,
    /// Right wall \[m\].
    pub x_max_m: f64,
    /// Floor \[m\].
    pub floor_m: f64,
    /// Water surface \[m\].
    pub surface_m: f64,
    /// Far wall \[m\].
    pub far_wall_m: f64,
    /// Reflectance of the walls and floor.
    pub reflectance: f64,
}

impl From<uwllf_optics::Pool> for PoolRecord {
    fn from(p: uwllf_optics::Pool) -> Self {
        PoolRecord {
            x_min_m: p.x_min,
            x_max_m: p.x_max,
            floor_m: p.y_min,
            surface_m: p.y_max,
            far_wall_m: p.z_max,
            reflectance: p.reflectance,
        }
    }
}

/// A record with its provenance, flattened into one JSON object.
#[derive(Debug, Serialize)]
pub struct WithProvenance<'a, T: Serialize> {
    /// The provenance.
    #[serde(flatten)]
    pub provenance: Provenance<'a>,
    /// The record.
    #[serde(flatten)]
    pub record: T,
    /// The resolved scenario, every default filled in (omitted on curve lines).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scenario: Option<&'a ScenarioFile>,
}

impl Loaded {
    /// The provenance of a result computed from this scenario.
    pub fn provenance(&self) -> Provenance<'_> {
        Provenance {
            uwllf_version: env!("CARGO_PKG_VERSION"),
            scenario_name: &self.resolved.name,
            scenario_origin: &self.origin,
            scattering: self.resolved.options.scattering.name(),
            spread: self.resolved.options.spread.name(),
            pool: self.resolved.options.pool.map(PoolRecord::from),
        }
    }
}
