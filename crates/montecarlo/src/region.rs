//! The mean luminance of an image region estimated directly (issue 13, `--regions-only`):
//! paths through points drawn uniformly over the region's pixels, instead of every pixel of
//! the image, so that all paths go where the contrast of Eq. 7 needs them (the target and its
//! background ring; docs/model.md §9 "Regions only").
//!
//! A region's mean is the mean of its pixels' luminances, each the mean over the pixel's area
//! (what [`crate::image::region_mean`] takes of a rendered image): a path picks one of the
//! region's `n` pixels uniformly (probability `1/n`) and a point uniformly inside it, so its
//! value is an unbiased sample of exactly that mean. Path `k` of round `r` draws from the
//! stream keyed (seed, [`round_stream`]`(stream, r)`, k), so a run is the same on any number
//! of threads and a longer run extends a shorter one.

use rand::Rng;
use uwllf_optics::{Pinhole, Vec3};

use crate::estimate::{BATCH, Sums, mix, run_samples};
use crate::line_of_sight::RayEstimate;
use crate::tracer::Tracer;

/// The stream of a region's target region (any constant apart from the pixels' `y·w + x`).
pub const TARGET_REGION_STREAM: u64 = 0x7467_742d_7265_6769; // "tgt-regi"
/// The stream of a region's background ring.
pub const RING_REGION_STREAM: u64 = 0x7269_6e67_2d72_6567; // "ring-reg"

/// The stream of round `round` of a run keyed `stream` (round 0 is `stream` itself).
pub fn round_stream(stream: u64, round: u64) -> u64 {
    if round == 0 { stream } else { mix(stream ^ mix(round)) }
}

/// Sums of `paths` paths through points uniform over `pixels` (row-major indices
/// `y · width + x` of `pinhole`'s image) from the camera at the origin, on all cores, in
/// stream `stream`; `report` sees the sums after each round of batches.
pub fn region_sums(
    tracer: &Tracer,
    pinhole: &Pinhole,
    pixels: &[u32],
    paths: u64,
    seed: u64,
    stream: u64,
    report: impl FnMut(&Sums),
) -> Sums {
    if pixels.is_empty() {
        return Sums::default();
    }
    let w = pinhole.width;
    let n = pixels.len() as f64;
    run_samples(
        paths,
        seed,
        stream,
        |rng, _| {
            let pick = ((rng.random::<f64>() * n) as usize).min(pixels.len() - 1);
            let p = pixels[pick];
            let (x, y) = (p % w, p / w);
            let (du, dv): (f64, f64) = (rng.random(), rng.random());
            let direction = pinhole.ray(f64::from(x) + du, f64::from(y) + dv);
            tracer.radiance(Vec3::ZERO, direction, rng)
        },
        report,
    )
}

/// How long a region's run goes on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RegionEffort {
    /// Exactly this many paths.
    Fixed(u64),
    /// Rounds until the mean's relative standard error is at most `relative`, starting with
    /// `pilot` paths and stopping at `max_paths`.
    Target {
        /// The relative standard error to reach.
        relative: f64,
        /// Paths of the first round.
        pilot: u64,
        /// The most paths the run may take.
        max_paths: u64,
    },
}

/// A round extends a run at most this many times over (a first error is itself uncertain)
/// and at least [`MIN_GROWTH`] times, so that rounds do not crawl.
const MAX_GROWTH: f64 = 4.0;
/// See [`MAX_GROWTH`].
const MIN_GROWTH: f64 = 0.25;

/// The region's mean luminance [cd/m²] by [`region_sums`] in rounds under `effort`;
/// `report(paths so far, relative error so far)` after each round of batches.
pub fn region_estimate(
    tracer: &Tracer,
    pinhole: &Pinhole,
    pixels: &[u32],
    effort: RegionEffort,
    seed: u64,
    stream: u64,
    report: impl FnMut(u64, f64),
) -> RayEstimate {
    region_estimate_from(tracer, pinhole, pixels, effort, seed, stream, Sums::default(), report)
}

/// [`region_estimate`] taken on from the sums `start` of paths already traced through the
/// region's pixels (a rendered frame's, [`crate::image::McImage::region_sums`]): each of
/// those is a sample of the same mean, a pixel's paths being its share of the region's, so
/// they count towards the goal and stand in for the pilot; `RegionEffort::Fixed(n)` traces
/// `n` more. A frame's paths are stratified by pixel, so the error they give is if anything
/// too large.
#[allow(clippy::too_many_arguments)]
pub fn region_estimate_from(
    tracer: &Tracer,
    pinhole: &Pinhole,
    pixels: &[u32],
    effort: RegionEffort,
    seed: u64,
    stream: u64,
    start: Sums,
    mut report: impl FnMut(u64, f64),
) -> RayEstimate {
    let mut total = start;
    let run = |paths: u64, round: u64, total: &mut Sums, report: &mut dyn FnMut(u64, f64)| {
        let before = *total;
        let sums = region_sums(tracer, pinhole, pixels, paths, seed, round_stream(stream, round), |s| {
            let mut so_far = before;
            so_far.merge(s);
            report(so_far.n, so_far.estimate(6).relative_error());
        });
        total.merge(&sums);
    };
    match effort {
        RegionEffort::Fixed(n) => run(n, 0, &mut total, &mut report),
        RegionEffort::Target { relative, pilot, max_paths } => {
            if total.n == 0 {
                run(pilot.min(max_paths), 0, &mut total, &mut report);
            }
            for round in 1.. {
                let e = total.estimate(6);
                let have = total.n;
                if pixels.is_empty() || e.relative_error() <= relative || have >= max_paths {
                    break;
                }
                // σ ∝ 1/√n: the paths that bring the error to the goal, a tenth more for luck.
                let need = (e.relative_error() / relative).powi(2) * 1.1;
                let more =
                    (have as f64 * (need - 1.0)).clamp(MIN_GROWTH * have as f64, MAX_GROWTH * have as f64);
                let more = (more as u64).div_ceil(BATCH) * BATCH;
                let more = more.min(max_paths - have).max(1);
                run(more, round, &mut total, &mut report);
            }
        }
    }
    RayEstimate::from_sums(&total)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::McScene;
    use crate::TraceSettings;
    use crate::image::{Region, region_mean, regions, render};
    use uwllf_optics::{Board, Pattern, paper};

    fn scene() -> (McScene, Pinhole) {
        let case = paper::design_case();
        let board = Board {
            centre_m: Vec3::new(0.0, 0.0, paper::DESIGN_RANGE_M),
            width_m: 0.54,
            height_m: 0.45,
            tilt_rad: 0.0,
            reflectance: 0.8,
            pattern: Pattern::Plain,
        };
        let scene = McScene::new(
            case.water.clone(),
            &case.sources,
            case.camera.exposure_s(),
            Some(board),
            None,
            None,
        )
        .unwrap();
        let pinhole = Pinhole::new(&case.camera, 16, 12);
        (scene, pinhole)
    }

    /// The direct estimate of each region's mean agrees with the mean of the rendered image's
    /// pixels over the region within 3 standard errors of their difference (both are
    /// unbiased estimates of the same mean; the chance of a false alarm is 0.27 % a region).
    #[test]
    fn region_means_agree_with_the_image() {
        let (scene, pinhole) = scene();
        let tracer = Tracer::new(&scene, TraceSettings::new(3, crate::Strategies::default()).unwrap());
        let image = render(&tracer, &pinhole, 32, 11, || {});
        let labels = regions(&pinhole, scene.board());
        for (region, stream) in
            [(Region::Target, TARGET_REGION_STREAM), (Region::BackgroundRing, RING_REGION_STREAM)]
        {
            let pixels: Vec<u32> =
                (0..labels.len() as u32).filter(|&i| labels[i as usize] == region).collect();
            assert!(!pixels.is_empty(), "{region:?} has pixels");
            let full = region_mean(&image, &labels, region).unwrap();
            let direct = region_estimate(
                &tracer,
                &pinhole,
                &pixels,
                RegionEffort::Fixed(32_768),
                5,
                stream,
                |_, _| {},
            )
            .total;
            let sigma = (full.stderr.powi(2) + direct.stderr.powi(2)).sqrt();
            assert!(
                (full.mean - direct.mean).abs() <= 3.0 * sigma,
                "{region:?}: image {full:?}, direct {direct:?}"
            );
            assert!(direct.relative_error() < 0.1, "{region:?}: {direct:?}");
        }
    }

    /// A run to a target error reaches it (or its cap), in whole rounds, and is the same on a
    /// second run.
    #[test]
    fn a_run_to_a_target_error_reaches_it_deterministically() {
        let (scene, pinhole) = scene();
        let tracer = Tracer::new(&scene, TraceSettings::new(3, crate::Strategies::default()).unwrap());
        let labels = regions(&pinhole, scene.board());
        let pixels: Vec<u32> =
            (0..labels.len() as u32).filter(|&i| labels[i as usize] == Region::Target).collect();
        let effort = RegionEffort::Target { relative: 0.05, pilot: 512, max_paths: 200_000 };
        let run = || region_estimate(&tracer, &pinhole, &pixels, effort, 3, TARGET_REGION_STREAM, |_, _| {});
        let a = run();
        assert!(a.total.relative_error() <= 0.05, "{a:?}");
        assert!(a.samples > 512, "more than the pilot: {}", a.samples);
        assert_eq!(a, run());
        let capped = RegionEffort::Target { relative: 1e-6, pilot: 1024, max_paths: 4096 };
        let b = region_estimate(&tracer, &pinhole, &pixels, capped, 3, TARGET_REGION_STREAM, |_, _| {});
        assert_eq!(b.samples, 4096);
    }
    /// A frame rendered with its regions keeps their paths' sums: the mean of those is the
    /// mean of the region's pixels (each pixel has as many paths), and a region taken on from
    /// them reaches its goal with more paths, agrees with an independent direct run within 3
    /// standard errors, and is the same on a second run.
    #[test]
    fn a_region_is_taken_on_from_the_frames_paths() {
        let (scene, pinhole) = scene();
        let tracer = Tracer::new(&scene, TraceSettings::new(3, crate::Strategies::default()).unwrap());
        let labels = regions(&pinhole, scene.board());
        let image =
            crate::image::render_until(&tracer, &pinhole, 8, 11, Some(&labels), || {}, || false).unwrap();
        let frame = image.region_sums.expect("the regions' sums");
        assert_eq!(image.luminance, render(&tracer, &pinhole, 8, 11, || {}).luminance, "the same image");
        let pixels: Vec<u32> =
            (0..labels.len() as u32).filter(|&i| labels[i as usize] == Region::Target).collect();
        assert_eq!(frame.target.n, 8 * pixels.len() as u64);
        let of_pixels = region_mean(&image, &labels, Region::Target).unwrap().mean;
        let of_sums = RayEstimate::from_sums(&frame.target).total.mean;
        assert!((of_sums / of_pixels - 1.0).abs() < 1e-12, "{of_sums} vs {of_pixels}");
        assert!(
            RayEstimate::from_sums(&frame.target).total.relative_error() > 0.05,
            "the frame alone misses"
        );
        let effort = RegionEffort::Target { relative: 0.05, pilot: 512, max_paths: 400_000 };
        let taken_on = || {
            region_estimate_from(
                &tracer,
                &pinhole,
                &pixels,
                effort,
                3,
                TARGET_REGION_STREAM,
                frame.target,
                |_, _| {},
            )
        };
        let a = taken_on();
        assert!(a.total.relative_error() <= 0.05, "{a:?}");
        assert!(a.samples > frame.target.n, "{} paths", a.samples);
        assert_eq!(a, taken_on());
        let direct =
            region_estimate(&tracer, &pinhole, &pixels, effort, 7, RING_REGION_STREAM, |_, _| {}).total;
        let sigma = (a.total.stderr.powi(2) + direct.stderr.powi(2)).sqrt();
        assert!((a.total.mean - direct.mean).abs() <= 3.0 * sigma, "taken on {a:?}, direct {direct:?}");
    }
}
