//! The scenario file format is the `uwllf-scenario` crate; this module re-exports it under the
//! name the commands use and prints what the library returns as warnings (the library never
//! prints).

use std::path::Path;

pub use uwllf_scenario::*;

/// [`uwllf_scenario::load`], printing the scenario's warnings to stderr.
pub fn load(path: Option<&Path>) -> Result<Loaded, ScenarioError> {
    load_edited(path, &Edit::default())
}

/// [`uwllf_scenario::load_edited`], printing the scenario's warnings to stderr.
pub fn load_edited(path: Option<&Path>, edit: &Edit) -> Result<Loaded, ScenarioError> {
    let loaded = uwllf_scenario::load_edited(path, edit)?;
    for line in loaded.warnings() {
        eprintln!("warning: {line}");
    }
    Ok(loaded)
}
