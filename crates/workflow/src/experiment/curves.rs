//! The experiment's curves (`uwllf experiment curves`): the plan's contrast `C` (Eq. 7) and received illuminance
//! `E_Rsum` (Eq. 5) along the axis at every (distance, intensity, divergence), without
//! images, and each configuration's detection distance, depth of field and negative-contrast
//! zone (docs/model.md §7, §9 "Curves without images").
//!
//! Two engines make the same files: the analytic model (either scattering model), and
//! line-of-sight Monte Carlo, the transport `uwllf validate` checks the model with. The Monte
//! Carlo spends its paths by the physics: light is linear in the lamps' intensity, so every
//! intensity fraction of one (distance, divergence) is one transport solution scaled (`L_T`,
//! `L(0, r0)` and the background by the fraction; `C` does not change, `E` scales), and the
//! background, which has no board, is one run for every distance of a divergence. Each point
//! is run until `C` is known to `--target-se` (or `--target-se-abs` where `|C|` is small), in
//! rounds, each round a fresh stream of the point's own key: the result is deterministic and
//! a divergence's solution does not depend on what else the plan holds. The run directory is
//! resumable by divergence.

use std::collections::HashMap;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use uwllf_lab::curve::{CurvePoint, analyse};
use uwllf_montecarlo::estimate::{BATCH, mix};
use uwllf_montecarlo::ghost::{Blocked, ghosts_of};
use uwllf_montecarlo::line_of_sight::{BACKGROUND_STREAM, BackgroundRun, Estimator};
use uwllf_montecarlo::{Estimate, LineOfSightEstimate, RayEstimate, TraceSettings};
use uwllf_optics::{Scene, UnitVec3};
use uwllf_render::experiment::{Plan, configured_scene, shares_intensity};
use uwllf_report::num;
use uwllf_scenario::Loaded;

use super::{Engine, model_for, plan_record, scenario_record};
use crate::check::{CurveSample, SampledDetection};
use crate::error::{Error, Result, chain};
use crate::geometry::GeometryOptions;
use crate::observer::Observer;
use crate::paths::check_paths;
use crate::table::csv_text;
use crate::transport::{MAX_LINE_PATHS, TransportOptions, mc_scene};

/// The run's table of points.
pub const CSV: &str = "curves.csv";
/// The run's record: the summary, every point and the transport solutions (to resume from).
pub const JSON: &str = "curves.json";
/// The command's name, in the run directory's marker and options.
pub const COMMAND: &str = "experiment curves";

/// Paths of a point's first round (and of the background's): enough for a first standard
/// error to plan the next round by.
const PILOT_PATHS: u64 = 32_768;
/// A round extends a run at most this many times over (a first error is itself uncertain).
const MAX_GROWTH: f64 = 4.0;
/// ... and at least this many times, so that rounds do not crawl.
const MIN_GROWTH: f64 = 1.5;
/// The share of the allowed variance of `C` that the background's error may take.
const BACKGROUND_VARIANCE_SHARE: f64 = 0.5;
/// The most paths a run may take: the line-of-sight cap of `uwllf montecarlo`.
pub const MAX_PATHS: u64 = MAX_LINE_PATHS;

/// How hard the Monte Carlo works on each point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Effort {
    /// This many paths each run.
    Fixed(u64),
    /// Until `σ_C ≤ max(relative |C|, absolute)`, each run at most `max_paths`.
    Target {
        /// The standard error of `C` asked for, as a fraction of `|C|`.
        relative: f64,
        /// The standard error of `C` that suffices where `|C|` is small.
        absolute: f64,
        /// The most paths a run may take.
        max_paths: u64,
    },
}

/// How a front names the effort's arguments in messages.
#[derive(Debug, Clone, Copy)]
pub struct EffortNames {
    /// The fixed paths a run.
    pub samples: &'static str,
    /// The relative standard error asked for.
    pub target_se: &'static str,
    /// The absolute standard error that suffices.
    pub target_se_abs: &'static str,
    /// The most paths a run.
    pub max_paths: &'static str,
}

impl EffortNames {
    /// The command line's flags.
    pub const FLAGS: EffortNames = EffortNames {
        samples: "--samples",
        target_se: "--target-se",
        target_se_abs: "--target-se-abs",
        max_paths: "--max-paths",
    };
    /// The Python module's keywords.
    pub const KEYWORDS: EffortNames = EffortNames {
        samples: "samples",
        target_se: "target_se",
        target_se_abs: "target_se_abs",
        max_paths: "max_paths",
    };
}

impl Effort {
    /// `samples` paths each run where given (`--samples`), else each point run to the
    /// standard error `max(target_se · |C|, target_se_abs)` (`--target-se`, `--target-se-abs`)
    /// with at most `max_paths` paths a run (`--max-paths`); checked, the messages naming the
    /// flags.
    pub fn new(samples: Option<u64>, target_se: f64, target_se_abs: f64, max_paths: u64) -> Result<Self> {
        Effort::named(&EffortNames::FLAGS, samples, target_se, target_se_abs, max_paths)
    }

    /// [`Effort::new`], the messages naming the arguments as `names` does.
    pub fn named(
        names: &EffortNames,
        samples: Option<u64>,
        target_se: f64,
        target_se_abs: f64,
        max_paths: u64,
    ) -> Result<Self> {
        let bad = |m: String| Err(Error::InvalidOption(m));
        if let Some(s) = samples {
            check_paths(names.samples, "a run", s, MAX_PATHS)?;
            return Ok(Effort::Fixed(s));
        }
        if !(target_se.is_finite() && target_se > 0.0) {
            return bad(format!("{} must be a positive fraction of |C|, got {target_se}", names.target_se));
        }
        if !(target_se_abs.is_finite() && target_se_abs >= 0.0) {
            return bad(format!(
                "{} must be a non-negative standard error of C, got {target_se_abs}",
                names.target_se_abs
            ));
        }
        if !(PILOT_PATHS..=MAX_PATHS).contains(&max_paths) {
            return bad(format!(
                "{} must lie in {PILOT_PATHS} … {MAX_PATHS} paths a run, got {max_paths}",
                names.max_paths
            ));
        }
        Ok(Effort::Target { relative: target_se, absolute: target_se_abs, max_paths })
    }

    /// The standard error of `C` that suffices at `c`.
    fn tolerance(&self, c: f64) -> Option<f64> {
        match *self {
            Effort::Fixed(_) => None,
            Effort::Target { relative, absolute, .. } => Some((relative * c.abs()).max(absolute)),
        }
    }

    /// The options as typed, for the run directory's record.
    fn options(&self) -> Vec<(&'static str, String)> {
        match *self {
            Effort::Fixed(s) => vec![("--samples", s.to_string())],
            Effort::Target { relative, absolute, max_paths } => vec![
                ("--target-se", relative.to_string()),
                ("--target-se-abs", absolute.to_string()),
                ("--max-paths", max_paths.to_string()),
            ],
        }
    }
}

/// One divergence's transport: the background and each distance's run with the board, at
/// the intensity `fraction` of the lamps (1 where every lamp scales; see [`shares_intensity`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Solution {
    divergence_deg: f64,
    fraction: f64,
    background: RayEstimate,
    targets: Vec<TargetRun>,
}

/// The run with the board at one distance.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct TargetRun {
    distance_m: f64,
    run: RayEstimate,
    /// What the board blocks of the background, from the background's paths (absent in a
    /// `curves.json` of a version before it, and under the combined estimator).
    #[serde(default)]
    blocked: Option<Blocked>,
}

/// One point of the curves: a row of curves.csv (and of curves.json's `points`, which
/// `experiment compare` reads back).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PointRow {
    /// The version of uwllf that wrote the row.
    #[serde(skip_deserializing)]
    pub uwllf_version: &'static str,
    /// The engine ([`Engine::name`]).
    #[serde(skip_deserializing)]
    pub engine: &'static str,
    /// The board's distance [m].
    pub distance_m: f64,
    /// The same in attenuation lengths of the reference water [AL].
    pub distance_al: f64,
    /// The lamps' intensity fraction.
    pub intensity_fraction: f64,
    /// The divergence [deg].
    pub divergence_deg: f64,
    /// `C` (Eq. 7), where the background is not black.
    pub contrast: Option<f64>,
    /// Its standard error (Monte Carlo).
    pub contrast_stderr: Option<f64>,
    /// `E_Rsum` (Eq. 5) [lx].
    pub e_rsum_lx: f64,
    /// Its standard error [lx] (Monte Carlo).
    pub e_rsum_lx_stderr: Option<f64>,
    /// `L_T` [cd/m²].
    pub target_luminance_cd_m2: f64,
    /// Its standard error [cd/m²] (Monte Carlo).
    pub target_luminance_cd_m2_stderr: Option<f64>,
    /// `L(0, r0)` (Eq. 6) [cd/m²].
    pub path_luminance_cd_m2: f64,
    /// Its standard error [cd/m²] (Monte Carlo).
    pub path_luminance_cd_m2_stderr: Option<f64>,
    /// The background `L(0, r2)` [cd/m²].
    pub background_luminance_cd_m2: f64,
    /// Its standard error [cd/m²] (Monte Carlo).
    pub background_luminance_cd_m2_stderr: Option<f64>,
    /// Paths of the run with the board.
    pub paths_target: Option<u64>,
    /// Paths of the background run.
    pub paths_background: Option<u64>,
    /// The largest single path's share of either run: a heavy tail where it stays large.
    pub largest_path_share: Option<f64>,
    /// The standard error of `C` asked for.
    pub target_se: Option<f64>,
    /// Whether it was reached.
    pub target_met: Option<bool>,
}

/// What one configuration's curve says.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ConfigRow {
    /// The lamps' intensity fraction.
    pub intensity_fraction: f64,
    /// The divergence [deg].
    pub divergence_deg: f64,
    /// The last distance where `|C| ≥ C_th` and `E ≥ E_th`, interpolated (validate's rule) [m].
    pub detection_distance_m: Option<f64>,
    /// The same [AL].
    pub detection_distance_al: Option<f64>,
    /// Monte Carlo: the detection distance with `|C|` moved by −2 standard errors [m].
    pub detection_distance_low_m: Option<f64>,
    /// Monte Carlo: the detection distance with `|C|` moved by +2 standard errors [m].
    pub detection_distance_high_m: Option<f64>,
    /// Still detectable at the plan's farthest distance: the DD is at least that.
    pub beyond_last_distance: bool,
    /// Intervals of `|C| ≥ C_th` (and `E ≥ E_th`) [m].
    pub dof_intervals_m: Vec<[f64; 2]>,
    /// Their total length [m].
    pub dof_m: f64,
    /// Where a negative contrast at the nearest distance turns non-negative [m].
    pub negative_contrast_until_m: Option<f64>,
    /// The same [AL].
    pub negative_contrast_until_al: Option<f64>,
}

/// The transport of one run directory.
struct Transport<'a> {
    scene: &'a Scene,
    source_index: usize,
    distances_m: &'a [f64],
    geometry: GeometryOptions,
    trace: TraceSettings,
    estimator: Estimator,
    seed: u64,
    effort: Effort,
}

/// The stream of a run: keyed by what the run is (the divergence, the fraction, the
/// distance or the background) and its round, never by its place in the plan.
fn stream(divergence_deg: f64, fraction: f64, what: u64, round: u64) -> u64 {
    mix(mix(mix(divergence_deg.to_bits()) ^ fraction.to_bits()) ^ what) ^ mix(round)
}

impl Transport<'_> {
    /// Solves one divergence at `fraction`; `progress(points settled, note)`.
    fn solve(
        &self,
        divergence_deg: f64,
        fraction: f64,
        progress: &dyn Fn(usize, &str),
        cancelled: &dyn Fn() -> bool,
    ) -> Result<Solution> {
        let configured =
            configured_scene(self.scene, self.source_index, fraction, divergence_deg.to_radians())?;
        let (_, pool) = self.geometry.surfaces(&configured)?;
        let open = mc_scene(&configured, None, pool)?;
        let boards = self
            .distances_m
            .iter()
            .map(|&d| {
                let mut at = configured.clone();
                at.target = at
                    .target
                    .at_range(d)
                    .map_err(|e| Error::model(format!("the board at {} m", num(d)), chain(&e)))?;
                let (board, pool) = self.geometry.surfaces(&at)?;
                mc_scene(&at, Some(board), pool)
            })
            .collect::<Result<Vec<_>>>()?;
        // A run, stopped after its round of paths once `cancelled()` turns true.
        let run = |scene: &uwllf_montecarlo::McScene, paths: u64, what: u64, round: u64| {
            self.estimator
                .estimate_until(
                    scene,
                    self.trace,
                    UnitVec3::Z,
                    paths,
                    self.seed,
                    stream(divergence_deg, fraction, what, round),
                    |_, _, _| if cancelled() { ControlFlow::Break(()) } else { ControlFlow::Continue(()) },
                )
                .map_err(|_| Error::Cancelled)
        };
        let ghosts = ghosts_of(&boards);
        let run_background = |paths: u64, round: u64| {
            BackgroundRun::run_until(
                &open,
                self.trace,
                self.estimator,
                UnitVec3::Z,
                &ghosts,
                paths,
                self.seed,
                stream(divergence_deg, fraction, BACKGROUND_STREAM, round),
                |_, _, _| if cancelled() { ControlFlow::Break(()) } else { ControlFlow::Continue(()) },
            )
            .map_err(|_| Error::Cancelled)
        };
        let what_target = |d: f64| mix(d.to_bits());
        let first = match self.effort {
            Effort::Fixed(s) => s,
            Effort::Target { .. } => PILOT_PATHS,
        };
        progress(0, &format!("{}° background", num(divergence_deg)));
        let mut background = run_background(first, 0)?;
        let mut targets = Vec::with_capacity(boards.len());
        for (k, (mc, &d)) in boards.iter().zip(self.distances_m).enumerate() {
            progress(
                if matches!(self.effort, Effort::Fixed(_)) { k } else { 0 },
                &format!("{}° {} m", num(divergence_deg), num(d)),
            );
            targets.push(run(mc, first, what_target(d), 0)?);
        }
        if let Effort::Target { max_paths, .. } = self.effort {
            for round in 1.. {
                let status: Vec<Status> =
                    targets.iter().enumerate().map(|(i, t)| self.status(t, &background, i)).collect();
                let unmet: Vec<usize> = (0..status.len()).filter(|&i| !status[i].met).collect();
                progress(
                    status.len() - unmet.len(),
                    &format!("{}° round {round}, {} points to go", num(divergence_deg), unmet.len()),
                );
                if unmet.is_empty() {
                    break;
                }
                let mut extended = false;
                // The background first: every point shares it.
                let share = BACKGROUND_VARIANCE_SHARE.sqrt();
                let need = unmet
                    .iter()
                    .filter_map(|&i| {
                        let s = &status[i];
                        (s.background_term > share * s.tolerance)
                            .then(|| (s.background_term / (share * s.tolerance)).powi(2))
                    })
                    .fold(1.0, f64::max);
                if let Some(more) = more_paths(background.estimate.samples, need, max_paths) {
                    background = background.merged(&run_background(more, round)?);
                    extended = true;
                }
                for &i in &unmet {
                    let s = self.status(&targets[i], &background, i);
                    if s.met {
                        continue;
                    }
                    // What the target's own error may be, given the background's.
                    let allowed = if s.background_term < share * s.tolerance {
                        (s.tolerance.powi(2) - s.background_term.powi(2)).sqrt()
                    } else {
                        (1.0 - BACKGROUND_VARIANCE_SHARE).sqrt() * s.tolerance
                    };
                    if s.target_term <= allowed {
                        continue;
                    }
                    let need = (s.target_term / allowed).powi(2);
                    if let Some(more) = more_paths(targets[i].samples, need, max_paths) {
                        let d = self.distances_m[i];
                        progress(
                            status.len() - unmet.len(),
                            &format!("{}° {} m round {round}", num(divergence_deg), num(d)),
                        );
                        targets[i] = targets[i].merged(&run(&boards[i], more, what_target(d), round)?);
                        extended = true;
                    }
                }
                if !extended {
                    break;
                }
            }
        }
        Ok(Solution {
            divergence_deg,
            fraction,
            background: background.estimate,
            targets: self
                .distances_m
                .iter()
                .zip(targets)
                .enumerate()
                .map(|(k, (&distance_m, run))| TargetRun { distance_m, run, blocked: background.blocked(k) })
                .collect(),
        })
    }

    /// Where a point stands against its target error.
    fn status(&self, target: &RayEstimate, background: &BackgroundRun, k: usize) -> Status {
        let blocked = background.blocked(k);
        let los = LineOfSightEstimate { with_target: *target, background: background.estimate, blocked };
        let Some(c) = los.contrast() else {
            // No background light: there is no contrast to estimate better.
            return Status { met: true, tolerance: 0.0, target_term: 0.0, background_term: 0.0 };
        };
        let tolerance = self.effort.tolerance(c.mean).unwrap_or(f64::INFINITY);
        let b = background.estimate.total;
        let (target_term, background_term) = match blocked {
            // C = (L_T − D) / L_b: the target's run gives L_T, the background's D and L_b.
            Some(_) => {
                let target_term = target.target.stderr / b.mean;
                (target_term, (c.stderr.powi(2) - target_term.powi(2)).max(0.0).sqrt())
            }
            None => {
                let a = target.total;
                (a.stderr / b.mean, a.mean / b.mean * b.relative_error())
            }
        };
        Status { met: c.stderr <= tolerance, tolerance, target_term, background_term }
    }
}

/// A point's error of `C` split into the two runs' parts (`σ_C² = target² + background²`).
struct Status {
    met: bool,
    tolerance: f64,
    target_term: f64,
    background_term: f64,
}

/// The paths to add to a run of `have` whose error should fall by `√need` (σ ∝ 1/√n), a
/// tenth more for luck, kept between [`MIN_GROWTH`] and [`MAX_GROWTH`] times the run and
/// under `cap`, in whole batches; `None` where nothing is needed or the cap is reached.
fn more_paths(have: u64, need: f64, cap: u64) -> Option<u64> {
    if need <= 1.0 || have >= cap {
        return None;
    }
    let want = (1.1 * need).clamp(MIN_GROWTH, MAX_GROWTH) * have as f64;
    let total = (want.ceil() as u64).div_ceil(BATCH).saturating_mul(BATCH).min(cap);
    (total > have).then(|| total - have)
}

/// The point of `solution` at distance `k` for the intensity `fraction`.
fn transport_point(solution: &Solution, k: usize, fraction: f64, scene: &Scene, effort: &Effort) -> PointRow {
    let t = &solution.targets[k];
    let scale = fraction / solution.fraction;
    let s = |e: Estimate| Estimate { mean: scale * e.mean, stderr: scale * e.stderr };
    let los = LineOfSightEstimate { with_target: t.run, background: solution.background, blocked: t.blocked };
    let c = los.contrast();
    let l2e = scene.camera.luminance_to_illuminance();
    let (lt, path, bg) = (s(los.target_luminance()), s(los.path_luminance()), s(solution.background.total));
    let tolerance = c.and_then(|c| effort.tolerance(c.mean));
    PointRow {
        uwllf_version: env!("CARGO_PKG_VERSION"),
        engine: Engine::MonteCarlo.name(),
        distance_m: t.distance_m,
        distance_al: scene.water.range_al(t.distance_m),
        intensity_fraction: fraction,
        divergence_deg: solution.divergence_deg,
        contrast: c.map(|c| c.mean),
        contrast_stderr: c.map(|c| c.stderr),
        e_rsum_lx: lt.mean * l2e,
        e_rsum_lx_stderr: Some(lt.stderr * l2e),
        target_luminance_cd_m2: lt.mean,
        target_luminance_cd_m2_stderr: Some(lt.stderr),
        path_luminance_cd_m2: path.mean,
        path_luminance_cd_m2_stderr: Some(path.stderr),
        background_luminance_cd_m2: bg.mean,
        background_luminance_cd_m2_stderr: Some(bg.stderr),
        paths_target: Some(t.run.samples),
        paths_background: Some(solution.background.samples),
        largest_path_share: Some(t.run.largest_share.max(solution.background.largest_share)),
        target_se: tolerance,
        target_met: tolerance.map(|tol| c.is_some_and(|c| c.stderr <= tol)),
    }
}

/// The model's points of the configuration (`fraction`, `divergence_deg`).
fn model_points(
    loaded: &Loaded,
    distances_m: &[f64],
    fraction: f64,
    divergence_deg: f64,
) -> Result<Vec<PointRow>> {
    let model = model_for(loaded, fraction, divergence_deg)?;
    let water = &loaded.resolved.scene.water;
    Ok(model
        .curve(distances_m)
        .map_err(Error::Refused)?
        .iter()
        .map(|e| PointRow {
            uwllf_version: env!("CARGO_PKG_VERSION"),
            engine: Engine::Model.name(),
            distance_m: e.range_m,
            distance_al: water.range_al(e.range_m),
            intensity_fraction: fraction,
            divergence_deg,
            contrast: e.contrast,
            contrast_stderr: None,
            e_rsum_lx: e.e_rsum_lx(),
            e_rsum_lx_stderr: None,
            target_luminance_cd_m2: e.target_luminance.total(),
            target_luminance_cd_m2_stderr: None,
            path_luminance_cd_m2: e.path_luminance.total(),
            path_luminance_cd_m2_stderr: None,
            background_luminance_cd_m2: e.background_luminance.total(),
            background_luminance_cd_m2_stderr: None,
            paths_target: None,
            paths_background: None,
            largest_path_share: None,
            target_se: None,
            target_met: None,
        })
        .collect())
}

/// One configuration's findings from its points (sorted by distance).
fn configuration(points: &[&PointRow], scene: &Scene, e_th: f64, c_th: f64) -> ConfigRow {
    let samples: Vec<CurveSample> = points
        .iter()
        .map(|p| CurveSample {
            range_m: p.distance_m,
            contrast: p.contrast.map(|mean| Estimate { mean, stderr: p.contrast_stderr.unwrap_or(0.0) }),
            e_lx: Estimate { mean: p.e_rsum_lx, stderr: p.e_rsum_lx_stderr.unwrap_or(0.0) },
        })
        .collect();
    let dd = SampledDetection::of(&samples, e_th, c_th);
    let curve: Vec<CurvePoint> = points
        .iter()
        .filter_map(|p| {
            p.contrast.map(|contrast| CurvePoint {
                distance_m: p.distance_m,
                contrast,
                energy_ratio: Some(p.e_rsum_lx / e_th),
            })
        })
        .collect();
    let shape = analyse(&curve, c_th);
    let with_errors = points.iter().any(|p| p.contrast_stderr.is_some());
    let al = |m: Option<f64>| m.map(|m| scene.water.range_al(m));
    ConfigRow {
        intensity_fraction: points[0].intensity_fraction,
        divergence_deg: points[0].divergence_deg,
        detection_distance_m: dd.monte_carlo_m,
        detection_distance_al: al(dd.monte_carlo_m),
        detection_distance_low_m: dd.monte_carlo_low_m.filter(|_| with_errors),
        detection_distance_high_m: dd.monte_carlo_high_m.filter(|_| with_errors),
        beyond_last_distance: dd.beyond_last_range,
        dof_m: shape.dof_intervals_m.iter().map(|[a, b]| b - a).sum(),
        dof_intervals_m: shape.dof_intervals_m,
        negative_contrast_until_m: shape.negative_contrast_until_m,
        negative_contrast_until_al: al(shape.negative_contrast_until_m),
    }
}

/// The solutions recorded in `dir`'s curves.json by an earlier run with the same options.
fn recorded_solutions(dir: &Path) -> Vec<Solution> {
    #[derive(Deserialize)]
    struct Recorded {
        solutions: Vec<Solution>,
    }
    std::fs::read_to_string(dir.join(JSON))
        .ok()
        .and_then(|t| serde_json::from_str::<Recorded>(&t).ok())
        .map_or_else(Vec::new, |r| r.solutions)
}

/// The options that shape the curves, as a user would type them.
fn options(r: &CurvesRequest) -> Vec<(&'static str, String)> {
    let mut o = vec![
        ("scenario", scenario_record(r.loaded)),
        ("--plan", plan_record(&r.plan)),
        ("--engine", r.engine.name().into()),
    ];
    if r.engine == Engine::MonteCarlo {
        let t = &r.transport;
        o.extend(r.effort.options());
        o.extend([
            ("--seed", t.seed.to_string()),
            ("--max-scatter", t.max_scatter.to_string()),
            (
                "strategies",
                format!(
                    "equiangular {}, free flight {}, lamp directed {}, phase equiangular {}, glow directed {}, board splitting {}, glow splitting {}",
                    !t.no_equiangular,
                    !t.no_free_flight,
                    !t.no_lamp_directed,
                    !t.no_phase_equiangular,
                    !t.no_glow_directed,
                    !t.no_board_splitting,
                    !t.no_glow_splitting
                ),
            ),
            ("--estimator", t.estimator.name().into()),
            ("--glow-angle-rad", t.glow_angle_rad.to_string()),
            ("--camera-angle-rad", t.camera_angle_rad.to_string()),
        ]);
        o.extend(r.geometry.options());
    }
    o
}

/// What to compute: the scenario, the plan, the engine and its effort, and the run directory.
#[derive(Debug, Clone)]
pub struct CurvesRequest<'a> {
    /// The scenario (with the front's `--spread` and `--scattering` applied).
    pub loaded: &'a Loaded,
    /// The plan as the front named it (`paper` or a file), for the records.
    pub plan_name: String,
    /// The plan ([`super::plan`]).
    pub plan: Plan,
    /// The engine.
    pub engine: Engine,
    /// How hard the Monte Carlo works on each point (ignored by the model).
    pub effort: Effort,
    /// The Monte Carlo's transport options.
    pub transport: TransportOptions,
    /// The board and the pool of the Monte Carlo.
    pub geometry: GeometryOptions,
    /// The run directory (curves.csv, curves.json); a rerun with the same options resumes.
    pub output_dir: PathBuf,
    /// Replace a directory that is not an earlier run's, or one with other options.
    pub force: bool,
}

/// What the run found, in the order of the plan.
#[derive(Debug, Clone)]
pub struct Curves {
    /// Every point (curves.csv).
    pub points: Vec<PointRow>,
    /// One row a configuration.
    pub configurations: Vec<ConfigRow>,
    /// The divergences that failed [deg], with the reason.
    pub failed: Vec<(f64, String)>,
    /// Solutions taken from an earlier run instead of traced.
    pub resumed: usize,
    /// The run's wall time [s].
    pub wall_s: f64,
    /// curves.json as written, less its points (their count) and solutions.
    pub summary: serde_json::Value,
}

/// What the run has so far, in the order of the plan.
struct Results {
    points: Vec<PointRow>,
    configurations: Vec<ConfigRow>,
    solutions: Vec<Solution>,
    failed: Vec<(f64, String)>,
    /// Solutions taken from an earlier run instead of traced.
    resumed: usize,
}

/// Computes the curves `request` asks for into its run directory, resuming an earlier run
/// with the same options (by divergence), and telling `observer` its progress (stage
/// `curves`). A divergence that fails is recorded in [`Curves::failed`] and the run goes on.
pub fn curves(request: &CurvesRequest, observer: &dyn Observer) -> Result<Curves> {
    let r = request;
    // The model in the Monte Carlo's pool, if any (its walls, docs/multiple-scattering.md §5).
    let mut in_pool = r.loaded.clone();
    in_pool.resolved.options.pool = r.geometry.surfaces(&r.loaded.resolved.scene)?.1;
    let loaded = &in_pool;
    let plan = &r.plan;
    let effort = r.effort;
    let scene = loaded.resolved.scene.clone();
    let source_index = loaded.resolved.design.source_index;
    let mut distances = plan.distances_m.clone();
    distances.sort_by(f64::total_cmp);
    distances.dedup();
    // Everything is checked before the run directory is touched (the geometry above).
    let (trace, estimator) = (r.transport.settings()?, r.transport.estimator()?);
    let th = loaded.resolved.options.thresholds;
    let (e_th, c_th) = (th.energy_lx(), th.contrast());

    let _lock = crate::staging::claim_in_place(&r.output_dir, COMMAND, r.force)?;
    let resume = crate::resume::check_and_record(&r.output_dir, COMMAND, &options(r), r.force)?;
    let mut recorded: HashMap<(u64, u64), Solution> = if resume == crate::resume::Resume::Same {
        recorded_solutions(&r.output_dir)
            .into_iter()
            .filter(|s| s.targets.iter().map(|t| t.distance_m).eq(distances.iter().copied()))
            .map(|s| ((s.divergence_deg.to_bits(), s.fraction.to_bits()), s))
            .collect()
    } else {
        HashMap::new()
    };
    let transport = Transport {
        scene: &scene,
        source_index,
        distances_m: &distances,
        geometry: r.geometry.clone(),
        trace,
        estimator,
        seed: r.transport.seed,
        effort,
    };
    let bar = observer.stage("curves");
    let start = Instant::now();
    let total = (distances.len() * plan.divergences_deg.len()) as u64;
    let mut results =
        Results { points: vec![], configurations: vec![], solutions: vec![], failed: vec![], resumed: 0 };
    for (j, &p) in plan.divergences_deg.iter().enumerate() {
        // Stopped between divergences (and within one after a round of paths): the finished
        // ones are in curves.json, so a rerun resumes from there.
        if bar.cancelled() {
            return Err(Error::Cancelled);
        }
        let done_before = (j * distances.len()) as u64;
        let outcome = (|| -> Result<Vec<PointRow>> {
            let mut points = Vec::new();
            match r.engine {
                Engine::Model => {
                    bar.note(done_before, total, &format!("{}° model", num(p)));
                    for &f in &plan.intensity_fractions {
                        points.extend(model_points(loaded, &distances, f, p)?);
                    }
                }
                Engine::MonteCarlo => {
                    // One solution for every fraction where light is linear in it, else one each.
                    let groups: Vec<(f64, Vec<f64>)> =
                        if shares_intensity(&scene, source_index, p.to_radians())? {
                            vec![(1.0, plan.intensity_fractions.clone())]
                        } else {
                            plan.intensity_fractions.iter().map(|&f| (f, vec![f])).collect()
                        };
                    let mut by_fraction: Vec<(f64, Vec<PointRow>)> = Vec::new();
                    for (scale, fractions) in groups {
                        let solution = match recorded.remove(&(p.to_bits(), scale.to_bits())) {
                            Some(s) => {
                                results.resumed += 1;
                                s
                            }
                            None => transport.solve(
                                p,
                                scale,
                                &|settled, note| bar.note(done_before + settled as u64, total, note),
                                &|| bar.cancelled(),
                            )?,
                        };
                        for f in fractions {
                            let rows = (0..distances.len())
                                .map(|k| transport_point(&solution, k, f, &scene, &effort))
                                .collect();
                            by_fraction.push((f, rows));
                        }
                        results.solutions.push(solution);
                    }
                    // In the plan's order of fractions.
                    for &f in &plan.intensity_fractions {
                        if let Some(k) = by_fraction.iter().position(|(g, _)| *g == f) {
                            points.extend(by_fraction.swap_remove(k).1);
                        }
                    }
                }
            }
            Ok(points)
        })();
        match outcome {
            Ok(points) => {
                for &f in &plan.intensity_fractions {
                    let group: Vec<&PointRow> = points.iter().filter(|r| r.intensity_fraction == f).collect();
                    if !group.is_empty() {
                        results.configurations.push(configuration(&group, &scene, e_th, c_th));
                    }
                }
                results.points.extend(points);
            }
            Err(Error::Cancelled) => return Err(Error::Cancelled),
            Err(e) => results.failed.push((p, chain(&e))),
        }
        bar.note(done_before + distances.len() as u64, total, &format!("{}° done", num(p)));
        write(r, &results, false, start.elapsed().as_secs_f64())?;
    }
    drop(bar);
    let wall_s = start.elapsed().as_secs_f64();
    let summary = write(r, &results, true, wall_s)?;
    let Results { points, configurations, failed, resumed, .. } = results;
    Ok(Curves { points, configurations, failed, resumed, wall_s, summary })
}

/// Writes curves.csv and curves.json (atomically each) with what `results` holds; returns the
/// summary (curves.json less its points and solutions).
fn write(r: &CurvesRequest, results: &Results, complete: bool, wall_s: f64) -> Result<serde_json::Value> {
    let dir = &r.output_dir;
    let plan = &r.plan;
    let th = r.loaded.resolved.options.thresholds;
    let mc = r.engine == Engine::MonteCarlo;
    let paths: u64 = results
        .solutions
        .iter()
        .map(|s| s.background.samples + s.targets.iter().map(|t| t.run.samples).sum::<u64>())
        .sum();
    let unmet = results.points.iter().filter(|p| p.target_met == Some(false)).count();
    let mut summary = serde_json::json!({
        "uwllf_version": env!("CARGO_PKG_VERSION"),
        "command": COMMAND,
        "provenance": r.loaded.provenance(),
        "engine": r.engine.name(),
        "plan": r.plan_name,
        "distances_m": plan.distances_m,
        "intensity_fractions": plan.intensity_fractions,
        "divergences_deg": plan.divergences_deg,
        "thresholds": { "energy_lx": th.energy_lx(), "contrast": th.contrast() },
        "complete": complete,
        "wall_s": wall_s,
        "points": results.points.len(),
        "paths_traced": mc.then_some(paths),
        "points_short_of_target_se": mc.then_some(unmet),
        "resumed_solutions": results.resumed,
        "seed": mc.then_some(r.transport.seed),
        "failed": results.failed.iter().map(|(p, e)| serde_json::json!({ "divergence_deg": p, "error": e })).collect::<Vec<_>>(),
        "configurations": results.configurations,
        "curves_csv": dir.join(CSV).display().to_string(),
    });
    let json =
        |what: &str, e: serde_json::Error| Error::Io { what: format!("formatting {what}"), error: e.into() };
    let mut file = summary.clone();
    file["points"] = serde_json::to_value(&results.points).map_err(|e| json(JSON, e))?;
    file["solutions"] = serde_json::to_value(&results.solutions).map_err(|e| json(JSON, e))?;
    crate::error::write_atomic(&dir.join(CSV), csv_text(&results.points)?.as_bytes())?;
    let text = serde_json::to_string_pretty(&file).map_err(|e| json(JSON, e))? + "\n";
    crate::error::write_atomic(&dir.join(JSON), text.as_bytes())?;
    summary["points"] = results.points.len().into();
    Ok(summary)
}
