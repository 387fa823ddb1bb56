//! `uwllf.Scenario`: a resolved scenario file (docs/scenario.md) and the changes that return a
//! new one. A change is applied to the file before it is resolved (`uwllf_scenario::Edit`), the
//! way the CLI's flags are, so a bad value is refused by the same check with the same message,
//! naming the keyword that set it.

use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use pyo3::prelude::*;
use uwllf_model::Model;
use uwllf_optics::Pool;
use uwllf_scenario::file::{PhaseItem, PhaseSection, PhaseSpec, Uncertain};
use uwllf_scenario::{DEFAULT_ORIGIN, DEFAULT_SCENARIO, Edit, Loaded, ScenarioError as Error, ScenarioFile};

use crate::{scenario_error, value_error};

/// Name shown for a scenario given as text.
const TEXT_ORIGIN: &str = "scenario text";

/// One change to the file, in the order made.
#[derive(Debug, Clone)]
enum Change {
    /// `with_water(...)`.
    Water { c_per_m: Option<f64>, albedo: Option<f64>, phase: Option<Vec<String>> },
    /// `with_source(index, ...)`.
    Source { index: usize, divergence_rad: Option<f64>, intensity_cd: Option<f64> },
}

impl Change {
    /// Sets the keys of this change in `f`.
    fn apply(&self, f: &mut ScenarioFile) {
        match self {
            Change::Water { c_per_m, albedo, phase } => {
                if let Some(c) = *c_per_m {
                    // As `uwllf design --c-per-m`: `c` replaces a visibility, and `k` follows
                    // the new `c` (its default `c / 2.7`).
                    f.water.c_per_m = Some(Uncertain::Value(c));
                    f.water.visibility_m = None;
                    f.water.k_per_m = None;
                }
                if let Some(a) = *albedo {
                    f.water.albedo = Uncertain::Value(a);
                }
                if let Some(names) = phase {
                    f.water.phase = match names.as_slice() {
                        [one] => PhaseSpec::One(PhaseSection::Petzold { water: one.clone() }),
                        many => PhaseSpec::List(many.iter().cloned().map(PhaseItem::Name).collect()),
                    };
                }
            }
            Change::Source { index, divergence_rad, intensity_cd } => {
                // The index was checked against the file when the change was made.
                let s = &mut f.sources[*index];
                if let Some(phi) = *divergence_rad {
                    s.divergence_rad = Some(phi);
                    s.divergence_deg = None;
                }
                if let Some(i) = *intensity_cd {
                    s.intensity_cd = i;
                }
            }
        }
    }

    /// `(key, keyword)` of each key this change sets: an error at the key names the keyword.
    fn flags(&self) -> Vec<(String, String)> {
        match self {
            Change::Water { c_per_m, albedo, phase } => [
                (c_per_m.is_some(), "water.c_per_m", "with_water(c_per_m=…)"),
                (albedo.is_some(), "water.albedo", "with_water(albedo=…)"),
                (phase.is_some(), "water.phase", "with_water(phase=…)"),
            ]
            .into_iter()
            .filter(|(given, _, _)| *given)
            .map(|(_, key, keyword)| (key.to_string(), keyword.to_string()))
            .collect(),
            Change::Source { index, divergence_rad, intensity_cd } => {
                [(divergence_rad.is_some(), "divergence_rad"), (intensity_cd.is_some(), "intensity_cd")]
                    .into_iter()
                    .filter(|(given, _)| *given)
                    .map(|(_, key)| {
                        (format!("sources[{index}].{key}"), format!("with_source({index}, {key}=…)"))
                    })
                    .collect()
            }
        }
    }
}

/// A scenario: the scene, the model options and the design settings of a scenario file, every
/// default filled in and every value checked (docs/scenario.md).
///
/// Make one with `Scenario.default()` (the paper's design case), `Scenario.load(path)` or
/// `Scenario.from_toml(text)`; `with_water(...)` and `with_source(...)` return a changed copy.
/// A scenario never changes once made.
#[pyclass(frozen, module = "uwllf", name = "Scenario")]
pub struct Scenario {
    /// The file's text as read.
    text: Arc<str>,
    /// Its path, or what it is.
    origin: String,
    /// Where its relative paths (phase tables) start.
    base_dir: PathBuf,
    /// The changes made since it was read.
    changes: Vec<Change>,
    /// The resolved scenario (the pool of `in_pool`, if any, in its model options).
    pub(crate) loaded: Loaded,
    /// Its model, built on first use.
    model: OnceLock<Model>,
}

impl Scenario {
    /// Resolves `text` with `changes` applied.
    fn resolve(
        text: Arc<str>,
        origin: String,
        base_dir: PathBuf,
        changes: Vec<Change>,
        pool: Option<Pool>,
    ) -> Result<Self, Error> {
        let owned: Vec<(String, String)> = changes.iter().flat_map(Change::flags).collect();
        let apply = |f: &mut ScenarioFile| changes.iter().for_each(|c| c.apply(f));
        let edit = Edit {
            apply: Some(&apply),
            flags: owned.iter().map(|(k, f)| (k.as_str(), f.as_str())).collect(),
        };
        let mut loaded = uwllf_scenario::parse_edited(&text, &origin, &base_dir, &edit)?;
        loaded.resolved.options.pool = pool;
        Ok(Scenario { text, origin, base_dir, changes, loaded, model: OnceLock::new() })
    }

    /// [`Scenario::resolve`] as Python sees it: a `ScenarioError`, or the scenario with its
    /// warnings given to Python's `warnings` (a `UserWarning` each).
    fn make(
        py: Python<'_>,
        text: Arc<str>,
        origin: String,
        base_dir: PathBuf,
        changes: Vec<Change>,
        pool: Option<Pool>,
    ) -> PyResult<Self> {
        let s = Scenario::resolve(text, origin, base_dir, changes, pool).map_err(|e| scenario_error(&e))?;
        for line in s.loaded.warnings() {
            let message = CString::new(line.replace('\0', "\\0")).expect("NULs replaced");
            PyErr::warn(py, &py.get_type::<pyo3::exceptions::PyUserWarning>(), &message, 1)?;
        }
        Ok(s)
    }

    /// This scenario with `change` added.
    fn changed(&self, py: Python<'_>, change: Change) -> PyResult<Self> {
        let mut changes = self.changes.clone();
        changes.push(change);
        let pool = self.loaded.resolved.options.pool;
        Scenario::make(py, self.text.clone(), self.origin.clone(), self.base_dir.clone(), changes, pool)
    }

    /// The model of the scenario, built (with the GIL released) on first use.
    pub(crate) fn model(&self, py: Python<'_>) -> PyResult<&Model> {
        if let Some(m) = self.model.get() {
            return Ok(m);
        }
        let built = py
            .detach(|| self.loaded.resolved.model())
            .map_err(|e| value_error(format!("preparing the model of {}: {e}", self.loaded.origin)))?;
        Ok(self.model.get_or_init(|| built))
    }
}

#[pymethods]
impl Scenario {
    /// The embedded default scenario: the paper's design case (Table 2, Eq. 8–9).
    #[staticmethod]
    fn default(py: Python<'_>) -> PyResult<Self> {
        Scenario::make(
            py,
            DEFAULT_SCENARIO.into(),
            DEFAULT_ORIGIN.into(),
            PathBuf::from("."),
            Vec::new(),
            None,
        )
    }

    /// Reads the scenario file at `path` (TOML, docs/scenario.md); a phase table named in it
    /// is found relative to the file.
    ///
    /// Raises `OSError` (`FileNotFoundError`, …) when the file cannot be read and
    /// `ScenarioError` (naming the line, the key, the value and its unit) when it is not a
    /// valid scenario (or not UTF-8 text).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(&path).map_err(|e| match e.raw_os_error() {
            // `OSError(errno, strerror, filename)` is the subclass of the errno
            // (`FileNotFoundError`, `PermissionError`) and names the file.
            Some(errno) => pyo3::exceptions::PyOSError::new_err((errno, e.to_string(), origin.clone())),
            None => scenario_error(&Error::unreadable(&origin, e)),
        })?;
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        Scenario::make(py, text.into(), origin, base, Vec::new(), None)
    }

    /// Reads a scenario from TOML `text`; a phase table named in it is found relative to
    /// `base_dir` (default the working directory).
    ///
    /// Raises `ScenarioError` (naming the line, the key, the value and its unit) when it is not
    /// a valid scenario.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = None))]
    fn from_toml(py: Python<'_>, text: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let base = base_dir.unwrap_or_else(|| PathBuf::from("."));
        Scenario::make(py, text.into(), TEXT_ORIGIN.into(), base, Vec::new(), None)
    }

    /// The scenario as TOML with every default filled in (what `uwllf scenario show` prints),
    /// changes included: a valid file that `Scenario.from_toml` reads back to the same
    /// scenario.
    fn to_toml(&self) -> String {
        uwllf_scenario::to_toml(&self.loaded.resolved.filled)
    }

    /// A copy with the camera in the paper's pool (8 m × 3.6 m × 2 m), `camera_from_wall_m`
    /// [m] from its near wall, its walls and floor Lambertian of `reflectance`: under the
    /// multiple-scattering model they send part of the lamps' light back into the water
    /// (docs/multiple-scattering.md §5). `reflectance = None` puts it back in open water.
    ///
    /// Raises `ValueError` naming the keyword and the value when either is out of range.
    #[pyo3(signature = (*, reflectance = Some(0.3), camera_from_wall_m = 0.5))]
    fn in_pool(&self, py: Python<'_>, reflectance: Option<f64>, camera_from_wall_m: f64) -> PyResult<Self> {
        // The place from the wall is checked in open water too.
        let pool = uwllf_workflow::geometry::paper_pool(
            (reflectance.unwrap_or(0.0), "reflectance"),
            (camera_from_wall_m, "camera_from_wall_m"),
        )
        .map_err(|e| value_error(e.to_string()))?;
        let pool = reflectance.map(|_| pool);
        Scenario::make(
            py,
            self.text.clone(),
            self.origin.clone(),
            self.base_dir.clone(),
            self.changes.clone(),
            pool,
        )
    }

    /// The pool's reflectance, or `None` in open water.
    #[getter]
    fn pool_reflectance(&self) -> Option<f64> {
        self.loaded.resolved.options.pool.map(|p| p.reflectance)
    }

    /// A copy with the water changed: beam attenuation `c_per_m` [1/m] (the diffuse
    /// attenuation `k` then follows it, `c / 2.7`, and a visibility is dropped), single-
    /// scattering albedo `albedo` (b / c, in [0, 1)), and `phase`, a Petzold water's name
    /// (`"clear"`, `"coastal"`, `"turbid-harbor"`, `"average-particle"`) or a list of them.
    ///
    /// Raises `ScenarioError` naming the keyword, the value and its unit when the result is
    /// not a valid scenario.
    #[pyo3(signature = (*, c_per_m = None, albedo = None, phase = None))]
    fn with_water(
        &self,
        py: Python<'_>,
        c_per_m: Option<f64>,
        albedo: Option<f64>,
        phase: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let phase = match phase {
            None => None,
            Some(p) => Some(match p.extract::<String>() {
                Ok(one) => vec![one],
                Err(_) => p.extract::<Vec<String>>().map_err(|_| {
                    value_error("phase must be a Petzold water's name or a list of names (str)")
                })?,
            }),
        };
        if phase.as_ref().is_some_and(Vec::is_empty) {
            return Err(value_error("phase must name at least one Petzold water, got an empty list"));
        }
        self.changed(py, Change::Water { c_per_m, albedo, phase })
    }

    /// A copy with source `i` (0-based, in the order of the file's `[[sources]]`) changed:
    /// full divergence `divergence_rad` [rad] and on-axis intensity of one unit
    /// `intensity_cd` [cd].
    ///
    /// Raises `ValueError` when there is no source `i` and `ScenarioError` naming the keyword,
    /// the value and its unit when the result is not a valid scenario.
    #[pyo3(signature = (i, *, divergence_rad = None, intensity_cd = None))]
    fn with_source(
        &self,
        py: Python<'_>,
        i: i64,
        divergence_rad: Option<f64>,
        intensity_cd: Option<f64>,
    ) -> PyResult<Self> {
        let n = self.loaded.resolved.filled.sources.len();
        let index = usize::try_from(i).ok().filter(|&k| k < n).ok_or_else(|| {
            value_error(format!("with_source: no source {i}, the scenario has {n} (indices from 0)"))
        })?;
        self.changed(py, Change::Source { index, divergence_rad, intensity_cd })
    }

    /// The scenario's name (`name` in the file).
    #[getter]
    fn name(&self) -> String {
        self.loaded.resolved.name.clone()
    }

    /// Where it came from: its path, `"embedded default scenario"` or `"scenario text"`.
    #[getter]
    fn origin(&self) -> String {
        self.loaded.origin.clone()
    }

    /// What is allowed but likely a mistake (a source behind the camera), one line each;
    /// also given as `UserWarning`s when the scenario is made.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.loaded.warnings()
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?} from {})", self.loaded.resolved.name, self.loaded.origin)
    }
}
