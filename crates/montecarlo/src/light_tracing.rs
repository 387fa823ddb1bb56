//! Light tracing to a line of sight (issue: Monte Carlo), the cross-check on the backward
//! tracer: photons leave the lamps, scatter in the water and reflect off surfaces, and their
//! light reaches the camera's line of sight, where it scatters once more towards the camera.
//!
//! Photons start where a lamp's forward glow is, which backward paths must find. [`combined`]
//! splits the light paths between the two estimators by the first scattering after the lamp:
//! through less than a glow angle, light tracing; otherwise, and for every path of one event,
//! backward tracing. A camera angle can hand back to the backward tracer the paths whose last
//! turn, on the line of sight, is small. Each path is counted by exactly one of them.
//!
//! Every photon flight (a track from `x0` along `ω`) is scored on the line `P(s) = s v`,
//! `s ∈ [0, L]`: the light scattered anywhere on the track towards the line,
//!
//! ```text
//! ΔL = w · b ∫ dt ∫ ds  p(θ₁) e^{−c r}/r² · b p(θ₂) e^{−c s},   r = |P(s) − x(t)|
//! ```
//!
//! with `θ₁` the turn at `x(t)` and `θ₂` the angle between `P(s) − x(t)` and `−v`. The track
//! point is drawn with density ∝ `1/D(t)`, its distance from the line, and `s` about it by
//! equiangular or phase-weighted equiangular sampling (`crate::glow`, θ₂ uniform or `∝ p`,
//! one of the two by a coin, balance heuristic): both cancel the `1/D` of the inner integral,
//! and the second follows the forward peak of `p(θ₂)` where the light runs along the line
//! towards the camera. A reflection on a surface connects to the line the same way with
//! `ρ cos/π`. What stays unsampled is `p(θ₁)`: a track running close along the line of sight
//! gives connections that turn little at both ends, the heavy tail of this estimator.
//!
//! Where the line ends on a surface (the target board, a wall), the camera sees that surface
//! directly: photons landing within [`PATCH_RADIUS_M`] of the end point estimate its
//! illuminance (flux over area), hence its luminance `ρ E/π`, carried back by `e^{−c R}`.

use std::ops::ControlFlow;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use uwllf_optics::{PhaseFunction, Ray, UnitVec3, Vec3};

use crate::estimate::{Cancelled, Estimate, Sums, never_cancelled, run_samples_until};
use crate::glow::{AngularInterval, GlowSampler};
use crate::line_of_sight::RayEstimate;
use crate::sampling::{PhaseSampler, cosine_direction, orthonormal_basis};
use crate::scene::{McScene, Surface, SurfaceKind};
use crate::tracer::{Tally, TraceSettings, Tracer, angle_between};

/// Radius of the disc about the line's end point whose photons give the end surface's
/// luminance \[m\]: small against the paper's 0.54 m × 0.45 m board and its lit spot.
pub const PATCH_RADIUS_M: f64 = 0.05;

/// Photon weight, as a share of the lamps' flux, below which Russian roulette plays.
const ROULETTE_SHARE: f64 = 0.02;

/// Offset of a photon leaving a surface \[m\].
const SURFACE_OFFSET_M: f64 = 1e-9;

/// The camera's line of sight: from the origin along `direction` to the first surface.
#[derive(Debug, Clone, Copy)]
struct Line {
    direction: Vec3,
    length: f64,
    end: Option<(Vec3, Surface)>,
}

/// Light tracing in one scene towards one line of sight.
#[derive(Debug)]
pub struct LightTracer<'a> {
    scene: &'a McScene,
    sampler: PhaseSampler,
    glow: GlowSampler,
    settings: TraceSettings,
    line: Line,
    /// Cumulative flux share of each lamp (for choosing one) and the total flux [lm].
    cumulative: Vec<f64>,
    flux_lm: f64,
    split: Split,
}

impl<'a> LightTracer<'a> {
    /// Prepares tracing from `scene`'s lamps to the line of sight along `direction`.
    pub fn new(scene: &'a McScene, settings: TraceSettings, direction: UnitVec3) -> Self {
        let boundary = scene.boundary(&Ray { origin: Vec3::ZERO, direction });
        let line = Line {
            direction: direction.get(),
            length: boundary.distance_m,
            end: boundary.surface.map(|s| (direction.get() * boundary.distance_m, s)),
        };
        let fluxes: Vec<f64> =
            scene.lamps().iter().map(|l| l.intensity_cd * l.cone.solid_angle_sr()).collect();
        let flux_lm: f64 = fluxes.iter().sum();
        let mut acc = 0.0;
        let cumulative = fluxes
            .iter()
            .map(|f| {
                acc += f / flux_lm;
                acc
            })
            .collect();
        LightTracer {
            scene,
            sampler: PhaseSampler::new(scene.water().phase()),
            glow: GlowSampler::new(scene.water().phase()),
            settings,
            line,
            cumulative,
            flux_lm,
            split: Split::glow(f64::INFINITY),
        }
    }

    /// Takes this tracer's share of the light paths under `split`: the paths of two events or
    /// more whose first event after the lamp is a scattering in the water through less than
    /// the glow angle, less those whose last turn, towards the camera, is under the camera
    /// angle ([`Tracer::with_split`] takes the rest). The default, `Split::glow(∞)`, keeps
    /// every path that scatters first in the water.
    pub fn with_split(mut self, split: Split) -> Self {
        self.split = split;
        self
    }

    /// One photon: its light on the line of sight, split as the backward tracer splits it
    /// (only the target-scattered and multiple parts: every path here has two events or more).
    pub fn photon(&self, rng: &mut ChaCha8Rng) -> Tally {
        let mut tally = Tally::default();
        if self.flux_lm <= 0.0 {
            return tally;
        }
        let scene = self.scene;
        let water = scene.water();
        let (c, albedo) = (water.c_per_m(), water.albedo());
        let pick: f64 = rng.random();
        let k = self.cumulative.iter().position(|&x| pick < x).unwrap_or(self.cumulative.len() - 1);
        let lamp = &scene.lamps()[k];
        let mut position = lamp.position_m;
        let mut direction = cone_direction(lamp.cone.axis.get(), lamp.cone.cos_half_angle, rng);
        let mut weight = self.flux_lm;
        let mut events = 0u32;
        let mut met_target = false;
        loop {
            tally.vertices += 1;
            let ray = Ray {
                origin: position,
                direction: UnitVec3::new("photon", direction).expect("a unit direction"),
            };
            let boundary = scene.boundary(&ray);
            let flight = -(1.0 - rng.random::<f64>()).ln() / c;
            // The track to the next vertex scores the light scattered anywhere along it.
            // On the first flight only scatterings through less than the glow angle count here.
            let first = events == 0;
            if albedo > 0.0 && events + 2 <= self.settings.max_scatter {
                let track = flight.min(boundary.distance_m);
                let limit = if first { self.split.glow_angle_rad } else { f64::INFINITY };
                let x = weight * self.track(position, direction, track, limit, rng);
                add(&mut tally, x, met_target);
            }
            if flight < boundary.distance_m {
                // A collision in the water.
                if albedo == 0.0 {
                    break;
                }
                events += 1;
                if events + 1 >= self.settings.max_scatter {
                    break; // its track's scattering and the line's would be too many
                }
                weight *= albedo;
                position = ray.at(flight);
                let next = self.sampler.sample_direction(direction, rng.random(), rng.random());
                if first && angle_between(direction, next) >= self.split.glow_angle_rad {
                    break; // a path the backward tracer owns
                }
                direction = next;
            } else if let Some(surface) = boundary.surface {
                if first {
                    break; // lit straight from the lamp: the backward tracer owns these paths
                }
                let point = ray.at(boundary.distance_m);
                events += 1;
                if events > self.settings.max_scatter {
                    break;
                }
                let at_target = surface.kind == SurfaceKind::Target;
                // Seen directly by the camera at the line's end: photons that scattered first.
                if events >= 2
                    && let Some((end, end_surface)) = self.line.end
                    && end_surface.kind == surface.kind
                    && end_surface.normal.dot(surface.normal) > 0.0
                    && (point - end).length() <= PATCH_RADIUS_M
                {
                    let area = std::f64::consts::PI * PATCH_RADIUS_M * PATCH_RADIUS_M;
                    let luminance = weight / area * surface.reflectance / std::f64::consts::PI;
                    add(&mut tally, luminance * (-c * self.line.length).exp(), met_target || at_target);
                }
                if events >= self.settings.max_scatter {
                    break;
                }
                weight *= surface.reflectance;
                met_target |= at_target;
                if weight == 0.0 {
                    break;
                }
                position = point + surface.normal * SURFACE_OFFSET_M;
                let x = weight
                    * self.connect(position, Vertex::Surface { normal: surface.normal }, f64::INFINITY, rng);
                add(&mut tally, x, met_target);
                direction = cosine_direction(surface.normal, rng);
            } else {
                break;
            }
            if weight < ROULETTE_SHARE * self.flux_lm {
                if rng.random::<f64>() * ROULETTE_SHARE * self.flux_lm >= weight {
                    break;
                }
                weight = ROULETTE_SHARE * self.flux_lm;
            }
        }
        tally
    }

    /// The track estimate of a photon flight from `x0` along `travel` (unit) over `[0, length]`:
    /// `b ∫ connect(x(t)) dt`, the light scattered anywhere on the flight towards the line of
    /// sight [cd/m² per lm]. The point `t` is drawn with density ∝ `1/D(t)`, `D` its distance
    /// from the line, which cancels the `1/D` of the equiangular connection and leaves only
    /// `asinh`'s logarithm where a track passes close to the line.
    fn track(&self, x0: Vec3, travel: Vec3, length: f64, limit: f64, rng: &mut ChaCha8Rng) -> f64 {
        if length <= 0.0 || !length.is_finite() {
            return 0.0;
        }
        let v = self.line.direction;
        let x_perp = x0 - v * x0.dot(v);
        let w_perp = travel - v * travel.dot(v);
        let k2 = w_perp.length_squared();
        let (t, pdf) = if k2 < 1e-18 {
            // Parallel to the line: every point is as far from it.
            (length * rng.random::<f64>(), 1.0 / length)
        } else {
            let k = k2.sqrt();
            let t0 = -x_perp.dot(w_perp) / k2;
            let d0 = (x_perp.length_squared() - x_perp.dot(w_perp).powi(2) / k2).max(0.0).sqrt().max(1e-9);
            let a = (k * (0.0 - t0) / d0).asinh();
            let b = (k * (length - t0) / d0).asinh();
            if b <= a {
                return 0.0;
            }
            let t = (t0 + d0 / k * (a + (b - a) * rng.random::<f64>()).sinh()).clamp(0.0, length);
            let d = (d0 * d0 + k2 * (t - t0) * (t - t0)).sqrt();
            (t, k / ((b - a) * d))
        };
        let water = self.scene.water();
        water.b_per_m() * self.connect(x0 + travel * t, Vertex::Water { travel }, limit, rng) / pdf
    }

    /// `∫ f_x e^{−c r}/r² b p(θ₂) e^{−c s} ds` over the line, one equiangular sample [cd/m²
    /// per lm of photon weight].
    fn connect(&self, x: Vec3, vertex: Vertex, limit: f64, rng: &mut ChaCha8Rng) -> f64 {
        let water = self.scene.water();
        if !water.scatters() {
            return 0.0;
        }
        let c = water.c_per_m();
        let v = self.line.direction;
        // Turns under the camera angle belong to the backward tracer.
        let interval = AngularInterval::new(Vec3::ZERO, v, x, 0.0, self.line.length)
            .and_then(|i| i.from_angle(self.split.camera_angle_rad))
            .map(|i| i.weighted(&self.glow));
        let Some(interval) = interval else {
            return 0.0;
        };
        // One sample, equiangular or phase-weighted by a coin, weighted by the balance
        // heuristic: the phase-weighted draw follows the forward peak of the last turn where
        // the light runs along the line towards the camera.
        let s = if rng.random::<f64>() < 0.5 {
            interval.sample_uniform(rng.random())
        } else {
            match interval.sample_phase(&self.glow, rng.random()) {
                Some(s) => s,
                None => return 0.0,
            }
        };
        let pdf = 0.5 * (interval.pdf_uniform(s) + interval.pdf_phase(&self.glow, s));
        if pdf.is_nan() || pdf <= 0.0 {
            return 0.0;
        }
        let p = v * s;
        let to = p - x;
        let r2 = to.length_squared();
        let r = r2.sqrt();
        if r == 0.0 {
            return 0.0;
        }
        let u = to / r;
        let turn = angle_between(u, -v);
        if turn < self.split.camera_angle_rad {
            return 0.0; // a small last turn: the backward tracer's path
        }
        let f = match vertex {
            Vertex::Water { travel } => {
                let theta = angle_between(travel, u);
                if theta >= limit {
                    return 0.0;
                }
                water.phase().value_at_angle(theta)
            }
            Vertex::Surface { normal } => (normal.dot(u)).max(0.0) / std::f64::consts::PI,
        };
        if f == 0.0 || !self.scene.clear_of_board(x, p) {
            return 0.0;
        }
        f * (-c * r).exp() / r2 * water.b_per_m() * water.phase().value_at_angle(turn) * (-c * s).exp() / pdf
    }
}

/// The kind of vertex a photon connects from.
#[derive(Debug, Clone, Copy)]
enum Vertex {
    /// In the water, the light travelling along `travel`.
    Water { travel: Vec3 },
    /// On a Lambertian surface with this normal (the reflectance is in the weight).
    Surface { normal: Vec3 },
}

fn add(tally: &mut Tally, x: f64, met_target: bool) {
    if met_target {
        tally.target_scattered += x;
    } else {
        tally.path_multiple += x;
    }
}

/// A direction uniform in solid angle within the cone about `axis`.
fn cone_direction(axis: Vec3, cos_half: f64, rng: &mut impl Rng) -> Vec3 {
    let cos = 1.0 - rng.random::<f64>() * (1.0 - cos_half);
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let (s, c) = (2.0 * std::f64::consts::PI * rng.random::<f64>()).sin_cos();
    let (t1, t2) = orthonormal_basis(axis);
    (axis * cos + t1 * (sin * c) + t2 * (sin * s)).normalize()
}

/// Where [`combined`] splits the light paths between its two estimators [rad].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Split {
    /// Light tracing takes the paths whose first scattering after the lamp turns the light by
    /// less than this (the lamp's forward glow).
    pub glow_angle_rad: f64,
    /// … except those whose last turn, on the camera's ray, is less than this: backward
    /// tracing draws that turn from the phase function (0: no exception).
    pub camera_angle_rad: f64,
}

impl Split {
    /// The glow split alone.
    pub fn glow(glow_angle_rad: f64) -> Self {
        Split { glow_angle_rad, camera_angle_rad: 0.0 }
    }
}

/// The line of sight along `direction` by both estimators, which split the light paths
/// between them by `split`: light tracing (`photons` photons) takes the paths of two events
/// or more whose first event after the lamp is a scattering in the water through less than
/// the glow angle, unless their last turn is below the camera angle; the backward tracer
/// (`samples` paths) takes all others. Streams `stream` and `stream + 1` of `seed`.
#[allow(clippy::too_many_arguments)]
pub fn combined(
    scene: &McScene,
    settings: TraceSettings,
    direction: UnitVec3,
    samples: u64,
    photons: u64,
    split: Split,
    seed: u64,
    stream: u64,
    mut report: impl FnMut(u64, u64, &Sums),
) -> RayEstimate {
    let run = combined_until(scene, settings, direction, samples, photons, split, seed, stream, |d, t, s| {
        report(d, t, s);
        ControlFlow::Continue(())
    });
    never_cancelled(run)
}

/// [`combined`] that `report` may stop after any round ([`run_samples_until`]).
#[allow(clippy::too_many_arguments)]
pub fn combined_until(
    scene: &McScene,
    settings: TraceSettings,
    direction: UnitVec3,
    samples: u64,
    photons: u64,
    split: Split,
    seed: u64,
    stream: u64,
    mut report: impl FnMut(u64, u64, &Sums) -> ControlFlow<()>,
) -> Result<RayEstimate, Cancelled> {
    let backward = Tracer::new(scene, settings).with_split(split);
    let far = run_samples_until(
        samples,
        seed,
        stream,
        |rng, _| backward.radiance(Vec3::ZERO, direction, rng),
        |s| report(s.n, samples + photons, s),
    )?;
    let forward = LightTracer::new(scene, settings, direction).with_split(split);
    let near = run_samples_until(
        photons,
        seed,
        stream.wrapping_add(1),
        |rng, _| forward.photon(rng),
        |s| report(samples + s.n, samples + photons, s),
    )?;
    let (a, b) = (RayEstimate::from_sums(&far), RayEstimate::from_sums(&near));
    let sum = |x: Estimate, y: Estimate| Estimate { mean: x.mean + y.mean, stderr: x.stderr.hypot(y.stderr) };
    Ok(RayEstimate {
        target_direct: sum(a.target_direct, b.target_direct),
        target_scattered: sum(a.target_scattered, b.target_scattered),
        path_single: sum(a.path_single, b.path_single),
        path_multiple: sum(a.path_multiple, b.path_multiple),
        target: sum(a.target, b.target),
        path: sum(a.path, b.path),
        total: sum(a.total, b.total),
        samples: a.samples + b.samples,
        vertices: a.vertices + b.vertices,
        // The largest single path or photon as a share of the combined estimate.
        largest_share: {
            let total = a.total.mean + b.total.mean;
            if total == 0.0 {
                0.0
            } else {
                (a.largest_share * a.total.mean.abs()).max(b.largest_share * b.total.mean.abs()) / total.abs()
            }
        },
    })
}
