//! `uwllf render`: one image of what the camera sees, with its mask and scene luminance.

use std::process::ExitCode;

use anyhow::Context;
use uwllf_render::image_io;
use uwllf_render::sensor::masked_contrast;
use uwllf_render::{Pinhole, RenderScene, render};
use uwllf_workflow::imaging::ImagingRequest;

use crate::args::RenderArgs;
use crate::output::{self, Format, num, opt_num};
use crate::progress::Bar;

/// Refuses to overwrite an existing file at `path` that uwllf did not write: an image or mask is
/// uwllf's when it carries its Software mark (`image_io::written_by_uwllf`); `.npy` and `.exr`
/// files carry none, so an existing one needs `--force`.
fn refuse_foreign(flag: &str, path: &std::path::Path) -> anyhow::Result<()> {
    use std::io::Read;
    let Ok(meta) = std::fs::symlink_metadata(path) else { return Ok(()) };
    let mut head = Vec::new();
    let ours = flag != "--radiance"
        && meta.is_file()
        && std::fs::File::open(path).and_then(|f| f.take(1 << 16).read_to_end(&mut head)).is_ok()
        && image_io::written_by_uwllf(&head);
    anyhow::ensure!(
        ours,
        "{flag} {}: the file exists and was not written by uwllf render (no uwllf Software mark); \
         choose another name, or --force to replace it",
        path.display()
    );
    Ok(())
}

pub fn run(a: &RenderArgs) -> anyhow::Result<ExitCode> {
    let mut outputs = vec![("-o", a.output.as_path())];
    outputs.extend(a.mask.as_deref().map(|m| ("--mask", m)));
    outputs.extend(a.radiance.as_deref().map(|r| ("--radiance", r)));
    output::check_distinct(&outputs)?;
    if !a.force.force {
        for (flag, path) in &outputs {
            refuse_foreign(flag, path)?;
        }
    }
    let (mut loaded, _) = super::load_with(a.scenario.as_deref(), a.spread, a.scattering)?;
    if let Some(r) = a.range_m {
        anyhow::ensure!(r.is_finite() && r > 0.0, "--range-m must be positive and finite, got {r} m");
        let s = &mut loaded.resolved.scene;
        s.target = s.target.at_range(r).context("--range-m")?;
    }
    let scene = loaded.resolved.scene.clone();
    let imaging = uwllf_workflow::imaging::imaging(&ImagingRequest::from(&a.imaging), &scene)?;
    let model = uwllf_model::Model::new(scene, loaded.resolved.options).context("preparing the model")?;
    let model_eval = model.evaluate_range(model.scene().target.range_m())?;
    let rs = RenderScene::new(model, imaging.board, imaging.pool)?;
    let bar = Bar::new("render", crate::progress::quiet());
    let start = std::time::Instant::now();
    let image = render(&rs, &imaging.settings, &bar)?;
    let camera = &rs.model.scene().camera;
    let pinhole = Pinhole::new(camera, imaging.settings.width, imaging.settings.height);
    let frame = imaging.sensor.expose(&image.luminance, camera, &pinhole, a.imaging.seed);
    let seconds = start.elapsed().as_secs_f64();
    bar.finish();

    image_io::write_image16(&a.output, &frame.dn)?;
    let mut files = vec![a.output.display().to_string()];
    if let Some(m) = &a.mask {
        image_io::write_atomic(m, &image_io::encode_png8(&image.mask)?)?;
        files.push(m.display().to_string());
    }
    if let Some(r) = &a.radiance {
        image_io::write_radiance(r, &image.luminance)?;
        files.push(r.display().to_string());
    }
    let measured = masked_contrast(&frame.dn, &image.mask, imaging.sensor.black_level_dn);
    // The same measurement on the noise-free luminance, and the model's on-axis prediction.
    let radiance_contrast = image.mask_contrast();
    let summary = serde_json::json!({
        "uwllf_version": env!("CARGO_PKG_VERSION"),
        "scenario_name": loaded.resolved.name,
        "range_m": rs.board.centre_m.z,
        "resolution_px": [imaging.settings.width, imaging.settings.height],
        "files": files,
        "measured_contrast": measured,
        "luminance_contrast": radiance_contrast,
        "model_contrast": model_eval.contrast,
        "target_pixels": image.mask.data.iter().filter(|&&v| v == 255).count(),
        "background_pixels": image.mask.data.iter().filter(|&&v| v == 128).count(),
        "exposure_s": frame.exposure_s,
        "gain_dn_per_e": frame.gain_dn_per_e,
        "saturated_pixels": frame.saturated_pixels,
        "seed": a.imaging.seed,
        "noise": imaging.sensor.noise,
        "render_seconds": seconds,
    });
    let text = match a.format {
        Format::Json => serde_json::to_string_pretty(&summary)? + "\n",
        Format::Csv => output::json_csv(&serde_json::to_value(&summary)?)?,
        Format::Table => output::key_value_table(&[
            ("scenario".into(), loaded.resolved.name.clone()),
            ("target range".into(), format!("{} m", num(rs.board.centre_m.z))),
            (
                "image".into(),
                format!("{} × {} px in {seconds:.3} s", imaging.settings.width, imaging.settings.height),
            ),
            (
                "written".into(),
                summary["files"]
                    .as_array()
                    .map(|f| f.iter().filter_map(|v| v.as_str()).collect::<Vec<_>>().join(", "))
                    .unwrap_or_default(),
            ),
            (
                "measured contrast".into(),
                format!(
                    "{} (image and mask); {} (scene luminance)",
                    opt_num(measured),
                    opt_num(radiance_contrast)
                ),
            ),
            ("model contrast".into(), format!("{} (on the axis, Eq. 7)", opt_num(model_eval.contrast))),
            (
                "exposure".into(),
                format!("{} s, {} saturated pixels", num(frame.exposure_s), frame.saturated_pixels),
            ),
        ]),
    };
    output::emit(&text, None)?;
    Ok(ExitCode::SUCCESS)
}
