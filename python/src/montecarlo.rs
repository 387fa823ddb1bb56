//! `uwllf.montecarlo`: photon transport on the camera axis (`uwllf montecarlo --axis`), the
//! independent check on the model: the quantities of Eq. 7 with their standard errors, split
//! by scattering order.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use uwllf_montecarlo::image::{Region, region_mean, regions, render_until};
use uwllf_montecarlo::line_of_sight::{AXIS_STREAM, Estimator};
use uwllf_montecarlo::{Estimate, LineOfSightEstimate, Strategies, TraceSettings, Tracer};
use uwllf_optics::Pinhole;
use uwllf_optics::UnitVec3;
use uwllf_workflow::transport::MAX_IMAGE_PATHS;

use crate::image::plain_board;
use crate::interrupt::interruptible;
use crate::scenario::Scenario;
use crate::value_error;

/// Most paths a run (each of the two runs, with and without the target): the CLI's cap,
/// about an hour of tracing.
const MAX_SAMPLES: u64 = uwllf_workflow::transport::MAX_LINE_PATHS;
/// Paths on the axis by default (each of the two runs), as `uwllf montecarlo --axis`.
const LINE_SAMPLES: u64 = 1_000_000;
/// Paths a pixel by default, as `uwllf montecarlo --resolution`.
const PIXEL_SAMPLES: u64 = 64;

/// Backward path tracing along the camera axis, to the scenario's target at `range_m` [m]
/// (default the scenario's) and, for the background, past it: `samples` paths each (at least
/// 2), `max_scatter` events at most, random streams keyed by `seed` (so the result does not
/// depend on the thread count, and equals `uwllf montecarlo --axis` with the same seed).
///
/// Returns a dict of means [cd/m², lx] each with its standard error under `<key>_stderr`:
/// `target_luminance_cd_m2` (L_T), `path_luminance_cd_m2` (L(0, r0)),
/// `background_luminance_cd_m2` (L(0, r2)), `apparent_target_luminance_cd_m2`, `contrast`
/// (None without background light), the single- and multiple-scattering parts, the direct and
/// scattered target luminance, `received_illuminance_lx`; and `range_m`, `samples`, `seed`,
/// `max_scatter`, the largest path's shares (a heavy tail when large), and the provenance
/// (`uwllf_version`, `scenario_name`, `scenario_origin`).
///
/// With `resolution_px = (width, height)` it makes the camera's image instead (`uwllf
/// montecarlo --resolution WxH`): `samples` paths a pixel (default 64) through jittered points
/// of each pixel, and returns `luminance` and `stderr` (float64 [cd/m²], shape `(height,
/// width)`, equal to the CLI's `luminance.npy` and `stderr.npy` with the same seed), `regions`
/// (uint8: 255 the board, 128 the background ring, 0 the rest), `target_mean_cd_m2` and
/// `background_ring_mean_cd_m2` with their `_stderr` (None for an empty region),
/// `samples_per_pixel`, `resolution_px`, `wall_s` and the run's settings.
///
/// Raises `ValueError` for a bad range, sample count, resolution or scatter limit. Ctrl-C stops
/// either mode (within a round of paths, or a row of the image) and raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scenario, *, range_m = None, samples = None, seed = 1, max_scatter = 64, resolution_px = None))]
pub fn montecarlo<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    range_m: Option<f64>,
    samples: Option<u64>,
    seed: u64,
    max_scatter: u32,
    resolution_px: Option<(i64, i64)>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut scene = scenario.loaded.resolved.scene.clone();
    if let Some(r) = range_m {
        let max = uwllf_model::model::MAX_RANGE_M;
        if !(r.is_finite() && r > 0.0 && r <= max) {
            return Err(value_error(format!("montecarlo: range_m must lie in (0, {max}] m, got {r} m")));
        }
        scene.target =
            scene.target.at_range(r).map_err(|e| value_error(format!("montecarlo: range_m = {r} m: {e}")))?;
    }
    let trace = TraceSettings::new(max_scatter, Strategies::default())
        .map_err(|e| value_error(format!("montecarlo: max_scatter = {max_scatter}: {e}")))?;
    let mc = uwllf_workflow::transport::mc_scene(&scene, Some(plain_board(&scene)?), None)
        .map_err(|e| value_error(format!("montecarlo: {e}")))?;
    if let Some(resolution) = resolution_px {
        return image(py, scenario, &scene, &mc, trace, resolution, samples.unwrap_or(PIXEL_SAMPLES), seed);
    }
    let samples = samples.unwrap_or(LINE_SAMPLES);
    uwllf_workflow::paths::check_paths("samples", "on a line of sight", samples, MAX_SAMPLES)
        .map_err(|e| value_error(format!("montecarlo: {e}")))?;
    let r = interruptible(py, |stop| {
        LineOfSightEstimate::run_until(
            &mc,
            trace,
            Estimator::Backward,
            UnitVec3::Z,
            samples,
            seed,
            AXIS_STREAM,
            |_, _, _| stop.flow(),
        )
    })?
    .map_err(|e| value_error(format!("montecarlo: {e}")))?;
    let out = PyDict::new(py);
    let provenance = scenario.loaded.provenance();
    out.set_item("uwllf_version", provenance.uwllf_version)?;
    out.set_item("scenario_name", provenance.scenario_name)?;
    out.set_item("scenario_origin", provenance.scenario_origin)?;
    let put = |key: &str, e: Estimate| -> PyResult<()> {
        out.set_item(key, e.mean)?;
        out.set_item(format!("{key}_stderr"), e.stderr)
    };
    put("target_luminance_cd_m2", r.target_luminance())?;
    put("path_luminance_cd_m2", r.path_luminance())?;
    put("background_luminance_cd_m2", r.background_luminance())?;
    put("apparent_target_luminance_cd_m2", r.apparent_luminance())?;
    match r.contrast() {
        Some(c) => put("contrast", c)?,
        None => {
            out.set_item("contrast", py.None())?;
            out.set_item("contrast_stderr", py.None())?;
        }
    }
    // The path as the background less what the board blocks (above) and as the target's run
    // gives it: two estimates of one quantity, as `uwllf montecarlo --axis` prints them.
    if let Some(b) = r.blocked {
        put("blocked_luminance_cd_m2", b.light)?;
    }
    put("target_run_path_luminance_cd_m2", r.with_target.path)?;
    put("single_scatter_path_luminance_cd_m2", r.with_target.path_single)?;
    put("multiple_scatter_path_luminance_cd_m2", r.with_target.path_multiple)?;
    put("target_direct_luminance_cd_m2", r.with_target.target_direct)?;
    put("target_scattered_luminance_cd_m2", r.with_target.target_scattered)?;
    put("single_scatter_background_luminance_cd_m2", r.background.path_single)?;
    put("multiple_scatter_background_luminance_cd_m2", r.background.path_multiple)?;
    let k = scene.camera.luminance_to_illuminance();
    let e = r.target_luminance();
    put("received_illuminance_lx", Estimate { mean: e.mean * k, stderr: e.stderr * k })?;
    out.set_item("largest_path_share_with_target", r.with_target.largest_share)?;
    out.set_item("largest_path_share_background", r.background.largest_share)?;
    out.set_item("range_m", scene.target.range_m())?;
    out.set_item("range_al", scene.water.range_al(scene.target.range_m()))?;
    out.set_item("samples", samples)?;
    out.set_item("seed", seed)?;
    out.set_item("max_scatter", max_scatter)?;
    Ok(out)
}

/// [`montecarlo`]'s image mode: the camera's image by backward tracing, as `uwllf montecarlo
/// --resolution` makes it (the same pinhole, board, streams and regions).
#[allow(clippy::too_many_arguments)]
fn image<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    scene: &uwllf_optics::Scene,
    mc: &uwllf_montecarlo::McScene,
    trace: TraceSettings,
    (w, h): (i64, i64),
    samples: u64,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let (w, h) = uwllf_render::render::image_size(w, h)
        .map_err(|why| value_error(format!("montecarlo: resolution_px ({w}, {h}) {why}")))?;
    uwllf_workflow::paths::check_paths("samples", "a pixel", samples, MAX_IMAGE_PATHS)
        .map_err(|e| value_error(format!("montecarlo: {e}")))?;
    let paths = samples.saturating_mul(u64::from(w) * u64::from(h));
    if paths > MAX_IMAGE_PATHS {
        return Err(value_error(format!(
            "montecarlo: samples = {samples} a pixel over {w} × {h} px is {paths} paths, more than the \
             limit of {MAX_IMAGE_PATHS} (about an hour of tracing); lower samples or resolution_px"
        )));
    }
    let pinhole = Pinhole::new(&scene.camera, w, h);
    let tracer = Tracer::new(mc, trace);
    let start = std::time::Instant::now();
    let img = interruptible(py, |stop| {
        render_until(&tracer, &pinhole, samples, seed, None, || {}, || stop.is_set())
    })?
    .ok_or_else(|| value_error("montecarlo: stopped before the image was finished"))?;
    let wall = start.elapsed().as_secs_f64();
    let region = regions(&pinhole, mc.board());
    let out = PyDict::new(py);
    let provenance = scenario.loaded.provenance();
    out.set_item("uwllf_version", provenance.uwllf_version)?;
    out.set_item("scenario_name", provenance.scenario_name)?;
    out.set_item("scenario_origin", provenance.scenario_origin)?;
    for (name, r) in
        [("target_mean_cd_m2", Region::Target), ("background_ring_mean_cd_m2", Region::BackgroundRing)]
    {
        let e = region_mean(&img, &region, r);
        out.set_item(name, e.map(|e| e.mean))?;
        out.set_item(format!("{name}_stderr"), e.map(|e| e.stderr))?;
    }
    let shape = [h as usize, w as usize];
    out.set_item("luminance", PyArray1::from_vec(py, img.luminance).reshape(shape)?)?;
    out.set_item("stderr", PyArray1::from_vec(py, img.stderr).reshape(shape)?)?;
    out.set_item(
        "regions",
        PyArray1::from_vec(py, uwllf_workflow::regions::labels_of(&region)).reshape(shape)?,
    )?;
    out.set_item("resolution_px", (w, h))?;
    out.set_item("samples_per_pixel", samples)?;
    out.set_item("vertices", img.vertices)?;
    out.set_item("wall_s", wall)?;
    out.set_item("range_m", scene.target.range_m())?;
    out.set_item("range_al", scene.water.range_al(scene.target.range_m()))?;
    out.set_item("seed", seed)?;
    out.set_item("max_scatter", trace.max_scatter)?;
    Ok(out)
}
