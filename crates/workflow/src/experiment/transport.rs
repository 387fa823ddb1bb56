//! The experiment's scene luminance by photon transport instead of the renderer (`uwllf
//! experiment simulate --engine montecarlo`; docs/model.md §9 "By photon transport").
//!
//! - Images: [`McTransport`] traces each solution's luminance image and its standard-error
//!   image ([`uwllf_montecarlo::image::render`]); the experiment
//!   ([`uwllf_render::experiment::Experiment::run_with`]) shares one solution between the
//!   intensity fractions of a (distance, divergence), keeps it in `transport/`, and exposes
//!   it through the sensor as the renderer's image is.
//! - `--regions-only`: no images; the target and background means of every image (module
//!   `regions`), one solution a (distance, divergence) at full intensity scaled by each
//!   fraction, in `regions.csv` and `regions.json` (failed items in `errors.csv`), resumable
//!   from `regions.jsonl`.

use std::collections::HashMap;
use std::io::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};
use uwllf_imageio::Gray;
use uwllf_montecarlo::estimate::mix;
use uwllf_montecarlo::region::RegionEffort;
use uwllf_montecarlo::{TraceSettings, Tracer};
use uwllf_optics::Pinhole;
use uwllf_render::experiment::{Experiment, Item, Plan, Transport, shares_intensity};
use uwllf_render::{RenderScene, target_mask};

use uwllf_report::num;

use crate::error::{Error, IoContext, Result, chain};
use crate::observer::Stage;
use crate::paths::check_at_least_two;
use crate::regions::{BackgroundFrom, Regions, pixels_labelled, solve};
use crate::table::csv_text;
use crate::transport::{MAX_IMAGE_PATHS, mc_scene};

/// Paths a pixel of a transport solution by default: a 640 × 480 frame is 1.2 million paths.
pub const DEFAULT_PATHS_PER_PIXEL: u64 = 4;
/// Most paths of one solution (pixels × paths a pixel): `uwllf montecarlo`'s image cap.
pub const MAX_SOLUTION_PATHS: u64 = MAX_IMAGE_PATHS;

/// The files of a `--regions-only` run.
pub const REGIONS_CSV: &str = "regions.csv";
/// See [`REGIONS_CSV`].
pub const REGIONS_JSON: &str = "regions.json";
/// The log of solved (distance, divergence, fraction) groups, one JSON object a line.
pub const REGIONS_LOG: &str = "regions.jsonl";

/// Photon transport for the experiment's images.
pub struct McTransport<'a> {
    /// Trace settings.
    pub trace: TraceSettings,
    /// Paths a pixel.
    pub paths_per_pixel: u64,
    /// The seed of the random streams (each solution's streams are keyed by it and the
    /// solution's key).
    pub seed: u64,
    /// Where the rows of a solution are told as they finish ([`Stage::message`]).
    pub stage: &'a dyn Stage,
}

impl<'a> McTransport<'a> {
    /// Checks `paths_per_pixel` against the image size.
    pub fn new(
        trace: TraceSettings,
        paths: Option<u64>,
        seed: u64,
        width: u32,
        height: u32,
        stage: &'a dyn Stage,
    ) -> Result<Self> {
        let paths_per_pixel = paths.unwrap_or(DEFAULT_PATHS_PER_PIXEL);
        check_at_least_two("--paths", "a pixel", paths_per_pixel)?;
        let total = paths_per_pixel.saturating_mul(u64::from(width) * u64::from(height));
        if total > MAX_SOLUTION_PATHS {
            return Err(Error::InvalidOption(format!(
                "--paths {paths_per_pixel} a pixel over {width}x{height} px is {total} paths a solution, more \
                 than the limit of {MAX_SOLUTION_PATHS}; lower --paths or --resolution"
            )));
        }
        Ok(McTransport { trace, paths_per_pixel, seed, stage })
    }
}

/// The transport scene of a render scene: the same water, lamps, board (where it is in the
/// water) and pool.
fn transport_scene(scene: &RenderScene) -> Result<uwllf_montecarlo::McScene> {
    mc_scene(scene.model.scene(), scene.board_in_water.then_some(scene.board), scene.pool)
}

impl Transport for McTransport<'_> {
    fn luminance(
        &self,
        scene: &RenderScene,
        width: u32,
        height: u32,
        key: u64,
    ) -> Result<(Gray<f64>, Gray<f64>), String> {
        let mc = transport_scene(scene).map_err(|e| chain(&e))?;
        let tracer = Tracer::new(&mc, self.trace);
        let pinhole = Pinhole::new(&scene.model.scene().camera, width, height);
        let rows = std::sync::atomic::AtomicU32::new(0);
        let what = if scene.board_in_water {
            format!("{} m", num(scene.board.centre_m.z))
        } else {
            "background".to_string()
        };
        let img = uwllf_montecarlo::image::render(
            &tracer,
            &pinhole,
            self.paths_per_pixel,
            mix(self.seed ^ key),
            || {
                let done = rows.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                self.stage.message(&format!("{what}: row {done}/{height}"));
            },
        );
        let gray = |v: Vec<f64>| Gray::from_vec(width, height, v).map_err(|e| e.to_string());
        Ok((gray(img.luminance)?, gray(img.stderr)?))
    }
}

/// One solved group of a `--regions-only` run: the regions of one (distance, divergence) at
/// `fraction` of the lamps' intensity (1 where every fraction shares it).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Solved {
    distance_m: f64,
    divergence_deg: f64,
    fraction: f64,
    regions: Regions,
}

/// One image's regions: a row of regions.csv.
#[derive(Debug, Clone, Serialize)]
pub struct RegionRow {
    /// The version of uwllf that wrote the row.
    pub uwllf_version: &'static str,
    /// The image's index in the plan.
    pub index: usize,
    /// The board's distance [m].
    pub distance_m: f64,
    /// The lamps' intensity fraction.
    pub intensity_fraction: f64,
    /// The divergence [deg].
    pub divergence_deg: f64,
    /// The target region's mean luminance [cd/m²].
    pub target_luminance_cd_m2: f64,
    /// Its standard error [cd/m²].
    pub target_luminance_cd_m2_stderr: f64,
    /// The background's mean luminance [cd/m²].
    pub background_luminance_cd_m2: f64,
    /// Its standard error [cd/m²].
    pub background_luminance_cd_m2_stderr: f64,
    /// `ring` or `no-board` (the target's pixels without the board).
    pub background_from: BackgroundFrom,
    /// `C` (Eq. 7), where the background is not black.
    pub contrast: Option<f64>,
    /// Its standard error.
    pub contrast_stderr: Option<f64>,
    /// Pixels of the target region.
    pub target_pixels: usize,
    /// Pixels the background was taken over.
    pub background_pixels: usize,
    /// Paths of the shared solution's target region.
    pub paths_target: u64,
    /// Paths of its background.
    pub paths_background: u64,
    /// The fraction the solution was traced at (the image's means are its means times
    /// `intensity_fraction / solution_fraction`).
    pub solution_fraction: f64,
}

/// What a `--regions-only` run did.
#[derive(Debug)]
pub struct RegionsRun {
    /// Rows, in the plan's order.
    pub rows: Vec<RegionRow>,
    /// Groups solved now and taken from the log.
    pub solved: usize,
    /// See `solved`.
    pub resumed: usize,
    /// Items that failed, with the reason.
    pub failed: Vec<(Item, String)>,
}

/// The recorded groups of `dir`'s log, by (distance, divergence, fraction) bits; a line cut
/// short by an interruption is ignored and its group solved again.
fn recorded(dir: &Path) -> HashMap<(u64, u64, u64), Solved> {
    std::fs::read_to_string(dir.join(REGIONS_LOG))
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str::<Solved>(l).ok())
        .map(|s| ((s.distance_m.to_bits(), s.divergence_deg.to_bits(), s.fraction.to_bits()), s))
        .collect()
}

/// The target and background regions of every item of `plan`, one solution a group; `resume`
/// keeps the groups `dir`'s log holds. Writes regions.csv and regions.json (atomically).
#[allow(clippy::too_many_arguments)]
pub fn regions_only(
    experiment: &Experiment,
    plan: &Plan,
    seed: u64,
    trace: TraceSettings,
    effort: RegionEffort,
    dir: &Path,
    resume: bool,
    bar: &dyn Stage,
) -> Result<RegionsRun> {
    if !resume {
        for f in [REGIONS_CSV, REGIONS_JSON, REGIONS_LOG] {
            remove_if_there(&dir.join(f))?;
        }
    }
    let mut done = recorded(dir);
    let log_path = dir.join(REGIONS_LOG);
    let mut log = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .io(|| format!("opening {}", log_path.display()))?;
    let items = plan.items(seed);
    let mut run = RegionsRun { rows: Vec::with_capacity(items.len()), solved: 0, resumed: 0, failed: vec![] };
    let mut solutions: HashMap<(u64, u64, u64), Solved> = HashMap::new();
    let total = items.len() as u64;
    for (k, item) in items.iter().enumerate() {
        let outcome = (|| -> Result<RegionRow> {
            let shared = shares_intensity(
                &experiment.scene,
                experiment.source_index,
                item.divergence_deg.to_radians(),
            )?;
            let fraction = if shared { 1.0 } else { item.intensity_fraction };
            let key = (item.distance_m.to_bits(), item.divergence_deg.to_bits(), fraction.to_bits());
            if let std::collections::hash_map::Entry::Vacant(slot) = solutions.entry(key) {
                let s = match done.remove(&key) {
                    Some(s) => {
                        run.resumed += 1;
                        s
                    }
                    None => {
                        let at = Item { intensity_fraction: fraction, ..*item };
                        let scene = experiment.scene_of(&at)?;
                        let labels = target_mask(&scene, &experiment.settings);
                        let target = pixels_labelled(&labels.data, uwllf_imageio::mask::TARGET);
                        let ring = pixels_labelled(&labels.data, uwllf_imageio::mask::BACKGROUND);
                        let pinhole = Pinhole::new(
                            &scene.model.scene().camera,
                            experiment.settings.width,
                            experiment.settings.height,
                        );
                        let what = format!("{} m {}°", num(item.distance_m), num(item.divergence_deg));
                        let regions = solve(
                            &transport_scene(&scene)?,
                            || transport_scene(&scene.clone().without_board()),
                            &pinhole,
                            &target,
                            &ring,
                            trace,
                            effort,
                            seed,
                            mix(mix(key.0 ^ mix(key.1)) ^ key.2),
                            &|note| bar.note(k as u64, total, &format!("{what} {note}")),
                        )?;
                        let s = Solved {
                            distance_m: item.distance_m,
                            divergence_deg: item.divergence_deg,
                            fraction,
                            regions,
                        };
                        let line = serde_json::to_string(&s).map_err(|e| Error::Io {
                            what: format!("formatting {}", log_path.display()),
                            error: e.into(),
                        })?;
                        writeln!(log, "{line}")
                            .and_then(|()| log.flush())
                            .io(|| format!("writing {}", log_path.display()))?;
                        run.solved += 1;
                        s
                    }
                };
                slot.insert(s);
            }
            let s = &solutions[&key];
            let r = &s.regions;
            let (t, b) = r.means_scaled(item.intensity_fraction / s.fraction);
            let c = r.contrast();
            Ok(RegionRow {
                uwllf_version: env!("CARGO_PKG_VERSION"),
                index: item.index,
                distance_m: item.distance_m,
                intensity_fraction: item.intensity_fraction,
                divergence_deg: item.divergence_deg,
                target_luminance_cd_m2: t.mean,
                target_luminance_cd_m2_stderr: t.stderr,
                background_luminance_cd_m2: b.mean,
                background_luminance_cd_m2_stderr: b.stderr,
                background_from: r.background_from,
                contrast: c.map(|c| c.mean),
                contrast_stderr: c.map(|c| c.stderr),
                target_pixels: r.target_pixels,
                background_pixels: r.background_pixels,
                paths_target: r.target.samples,
                paths_background: r.background.samples,
                solution_fraction: s.fraction,
            })
        })();
        match outcome {
            Ok(row) => run.rows.push(row),
            Err(e) => run.failed.push((*item, chain(&e))),
        }
        bar.note(k as u64 + 1, total, "regions");
    }
    crate::error::write_atomic(&dir.join(REGIONS_CSV), csv_text(&run.rows)?.as_bytes())?;
    let json = serde_json::json!({
        "uwllf_version": env!("CARGO_PKG_VERSION"),
        "rows": run.rows,
        "failed": run.failed.iter().map(|(i, e)| serde_json::json!({
            "index": i.index, "distance_m": i.distance_m, "intensity_fraction": i.intensity_fraction,
            "divergence_deg": i.divergence_deg, "error": e,
        })).collect::<Vec<_>>(),
    });
    let text = serde_json::to_string_pretty(&json)
        .map_err(|e| Error::Io { what: format!("formatting {REGIONS_JSON}"), error: e.into() })?;
    crate::error::write_atomic(&dir.join(REGIONS_JSON), (text + "\n").as_bytes())?;
    // The failed items, as the image run lists them.
    let errors = dir.join("errors.csv");
    if run.failed.is_empty() {
        remove_if_there(&errors)?;
    } else {
        #[derive(Serialize)]
        struct Failed<'a> {
            index: usize,
            distance_m: f64,
            intensity_fraction: f64,
            divergence_deg: f64,
            error: &'a str,
        }
        let rows: Vec<Failed> = run
            .failed
            .iter()
            .map(|(i, e)| Failed {
                index: i.index,
                distance_m: i.distance_m,
                intensity_fraction: i.intensity_fraction,
                divergence_deg: i.divergence_deg,
                error: e,
            })
            .collect();
        crate::error::write_atomic(&errors, csv_text(&rows)?.as_bytes())?;
    }
    Ok(run)
}

/// Removes `path`, which need not be there.
pub(crate) fn remove_if_there(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(Error::Io { what: format!("removing {}", path.display()), error: e })
        }
        _ => Ok(()),
    }
}
