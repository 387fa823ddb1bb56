//! The check of the analytic model against Monte Carlo transport along the range (issue:
//! Monte Carlo, "the check on the model"), as `uwllf validate` and the suite run it. For every
//! reading of the model in [`READINGS`] (Duntley's beam spread with both spread options of
//! docs/model.md §4, and the multiple-scattering model of docs/multiple-scattering.md) it sets
//! the model's `E_Rsum`, `L_T`, `L(0, r0)`, the background `L(0, r2)` and `C` (Eq. 1–7)
//! against the Monte Carlo values with standard errors ([`Check::run`]), and the detection
//! distance each implies (docs/model.md §7); [`point`] states where each reading holds (within
//! [`AGREEMENT`]) and where it fails ([`Verdict`]).

use std::ops::ControlFlow;

use serde::ser::SerializeMap;
use serde::{Deserialize, Serialize};
use uwllf_model::{Evaluation, Model, ModelOptions, Scattering, Spread};
use uwllf_montecarlo::Estimate;
use uwllf_montecarlo::McScene;
use uwllf_montecarlo::ghost::ghosts_of;
use uwllf_montecarlo::line_of_sight::{BACKGROUND_STREAM, BackgroundRun, RayEstimate};
use uwllf_montecarlo::region::round_stream;
use uwllf_optics::{Scene, UnitVec3};
use uwllf_report::num;

use crate::error::{Error, Result};
use crate::geometry::GeometryOptions;
use crate::transport::{TransportOptions, mc_scene};

/// An approximation "holds" where the model is within this fraction of Monte Carlo.
pub const AGREEMENT: f64 = 0.10;
/// Standard errors a Monte Carlo value may be off when deciding that the model fails.
pub const SIGMAS: f64 = 2.0;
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
pub struct Reading {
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
pub const READINGS: &[Reading] = &[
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
    pub fn model(&self, scene: &Scene, base: ModelOptions) -> Result<Model> {
        Model::new(scene.clone(), (self.options)(base))
            .map_err(|e| Error::model(format!("the model, {}", self.name), e))
    }
}

/// The model's values at one range under one reading.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct ModelValues {
    /// `E_Rsum` [lx] (Eq. 5).
    #[serde(deserialize_with = "nan_if_null")]
    pub e_rsum_lx: f64,
    /// `L_T` [cd/m²].
    #[serde(deserialize_with = "nan_if_null")]
    pub target_luminance_cd_m2: f64,
    /// `L(0, r0)` [cd/m²] (Eq. 6).
    #[serde(deserialize_with = "nan_if_null")]
    pub path_luminance_cd_m2: f64,
    /// The background `L(0, r2)` [cd/m²].
    #[serde(deserialize_with = "nan_if_null")]
    pub background_luminance_cd_m2: f64,
    /// `C` (Eq. 7), where the background is not black.
    pub contrast: Option<f64>,
}

/// A number JSON wrote as `null` (JSON has no NaN or infinity) read back as NaN: what is not
/// finite stays not finite, and [`point`] and [`cell`] treat every such value alike.
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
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
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct McValues {
    /// `E_Rsum` [lx]: the target luminance × the camera's luminance-to-illuminance factor.
    pub e_rsum_lx: Estimate,
    /// `L_T` [cd/m²]: with the board less the background.
    pub target_luminance_cd_m2: Estimate,
    /// The light the board sends straight back [cd/m²].
    pub target_direct_luminance_cd_m2: Estimate,
    /// `L(0, r0)` [cd/m²]: the water in front of the board.
    pub path_luminance_cd_m2: Estimate,
    /// Its single-scattering part [cd/m²].
    pub single_scatter_path_luminance_cd_m2: Estimate,
    /// The background `L(0, r2)` [cd/m²].
    pub background_luminance_cd_m2: Estimate,
    /// Its single-scattering part [cd/m²].
    pub single_scatter_background_luminance_cd_m2: Estimate,
    /// `C`, where the background is not black.
    pub contrast: Option<Estimate>,
    /// The largest single path's (or photon's) share of a run's total, the worse of the two
    /// runs: above [`TAIL_SHARE`] the estimate is dominated by a few paths.
    pub largest_path_share: f64,
    /// Paths of the run with the board (0 in a run recorded before they were kept).
    #[serde(default)]
    pub paths: u64,
    /// Paths of the background's run.
    #[serde(default)]
    pub background_paths: u64,
}

/// One range of the check.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Row {
    /// The target's range [m].
    pub range_m: f64,
    /// The same in AL of the scenario's `c_ref`.
    pub range_al: f64,
    /// Monte Carlo's values.
    pub monte_carlo: McValues,
    /// One value set a reading, in the order of [`READINGS`]; written as a map by name.
    #[serde(rename = "model", serialize_with = "by_reading", deserialize_with = "from_readings")]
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
pub struct Quantity {
    /// The name in reports.
    pub name: &'static str,
    /// The key in columns (`mc_<key>`, `<reading>_<key>`).
    pub key: &'static str,
    /// The model's value.
    pub model: fn(&ModelValues) -> Option<f64>,
    /// Monte Carlo's value.
    pub mc: fn(&McValues) -> Option<Estimate>,
}

/// The quantities compared, in order.
pub const QUANTITIES: [Quantity; 5] = [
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
pub enum Verdict {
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
pub struct Point {
    /// The model's value (finite).
    pub model: Option<f64>,
    /// Monte Carlo's value.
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
pub fn point(row: &Row, q: &Quantity, k: usize) -> Point {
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

/// How a sampled detection distance moves the Monte Carlo values (for bounds): `|C|` and `E`
/// by that many standard errors each.
#[derive(Debug, Clone, Copy, Default)]
pub struct Shift {
    /// Standard errors `|C|` moves by.
    pub contrast: f64,
    /// Standard errors `E` moves by.
    pub energy: f64,
}

/// One sampled range of a Monte Carlo curve, as its detection distance reads it.
#[derive(Debug, Clone, Copy)]
pub struct CurveSample {
    /// The range [m].
    pub range_m: f64,
    /// The apparent contrast `C`.
    pub contrast: Option<Estimate>,
    /// The received illuminance `E_Rsum` [lx] and its standard error.
    pub e_lx: Estimate,
}

impl Row {
    /// The row as its detection distance reads it.
    pub fn sample(&self) -> CurveSample {
        CurveSample {
            range_m: self.range_m,
            contrast: self.monte_carlo.contrast,
            e_lx: self.monte_carlo.e_rsum_lx,
        }
    }
}

/// The detection distance of a sampled curve (docs/model.md §7), the last range where `E ≥ E_th` and
/// `|C| ≥ C_th`, refined towards the next, undetectable range by linear interpolation of the
/// logarithm of the margin, `ln min(|C| / C_th, E / E_th)`: far out both fall about
/// exponentially with range, so this follows the curve between samples an AL or two apart,
/// where interpolating the margin itself puts the crossing several per cent too far
/// (docs/multiple-scattering.md §6). `shift` moves `|C|` and `E` by so many standard errors (for
/// bounds).
pub fn sampled_dd(points: &[CurveSample], e_th: f64, c_th: f64, shift: Shift) -> Option<f64> {
    let margins: Vec<(f64, Option<f64>)> =
        points.iter().map(|r| (r.range_m, margin(r, e_th, c_th, shift))).collect();
    uwllf_lab::curve::detection_distance(&margins)
}

/// How far the values at `r` are above both thresholds: the logarithm of the smaller ratio
/// (negative: undetectable; −∞ where `|C|` or `E`, moved by `shift`, is not positive).
fn margin(r: &CurveSample, e_th: f64, c_th: f64, shift: Shift) -> Option<f64> {
    let c = r.contrast?;
    let e = r.e_lx;
    let ratio =
        ((c.mean.abs() + shift.contrast * c.stderr) / c_th).min((e.mean + shift.energy * e.stderr) / e_th);
    Some(if ratio > 0.0 { ratio.ln() } else { f64::NEG_INFINITY })
}

/// The detection distance of a Monte Carlo curve sampled at ranges (sorted), with the
/// interval that moving `|C|` by ∓[`SIGMAS`] standard errors gives.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SampledDetection {
    /// Monte Carlo's detection distance [m].
    pub monte_carlo_m: Option<f64>,
    /// Its lower end, `|C|` less [`SIGMAS`] standard errors [m].
    pub monte_carlo_low_m: Option<f64>,
    /// Its upper end, `|C|` plus [`SIGMAS`] standard errors [m].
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
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Detection {
    /// Each reading's, in the order of [`READINGS`] (by name in JSON).
    #[serde(serialize_with = "dd_by_reading", deserialize_with = "from_readings")]
    pub models_m: Vec<Option<f64>>,
    /// Monte Carlo's detection distance [m].
    pub monte_carlo_m: Option<f64>,
    /// Its lower end, `|C|` less [`SIGMAS`] standard errors [m].
    pub monte_carlo_low_m: Option<f64>,
    /// Its upper end, `|C|` plus [`SIGMAS`] standard errors [m].
    pub monte_carlo_high_m: Option<f64>,
    /// Monte Carlo's target is still detectable at the last sampled range: its detection
    /// distance is at least [`Detection::last_range_m`], not the number above.
    pub beyond_last_range: bool,
    /// The last sampled range [m].
    pub last_range_m: f64,
    /// How Monte Carlo's detection distance was read, in words.
    pub monte_carlo_note: String,
}

/// A map by reading name ([`by_reading`], [`dd_by_reading`]) read back in the order of
/// [`READINGS`]; every reading must be there.
fn from_readings<'de, D: serde::Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Vec<T>, D::Error> {
    let mut by_name: std::collections::BTreeMap<String, T> = Deserialize::deserialize(d)?;
    READINGS
        .iter()
        .map(|r| by_name.remove(r.name).ok_or_else(|| serde::de::Error::missing_field(r.name)))
        .collect()
}

fn dd_by_reading<S: serde::Serializer>(values: &[Option<f64>], s: S) -> Result<S::Ok, S::Error> {
    let mut m = s.serialize_map(Some(values.len()))?;
    for (r, v) in READINGS.iter().zip(values) {
        m.serialize_entry(r.name, v)?;
    }
    m.end()
}

impl Detection {
    fn of(rows: &[Row], models: &[Model], options: &ModelOptions) -> Result<Self> {
        let th = options.thresholds;
        let (e_th, c_th) = (th.energy_lx(), th.contrast());
        let models_m = models
            .iter()
            .map(|m| {
                Ok(m.detect().map_err(|e| Error::model("the detection distance", e))?.detection_distance_m)
            })
            .collect::<Result<Vec<_>>>()?;
        let last = rows.last().ok_or_else(|| Error::InvalidOption("no ranges".into()))?;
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
                "interpolated in the logarithm of the margin between the {} sampled ranges; low/high: |C| moved by ∓{SIGMAS} standard errors",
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

/// A check run to a precision instead of a fixed count: each run begins with its `samples`
/// and goes on, in rounds of fresh streams, until its relative standard errors are at most
/// `relative` or it has traced `max_samples` paths (docs/multiple-scattering.md §6). A
/// range's run is held to it for the target's luminance (and the apparent luminance where the
/// background's run notes no blocked light: the combined estimator), the background's for the
/// background; a range more than 1 AL past the first range where
/// Monte Carlo's target is undetectable beyond doubt (by two standard errors) keeps its first
/// round, as the accuracy goals end there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Precision {
    /// The relative standard error a run is taken to.
    pub relative: f64,
    /// The most paths a run traces.
    pub max_samples: u64,
}

/// `--max-samples` when not given, in units of `--samples`.
pub const MAX_SAMPLES_FACTOR: u64 = 8;

impl Precision {
    /// Runs taken to the relative standard error `relative` from `samples` paths, with at
    /// most `max_samples` paths (default [`MAX_SAMPLES_FACTOR`] × `samples`): what
    /// `--target-error` and `--max-samples` ask for, on the command line and in Python.
    pub fn to_target(relative: f64, max_samples: Option<u64>, samples: u64) -> Precision {
        Precision { relative, max_samples: max_samples.unwrap_or(samples.saturating_mul(MAX_SAMPLES_FACTOR)) }
    }

    /// The paths to add to a run of `have` paths at relative error `error` to bring it to
    /// `self.relative` (a tenth more than the error's `1/√n` predicts, so at least a tenth of
    /// the run), or `None` when it is there or at the cap.
    fn more(&self, have: u64, error: f64) -> Option<u64> {
        if error.is_nan() || error <= self.relative || have >= self.max_samples {
            return None;
        }
        let need = have as f64 * ((error / self.relative).powi(2) * 1.1 - 1.0);
        Some((need.ceil() as u64).clamp(1, self.max_samples - have))
    }

    /// A relative error in (0, 1) and a cap of at least 2 paths and at most [`MAX_SAMPLES`].
    pub fn check(&self) -> Result<()> {
        if !(self.relative > 0.0 && self.relative < 1.0) {
            return Err(Error::InvalidOption(format!(
                "--target-error must be a fraction between 0 and 1 (0.03 is 3 %), got {}",
                self.relative
            )));
        }
        crate::paths::check_paths("--max-samples", "per range and run", self.max_samples, MAX_SAMPLES)
    }
}

/// Whether Monte Carlo's target is undetectable beyond doubt on `los`: its `E_Rsum` and `|C|`,
/// each two standard errors up, below the energy or the contrast threshold.
fn undetectable(los: &uwllf_montecarlo::LineOfSightEstimate, l2e: f64, t: uwllf_model::Thresholds) -> bool {
    let lt = los.target_luminance();
    let energy_low = (lt.mean + SIGMAS * lt.stderr) * l2e < t.energy_lx();
    let contrast_low = los.contrast().is_some_and(|c| c.mean.abs() + SIGMAS * c.stderr < t.contrast());
    energy_low || contrast_low
}

/// One check of the readings against Monte Carlo on one scene.
pub struct Check<'a> {
    /// The scene (the target at its design range).
    pub scene: &'a Scene,
    /// The scenario's model options (each reading changes some).
    pub options: ModelOptions,
    /// The target's ranges [m].
    pub ranges_m: &'a [f64],
    /// Paths of the background run, and of each range's run unless `range_samples` says.
    pub samples: u64,
    /// Paths of each range's run with the board, one a range (`None`: `samples` each).
    pub range_samples: Option<&'a [u64]>,
    /// Runs extended to a precision (`None`: the counts above).
    pub precision: Option<Precision>,
    /// Which ranges' runs the precision takes on, one flag a range (`None`: every range); the
    /// background's run always (`design --verify` takes the design range alone to it, the
    /// ranges that bracket the detection distance keep their counts).
    pub precise_ranges: Option<&'a [bool]>,
    /// The Monte Carlo transport.
    pub transport: &'a TransportOptions,
    /// The board and the pool.
    pub geometry: &'a GeometryOptions,
}

/// What a check found.
pub struct Checked {
    /// One row a range.
    pub rows: Vec<Row>,
    /// One model a reading, in the order of [`READINGS`].
    pub models: Vec<Model>,
    /// The detection distances.
    pub detection: Detection,
}

impl Check<'_> {
    /// Paths the check traces (what its progress counts to); to a precision, the most it may.
    pub fn paths(&self) -> u64 {
        let per_run = |n: u64| self.transport.paths_per_run(n);
        let run = |n: u64, precise: bool| {
            per_run(self.precision.filter(|_| precise).map_or(n, |p| p.max_samples.max(n)))
        };
        // The background's passes over its paths, one per so many ranges' ghosts.
        let backgrounds =
            self.transport.estimator().map_or(1, |e| BackgroundRun::passes_for(e, self.ranges_m.len()));
        backgrounds * run(self.samples, true)
            + (0..self.ranges_m.len()).map(|k| run(self.samples_at(k), self.precise_at(k))).sum::<u64>()
    }

    /// Whether range `k`'s run is taken to the precision.
    fn precise_at(&self, k: usize) -> bool {
        self.precise_ranges.is_none_or(|p| p.get(k).copied().unwrap_or(false))
    }

    /// Paths of range `k`'s run with the board.
    fn samples_at(&self, k: usize) -> u64 {
        self.range_samples.and_then(|s| s.get(k).copied()).unwrap_or(self.samples)
    }

    /// Runs the check; `progress(done, note)` counts the paths traced so far.
    pub fn run(&self, progress: &(dyn Fn(u64, &str) + Sync)) -> Result<Checked> {
        self.run_until(progress, &|| false)
    }

    /// [`Check::run`] that ends with [`Error::Cancelled`] after the round of paths in which
    /// `cancelled()` turns true (the Python module's Ctrl-C).
    pub fn run_until(
        &self,
        progress: &(dyn Fn(u64, &str) + Sync),
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<Checked> {
        let scene = self.scene;
        let go_on = || if cancelled() { ControlFlow::Break(()) } else { ControlFlow::Continue(()) };
        let bad = |m: String| Err(Error::InvalidOption(m));
        if self.ranges_m.is_empty() {
            return bad("no ranges to check".into());
        }
        for &r in self.ranges_m {
            if !(r.is_finite() && r > 0.0) {
                return bad(format!("every range must be positive and finite, got {r} m"));
            }
        }
        if let Some(s) = self.range_samples {
            if s.len() != self.ranges_m.len() {
                return bad(format!(
                    "one path count a range is needed, got {} for {} ranges",
                    s.len(),
                    self.ranges_m.len()
                ));
            }
        }
        for n in std::iter::once(self.samples).chain((0..self.ranges_m.len()).map(|k| self.samples_at(k))) {
            crate::paths::check_paths("--samples", "per range and run", n, MAX_SAMPLES)?;
        }
        if let Some(p) = self.precision {
            p.check()?;
        }
        let trace = self.transport.settings()?;
        // The models know the pool the transport runs in (its walls under `multiple`).
        let (_, pool) = self.geometry.surfaces(scene)?;
        let options = ModelOptions { pool, ..self.options };
        let models = READINGS.iter().map(|r| r.model(scene, options)).collect::<Result<Vec<_>>>()?;
        let per_run = |n: u64| self.transport.paths_per_run(n);

        // The background has no target: one run serves every range, and notes what the board
        // at each range would block of it (uwllf_montecarlo::ghost), up to MAX_GHOSTS ranges a
        // run; more ranges run the same paths again for the next boards.
        let open = mc_scene(scene, None, pool)?;
        let estimator = self.transport.estimator()?;
        let seed = self.transport.seed;
        let mut at_ranges = Vec::with_capacity(self.ranges_m.len());
        for &r in self.ranges_m {
            let mut at = scene.clone();
            at.target =
                at.target.at_range(r).map_err(|e| Error::model(format!("the target at {} m", num(r)), e))?;
            let (board, pool) = self.geometry.surfaces(&at)?;
            let mc = mc_scene(&at, Some(board), pool)?;
            at_ranges.push(mc);
        }
        let ghosts = ghosts_of(&at_ranges);
        // Paths traced so far, what the progress counts.
        let mut traced = 0;
        let background_run = |samples: u64, stream: u64, traced: u64, round: u64| {
            BackgroundRun::run_until(
                &open,
                trace,
                estimator,
                UnitVec3::Z,
                &ghosts,
                samples,
                seed,
                stream,
                |d, _, s| {
                    let error = 100.0 * RayEstimate::from_sums(s).total.relative_error();
                    let note = if round == 0 {
                        format!("background ±{error:.1} %")
                    } else {
                        format!("background ±{error:.1} %, round {round}")
                    };
                    progress(traced + d, &note);
                    go_on()
                },
            )
            .map_err(|_| Error::Cancelled)
        };
        let mut background = background_run(self.samples, BACKGROUND_STREAM, traced, 0)?;
        traced += per_run(self.samples) * background.passes();
        if let Some(p) = self.precision {
            for round in 1.. {
                let estimate = background.estimate;
                let Some(more) = p.more(estimate.samples, estimate.total.relative_error()) else { break };
                let next = background_run(more, round_stream(BACKGROUND_STREAM, round), traced, round)?;
                traced += per_run(more) * next.passes();
                background = background.merged(&next);
            }
        }
        // A run extended in fresh streams until `error` of it meets the precision.
        let extend = |mut run: RayEstimate,
                      mc: &McScene,
                      stream: u64,
                      what: &str,
                      traced: &mut u64,
                      error: &dyn Fn(&RayEstimate) -> f64|
         -> Result<RayEstimate> {
            let Some(p) = self.precision else { return Ok(run) };
            for round in 1.. {
                let Some(more) = p.more(run.samples, error(&run)) else { break };
                let base = *traced;
                let next = estimator
                    .estimate_until(
                        mc,
                        trace,
                        UnitVec3::Z,
                        more,
                        seed,
                        round_stream(stream, round),
                        |d, _, _| {
                            progress(
                                base + d,
                                &format!("{what} ±{:.1} %, round {round}", 100.0 * error(&run)),
                            );
                            go_on()
                        },
                    )
                    .map_err(|_| Error::Cancelled)?;
                *traced += per_run(more);
                run = run.merged(&next);
            }
            Ok(run)
        };
        let thresholds = self.options.thresholds;
        // Where Monte Carlo's target is first undetectable beyond doubt [AL]: runs past it by
        // more than 1 AL keep their first round.
        let mut undetectable_from_al: Option<f64> = None;
        let l2e = scene.camera.luminance_to_illuminance();
        let mut rows = Vec::with_capacity(self.ranges_m.len());
        for (k, (&r, mc)) in self.ranges_m.iter().zip(&at_ranges).enumerate() {
            let (background, blocked) = (background.estimate, background.blocked(k));
            let done = traced;
            let with_target = estimator
                .estimate_until(mc, trace, UnitVec3::Z, self.samples_at(k), seed, 2 * k as u64, |d, _, s| {
                    progress(
                        done + d,
                        &format!(
                            "{} m ±{:.1} %",
                            num(r),
                            100.0 * RayEstimate::from_sums(s).total.relative_error()
                        ),
                    );
                    go_on()
                })
                .map_err(|_| Error::Cancelled)?;
            traced += per_run(with_target.samples);
            let range_al = scene.water.range_al(r);
            let past_goals = undetectable_from_al.is_some_and(|from| range_al > from + 1.0);
            let with_target = if past_goals || !self.precise_at(k) {
                with_target
            } else {
                let what = format!("{} m", num(r));
                // With the blocked light from the background's paths, the path and the contrast
                // take this run's target only; without it, the apparent luminance too.
                extend(with_target, mc, 2 * k as u64, &what, &mut traced, &|r| {
                    if blocked.is_some() {
                        r.target.relative_error()
                    } else {
                        r.target.relative_error().max(r.total.relative_error())
                    }
                })?
            };
            let los = uwllf_montecarlo::LineOfSightEstimate { with_target, background, blocked };
            if undetectable_from_al.is_none() && undetectable(&los, l2e, thresholds) {
                undetectable_from_al = Some(range_al);
            }
            let lt = los.target_luminance();
            rows.push(Row {
                range_m: r,
                range_al,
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
                    paths: with_target.samples,
                    background_paths: background.samples,
                },
                models: models
                    .iter()
                    .map(|m| {
                        Ok(ModelValues::of(
                            &m.evaluate_range(r)
                                .map_err(|e| Error::model(format!("the model at {} m", num(r)), e))?,
                        ))
                    })
                    .collect::<Result<Vec<_>>>()?,
            });
        }
        let detection = Detection::of(&rows, &models, &self.options)?;
        Ok(Checked { rows, models, detection })
    }
}

/// A number for a CSV cell: empty where it is not finite.
pub fn cell(x: f64) -> String {
    if x.is_finite() { format!("{x:e}") } else { String::new() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sampled_detection_distance_follows_an_exponential_curve_between_samples() {
        // X-Val: C = 4 e^{−1.5 r} crosses C_th = 0.1 at r = ln(40) / 1.5 = 2.4593 m; sampled
        // 1 m apart, as the suite samples in AL. E stays far above its threshold.
        let exact = 40f64.ln() / 1.5;
        let points: Vec<CurveSample> = (1..=5)
            .map(|r| {
                let r = f64::from(r);
                CurveSample {
                    range_m: r,
                    contrast: Some(Estimate { mean: 4.0 * (-1.5 * r).exp(), stderr: 0.0 }),
                    e_lx: Estimate { mean: 1.0, stderr: 0.0 },
                }
            })
            .collect();
        let dd = sampled_dd(&points, 1e-3, 0.1, Shift::default()).unwrap();
        assert!((dd - exact).abs() < 1e-12, "{dd} vs {exact}");
        // Interpolating the margin itself would have put it at 2.64 m, 7 % too far.
        let (c2, c3) = (4.0 * (-3.0f64).exp(), 4.0 * (-4.5f64).exp());
        let linear = 2.0 + (c2 / 0.1 - 1.0) / (c2 / 0.1 - c3 / 0.1);
        assert!(linear / exact - 1.0 > 0.07, "{linear}");
        // A contrast moved below zero by its error is undetectable; the crossing stays at the
        // last detectable sample.
        let mut low = points.clone();
        low[2].contrast = Some(Estimate { mean: 0.05, stderr: 0.1 });
        let shifted = sampled_dd(&low, 1e-3, 0.1, Shift { contrast: -2.0, energy: 0.0 }).unwrap();
        assert_eq!(shifted, 2.0);
    }

    #[test]
    fn a_run_to_a_precision_asks_for_what_its_error_predicts_up_to_the_cap() {
        let p = Precision { relative: 0.03, max_samples: 1_000_000 };
        // 6 % at 100 000 paths: four times the paths, a tenth more, less those traced.
        assert!(p.more(100_000, 0.06).is_some_and(|m| m.abs_diff(340_000) <= 1));
        // Nearly there: a tenth of the run more and a little.
        assert!(p.more(100_000, 0.0301).is_some_and(|m| m.abs_diff(10_735) <= 1));
        assert_eq!(p.more(100_000, 0.03), None);
        assert_eq!(p.more(100_000, f64::NAN), None);
        // The cap bounds the last round, and a run at the cap stops.
        assert_eq!(p.more(900_000, 0.5), Some(100_000));
        assert_eq!(p.more(1_000_000, 0.5), None);
        assert!(p.check().is_ok());
        for bad in [
            Precision { relative: 0.0, ..p },
            Precision { relative: 1.5, ..p },
            Precision { max_samples: 1, ..p },
        ] {
            assert!(matches!(bad.check(), Err(Error::InvalidOption(_))), "{bad:?}");
        }
    }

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
