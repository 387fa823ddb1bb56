//! The simulated pool experiment (paper Section III, Table 3; docs/model.md §9): every (distance,
//! intensity, divergence) of a plan rendered, exposed, and written with its mask and a
//! manifest — the layout the image-analysis stage reads, and the one a lab lays its own pool
//! images out in. Where the board fills the frame (no background ring), the image comes with
//! its background frame: the same configuration without the board, the paper's near-range
//! background (Eq. 7's `L_B`; docs/model.md §9).
//!
//! Deterministic: image `i` draws its noise from `splitmix64(seed ^ i)`, and the renderer and
//! sensor give the same bytes whatever the thread count. Resumable: an item is complete, and
//! skipped, only when the run recorded it in [`COMPLETED`] after its files were renamed into
//! place and the image, mask and background frame still have the sizes recorded there (an
//! image that exists but was cut short, or put there by something else, is rendered again).

use std::fmt::Write as _;
use std::path::Path;

use uwllf_lab::manifest::{BACKGROUND_IMAGE, BLACK_LEVEL, Manifest};
use uwllf_model::{Model, ModelOptions, Progress};
use uwllf_optics::{Scene, Vec3};

use crate::board::Board;
use crate::error::RenderError;
use crate::image_io;
use crate::pinhole::Pinhole;
use crate::pool::Pool;
use crate::render::{RenderScene, RenderSettings, contrast_against, mask_contrast, render};
use crate::sensor::{Sensor, splitmix64};

/// The log of complete items in a run directory: one line an item, `index<TAB>image<TAB>image
/// bytes<TAB>mask bytes<TAB>background frame bytes` (`-` for none), appended after the item's
/// files are all in place.
pub const COMPLETED: &str = "completed.tsv";

/// Removes what [`Experiment::run`] writes in `dir` (images, masks, the manifest, the errors
/// and the log of complete items), to start a run over.
pub fn clear_outputs(dir: &Path) -> Result<(), RenderError> {
    let io = |path: &Path, e: std::io::Error| {
        RenderError::Image(image_io::ImageError::Io { path: path.to_path_buf(), message: e.to_string() })
    };
    for sub in ["images", "masks", TRANSPORT_DIR] {
        let p = dir.join(sub);
        match std::fs::remove_dir_all(&p) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(&p, e)),
            _ => {}
        }
    }
    for file in ["manifest.csv", "errors.csv", COMPLETED] {
        let p = dir.join(file);
        match std::fs::remove_file(&p) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(&p, e)),
            _ => {}
        }
    }
    Ok(())
}

/// One complete item as the log records it.
struct Completed {
    image: String,
    image_bytes: u64,
    mask_bytes: u64,
    /// The background frame's bytes, for an item that has one.
    background_bytes: Option<u64>,
}

/// The complete items `dir`'s log records, by index. A line cut short by an interruption (or
/// of an older layout) is ignored, and its item made again.
fn completed(dir: &Path) -> std::collections::HashMap<usize, Completed> {
    let text = std::fs::read_to_string(dir.join(COMPLETED)).unwrap_or_default();
    text.lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            let [i, name, image, mask, background] = f[..] else { return None };
            let background_bytes = match background {
                "-" => None,
                b => Some(b.parse().ok()?),
            };
            let item = Completed {
                image: name.to_string(),
                image_bytes: image.parse().ok()?,
                mask_bytes: mask.parse().ok()?,
                background_bytes,
            };
            Some((i.parse().ok()?, item))
        })
        .collect()
}

/// The key of a background frame's noise stream, mixed into its image's seed.
const BACKGROUND_STREAM: u64 = 0x6267_2d66_7261_6d65; // "bg-frame"

/// The manifest's columns after the required five: the image's noise seed, its exposure
/// time [s], the DN a lux of image-plane illuminance gives, its noise-free scene contrast (against
/// the background frame where there is one), the sensor's black level [DN], and the background
/// frame of an image whose board fills the frame (empty where the mask has a ring).
pub const MANIFEST_COLUMNS: [&str; 6] =
    ["seed", "exposure_s", "dn_per_lx", "scene_contrast", BLACK_LEVEL, BACKGROUND_IMAGE];

/// The run directory's folder of transport solutions (`lum_*.npy`, `err_*.npy`).
pub const TRANSPORT_DIR: &str = "transport";

/// The manifest's columns after [`MANIFEST_COLUMNS`] for images made by photon transport: the
/// solution's luminance and standard-error images [cd/m²] (npy, in `transport/`), the factor
/// that turns them into this image's (its intensity fraction over the solution's), and the
/// background frame's luminance solution where there is one. The image's scene luminance is
/// `luminance_scale × luminance_npy`, its standard error `luminance_scale × stderr_npy`.
pub const TRANSPORT_COLUMNS: [&str; 4] =
    ["luminance_npy", "stderr_npy", "luminance_scale", "background_luminance_npy"];

/// Photon transport in place of the renderer (docs/model.md §9 "By photon transport").
pub trait Transport: Sync {
    /// The scene luminance [cd/m²] of `scene` (without the board where
    /// `scene.board_in_water` is false) at `width × height` px, and its standard error image,
    /// traced in the random streams keyed by `key`.
    fn luminance(
        &self,
        scene: &RenderScene,
        width: u32,
        height: u32,
        key: u64,
    ) -> Result<(image_io::Gray<f64>, image_io::Gray<f64>), String>;
}

/// A transport solution's luminance and the files that hold it and its standard error.
struct TransportSolution {
    luminance: image_io::Gray<f64>,
    /// The luminance's and the error's file, relative to the run directory.
    files: (String, String),
}

/// The random streams of a configuration's solution: keyed by what it is (distance,
/// divergence, intensity, with or without the board), never by its place in the plan.
fn transport_key(item: &Item, with_board: bool) -> u64 {
    let distance = if with_board { item.distance_m.to_bits() } else { 0 };
    splitmix64(
        splitmix64(splitmix64(distance) ^ item.divergence_deg.to_bits())
            ^ item.intensity_fraction.to_bits()
            ^ u64::from(with_board),
    )
}

/// Whether every lamp of `scene` takes the plan's intensity fraction (all are alike the
/// designed one, [`configured_scene`]), so that light is linear in the fraction and one
/// transport solution serves every fraction of a (distance, divergence).
pub fn shares_intensity(
    scene: &Scene,
    source_index: usize,
    divergence_rad: f64,
) -> Result<bool, uwllf_optics::Error> {
    let full = configured_scene(scene, source_index, 1.0, divergence_rad)?;
    let half = configured_scene(scene, source_index, 0.5, divergence_rad)?;
    Ok(full
        .sources
        .iter()
        .zip(&half.sources)
        .all(|(f, h)| h.unit_intensity_cd() == 0.5 * f.unit_intensity_cd()))
}

/// The most images a plan may have: 1 000 000, over 400 times the paper's Table 3 (2360).
pub const MAX_PLAN_IMAGES: usize = 1_000_000;

/// The three variables of the experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Target distances [m].
    pub distances_m: Vec<f64>,
    /// Intensity fractions (neutral attenuators), in (0, 1].
    pub intensity_fractions: Vec<f64>,
    /// Divergences (stops) [deg].
    pub divergences_deg: Vec<f64>,
}

impl Plan {
    /// Table 3: 0.2–6.0 m every 0.1 m; 1 %, 5.9 %, 21.5 %, 31.5 %, 100 %; 3.8°, 7.6°, 11.4°,
    /// 15.2°, 18.9°, 22.6°, 26.3°, 29.9° — 59 × 5 × 8 = 2360 images.
    pub fn paper() -> Self {
        Plan {
            distances_m: (2..=60).map(|i| f64::from(i) / 10.0).collect(),
            intensity_fractions: vec![0.01, 0.059, 0.215, 0.315, 1.0],
            divergences_deg: vec![3.8, 7.6, 11.4, 15.2, 18.9, 22.6, 26.3, 29.9],
        }
    }

    /// Checks the plan's size (at most [`MAX_PLAN_IMAGES`] images, before any is listed) and
    /// every value.
    pub fn validated(self) -> Result<Self, RenderError> {
        let bad = |quantity, value, unit, range| {
            Err(RenderError::OutOfRange(uwllf_optics::OutOfRange { quantity, value, unit, range }))
        };
        if self.distances_m.is_empty()
            || self.intensity_fractions.is_empty()
            || self.divergences_deg.is_empty()
        {
            return bad("plan size", 0.0, "1", "at least one value of each variable");
        }
        let images = self.image_count();
        if images > MAX_PLAN_IMAGES as u128 {
            return bad(
                "the plan's images",
                images as f64,
                "1",
                "1 … 1000000 (distances × intensities × divergences)",
            );
        }
        for &d in &self.distances_m {
            if !(d.is_finite() && d > 0.0 && d <= uwllf_model::model::MAX_RANGE_M) {
                return bad("distance_m", d, "m", "(0, 10000]");
            }
        }
        for &f in &self.intensity_fractions {
            if !(f.is_finite() && f > 0.0 && f <= 1.0) {
                return bad("intensity_fraction", f, "1", "(0, 1]");
            }
        }
        for &p in &self.divergences_deg {
            if !(p.is_finite() && p > 0.0 && p < 180.0) {
                return bad("divergence_deg", p, "deg", "(0, 180)");
            }
        }
        Ok(self)
    }

    /// The number of images, distances × intensities × divergences (never overflowing).
    pub fn image_count(&self) -> u128 {
        [self.distances_m.len(), self.intensity_fractions.len(), self.divergences_deg.len()]
            .iter()
            .map(|&n| n as u128)
            .product()
    }

    /// The items, distance fastest, then intensity, then divergence.
    pub fn items(&self, seed: u64) -> Vec<Item> {
        let mut out = Vec::new();
        for &p in &self.divergences_deg {
            for &f in &self.intensity_fractions {
                for &d in &self.distances_m {
                    let index = out.len();
                    out.push(Item {
                        index,
                        distance_m: d,
                        intensity_fraction: f,
                        divergence_deg: p,
                        seed: splitmix64(seed ^ index as u64),
                    });
                }
            }
        }
        out
    }
}

/// One image of the plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Item {
    /// Position in the plan.
    pub index: usize,
    /// Target distance [m].
    pub distance_m: f64,
    /// Intensity fraction.
    pub intensity_fraction: f64,
    /// Divergence [deg].
    pub divergence_deg: f64,
    /// The image's noise seed.
    pub seed: u64,
}

impl Item {
    /// The image's file name, e.g. `img-0001_d0.30m_i0.010_p03.8deg.png`.
    pub fn image_name(&self, ext: &str) -> String {
        format!("images/img-{:04}_{}.{ext}", self.index, self.stem())
    }

    /// The exposure record's file name: the exposure time and the DN a lux of image-plane
    /// illuminance gives, for the manifest.
    pub fn record_name(&self) -> String {
        format!("images/img-{:04}_{}.exposure", self.index, self.stem())
    }

    /// The background frame's file name: the same configuration without the board.
    pub fn background_name(&self, ext: &str) -> String {
        format!("images/bg-{:04}_{}.{ext}", self.index, self.stem())
    }

    /// The mask's file name.
    pub fn mask_name(&self) -> String {
        format!("masks/mask-{:04}_{}.png", self.index, self.stem())
    }

    /// The part of the file names that names the configuration.
    pub fn stem(&self) -> String {
        format!("d{:.2}m_i{:.3}_p{:04.1}deg", self.distance_m, self.intensity_fraction, self.divergence_deg)
    }
}

/// Everything fixed across the plan.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// The rig at 100 % intensity (its target range is replaced by each distance).
    pub scene: Scene,
    /// Model options.
    pub options: ModelOptions,
    /// The source whose intensity and divergence the plan varies.
    pub source_index: usize,
    /// The target board (its centre is moved to each distance).
    pub board: Board,
    /// The pool, if any.
    pub pool: Option<Pool>,
    /// Render settings.
    pub settings: RenderSettings,
    /// The sensor.
    pub sensor: Sensor,
    /// `png` or `tif`.
    pub image_ext: &'static str,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunSummary {
    /// Images rendered now.
    pub rendered: usize,
    /// Images found complete and skipped.
    pub skipped: usize,
    /// Items that failed, with the reason.
    pub failed: Vec<(Item, String)>,
}

/// `scene` as one configuration of a plan lights it: the designed source (`source_index`)
/// and every source identical to it — the same level, unit intensity, units, divergence and
/// pulse, such as the paper's two arrays of Eq. 10 — at `fraction` of their unit intensity
/// and with the full divergence `divergence_rad`. The paper's stops and neutral attenuators
/// (Section III) go on every lamp of the rig, not on one array.
pub fn configured_scene(
    scene: &Scene,
    source_index: usize,
    fraction: f64,
    divergence_rad: f64,
) -> Result<Scene, uwllf_optics::Error> {
    let mut scene = scene.clone();
    let designed = scene.sources[source_index].clone();
    let alike = |s: &uwllf_optics::LightSource| {
        s.level() == designed.level()
            && s.unit_intensity_cd() == designed.unit_intensity_cd()
            && s.units() == designed.units()
            && s.divergence_rad() == designed.divergence_rad()
            && s.pulse() == designed.pulse()
    };
    for s in scene.sources.iter_mut().filter(|s| alike(s)) {
        *s = s
            .with_unit_intensity_cd(s.unit_intensity_cd() * fraction)?
            .with_divergence_rad(divergence_rad)?;
    }
    Ok(scene)
}

impl Experiment {
    /// The render scene of `item`.
    pub fn scene_of(&self, item: &Item) -> Result<RenderScene, RenderError> {
        let mut scene = configured_scene(
            &self.scene,
            self.source_index,
            item.intensity_fraction,
            item.divergence_deg.to_radians(),
        )
        .map_err(|e| RenderError::Geometry(e.to_string()))?;
        scene.target =
            scene.target.at_range(item.distance_m).map_err(|e| RenderError::Geometry(e.to_string()))?;
        let model = Model::new(scene, self.options)?;
        let board = Board { centre_m: Vec3::new(0.0, 0.0, item.distance_m), ..self.board };
        RenderScene::new(model, board, self.pool)
    }

    /// Renders, exposes and writes `item` into `dir`. Where the board fills the frame (its
    /// mask has no background ring), the background frame too: the same configuration without
    /// the board, exposed with the image for the same time (the shorter of the two that auto
    /// exposure would give each, so neither clips), with noise of its own.
    pub fn run_item(&self, item: &Item, dir: &Path) -> Result<(), RenderError> {
        let scene = self.scene_of(item)?;
        let image = render(&scene, &self.settings, &uwllf_model::Silent)?;
        let background = if image.mask.data.contains(&image_io::mask::BACKGROUND) {
            None
        } else {
            Some(render(&scene.clone().without_board(), &self.settings, &uwllf_model::Silent)?.luminance)
        };
        self.expose_and_write(item, &scene, &image.luminance, &image.mask, background.as_ref(), "", dir)
    }

    /// Exposes `luminance` (and `background`, the frame without the board, where given) and
    /// writes `item`'s mask, background frame, exposure record (with `record_extra`'s
    /// `key=value` lines) and image into `dir`, the image last.
    #[allow(clippy::too_many_arguments)]
    fn expose_and_write(
        &self,
        item: &Item,
        scene: &RenderScene,
        luminance: &image_io::Gray<f64>,
        mask: &image_io::Gray<u8>,
        background: Option<&image_io::Gray<f64>>,
        record_extra: &str,
        dir: &Path,
    ) -> Result<(), RenderError> {
        let camera = &scene.model.scene().camera;
        let pinhole = Pinhole::new(camera, self.settings.width, self.settings.height);
        let exposure_s = {
            let own = self.sensor.exposure_time_s(luminance, camera, &pinhole);
            background.map_or(own, |b| own.min(self.sensor.exposure_time_s(b, camera, &pinhole)))
        };
        let frame = self.sensor.expose_for(luminance, camera, &pinhole, item.seed, exposure_s);
        let encode = |dn: &image_io::Gray<u16>| match self.image_ext {
            "tif" => image_io::encode_tiff16(dn),
            _ => image_io::encode_png16(dn),
        };
        // Mask, background frame and exposure record first: an item is complete when its image
        // exists, and the image comes last.
        image_io::write_atomic(&dir.join(item.mask_name()), &image_io::encode_png8(mask)?)?;
        let scene_contrast = match background {
            None => mask_contrast(luminance, mask),
            Some(b) => {
                let seed = splitmix64(item.seed ^ BACKGROUND_STREAM);
                let bg = self.sensor.expose_for(b, camera, &pinhole, seed, exposure_s);
                image_io::write_atomic(&dir.join(item.background_name(self.image_ext)), &encode(&bg.dn)?)?;
                contrast_against(luminance, b, mask)
            }
        };
        let dn_per_lx = frame.exposure_s * self.sensor.responsivity_e_per_lx_s * frame.gain_dn_per_e;
        let record = format!(
            "exposure_s={}\ndn_per_lx={dn_per_lx}\nscene_contrast={}\nbackground_image={}\n{record_extra}",
            frame.exposure_s,
            scene_contrast.map_or(String::new(), |c| c.to_string()),
            if background.is_some() { item.background_name(self.image_ext) } else { String::new() }
        );
        image_io::write_atomic(&dir.join(item.record_name()), record.as_bytes())?;
        image_io::write_atomic(&dir.join(item.image_name(self.image_ext)), &encode(&frame.dn)?)?;
        Ok(())
    }

    /// The transport solution of the configuration `scene` (at `fraction` of the lamps'
    /// intensity; `with_board` false: the frame without the board), from `dir`'s `transport/`
    /// where an earlier run left it whole, else traced by `transport` and written there.
    /// Returns the luminance and the names of its file and its standard error's.
    fn transport_solution(
        &self,
        transport: &dyn Transport,
        scene: &RenderScene,
        name: &str,
        key: u64,
        dir: &Path,
    ) -> Result<TransportSolution, RenderError> {
        let (w, h) = (self.settings.width, self.settings.height);
        let files = (format!("{TRANSPORT_DIR}/lum_{name}.npy"), format!("{TRANSPORT_DIR}/err_{name}.npy"));
        let read =
            |f: &str| image_io::read_npy_f64(&dir.join(f)).ok().filter(|g| (g.width, g.height) == (w, h));
        if let (Some(luminance), Some(_)) = (read(&files.0), read(&files.1)) {
            return Ok(TransportSolution { luminance, files });
        }
        let (luminance, stderr) = transport.luminance(scene, w, h, key).map_err(RenderError::Transport)?;
        // The error image first: a solution is whole when its luminance exists.
        image_io::write_atomic(&dir.join(&files.1), &image_io::encode_npy_f64(&stderr))?;
        image_io::write_atomic(&dir.join(&files.0), &image_io::encode_npy_f64(&luminance))?;
        Ok(TransportSolution { luminance, files })
    }

    /// Makes `group`'s items (one distance and divergence, the given intensity fractions) by
    /// photon transport: where [`shares_intensity`], one solution at full intensity, scaled by
    /// each fraction (light is linear in the lamps' intensity); the background frame, where
    /// the board fills the frame, is one solution a divergence (without the board the scene
    /// does not depend on the distance), kept in `backgrounds`.
    fn run_transport_group(
        &self,
        transport: &dyn Transport,
        group: &[&Item],
        backgrounds: &mut std::collections::HashMap<(u64, u64), TransportSolution>,
        dir: &Path,
    ) -> Vec<(Item, Result<(), RenderError>)> {
        let first = group[0];
        let shared = match shares_intensity(&self.scene, self.source_index, first.divergence_deg.to_radians())
        {
            Ok(shared) => shared,
            Err(e) => {
                return group.iter().map(|i| (**i, Err(RenderError::Geometry(e.to_string())))).collect();
            }
        };
        let mut out = Vec::with_capacity(group.len());
        let mut solved: Option<(f64, TransportSolution, image_io::Gray<u8>, RenderScene)> = None;
        for item in group {
            let result = (|| -> Result<(), RenderError> {
                let solve_at = if shared { 1.0 } else { item.intensity_fraction };
                if solved.as_ref().is_none_or(|(f, ..)| *f != solve_at) {
                    let at = Item { intensity_fraction: solve_at, ..**item };
                    let scene = self.scene_of(&at)?;
                    let mask = crate::render::target_mask(&scene, &self.settings);
                    let key = transport_key(&at, true);
                    let solution = self.transport_solution(transport, &scene, &at.stem(), key, dir)?;
                    solved = Some((solve_at, solution, mask, scene));
                }
                let (solve_at, solution, mask, scene) = solved.as_ref().expect("solved above");
                let scale = item.intensity_fraction / solve_at;
                let scaled = |g: &image_io::Gray<f64>| image_io::Gray {
                    width: g.width,
                    height: g.height,
                    data: g.data.iter().map(|v| v * scale).collect(),
                };
                let background = if mask.data.contains(&image_io::mask::BACKGROUND) {
                    None
                } else {
                    let k = (item.divergence_deg.to_bits(), solve_at.to_bits());
                    if let std::collections::hash_map::Entry::Vacant(slot) = backgrounds.entry(k) {
                        let at = Item { intensity_fraction: *solve_at, ..**item };
                        let open = scene.clone().without_board();
                        let name = format!("bg_i{:.3}_p{:04.1}deg", solve_at, item.divergence_deg);
                        slot.insert(self.transport_solution(
                            transport,
                            &open,
                            &name,
                            transport_key(&at, false),
                            dir,
                        )?);
                    }
                    Some(&backgrounds[&k])
                };
                let record = format!(
                    "luminance_npy={}\nstderr_npy={}\nluminance_scale={scale}\nbackground_luminance_npy={}\n",
                    solution.files.0,
                    solution.files.1,
                    background.map_or(String::new(), |b| b.files.0.clone())
                );
                self.expose_and_write(
                    item,
                    scene,
                    &scaled(&solution.luminance),
                    mask,
                    background.map(|b| scaled(&b.luminance)).as_ref(),
                    &record,
                    dir,
                )
            })();
            out.push((**item, result));
        }
        out
    }

    /// Runs every item of `plan` not already complete in `dir` with the renderer, then writes
    /// `manifest.csv` (and `errors.csv` for failed items).
    pub fn run(
        &self,
        plan: &Plan,
        seed: u64,
        dir: &Path,
        progress: &dyn Progress,
    ) -> Result<RunSummary, RenderError> {
        self.run_with(plan, seed, dir, progress, None)
    }

    /// [`Experiment::run`] with the scene luminance made by `transport` instead of the
    /// renderer where one is given: the items of one (distance, divergence) are made together
    /// from one solution (see `run_transport_group`), the solutions kept in `transport/` so
    /// that a resumed run does not trace them again, and the manifest gains the columns
    /// [`TRANSPORT_COLUMNS`].
    pub fn run_with(
        &self,
        plan: &Plan,
        seed: u64,
        dir: &Path,
        progress: &dyn Progress,
        transport: Option<&dyn Transport>,
    ) -> Result<RunSummary, RenderError> {
        let subs: &[&str] =
            if transport.is_some() { &["images", "masks", TRANSPORT_DIR] } else { &["images", "masks"] };
        for sub in subs {
            std::fs::create_dir_all(dir.join(sub)).map_err(|e| {
                RenderError::Image(image_io::ImageError::Io { path: dir.join(sub), message: e.to_string() })
            })?;
        }
        let items = plan.items(seed);
        let mut summary = RunSummary::default();
        let done = completed(dir);
        let log_path = dir.join(COMPLETED);
        let io = |e: std::io::Error| {
            RenderError::Image(image_io::ImageError::Io { path: log_path.clone(), message: e.to_string() })
        };
        let mut log = std::fs::OpenOptions::new().create(true).append(true).open(&log_path).map_err(io)?;
        let size = |name: String| {
            std::fs::symlink_metadata(dir.join(name)).ok().filter(|m| m.is_file()).map(|m| m.len())
        };
        let complete = |item: &Item| {
            let image = item.image_name(self.image_ext);
            let background = item.background_name(self.image_ext);
            done.get(&item.index).is_some_and(|c| {
                c.image == image
                    && size(image.clone()) == Some(c.image_bytes)
                    && size(item.mask_name()) == Some(c.mask_bytes)
                    && c.background_bytes.is_none_or(|b| size(background.clone()) == Some(b))
            })
        };
        // The items made together: one each for the renderer; one (distance, divergence) each,
        // in the plan's order of their first item, for the transport.
        let mut groups: Vec<Vec<&Item>> = Vec::new();
        let mut group_of: std::collections::HashMap<(u64, u64), usize> = std::collections::HashMap::new();
        for item in &items {
            let key = (item.distance_m.to_bits(), item.divergence_deg.to_bits());
            match (transport, group_of.get(&key)) {
                (Some(_), Some(&g)) => groups[g].push(item),
                _ => {
                    group_of.insert(key, groups.len());
                    groups.push(vec![item]);
                }
            }
        }
        let mut backgrounds = std::collections::HashMap::new();
        let mut finished = 0;
        for group in groups {
            let todo: Vec<&Item> = group.iter().copied().filter(|i| !complete(i)).collect();
            summary.skipped += group.len() - todo.len();
            let results = match (transport, todo.as_slice()) {
                (_, []) => vec![],
                (None, [item]) => vec![(**item, self.run_item(item, dir))],
                (None, _) => unreachable!("the renderer's groups are single items"),
                (Some(t), _) => self.run_transport_group(t, &todo, &mut backgrounds, dir),
            };
            for (item, result) in results {
                match result {
                    Ok(()) => {
                        summary.rendered += 1;
                        let image = item.image_name(self.image_ext);
                        let line = format!(
                            "{}\t{image}\t{}\t{}\t{}\n",
                            item.index,
                            size(image.clone()).unwrap_or(0),
                            size(item.mask_name()).unwrap_or(0),
                            size(item.background_name(self.image_ext)).map_or("-".into(), |b| b.to_string())
                        );
                        std::io::Write::write_all(&mut log, line.as_bytes())
                            .and_then(|()| std::io::Write::flush(&mut log))
                            .map_err(io)?;
                    }
                    Err(e) => summary.failed.push((item, e.to_string())),
                }
            }
            finished += group.len();
            progress.advance(finished, items.len());
        }
        // The manifest: the columns the analysis needs, then the seed, the exposure (a
        // calibrated camera's `dn_per_lx` turns DN into received illuminance, docs/model.md §7's
        // energy), the truth of the image (the contrast of its noise-free scene luminance) and
        // the sensor's black level.
        let columns: Vec<&str> = match transport {
            None => MANIFEST_COLUMNS.to_vec(),
            Some(_) => MANIFEST_COLUMNS.iter().chain(&TRANSPORT_COLUMNS).copied().collect(),
        };
        let mut manifest = Manifest::new(dir.to_path_buf(), &columns);
        for item in &items {
            if summary.failed.iter().any(|(f, _)| f.index == item.index) {
                continue;
            }
            let record = std::fs::read_to_string(dir.join(item.record_name())).unwrap_or_default();
            let value = |key: &str| {
                record
                    .lines()
                    .find_map(|l| l.strip_prefix(key).and_then(|v| v.strip_prefix('=')))
                    .unwrap_or("")
                    .to_string()
            };
            manifest
                .push(
                    &item.image_name(self.image_ext),
                    &item.mask_name(),
                    item.distance_m,
                    item.intensity_fraction,
                    item.divergence_deg,
                    [
                        item.seed.to_string(),
                        value("exposure_s"),
                        value("dn_per_lx"),
                        value("scene_contrast"),
                        self.sensor.black_level_dn.to_string(),
                        value("background_image"),
                    ]
                    .into_iter()
                    .chain(columns[MANIFEST_COLUMNS.len()..].iter().map(|c| value(c)))
                    .collect(),
                )
                .map_err(|e| RenderError::Manifest { line: e.line, image: e.image, message: e.message })?;
        }
        let manifest = manifest.to_csv();
        image_io::write_atomic(&dir.join("manifest.csv"), manifest.as_bytes())?;
        if !summary.failed.is_empty() {
            let mut errors = String::from("index,distance_m,intensity_fraction,divergence_deg,error\n");
            for (item, e) in &summary.failed {
                let e = e.replace('"', "'");
                writeln!(
                    errors,
                    "{},{},{},{},\"{e}\"",
                    item.index, item.distance_m, item.intensity_fraction, item.divergence_deg
                )
                .expect("writing to a String");
            }
            image_io::write_atomic(&dir.join("errors.csv"), errors.as_bytes())?;
        }
        Ok(summary)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_configuration_lights_every_lamp_identical_to_the_designed_one() {
        use uwllf_optics::paper;
        // The paper's two arrays (Eq. 10) and a third, different lamp.
        let array = paper::source(0.135, 3.28e4).with_units(4).unwrap();
        let other = paper::source(0.3, 1e3);
        let scene =
            paper::scene_with(paper::water(paper::ALBEDO), vec![array.clone(), array.clone(), other.clone()]);
        let lit = configured_scene(&scene, 0, 0.215, 7.6f64.to_radians()).unwrap();
        for s in &lit.sources[..2] {
            assert_eq!(s.unit_intensity_cd(), 3.28e4 * 0.215);
            assert_eq!(s.divergence_rad(), 7.6f64.to_radians());
            assert_eq!(s.units(), 4);
        }
        assert_eq!(lit.sources[2], other);
    }

    #[test]
    fn paper_plan_has_2360_items() {
        let p = Plan::paper().validated().unwrap();
        let items = p.items(1);
        assert_eq!(items.len(), 59 * 5 * 8);
        assert_eq!(items[0].distance_m, 0.2);
        assert_eq!(items[58].distance_m, 6.0);
        assert_eq!(items[59].intensity_fraction, 0.059);
        assert_eq!(items[0].image_name("png"), "images/img-0000_d0.20m_i0.010_p03.8deg.png");
        // Seeds differ and are reproducible.
        assert_ne!(items[0].seed, items[1].seed);
        assert_eq!(Plan::paper().items(1)[7].seed, items[7].seed);
        assert!(Plan { distances_m: vec![-1.0], ..Plan::paper() }.validated().is_err());
    }
}
