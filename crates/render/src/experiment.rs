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
use crate::render::{RenderScene, RenderSettings, render};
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
    for sub in ["images", "masks"] {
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
        let bad =
            |quantity, value, unit, range| Err(RenderError::OutOfRange { quantity, value, unit, range });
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

    fn stem(&self) -> String {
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
            Some(render(&scene.clone().without_board(), &self.settings, &uwllf_model::Silent)?)
        };
        let camera = &scene.model.scene().camera;
        let pinhole = Pinhole::new(camera, self.settings.width, self.settings.height);
        let exposure_s = {
            let own = self.sensor.exposure_time_s(&image.luminance, camera, &pinhole);
            background
                .as_ref()
                .map_or(own, |b| own.min(self.sensor.exposure_time_s(&b.luminance, camera, &pinhole)))
        };
        let frame = self.sensor.expose_for(&image.luminance, camera, &pinhole, item.seed, exposure_s);
        let encode = |dn: &image_io::Gray<u16>| match self.image_ext {
            "tif" => image_io::encode_tiff16(dn),
            _ => image_io::encode_png16(dn),
        };
        // Mask, background frame and exposure record first: an item is complete when its image
        // exists, and the image comes last.
        image_io::write_atomic(&dir.join(item.mask_name()), &image_io::encode_png8(&image.mask)?)?;
        let scene_contrast = match &background {
            None => image.mask_contrast(),
            Some(b) => {
                let seed = splitmix64(item.seed ^ BACKGROUND_STREAM);
                let bg = self.sensor.expose_for(&b.luminance, camera, &pinhole, seed, exposure_s);
                image_io::write_atomic(&dir.join(item.background_name(self.image_ext)), &encode(&bg.dn)?)?;
                image.contrast_against(b)
            }
        };
        let dn_per_lx = frame.exposure_s * self.sensor.responsivity_e_per_lx_s * frame.gain_dn_per_e;
        let record = format!(
            "exposure_s={}\ndn_per_lx={dn_per_lx}\nscene_contrast={}\nbackground_image={}\n",
            frame.exposure_s,
            scene_contrast.map_or(String::new(), |c| c.to_string()),
            if background.is_some() { item.background_name(self.image_ext) } else { String::new() }
        );
        image_io::write_atomic(&dir.join(item.record_name()), record.as_bytes())?;
        image_io::write_atomic(&dir.join(item.image_name(self.image_ext)), &encode(&frame.dn)?)?;
        Ok(())
    }

    /// Runs every item of `plan` not already complete in `dir`, then writes `manifest.csv`
    /// (and `errors.csv` for failed items).
    pub fn run(
        &self,
        plan: &Plan,
        seed: u64,
        dir: &Path,
        progress: &dyn Progress,
    ) -> Result<RunSummary, RenderError> {
        for sub in ["images", "masks"] {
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
        for (k, item) in items.iter().enumerate() {
            let image = item.image_name(self.image_ext);
            let background = item.background_name(self.image_ext);
            let complete = done.get(&item.index).is_some_and(|c| {
                c.image == image
                    && size(image.clone()) == Some(c.image_bytes)
                    && size(item.mask_name()) == Some(c.mask_bytes)
                    && c.background_bytes.is_none_or(|b| size(background.clone()) == Some(b))
            });
            if complete {
                summary.skipped += 1;
            } else {
                match self.run_item(item, dir) {
                    Ok(()) => {
                        summary.rendered += 1;
                        let line = format!(
                            "{}\t{image}\t{}\t{}\t{}\n",
                            item.index,
                            size(image.clone()).unwrap_or(0),
                            size(item.mask_name()).unwrap_or(0),
                            size(background.clone()).map_or("-".into(), |b| b.to_string())
                        );
                        std::io::Write::write_all(&mut log, line.as_bytes())
                            .and_then(|()| std::io::Write::flush(&mut log))
                            .map_err(io)?;
                    }
                    Err(e) => summary.failed.push((*item, e.to_string())),
                }
            }
            progress.advance(k + 1, items.len());
        }
        // The manifest: the columns the analysis needs, then the seed, the exposure (a
        // calibrated camera's `dn_per_lx` turns DN into received illuminance, docs/model.md §7's
        // energy), the truth of the image (the contrast of its noise-free scene luminance) and
        // the sensor's black level.
        let mut manifest = Manifest::new(dir.to_path_buf(), &MANIFEST_COLUMNS);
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
                    vec![
                        item.seed.to_string(),
                        value("exposure_s"),
                        value("dn_per_lx"),
                        value("scene_contrast"),
                        self.sensor.black_level_dn.to_string(),
                        value("background_image"),
                    ],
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
