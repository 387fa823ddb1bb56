//! `uwllf montecarlo`: photon transport in the scenario's scene (issue: Monte Carlo). On a
//! line of sight (`--axis`, `--pixel`) it prints the quantities of Eq. 7 with standard errors,
//! split by scattering order; with `--regions-only` the target and background-ring means
//! (module `regions`); otherwise it renders the luminance image and its error image.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, ensure};
use serde_json::{Value, json};
use uwllf_imageio::{Gray, encode_npy_f64, encode_png8};
use uwllf_montecarlo::image::{Region, region_mean, regions, render_until};
use uwllf_montecarlo::line_of_sight::{AXIS_STREAM, Estimator};
use uwllf_montecarlo::region::RegionEffort;
use uwllf_montecarlo::{Estimate, LineOfSightEstimate, RayEstimate, TraceSettings, Tracer};
use uwllf_optics::{Pinhole, Scene, UnitVec3};
use uwllf_workflow::geometry::GeometryOptions;
use uwllf_workflow::regions::take_on_frame;
use uwllf_workflow::transport::TransportOptions;

use super::transport::{mc_scene, scene_json};
use crate::args::MonteCarloArgs;
use crate::output::{self, Format, num};
use crate::progress::Bar;
use crate::staging::Staging;

/// Paths on a line of sight by default (each of the two runs).
const DEFAULT_LINE_SAMPLES: u64 = 1_000_000;
/// Paths per pixel by default.
const DEFAULT_PIXEL_SAMPLES: u64 = 64;
/// A region's relative standard error with `--regions-only` by default.
const DEFAULT_REGION_ERROR: f64 = 0.05;
/// The most paths a region takes on its way to `--target-error` by default.
const DEFAULT_MAX_REGION_PATHS: u64 = 20_000_000;
/// Most pixels a side: the renderer's.
/// Most paths on a line of sight and for a whole image: the workflow's caps.
use uwllf_workflow::transport::{MAX_IMAGE_PATHS, MAX_LINE_PATHS as MAX_LINE_SAMPLES};

pub fn run(a: &MonteCarloArgs) -> anyhow::Result<ExitCode> {
    let mut loaded = crate::scenario::load(a.scenario.as_deref())?;
    if let Some(r) = a.range_m {
        ensure!(!r.is_nan(), "--range-m must be a finite number, got NaN");
        ensure!(r.is_finite() && r > 0.0, "--range-m must be positive and finite, got {r} m");
        let max = uwllf_model::model::MAX_RANGE_M;
        ensure!(r <= max, "--range-m {r:e} m is beyond the model's limit of {max} m");
        let s = &mut loaded.resolved.scene;
        s.target = s.target.at_range(r).context("--range-m")?;
    }
    let scene = loaded.resolved.scene.clone();
    let (w, h) = a.resolution;
    let (w, h) = uwllf_workflow::imaging::resolution(w, h).map_err(anyhow::Error::msg)?;
    let pinhole = Pinhole::new(&scene.camera, w, h);
    let trace = TransportOptions::from(&a.transport).settings()?;
    let (board, pool) = GeometryOptions::from(&a.geometry).surfaces(&scene)?;
    let mc = mc_scene(&scene, Some(board), pool)?;
    let line = a.axis || a.pixel.is_some();
    if let (true, Some(o)) = (line || a.regions_only, &a.output) {
        output::check_overwrite(o, a.force.force)?;
    }
    ensure!(
        a.max_paths.is_none() || a.regions_only || a.target_error.is_some(),
        "--max-paths caps the paths a region takes on its way to --target-error: give --target-error too"
    );
    let max_paths = a.max_paths.unwrap_or(DEFAULT_MAX_REGION_PATHS);
    if a.regions_only {
        ensure!(
            a.samples.is_none() || a.target_error.is_none(),
            "--samples fixes a region's paths and --target-error runs it to an error: give one of them"
        );
        let target_error = a.target_error.unwrap_or(DEFAULT_REGION_ERROR);
        let effort = uwllf_workflow::regions::effort("--samples", a.samples, target_error, max_paths)?;
        let head = head(a, &loaded, &scene, &trace);
        return regions_only(a, head, &scene, &mc, pool, trace, &pinhole, effort);
    }
    let samples = a.samples.unwrap_or(if line { DEFAULT_LINE_SAMPLES } else { DEFAULT_PIXEL_SAMPLES });
    uwllf_workflow::paths::check_at_least_two(
        "--samples",
        if line { "on a line of sight" } else { "a pixel" },
        samples,
    )?;
    if line {
        ensure!(
            samples <= MAX_LINE_SAMPLES,
            "--samples {samples} is more than the limit of {MAX_LINE_SAMPLES} paths on a line of sight \
             (about an hour of tracing; the default {DEFAULT_LINE_SAMPLES} gives about 0.1 % standard error)"
        );
    } else {
        let paths = samples.saturating_mul(w as u64 * h as u64);
        ensure!(
            paths <= MAX_IMAGE_PATHS,
            "--samples {samples} a pixel over {w}x{h} px is {paths} paths, more than the limit of \
             {MAX_IMAGE_PATHS} (about an hour of tracing); lower --samples or --resolution"
        );
    }
    let head = head(a, &loaded, &scene, &trace);
    if line {
        let direction = match a.pixel {
            None => UnitVec3::Z,
            Some((x, y)) => {
                ensure!(x < w && y < h, "--pixel {x},{y} is outside the {w}x{h} px image");
                pinhole.centre_ray(x, y)
            }
        };
        let stream = a.pixel.map_or(AXIS_STREAM, |(x, y)| u64::from(y) * w as u64 + u64::from(x));
        line_of_sight(
            a,
            head,
            &mc,
            trace,
            direction,
            stream,
            samples,
            scene.camera.luminance_to_illuminance(),
        )
    } else {
        let names: Vec<&str> = scene.sources.iter().map(|s| s.name()).collect();
        // Validated before the frame is traced, not after.
        let take_on = a
            .target_error
            .map(|e| uwllf_workflow::regions::effort("--samples", None, e, max_paths))
            .transpose()?;
        image(a, &names, head, &mc, trace, &pinhole, samples, take_on)
    }
}

/// What every output of the command starts with.
fn head(a: &MonteCarloArgs, loaded: &crate::scenario::Loaded, scene: &Scene, trace: &TraceSettings) -> Value {
    json!({
        "uwllf_version": env!("CARGO_PKG_VERSION"),
        "scenario_name": loaded.resolved.name,
        "scenario_origin": loaded.origin,
        "range_m": scene.target.range_m(),
        "range_al": scene.water.range_al(scene.target.range_m()),
        "max_scatter": trace.max_scatter,
        "seed": a.transport.seed,
        "strategies": trace
            .strategies
            .named()
            .into_iter()
            .map(|(name, on)| (name.to_string(), Value::Bool(on)))
            .collect::<serde_json::Map<_, _>>(),
        "threads": rayon::current_num_threads(),
    })
}

/// `--regions-only`: the two region means and the contrast, without the image.
#[allow(clippy::too_many_arguments)]
fn regions_only(
    a: &MonteCarloArgs,
    mut out: Value,
    scene: &Scene,
    mc: &uwllf_montecarlo::McScene,
    pool: Option<uwllf_optics::Pool>,
    trace: TraceSettings,
    pinhole: &Pinhole,
    effort: RegionEffort,
) -> anyhow::Result<ExitCode> {
    use uwllf_workflow::regions::{BackgroundFrom, pixels_labelled, solve};
    let labels = uwllf_workflow::regions::labels(pinhole, mc.board());
    let target = pixels_labelled(&labels, uwllf_imageio::mask::TARGET);
    let ring = pixels_labelled(&labels, uwllf_imageio::mask::BACKGROUND);
    let bar = Bar::new("regions", crate::progress::quiet());
    let start = Instant::now();
    let r = solve(
        mc,
        || mc_scene(scene, None, pool),
        pinhole,
        &target,
        &ring,
        trace,
        effort,
        a.transport.seed,
        0,
        &|note| bar.set(0, 0, note),
    )?;
    let wall = start.elapsed().as_secs_f64();
    bar.finish();
    let (w, h) = (pinhole.width, pinhole.height);
    let c = r.contrast();
    out["mode"] = json!("regions");
    out["resolution_px"] = json!([w, h]);
    out["effort"] = match effort {
        RegionEffort::Fixed(s) => json!({ "paths_per_region": s }),
        RegionEffort::Target { relative, max_paths, .. } => {
            json!({ "target_relative_error": relative, "max_paths_per_region": max_paths })
        }
    };
    let region = |e: &RayEstimate, pixels: usize| {
        json!({
            "mean_cd_m2": e.total.mean,
            "stderr_cd_m2": e.total.stderr,
            "relative_error": e.total.relative_error(),
            "pixels": pixels,
            "paths": e.samples,
            "largest_path_share": e.largest_share,
            // What the light did, for where the error comes from.
            "parts_cd_m2": {
                "target_direct": [e.target_direct.mean, e.target_direct.stderr],
                "target_scattered": [e.target_scattered.mean, e.target_scattered.stderr],
                "path_single": [e.path_single.mean, e.path_single.stderr],
                "path_multiple": [e.path_multiple.mean, e.path_multiple.stderr],
            },
        })
    };
    out["target"] = region(&r.target, r.target_pixels);
    out["background"] = region(&r.background, r.background_pixels);
    out["background"]["from"] = json!(r.background_from);
    out["contrast"] = json!(c.map(|c| c.mean));
    out["contrast_stderr"] = json!(c.map(|c| c.stderr));
    out["paths"] = json!(r.paths());
    let vertices = r.target.vertices + r.background.vertices;
    out["vertices"] = json!(vertices);
    out["wall_s"] = json!(wall);
    out["vertices_per_s_per_core"] = json!(vertices as f64 / wall / rayon::current_num_threads() as f64);
    let text = match a.format {
        Format::Json => serde_json::to_string_pretty(&out)? + "\n",
        Format::Csv => output::json_csv(&out)?,
        Format::Table => {
            let pm = |e: Estimate| format!("{} ± {}", num(e.mean), num(e.stderr));
            let reg = |e: &RayEstimate, pixels: usize| {
                format!(
                    "{} cd/m² ({:.1} %) over {pixels} px, {} paths",
                    pm(e.total),
                    100.0 * e.total.relative_error(),
                    e.samples
                )
            };
            output::key_value_table(&[
                (
                    "regions".into(),
                    format!(
                        "{w} × {h} px at {} m, up to {} events",
                        num(scene.target.range_m()),
                        trace.max_scatter
                    ),
                ),
                ("target".into(), reg(&r.target, r.target_pixels)),
                (
                    match r.background_from {
                        BackgroundFrom::Ring => "background ring".into(),
                        BackgroundFrom::NoBoard => "background (no board)".into(),
                    },
                    reg(&r.background, r.background_pixels),
                ),
                ("contrast C".into(), c.map_or("undefined (no background light)".into(), pm)),
                ("paths".into(), r.paths().to_string()),
                (
                    "wall time".into(),
                    format!(
                        "{wall:.2} s, {} vertices/s/core",
                        num(out["vertices_per_s_per_core"].as_f64().unwrap_or(0.0))
                    ),
                ),
            ])
        }
    };
    output::emit(&text, a.output.as_deref())?;
    Ok(ExitCode::SUCCESS)
}

/// `"name": mean, "name_stderr": stderr` into `out`.
pub fn put(out: &mut Value, name: &str, e: Estimate) {
    out[name] = json!(e.mean);
    out[format!("{name}_stderr")] = json!(e.stderr);
}

fn strategies_note(trace: &TraceSettings) -> String {
    let on: Vec<String> = trace
        .strategies
        .named()
        .into_iter()
        .filter(|&(_, on)| on)
        .map(|(name, _)| name.replace('_', " "))
        .collect();
    on.join(" + ")
}

#[allow(clippy::too_many_arguments)]
fn line_of_sight(
    a: &MonteCarloArgs,
    mut out: Value,
    mc: &uwllf_montecarlo::McScene,
    trace: TraceSettings,
    direction: UnitVec3,
    stream: u64,
    samples: u64,
    luminance_to_illuminance: f64,
) -> anyhow::Result<ExitCode> {
    let estimator = TransportOptions::from(&a.transport).estimator()?;
    let bar = Bar::new("montecarlo", crate::progress::quiet());
    let start = Instant::now();
    let r = LineOfSightEstimate::run(
        mc,
        trace,
        estimator,
        direction,
        samples,
        a.transport.seed,
        stream,
        |done, total, err| bar.set(done, total, &format!("±{:.1} %", 100.0 * err)),
    );
    let wall = start.elapsed().as_secs_f64();
    bar.finish();
    let d = direction.get();
    out["mode"] = json!(if a.pixel.is_some() { "pixel" } else { "axis" });
    out["pixel"] = json!(a.pixel.map(|(x, y)| [x, y]));
    out["direction"] = json!([d.x, d.y, d.z]);
    out["samples"] = json!(samples);
    out["estimator"] = match estimator {
        Estimator::Backward => json!("backward"),
        Estimator::Combined(split) => json!({ "combined": {
            "glow_angle_rad": split.glow_angle_rad,
            "camera_angle_rad": split.camera_angle_rad,
            "photons": samples,
        } }),
    };
    put(&mut out, "target_luminance_cd_m2", r.target_luminance());
    put(&mut out, "path_luminance_cd_m2", r.path_luminance());
    put(&mut out, "background_luminance_cd_m2", r.background_luminance());
    put(&mut out, "apparent_target_luminance_cd_m2", r.apparent_luminance());
    match r.contrast() {
        Some(c) => put(&mut out, "contrast", c),
        None => {
            out["contrast"] = Value::Null;
            out["contrast_stderr"] = Value::Null;
        }
    }
    // The path as the background's paths give it (L_b − D) and as the target's run does: two
    // independent estimates of one quantity.
    if let Some(b) = r.blocked {
        put(&mut out, "blocked_luminance_cd_m2", b.light);
    }
    put(&mut out, "target_run_path_luminance_cd_m2", r.with_target.path);
    put(&mut out, "single_scatter_path_luminance_cd_m2", r.with_target.path_single);
    put(&mut out, "multiple_scatter_path_luminance_cd_m2", r.with_target.path_multiple);
    put(&mut out, "target_direct_luminance_cd_m2", r.with_target.target_direct);
    put(&mut out, "target_scattered_luminance_cd_m2", r.with_target.target_scattered);
    put(&mut out, "single_scatter_background_luminance_cd_m2", r.background.path_single);
    put(&mut out, "multiple_scatter_background_luminance_cd_m2", r.background.path_multiple);
    let e = r.target_luminance();
    put(
        &mut out,
        "received_illuminance_lx",
        Estimate { mean: e.mean * luminance_to_illuminance, stderr: e.stderr * luminance_to_illuminance },
    );
    out["largest_path_share_with_target"] = json!(r.with_target.largest_share);
    out["largest_path_share_background"] = json!(r.background.largest_share);
    let vertices = r.with_target.vertices + r.background.vertices;
    out["vertices"] = json!(vertices);
    out["wall_s"] = json!(wall);
    out["vertices_per_s_per_core"] = json!(vertices as f64 / wall / rayon::current_num_threads() as f64);
    let text = match a.format {
        Format::Json => serde_json::to_string_pretty(&out)? + "\n",
        Format::Csv => {
            let obj = out.as_object().expect("an object");
            let keys: Vec<&String> = obj.keys().filter(|k| !obj[*k].is_object()).collect();
            let row: Vec<String> = keys
                .iter()
                .map(|k| match &obj[*k] {
                    Value::String(s) => s.clone(),
                    Value::Null => String::new(),
                    v => v.to_string(),
                })
                .collect();
            output::csv_record(&keys) + &output::csv_record(&row)
        }
        Format::Table => {
            let pm = |e: Estimate| format!("{} ± {}", num(e.mean), num(e.stderr));
            output::key_value_table(&[
                (
                    "line of sight".into(),
                    format!(
                        "({}, {}, {}) at {} m",
                        num(d.x),
                        num(d.y),
                        num(d.z),
                        num(out["range_m"].as_f64().unwrap_or(0.0))
                    ),
                ),
                (
                    "paths".into(),
                    format!(
                        "{samples} each with and without the target, up to {} events, {}",
                        trace.max_scatter,
                        strategies_note(&trace)
                    ),
                ),
                ("target luminance L_T".into(), format!("{} cd/m²", pm(r.target_luminance()))),
                (
                    "  of it direct (Beer–Lambert)".into(),
                    format!("{} cd/m²", pm(r.with_target.target_direct)),
                ),
                ("path luminance L(0, r0)".into(), format!("{} cd/m²", pm(r.path_luminance()))),
                ("  single scattering".into(), format!("{} cd/m²", pm(r.with_target.path_single))),
                ("background L(0, r2)".into(), format!("{} cd/m²", pm(r.background_luminance()))),
                ("  single scattering".into(), format!("{} cd/m²", pm(r.background.path_single))),
                ("contrast C".into(), r.contrast().map_or("undefined (no background light)".into(), pm)),
                (
                    "largest path's share".into(),
                    format!(
                        "{:.2} % with the target, {:.2} % of the background (a heavy tail when it stays large)",
                        100.0 * r.with_target.largest_share,
                        100.0 * r.background.largest_share
                    ),
                ),
                (
                    "wall time".into(),
                    format!(
                        "{wall:.2} s, {} vertices/s/core",
                        num(out["vertices_per_s_per_core"].as_f64().unwrap_or(0.0))
                    ),
                ),
            ])
        }
    };
    output::emit(&text, a.output.as_deref())?;
    Ok(ExitCode::SUCCESS)
}

/// The image, and with `take_on` its two regions' means taken on from the frame's paths.
#[allow(clippy::too_many_arguments)]
fn image(
    a: &MonteCarloArgs,
    names: &[&str],
    mut out: Value,
    mc: &uwllf_montecarlo::McScene,
    trace: TraceSettings,
    pinhole: &Pinhole,
    samples: u64,
    take_on: Option<RegionEffort>,
) -> anyhow::Result<ExitCode> {
    let dir = a.output.clone().unwrap_or_else(|| "montecarlo-out".into());
    let mut staging = Staging::begin(&dir, "montecarlo", a.force.force)?;
    let tracer = Tracer::new(mc, trace);
    let region = regions(pinhole, mc.board());
    let bar = Bar::new("montecarlo", crate::progress::quiet());
    let start = Instant::now();
    let rows = u64::from(pinhole.height);
    // The regions' sums are kept only when they are to be taken on.
    let keep = take_on.map(|_| region.as_slice());
    let img = render_until(&tracer, pinhole, samples, a.transport.seed, keep, || bar.tick(rows), || false)
        .expect("never cancelled");
    let frame_wall = start.elapsed().as_secs_f64();
    bar.finish();
    let taken_on = take_on.map(|effort| {
        let bar = Bar::new("regions", crate::progress::quiet());
        let frame = img.region_sums.expect("rendered with its regions");
        let r = take_on_frame(&tracer, pinhole, &region, &frame, effort, a.transport.seed, &|note| {
            bar.set(0, 0, note)
        });
        bar.finish();
        r
    });
    let wall = start.elapsed().as_secs_f64();
    let (w, h) = (pinhole.width, pinhole.height);
    let gray = |v: &[f64]| Gray::from_vec(w, h, v.to_vec());
    staging.write("luminance.npy", &encode_npy_f64(&gray(&img.luminance)?))?;
    staging.write("stderr.npy", &encode_npy_f64(&gray(&img.stderr)?))?;
    let labels = uwllf_workflow::regions::labels_of(&region);
    staging.write("regions.png", &encode_png8(&Gray::from_vec(w, h, labels)?)?)?;
    staging.write("luminance.png", &encode_png8(&preview(&img.luminance, w, h)?)?)?;
    let mut regions_json = json!({});
    let taken: [Option<&RayEstimate>; 2] =
        taken_on.as_ref().map_or([None, None], |(t, r)| [t.as_ref(), r.as_ref()]);
    for ((name, r), taken) in
        [("target", Region::Target), ("background_ring", Region::BackgroundRing)].into_iter().zip(taken)
    {
        let pixels = region.iter().filter(|&&x| x == r).count();
        regions_json[name] = match region_mean(&img, &region, r) {
            Some(e) => {
                let mut v = json!({ "mean": e.mean, "stderr": e.stderr, "pixels": pixels });
                if let Some(t) = taken {
                    // The frame's own means stay beside the taken-on ones.
                    v["frame_mean"] = json!(e.mean);
                    v["frame_stderr"] = json!(e.stderr);
                    v["mean"] = json!(t.total.mean);
                    v["stderr"] = json!(t.total.stderr);
                    v["paths"] = json!(t.samples);
                }
                v
            }
            None => Value::Null,
        };
    }
    let vertices = img.vertices
        + taken_on.as_ref().map_or(0, |(t, r)| {
            let extra = |e: &Option<RayEstimate>, frame: u64| e.as_ref().map_or(0, |e| e.vertices - frame);
            let frame = img.region_sums.unwrap_or_default();
            extra(t, frame.target.vertices) + extra(r, frame.ring.vertices)
        });
    out["mode"] = json!("image");
    out["resolution_px"] = json!([w, h]);
    out["samples_per_pixel"] = json!(samples);
    out["regions"] = regions_json;
    out["regions_target_error"] = json!(take_on.map(|e| match e {
        RegionEffort::Target { relative, max_paths, .. } =>
            json!({ "relative": relative, "max_paths": max_paths }),
        RegionEffort::Fixed(_) => Value::Null,
    }));
    out["unit"] = json!("cd/m²");
    out["vertices"] = json!(vertices);
    out["frame_wall_s"] = json!(frame_wall);
    out["wall_s"] = json!(wall);
    out["vertices_per_s_per_core"] = json!(vertices as f64 / wall / rayon::current_num_threads() as f64);
    out["files"] =
        json!(["luminance.npy", "stderr.npy", "regions.png", "luminance.png", "summary.json", "scene.json"]);
    staging.write(
        "scene.json",
        (serde_json::to_string_pretty(&scene_json(mc, names, pinhole, &trace, samples, a.transport.seed))?
            + "\n")
            .as_bytes(),
    )?;
    let summary = serde_json::to_string_pretty(&out)? + "\n";
    staging.write("summary.json", summary.as_bytes())?;
    let written = staging.commit()?;
    let text = match a.format {
        Format::Json => summary,
        Format::Csv => output::json_csv(&out)?,
        Format::Table => {
            let reg = |name: &str| {
                let r = &out["regions"][name];
                if r.is_null() {
                    "no pixels".to_string()
                } else {
                    let f = |k: &str| num(r[k].as_f64().unwrap_or(0.0));
                    let mean = format!("{} ± {} cd/m² over {} px", f("mean"), f("stderr"), r["pixels"]);
                    match r["paths"].as_u64() {
                        Some(paths) => {
                            format!(
                                "{mean}, {paths} paths (the frame's alone: {} ± {})",
                                f("frame_mean"),
                                f("frame_stderr")
                            )
                        }
                        None => mean,
                    }
                }
            };
            output::key_value_table(&[
                (
                    "image".into(),
                    format!("{w} × {h} px, {samples} paths a pixel, up to {} events", trace.max_scatter),
                ),
                ("target".into(), reg("target")),
                ("background ring".into(), reg("background_ring")),
                (
                    "wall time".into(),
                    format!(
                        "{wall:.2} s, {} vertices/s/core",
                        num(out["vertices_per_s_per_core"].as_f64().unwrap_or(0.0))
                    ),
                ),
                ("written".into(), written.display().to_string()),
            ])
        }
    };
    output::emit(&text, None)?;
    Ok(ExitCode::SUCCESS)
}

/// An 8-bit preview: the luminance on a log scale over three decades below the 99.5th
/// percentile.
fn preview(lum: &[f64], w: u32, h: u32) -> anyhow::Result<Gray<u8>> {
    let mut sorted: Vec<f64> = lum.iter().copied().filter(|v| *v > 0.0).collect();
    sorted.sort_by(f64::total_cmp);
    let top =
        sorted.get(((sorted.len() as f64) * 0.995) as usize).copied().unwrap_or(1.0).max(f64::MIN_POSITIVE);
    let data = lum
        .iter()
        .map(|&v| {
            let x = if v > 0.0 { ((v / top).log10() / 3.0 + 1.0).clamp(0.0, 1.0) } else { 0.0 };
            (x * 255.0).round() as u8
        })
        .collect();
    Ok(Gray::from_vec(w, h, data)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_preview_spans_three_decades() {
        let lum = [0.0, 1e-3, 1e-2, 1.0, 1.0];
        let p = preview(&lum, 5, 1).unwrap();
        assert_eq!(p.data[0], 0);
        assert_eq!(p.data[3], 255);
        assert_eq!(p.data[2], 85);
    }

    #[test]
    fn put_names_the_error_twin() {
        let mut v = json!({});
        put(&mut v, "x", Estimate { mean: 1.0, stderr: 0.5 });
        assert_eq!(v["x_stderr"], 0.5);
    }
}
