//! The experiment's analysis, image by image (docs/model.md §9 "Measuring an image"): each row of a
//! manifest read (its mask first, then the image, refused from its header unless it has the
//! mask's size), its black level found (the flag, the manifest's column, uwllf's sensor, or
//! assumed), and its contrast `C = (mean_T − mean_B) / mean_B` measured (Eq. 7 on the image;
//! [`uwllf_lab::measure`]), against the ring of the mask or a background frame. The rows are
//! appended to `contrast.csv` as they are measured, so that an interrupted analysis resumes
//! from the whole rows it wrote ([`measure_all`]).

use std::collections::HashMap;
use std::io::Write as _;
use std::path::Path;

use rayon::prelude::*;
use serde::Serialize;
use uwllf_lab::manifest::{self, Manifest, Row};
use uwllf_lab::measure::{MeasureError, MeasureOptions, Measurement, measure_with_background};

use crate::error::{IoContext, Result};
use crate::observer::Observer;
use crate::table::{csv_record, unescape_formula};

/// The columns of contrast.csv after the manifest's own.
/// The last column, `complete = true`, marks a row written whole: a run cut off mid-write can
/// leave a last line whose final field is short, and only a row ending in this is kept.
pub const MEASURED: [&str; 15] = [
    "target_mean",
    "target_std",
    "target_pixels",
    "background_mean",
    "background_std",
    "background_pixels",
    "contrast",
    "contrast_stderr",
    "saturated",
    "saturated_pixels",
    "received_lx",
    "black_level_dn",
    "black_level_from",
    "background_from",
    "complete",
];

/// The black level taken for an image that names none and that uwllf did not write [DN]: 0,
/// a camera whose output has its offset removed already (said in a warning, as it may not be).
pub const ASSUMED_BLACK_LEVEL_DN: f64 = 0.0;

/// Where an image's black level came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlackLevelFrom {
    /// `--black-level`.
    Flag,
    /// The manifest's `black_level_dn` column.
    Manifest,
    /// uwllf's sensor at the image's bit depth (a uwllf image of a manifest without the column).
    Uwllf,
    /// [`ASSUMED_BLACK_LEVEL_DN`]: nothing named one.
    Assumed,
}

impl BlackLevelFrom {
    /// Its name in contrast.csv's `black_level_from` column.
    pub fn name(self) -> &'static str {
        match self {
            BlackLevelFrom::Flag => "--black-level",
            BlackLevelFrom::Manifest => "black_level_dn",
            BlackLevelFrom::Uwllf => "uwllf sensor",
            BlackLevelFrom::Assumed => "assumed",
        }
    }
}

/// One measured image.
#[derive(Debug, Clone, Serialize)]
pub struct Measured {
    /// Distance [m].
    pub distance_m: f64,
    /// Intensity fraction.
    pub intensity_fraction: f64,
    /// Divergence [deg].
    pub divergence_deg: f64,
    /// Contrast.
    pub contrast: f64,
    /// Its standard error.
    pub contrast_stderr: f64,
    /// The illuminance the target sends the camera, `(mean_T − mean_B) / dn_per_lx` [lx], for a
    /// calibrated camera.
    pub received_lx: Option<f64>,
    /// The image's true contrast, where the manifest knows it (a simulated run's
    /// `scene_contrast`: its noise-free scene luminance under the same mask).
    pub scene_contrast: Option<f64>,
}

/// A row that could not be analysed.
#[derive(Debug, Clone, Serialize)]
pub struct Failure {
    /// 1-based line of the manifest.
    pub line: usize,
    /// The image column's text.
    pub image: String,
    /// Why.
    pub message: String,
}

/// The black level of `row`'s image [DN] and where it came from: `--black-level`, else the
/// manifest's `black_level_dn`, else uwllf's sensor's for an image uwllf wrote (its Software
/// mark), else [`ASSUMED_BLACK_LEVEL_DN`].
fn black_level(flag: Option<f64>, row: &Row, bytes: &[u8], bit_depth: u8) -> (f64, BlackLevelFrom) {
    match (flag, row.black_level_dn) {
        (Some(b), _) => (b, BlackLevelFrom::Flag),
        (None, Some(b)) => (b, BlackLevelFrom::Manifest),
        (None, None) if uwllf_imageio::written_by_uwllf(bytes) => {
            (uwllf_render::sensor::default_black_level_dn(bit_depth), BlackLevelFrom::Uwllf)
        }
        (None, None) => (ASSUMED_BLACK_LEVEL_DN, BlackLevelFrom::Assumed),
    }
}

/// One row measured, with the black level it took.
struct RowMeasurement {
    measurement: Measurement,
    black_level_dn: f64,
    black_level_from: BlackLevelFrom,
}

/// Measures one row: the mask first (8 bits a pixel), then the image, refused from its header
/// unless it has the mask's size and at most `limits.max_pixels`.
fn measure_row(
    manifest: &Manifest,
    row: &Row,
    opts: &MeasureOptions,
    flag_black_level: Option<f64>,
    limits: &uwllf_imageio::ReadLimits,
) -> Result<RowMeasurement, String> {
    let mask =
        uwllf_imageio::read_mask_with(&manifest.resolve(&row.mask), limits).map_err(|e| e.to_string())?;
    let limits = uwllf_imageio::ReadLimits { expected_size: Some((mask.width, mask.height)), ..*limits };
    let path = manifest.resolve(&row.image);
    let bytes = uwllf_imageio::read_regular_file(&path, limits.max_file_bytes).map_err(|e| e.to_string())?;
    let image = uwllf_imageio::decode_image(&path, &bytes, &limits).map_err(|e| match e {
        uwllf_imageio::ImageError::UnexpectedSize { width, height, expected: (w, h), .. } => {
            format!("{}: the mask is {w} × {h} px but the image {width} × {height} px", row.image)
        }
        e => format!("{e}"),
    })?;
    // The background frame of an image whose board fills the frame (docs/model.md §9): read
    // whenever the row names one, so a missing or foreign one fails its row.
    let background = match &row.background_image {
        None => None,
        Some(name) => {
            let path = manifest.resolve(name);
            let frame = uwllf_imageio::read_image_with(&path, &limits).map_err(|e| match e {
                uwllf_imageio::ImageError::UnexpectedSize { width, height, expected: (w, h), .. } => {
                    format!(
                        "{}: its background image {name} is {width} × {height} px but the image and mask {w} × {h} px",
                        row.image
                    )
                }
                e => format!("{}: its background image {name}: {e}", row.image),
            })?;
            Some(frame)
        }
    };
    let (black_level_dn, black_level_from) = black_level(flag_black_level, row, &bytes, image.bit_depth);
    let opts = MeasureOptions { black_level: black_level_dn, ..*opts };
    let measurement = measure_with_background(&image, &mask, background.as_ref(), &opts).map_err(|e| match e {
        MeasureError::BlackLevelOutOfRange { .. } => {
            format!("{}: {e} (the black level from {})", row.image, black_level_from.name())
        }
        MeasureError::EmptyRegion { region: "background" } => format!(
            "{}: {e}, and the row names no background_image (a frame of the same configuration without the board)",
            row.image
        ),
        MeasureError::BackgroundMismatch { .. } => format!(
            "{}: {e} ({})",
            row.image,
            row.background_image.as_deref().unwrap_or_default()
        ),
        e => format!("{}: {e}", row.image),
    })?;
    Ok(RowMeasurement { measurement, black_level_dn, black_level_from })
}

/// The manifest's part of a contrast.csv row for `r`: an earlier measurement is reused only
/// for a row that is the same in every column (image, mask, variables and the rest, e.g. a
/// simulated image's seed), not just the same image path.
fn manifest_fields(r: &Row) -> Vec<String> {
    let mut fields = vec![
        r.image.clone(),
        r.mask.clone(),
        r.distance_m.to_string(),
        r.intensity_fraction.to_string(),
        r.divergence_deg.to_string(),
    ];
    fields.extend(r.extra.iter().cloned());
    fields
}

/// The rows of an earlier run's contrast.csv that are whole, by their manifest fields.
fn earlier(path: &Path, header: &[String]) -> Vec<(Vec<String>, Vec<String>)> {
    let Ok(mut r) = csv::ReaderBuilder::new().flexible(true).from_path(path) else { return Vec::new() };
    let same =
        r.headers().is_ok_and(|h| h.iter().map(unescape_formula).eq(header.iter().map(String::as_str)));
    if !same {
        return Vec::new();
    }
    r.records()
        .filter_map(Result::ok)
        .filter(|rec| rec.len() == header.len() && rec.get(header.len() - 1) == Some("true"))
        .map(|rec| {
            let fields: Vec<String> = rec.iter().map(|f| unescape_formula(f).to_string()).collect();
            (fields[..header.len() - MEASURED.len()].to_vec(), fields)
        })
        .collect()
}

/// One CSV line, formula cells escaped ([`csv_record`]).
fn csv_line(fields: &[String]) -> String {
    csv_record(fields)
}

/// What [`measure_all`] found.
pub struct Measurements {
    /// The rows measured.
    pub measured: Vec<Measured>,
    /// The rows that could not be.
    pub failures: Vec<Failure>,
    /// The rows whose black level was assumed ([`BlackLevelFrom::Assumed`]): (line, image).
    pub assumed_black_level: Vec<(usize, String)>,
}

/// Measures every row, appending to `contrast.csv` as it goes (resuming an earlier run), and
/// returns the measurements, the failures `(line, image, error)` and the rows whose black
/// level was assumed.
pub fn measure_all(
    manifest: &Manifest,
    opts: &MeasureOptions,
    flag_black_level: Option<f64>,
    limits: &uwllf_imageio::ReadLimits,
    dir: &Path,
    observer: &dyn Observer,
) -> Result<Measurements> {
    let mut header: Vec<String> = manifest::REQUIRED
        .iter()
        .map(|s| s.to_string())
        .chain(manifest.extra_columns.iter().cloned())
        .collect();
    header.extend(MEASURED.iter().map(|s| s.to_string()));
    let path = dir.join("contrast.csv");
    let done = earlier(&path, &header);
    // Rewrite what was whole (dropping a line cut short by an interruption), then append.
    let mut text = csv_line(&header);
    for (_, fields) in &done {
        text.push_str(&csv_line(fields));
    }
    uwllf_fsio::write_atomic(&path, text.as_bytes()).map_err(|e| crate::Error::Input(e.to_string()))?;
    let mut file =
        std::fs::OpenOptions::new().append(true).open(&path).io(|| format!("opening {}", path.display()))?;
    let done_map: HashMap<Vec<String>, Vec<String>> = done.into_iter().collect();

    let scene_col = manifest.extra_columns.iter().position(|c| c == "scene_contrast");
    let scene_of = |extra: &[String]| -> Option<f64> {
        scene_col.and_then(|i| extra.get(i)).and_then(|v| v.parse().ok())
    };
    let rows: Vec<&Row> = manifest.rows.iter().filter_map(|r| r.as_ref().ok()).collect();
    let mut failures: Vec<Failure> = manifest
        .rows
        .iter()
        .filter_map(|r| r.as_ref().err())
        .map(|e| Failure { line: e.line, image: e.image.clone(), message: e.message.clone() })
        .collect();
    let mut measured = Vec::with_capacity(rows.len());
    let mut assumed_black_level = Vec::new();
    let bar = observer.stage("images");
    let todo: Vec<&Row> =
        rows.iter().copied().filter(|r| !done_map.contains_key(&manifest_fields(r))).collect();
    for r in rows.iter().filter(|r| done_map.contains_key(&manifest_fields(r))) {
        let f = &done_map[&manifest_fields(r)];
        let text = |i: usize| f.get(header.len() - MEASURED.len() + i).map_or("", String::as_str);
        let c = |i: usize| text(i).parse::<f64>().unwrap_or(f64::NAN);
        if text(12) == BlackLevelFrom::Assumed.name() {
            assumed_black_level.push((r.line, r.image.clone()));
        }
        measured.push(Measured {
            distance_m: r.distance_m,
            intensity_fraction: r.intensity_fraction,
            divergence_deg: r.divergence_deg,
            contrast: c(6),
            contrast_stderr: c(7),
            received_lx: Some(c(10)).filter(|v| v.is_finite()),
            scene_contrast: scene_of(&r.extra),
        });
    }
    let total = todo.len();
    let mut finished = 0;
    // A calibrated camera: the manifest's DN per lux of image-plane illuminance.
    let dn_per_lx_col = manifest.extra_columns.iter().position(|c| c == "dn_per_lx");
    let received = |r: &Row, m: &Measurement| -> Option<f64> {
        let k: f64 = dn_per_lx_col.and_then(|i| r.extra.get(i)).and_then(|v| v.parse().ok())?;
        (k.is_finite() && k > 0.0).then(|| (m.target.mean - m.background.mean) / k)
    };
    // Chunks measured in parallel, written in manifest order as each chunk completes.
    for chunk in todo.chunks(32) {
        let results: Vec<Result<RowMeasurement, String>> =
            chunk.par_iter().map(|r| measure_row(manifest, r, opts, flag_black_level, limits)).collect();
        let mut out = String::new();
        for (r, res) in chunk.iter().zip(results) {
            match res {
                Ok(RowMeasurement { measurement: m, black_level_dn, black_level_from }) => {
                    if black_level_from == BlackLevelFrom::Assumed {
                        assumed_black_level.push((r.line, r.image.clone()));
                    }
                    let mut fields = manifest_fields(r);
                    fields.extend([
                        m.target.mean.to_string(),
                        m.target.std.to_string(),
                        m.target.pixels.to_string(),
                        m.background.mean.to_string(),
                        m.background.std.to_string(),
                        m.background.pixels.to_string(),
                        m.contrast.to_string(),
                        m.contrast_stderr.to_string(),
                        m.saturated.to_string(),
                        (m.target.saturated + m.background.saturated).to_string(),
                        received(r, &m).map_or(String::new(), |v| v.to_string()),
                        black_level_dn.to_string(),
                        black_level_from.name().to_string(),
                        if m.background_frame { "background_image" } else { "ring" }.to_string(),
                        "true".to_string(),
                    ]);
                    out.push_str(&csv_line(&fields));
                    measured.push(Measured {
                        distance_m: r.distance_m,
                        intensity_fraction: r.intensity_fraction,
                        divergence_deg: r.divergence_deg,
                        contrast: m.contrast,
                        contrast_stderr: m.contrast_stderr,
                        received_lx: received(r, &m),
                        scene_contrast: scene_of(&r.extra),
                    });
                }
                Err(e) => failures.push(Failure { line: r.line, image: r.image.clone(), message: e }),
            }
        }
        file.write_all(out.as_bytes())
            .and_then(|_| file.flush())
            .io(|| format!("writing {}", path.display()))?;
        finished += chunk.len();
        bar.advance(finished, total);
    }
    drop(bar);
    failures.sort_by_key(|f| f.line);
    assumed_black_level.sort();
    Ok(Measurements { measured, failures, assumed_black_level })
}
