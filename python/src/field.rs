//! `uwllf.field`: `E_Tsum` and `C` over a plane of points (paper Eq. 1–2 as a field, Figure 1;
//! `uwllf field`), as 2-D numpy arrays with their coordinates.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use uwllf_model::field::FieldPoint;
use uwllf_model::{FieldGrid, FieldMethod, Fill};
use uwllf_optics::Level;

use crate::interrupt::interruptible;
use crate::scenario::Scenario;
use crate::value_error;

/// The field of the scenario over the plane `y = y_m` [m]: `points = (columns, rows)` points
/// evenly spaced over `x_m = (from, to)` [m] across and `z_m = (from, to)` [m] along the axis
/// (default 0.1 m to the detection scan's end, at most 12 m). At each point a small Lambertian
/// patch faces the camera. `exact=False` shares lines of sight along rays through the camera
/// on the plane `y = 0` (as `uwllf field` does) and interpolates the target's light between
/// points where it does not bend (docs/model.md §6); `exact=True` integrates each point's own
/// line of sight and evaluates every point.
///
/// Returns a dict: `x_m` (columns,) and `z_m` (rows,) [m], `y_m`; arrays of shape
/// `(rows, columns)` — `e_tsum_lx` [lx] and one `e_<level>_lx` a level (`e_lilf_lx`, …),
/// `target_luminance_cd_m2`, `path_luminance_cd_m2`, `background_luminance_cd_m2` [cd/m²],
/// `contrast`; `defined` (bool) is False where a point could not be computed (all its values
/// NaN) and `contrast` is also NaN where it is undefined.
///
/// Raises `ValueError` for a grid the model refuses.
#[pyfunction]
#[pyo3(signature = (scenario, *, x_m = (-2.5, 2.5), z_m = None, y_m = 0.0, points = (512, 512), exact = false))]
pub fn field<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    x_m: (f64, f64),
    z_m: Option<(f64, f64)>,
    y_m: f64,
    points: (usize, usize),
    exact: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let model = scenario.model(py)?;
    let z = z_m.unwrap_or((0.1, model.options().detection.max_range_m().min(12.0)));
    let grid =
        FieldGrid::new(x_m, z, y_m, points).map_err(|e| value_error(format!("field: the grid: {e}")))?;
    // Exact: every point evaluated on its own line of sight; else shared rays, and the points
    // interpolated where the values do not bend (docs/model.md §6).
    let (method, fill) = if exact {
        (FieldMethod::Exact, Fill::EveryPoint)
    } else {
        (FieldMethod::polar_for(points), Fill::DEFAULT)
    };
    let f = interruptible(py, |stop| model.field(&grid, method, fill, &stop))?
        .map_err(|e| value_error(format!("field: {e}")))?;
    let (nx, nz) = (grid.xs_m.len(), grid.zs_m.len());
    let out = PyDict::new(py);
    let plane = |key: &str, value: &dyn Fn(&FieldPoint) -> Option<f64>| -> PyResult<()> {
        let data: Vec<f64> =
            f.points.iter().map(|p| p.as_ref().and_then(value).unwrap_or(f64::NAN)).collect();
        out.set_item(key, PyArray1::from_vec(py, data).reshape([nz, nx])?)
    };
    plane("e_tsum_lx", &|p| Some(p.e_tsum_lx.total()))?;
    for level in Level::ALL {
        plane(&format!("e_{}_lx", level.name().to_lowercase()), &|p| Some(p.e_tsum_lx[level]))?;
    }
    plane("target_luminance_cd_m2", &|p| Some(p.target_luminance))?;
    plane("path_luminance_cd_m2", &|p| Some(p.path_luminance))?;
    plane("background_luminance_cd_m2", &|p| Some(p.background_luminance))?;
    plane("contrast", &|p| p.contrast)?;
    let defined: Vec<bool> = f.points.iter().map(Option::is_some).collect();
    out.set_item("defined", PyArray1::from_vec(py, defined).reshape([nz, nx])?)?;
    out.set_item("x_m", PyArray1::from_slice(py, &grid.xs_m))?;
    out.set_item("z_m", PyArray1::from_slice(py, &grid.zs_m))?;
    out.set_item("y_m", grid.y_m)?;
    Ok(out)
}
