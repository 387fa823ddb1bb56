//! A pool's walls and floor under the multiple-scattering model (docs/multiple-scattering.md
//! §5, "The pool's walls").
//!
//! The lamps' tables are of infinite water. In a pool, the walls and floor (Lambertian, of
//! reflectance `ρ`) send back part of the light that reaches them, and that light scatters
//! into every line of sight: in the paper's pool with `ρ = 0.3` the Monte Carlo's background at
//! the design case is 1.68 ± 0.05 cd/m² against 1.43 ± 0.07 with black walls and 1.38 ± 0.04 in
//! open water. So the walls' absorption changes little, their reflection a fifth.
//!
//! Each wall is cut into patches; a patch's radiance is `ρ E / π`, with `E` the lamps' light on
//! it (the unscattered cones by the cosine of their incidence, the scattered light from the
//! lamps' planar tables). A patch of area `A` sends `L A cos θ` towards a direction `θ` from its
//! normal; at a point of the line of sight its light scatters towards the camera:
//!
//! - unscattered, exactly: `L A cos θ e^{−c r} / r² · β(θ_s)`;
//! - scattered, from the pencil table: the cosine law is a sum of top-hat cones about the
//!   normal, `cos θ = ∫_0^{π/2} sin α · [θ < α] dα`, taken in [`CONES`] cones of half-angle
//!   the middle of each band of `α` and weight `cos α_lo − cos α_hi`, each a [`LampField`].
//!
//! The walls' light on the target is taken the same way (the unscattered light by the cosine
//! of its incidence, the scattered light from the cones' planar tables) at the target's centre,
//! and returned as an evenly lit target's. The light a wall sends back is reflected once
//! (`ρ² ≈ 0.1` of it again is left out), and the water near the walls is taken as infinite
//! (the light the walls absorb is not taken out of the lamps' tables).

use std::sync::Arc;

use uwllf_optics::{Cone, Pool, PoolHit, Ray, UnitVec3, Vec3, Water};

use super::{LampField, PencilField};
use crate::beam_spread::Beam;
use crate::per_level::PerLevel;

/// Top-hat cones that make up a patch's cosine law.
const CONES: usize = 3;
/// Longest side of a patch \[m\].
const PATCH_M: f64 = 0.4;
/// How far behind the camera the walls are taken (the pool is open there), in optical lengths
/// and at most in metres.
const BEHIND_OPTICAL: f64 = 4.0;
const BEHIND_MAX_M: f64 = 4.0;
/// Nodes of a line of sight's table of the walls' emission.
const LINE_NODES: usize = 48;

/// A piece of a wall: its centre, its normal into the water, which wall, its area and its
/// radiance per level.
#[derive(Debug, Clone, Copy)]
struct Patch {
    centre: Vec3,
    normal: Vec3,
    wall: usize,
    area_m2: f64,
    radiance: PerLevel,
}

impl Patch {
    /// From the patch to `q` in front of it: `d`, `l = |d|`, the cosine from its normal, and
    /// `l²` padded by the patch's area over π (a point nearer a patch than its size sees at
    /// most a plane's light, `πL`); `None` behind it.
    fn towards(&self, q: Vec3) -> Option<(Vec3, f64, f64, f64)> {
        let d = q - self.centre;
        let l = d.length();
        let cos_w = d.dot(self.normal) / l;
        (l > 0.0 && cos_w > 0.0).then(|| (d, l, cos_w, l * l + self.area_m2 / std::f64::consts::PI))
    }
}

/// A pool's walls and floor, lit by the lamps (see the module docs).
#[derive(Debug, Clone)]
pub struct Walls {
    pool: Pool,
    c: f64,
    patches: Vec<Patch>,
    /// Per wall, its cones' tables (half-angles the middles of the bands of `α`).
    cones: Vec<[Arc<LampField>; CONES]>,
    /// Each cone's share of the cosine law.
    weights: [f64; CONES],
}

impl Walls {
    /// The walls and floor of `pool`, lit by `beams` in `water` (whose pencil table is `pencil`).
    pub fn new(pool: Pool, beams: &[Beam], water: &Water, pencil: &Arc<PencilField>) -> Self {
        let c = water.c_per_m();
        let behind = -(BEHIND_OPTICAL / c).min(BEHIND_MAX_M);
        let (x0, x1, y0, y1, z1) = (pool.x_min, pool.x_max, pool.y_min, pool.y_max, pool.z_max);
        // (origin, first side, second side, normal into the water).
        let walls = [
            (
                Vec3::new(x0, y0, behind),
                Vec3::new(0.0, y1 - y0, 0.0),
                Vec3::new(0.0, 0.0, z1 - behind),
                Vec3::X,
            ),
            (
                Vec3::new(x1, y0, behind),
                Vec3::new(0.0, y1 - y0, 0.0),
                Vec3::new(0.0, 0.0, z1 - behind),
                -Vec3::X,
            ),
            (
                Vec3::new(x0, y0, behind),
                Vec3::new(x1 - x0, 0.0, 0.0),
                Vec3::new(0.0, 0.0, z1 - behind),
                Vec3::Y,
            ),
            (Vec3::new(x0, y0, z1), Vec3::new(x1 - x0, 0.0, 0.0), Vec3::new(0.0, y1 - y0, 0.0), -Vec3::Z),
        ];
        let band = std::f64::consts::FRAC_PI_2 / CONES as f64;
        let weights: [f64; CONES] =
            std::array::from_fn(|k| (k as f64 * band).cos() - ((k + 1) as f64 * band).cos());
        let mut patches = Vec::new();
        let mut cones = Vec::new();
        for (wall, &(origin, u, v, normal)) in walls.iter().enumerate() {
            let axis = UnitVec3::new("wall normal", normal).expect("a unit normal");
            cones.push(std::array::from_fn(|k| {
                let half_angle = (k as f64 + 0.5) * band;
                let cone = Cone::new(Vec3::ZERO, axis, 2.0 * half_angle);
                Arc::new(LampField::new(cone, 2.0 * half_angle, c, pencil))
            }));
            let (nu, nv) = ((u.length() / PATCH_M).ceil().max(1.0), (v.length() / PATCH_M).ceil().max(1.0));
            let area_m2 = u.length() * v.length() / (nu * nv);
            for i in 0..nu as usize {
                for j in 0..nv as usize {
                    let centre = origin + u * ((i as f64 + 0.5) / nu) + v * ((j as f64 + 0.5) / nv);
                    let radiance = lambertian(pool.reflectance, beams, centre, normal);
                    patches.push(Patch { centre, normal, wall, area_m2, radiance });
                }
            }
        }
        Walls { pool, c, patches, cones, weights }
    }

    /// The walls' light scattered towards `out` (a unit vector) at `p` \[cd/m³\] per level.
    pub fn emission(&self, p: Vec3, out: Vec3, water: &Water) -> PerLevel {
        let mut total = PerLevel::ZERO;
        for patch in &self.patches {
            let Some((d, l, cos_w, spread)) = patch.towards(p) else { continue };
            let intensity = patch.area_m2;
            // A patch is no point: its light scatters by at least the angle it spans from here
            // (a patch on the line of sight would else be read at the phase function's peak).
            let span = (patch.area_m2 / std::f64::consts::PI).sqrt() / l;
            let cos_theta = (d.dot(out) / l).min(1.0 / (1.0 + span * span).sqrt());
            let unscattered =
                intensity * cos_w * (-self.c * l).exp() / spread * water.volume_scattering(cos_theta);
            let cones = &self.cones[patch.wall];
            let scattered: f64 =
                (0..CONES).map(|k| intensity * self.weights[k] * cones[k].emission_per_cd(d, l, out)).sum();
            total += patch.radiance * (unscattered + scattered);
        }
        total
    }

    /// The walls' light on a surface at `q` facing `facing` (a unit vector into the water it
    /// faces) \[lx\] per level: each patch's unscattered light by the cosine of its incidence,
    /// and its scattered light from the cones' planar tables.
    pub fn irradiance(&self, q: Vec3, facing: Vec3) -> PerLevel {
        let mut total = PerLevel::ZERO;
        for patch in &self.patches {
            let Some((d, l, cos_w, spread)) = patch.towards(q) else { continue };
            let incidence = (-d.dot(facing) / l).max(0.0);
            let unscattered = patch.area_m2 * cos_w * incidence * (-self.c * l).exp() / spread;
            let cones = &self.cones[patch.wall];
            let scattered: f64 = (0..CONES)
                .map(|k| patch.area_m2 * self.weights[k] * cones[k].planar_per_cd(d, l, facing))
                .sum();
            total += patch.radiance * (unscattered + scattered);
        }
        total
    }

    /// Where a line of sight from the camera along `direction` leaves the pool's water \[m\],
    /// and whether it ends on a wall or the floor (which then sends light back) or the surface.
    pub fn exit(&self, direction: UnitVec3) -> Option<(f64, bool)> {
        match self.pool.hit(&Ray { origin: Vec3::ZERO, direction })? {
            PoolHit::Wall(t) => Some((t, true)),
            PoolHit::Surface(t) => Some((t, false)),
        }
    }

    /// The luminance a wall or the floor has at `q`, facing `normal` \[cd/m²\] per level, lit by
    /// `beams`.
    pub fn luminance_at(&self, q: Vec3, normal: Vec3, beams: &[Beam]) -> PerLevel {
        lambertian(self.pool.reflectance, beams, q, normal)
    }

    /// The normal into the water of the wall or floor at `q` (the nearest of them).
    pub fn normal_at(&self, q: Vec3) -> Vec3 {
        let p = &self.pool;
        let candidates = [
            ((q.x - p.x_min).abs(), Vec3::X),
            ((q.x - p.x_max).abs(), -Vec3::X),
            ((q.y - p.y_min).abs(), Vec3::Y),
            ((q.z - p.z_max).abs(), -Vec3::Z),
        ];
        candidates
            .iter()
            .fold((f64::INFINITY, Vec3::Z), |best, &(d, n)| if d < best.0 { (d, n) } else { best })
            .1
    }

    /// The walls' part of the path luminance along `direction` up to `end_m` (where the line of
    /// sight leaves the water), tabulated: the emission at [`LINE_NODES`] points, linear
    /// between them, integrated with the attenuation back to the camera.
    pub fn along(&self, direction: UnitVec3, end_m: f64, water: &Water) -> WallPath {
        let v = direction.get();
        let step = end_m / (LINE_NODES - 1) as f64;
        let emission: Vec<PerLevel> =
            (0..LINE_NODES).map(|i| self.emission(v * (i as f64 * step), -v, water)).collect();
        let mut cumulative = Vec::with_capacity(LINE_NODES);
        let mut acc = PerLevel::ZERO;
        cumulative.push(acc);
        let path = WallPath { c: self.c, step, emission, cumulative: Vec::new() };
        for i in 0..LINE_NODES - 1 {
            acc += path.piece(i, i as f64 * step, (i + 1) as f64 * step);
            cumulative.push(acc);
        }
        WallPath { cumulative, ..path }
    }
}

/// The luminance \[cd/m²\] per level of a Lambertian surface of `reflectance` at `q`, facing
/// `normal`, lit by `beams`: `ρ E / π`.
fn lambertian(reflectance: f64, beams: &[Beam], q: Vec3, normal: Vec3) -> PerLevel {
    crate::model::lamps_on_face(beams, q, normal) * (reflectance / std::f64::consts::PI)
}

/// The walls' path luminance along one line of sight ([`Walls::along`]).
#[derive(Debug, Clone)]
pub struct WallPath {
    c: f64,
    step: f64,
    emission: Vec<PerLevel>,
    /// `∫_0^{s_i} e^{−cs} j(s) ds` at the nodes.
    cumulative: Vec<PerLevel>,
}

impl WallPath {
    /// `∫_a^b e^{−cs} j(s) ds` within node interval `i` (4-point Gauss–Legendre, `j` linear).
    fn piece(&self, i: usize, a: f64, b: f64) -> PerLevel {
        const GL4: [(f64, f64); 4] = [
            (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
            (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
        ];
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        let s0 = i as f64 * self.step;
        let mut total = PerLevel::ZERO;
        for (x, w) in GL4 {
            let s = mid + half * x;
            let f = ((s - s0) / self.step).clamp(0.0, 1.0);
            let j = self.emission[i] * (1.0 - f) + self.emission[i + 1] * f;
            total += j * (w * half * (-self.c * s).exp());
        }
        total
    }

    /// `∫_0^s`: the nodes' sum below `s` and the rest of its interval.
    fn up_to(&self, s: f64) -> PerLevel {
        let last = self.emission.len() - 1;
        if s <= 0.0 {
            return PerLevel::ZERO;
        }
        if s >= last as f64 * self.step {
            return self.cumulative[last];
        }
        let i = ((s / self.step) as usize).min(last - 1);
        self.cumulative[i] + self.piece(i, i as f64 * self.step, s)
    }

    /// `∫_a^b e^{−cs} j(s) ds` \[cd/m²\] per level (zero past the line's end).
    pub fn luminance(&self, a: f64, b: f64) -> PerLevel {
        if b <= a { PerLevel::ZERO } else { self.up_to(b) - self.up_to(a) }
    }
}
