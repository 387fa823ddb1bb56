//! The experiment's analysis (`uwllf experiment analyze`; docs/model.md §9 "Measuring an
//! image", "From curves to findings"): every image of a manifest measured ([`super::measure`]),
//! each configuration's contrast against distance read for the detection distance, the depth
//! of field and the negative-contrast zone ([`uwllf_lab::curve`], docs/model.md §7), the
//! model's prediction for the same rig beside it given a scenario, and the paper's Figures
//! 6(b), 7 and 8 ([`super::figures`]); [`analyze`] writes contrast.csv, summary.csv,
//! summary.json, errors.csv (when a row failed), plots/ and report.html into the analysis
//! directory and returns what it found.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use serde::Serialize;
use uwllf_lab::curve::{CurveAnalysis, CurvePoint, analyse};
use uwllf_lab::manifest;
use uwllf_lab::measure::{Channel, MeasureOptions};
use uwllf_report::{Report, num, opt_num};
use uwllf_scenario::Loaded;

use super::measure::{ASSUMED_BLACK_LEVEL_DN, Failure, Measured, Measurements, measure_all};
use super::model_for;
use crate::error::{Error, Result};
use crate::observer::Observer;
use crate::staging::{check_replaceable, claim_in_place};
use crate::table::csv_record;

/// The command name in an analysis directory's marker.
pub const COMMAND: &str = "experiment analyze";

/// How images are read and measured, and the thresholds of the findings; the defaults are the
/// command line's (`uwllf experiment analyze`).
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyzeOptions {
    /// Camera black level to subtract from every image [DN]; without it each image takes the
    /// manifest's `black_level_dn`, else uwllf's sensor's for an image uwllf wrote, else
    /// [`ASSUMED_BLACK_LEVEL_DN`] with a warning.
    pub black_level_dn: Option<f64>,
    /// Undo this gamma before measuring (images stored gamma-encoded).
    pub gamma: Option<f64>,
    /// The value measured: `luminance` (Rec. 709 for RGB) or a channel index (`0`, `1`, `2`).
    pub channel: String,
    /// Background ring width for target-only masks [px].
    pub ring_px: u32,
    /// Contrast threshold `C_th`; default the scenario's, else 0.1.
    pub contrast_threshold: Option<f64>,
    /// Energy threshold `E_th` [lx] where the manifest has `dn_per_lx`; default the scenario's.
    pub energy_threshold_lx: Option<f64>,
    /// Reference attenuation for AL [1/m]; default the scenario's `c_ref`, else 1.43.
    pub c_ref_per_m: Option<f64>,
    /// Figure 7's divergence [deg] (the nearest measured).
    pub fig7_divergence_deg: f64,
    /// Figure 8's intensity fraction (the nearest measured).
    pub fig8_intensity: f64,
    /// The most pixels an image or mask may have, checked from its header.
    pub max_pixels: u64,
}

impl Default for AnalyzeOptions {
    fn default() -> Self {
        AnalyzeOptions {
            black_level_dn: None,
            gamma: None,
            channel: "luminance".into(),
            ring_px: 12,
            contrast_threshold: None,
            energy_threshold_lx: None,
            c_ref_per_m: None,
            fig7_divergence_deg: 11.4,
            fig8_intensity: 1.0,
            max_pixels: uwllf_imageio::DEFAULT_MAX_PIXELS,
        }
    }
}

impl AnalyzeOptions {
    /// The measurement's options, checked (the black level is each row's).
    fn measure_options(&self) -> Result<MeasureOptions> {
        let bad = |m: String| Err(Error::InvalidOption(m));
        if let Some(b) = self.black_level_dn {
            if !(b.is_finite() && b >= 0.0) {
                return bad(format!("--black-level must be non-negative, got {b} DN"));
            }
        }
        if let Some(g) = self.gamma {
            if !(g.is_finite() && g > 0.0) {
                return bad(format!("--gamma must be positive, got {g}"));
            }
        }
        let channel = match self.channel.as_str() {
            "luminance" => Channel::Luminance,
            c => Channel::Index(c.parse().map_err(|_| {
                Error::InvalidOption(format!("--channel must be `luminance` or 0, 1, 2, 3, got `{c}`"))
            })?),
        };
        Ok(MeasureOptions { channel, black_level: 0.0, gamma: self.gamma, ring_px: self.ring_px })
    }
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

/// Summaries of every configuration, with the model's prediction given `loaded`.
pub fn summarise(
    measured: &[Measured],
    c_th: f64,
    e_th: Option<f64>,
    c_ref: f64,
    loaded: Option<&Loaded>,
) -> Result<Vec<ConfigSummary>> {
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
                    .curve(&distances)
                    .map_err(Error::Refused)?
                    .iter()
                    .map(|e| CurvePoint {
                        distance_m: e.range_m,
                        contrast: e.contrast.unwrap_or(f64::INFINITY),
                        energy_ratio: Some(e.e_rsum_lx() / e_th),
                    })
                    .collect();
                (Some(m.detect().map_err(Error::Refused)?), analyse(&pts, c_th).detection_distance_m)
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
pub fn nearest(values: impl Iterator<Item = f64>, want: f64) -> Option<f64> {
    values.fold(None, |best: Option<f64>, v| match best {
        Some(b) if (b - want).abs() <= (v - want).abs() => Some(b),
        _ => Some(v),
    })
}

/// What to analyse, and where.
#[derive(Clone)]
pub struct AnalyzeRequest<'a> {
    /// The manifest (columns image, mask, distance_m, intensity_fraction, divergence_deg;
    /// others kept).
    pub manifest: PathBuf,
    /// The analysis directory; a rerun resumes from its contrast.csv.
    pub output_dir: PathBuf,
    /// The rig's scenario, for the model's prediction beside each measurement.
    pub loaded: Option<&'a Loaded>,
    /// How the images are measured.
    pub options: AnalyzeOptions,
    /// Replace a directory that is not an earlier analysis (unless it holds the manifest).
    pub force: bool,
}

/// What an analysis found (and wrote).
#[derive(Debug, Clone)]
pub struct Analysis {
    /// One summary a configuration (summary.json).
    pub summaries: Vec<ConfigSummary>,
    /// Every measured image.
    pub measured: Vec<Measured>,
    /// The rows that could not be analysed (errors.csv).
    pub failures: Vec<Failure>,
    /// The rows of the manifest, analysed or not.
    pub rows: usize,
    /// The warning on images whose black level was assumed, if any.
    pub black_level_warning: Option<String>,
    /// No configuration's contrast reaches `C_th` at any measured distance.
    pub nothing_detectable: bool,
    /// The time the measurement took [s].
    pub seconds: f64,
}

/// Analyses `request.manifest` into `request.output_dir`, holding its lock, and telling
/// `observer` its progress (stage `images`). A row that fails is recorded in errors.csv and
/// [`Analysis::failures`], and the rest goes on.
pub fn analyze(request: &AnalyzeRequest, observer: &dyn Observer) -> Result<Analysis> {
    let (manifest_path, dir, loaded, m) =
        (&request.manifest, &request.output_dir, request.loaded, &request.options);
    let force = request.force;
    let opts = m.measure_options()?;
    let c_th =
        m.contrast_threshold.or(loaded.map(|l| l.resolved.options.thresholds.contrast())).unwrap_or(0.1);
    if !(c_th.is_finite() && c_th > 0.0) {
        return Err(Error::InvalidOption(format!("--contrast-threshold must be positive, got {c_th}")));
    }
    let c_ref = m.c_ref_per_m.or(loaded.map(|l| l.resolved.scene.water.c_ref_per_m())).unwrap_or(1.43);
    let e_th = m.energy_threshold_lx.or(loaded.map(|l| l.resolved.options.thresholds.energy_lx()));
    if let Some(e) = e_th {
        if !(e.is_finite() && e > 0.0) {
            return Err(Error::InvalidOption(format!("--energy-threshold-lx must be positive, got {e} lx")));
        }
    }
    if !(c_ref.is_finite() && c_ref > 0.0) {
        return Err(Error::InvalidOption(format!("--c-ref-per-m must be positive, got {c_ref} 1/m")));
    }
    let manifest = manifest::read(manifest_path).map_err(|e| Error::Input(e.to_string()))?;
    if let (Ok(d), Ok(mp)) = (std::fs::canonicalize(dir), std::fs::canonicalize(manifest_path)) {
        if mp.starts_with(&d) && check_replaceable(dir, COMMAND, false).is_err() {
            return Err(Error::OutputDir(format!(
                "{} holds the manifest {}; choose an output directory outside it",
                dir.display(),
                manifest_path.display()
            )));
        }
    }
    let _lock = claim_in_place(dir, COMMAND, force)?;
    // The options that shape contrast.csv: a resume with others would mix two measurements.
    let shaping = [
        ("--black-level", m.black_level_dn.map_or("unset (each image's own)".into(), |b| b.to_string())),
        ("--gamma", m.gamma.map_or("none".into(), |g| g.to_string())),
        ("--channel", m.channel.clone()),
        ("--ring-px", m.ring_px.to_string()),
    ];
    if crate::resume::check_and_record(dir, COMMAND, &shaping, force)? == crate::resume::Resume::StartOver {
        match std::fs::remove_file(dir.join("contrast.csv")) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(Error::Io { what: format!("starting over in {}", dir.display()), error: e });
            }
            _ => {}
        }
    }
    let start = Instant::now();
    let limits = uwllf_imageio::ReadLimits::with_max_pixels(m.max_pixels);
    let Measurements { measured, failures, assumed_black_level } =
        measure_all(&manifest, &opts, m.black_level_dn, &limits, dir, observer)?;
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
    let seconds = start.elapsed().as_secs_f64();

    let mut errors = String::from("line,image,error\n");
    for f in &failures {
        errors.push_str(&csv_record(&[f.line.to_string(), f.image.clone(), f.message.clone()]));
    }
    // The files' errors in the atomic write's own words (it names the path).
    let write = |name: &str, bytes: &[u8]| {
        uwllf_fsio::write_atomic(&dir.join(name), bytes).map_err(|e| Error::Input(e.to_string()))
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
        csv_out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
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
        ));
    }
    write("summary.csv", csv_out.as_bytes())?;
    let json = serde_json::to_string_pretty(&summaries)
        .map_err(|e| Error::Io { what: "formatting summary.json".into(), error: e.into() })?;
    write("summary.json", (json + "\n").as_bytes())?;
    // No image measured leaves nothing to draw: the report and errors.csv say why.
    let figures = if measured.is_empty() {
        Vec::new()
    } else {
        super::figures::figures(&measured, &summaries, c_th, c_ref, loaded, m)?
    };
    let mut report = Report::new("uwllf experiment analyze");
    report.paragraph(&format!(
        "{} images of {} analysed ({} failed) from {}; contrast C = (mean target − mean background) / mean background \
         after the black level {} (docs/model.md §9; contrast.csv gives each image's); C_th = {}, AL of c_ref = {} /m.{}",
        measured.len(),
        manifest.rows.len(),
        failures.len(),
        manifest_path.display(),
        m.black_level_dn.map_or(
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
            std::fs::create_dir_all(dir.join("plots")).map_err(|e| Error::Io {
                what: format!("creating {}", dir.join("plots").display()),
                error: e,
            })?;
            write(&format!("plots/{}.svg", f.name), f.svg.as_bytes())
        })?;
        write(&format!("plots/{}.png", f.name), &f.png)?;
        report.figure(&f.svg, &f.caption);
    }
    write("report.html", report.to_html().as_bytes())?;
    Ok(Analysis {
        summaries,
        measured,
        failures,
        rows: manifest.rows.len(),
        black_level_warning,
        nothing_detectable,
        seconds,
    })
}
