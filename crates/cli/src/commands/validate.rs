//! `uwllf validate`: the analytic model beside Monte Carlo transport along the range (issue:
//! Monte Carlo, "the check on the model"). For every reading of the model in [`READINGS`]
//! (Duntley's beam spread with both spread options of docs/model.md §4, and the
//! multiple-scattering model of docs/multiple-scattering.md) it sets the model's
//! `E_Rsum`, `L_T`, `L(0, r0)`, the background `L(0, r2)` and `C` (Eq. 1–7) against the Monte
//! Carlo values with standard errors, and the detection distance each implies (docs/model.md §7); it
//! states where each reading holds (within [`AGREEMENT`]) and where it fails, and writes
//! validation.csv, validation.json, plots and report.html. `--suite` runs the same check over
//! a directory of scenarios (`super::suite`).

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, ensure};
use serde::Serialize;
use serde::ser::SerializeMap;
use uwllf_model::{Evaluation, Model, ModelOptions, Scattering, Spread};
use uwllf_montecarlo::Estimate;
use uwllf_montecarlo::line_of_sight::{BACKGROUND_STREAM, RayEstimate};
use uwllf_optics::{Scene, UnitVec3};
use uwllf_report::{LinePlot, NoteKind, Plot, RefLine, Report, SeriesKind};

use super::imaging::surfaces;
use super::transport::{mc_scene, settings};
use crate::args::{GeometryArgs, TransportArgs, ValidateArgs};
use crate::figures::{empty_line, line, render_figure};
use crate::output::{self, num};
use crate::progress::Bar;
use crate::staging::Staging;

/// An approximation "holds" where the model is within this fraction of Monte Carlo.
pub const AGREEMENT: f64 = 0.10;
/// Standard errors a Monte Carlo value may be off when deciding that the model fails.
pub(crate) const SIGMAS: f64 = 2.0;
/// A range whose largest single path holds more than this share of a run's total is
/// heavy-tailed there: its standard errors are themselves uncertain, so the model is not
/// said to hold there, only to fail by more than the share allows.
pub const TAIL_SHARE: f64 = 0.1;
/// Most paths per range and run: a documented cap (about an hour of tracing per range).
pub const MAX_SAMPLES: u64 = 100_000_000;

/// Paths per range and run when `--samples` is not given: `validate` on one scenario.
pub const DEFAULT_SAMPLES: u64 = 400_000;

/// One reading of the analytic model that is compared with Monte Carlo: a name and the
/// model options it takes from the scenario's.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Reading {
    /// The name in columns, keys and reports (`<reading>_<quantity>`).
    pub name: &'static str,
    /// The options of this reading from the scenario's own.
    pub options: fn(ModelOptions) -> ModelOptions,
    /// A phrase for reports.
    pub description: &'static str,
}

fn duntley_hemisphere(o: ModelOptions) -> ModelOptions {
    ModelOptions { scattering: Scattering::Duntley, spread: Spread::Hemisphere, ..o }
}

fn duntley_cone(o: ModelOptions) -> ModelOptions {
    ModelOptions { scattering: Scattering::Duntley, spread: Spread::Cone, ..o }
}

fn multiple(o: ModelOptions) -> ModelOptions {
    ModelOptions { scattering: Scattering::Multiple, ..o }
}

/// Every reading compared, in order: the one list `validate` and `validate --suite` use (a
/// new reading of the model is one more entry here).
pub(crate) const READINGS: &[Reading] = &[
    Reading {
        name: "duntley-hemisphere",
        options: duntley_hemisphere,
        description: "Duntley's beam spread, spread light in front of the source (docs/model.md §4)",
    },
    Reading {
        name: "duntley-cone",
        options: duntley_cone,
        description: "Duntley's beam spread, spread light inside the beam cone (docs/model.md §4)",
    },
    Reading {
        name: "multiple",
        options: multiple,
        description: "the multiple-scattering model (docs/multiple-scattering.md)",
    },
];

impl Reading {
    /// The model of `scene` under this reading of `base`.
    pub fn model(&self, scene: &Scene, base: ModelOptions) -> anyhow::Result<Model> {
        Model::new(scene.clone(), (self.options)(base)).with_context(|| format!("the model, {}", self.name))
    }
}

/// The model's values at one range under one reading.
#[derive(Debug, Clone, Copy, Serialize)]
pub(crate) struct ModelValues {
    e_rsum_lx: f64,
    target_luminance_cd_m2: f64,
    path_luminance_cd_m2: f64,
    background_luminance_cd_m2: f64,
    contrast: Option<f64>,
}

impl ModelValues {
    fn of(e: &Evaluation) -> Self {
        ModelValues {
            e_rsum_lx: e.e_rsum_lx(),
            target_luminance_cd_m2: e.target_luminance.total(),
            path_luminance_cd_m2: e.path_luminance.total(),
            background_luminance_cd_m2: e.background_luminance.total(),
            contrast: e.contrast,
        }
    }
}

/// The Monte Carlo values at one range.
#[derive(Debug, Clone, Copy, Serialize)]
pub(crate) struct McValues {
    pub e_rsum_lx: Estimate,
    target_luminance_cd_m2: Estimate,
    target_direct_luminance_cd_m2: Estimate,
    path_luminance_cd_m2: Estimate,
    single_scatter_path_luminance_cd_m2: Estimate,
    background_luminance_cd_m2: Estimate,
    single_scatter_background_luminance_cd_m2: Estimate,
    pub contrast: Option<Estimate>,
    /// The largest single path's (or photon's) share of a run's total, the worse of the two
    /// runs: above [`TAIL_SHARE`] the estimate is dominated by a few paths.
    pub largest_path_share: f64,
}

/// One range of the check.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Row {
    pub range_m: f64,
    pub range_al: f64,
    pub monte_carlo: McValues,
    /// One value set a reading, in the order of [`READINGS`]; written as a map by name.
    #[serde(rename = "model", serialize_with = "by_reading")]
    pub models: Vec<ModelValues>,
}

fn by_reading<S: serde::Serializer>(values: &[ModelValues], s: S) -> Result<S::Ok, S::Error> {
    let mut m = s.serialize_map(Some(values.len()))?;
    for (r, v) in READINGS.iter().zip(values) {
        m.serialize_entry(r.name, v)?;
    }
    m.end()
}

/// One compared quantity: its name, its column key, and where the model and Monte Carlo
/// keep it.
pub(crate) struct Quantity {
    /// The name in reports.
    pub name: &'static str,
    /// The key in columns (`mc_<key>`, `<reading>_<key>`).
    pub key: &'static str,
    pub model: fn(&ModelValues) -> Option<f64>,
    pub mc: fn(&McValues) -> Option<Estimate>,
}

/// The quantities compared, in order.
pub(crate) const QUANTITIES: [Quantity; 5] = [
    Quantity { name: "E_Rsum", key: "e_rsum_lx", model: |v| Some(v.e_rsum_lx), mc: |m| Some(m.e_rsum_lx) },
    Quantity {
        name: "L_T",
        key: "target_luminance_cd_m2",
        model: |v| Some(v.target_luminance_cd_m2),
        mc: |m| Some(m.target_luminance_cd_m2),
    },
    Quantity {
        name: "L(0, r0)",
        key: "path_luminance_cd_m2",
        model: |v| Some(v.path_luminance_cd_m2),
        mc: |m| Some(m.path_luminance_cd_m2),
    },
    Quantity {
        name: "background",
        key: "background_luminance_cd_m2",
        model: |v| Some(v.background_luminance_cd_m2),
        mc: |m| Some(m.background_luminance_cd_m2),
    },
    Quantity { name: "C", key: "contrast", model: |v| v.contrast, mc: |m| m.contrast },
];

/// How the model compares with Monte Carlo on one quantity at one range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum Verdict {
    /// Within [`AGREEMENT`].
    Holds,
    /// Off by more than [`AGREEMENT`] even allowing [`SIGMAS`] standard errors.
    Fails,
    /// Neither: the Monte Carlo error is too large to tell.
    Undecided,
}

impl Verdict {
    /// The name in columns and reports.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Fails => "fails",
            Verdict::Undecided => "undecided",
        }
    }
}

/// `model / mc` and the verdict, given the largest single path's share `tail` of the Monte
/// Carlo value. Removing that path would move the value by about that fraction, so the
/// Monte Carlo value is taken as known to `u = max(SIGMAS σ, tail |mc|)`. The model holds
/// within [`AGREEMENT`] of it (and only where `tail` ≤ [`TAIL_SHARE`] and `SIGMAS σ` ≤
/// [`AGREEMENT`] of it, so that 10 % can be told apart). It fails where it
/// is further off than that even after `u`.
fn compare(model: f64, mc: Estimate, tail: f64) -> (Option<f64>, Verdict) {
    if mc.mean == 0.0 {
        return (None, if model == 0.0 { Verdict::Holds } else { Verdict::Fails });
    }
    let scale = mc.mean.abs();
    let u = (SIGMAS * mc.stderr).max(tail * scale);
    let off = (model - mc.mean).abs();
    // Holding needs a Monte Carlo value known well enough to tell 10 % apart.
    let verdict = if off <= AGREEMENT * scale && tail <= TAIL_SHARE && SIGMAS * mc.stderr <= AGREEMENT * scale
    {
        Verdict::Holds
    } else if off - u > AGREEMENT * scale {
        Verdict::Fails
    } else {
        Verdict::Undecided
    };
    (Some(model / mc.mean), verdict)
}

/// One quantity of one reading at one range, compared.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Point {
    pub model: Option<f64>,
    pub mc: Option<Estimate>,
    /// `model / mc`, where both exist and `mc ≠ 0`.
    pub ratio: Option<f64>,
    /// Where there is nothing to compare (no model or Monte Carlo value): `Undecided`.
    pub verdict: Verdict,
}

impl Point {
    /// `(model − mc) / |mc|`.
    pub fn relative_error(&self) -> Option<f64> {
        let (m, mc) = (self.model?, self.mc?);
        (mc.mean != 0.0).then(|| (m - mc.mean) / mc.mean.abs())
    }
}

/// Quantity `q` of reading `k` at `row`.
pub(crate) fn point(row: &Row, q: &Quantity, k: usize) -> Point {
    let model = (q.model)(&row.models[k]).filter(|x| x.is_finite());
    let mc = (q.mc)(&row.monte_carlo);
    match (model, mc) {
        (Some(m), Some(e)) => {
            let (ratio, verdict) = compare(m, e, row.monte_carlo.largest_path_share);
            Point { model, mc, ratio, verdict }
        }
        _ => Point { model, mc, ratio: None, verdict: Verdict::Undecided },
    }
}

/// One finding: a quantity under a reading over all ranges.
#[derive(Debug, Clone, Serialize)]
struct Finding {
    reading: &'static str,
    quantity: &'static str,
    holds_at_m: Vec<f64>,
    fails_at_m: Vec<f64>,
    undecided_at_m: Vec<f64>,
    ratio_min: Option<f64>,
    ratio_max: Option<f64>,
    text: String,
}

/// How a sampled detection distance moves the Monte Carlo values (for bounds): `|C|` and `E`
/// by that many standard errors each.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Shift {
    pub contrast: f64,
    pub energy: f64,
}

/// One sampled range of a Monte Carlo curve, as its detection distance reads it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CurveSample {
    pub range_m: f64,
    pub contrast: Option<Estimate>,
    /// The received illuminance `E_Rsum` [lx] and its standard error.
    pub e_lx: Estimate,
}

impl Row {
    pub(crate) fn sample(&self) -> CurveSample {
        CurveSample {
            range_m: self.range_m,
            contrast: self.monte_carlo.contrast,
            e_lx: self.monte_carlo.e_rsum_lx,
        }
    }
}

/// The detection distance of a sampled curve (docs/model.md §7), the last range where `E ≥ E_th` and
/// `|C| ≥ C_th`, refined by linear interpolation towards the next, undetectable range;
/// `shift` moves `|C|` and `E` by so many standard errors (for bounds).
pub(crate) fn sampled_dd(points: &[CurveSample], e_th: f64, c_th: f64, shift: Shift) -> Option<f64> {
    let mut dd = None;
    for (k, r) in points.iter().enumerate() {
        let Some(m) = margin(r, e_th, c_th, shift) else { continue };
        if m >= 0.0 {
            dd = Some(match points.get(k + 1).and_then(|n| margin(n, e_th, c_th, shift).map(|mn| (n, mn))) {
                Some((n, mn)) if mn < 0.0 => r.range_m + (n.range_m - r.range_m) * m / (m - mn),
                _ => r.range_m,
            });
        }
    }
    dd
}

/// How far the Monte Carlo values at `r` are above both thresholds (the smaller relative
/// margin; negative: undetectable), `|C|` and `E` moved by `shift`.
fn margin(r: &CurveSample, e_th: f64, c_th: f64, shift: Shift) -> Option<f64> {
    let c = r.contrast?;
    let e = r.e_lx;
    Some(
        ((c.mean.abs() + shift.contrast * c.stderr) / c_th - 1.0)
            .min((e.mean + shift.energy * e.stderr) / e_th - 1.0),
    )
}

/// The detection distance of a Monte Carlo curve sampled at ranges (sorted), with the
/// interval that moving `|C|` by ∓[`SIGMAS`] standard errors gives.
#[derive(Debug, Clone, Copy, Serialize)]
pub(crate) struct SampledDetection {
    pub monte_carlo_m: Option<f64>,
    pub monte_carlo_low_m: Option<f64>,
    pub monte_carlo_high_m: Option<f64>,
    /// Still detectable at the last sampled range: the detection distance is at least that.
    pub beyond_last_range: bool,
}

impl SampledDetection {
    /// The detection of `points` at the thresholds `e_th` [lx] and `c_th`.
    pub fn of(points: &[CurveSample], e_th: f64, c_th: f64) -> Self {
        let contrast = |k: f64| Shift { contrast: k * SIGMAS, energy: 0.0 };
        SampledDetection {
            monte_carlo_m: sampled_dd(points, e_th, c_th, Shift::default()),
            monte_carlo_low_m: sampled_dd(points, e_th, c_th, contrast(-1.0)),
            monte_carlo_high_m: sampled_dd(points, e_th, c_th, contrast(1.0)),
            beyond_last_range: points
                .last()
                .and_then(|l| margin(l, e_th, c_th, Shift::default()))
                .is_some_and(|m| m >= 0.0),
        }
    }
}

/// The detection distances of one check: each reading's (the model's own scan) and Monte
/// Carlo's over the sampled ranges.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Detection {
    /// Each reading's, in the order of [`READINGS`] (by name in JSON).
    #[serde(serialize_with = "dd_by_reading")]
    pub models_m: Vec<Option<f64>>,
    pub monte_carlo_m: Option<f64>,
    pub monte_carlo_low_m: Option<f64>,
    pub monte_carlo_high_m: Option<f64>,
    /// Monte Carlo's target is still detectable at the last sampled range: its detection
    /// distance is at least [`Detection::last_range_m`], not the number above.
    pub beyond_last_range: bool,
    pub last_range_m: f64,
    pub monte_carlo_note: String,
}

fn dd_by_reading<S: serde::Serializer>(values: &[Option<f64>], s: S) -> Result<S::Ok, S::Error> {
    let mut m = s.serialize_map(Some(values.len()))?;
    for (r, v) in READINGS.iter().zip(values) {
        m.serialize_entry(r.name, v)?;
    }
    m.end()
}

impl Detection {
    fn of(rows: &[Row], models: &[Model], options: &ModelOptions) -> anyhow::Result<Self> {
        let th = options.thresholds;
        let (e_th, c_th) = (th.energy_lx(), th.contrast());
        let models_m = models
            .iter()
            .map(|m| Ok(m.detect()?.detection_distance_m))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let last = rows.last().context("no ranges")?;
        let points: Vec<CurveSample> = rows.iter().map(Row::sample).collect();
        let sampled = SampledDetection::of(&points, e_th, c_th);
        Ok(Detection {
            models_m,
            monte_carlo_m: sampled.monte_carlo_m,
            monte_carlo_low_m: sampled.monte_carlo_low_m,
            monte_carlo_high_m: sampled.monte_carlo_high_m,
            beyond_last_range: sampled.beyond_last_range,
            last_range_m: last.range_m,
            monte_carlo_note: format!(
                "interpolated between the {} sampled ranges; low/high: |C| moved by ∓{SIGMAS} standard errors",
                rows.len()
            ),
        })
    }

    /// Monte Carlo's detection distance in words: a number with its interval, or "at least R".
    pub fn monte_carlo_text(&self) -> String {
        let dd = |v: Option<f64>| v.map_or("none".to_string(), |x| format!("{} m", num(x)));
        if self.beyond_last_range {
            format!("at least {} m (still detectable at the last range)", num(self.last_range_m))
        } else {
            format!(
                "{} ({} … {})",
                dd(self.monte_carlo_m),
                dd(self.monte_carlo_low_m),
                dd(self.monte_carlo_high_m)
            )
        }
    }
}

/// One check of the readings against Monte Carlo on one scene.
pub(crate) struct Check<'a> {
    pub scene: &'a Scene,
    pub options: ModelOptions,
    pub ranges_m: &'a [f64],
    /// Paths of the background run, and of each range's run unless `range_samples` says.
    pub samples: u64,
    /// Paths of each range's run with the board, one a range (`None`: `samples` each).
    pub range_samples: Option<&'a [u64]>,
    pub transport: &'a TransportArgs,
    pub geometry: &'a GeometryArgs,
}

/// What a check found.
pub(crate) struct Checked {
    pub rows: Vec<Row>,
    /// One model a reading, in the order of [`READINGS`].
    pub models: Vec<Model>,
    pub detection: Detection,
}

impl Check<'_> {
    /// Paths the check traces (what its progress counts to).
    pub fn paths(&self) -> u64 {
        let per_run = |n: u64| {
            if self.transport.estimator == crate::args::EstimatorArg::Combined { 2 * n } else { n }
        };
        per_run(self.samples) + (0..self.ranges_m.len()).map(|k| per_run(self.samples_at(k))).sum::<u64>()
    }

    /// Paths of range `k`'s run with the board.
    fn samples_at(&self, k: usize) -> u64 {
        self.range_samples.and_then(|s| s.get(k).copied()).unwrap_or(self.samples)
    }

    /// Runs the check; `progress(done, note)` counts the paths traced so far.
    pub fn run(&self, progress: &(dyn Fn(u64, &str) + Sync)) -> anyhow::Result<Checked> {
        let scene = self.scene;
        ensure!(!self.ranges_m.is_empty(), "no ranges to check");
        for &r in self.ranges_m {
            ensure!(r.is_finite() && r > 0.0, "every range must be positive and finite, got {r} m");
        }
        if let Some(s) = self.range_samples {
            ensure!(s.len() == self.ranges_m.len(), "one path count a range is needed");
        }
        for n in std::iter::once(self.samples).chain((0..self.ranges_m.len()).map(|k| self.samples_at(k))) {
            ensure!(n >= 2, "--samples must be at least 2 (a standard error needs two), got {n}");
            ensure!(
                n <= MAX_SAMPLES,
                "--samples {n} is more than the limit of {MAX_SAMPLES} paths per range and run"
            );
        }
        let trace = settings(self.transport)?;
        let models =
            READINGS.iter().map(|r| r.model(scene, self.options)).collect::<anyhow::Result<Vec<_>>>()?;
        let per_run = |n: u64| {
            if self.transport.estimator == crate::args::EstimatorArg::Combined { 2 * n } else { n }
        };

        // The background has no target: one run serves every range.
        let (_, pool) = surfaces(self.geometry, scene)?;
        let open = mc_scene(scene, None, pool)?;
        let estimator = super::transport::estimator(self.transport)?;
        let seed = self.transport.seed;
        let background = estimator.estimate(
            &open,
            trace,
            UnitVec3::Z,
            self.samples,
            seed,
            BACKGROUND_STREAM,
            |done, _, s| {
                progress(
                    done,
                    &format!("background ±{:.1} %", 100.0 * RayEstimate::from_sums(s).total.relative_error()),
                )
            },
        );
        let l2e = scene.camera.luminance_to_illuminance();
        let mut rows = Vec::with_capacity(self.ranges_m.len());
        for (k, &r) in self.ranges_m.iter().enumerate() {
            let mut at = scene.clone();
            at.target = at.target.at_range(r).with_context(|| format!("the target at {} m", num(r)))?;
            let (board, pool) = surfaces(self.geometry, &at)?;
            let mc = mc_scene(&at, Some(board), pool)?;
            let done = per_run(self.samples) + (0..k).map(|j| per_run(self.samples_at(j))).sum::<u64>();
            let with_target = estimator.estimate(
                &mc,
                trace,
                UnitVec3::Z,
                self.samples_at(k),
                seed,
                2 * k as u64,
                |d, _, s| {
                    progress(
                        done + d,
                        &format!(
                            "{} m ±{:.1} %",
                            num(r),
                            100.0 * RayEstimate::from_sums(s).total.relative_error()
                        ),
                    )
                },
            );
            let los = uwllf_montecarlo::LineOfSightEstimate { with_target, background };
            let lt = los.target_luminance();
            rows.push(Row {
                range_m: r,
                range_al: scene.water.range_al(r),
                monte_carlo: McValues {
                    e_rsum_lx: Estimate { mean: lt.mean * l2e, stderr: lt.stderr * l2e },
                    target_luminance_cd_m2: lt,
                    target_direct_luminance_cd_m2: with_target.target_direct,
                    path_luminance_cd_m2: los.path_luminance(),
                    single_scatter_path_luminance_cd_m2: with_target.path_single,
                    background_luminance_cd_m2: los.background_luminance(),
                    single_scatter_background_luminance_cd_m2: background.path_single,
                    contrast: los.contrast(),
                    largest_path_share: with_target.largest_share.max(background.largest_share),
                },
                models: models
                    .iter()
                    .map(|m| Ok(ModelValues::of(&m.evaluate_range(r)?)))
                    .collect::<anyhow::Result<Vec<_>>>()?,
            });
        }
        let detection = Detection::of(&rows, &models, &self.options)?;
        Ok(Checked { rows, models, detection })
    }
}

/// The ranges of `a` [m]: `--ranges-m`, `--ranges-al` in AL of the scenario's `c_ref`, or
/// 0.5 m to 1.2 × the design range in 8 points.
fn ranges(a: &ValidateArgs, scene: &Scene) -> Vec<f64> {
    match (&a.ranges_m, &a.ranges_al) {
        (Some(p), _) => p.0.clone(),
        (None, Some(al)) => al.0.iter().map(|&x| scene.water.range_m(x)).collect(),
        (None, None) => {
            let design_range = scene.target.range_m();
            (0..8).map(|i| 0.5 + (1.2 * design_range - 0.5) * f64::from(i) / 7.0).collect()
        }
    }
}

pub fn run(a: &ValidateArgs) -> anyhow::Result<ExitCode> {
    if a.suite {
        return super::suite::run(a);
    }
    let loaded = crate::scenario::load(a.scenario.as_deref())?;
    let scene = loaded.resolved.scene.clone();
    let options = loaded.resolved.options;
    let design_range = scene.target.range_m();
    let ranges = ranges(a, &scene);
    ensure!(!ranges.is_empty(), "--ranges-m gives no ranges");
    for &r in &ranges {
        ensure!(r.is_finite() && r > 0.0, "--ranges-m: every range must be positive and finite, got {r} m");
    }
    let samples = a.samples.unwrap_or(DEFAULT_SAMPLES);
    let check = Check {
        scene: &scene,
        options,
        ranges_m: &ranges,
        samples,
        range_samples: None,
        transport: &a.transport,
        geometry: &a.geometry,
    };
    // Checks the arguments before anything is written.
    ensure!(samples >= 2, "--samples must be at least 2 (a standard error needs two), got {samples}");
    ensure!(
        samples <= MAX_SAMPLES,
        "--samples {samples} is more than the limit of {MAX_SAMPLES} paths per range and run \
         (about an hour of tracing per range)"
    );
    settings(&a.transport)?;
    super::transport::estimator(&a.transport)?;
    surfaces(&a.geometry, &scene)?;
    let mut staging = Staging::begin(&a.output, "validate", a.force.force)?;
    let bar = Bar::new("validate", crate::progress::quiet());
    let start = Instant::now();
    let total = check.paths();
    let Checked { rows, models, detection } = check.run(&|done, note| bar.set(done, total, note))?;
    let wall = start.elapsed().as_secs_f64();
    bar.finish();

    let th = options.thresholds;
    let findings = findings(&rows);
    let summary = serde_json::json!({
        "provenance": super::provenance(&loaded),
        "readings": READINGS.iter().map(|r| r.name).collect::<Vec<_>>(),
        "samples_per_run": samples,
        "max_scatter": a.transport.max_scatter,
        "seed": a.transport.seed,
        "agreement": AGREEMENT,
        "wall_s": wall,
        "thresholds": { "energy_lx": th.energy_lx(), "contrast": th.contrast() },
        "detection_distance": detection,
        "findings": findings,
        "rows": rows,
    });
    staging.write("validation.json", (serde_json::to_string_pretty(&summary)? + "\n").as_bytes())?;
    staging.write("validation.csv", csv(&rows)?.as_bytes())?;
    let figures = figures(&rows, &models, design_range, th.contrast())?;
    for fig in &figures {
        staging.write(&format!("plots/{}.svg", fig.name), fig.svg.as_bytes())?;
        staging.write(&format!("plots/{}.png", fig.name), &fig.png)?;
    }
    let html = report(&loaded.resolved.name, &rows, &findings, &detection, &figures, samples, wall);
    staging.write("report.html", html.as_bytes())?;
    let written = staging.commit()?;

    let mut lines: Vec<(String, String)> = vec![
        ("scenario".into(), loaded.resolved.name.clone()),
        ("paths".into(), format!("{samples} per range and for the background, {wall:.1} s")),
    ];
    let dd = |v: Option<f64>| v.map_or("none".to_string(), |x| format!("{} m", num(x)));
    let mut text: Vec<String> =
        READINGS.iter().zip(&detection.models_m).map(|(r, d)| format!("{} {}", r.name, dd(*d))).collect();
    text.push(format!("Monte Carlo {}", detection.monte_carlo_text()));
    lines.push(("detection distance".into(), text.join(", ")));
    for f in &findings {
        lines.push((format!("{} {}", f.reading, f.quantity), f.text.clone()));
    }
    lines.push(("written".into(), written.display().to_string()));
    output::emit(&output::key_value_table(&lines), None)?;
    Ok(ExitCode::SUCCESS)
}

fn findings(rows: &[Row]) -> Vec<Finding> {
    let mut out = Vec::new();
    for (k, reading) in READINGS.iter().enumerate() {
        for q in &QUANTITIES {
            let mut f = Finding {
                reading: reading.name,
                quantity: q.name,
                holds_at_m: vec![],
                fails_at_m: vec![],
                undecided_at_m: vec![],
                ratio_min: None,
                ratio_max: None,
                text: String::new(),
            };
            for r in rows {
                let p = point(r, q, k);
                if p.model.is_none() || p.mc.is_none() {
                    continue;
                }
                if let Some(x) = p.ratio {
                    f.ratio_min = Some(f.ratio_min.map_or(x, |m: f64| m.min(x)));
                    f.ratio_max = Some(f.ratio_max.map_or(x, |m: f64| m.max(x)));
                }
                match p.verdict {
                    Verdict::Holds => f.holds_at_m.push(r.range_m),
                    Verdict::Fails => f.fails_at_m.push(r.range_m),
                    Verdict::Undecided => f.undecided_at_m.push(r.range_m),
                }
            }
            let list = |v: &[f64]| {
                if v.is_empty() {
                    "nowhere".to_string()
                } else {
                    format!("at {} m", v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", "))
                }
            };
            f.text = format!(
                "model / MC {} … {}; within {:.0} % {}; fails {}; undecided {}",
                f.ratio_min.map_or("–".into(), num),
                f.ratio_max.map_or("–".into(), num),
                100.0 * AGREEMENT,
                list(&f.holds_at_m),
                list(&f.fails_at_m),
                list(&f.undecided_at_m)
            );
            out.push(f);
        }
    }
    out
}

/// A number for a CSV cell: empty where it is not finite.
pub(crate) fn cell(x: f64) -> String {
    if x.is_finite() { format!("{x:e}") } else { String::new() }
}

fn csv(rows: &[Row]) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(vec![]);
    let mut header = vec!["range_m".to_string(), "range_al".to_string()];
    for q in &QUANTITIES {
        header.push(format!("mc_{}", q.key));
        header.push(format!("mc_{}_stderr", q.key));
    }
    header.push("mc_single_scatter_path_luminance_cd_m2".into());
    header.push("mc_single_scatter_background_luminance_cd_m2".into());
    header.push("mc_largest_path_share".into());
    for r in READINGS {
        for q in &QUANTITIES {
            header.push(format!("{}_{}", r.name, q.key));
        }
    }
    w.write_record(&header)?;
    for r in rows {
        let m = &r.monte_carlo;
        let mut rec = vec![cell(r.range_m), cell(r.range_al)];
        for q in &QUANTITIES {
            let e = (q.mc)(m);
            rec.push(e.map_or(String::new(), |e| cell(e.mean)));
            rec.push(e.map_or(String::new(), |e| cell(e.stderr)));
        }
        rec.push(cell(m.single_scatter_path_luminance_cd_m2.mean));
        rec.push(cell(m.single_scatter_background_luminance_cd_m2.mean));
        rec.push(cell(m.largest_path_share));
        for v in &r.models {
            for q in &QUANTITIES {
                rec.push(cell((q.model)(v).unwrap_or(f64::NAN)));
            }
        }
        w.write_record(&rec)?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// How reading `k` is drawn: the first a line, the second dashed, the rest with dots.
fn reading_kind(k: usize) -> SeriesKind {
    match k {
        0 => SeriesKind::Line,
        1 => SeriesKind::Dashed,
        _ => SeriesKind::LineAndPoints,
    }
}

fn figures(
    rows: &[Row],
    models: &[Model],
    design_range: f64,
    c_th: f64,
) -> anyhow::Result<Vec<crate::figures::Figure>> {
    let last = rows.iter().map(|r| r.range_m).fold(design_range, f64::max);
    let fine: Vec<f64> = (0..=200).map(|i| 0.2 + (last - 0.2) * f64::from(i) / 200.0).collect();
    let curves = models.iter().map(|m| Ok(m.curve(&fine)?)).collect::<anyhow::Result<Vec<_>>>()?;
    let xs: Vec<f64> = rows.iter().map(|r| r.range_m).collect();
    let mc_series = |label: &str, values: Vec<Estimate>| {
        line(label, xs.clone(), values.iter().map(|e| e.mean).collect(), 2, SeriesKind::ErrorBars)
            .with_errors(values.iter().map(|e| SIGMAS * e.stderr).collect())
    };
    // One quantity of every reading: the first a line, the second dashed, ...; colours from
    // `first_color` on (skipping the Monte Carlo points' colour 2).
    let model_curves = |p: &mut LinePlot, what: &str, first_color: usize, f: fn(&Evaluation) -> f64| {
        for (k, (evaluations, reading)) in curves.iter().zip(READINGS).enumerate() {
            let mut color = first_color + k;
            if color >= 2 && first_color < 2 {
                color += 1;
            }
            let label =
                if what.is_empty() { reading.name.to_string() } else { format!("{what}, {}", reading.name) };
            p.series.push(line(
                &label,
                fine.clone(),
                evaluations.iter().map(f).collect(),
                color,
                reading_kind(k),
            ));
        }
    };
    let mut out = Vec::new();

    let mut p = empty_line("Apparent contrast along the axis", "range [m]", "C");
    model_curves(&mut p, "model", 0, |e| e.contrast.unwrap_or(f64::NAN));
    let pts: Vec<(f64, Estimate)> =
        rows.iter().filter_map(|r| r.monte_carlo.contrast.map(|e| (r.range_m, e))).collect();
    p.series.push(
        line(
            "Monte Carlo (±2σ)",
            pts.iter().map(|x| x.0).collect(),
            pts.iter().map(|x| x.1.mean).collect(),
            2,
            SeriesKind::ErrorBars,
        )
        .with_errors(pts.iter().map(|x| SIGMAS * x.1.stderr).collect()),
    );
    p.hlines.push(RefLine::new(c_th, "C_th"));
    p.hlines.push(RefLine::new(-c_th, "−C_th"));
    // The window the Monte Carlo points need: the cone option's contrasts run to thousands
    // where its background vanishes, and would flatten everything else.
    let lo = pts.iter().map(|x| x.1.mean - SIGMAS * x.1.stderr).fold(-2.0 * c_th, f64::min);
    let hi = pts.iter().map(|x| x.1.mean + SIGMAS * x.1.stderr).fold(2.0 * c_th, f64::max);
    if lo.is_finite() && hi.is_finite() {
        let pad = 0.1 * (hi - lo);
        p.y_range = Some((lo - pad, hi + pad));
    }
    out.push(render_figure(
        "contrast",
        "C(r): the model's readings and Monte Carlo with 2σ bars (the window fits the Monte Carlo points)",
        Plot::Line(p),
    )?);

    let mut p = empty_line("Luminances along the axis", "range [m]", "cd/m²");
    p.y_log = true;
    model_curves(&mut p, "L_T", 0, |e| e.target_luminance.total());
    model_curves(&mut p, "background", 3, |e| e.background_luminance.total());
    p.series.push(mc_series(
        "L_T, Monte Carlo",
        rows.iter().map(|r| r.monte_carlo.target_luminance_cd_m2).collect(),
    ));
    let mut bg = mc_series(
        "background, Monte Carlo",
        rows.iter().map(|r| r.monte_carlo.background_luminance_cd_m2).collect(),
    );
    bg.style.color = 2 + READINGS.len() + 3;
    p.series.push(bg);
    out.push(render_figure(
        "luminance",
        "Target and background luminance: model curves, Monte Carlo with 2σ bars",
        Plot::Line(p),
    )?);

    let mut p = empty_line("Received illuminance E_Rsum", "range [m]", "lx");
    p.y_log = true;
    model_curves(&mut p, "", 0, Evaluation::e_rsum_lx);
    p.series.push(mc_series("Monte Carlo", rows.iter().map(|r| r.monte_carlo.e_rsum_lx).collect()));
    out.push(render_figure(
        "illuminance",
        "E_Rsum (Eq. 5) against the Monte Carlo target luminance × π τ (D/f)² / 4",
        Plot::Line(p),
    )?);
    Ok(out)
}

fn report(
    name: &str,
    rows: &[Row],
    findings: &[Finding],
    detection: &Detection,
    figures: &[crate::figures::Figure],
    samples: u64,
    wall: f64,
) -> String {
    let mut r = Report::new(&format!("uwllf validate: {name}"));
    let readings: Vec<String> = READINGS.iter().map(|x| format!("{} ({})", x.name, x.description)).collect();
    r.paragraph(&format!(
        "The analytic model (readings: {}; single-scattering backscatter of Eq. 6) against Monte Carlo \
         photon transport in the same water and geometry, {samples} paths per range and for the background \
         ({wall:.1} s). An approximation holds where the model is within {:.0} % of Monte Carlo; it fails \
         where it is off by more even allowing {SIGMAS} standard errors or the largest single path's share \
         of the value, whichever is larger. It is not said to hold where one path holds more than {:.0} % \
         of a run (a heavy tail: the standard errors are then uncertain themselves).",
        readings.join("; "),
        100.0 * AGREEMENT,
        100.0 * TAIL_SHARE
    ));
    let dd = |v: Option<f64>| v.map_or("none".to_string(), |x| format!("{} m", num(x)));
    r.heading("Detection distance");
    let mut kv: Vec<(String, String)> = READINGS
        .iter()
        .zip(&detection.models_m)
        .map(|(x, d)| (format!("model, {}", x.name), dd(*d)))
        .collect();
    kv.push((
        "Monte Carlo".into(),
        format!("{} with |C| ∓ 2σ; {}", detection.monte_carlo_text(), detection.monte_carlo_note),
    ));
    r.key_values(&kv);
    r.heading("Where the approximations hold");
    for f in findings {
        let kind = if f.fails_at_m.is_empty() { NoteKind::Info } else { NoteKind::Warning };
        r.note(&format!("{}, {}: {}", f.reading, f.quantity, f.text), kind);
    }
    for fig in figures {
        r.figure(&fig.svg, &fig.caption);
    }
    r.heading("Values");
    let pm = |e: Estimate| format!("{} ± {}", num(e.mean), num(e.stderr));
    let mut header: Vec<String> = vec!["r [m]".into(), "r [AL]".into(), "MC L_T".into()];
    header.extend(READINGS.iter().map(|x| format!("{} L_T", x.name)));
    header.push("MC background".into());
    header.extend(READINGS.iter().map(|x| format!("{} bg", x.name)));
    header.push("MC C".into());
    header.extend(READINGS.iter().map(|x| format!("{} C", x.name)));
    header.push("largest path".into());
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|x| {
            let m = &x.monte_carlo;
            let mut row = vec![num(x.range_m), num(x.range_al), pm(m.target_luminance_cd_m2)];
            row.extend(x.models.iter().map(|v| num(v.target_luminance_cd_m2)));
            row.push(pm(m.background_luminance_cd_m2));
            row.extend(x.models.iter().map(|v| num(v.background_luminance_cd_m2)));
            row.push(m.contrast.map_or("–".into(), pm));
            row.extend(x.models.iter().map(|v| v.contrast.map_or("–".into(), num)));
            row.push(format!("{:.1} %", 100.0 * m.largest_path_share));
            row
        })
        .collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    r.table(&header, &body);
    r.to_html()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts_allow_for_the_monte_carlo_error() {
        let e = |mean, stderr| Estimate { mean, stderr };
        assert_eq!(compare(1.05, e(1.0, 0.01), 0.0).1, Verdict::Holds);
        assert_eq!(compare(2.0, e(1.0, 0.01), 0.0).1, Verdict::Fails);
        // 30 % off but the Monte Carlo value is only known to 20 %: cannot tell.
        assert_eq!(compare(1.3, e(1.0, 0.2), 0.0).1, Verdict::Undecided);
        assert_eq!(compare(0.0, e(0.0, 0.0), 0.0).1, Verdict::Holds);
        assert_eq!(compare(1.0, e(0.0, 0.0), 0.0), (None, Verdict::Fails));
        // A heavy tail: within 10 % is not good enough to hold, a factor 4 still fails.
        assert_eq!(compare(1.05, e(1.0, 0.01), 0.3).1, Verdict::Undecided);
        assert_eq!(compare(4.0, e(1.0, 0.05), 0.3).1, Verdict::Fails);
        assert_eq!(compare(1.3, e(1.0, 0.01), 0.3).1, Verdict::Undecided);
        // Equal means, but the Monte Carlo value is known to ±100 %: cannot tell.
        assert_eq!(compare(0.07, e(0.068, 0.067), 0.03).1, Verdict::Undecided);
        // One path holding nearly all of a value with a huge error: nothing can be said.
        assert_eq!(compare(8.0, e(331.0, 320.0), 0.97).1, Verdict::Undecided);
        // A contrast of the wrong sign, known well, fails.
        assert_eq!(compare(0.5, e(-0.7, 0.05), 0.05).1, Verdict::Fails);
    }
}
