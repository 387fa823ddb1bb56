//! `uwllf fov`: field of view from an image of the striped board (docs/model.md §7).

use std::process::ExitCode;

use anyhow::Context;
use serde::Serialize;
use uwllf_lab::fov::{FovMeasurement, PROFILE_HALF_BAND_PX, Profile, measure_fov};

use crate::args::FovArgs;
use crate::output::{self, Format, num};

/// The JSON and CSV record: the inputs, then the measurement with units in the keys. The edges
/// (`E`) and warnings (`W`) are lists in JSON and one field each in CSV (space- and
/// `; `-separated).
#[derive(Debug, Serialize)]
struct FovRecord<E, W> {
    uwllf_version: &'static str,
    image: String,
    distance_m: f64,
    band_m: f64,
    black_level_dn: f64,
    /// `"row"` or `"column"`.
    profile: &'static str,
    profile_index: u32,
    image_width_px: u32,
    image_height_px: u32,
    horizontal_fov_deg: f64,
    vertical_fov_deg: f64,
    diagonal_fov_deg: f64,
    bands_used: usize,
    span_px: f64,
    band_px: f64,
    strip_length_m: f64,
    scene_width_m: f64,
    scene_height_m: f64,
    threshold_dn: f64,
    threshold_window_half_px: usize,
    otsu_threshold_dn: f64,
    edges_px: E,
    edges_left_out_px: E,
    warnings: W,
}

pub fn run(a: &FovArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        a.distance_m.is_finite() && a.distance_m > 0.0,
        "--distance-m must be positive and finite, got {} m",
        a.distance_m
    );
    anyhow::ensure!(
        a.band_m.is_finite() && a.band_m > 0.0,
        "--band-m must be positive and finite, got {} m",
        a.band_m
    );
    anyhow::ensure!(
        a.black_level.is_finite() && a.black_level >= 0.0,
        "--black-level must be non-negative and finite, got {} DN",
        a.black_level
    );
    let shown = a.image.display().to_string();
    let limits = uwllf_imageio::ReadLimits::with_max_pixels(a.max_pixels);
    let image = uwllf_imageio::read_image_with(&a.image, &limits)
        .with_context(|| format!("reading image {shown}"))?;
    let profile = match (a.row, a.column) {
        (Some(y), _) => Profile::Row(y),
        (None, Some(x)) => Profile::Column(x),
        (None, None) => Profile::MiddleRow,
    };
    let (index, is_row) = profile.resolve(image.width, image.height).with_context(|| {
        format!("choosing the profile of {shown} ({} × {} px)", image.width, image.height)
    })?;
    let m = measure_fov(&image, profile, a.distance_m, a.band_m, a.black_level)
        .with_context(|| format!("measuring the field of view in {shown}"))?;
    let line = Line { image: &shown, index, is_row, width: image.width, height: image.height };
    let record = FovRecord::new(
        a,
        &line,
        &m,
        (m.edges_px.as_slice(), m.edges_left_out_px.as_slice(), m.warnings.as_slice()),
    );
    let text = match a.format {
        Format::Json => serde_json::to_string_pretty(&record)? + "\n",
        Format::Csv => {
            let join = |v: &[f64]| v.iter().map(|e| num(*e)).collect::<Vec<_>>().join(" ");
            let lists = (join(&m.edges_px), join(&m.edges_left_out_px), m.warnings.join("; "));
            let flat = FovRecord::new(a, &line, &m, lists);
            output::csv_text(&[flat])?
        }
        Format::Table => {
            super::print_warnings(&m.warnings);
            table(&record)
        }
    };
    output::emit(&text, None)?;
    Ok(ExitCode::SUCCESS)
}

/// The image and the line of it profiled.
struct Line<'a> {
    image: &'a str,
    index: u32,
    is_row: bool,
    width: u32,
    height: u32,
}

impl<E, W> FovRecord<E, W> {
    /// The record of `m`, with the edges used, those left out and the warnings as `lists`.
    fn new(a: &FovArgs, line: &Line<'_>, m: &FovMeasurement, lists: (E, E, W)) -> Self {
        let (edges_px, edges_left_out_px, warnings) = lists;
        FovRecord {
            uwllf_version: env!("CARGO_PKG_VERSION"),
            image: line.image.to_string(),
            distance_m: a.distance_m,
            band_m: a.band_m,
            black_level_dn: a.black_level,
            profile: if line.is_row { "row" } else { "column" },
            profile_index: line.index,
            image_width_px: line.width,
            image_height_px: line.height,
            horizontal_fov_deg: m.horizontal_deg,
            vertical_fov_deg: m.vertical_deg,
            diagonal_fov_deg: m.diagonal_deg,
            bands_used: m.bands_used,
            span_px: m.span_px,
            band_px: m.band_px,
            strip_length_m: m.strip_length_m,
            scene_width_m: m.scene_width_m,
            scene_height_m: m.scene_height_m,
            threshold_dn: m.threshold,
            threshold_window_half_px: m.threshold_window_half_px,
            otsu_threshold_dn: m.otsu_threshold,
            edges_px,
            edges_left_out_px,
            warnings,
        }
    }
}

fn table(r: &FovRecord<&[f64], &[String]>) -> String {
    let first = r.edges_px.first().copied().unwrap_or(f64::NAN);
    let last = r.edges_px.last().copied().unwrap_or(f64::NAN);
    output::key_value_table(&[
        ("image".into(), format!("{} ({} × {} px)", r.image, r.image_width_px, r.image_height_px)),
        ("profile".into(), profile_text(r)),
        ("distance".into(), format!("{} m", num(r.distance_m))),
        ("band".into(), format!("{} m", num(r.band_m))),
        (
            "bands used".into(),
            format!(
                "{} ({} m) from {} px to {} px: {} px, {} px a band",
                r.bands_used,
                num(r.strip_length_m),
                num(first),
                num(last),
                num(r.span_px),
                num(r.band_px)
            ),
        ),
        (
            "threshold".into(),
            format!(
                "{} DN (median plateau midpoint; edges found in ln p over ± {} px; Otsu {} DN)",
                num(r.threshold_dn),
                r.threshold_window_half_px,
                num(r.otsu_threshold_dn)
            ),
        ),
        ("scene".into(), format!("{} m × {} m", num(r.scene_width_m), num(r.scene_height_m))),
        ("horizontal FOV".into(), format!("{}°", num(r.horizontal_fov_deg))),
        ("vertical FOV".into(), format!("{}°", num(r.vertical_fov_deg))),
        ("diagonal FOV".into(), format!("{}°", num(r.diagonal_fov_deg))),
    ])
}

/// `row 240 (mean of rows 238–242)`: the lines [`measure_fov`] averages, clipped to the image.
fn profile_text<E, W>(r: &FovRecord<E, W>) -> String {
    let limit = if r.profile == "row" { r.image_height_px } else { r.image_width_px };
    let from = r.profile_index.saturating_sub(PROFILE_HALF_BAND_PX);
    let to = r.profile_index.saturating_add(PROFILE_HALF_BAND_PX).min(limit.saturating_sub(1));
    format!("{} {} (mean of {}s {from}–{to})", r.profile, r.profile_index, r.profile)
}
