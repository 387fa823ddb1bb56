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
        }
    }
}
