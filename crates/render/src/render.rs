//! The renderer: per pixel, the scene luminance the camera sees (issue: renderer; docs/model.md §4–6).
//!
//! For each pixel ray: the first surface it meets (the target board, a pool wall or floor, or
//! nothing), that surface's luminance lit through the model's `E_src` of every source with
//! each source's cone test ([`Model::surface_luminance`], Eq. 3–5 as luminance), plus the path
//! luminance `L(0, s_hit)` of Eq. 6 along the ray, split at the cone boundaries exactly as the
//! model does ([`LineOfSight`]). A ray through the centre of an odd-sized image is the optical
//! axis and reproduces the model's `L_T + L(0, r0)`.
//!
//! Path luminance two ways:
//! - [`PathMethod::Exact`]: one line-of-sight integral per sample.
//! - [`PathMethod::Interpolated`]: integrals along a coarse grid of rays every `step_px`
//!   pixels, each tabulated cumulatively at `ranges` distances; a pixel takes the bilinear mix
//!   of its four neighbours' tables at its own hit distance (the surface term stays exact).
//!   The path luminance varies smoothly across the image except at beam edges; the error is
//!   measured against the exact method in the tests.

use rayon::prelude::*;
use uwllf_model::path::LineOfSight;
use uwllf_model::{Model, Progress};
use uwllf_optics::{Ray, UnitVec3, Vec3};

use crate::board::Board;
use crate::error::RenderError;
use crate::image_io::Gray;
use crate::pinhole::Pinhole;
use crate::pool::{Pool, PoolHit};

/// Largest side of a rendered image [px].
pub const MAX_SIDE_PX: u32 = 8192;

/// `width × height` \[px\] as an image size the project makes (rendered or by transport), or
/// why not, to follow the option or argument that gave it: 1 to [`MAX_SIDE_PX`] a side.
pub fn image_size(width: i64, height: i64) -> Result<(u32, u32), String> {
    let side = 1..=i64::from(MAX_SIDE_PX);
    match side.contains(&width) && side.contains(&height) {
        true => Ok((width as u32, height as u32)),
        false => Err(format!("is outside 1 … {MAX_SIDE_PX} px a side")),
    }
}

/// How the path luminance is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathMethod {
    /// One integral per sample.
    Exact,
    /// Integrals on a coarse grid of rays, interpolated.
    Interpolated {
        /// Pixels between grid rays.
        step_px: u32,
        /// Distances tabulated along each grid ray.
        ranges: usize,
    },
}

/// What to render.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderSettings {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Samples per pixel along each side (1: the pixel centre; n: an n × n stratified grid).
    pub samples_per_side: u32,
    /// The path luminance method.
    pub path: PathMethod,
    /// Width of the background ring of the mask around the target [px].
    pub ring_px: u32,
    /// Forward-scatter blur of the surface term, off by default.
    pub forward_scatter: Option<ForwardScatter>,
}

/// Forward-scatter blur of the surface term (Jaffe 1990, after McGlamery 1980; small-angle
/// form). The light a surface sends that is scattered on its way to the camera — the model's
/// `E_Rs` share (Eq. 4) — arrives spread over angle by the point-spread function whose
/// spatial-frequency form is `exp(−B R ω)`; its inverse 2-D transform is the Poisson kernel
/// `h(θ) = a / (2π (a² + θ²)^{3/2})`, `a = B R` \[rad\]. The direct share (`E_Rd`, Eq. 3) stays
/// sharp. `R` is taken at the target's range for the whole image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardScatter {
    /// The damping `B` [rad/m]: the kernel's angular half-width per metre of path.
    pub damping_rad_per_m: f64,
}

impl RenderSettings {
    /// `width × height`, one sample a pixel, interpolated path luminance (8 px grid, 96
    /// ranges), a 12 px background ring.
    pub fn new(width: u32, height: u32) -> Self {
        RenderSettings {
            width,
            height,
            samples_per_side: 1,
            path: PathMethod::Interpolated { step_px: 8, ranges: 96 },
            ring_px: 12,
            forward_scatter: None,
        }
    }
}

/// The scene to render: the model (water, camera, sources), the target board and the pool.
#[derive(Debug, Clone)]
pub struct RenderScene {
    /// The model.
    pub model: Model,
    /// The target board.
    pub board: Board,
    /// The pool's walls and floor, if any.
    pub pool: Option<Pool>,
    /// Whether the board is in the water; `false` ([`RenderScene::without_board`]) renders
    /// the background frame.
    pub board_in_water: bool,
}

impl RenderScene {
    /// The same rig and water with the board taken out: the background frame, what the camera
    /// sees along each line of sight with no target, the `L_B` of Eq. 7 (docs/model.md §6, §9).
    /// Its mask has no target.
    pub fn without_board(mut self) -> Self {
        self.board_in_water = false;
        self
    }

    /// Checks the geometry: the board in front of the camera and facing it, the camera not on
    /// it, the camera, board and sources inside the pool.
    pub fn new(model: Model, board: Board, pool: Option<Pool>) -> Result<Self, RenderError> {
        if board.centre_m.z <= 0.0 || !board.faces_camera() {
            return Err(RenderError::Geometry(format!(
                "the target board at z = {} m must be in front of the camera and face it",
                board.centre_m.z
            )));
        }
        let axis = Ray { origin: Vec3::ZERO, direction: UnitVec3::Z };
        if board.hit(&axis).is_some_and(|h| h.distance_m < 1e-6) {
            return Err(RenderError::Geometry("the camera is inside the target board".into()));
        }
        if let Some(pool) = pool {
            if !pool.contains(Vec3::ZERO) {
                return Err(RenderError::Geometry("the camera is outside the pool".into()));
            }
            if !pool.contains(board.centre_m) {
                return Err(RenderError::Geometry(format!(
                    "the target at {} m is beyond the pool's far wall at {} m",
                    board.centre_m.z, pool.z_max
                )));
            }
            for s in &model.scene().sources {
                let p = s.position_m();
                if !pool.contains(p) {
                    return Err(RenderError::Geometry(format!(
                        "source `{}` at ({}, {}, {}) m is inside or beyond a wall of the pool",
                        s.name(),
                        p.x,
                        p.y,
                        p.z
                    )));
                }
            }
        }
        Ok(RenderScene { model, board, pool, board_in_water: true })
    }
}

/// The scene luminance of every pixel and what each pixel sees.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneImage {
    /// Scene luminance [cd/m²]: surface plus path.
    pub luminance: Gray<f64>,
    /// The surface term alone [cd/m²].
    pub surface: Gray<f64>,
    /// The path luminance alone [cd/m²].
    pub path: Gray<f64>,
    /// Label mask: 255 target, 128 background (the ring around the target), 0 neither.
    pub mask: Gray<u8>,
}

impl SceneImage {
    /// `(mean_T − mean_B) / mean_B` of the scene luminance under the mask: the contrast the
    /// image holds before any sensor (`None` without target or background pixels).
    pub fn mask_contrast(&self) -> Option<f64> {
        mask_contrast(&self.luminance, &self.mask)
    }

    /// The contrast against a background frame ([`RenderScene::without_board`]):
    /// `(mean_T − mean_T') / mean_T'` with `mean_T'` the background frame's luminance over the
    /// same target pixels, the lines of sight the board hides (`None` without target pixels or
    /// for frames of other sizes).
    pub fn contrast_against(&self, background: &SceneImage) -> Option<f64> {
        contrast_against(&self.luminance, &background.luminance, &self.mask)
    }
}

/// `(mean_T − mean_B) / mean_B` of `luminance` under `mask` (target 255, ring 128): the
/// contrast of a scene luminance image, whichever engine made it (`None` without target or
/// background pixels or background light).
pub fn mask_contrast(luminance: &Gray<f64>, mask: &Gray<u8>) -> Option<f64> {
    uwllf_lab::measure::masked_contrast(&luminance.data, &mask.data, None)
}

/// `(mean_T − mean_T') / mean_T'`: `luminance`'s target pixels under `mask` against the same
/// pixels of `background`, the frame without the board (`None` without target pixels, for
/// frames of other sizes or without background light).
pub fn contrast_against(luminance: &Gray<f64>, background: &Gray<f64>, mask: &Gray<u8>) -> Option<f64> {
    if (background.width, background.height) != (mask.width, mask.height) {
        return None;
    }
    uwllf_lab::measure::masked_contrast(&luminance.data, &mask.data, Some(&background.data))
}

/// The label mask of `scene` at `settings`' size and ring: the pixels whose centre ray meets
/// the board (target), a ring of `ring_px` around them (background), the rest ignored — the
/// mask [`render`] writes, for an image made by another engine.
pub fn target_mask(scene: &RenderScene, settings: &RenderSettings) -> Gray<u8> {
    let (w, h) = (settings.width, settings.height);
    let pinhole = Pinhole::new(&scene.model.scene().camera, w, h);
    let is_target: Vec<bool> =
        (0..w * h).into_par_iter().map(|i| trace(scene, pinhole.centre_ray(i % w, i / w)).target).collect();
    crate::image_io::mask::label_mask(w, h, &is_target, settings.ring_px)
}

/// What one sample ray meets.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Hit {
    /// Where the line of sight ends [m] (∞: open water).
    distance_m: f64,
    /// Reflectance of the surface there (0: none or the water surface).
    reflectance: f64,
    /// The target board.
    target: bool,
}

fn trace(scene: &RenderScene, dir: UnitVec3) -> Hit {
    let ray = Ray { origin: Vec3::ZERO, direction: dir };
    let mut hit = Hit { distance_m: f64::INFINITY, reflectance: 0.0, target: false };
    if let Some(p) = scene.pool.and_then(|p| p.hit(&ray).map(|h| (p, h))) {
        hit = match p.1 {
            PoolHit::Wall(t) => Hit { distance_m: t, reflectance: p.0.reflectance, target: false },
            PoolHit::Surface(t) => Hit { distance_m: t, reflectance: 0.0, target: false },
        };
    }
    if scene.board_in_water
        && let Some(b) = scene.board.hit(&ray)
        && b.distance_m < hit.distance_m
    {
        hit = Hit { distance_m: b.distance_m, reflectance: b.reflectance, target: true };
    }
    hit
}

/// The surface luminance [cd/m²] of a hit along `dir`, split into the part of `E_Rd` (Eq. 3,
/// light reflected straight back) and of `E_Rs` (Eq. 4, scattered on its way back); 0 off any
/// lit surface.
fn surface_luminance(scene: &RenderScene, dir: UnitVec3, hit: &Hit) -> (f64, f64) {
    if hit.reflectance <= 0.0 || !hit.distance_m.is_finite() {
        return (0.0, 0.0);
    }
    let to_luminance = 1.0 / scene.model.scene().camera.luminance_to_illuminance();
    // A point at a source (a lamp on a wall) sends nothing the model can say: 0.
    scene.model.surface_luminance(dir.get() * hit.distance_m, hit.reflectance).map_or((0.0, 0.0), |(r, _)| {
        (r.direct_lx.total() * to_luminance, r.scattered_lx.total() * to_luminance)
    })
}

/// A deterministic number in [0, 1) for sample `k` of pixel `(x, y)`: the sample jitter.
fn jitter(x: u32, y: u32, k: u32) -> f64 {
    let key = (u64::from(y) << 40) ^ (u64::from(x) << 16) ^ u64::from(k);
    (crate::sensor::splitmix64(key) >> 11) as f64 / (1u64 << 53) as f64
}

/// Cumulative path luminance along the grid rays, for the interpolated method.
struct PathTable {
    nodes_x: usize,
    nodes_y: usize,
    step: f64,
    ranges: Vec<f64>,
    /// Per node: `L(0, ranges[k])`, then `L(0, ∞)` last.
    values: Vec<f64>,
}

impl PathTable {
    /// `None` when `progress` was cancelled before every node was made.
    fn build(
        scene: &RenderScene,
        pinhole: &Pinhole,
        step_px: u32,
        n_ranges: usize,
        far_m: f64,
        progress: &dyn Progress,
    ) -> Option<Self> {
        let step = f64::from(step_px.max(1));
        let nodes_x = (f64::from(pinhole.width) / step).ceil() as usize + 1;
        let nodes_y = (f64::from(pinhole.height) / step).ceil() as usize + 1;
        let n = n_ranges.max(2);
        let ranges: Vec<f64> = (0..n).map(|k| far_m * k as f64 / (n - 1) as f64).collect();
        let model = &scene.model;
        let nodes: Option<Vec<Vec<f64>>> = (0..nodes_x * nodes_y)
            .into_par_iter()
            .map(|idx| {
                if progress.cancelled() {
                    return None;
                }
                let (i, j) = (idx % nodes_x, idx / nodes_x);
                let dir = pinhole.ray(i as f64 * step, j as f64 * step);
                let los = LineOfSight::new(model.beams(), &model.scene().water, dir, None, 1e-6);
                let mut acc = 0.0;
                let mut out = Vec::with_capacity(n + 1);
                out.push(0.0);
                for k in 1..n {
                    acc += los.luminance(ranges[k - 1], ranges[k]).total();
                    out.push(acc);
                }
                out.push(acc + los.luminance(ranges[n - 1], f64::INFINITY).total());
                Some(out)
            })
            .collect();
        let values = nodes?.concat();
        Some(PathTable { nodes_x, nodes_y, step, ranges, values })
    }

    /// `L(0, s)` at image point `(u, v)`.
    fn at(&self, u: f64, v: f64, s: f64) -> f64 {
        let n = self.ranges.len();
        let per = n + 1;
        let fx = (u / self.step).clamp(0.0, (self.nodes_x - 1) as f64);
        let fy = (v / self.step).clamp(0.0, (self.nodes_y - 1) as f64);
        let (i, j) =
            ((fx.floor() as usize).min(self.nodes_x - 2), (fy.floor() as usize).min(self.nodes_y - 2));
        let (tx, ty) = (fx - i as f64, fy - j as f64);
        let along = |node: usize| -> f64 {
            let base = node * per;
            if !s.is_finite() || s >= self.ranges[n - 1] {
                return if s.is_finite() { self.values[base + n - 1] } else { self.values[base + n] };
            }
            let f = s / self.ranges[n - 1] * (n - 1) as f64;
            let k = (f.floor() as usize).min(n - 2);
            let t = f - k as f64;
            (1.0 - t) * self.values[base + k] + t * self.values[base + k + 1]
        };
        let node = |a: usize, b: usize| along(b * self.nodes_x + a);
        (1.0 - ty) * ((1.0 - tx) * node(i, j) + tx * node(i + 1, j))
            + ty * ((1.0 - tx) * node(i, j + 1) + tx * node(i + 1, j + 1))
    }
}

/// One image row's terms.
struct RowTerms {
    direct: Vec<f64>,
    scattered: Vec<f64>,
    path: Vec<f64>,
}

/// Renders `scene` at `settings`, reporting finished rows to `progress`.
pub fn render(
    scene: &RenderScene,
    settings: &RenderSettings,
    progress: &dyn Progress,
) -> Result<SceneImage, RenderError> {
    let (w, h) = (settings.width, settings.height);
    if image_size(w.into(), h.into()).is_err() {
        return Err(RenderError::Resolution { width: w, height: h, max: MAX_SIDE_PX });
    }
    if !(1..=8).contains(&settings.samples_per_side) {
        return Err(RenderError::OutOfRange(uwllf_optics::OutOfRange {
            quantity: "samples_per_side",
            value: f64::from(settings.samples_per_side),
            unit: "1",
            range: "[1, 8]",
        }));
    }
    let pinhole = Pinhole::new(&scene.model.scene().camera, w, h);
    let n = settings.samples_per_side;
    // Stratified samples: the centre of each of n × n cells, jittered within it when n > 1.
    let offsets: Vec<f64> = (0..n).map(|k| (f64::from(k) + 0.5) / f64::from(n)).collect();
    let sample = |x: u32, y: u32, kx: u32, ky: u32| -> (f64, f64) {
        if n == 1 {
            return (f64::from(x) + 0.5, f64::from(y) + 0.5);
        }
        let k = ky * n + kx;
        let nf = f64::from(n);
        (
            f64::from(x) + (f64::from(kx) + jitter(x, y, 2 * k)) / nf,
            f64::from(y) + (f64::from(ky) + jitter(x, y, 2 * k + 1)) / nf,
        )
    };

    // The farthest finite hit sets how far the interpolation tables reach.
    let table = match settings.path {
        PathMethod::Exact => None,
        PathMethod::Interpolated { step_px, ranges } => {
            let offsets = &offsets;
            let far = (0..h)
                .into_par_iter()
                .map(|y| {
                    let mut far = 0.0f64;
                    for x in 0..w {
                        for &oy in offsets {
                            for &ox in offsets {
                                let d = trace(scene, pinhole.ray(f64::from(x) + ox, f64::from(y) + oy))
                                    .distance_m;
                                if d.is_finite() {
                                    far = far.max(d);
                                }
                            }
                        }
                    }
                    far
                })
                .reduce(|| 0.0, f64::max);
            let far = if far > 0.0 { far * 1.001 } else { scene.model.options().detection.max_range_m() };
            Some(
                PathTable::build(scene, &pinhole, step_px, ranges, far, progress)
                    .ok_or(RenderError::Cancelled)?,
            )
        }
    };

    let done = std::sync::atomic::AtomicUsize::new(0);
    let model = &scene.model;
    // A row begun after the caller asked to stop is not made: the render ends within a row.
    let rows: Option<Vec<RowTerms>> = (0..h)
        .into_par_iter()
        .map(|y| {
            if progress.cancelled() {
                return None;
            }
            let mut direct = Vec::with_capacity(w as usize);
            let mut scattered = Vec::with_capacity(w as usize);
            let mut path = Vec::with_capacity(w as usize);
            for x in 0..w {
                let (mut d_sum, mut s_sum, mut p_sum) = (0.0, 0.0, 0.0);
                for ky in 0..n {
                    for kx in 0..n {
                        let (u, v) = sample(x, y, kx, ky);
                        let dir = pinhole.ray(u, v);
                        let hit = trace(scene, dir);
                        let (d, s) = surface_luminance(scene, dir, &hit);
                        d_sum += d;
                        s_sum += s;
                        p_sum += match &table {
                            Some(t) => t.at(u, v, hit.distance_m),
                            None => {
                                let end = hit.distance_m.is_finite().then_some(hit.distance_m);
                                let los = LineOfSight::new(
                                    model.beams(),
                                    &model.scene().water,
                                    dir,
                                    end,
                                    model.options().rel_tol,
                                );
                                los.luminance(0.0, f64::INFINITY).total()
                            }
                        };
                    }
                }
                let k = f64::from(n * n);
                direct.push(d_sum / k);
                scattered.push(s_sum / k);
                path.push(p_sum / k);
            }
            progress.advance(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, h as usize);
            Some(RowTerms { direct, scattered, path })
        })
        .collect();
    let rows = rows.ok_or(RenderError::Cancelled)?;

    let mut direct = Gray::new(w, h);
    let mut scattered = Gray::new(w, h);
    let mut path = Gray::new(w, h);
    for (y, RowTerms { direct: d, scattered: s, path: p }) in rows.into_iter().enumerate() {
        let base = y * w as usize;
        direct.data[base..base + w as usize].copy_from_slice(&d);
        scattered.data[base..base + w as usize].copy_from_slice(&s);
        path.data[base..base + w as usize].copy_from_slice(&p);
    }
    if let Some(fs) = settings.forward_scatter {
        let (h_fov, _) = scene.model.scene().camera.fov_water_horizontal_vertical_rad();
        let pixel_rad = 2.0 * (0.5 * h_fov).tan() / f64::from(w);
        let a = fs.damping_rad_per_m * scene.board.centre_m.z / pixel_rad;
        scattered = crate::blur::poisson_blur(&scattered, a);
    }
    let surface = Gray {
        width: w,
        height: h,
        data: direct.data.iter().zip(&scattered.data).map(|(a, b)| a + b).collect(),
    };
    let luminance =
        Gray { width: w, height: h, data: surface.data.iter().zip(&path.data).map(|(a, b)| a + b).collect() };
    let mask = target_mask(scene, settings);
    Ok(SceneImage { luminance, surface, path, mask })
}
