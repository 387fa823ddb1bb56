//! The camera's image by Monte Carlo (issue: Monte Carlo, image mode): the scene luminance
//! [cd/m²] of every pixel with its standard error, from paths through jittered points of the
//! pixel (the pinhole of the renderer, docs/model.md §9), and the target and background-ring regions
//! the comparison with a peer renderer is made on.
//!
//! Pixel `(x, y)` is stream `y · width + x`; its sample `k` is keyed (seed, pixel, k), so the
//! image is the same on any number of threads. Rows run in parallel into preallocated rows.
//! Given the regions, a render also keeps the sums of the paths through each region's pixels,
//! so that a region's mean can be taken on from the frame's paths
//! ([`crate::region::region_estimate_from`]).

use rand::Rng;
use rayon::prelude::*;
use uwllf_optics::{Board, Pinhole, Ray, Vec3};

use crate::estimate::{Estimate, Sums, sample_rng};
use crate::tracer::Tracer;

/// A luminance image and its standard-error image, row-major from the top row.
#[derive(Debug, Clone, PartialEq)]
pub struct McImage {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Mean luminance per pixel [cd/m²].
    pub luminance: Vec<f64>,
    /// Standard error per pixel [cd/m²].
    pub stderr: Vec<f64>,
    /// Paths per pixel.
    pub samples_per_pixel: u64,
    /// Path vertices visited in all.
    pub vertices: u64,
    /// The sums of the paths through the target's pixels and the ring's, when the render was
    /// given the regions ([`render_until`]).
    pub region_sums: Option<RegionSums>,
}

/// The sums of a frame's paths through the pixels of its two regions.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RegionSums {
    /// Through the target region's pixels.
    pub target: Sums,
    /// Through the background ring's.
    pub ring: Sums,
}

impl RegionSums {
    fn merge(mut self, other: &RegionSums) -> RegionSums {
        self.target.merge(&other.target);
        self.ring.merge(&other.ring);
        self
    }
}

/// Renders `pinhole`'s image with `samples_per_pixel` paths a pixel; `row_done()` is called
/// once per finished row (from any thread).
pub fn render(
    tracer: &Tracer,
    pinhole: &Pinhole,
    samples_per_pixel: u64,
    seed: u64,
    row_done: impl Fn() + Sync,
) -> McImage {
    render_until(tracer, pinhole, samples_per_pixel, seed, None, row_done, || false).expect("never cancelled")
}

/// [`render`], stopping once `cancelled()` turns true (looked at before each row): `None` when
/// it did, the rows not begun left untraced. With `regions` (one a pixel, [`regions`]) the
/// image keeps the sums of the paths through each region ([`McImage::region_sums`]).
pub fn render_until(
    tracer: &Tracer,
    pinhole: &Pinhole,
    samples_per_pixel: u64,
    seed: u64,
    regions: Option<&[Region]>,
    row_done: impl Fn() + Sync,
    cancelled: impl Fn() -> bool + Sync,
) -> Option<McImage> {
    let (w, h) = (pinhole.width as usize, pinhole.height as usize);
    assert!(regions.is_none_or(|r| r.len() == w * h), "a region for every pixel");
    let mut luminance = vec![0.0; w * h];
    let mut stderr = vec![0.0; w * h];
    let rows: Vec<(u64, RegionSums)> = luminance
        .par_chunks_mut(w)
        .zip(stderr.par_chunks_mut(w))
        .enumerate()
        .map(|(y, (lum_row, err_row))| {
            let (mut vertices, mut sums) = (0, RegionSums::default());
            if cancelled() {
                return (vertices, sums);
            }
            for (x, (lum, err)) in lum_row.iter_mut().zip(err_row.iter_mut()).enumerate() {
                let pixel = y * w + x;
                let (mut sum, mut sum_sq) = (0.0, 0.0);
                let mut region_sum = match regions.map(|r| r[pixel]) {
                    Some(Region::Target) => Some(&mut sums.target),
                    Some(Region::BackgroundRing) => Some(&mut sums.ring),
                    _ => None,
                };
                for k in 0..samples_per_pixel {
                    let mut rng = sample_rng(seed, pixel as u64, k);
                    let (du, dv): (f64, f64) = (rng.random(), rng.random());
                    let direction = pinhole.ray(x as f64 + du, y as f64 + dv);
                    let t = tracer.radiance(Vec3::ZERO, direction, &mut rng);
                    let v = t.total();
                    sum += v;
                    sum_sq += v * v;
                    vertices += t.vertices;
                    if let Some(s) = region_sum.as_deref_mut() {
                        s.add(&t);
                    }
                }
                let e = Estimate::from_moments(sum, sum_sq, samples_per_pixel);
                (*lum, *err) = (e.mean, e.stderr);
            }
            row_done();
            (vertices, sums)
        })
        .collect();
    // Summed in row order, so that the sums are the same on any number of threads.
    let (vertices, sums) =
        rows.iter().fold((0, RegionSums::default()), |(v, s), (rv, rs)| (v + rv, s.merge(rs)));
    if cancelled() {
        return None;
    }
    Some(McImage {
        width: pinhole.width,
        height: pinhole.height,
        luminance,
        stderr,
        samples_per_pixel,
        vertices,
        region_sums: regions.map(|_| sums),
    })
}

/// Which region of the image a pixel belongs to, for comparing images region by region.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Region {
    /// The pixel's centre ray meets the board.
    Target,
    /// Outside the board but inside the board scaled by [`RING_SCALE`] about its centre.
    BackgroundRing,
    /// Everything else.
    Other,
}

/// The background ring's outer edge, as a multiple of the board's width and height.
pub const RING_SCALE: f64 = 2.0;

/// The region of every pixel (row-major), from the board's outline.
pub fn regions(pinhole: &Pinhole, board: Option<&Board>) -> Vec<Region> {
    let mut out = Vec::with_capacity(pinhole.width as usize * pinhole.height as usize);
    for y in 0..pinhole.height {
        for x in 0..pinhole.width {
            let ray = Ray { origin: Vec3::ZERO, direction: pinhole.centre_ray(x, y) };
            let region = match board {
                Some(b) if b.hit(&ray).is_some() => Region::Target,
                Some(b) => {
                    let ring =
                        Board { width_m: b.width_m * RING_SCALE, height_m: b.height_m * RING_SCALE, ..*b };
                    if ring.hit(&ray).is_some() { Region::BackgroundRing } else { Region::Other }
                }
                None => Region::Other,
            };
            out.push(region);
        }
    }
    out
}

/// The mean luminance over the pixels of `region`, with its standard error (pixels are
/// independent: `σ = √(Σ σ_p²) / n`); `None` for an empty region.
pub fn region_mean(image: &McImage, regions: &[Region], region: Region) -> Option<Estimate> {
    let (mut n, mut sum, mut var) = (0usize, 0.0, 0.0);
    for ((l, e), r) in image.luminance.iter().zip(&image.stderr).zip(regions) {
        if *r == region {
            n += 1;
            sum += l;
            var += e * e;
        }
    }
    (n > 0).then(|| Estimate { mean: sum / n as f64, stderr: var.sqrt() / n as f64 })
}
