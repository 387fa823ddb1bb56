//! `uwllf.design`: the design method of docs/model.md §8 (`uwllf design`), a thin front over
//! `uwllf_workflow::design`. The dict is the CLI's `summary.json` (`uwllf design --format
//! json`): the library's one `Summary`, serialised once by serde and read by Python's `json`,
//! so every float is the same double; the sweep comes beside it as numpy arrays. With
//! `report_dir` the report directory the CLI writes is written (a directory uwllf did not
//! write is refused, as the CLI refuses it).

use std::path::PathBuf;

use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use uwllf_design::{Coverage, FeasibleRegion, Margins, Policy};
use uwllf_workflow::check::Precision;
use uwllf_workflow::design::verify::{DEFAULT_SAMPLES, check_samples};
use uwllf_workflow::design::{Request, VerifyRequest};
use uwllf_workflow::staging::Staging;
use uwllf_workflow::transport::TransportOptions;

use crate::interrupt::interruptible;
use crate::scenario::Scenario;
use crate::suite::py_error;
use crate::value_error;

/// The sweep as flat columns, φ-major: what the numpy arrays are made of.
struct Sweep {
    phi_rad: Vec<f64>,
    intensity_cd: Vec<f64>,
    e_rsum_lx: Vec<f64>,
    contrast: Vec<f64>,
    feasible: Vec<bool>,
    detection_distance_m: Vec<f64>,
}

impl Sweep {
    fn new(region: &FeasibleRegion) -> Self {
        let cells = &region.cells;
        Sweep {
            phi_rad: region.rows.iter().map(|r| r.phi_rad).collect(),
            intensity_cd: region.intensities_cd.clone(),
            e_rsum_lx: cells.iter().map(|c| c.e_rsum_lx).collect(),
            contrast: cells.iter().map(|c| c.contrast.unwrap_or(f64::NAN)).collect(),
            feasible: cells.iter().map(|c| c.feasible()).collect(),
            detection_distance_m: cells.iter().map(|c| c.detection_distance_m.unwrap_or(f64::NAN)).collect(),
        }
    }
}

/// The design method on `scenario` (docs/model.md §8): sweep the designed source's divergence
/// and intensity at the design range in every sampled water, choose a point by the policy (or
/// evaluate the given `phi_rad` [rad] and `intensity_cd` [cd], both or neither), size the
/// light source in arrays (Eq. 10), check the coverage and say why a design is infeasible.
///
/// Returns the dict `uwllf design --format json` prints (the same keys and numbers:
/// `feasible`, `phi_a_rad`, `i_a_cd`, `detection_distance_m`, `water`, `paper_point`, …; its
/// `output_dir` is `report_dir` or `""`, its `files` those written) and `sweep`: the worst case
/// over the waters as numpy arrays, `phi_rad` (n_phi,) [rad], `intensity_cd` (n_i,) [cd],
/// and of shape (n_phi, n_i) `e_rsum_lx` [lx], `contrast` (NaN where undefined), `feasible`
/// (bool), `detection_distance_m` [m] (NaN where never detectable).
///
/// `energy_margin` and `contrast_margin` are the factors on `E_th` and `C_th` the design must
/// meet, `policy` one of `"min-flux"`, `"min-intensity"`, `"max-range"` (with `budget_cd` [cd]
/// its budget), `coverage_width_m` [m] the beam's least width at the design point (0: none);
/// unset, each is the scenario's `[design]`. `field=False` skips the field maps, the slowest
/// part (`--no-field`). With `report_dir` the report directory is written: `scenario.toml`,
/// `sweep.csv`, `range.csv`, `plots/`, `report.html`, `summary.json` (`force=True` replaces a
/// directory uwllf did not write). `verify=True` adds the Monte Carlo's check of the chosen point
/// and the built source (`--verify`: the summary's `verify`), at `samples` paths per range and
/// run (default 1e6, about a minute on two cores) from the streams of `seed`; with
/// `target_error` (a fraction) the design range's run and the background's go on from there, in
/// rounds, until their relative standard errors are at most that or a run has traced
/// `max_samples` paths (default 8 × `samples`), as `--target-error` and `--max-samples` do.
///
/// Raises `ValueError` for a bad argument or a report directory that cannot be used. The GIL
/// is released while the design runs.
#[pyfunction]
#[pyo3(signature = (
    scenario, *, energy_margin = None, contrast_margin = None, policy = None, budget_cd = None,
    coverage_width_m = None, phi_rad = None, intensity_cd = None, field = true, report_dir = None,
    force = false, verify = false, samples = None, seed = 1, target_error = None, max_samples = None
))]
#[allow(clippy::too_many_arguments)]
pub fn design<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    energy_margin: Option<f64>,
    contrast_margin: Option<f64>,
    policy: Option<&str>,
    budget_cd: Option<f64>,
    coverage_width_m: Option<f64>,
    phi_rad: Option<f64>,
    intensity_cd: Option<f64>,
    field: bool,
    report_dir: Option<PathBuf>,
    force: bool,
    verify: bool,
    samples: Option<u64>,
    seed: u64,
    target_error: Option<f64>,
    max_samples: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    let loaded = &scenario.loaded;
    let mut s = loaded.resolved.design.clone();
    s.margins = Margins::new(
        energy_margin.unwrap_or(s.margins.energy()),
        contrast_margin.unwrap_or(s.margins.contrast()),
    )
    .map_err(value_error)?;
    let budget = |p: Policy| match p {
        Policy::MaxRange { budget_cd } => budget_cd,
        _ => s.bounds.intensity_max_cd,
    };
    s.policy = match policy {
        None => s.policy,
        Some("min-flux") => Policy::MinFlux,
        Some("min-intensity") => Policy::MinIntensity,
        Some("max-range") => Policy::MaxRange { budget_cd: budget(s.policy) },
        Some(other) => {
            return Err(value_error(format!(
                "policy must be \"min-flux\", \"min-intensity\" or \"max-range\", got {other:?}"
            )));
        }
    };
    if let Some(b) = budget_cd {
        if !(b.is_finite() && b > 0.0) {
            return Err(value_error(format!("budget_cd must be positive and finite, got {b} cd")));
        }
        if !matches!(s.policy, Policy::MaxRange { .. }) {
            return Err(value_error("budget_cd applies to policy=\"max-range\" only"));
        }
        s.policy = Policy::MaxRange { budget_cd: b };
    }
    if let Some(w) = coverage_width_m {
        if !(w.is_finite() && w >= 0.0) {
            return Err(value_error(format!("coverage_width_m must be non-negative and finite, got {w} m")));
        }
        s.coverage = (w > 0.0).then_some(Coverage { min_width_m: w });
    }
    let point = match (phi_rad, intensity_cd) {
        (Some(phi), Some(i)) => Some((phi, i)),
        (None, None) => None,
        _ => return Err(value_error("phi_rad and intensity_cd go together: give both or neither")),
    };
    if max_samples.is_some() && target_error.is_none() {
        return Err(value_error("max_samples applies with target_error only"));
    }
    let verify = match (verify, samples.is_some() || target_error.is_some()) {
        (false, true) => return Err(value_error("samples and target_error apply to verify=True only")),
        (false, false) => None,
        (true, _) => {
            let n = samples.unwrap_or(DEFAULT_SAMPLES);
            check_samples("samples", n).map_err(py_error)?;
            Some(VerifyRequest {
                samples: n,
                transport: TransportOptions { seed, ..TransportOptions::default() },
                precision: target_error.map(|f| Precision::to_target(f, max_samples, n)),
            })
        }
    };
    let request = Request { settings: s, point, field, verify };
    request.check().map_err(py_error)?;

    let (json, sweep) = interruptible(py, |stop| {
        let mut staging = match &report_dir {
            Some(dir) => Some(Staging::begin(dir, "design", force)?),
            None => None,
        };
        let mut d = uwllf_workflow::design::design(loaded, &request, &stop)?;
        let json = match (&mut staging, &report_dir) {
            (Some(st), Some(dir)) => d.write(st, &dir.display().to_string())?,
            _ => d.summary.json()?,
        };
        if let Some(st) = staging {
            st.commit()?;
        }
        Ok::<_, uwllf_workflow::Error>((json, Sweep::new(&d.region)))
    })?
    .map_err(py_error)?;
    let out: Bound<'py, PyDict> = py.import("json")?.call_method1("loads", (json,))?.cast_into()?;
    let (n_phi, n_i) = (sweep.phi_rad.len(), sweep.intensity_cd.len());
    let grid = |v: Vec<f64>| Array2::from_shape_vec((n_phi, n_i), v).expect("a cell a (φ, I)");
    let arrays = PyDict::new(py);
    arrays.set_item("phi_rad", sweep.phi_rad.into_pyarray(py))?;
    arrays.set_item("intensity_cd", sweep.intensity_cd.into_pyarray(py))?;
    arrays.set_item("e_rsum_lx", grid(sweep.e_rsum_lx).into_pyarray(py))?;
    arrays.set_item("contrast", grid(sweep.contrast).into_pyarray(py))?;
    let feasible = Array2::from_shape_vec((n_phi, n_i), sweep.feasible).expect("a cell a (φ, I)");
    arrays.set_item("feasible", feasible.into_pyarray(py))?;
    arrays.set_item("detection_distance_m", grid(sweep.detection_distance_m).into_pyarray(py))?;
    out.set_item("sweep", arrays)?;
    Ok(out)
}
