//! `uwllf.model`, `uwllf.curve`, `uwllf.detect`: paper Eq. 1–7 at a range, along ranges, and
//! the detection scan (docs/model.md §2–7). `model` and `detect` return the CLI's JSON records
//! (`uwllf model --format json`, `uwllf detect --format json`) as dicts: one definition,
//! serialised once by serde and read by Python's `json`, so every float is the same double.

use numpy::{AllowTypeChange, PyArray1, PyArrayLike1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;
use uwllf_model::record::{DetectionRecord, EvaluationRecord};
use uwllf_scenario::provenance::WithProvenance;

use crate::scenario::Scenario;
use crate::value_error;

/// `record` with the provenance and the filled-in scenario, as a Python dict.
fn as_dict<'py, T: Serialize>(py: Python<'py>, s: &Scenario, record: &T) -> PyResult<Bound<'py, PyAny>> {
    let doc = WithProvenance {
        provenance: s.loaded.provenance(),
        record,
        scenario: Some(&s.loaded.resolved.filled),
    };
    let text =
        serde_json::to_string(&doc).map_err(|e| value_error(format!("serialising the result: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The model at range `range_m` [m] on the camera axis (default the scenario's target range):
/// the dict `uwllf model --format json` prints, keys with their units (`e_rsum_lx`,
/// `contrast`, `per_level`, `warnings`, the provenance and the filled-in `scenario`).
///
/// Raises `ValueError` when the range is outside the model's domain.
#[pyfunction]
#[pyo3(signature = (scenario, *, range_m = None))]
pub fn model<'py>(py: Python<'py>, scenario: &Scenario, range_m: Option<f64>) -> PyResult<Bound<'py, PyAny>> {
    let m = scenario.model(py)?;
    let r = range_m.unwrap_or_else(|| m.scene().target.range_m());
    let e =
        py.detach(|| m.evaluate_range(r)).map_err(|e| value_error(format!("model: range_m = {r} m: {e}")))?;
    as_dict(py, scenario, &EvaluationRecord::new(&e, m))
}

/// The model along the camera axis at each range of `ranges_m` [m] (1-D, increasing): a dict
/// of 1-D numpy arrays, one entry a range — `range_m`, `range_al` [AL], `e_rd_lx`, `e_rs_lx`,
/// `e_rsum_lx` [lx], `target_luminance_cd_m2`, `path_luminance_cd_m2`,
/// `background_luminance_cd_m2` [cd/m²], `contrast` (NaN where undefined, see
/// `contrast_defined`), the booleans `contrast_defined`, `energy_ok`, `contrast_ok`,
/// `detectable`, `imaging`, and `layer` (str); plus `warnings`, a list of str.
///
/// Raises `ValueError` when a range is outside the model's domain or the ranges decrease.
#[pyfunction]
#[pyo3(signature = (scenario, ranges_m))]
pub fn curve<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    ranges_m: PyArrayLike1<'py, f64, AllowTypeChange>,
) -> PyResult<Bound<'py, PyDict>> {
    let ranges = ranges_m.as_array().to_vec();
    let m = scenario.model(py)?;
    let records = py
        .detach(|| {
            m.curve(&ranges)
                .map(|evals| evals.iter().map(|e| EvaluationRecord::new(e, m)).collect::<Vec<_>>())
        })
        .map_err(|e| value_error(format!("curve: ranges_m: {e}")))?;
    let out = PyDict::new(py);
    let column = |key: &str, f: fn(&EvaluationRecord) -> f64| -> PyResult<()> {
        out.set_item(key, PyArray1::from_vec(py, records.iter().map(f).collect()))
    };
    column("range_m", |r| r.range_m)?;
    column("range_al", |r| r.range_al)?;
    column("e_rd_lx", |r| r.e_rd_lx)?;
    column("e_rs_lx", |r| r.e_rs_lx)?;
    column("e_rsum_lx", |r| r.e_rsum_lx)?;
    column("target_luminance_cd_m2", |r| r.target_luminance_cd_m2)?;
    column("path_luminance_cd_m2", |r| r.path_luminance_cd_m2)?;
    column("background_luminance_cd_m2", |r| r.background_luminance_cd_m2)?;
    column("contrast", |r| r.contrast.unwrap_or(f64::NAN))?;
    let flag = |key: &str, f: fn(&EvaluationRecord) -> bool| -> PyResult<()> {
        out.set_item(key, PyArray1::from_vec(py, records.iter().map(f).collect()))
    };
    flag("contrast_defined", |r| r.contrast.is_some())?;
    flag("energy_ok", |r| r.energy_ok)?;
    flag("contrast_ok", |r| r.contrast_ok)?;
    flag("detectable", |r| r.detectable)?;
    flag("imaging", |r| r.imaging)?;
    let layers: Vec<&str> = records.iter().map(|r| r.layer).collect();
    out.set_item("layer", py.import("numpy")?.call_method1("asarray", (layers,))?)?;
    let mut warnings: Vec<String> = Vec::new();
    for w in records.iter().flat_map(|r| &r.warnings) {
        if !warnings.contains(w) {
            warnings.push(w.clone());
        }
    }
    out.set_item("warnings", warnings)?;
    Ok(out)
}

/// The detection scan (docs/model.md §7): the dict `uwllf detect --format json` prints —
/// `detection_distance_m` and `_al` (None when never detectable), `limited_by`,
/// `dof_intervals_m`, `full_dof`, `energy_limit_m`, the thresholds, `warnings`, the
/// provenance and the filled-in `scenario`.
#[pyfunction]
#[pyo3(signature = (scenario))]
pub fn detect<'py>(py: Python<'py>, scenario: &Scenario) -> PyResult<Bound<'py, PyAny>> {
    let m = scenario.model(py)?;
    let d = py.detach(|| m.detect()).map_err(|e| value_error(format!("detect: {e}")))?;
    as_dict(py, scenario, &DetectionRecord::new(&d, m))
}
