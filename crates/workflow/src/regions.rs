//! The target and background means of an image by photon transport, without the image
//! (`--regions-only` of `uwllf montecarlo` and of the experiment's simulation,
//! [`crate::experiment::simulate`]; docs/model.md §9 "Regions only"): paths go through the pixels of the target
//! region and of its background ring only ([`uwllf_montecarlo::region`]), each region run to
//! its own relative standard error, and the contrast `C = (L_T' − L_B) / L_B` of Eq. 7 follows
//! with its error propagated. Where the board fills the frame and there is no ring, the
//! background is the same target pixels in the scene without the board (the paper's
//! near-range background, docs/model.md §9). A rendered frame's two means are taken on the
//! same way from the frame's own paths through them ([`take_on_frame`]).

use serde::{Deserialize, Serialize};
use uwllf_montecarlo::estimate::mix;
use uwllf_montecarlo::image::{Region, RegionSums};
use uwllf_montecarlo::region::{
    RING_REGION_STREAM, RegionEffort, TARGET_REGION_STREAM, region_estimate, region_estimate_from,
};
use uwllf_montecarlo::{Estimate, LineOfSightEstimate, McScene, RayEstimate, TraceSettings, Tracer};
use uwllf_optics::Pinhole;

use crate::error::{Error, Result};
use crate::paths::check_paths;
use crate::transport::MAX_LINE_PATHS;

/// Paths of a region's first round when it runs to a target error: enough for a first
/// standard error to plan the next round by.
pub const PILOT_PATHS: u64 = 4096;
/// The most paths a region may take: the line-of-sight cap of `uwllf montecarlo`.
pub const MAX_PATHS: u64 = MAX_LINE_PATHS;

/// The effort flags (paths a region, or `--target-error` up to `--max-paths`).
/// `paths_flag` names the fixed-paths flag in messages (`--samples` or `--paths`).
pub fn effort(
    paths_flag: &str,
    samples: Option<u64>,
    target_error: f64,
    max_paths: u64,
) -> Result<RegionEffort> {
    if let Some(s) = samples {
        check_paths(paths_flag, "a region", s, MAX_PATHS)?;
        return Ok(RegionEffort::Fixed(s));
    }
    if !(target_error.is_finite() && target_error > 0.0 && target_error < 1.0) {
        return Err(Error::InvalidOption(format!(
            "--target-error must be a relative standard error in (0, 1), got {target_error}"
        )));
    }
    if !(PILOT_PATHS..=MAX_PATHS).contains(&max_paths) {
        return Err(Error::InvalidOption(format!(
            "--max-paths must lie in {PILOT_PATHS} … {MAX_PATHS} paths a region, got {max_paths}"
        )));
    }
    Ok(RegionEffort::Target { relative: target_error, pilot: PILOT_PATHS, max_paths })
}

/// The effort as a run's option record, the fixed paths under `paths_flag`.
pub fn effort_options(e: &RegionEffort, paths_flag: &'static str) -> Vec<(&'static str, String)> {
    match *e {
        RegionEffort::Fixed(s) => vec![(paths_flag, s.to_string())],
        RegionEffort::Target { relative, max_paths, .. } => {
            vec![("--target-error", relative.to_string()), ("--max-paths", max_paths.to_string())]
        }
    }
}

/// Where the background mean comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BackgroundFrom {
    /// The ring of pixels around the target.
    Ring,
    /// The target's pixels in the scene without the board (the board fills the frame).
    NoBoard,
}

/// The two region means of one scene.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Regions {
    /// The target region: `L_T + L(0, r0)` averaged over its pixels [cd/m²].
    pub target: RayEstimate,
    /// The background [cd/m²].
    pub background: RayEstimate,
    /// Where the background comes from.
    pub background_from: BackgroundFrom,
    /// Pixels of the target region.
    pub target_pixels: usize,
    /// Pixels the background was taken over.
    pub background_pixels: usize,
}

impl Regions {
    /// The contrast with its first-order standard error (the regions are independent runs);
    /// `None` without background light.
    pub fn contrast(&self) -> Option<Estimate> {
        LineOfSightEstimate { with_target: self.target, background: self.background, blocked: None }
            .contrast()
    }

    /// Paths traced in all.
    pub fn paths(&self) -> u64 {
        self.target.samples + self.background.samples
    }

    /// The target and background means with their errors, `scale` times (light is linear in
    /// the lamps' intensity).
    pub fn means_scaled(&self, scale: f64) -> (Estimate, Estimate) {
        let s = |e: Estimate| Estimate { mean: scale * e.mean, stderr: scale * e.stderr };
        (s(self.target.total), s(self.background.total))
    }
}

/// The mask label of every pixel of `pinhole` (row-major): the target, the background ring
/// (the board scaled by [`uwllf_montecarlo::image::RING_SCALE`]) and the rest, as
/// `uwllf_imageio::mask` writes them (`regions.png` of `uwllf montecarlo`, the `regions` of
/// Python's `uwllf.montecarlo`).
pub fn labels(pinhole: &Pinhole, board: Option<&uwllf_optics::Board>) -> Vec<u8> {
    labels_of(&uwllf_montecarlo::image::regions(pinhole, board))
}

/// [`labels`] of regions already found.
pub fn labels_of(regions: &[uwllf_montecarlo::image::Region]) -> Vec<u8> {
    use uwllf_montecarlo::image::Region;
    regions
        .iter()
        .map(|r| match r {
            Region::Target => uwllf_imageio::mask::TARGET,
            Region::BackgroundRing => uwllf_imageio::mask::BACKGROUND,
            Region::Other => uwllf_imageio::mask::IGNORED,
        })
        .collect()
}

/// The pixels (row-major `y · width + x`) whose label in `labels` is `label`.
pub fn pixels_labelled(labels: &[u8], label: u8) -> Vec<u32> {
    (0..labels.len() as u32).filter(|&i| labels[i as usize] == label).collect()
}

/// Estimates the regions of `with_board` (the target's pixels `target`, the ring's `ring`);
/// with no ring, the background over `target` in `open()`, the scene without the board. The
/// streams are keyed by `key` (one a scene, so that two scenes never share paths).
/// `progress(note)` after each round of batches.
#[allow(clippy::too_many_arguments)]
pub fn solve(
    with_board: &McScene,
    open: impl FnOnce() -> Result<McScene>,
    pinhole: &Pinhole,
    target: &[u32],
    ring: &[u32],
    trace: TraceSettings,
    effort: RegionEffort,
    seed: u64,
    key: u64,
    progress: &dyn Fn(&str),
) -> Result<Regions> {
    if target.is_empty() {
        return Err(Error::InvalidOption(
            "the board covers no pixel's centre: the target region is empty (a larger --resolution or a nearer board)"
                .into(),
        ));
    }
    let report = |what: &'static str| {
        move |paths: u64, err: f64| progress(&format!("{what} {paths} paths ±{:.1} %", 100.0 * err))
    };
    let stream = |s: u64| if key == 0 { s } else { mix(key ^ s) };
    let tracer = Tracer::new(with_board, trace);
    let t = region_estimate(
        &tracer,
        pinhole,
        target,
        effort,
        seed,
        stream(TARGET_REGION_STREAM),
        report("target"),
    );
    let (background, from, pixels) = if ring.is_empty() {
        let open = open()?;
        let tracer = Tracer::new(&open, trace);
        let b = region_estimate(
            &tracer,
            pinhole,
            target,
            effort,
            seed,
            stream(RING_REGION_STREAM),
            report("background without the board"),
        );
        (b, BackgroundFrom::NoBoard, target.len())
    } else {
        let b =
            region_estimate(&tracer, pinhole, ring, effort, seed, stream(RING_REGION_STREAM), report("ring"));
        (b, BackgroundFrom::Ring, ring.len())
    };
    Ok(Regions {
        target: t,
        background,
        background_from: from,
        target_pixels: target.len(),
        background_pixels: pixels,
    })
}

/// A rendered frame's target and background-ring means, each taken on from the frame's paths
/// through its pixels (`frame`, [`uwllf_montecarlo::image::McImage::region_sums`]) by paths
/// through those pixels only, under `effort` (the frame's paths count towards a goal and its
/// cap): `uwllf montecarlo --target-error` on an image. `regions` is the frame's, one a pixel;
/// a region without pixels gives `None`. `progress(note)` after each round of batches.
pub fn take_on_frame(
    tracer: &Tracer,
    pinhole: &Pinhole,
    regions: &[Region],
    frame: &RegionSums,
    effort: RegionEffort,
    seed: u64,
    progress: &dyn Fn(&str),
) -> (Option<RayEstimate>, Option<RayEstimate>) {
    let labels = labels_of(regions);
    let one = |label: u8, start, stream, what: &'static str| {
        let pixels = pixels_labelled(&labels, label);
        (!pixels.is_empty()).then(|| {
            let report =
                |paths: u64, err: f64| progress(&format!("{what} {paths} paths ±{:.1} %", 100.0 * err));
            region_estimate_from(tracer, pinhole, &pixels, effort, seed, stream, start, report)
        })
    };
    (
        one(uwllf_imageio::mask::TARGET, frame.target, TARGET_REGION_STREAM, "target"),
        one(uwllf_imageio::mask::BACKGROUND, frame.ring, RING_REGION_STREAM, "ring"),
    )
}
