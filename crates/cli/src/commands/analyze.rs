//! `uwllf experiment analyze`: pool images to contrast, DD and DOF per configuration, the
//! paper's Figures 6(b), 7 and 8, and the model's prediction beside each measurement.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;
use std::process::ExitCode;

use anyhow::Context;
use rayon::prelude::*;
use serde::Serialize;
use uwllf_lab::curve::{CurveAnalysis, CurvePoint, analyse};
use uwllf_lab::manifest::{self, Manifest, Row};
use uwllf_lab::measure::{Channel, MeasureOptions, Measurement, measure_with_background};
use uwllf_model::Model;
use uwllf_report::{LinePlot, Plot, Report, Series, SeriesKind, Style};

use crate::args::{AnalyzeArgs, MeasureArgs};
use crate::output::{self, Format, num, opt_num};
use crate::staging::{check_replaceable, claim_in_place};

/// The command name in an analysis directory's marker.
const ANALYZE: &str = "experiment analyze";
use crate::progress::Bar;
use crate::scenario::Loaded;

/// The columns of contrast.csv after the manifest's own.
/// The last column, `complete = true`, marks a row written whole: a run cut off mid-write can
/// leave a last line whose final field is short, and only a row ending in this is kept.
const MEASURED: [&str; 15] = [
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
#[derive(Debug, Clone)]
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
#[derive(Debug, Clone)]
pub struct Failure {
    /// 1-based line of the manifest.
    pub line: usize,
    /// The image column's text.
    pub image: String,
    /// Why.
    pub message: String,
}

/// One configuration's findings.
#[derive(Debug, Clone, Serialize)]
pub struct ConfigSummary {
    /// Intensity fraction.
    pub intensity_fraction: f64,
    /// Divergence [deg].
    pub divergence_deg: f64,
    /// Images measured.
    pub images: usize,
    /// Measured DD [m].
    pub detection_distance_m: Option<f64>,
    /// Measured DD [AL].
    pub detection_distance_al: Option<f64>,
    /// DD reached the last measured distance (it is at least that).
    pub detection_at_last_distance: bool,
    /// Measured DOF intervals [m].
    pub dof_intervals_m: Vec<[f64; 2]>,
    /// End of the negative-contrast zone [m].
    pub negative_contrast_until_m: Option<f64>,
    /// The model's DD for the same rig [m] (given a scenario).
    pub model_detection_distance_m: Option<f64>,
    /// The model's DD [AL].
    pub model_detection_distance_al: Option<f64>,
    /// What limits the model's DD.
    pub model_limited_by: Option<&'static str>,
    /// The model's DOF intervals [m].
    pub model_dof_intervals_m: Option<Vec<[f64; 2]>>,
    /// The model's DD as this experiment would see it: its own contrast and energy at the
    /// measured distances, analysed by the same rule as the images [m].
    pub model_sampled_detection_distance_m: Option<f64>,
}

fn options(m: &MeasureArgs) -> anyhow::Result<MeasureOptions> {
    if let Some(b) = m.black_level {
        anyhow::ensure!(b.is_finite() && b >= 0.0, "--black-level must be non-negative, got {b} DN");
    }
    if let Some(g) = m.gamma {
        anyhow::ensure!(g.is_finite() && g > 0.0, "--gamma must be positive, got {g}");
    }
    let channel = match m.channel.as_str() {
        "luminance" => Channel::Luminance,
        c => Channel::Index(
            c.parse()
                .map_err(|_| anyhow::anyhow!("--channel must be `luminance` or 0, 1, 2, 3, got `{c}`"))?,
        ),
    };
    // The black level is each row's (`measure_row`).
    Ok(MeasureOptions { channel, black_level: 0.0, gamma: m.gamma, ring_px: m.ring_px })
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
) -> anyhow::Result<RowMeasurement> {
    let mask = uwllf_imageio::read_mask_with(&manifest.resolve(&row.mask), limits)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let limits = uwllf_imageio::ReadLimits { expected_size: Some((mask.width, mask.height)), ..*limits };
    let path = manifest.resolve(&row.image);
    let bytes =
        uwllf_imageio::read_regular_file(&path, limits.max_file_bytes).map_err(|e| anyhow::anyhow!("{e}"))?;
    let image = uwllf_imageio::decode_image(&path, &bytes, &limits).map_err(|e| match e {
        uwllf_imageio::ImageError::UnexpectedSize { width, height, expected: (w, h), .. } => {
            anyhow::anyhow!("{}: the mask is {w} × {h} px but the image {width} × {height} px", row.image)
        }
        e => anyhow::anyhow!("{e}"),
    })?;
    // The background frame of an image whose board fills the frame (docs/model.md §9): read
    // whenever the row names one, so a missing or foreign one fails its row.
    let background = match &row.background_image {
        None => None,
        Some(name) => {
            let path = manifest.resolve(name);
            let frame = uwllf_imageio::read_image_with(&path, &limits).map_err(|e| match e {
                uwllf_imageio::ImageError::UnexpectedSize { width, height, expected: (w, h), .. } => {
                    anyhow::anyhow!(
                        "{}: its background image {name} is {width} × {height} px but the image and mask {w} × {h} px",
                        row.image
                    )
                }
                e => anyhow::anyhow!("{}: its background image {name}: {e}", row.image),
            })?;
            Some(frame)
        }
    };
    let (black_level_dn, black_level_from) = black_level(flag_black_level, row, &bytes, image.bit_depth);
    let opts = MeasureOptions { black_level: black_level_dn, ..*opts };
    let measurement = measure_with_background(&image, &mask, background.as_ref(), &opts).map_err(|e| match e {
        uwllf_lab::measure::MeasureError::BlackLevelOutOfRange { .. } => {
            anyhow::anyhow!("{}: {e} (the black level from {})", row.image, black_level_from.name())
        }
        uwllf_lab::measure::MeasureError::EmptyRegion { region: "background" } => anyhow::anyhow!(
            "{}: {e}, and the row names no background_image (a frame of the same configuration without the board)",
            row.image
        ),
        uwllf_lab::measure::MeasureError::BackgroundMismatch { .. } => anyhow::anyhow!(
            "{}: {e} ({})",
            row.image,
            row.background_image.as_deref().unwrap_or_default()
        ),
        e => anyhow::anyhow!("{}: {e}", row.image),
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
    let same = r
        .headers()
        .is_ok_and(|h| h.iter().map(output::unescape_formula).eq(header.iter().map(String::as_str)));
    if !same {
        return Vec::new();
    }
    r.records()
        .filter_map(Result::ok)
        .filter(|rec| rec.len() == header.len() && rec.get(header.len() - 1) == Some("true"))
        .map(|rec| {
            let fields: Vec<String> = rec.iter().map(|f| output::unescape_formula(f).to_string()).collect();
            (fields[..header.len() - MEASURED.len()].to_vec(), fields)
        })
        .collect()
}

/// One CSV line, formula cells escaped ([`output::csv_record`]).
fn csv_line(fields: &[String]) -> String {
    output::csv_record(fields)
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
    quiet: bool,
) -> anyhow::Result<Measurements> {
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
    uwllf_imageio::write_atomic(&path, text.as_bytes()).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .with_context(|| format!("opening {}", path.display()))?;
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
    let bar = Bar::new("images", quiet);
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
        let results: Vec<anyhow::Result<RowMeasurement>> =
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
                Err(e) => {
                    failures.push(Failure { line: r.line, image: r.image.clone(), message: format!("{e:#}") })
                }
            }
        }
        file.write_all(out.as_bytes())
            .and_then(|_| file.flush())
            .with_context(|| format!("writing {}", path.display()))?;
        finished += chunk.len();
        uwllf_model::Progress::advance(&bar, finished, total);
    }
    bar.finish();
    failures.sort_by_key(|f| f.line);
    assumed_black_level.sort();
    Ok(Measurements { measured, failures, assumed_black_level })
}

/// Groups `measured` by (intensity, divergence), each sorted by distance.
pub fn configurations(measured: &[Measured]) -> BTreeMap<(u64, u64), Vec<&Measured>> {
    let mut groups: BTreeMap<(u64, u64), Vec<&Measured>> = BTreeMap::new();
    for m in measured {
        // Keys that sort as the numbers do (both are positive).
        groups.entry((m.intensity_fraction.to_bits(), m.divergence_deg.to_bits())).or_default().push(m);
    }
    for g in groups.values_mut() {
        g.sort_by(|a, b| a.distance_m.total_cmp(&b.distance_m));
    }
    groups
}

/// The model of `loaded`'s rig in one configuration of the plan: its designed source, and the
/// sources identical to it, at `fraction` and `divergence_deg`, as the simulator lights it
/// ([`uwllf_render::experiment::configured_scene`]).
pub fn model_for(loaded: &Loaded, fraction: f64, divergence_deg: f64) -> anyhow::Result<Model> {
    let r = &loaded.resolved;
    let scene = uwllf_render::experiment::configured_scene(
        &r.scene,
        r.design.source_index,
        fraction,
        divergence_deg.to_radians(),
    )?;
    Ok(Model::new(scene, r.options)?)
}

/// Summaries of every configuration, with the model's prediction given `loaded`.
pub fn summarise(
    measured: &[Measured],
    c_th: f64,
    e_th: Option<f64>,
    c_ref: f64,
    loaded: Option<&Loaded>,
) -> anyhow::Result<Vec<ConfigSummary>> {
    let mut out = Vec::new();
    for g in configurations(measured).values() {
        let pts: Vec<CurvePoint> = g
            .iter()
            .map(|m| CurvePoint {
                distance_m: m.distance_m,
                contrast: m.contrast,
                energy_ratio: e_th.and_then(|e| m.received_lx.map(|r| r / e)),
            })
            .collect();
        let a: CurveAnalysis = analyse(&pts, c_th);
        let (f, p) = (g[0].intensity_fraction, g[0].divergence_deg);
        let (model, sampled) = match loaded {
            Some(l) => {
                let m = model_for(l, f, p)?;
                let distances: Vec<f64> = g.iter().map(|m| m.distance_m).collect();
                let e_th = m.options().thresholds.energy_lx();
                let pts: Vec<CurvePoint> = m
                    .curve(&distances)?
                    .iter()
                    .map(|e| CurvePoint {
                        distance_m: e.range_m,
                        contrast: e.contrast.unwrap_or(f64::INFINITY),
                        energy_ratio: Some(e.e_rsum_lx() / e_th),
                    })
                    .collect();
                (Some(m.detect()?), analyse(&pts, c_th).detection_distance_m)
            }
            None => (None, None),
        };
        out.push(ConfigSummary {
            intensity_fraction: f,
            divergence_deg: p,
            images: g.len(),
            detection_distance_m: a.detection_distance_m,
            detection_distance_al: a.detection_distance_m.map(|d| d * c_ref),
            detection_at_last_distance: a.at_last_distance,
            dof_intervals_m: a.dof_intervals_m,
            negative_contrast_until_m: a.negative_contrast_until_m,
            model_detection_distance_m: model.as_ref().and_then(|d| d.detection_distance_m),
            model_detection_distance_al: model
                .as_ref()
                .and_then(|d| d.detection_distance_m)
                .map(|d| d * c_ref),
            model_limited_by: model.as_ref().map(|d| d.limited_by.name()),
            model_dof_intervals_m: model
                .as_ref()
                .map(|d| d.dof_intervals_m.iter().map(|&(a, b)| [a, b]).collect()),
            model_sampled_detection_distance_m: sampled,
        });
    }
    Ok(out)
}

/// The value of `values` nearest `want` (the first of a tie).
pub(crate) fn nearest(values: impl Iterator<Item = f64>, want: f64) -> Option<f64> {
    values.fold(None, |best: Option<f64>, v| match best {
        Some(b) if (b - want).abs() <= (v - want).abs() => Some(b),
        _ => Some(v),
    })
}

fn line_plot(title: &str, x: &str, y: &str) -> LinePlot {
    LinePlot { title: title.into(), x_label: x.into(), y_label: y.into(), ..Default::default() }
}

fn series(
    label: String,
    xs: Vec<f64>,
    ys: Vec<f64>,
    errs: Option<Vec<f64>>,
    color: usize,
    kind: SeriesKind,
) -> Series {
    Series { label, xs, ys, errs, style: Style { color, kind } }
}

/// The paper's Figures 6(b), 7 and 8 from the measurements, with the model's curves.
pub fn figures(
    measured: &[Measured],
    summaries: &[ConfigSummary],
    c_th: f64,
    c_ref: f64,
    loaded: Option<&Loaded>,
    m: &MeasureArgs,
) -> anyhow::Result<Vec<crate::figures::Figure>> {
    let mut intensities: Vec<f64> = summaries.iter().map(|s| s.intensity_fraction).collect();
    intensities.sort_by(f64::total_cmp);
    intensities.dedup();
    let mut divergences: Vec<f64> = summaries.iter().map(|s| s.divergence_deg).collect();
    divergences.sort_by(f64::total_cmp);
    divergences.dedup();

    let mut fig6 =
        line_plot("Detection distance against divergence", "divergence [deg]", "detection distance [AL]");
    for (k, &f) in intensities.iter().enumerate() {
        let row: Vec<&ConfigSummary> = summaries.iter().filter(|s| s.intensity_fraction == f).collect();
        let xs: Vec<f64> = row.iter().map(|s| s.divergence_deg).collect();
        let label = format!("{} %", num(100.0 * f));
        fig6.series.push(series(
            format!("{label} measured"),
            xs.clone(),
            row.iter().map(|s| s.detection_distance_al.unwrap_or(f64::NAN)).collect(),
            None,
            k,
            SeriesKind::LineAndPoints,
        ));
        if loaded.is_some() {
            fig6.series.push(series(
                format!("{label} model"),
                xs,
                row.iter().map(|s| s.model_detection_distance_al.unwrap_or(f64::NAN)).collect(),
                None,
                k,
                SeriesKind::Dashed,
            ));
        }
    }

    let curve =
        |group: Vec<&Measured>, label: String, color: usize, plot: &mut LinePlot| -> anyhow::Result<()> {
            if group.is_empty() {
                return Ok(());
            }
            let xs: Vec<f64> = group.iter().map(|g| g.distance_m * c_ref).collect();
            plot.series.push(series(
                format!("{label} measured"),
                xs,
                group.iter().map(|g| g.contrast).collect(),
                Some(group.iter().map(|g| g.contrast_stderr).collect()),
                color,
                SeriesKind::ErrorBars,
            ));
            if let Some(l) = loaded {
                let model = model_for(l, group[0].intensity_fraction, group[0].divergence_deg)?;
                let d0 = group[0].distance_m;
                let d1 = group[group.len() - 1].distance_m;
                let ranges: Vec<f64> = (0..=200).map(|i| d0 + (d1 - d0) * f64::from(i) / 200.0).collect();
                let c = model.curve(&ranges)?;
                plot.series.push(series(
                    format!("{label} model"),
                    ranges.iter().map(|r| r * c_ref).collect(),
                    c.iter().map(|e| e.contrast.unwrap_or(f64::NAN)).collect(),
                    None,
                    color,
                    SeriesKind::Dashed,
                ));
            }
            Ok(())
        };
    let groups = configurations(measured);
    let p7 = nearest(divergences.iter().copied(), m.fig7_divergence_deg).unwrap_or(0.0);
    let mut fig7 = line_plot(
        &format!("Contrast against distance, divergence {}°", num(p7)),
        "distance [AL]",
        "apparent contrast C",
    );
    for (k, &f) in intensities.iter().enumerate() {
        let g = groups.get(&(f.to_bits(), p7.to_bits())).cloned().unwrap_or_default();
        curve(g, format!("{} %", num(100.0 * f)), k, &mut fig7)?;
    }
    let f8 = nearest(intensities.iter().copied(), m.fig8_intensity).unwrap_or(0.0);
    let mut fig8 = line_plot(
        &format!("Contrast against distance, intensity {} %", num(100.0 * f8)),
        "distance [AL]",
        "apparent contrast C",
    );
    for (k, &p) in divergences.iter().enumerate() {
        let g = groups.get(&(f8.to_bits(), p.to_bits())).cloned().unwrap_or_default();
        curve(g, format!("{}°", num(p)), k, &mut fig8)?;
    }
    for p in [&mut fig7, &mut fig8] {
        p.hlines.push(uwllf_report::RefLine { value: c_th, label: format!("C_th = {}", num(c_th)) });
        p.hlines.push(uwllf_report::RefLine { value: 0.0, label: String::new() });
        let hi =
            measured.iter().map(|m| m.contrast).filter(|c| c.is_finite()).fold(1.0f64, f64::max).min(20.0);
        p.y_range = Some((-1.2, hi * 1.1));
    }
    fig6.hlines.push(uwllf_report::RefLine { value: 7.9, label: "paper: 7.9 AL at 100 %, 7.6°".into() });
    Ok(vec![
        crate::figures::render_figure(
            "fig6b-dd-vs-divergence",
            "Detection distance against divergence per intensity, measured (solid) and the model's (dashed) (cf. paper Fig. 6(b)). Divergence in degrees (1° = 0.01745 rad).",
            Plot::Line(fig6),
        )?,
        crate::figures::render_figure(
            "fig7-contrast-vs-distance",
            "Contrast against distance per intensity at one divergence, with standard errors; the model dashed (cf. paper Fig. 7).",
            Plot::Line(fig7),
        )?,
        crate::figures::render_figure(
            "fig8-contrast-vs-distance",
            "Contrast against distance per divergence at one intensity; the model dashed (cf. paper Fig. 8). Divergence in degrees (1° = 0.01745 rad).",
            Plot::Line(fig8),
        )?,
    ])
}

pub fn run(a: &AnalyzeArgs) -> anyhow::Result<ExitCode> {
    let loaded = match (&a.scenario, a.default_scenario) {
        (Some(p), _) => Some(crate::scenario::load(Some(p))?),
        (None, true) => Some(crate::scenario::load(None)?),
        (None, false) => None,
    };
    let done = analyze(
        &a.manifest,
        &a.output_dir,
        loaded.as_ref(),
        &a.measure,
        crate::progress::quiet(),
        a.format,
        a.force.force,
    )?;
    output::emit(&done.text, None)?;
    Ok(done.code)
}

/// What an analysis found.
pub struct Analysis {
    /// The exit code: 2 when a row failed.
    pub code: ExitCode,
    /// One summary a configuration.
    pub summaries: Vec<ConfigSummary>,
    /// Every measured image.
    pub measured: Vec<Measured>,
    /// The text for stdout.
    pub text: String,
}

/// Analyses `manifest_path` into `dir`, holding its lock; `force` replaces a `dir` that is not
/// an earlier analysis ([`claim_in_place`]) unless it holds the manifest.
pub fn analyze(
    manifest_path: &Path,
    dir: &Path,
    loaded: Option<&Loaded>,
    m: &MeasureArgs,
    quiet: bool,
    format: Format,
    force: bool,
) -> anyhow::Result<Analysis> {
    let opts = options(m)?;
    let c_th =
        m.contrast_threshold.or(loaded.map(|l| l.resolved.options.thresholds.contrast())).unwrap_or(0.1);
    anyhow::ensure!(c_th.is_finite() && c_th > 0.0, "--contrast-threshold must be positive, got {c_th}");
    let c_ref = m.c_ref_per_m.or(loaded.map(|l| l.resolved.scene.water.c_ref_per_m())).unwrap_or(1.43);
    let e_th = m.energy_threshold_lx.or(loaded.map(|l| l.resolved.options.thresholds.energy_lx()));
    if let Some(e) = e_th {
        anyhow::ensure!(e.is_finite() && e > 0.0, "--energy-threshold-lx must be positive, got {e} lx");
    }
    anyhow::ensure!(c_ref.is_finite() && c_ref > 0.0, "--c-ref-per-m must be positive, got {c_ref} 1/m");
    let manifest = manifest::read(manifest_path).map_err(|e| anyhow::anyhow!("{e}"))?;
    if let (Ok(d), Ok(m)) = (std::fs::canonicalize(dir), std::fs::canonicalize(manifest_path)) {
        anyhow::ensure!(
            !m.starts_with(&d) || check_replaceable(dir, ANALYZE, false).is_ok(),
            "{} holds the manifest {}; choose an output directory outside it",
            dir.display(),
            manifest_path.display()
        );
    }
    let _lock = claim_in_place(dir, ANALYZE, force)?;
    // The options that shape contrast.csv: a resume with others would mix two measurements.
    let shaping = [
        ("--black-level", m.black_level.map_or("unset (each image's own)".into(), |b| b.to_string())),
        ("--gamma", m.gamma.map_or("none".into(), |g| g.to_string())),
        ("--channel", m.channel.clone()),
        ("--ring-px", m.ring_px.to_string()),
    ];
    if crate::resume::check_and_record(dir, ANALYZE, &shaping, force)? == crate::resume::Resume::StartOver {
        match std::fs::remove_file(dir.join("contrast.csv")) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(e).with_context(|| format!("starting over in {}", dir.display()));
            }
            _ => {}
        }
    }
    let start = std::time::Instant::now();
    let limits = uwllf_imageio::ReadLimits::with_max_pixels(m.max_pixels);
    let Measurements { measured, failures, assumed_black_level } =
        measure_all(&manifest, &opts, m.black_level, &limits, dir, quiet)?;
    let black_level_warning = (!assumed_black_level.is_empty()).then(|| {
        let (line, image) = &assumed_black_level[0];
        format!(
            "{} image{} not written by uwllf name{} no black level (no --black-level, no black_level_dn column): \
             assumed {} DN (the first: line {line}, {image}); give --black-level or a black_level_dn column if the camera has one",
            assumed_black_level.len(),
            if assumed_black_level.len() == 1 { "" } else { "s" },
            if assumed_black_level.len() == 1 { "s" } else { "" },
            num(ASSUMED_BLACK_LEVEL_DN)
        )
    });
    if let Some(w) = &black_level_warning {
        eprintln!("warning: {w}");
    }
    let seconds = start.elapsed().as_secs_f64();

    let mut errors = String::from("line,image,error\n");
    for f in &failures {
        errors.push_str(&csv_line(&[f.line.to_string(), f.image.clone(), f.message.clone()]));
    }
    let write = |name: &str, bytes: &[u8]| {
        uwllf_imageio::write_atomic(&dir.join(name), bytes).map_err(|e| anyhow::anyhow!("{e}"))
    };
    if failures.is_empty() {
        let _ = std::fs::remove_file(dir.join("errors.csv"));
    } else {
        write("errors.csv", errors.as_bytes())?;
    }
    let summaries = summarise(&measured, c_th, e_th, c_ref, loaded)?;
    let mut csv_out = String::from(
        "intensity_fraction,divergence_deg,images,detection_distance_m,detection_distance_al,detection_at_last_distance,dof_intervals_m,negative_contrast_until_m,model_detection_distance_m,model_detection_distance_al,model_limited_by\n",
    );
    let intervals =
        |v: &[[f64; 2]]| v.iter().map(|[a, b]| format!("{a:.4}-{b:.4}")).collect::<Vec<_>>().join(" ");
    let o = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    for s in &summaries {
        writeln!(
            csv_out,
            "{},{},{},{},{},{},{},{},{},{},{}",
            s.intensity_fraction,
            s.divergence_deg,
            s.images,
            o(s.detection_distance_m),
            o(s.detection_distance_al),
            s.detection_at_last_distance,
            intervals(&s.dof_intervals_m),
            o(s.negative_contrast_until_m),
            o(s.model_detection_distance_m),
            o(s.model_detection_distance_al),
            s.model_limited_by.unwrap_or("")
        )?;
    }
    write("summary.csv", csv_out.as_bytes())?;
    write("summary.json", (serde_json::to_string_pretty(&summaries)? + "\n").as_bytes())?;
    // No image measured leaves nothing to draw: the report and errors.csv say why.
    let figures = if measured.is_empty() {
        Vec::new()
    } else {
        figures(&measured, &summaries, c_th, c_ref, loaded, m)?
    };
    let mut report = Report::new("uwllf experiment analyze");
    report.paragraph(&format!(
        "{} images of {} analysed ({} failed) from {}; contrast C = (mean target − mean background) / mean background \
         after the black level {} (docs/model.md §9; contrast.csv gives each image's); C_th = {}, AL of c_ref = {} /m.{}",
        measured.len(),
        manifest.rows.len(),
        failures.len(),
        manifest_path.display(),
        m.black_level.map_or(
            "of the manifest's black_level_dn column, else of uwllf's sensor for a uwllf image".into(),
            |b| format!("{} DN (--black-level)", num(b))
        ),
        num(c_th),
        num(c_ref),
        if loaded.is_some() { " The model's prediction for the same rig is beside each measurement." } else { "" }
    ));
    let nothing_detectable = summaries.iter().all(|s| s.detection_distance_m.is_none());
    if nothing_detectable {
        report.note(
            &format!(
                "nothing detectable: no configuration's contrast reaches C_th = {} at any measured distance{}",
                num(c_th),
                if summaries.is_empty() { " (no image was measured)" } else { "" }
            ),
            uwllf_report::NoteKind::Warning,
        );
    }
    if let Some(w) = &black_level_warning {
        report.note(w, uwllf_report::NoteKind::Warning);
    }
    if measured.is_empty() {
        report.note(
            "no image was measured: no figures (errors.csv says why each row failed)",
            uwllf_report::NoteKind::Failure,
        );
    }
    report.heading("Per configuration");
    let body: Vec<Vec<String>> = summaries
        .iter()
        .map(|s| {
            vec![
                num(100.0 * s.intensity_fraction),
                num(s.divergence_deg),
                s.images.to_string(),
                opt_num(s.detection_distance_al),
                opt_num(s.model_detection_distance_al),
                intervals(&s.dof_intervals_m),
                opt_num(s.negative_contrast_until_m),
            ]
        })
        .collect();
    report.table(
        &[
            "intensity [%]",
            "divergence [°]",
            "images",
            "DD [AL]",
            "model DD [AL]",
            "DOF [m]",
            "C < 0 until [m]",
        ],
        &body,
    );
    for f in failures.iter().take(20) {
        report
            .note(&format!("line {} ({}): {}", f.line, f.image, f.message), uwllf_report::NoteKind::Failure);
    }
    if !figures.is_empty() {
        report.heading("Figures");
    }
    for f in &figures {
        write(&format!("plots/{}.svg", f.name), f.svg.as_bytes()).or_else(|_| {
            std::fs::create_dir_all(dir.join("plots"))?;
            write(&format!("plots/{}.svg", f.name), f.svg.as_bytes())
        })?;
        write(&format!("plots/{}.png", f.name), &f.png)?;
        report.figure(&f.svg, &f.caption);
    }
    write("report.html", report.to_html().as_bytes())?;

    let line = format!(
        "{} analysed, {} failed{}",
        measured.len(),
        failures.len(),
        if nothing_detectable { "; nothing detectable" } else { "" }
    );
    let text = match format {
        Format::Csv => {
            // One row a configuration, the run's facts repeated on each.
            let rows: Vec<serde_json::Value> = summaries
                .iter()
                .map(|c| {
                    let mut v = serde_json::json!({
                        "uwllf_version": env!("CARGO_PKG_VERSION"),
                        "manifest": manifest_path.display().to_string(),
                        "analysed": measured.len(),
                        "failed": failures.len(),
                        "output_dir": dir.display().to_string(),
                    });
                    if let (Some(o), Ok(serde_json::Value::Object(c))) =
                        (v.as_object_mut(), serde_json::to_value(c))
                    {
                        o.extend(c);
                    }
                    v
                })
                .collect();
            let mut text = String::new();
            for (k, row) in rows.iter().enumerate() {
                let csv = output::json_csv(row)?;
                text.push_str(if k == 0 { &csv } else { csv.split_once('\n').map_or("", |(_, rest)| rest) });
            }
            if rows.is_empty() {
                text = output::json_csv(&serde_json::json!({
                    "uwllf_version": env!("CARGO_PKG_VERSION"),
                    "manifest": manifest_path.display().to_string(),
                    "analysed": measured.len(),
                    "failed": failures.len(),
                    "output_dir": dir.display().to_string(),
                }))?;
            }
            text
        }
        Format::Json => {
            serde_json::to_string_pretty(&serde_json::json!({
                "uwllf_version": env!("CARGO_PKG_VERSION"),
                "manifest": manifest_path.display().to_string(),
                "analysed": measured.len(),
                "failed": failures.len(),
                "seconds": seconds,
                "output_dir": dir.display().to_string(),
                "warnings": black_level_warning.iter().collect::<Vec<_>>(),
                "configurations": summaries,
            }))? + "\n"
        }
        Format::Table => {
            let rows: Vec<Vec<String>> = summaries
                .iter()
                .map(|s| {
                    vec![
                        num(100.0 * s.intensity_fraction),
                        num(s.divergence_deg),
                        opt_num(s.detection_distance_al),
                        opt_num(s.model_detection_distance_al),
                        opt_num(s.negative_contrast_until_m),
                    ]
                })
                .collect();
            output::column_table(
                &["intensity_%", "divergence_deg", "dd_al", "model_dd_al", "c_negative_until_m"],
                &rows,
            ) + &format!("{line} in {seconds:.1} s; report: {}\n", dir.join("report.html").display())
        }
    };
    if !failures.is_empty() {
        eprintln!("{line} (see {})", dir.join("errors.csv").display());
    }
    let code = if failures.is_empty() { ExitCode::SUCCESS } else { ExitCode::from(2) };
    Ok(Analysis { code, summaries, measured, text })
}
