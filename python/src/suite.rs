//! `uwllf.suite_*`: the validation suite (`uwllf validate --suite`) one configuration at a
//! time, for `uwllf.distributed` (or any scheduler): list the configurations, claim the
//! output directory and learn what is pending, run one configuration into it (a task on a
//! worker), record a task that failed for good, and assemble the tables. The files are the
//! CLI's (`runs/NAME.json`, `failed/NAME.json`, `suite.csv`, …, `uwllf_workflow::suite`), so a
//! run the CLI began can be finished here and the other way round.

use std::path::PathBuf;

use pyo3::prelude::*;
use serde::Serialize;
use uwllf_workflow::Error;
use uwllf_workflow::check::Precision;
use uwllf_workflow::suite::{self, Configuration, Outcome, SuiteDir, SuiteOptions};
use uwllf_workflow::transport::EstimatorKind;

use crate::interrupt::interruptible;
use crate::{scenario_error, value_error};

/// The library's error as Python sees it: `ScenarioError` for a scenario that cannot be read,
/// `OSError` for a file, `ValueError` for everything a caller can fix by changing arguments
/// (an option, the suite, the output directory), `RuntimeError` for the rest.
pub(crate) fn py_error(e: Error) -> PyErr {
    match e {
        Error::Scenario(s) => scenario_error(&s),
        Error::Io { .. } | Error::Record { .. } => pyo3::exceptions::PyOSError::new_err(e.to_string()),
        Error::InvalidOption(_) | Error::Suite(_) | Error::OutputDir(_) | Error::Input(_) => value_error(e),
        e => pyo3::exceptions::PyRuntimeError::new_err(e.to_string()),
    }
}

/// `value` as Python objects (through JSON: the keys and numbers of the CLI's files).
fn to_python<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text =
        serde_json::to_string(value).map_err(|e| value_error(format!("serialising the result: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The options of a validation suite run (`uwllf validate --suite`), checked once: what every
/// `suite_*` function takes first, so the pieces of one run cannot disagree.
#[pyclass(module = "uwllf", name = "SuiteOptions", frozen)]
#[derive(Clone)]
pub struct PySuiteOptions {
    /// The options as the workflow reads them.
    options: SuiteOptions,
    /// The keywords they were made from (for `repr` and pickling: a Dask task takes a copy).
    keywords: Keywords,
}

/// The constructor's keywords, kept as given.
#[derive(Clone, Serialize)]
struct Keywords {
    samples: u64,
    seed: u64,
    max_scatter: u32,
    estimator: String,
    ranges_al: Option<Vec<f64>>,
    pool: bool,
    only: Option<Vec<String>>,
    target_error: Option<f64>,
    max_samples: Option<u64>,
}

#[pymethods]
impl PySuiteOptions {
    /// The suite in `suite_dir` (its `suite.toml`, or every `*.toml`) with the options of
    /// `uwllf validate --suite`: `samples` paths per range and run, taken on towards a relative
    /// standard error `target_error` (`--target-error`) up to `max_samples` paths (default 8 ×
    /// `samples`), the random streams of `seed`, at most `max_scatter` events a path, the
    /// line-of-sight `estimator` (`"backward"` or `"combined"`), `ranges_al` [AL of each
    /// scenario's `c_ref`] in place of the suite file's, `pool` puts every scenario in the
    /// paper's pool, `only` these configurations (by name).
    ///
    /// Raises `ValueError` for an option no configuration could run with.
    #[new]
    #[pyo3(signature = (suite_dir, *, samples = suite::SUITE_SAMPLES, seed = 1, max_scatter = 64,
        estimator = "backward", ranges_al = None, pool = false, only = None, target_error = None,
        max_samples = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        suite_dir: PathBuf,
        samples: u64,
        seed: u64,
        max_scatter: u32,
        estimator: &str,
        ranges_al: Option<Vec<f64>>,
        pool: bool,
        only: Option<Vec<String>>,
        target_error: Option<f64>,
        max_samples: Option<u64>,
    ) -> PyResult<Self> {
        let mut o = SuiteOptions::new(suite_dir);
        o.samples = samples;
        o.transport.seed = seed;
        o.transport.max_scatter = max_scatter;
        o.transport.estimator = [EstimatorKind::Backward, EstimatorKind::Combined]
            .into_iter()
            .find(|k| k.name() == estimator)
            .ok_or_else(|| {
                value_error(format!("estimator must be \"backward\" or \"combined\", got {estimator:?}"))
            })?;
        if max_samples.is_some() && target_error.is_none() {
            return Err(value_error("max_samples caps a run taken to target_error: give target_error too"));
        }
        o.precision = target_error.map(|relative| Precision::to_target(relative, max_samples, samples));
        o.ranges_al = ranges_al.clone();
        o.geometry.pool = pool;
        o.only = only.clone().unwrap_or_default();
        o.check().map_err(py_error)?;
        let keywords = Keywords {
            samples,
            seed,
            max_scatter,
            estimator: estimator.to_string(),
            ranges_al,
            pool,
            only,
            target_error,
            max_samples,
        };
        Ok(PySuiteOptions { options: o, keywords })
    }

    /// The suite directory.
    #[getter]
    fn suite_dir(&self) -> PathBuf {
        self.options.suite_dir.clone()
    }

    /// The keywords, as a dict (`SuiteOptions(suite_dir, **options.keywords())` is a copy).
    fn keywords<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.keywords)
    }

    /// For `pickle` (a Dask task carries the options to its worker): made again from the
    /// same keywords, and so checked again.
    fn __getnewargs_ex__<'py>(&self, py: Python<'py>) -> PyResult<((PathBuf,), Bound<'py, PyAny>)> {
        Ok(((self.options.suite_dir.clone(),), self.keywords(py)?))
    }

    fn __repr__(&self) -> PyResult<String> {
        let k = serde_json::to_value(&self.keywords).map_err(|e| value_error(e.to_string()))?;
        let fields: Vec<String> = k
            .as_object()
            .into_iter()
            .flatten()
            .filter(|(_, v)| !v.is_null())
            .map(|(name, v)| format!("{name}={}", python_literal(v)))
            .collect();
        Ok(format!("SuiteOptions({:?}, {})", self.options.suite_dir.display().to_string(), fields.join(", ")))
    }
}

/// A JSON value as Python source (`True`, `[1.0, 2.0]`, `"backward"`).
fn python_literal(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Bool(b) => if *b { "True" } else { "False" }.to_string(),
        serde_json::Value::Array(items) => {
            format!("[{}]", items.iter().map(python_literal).collect::<Vec<_>>().join(", "))
        }
        other => other.to_string(),
    }
}

/// `options` with every configuration selectable: a task runs or records the one it names,
/// whatever `only` the run was opened with.
fn unselected(options: &PySuiteOptions) -> SuiteOptions {
    SuiteOptions { only: Vec::new(), ..options.options.clone() }
}

/// The configuration `name` of `o`'s suite.
fn configuration(o: &SuiteOptions, name: &str) -> PyResult<Configuration> {
    let all = suite::configurations(o).map_err(py_error)?;
    let names: Vec<&str> = all.iter().map(|c| c.name.as_str()).collect();
    all.iter().find(|c| c.name == name).cloned().ok_or_else(|| {
        value_error(format!("name: no configuration `{name}` in the suite (it has {})", names.join(", ")))
    })
}

/// The configurations of the suite `options` names (`only` and `ranges_al` applied): a list of
/// dicts `name`, `file`, `pool`, `ranges_al`.
///
/// Raises `ValueError` for a suite that cannot be read or an unknown name in `only`.
#[pyfunction]
pub fn suite_configurations<'py>(py: Python<'py>, options: &PySuiteOptions) -> PyResult<Bound<'py, PyAny>> {
    to_python(py, &suite::configurations(&options.options).map_err(py_error)?)
}

/// Claims `output_dir` for the suite run of `options` (as `uwllf validate --suite -o`: a new
/// or empty directory, or a suite run of the same options, which is resumed; other options,
/// or a directory uwllf did not write, are refused unless `force`) and returns the names of
/// the configurations not yet done, in the suite's order. The lock is released on return: run
/// the pending configurations with [`suite_run_configuration`], then [`suite_assemble`].
///
/// Raises `ValueError` for a refused directory.
#[pyfunction]
#[pyo3(signature = (options, output_dir, *, force = false))]
pub fn suite_open(options: &PySuiteOptions, output_dir: PathBuf, force: bool) -> PyResult<Vec<String>> {
    let o = &options.options;
    let all = suite::configurations(o).map_err(py_error)?;
    let dir = SuiteDir::open(&output_dir, o, force).map_err(py_error)?;
    Ok(dir.pending(&all).into_iter().map(|c| c.name).collect())
}

/// Runs the configuration `name` into `output_dir`, a directory [`suite_open`] claimed with the
/// same options (refused otherwise), on `threads` threads of its own (a Dask worker uses its
/// share of the cores; the result does not depend on the count: the random streams are keyed
/// by seed and path). Writes `runs/NAME.json`, or `failed/NAME.json` when the scenario cannot
/// be read or run, and returns a dict `name`, `done` (bool), `error` (None when done),
/// `wall_s`. The GIL is released meanwhile; Ctrl-C stops the run within a round of paths,
/// writes nothing (the configuration stays pending) and raises `KeyboardInterrupt`.
///
/// Raises `ValueError` for bad arguments or a directory not claimed with these options.
#[pyfunction]
#[pyo3(signature = (options, output_dir, name, *, threads = 1))]
pub fn suite_run_configuration<'py>(
    py: Python<'py>,
    options: &PySuiteOptions,
    output_dir: PathBuf,
    name: &str,
    threads: usize,
) -> PyResult<Bound<'py, PyAny>> {
    if !(1..=1024).contains(&threads) {
        return Err(value_error(format!("threads must lie in 1 … 1024, got {threads}")));
    }
    let o = unselected(options);
    let c = configuration(&o, name)?;
    let workers = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("starting {threads} threads: {e}")))?;
    // Ctrl-C stops the run after its round of paths: nothing is written, the configuration
    // stays pending, and KeyboardInterrupt is raised.
    let outcome = interruptible(py, |stop| {
        workers.install(|| suite::run_configuration_until(&output_dir, &c, &o, &|_, _| {}, &|| stop.is_set()))
    })?
    .map_err(py_error)?;
    #[derive(Serialize)]
    struct Ran<'a> {
        name: &'a str,
        done: bool,
        error: Option<&'a str>,
        wall_s: Option<f64>,
    }
    let ran = match &outcome {
        Outcome::Done(run) => Ran { name, done: true, error: None, wall_s: Some(run.wall_s) },
        Outcome::Failed(f) => Ran { name, done: false, error: Some(&f.error), wall_s: None },
    };
    to_python(py, &ran)
}

/// Records that the configuration `name` failed with `error` (`failed/NAME.json`, a row of
/// `errors.csv`): for a task that still failed after its retries (a worker that died), so
/// that nothing is dropped silently. The configuration stays pending.
///
/// Raises `ValueError` for bad arguments or a directory not claimed with these options.
#[pyfunction]
pub fn suite_record_failure(
    options: &PySuiteOptions,
    output_dir: PathBuf,
    name: &str,
    error: &str,
) -> PyResult<()> {
    let o = unselected(options);
    let c = configuration(&o, name)?;
    suite::record_failure(&output_dir, &c, &o, error).map_err(py_error)?;
    Ok(())
}

/// Assembles the suite in `output_dir` (claimed by [`suite_open`] with the same options) from
/// the files its configurations left: writes `suite.csv`, `suite.json`, `detection.csv`,
/// `errors.csv`, `maps/` and `report.html` as `uwllf validate --suite` does, and returns a
/// dict `rows` (the rows of suite.csv as dicts: `scenario`, `pool`, `range_m`, `range_al`,
/// `quantity`, `reading`, `model`, `mc`, `mc_stderr`, `relative_error`, `verdict`,
/// `mc_largest_path_share`, `mc_paths`), `errors` (dicts `scenario`, `file`, `error`; a configuration
/// that never ran is there as `not run`), `wall_s` (summed over the configurations) and
/// `written` (the directory).
///
/// Raises `ValueError` for a directory with another run's options.
#[pyfunction]
pub fn suite_assemble<'py>(
    py: Python<'py>,
    options: &PySuiteOptions,
    output_dir: PathBuf,
) -> PyResult<Bound<'py, PyAny>> {
    let o = &options.options;
    let all = suite::configurations(o).map_err(py_error)?;
    let assembled = py
        .detach(|| SuiteDir::open(&output_dir, o, false).and_then(|dir| dir.assemble(&all, o)))
        .map_err(py_error)?;
    #[derive(Serialize)]
    struct Assembled<'a> {
        rows: &'a [suite::SuiteRow],
        errors: &'a [suite::Failure],
        wall_s: f64,
        written: String,
    }
    to_python(
        py,
        &Assembled {
            rows: &assembled.rows,
            errors: &assembled.failures,
            wall_s: assembled.wall_s,
            written: assembled.written.display().to_string(),
        },
    )
}
