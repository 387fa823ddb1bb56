//! `uwllf._uwllf`: the Python module, a thin front over the library crates (the `uwllf` binary
//! is the other). It converts arguments and results and nothing more: the scenario is parsed,
//! changed and resolved by `uwllf-scenario` (one validation path, docs/scenario.md), the
//! numbers come from `uwllf-model`, `uwllf-render`, `uwllf-montecarlo` and the workflows of
//! `uwllf-workflow` (the design method, the validation suite, the experiment's curves), and the dicts of `model` and `detect`
//! are the records the CLI prints as JSON (`uwllf_model::record`), so the two agree to the last
//! digit.
//!
//! Long work (building the model's tables, a curve, a detection scan, a render) runs with the
//! GIL released (`Python::detach`), so other Python threads go on meanwhile; the longest (a
//! design, a field, a render, a Monte Carlo run, the curves by transport) stop on Ctrl-C ([`interrupt::interruptible`]).
#![deny(missing_docs)]

mod design;
mod evaluate;
mod experiment;
mod field;
mod image;
mod interrupt;
mod montecarlo;
mod scenario;
mod suite;

use pyo3::prelude::*;

pyo3::create_exception!(
    uwllf,
    ScenarioError,
    pyo3::exceptions::PyValueError,
    "A scenario that cannot be used: the message names the file (and line), the key, the value \
     and its unit; so do the attributes `origin`, `line`, `key`, `value`, `unit` (None where \
     not known) and `reason` (the message without the file and key)."
);

/// `e` as a Python `ScenarioError`, its parts as attributes (`e.key`, `e.value`, `e.unit`), so
/// a notebook can point at the field without parsing the message.
pub(crate) fn scenario_error(e: &uwllf_scenario::ScenarioError) -> PyErr {
    let err = ScenarioError::new_err(e.to_string());
    // None where a part is not known.
    let set = Python::attach(|py| -> PyResult<()> {
        let v = err.value(py);
        v.setattr("origin", e.origin.as_str())?;
        v.setattr("line", e.line)?;
        v.setattr("key", e.key.as_deref())?;
        v.setattr("value", e.value.as_deref())?;
        v.setattr("unit", e.unit)?;
        v.setattr("reason", e.message.as_str())
    });
    set.map_or_else(|failed| failed, |()| err)
}

/// A `ValueError` for a bad argument or a request the model refuses (a range out of the
/// model's domain): `message` names the argument, its value and its unit.
pub(crate) fn value_error(message: impl std::fmt::Display) -> PyErr {
    pyo3::exceptions::PyValueError::new_err(message.to_string())
}

/// The Python module `uwllf._uwllf` (re-exported by the package `uwllf`).
#[pymodule]
fn _uwllf(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<suite::PySuiteOptions>()?;
    m.add_function(wrap_pyfunction!(evaluate::model, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::curve, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::detect, m)?)?;
    m.add_function(wrap_pyfunction!(design::design, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::experiment_curves, m)?)?;
    m.add_function(wrap_pyfunction!(field::field, m)?)?;
    m.add_function(wrap_pyfunction!(image::render, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo::montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(suite::suite_configurations, m)?)?;
    m.add_function(wrap_pyfunction!(suite::suite_open, m)?)?;
    m.add_function(wrap_pyfunction!(suite::suite_run_configuration, m)?)?;
    m.add_function(wrap_pyfunction!(suite::suite_record_failure, m)?)?;
    m.add_function(wrap_pyfunction!(suite::suite_assemble, m)?)?;
    Ok(())
}
