//! `uwllf.render`: one image of what the camera sees, its label mask and the scene luminance
//! (the single-scattering renderer and the sensor model of `uwllf-render`, docs/model.md §9),
//! as `uwllf render` makes them with its defaults: a plain board the size of the scenario's
//! target, no pool, one sample a pixel, auto exposure, a 16-bit sensor.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use uwllf_model::Model;
use uwllf_render::render::image_size;
use uwllf_render::sensor::{Sensor, masked_contrast};
use uwllf_render::{Board, Pinhole, RenderScene, RenderSettings, render as render_scene};
use uwllf_workflow::geometry::GeometryOptions;

use crate::interrupt::interruptible;
use crate::scenario::Scenario;
use crate::value_error;

/// The board `uwllf render` and `uwllf montecarlo` use by default (their geometry options'
/// defaults): plain, the size and reflectance of the scenario's target, facing the camera at
/// the target's range.
pub(crate) fn plain_board(scene: &uwllf_optics::Scene) -> PyResult<Board> {
    let (board, _) = GeometryOptions::default().surfaces(scene).map_err(value_error)?;
    Ok(board)
}

/// `data` (row after row) as a numpy array of shape `(height, width)`.
fn image<'py, T: numpy::Element>(
    py: Python<'py>,
    data: Vec<T>,
    width: u32,
    height: u32,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, data).reshape([height as usize, width as usize])?.into_any())
}

/// Renders the scenario with its target at `range_m` [m] on the axis (default the
/// scenario's), `resolution_px = (width, height)` [px] (default the camera's), with sensor
/// noise (shot and read noise drawn from `seed`) or the exact linear image (`noise=False`).
///
/// Returns a dict: `image` (uint16 digital numbers), `mask` (uint8: 255 target, 128 the
/// background ring, 0 neither) and `radiance` (float64 scene luminance [cd/m²]), each of shape
/// `(height, width)`; and `range_m`, `exposure_s` [s], `gain_dn_per_e`, `saturated_pixels`,
/// `measured_contrast` (from the image and the mask), `luminance_contrast` (from the scene
/// luminance), `model_contrast` (the model's on the axis, Eq. 7; each None where undefined),
/// `seed`, `noise`.
///
/// Raises `ValueError` for a range or resolution the renderer refuses. The GIL is released
/// while it renders; Ctrl-C stops it within a row of pixels (`KeyboardInterrupt`).
#[pyfunction]
#[pyo3(signature = (scenario, *, range_m = None, resolution_px = None, noise = true, seed = 1))]
pub fn render<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    range_m: Option<f64>,
    resolution_px: Option<(i64, i64)>,
    noise: bool,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let resolved = &scenario.loaded.resolved;
    let mut scene = resolved.scene.clone();
    if let Some(r) = range_m {
        if !(r.is_finite() && r > 0.0) {
            return Err(value_error(format!("render: range_m must be positive and finite, got {r} m")));
        }
        scene.target =
            scene.target.at_range(r).map_err(|e| value_error(format!("render: range_m = {r} m: {e}")))?;
    }
    let (cw, ch) = scene.camera.resolution_px();
    let (w, h) = resolution_px.unwrap_or((cw.into(), ch.into()));
    let (w, h) =
        image_size(w, h).map_err(|why| value_error(format!("render: resolution_px ({w}, {h}) {why}")))?;
    let board = plain_board(&scene)?;
    let sensor = Sensor { noise, ..Sensor::default() }.validated().map_err(value_error)?;
    let settings = RenderSettings::new(w, h);
    let options = resolved.options;
    let done = interruptible(py, |stop| -> Result<_, String> {
        let model = Model::new(scene, options).map_err(|e| format!("preparing the model: {e}"))?;
        let model_eval = model.evaluate_range(model.scene().target.range_m()).map_err(|e| e.to_string())?;
        let rs = RenderScene::new(model, board, None).map_err(|e| e.to_string())?;
        let image = render_scene(&rs, &settings, &stop).map_err(|e| e.to_string())?;
        let camera = &rs.model.scene().camera;
        let frame = sensor.expose(&image.luminance, camera, &Pinhole::new(camera, w, h), seed);
        Ok((image, frame, model_eval.contrast, rs.board.centre_m.z))
    });
    let (scene_image, frame, model_contrast, range) =
        done?.map_err(|e| value_error(format!("render: {e}")))?;
    let out = PyDict::new(py);
    out.set_item("measured_contrast", masked_contrast(&frame.dn, &scene_image.mask, sensor.black_level_dn))?;
    out.set_item("luminance_contrast", scene_image.mask_contrast())?;
    out.set_item("model_contrast", model_contrast)?;
    out.set_item("range_m", range)?;
    out.set_item("exposure_s", frame.exposure_s)?;
    out.set_item("gain_dn_per_e", frame.gain_dn_per_e)?;
    out.set_item("saturated_pixels", frame.saturated_pixels)?;
    out.set_item("seed", seed)?;
    out.set_item("noise", noise)?;
    out.set_item("image", image(py, frame.dn.data, w, h)?)?;
    out.set_item("mask", image(py, scene_image.mask.data, w, h)?)?;
    out.set_item("radiance", image(py, scene_image.luminance.data, w, h)?)?;
    Ok(out)
}
