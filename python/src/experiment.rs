//! `uwllf.experiment_curves`: the experiment's curves without images (docs/model.md §9 "Curves
//! without images", `uwllf experiment curves`), a thin front over
//! `uwllf_workflow::experiment::curves`. The run directory is the CLI's (curves.csv,
//! curves.json), so a run begun by one resumes in the other; the dict is the summary `uwllf
//! experiment curves --format json` prints, with every point beside it.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use uwllf_render::experiment::Plan;
use uwllf_workflow::experiment::curves::{self, CurvesRequest, Effort, EffortNames};
use uwllf_workflow::experiment::{Engine, plan};
use uwllf_workflow::geometry::GeometryOptions;
use uwllf_workflow::transport::TransportOptions;

use crate::interrupt::interruptible;
use crate::scenario::Scenario;
use crate::suite::py_error;
use crate::value_error;

/// The plan `spec` names: `"paper"` (Table 3) or a plan file, or a dict of the three lists
/// `distances_m`, `intensity_fractions`, `divergences_deg`; with its name for the records.
fn plan_of(spec: &Bound<'_, PyAny>) -> PyResult<(String, Plan)> {
    if let Ok(s) = spec.cast::<PyString>() {
        let name = s.to_string();
        return Ok((name.clone(), plan(&name).map_err(py_error)?));
    }
    let d = spec.cast::<PyDict>().map_err(|_| {
        value_error("plan must be \"paper\", a plan file's path or a dict of distances_m, intensity_fractions, divergences_deg")
    })?;
    let list = |key: &str| -> PyResult<Vec<f64>> {
        d.get_item(key)?.ok_or_else(|| value_error(format!("plan: the dict has no {key}")))?.extract()
    };
    let p = Plan {
        distances_m: list("distances_m")?,
        intensity_fractions: list("intensity_fractions")?,
        divergences_deg: list("divergences_deg")?,
    };
    if d.len() != 3 {
        return Err(value_error(
            "plan: the dict takes distances_m, intensity_fractions, divergences_deg only",
        ));
    }
    let p = p.validated().map_err(|e| value_error(format!("plan: {e}")))?;
    Ok(("dict".into(), p))
}

/// The plan's contrast `C` (Eq. 7) and received illuminance `E_Rsum` (Eq. 5) on the axis at
/// every (distance, intensity, divergence) without images, and each configuration's detection
/// distance, depth of field and negative-contrast zone (`uwllf experiment curves`).
///
/// `plan` is `"paper"` (Table 3), a plan file's path, or a dict of `distances_m` [m],
/// `intensity_fractions` and `divergences_deg` [deg]. `engine` is `"model"` (the analytic
/// model of the scenario) or `"montecarlo"` (line-of-sight photon transport, each value with its
/// standard error): `samples` paths a run, or else each point run until the standard error of
/// `C` is at most `max(target_se · |C|, target_se_abs)` with at most `max_paths` paths a run,
/// from the streams of `seed`, at most `max_scatter` scatterings a path. The run directory
/// `output_dir` gets curves.csv and curves.json; a rerun with the same arguments resumes
/// (`force=True` replaces a directory uwllf did not write or one with other options).
///
/// Returns the dict `uwllf experiment curves --format json` prints (`configurations`,
/// `failed`, `paths_traced`, …) with `points` the list of every point (curves.csv's rows).
/// Raises `ValueError` for a bad argument or an unusable directory. The GIL is released
/// while the curves run.
#[pyfunction]
#[pyo3(signature = (
    scenario, output_dir, *, plan = None, engine = "model", samples = None, target_se = 0.05,
    target_se_abs = 0.01, max_paths = 20_000_000, seed = 1, max_scatter = 64, force = false
))]
#[allow(clippy::too_many_arguments)]
pub fn experiment_curves<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    output_dir: PathBuf,
    plan: Option<&Bound<'py, PyAny>>,
    engine: &str,
    samples: Option<u64>,
    target_se: f64,
    target_se_abs: f64,
    max_paths: u64,
    seed: u64,
    max_scatter: u32,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let (plan_name, plan) = match plan {
        Some(p) => plan_of(p)?,
        None => ("paper".into(), Plan::paper()),
    };
    let engine = match engine {
        "model" => Engine::Model,
        "montecarlo" => Engine::MonteCarlo,
        other => {
            return Err(value_error(format!("engine must be \"model\" or \"montecarlo\", got {other:?}")));
        }
    };
    let effort = Effort::named(&EffortNames::KEYWORDS, samples, target_se, target_se_abs, max_paths)
        .map_err(py_error)?;
    let request = CurvesRequest {
        loaded: &scenario.loaded,
        plan_name,
        plan,
        engine,
        effort,
        transport: TransportOptions { seed, max_scatter, ..TransportOptions::default() },
        geometry: GeometryOptions::default(),
        output_dir,
        force,
    };
    let run = interruptible(py, |stop| curves::curves(&request, &stop))?.map_err(py_error)?;
    let mut summary = run.summary;
    summary["points"] =
        serde_json::to_value(&run.points).map_err(|e| value_error(format!("serialising the points: {e}")))?;
    let text =
        serde_json::to_string(&summary).map_err(|e| value_error(format!("serialising the result: {e}")))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.cast_into()?)
}
