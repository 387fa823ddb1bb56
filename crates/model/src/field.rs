//! The layered light field as a field: `E_Tsum(x, y, z)` and `C(x, y, z)` over a grid of
//! points (paper Eq. 1–2, Figure 1; docs/model.md §6 "for an arbitrary point").
//!
//! At each point `A` a small Lambertian patch faces the camera; `E_Tsum` is the illuminance
//! it sends to the camera, summed over sources and split by level (Eq. 1), and `C` its
//! apparent contrast along the line of sight through `A` (Eq. 2 = Eq. 7 on that line).
//!
//! Two methods:
//! - [`FieldMethod::Exact`]: every point is [`Model::evaluate_point`] — its own line of sight,
//!   its own background integral.
//! - [`FieldMethod::Polar`] (the plane `y = 0` only): lines of sight through the camera are
//!   shared along each direction, so the path luminance `L(0, ρ)` is integrated once along each
//!   of `directions` rays at `radii` ranges (cumulatively) with one background per ray, and each
//!   grid point takes them by bilinear interpolation in (angle, range). Each ray is integrated
//!   by a fixed rule on its short smooth pieces ([`crate::path::LineOfSight::cumulative_at`]).
//!   This turns a grid of N points into √N-ish integrals; the interpolation error is measured
//!   against the exact method in the tests.
//!
//! Either way the target's light at the points (and, for the exact method, the path and the
//! background) is found by a [`Fill`]: every point, or ([`Fill::DEFAULT`]) evaluated where it
//! bends and interpolated between (crate::adaptive_grid), which spares some 75 % of the
//! evaluations of a 512 × 512 map for errors of a few 1e-3 (BENCHMARKS.md, 2026-12-25
//! fifteenth session).

use rayon::prelude::*;
use uwllf_optics::{Level, UnitVec3, Vec3};

use crate::adaptive_grid::{Fill, fill_grid};
use crate::contrast::apparent_contrast;
use crate::error::Error;
use crate::model::Model;
use crate::per_level::PerLevel;
use crate::progress::Progress;

/// Most points along either axis of a field grid.
pub const MAX_FIELD_SIDE: usize = 8192;

/// A rectangular grid in the plane `y = y_m`: `xs_m` across, `zs_m` along the axis [m].
#[derive(Debug, Clone, PartialEq)]
pub struct FieldGrid {
    /// Column positions [m].
    pub xs_m: Vec<f64>,
    /// The plane's height [m].
    pub y_m: f64,
    /// Row positions (range along the axis) [m].
    pub zs_m: Vec<f64>,
}

impl FieldGrid {
    /// `nx × nz` points evenly spaced over `x ∈ [x0, x1]`, `z ∈ [z0, z1]` (z0 > 0: in front of
    /// the camera), in the plane `y = y_m`.
    pub fn new(
        (x0, x1): (f64, f64),
        (z0, z1): (f64, f64),
        y_m: f64,
        (nx, nz): (usize, usize),
    ) -> Result<Self, Error> {
        for (quantity, v) in [("field x", x0), ("field x", x1), ("field y", y_m)] {
            if !v.is_finite() {
                return Err(Error::NotPositive { quantity, value: v, unit: "m" });
            }
        }
        crate::error::positive("field z start", z0, "m")?;
        let far = crate::model::MAX_RANGE_M;
        if [x0, x1, y_m, z1].iter().any(|v| v.abs() > far) {
            return Err(Error::TooFar {
                quantity: "field grid",
                value_m: z1.abs().max(x0.abs()).max(x1.abs()),
                max_m: far,
            });
        }
        if !(z1.is_finite() && z1 > z0) {
            return Err(Error::EmptyInterval { quantity: "field z", from_m: z0, to_m: z1 });
        }
        if x1 <= x0 {
            return Err(Error::EmptyInterval { quantity: "field x", from_m: x0, to_m: x1 });
        }
        for (quantity, n) in [("field columns", nx), ("field rows", nz)] {
            if n < 2 {
                return Err(Error::TooFewPoints { quantity, count: n as u64, least: 2 });
            }
            if n > MAX_FIELD_SIDE {
                return Err(Error::TooManyPoints { quantity, count: n as u64, limit: MAX_FIELD_SIDE as u64 });
            }
        }
        let lin =
            |a: f64, b: f64, n: usize| (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect();
        Ok(FieldGrid { xs_m: lin(x0, x1, nx), y_m, zs_m: lin(z0, z1, nz) })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.xs_m.len() * self.zs_m.len()
    }

    /// Whether the grid is empty (never, once built).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The point of row `iz`, column `ix`.
    pub fn point(&self, ix: usize, iz: usize) -> Vec3 {
        Vec3::new(self.xs_m[ix], self.y_m, self.zs_m[iz])
    }
}

/// How a field is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldMethod {
    /// Every point on its own line of sight.
    Exact,
    /// Shared lines of sight along `directions` rays at `radii` ranges (plane `y = 0`).
    Polar {
        /// Rays through the camera across the grid's angular span.
        directions: usize,
        /// Ranges along each ray.
        radii: usize,
    },
}

impl FieldMethod {
    /// The polar method for a grid of `(columns, rows)` points: one ray a column and one range
    /// a row, at least 256 each (the interpolation error depends on the ray density, measured
    /// in crates/model/tests/field.rs).
    pub fn polar_for((columns, rows): (usize, usize)) -> Self {
        FieldMethod::Polar { directions: columns.max(256), radii: rows.max(256) }
    }
}

/// The field at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldPoint {
    /// `E_Tsum` per level [lx] (Eq. 1).
    pub e_tsum_lx: PerLevel,
    /// `L_T` [cd/m²].
    pub target_luminance: f64,
    /// `L(0, |A|)` [cd/m²].
    pub path_luminance: f64,
    /// Background `L(0, r2)` along the line of sight [cd/m²].
    pub background_luminance: f64,
    /// `C` (Eq. 2); `None` where undefined.
    pub contrast: Option<f64>,
    /// The level by range (docs/model.md §2).
    pub layer: Level,
}

impl FieldPoint {
    /// The level whose sources send the most light from here.
    pub fn dominant_level(&self) -> Level {
        self.e_tsum_lx.largest()
    }
}

/// A computed field, row-major: `points[iz * xs.len() + ix]`; `None` where the model has no
/// value (a point at a source, a line of sight through one, beyond a backdrop).
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// The grid.
    pub grid: FieldGrid,
    /// The method used.
    pub method: FieldMethod,
    /// The points.
    pub points: Vec<Option<FieldPoint>>,
    /// How many points' target light was evaluated (the rest interpolated, [`Fill`]).
    pub evaluated: usize,
}

/// A point's values that [`Fill`] interpolates: `E_Tsum` per level, `L_T`, then (exact method)
/// the path luminance and background or (polar method) the target's shadow and the shared
/// rays' path luminance in front of it (not interpolated: the rays give it at every point).
type Parts = [f64; 8];

/// Whether interpolated parts are within `tolerance` of the evaluated ones: the levels' `E_Tsum`
/// of their sum, `L_T` and the last of itself, the seventh (the path, or the shadow on it) of
/// the larger of itself and the last (the background, or the path): what its error does to `C`.
fn parts_close(exact: &Parts, interpolated: &Parts, tolerance: f64) -> bool {
    let e_scale: f64 = exact[..5].iter().map(|v| v.abs()).sum();
    let near = |k: usize, scale: f64| (exact[k] - interpolated[k]).abs() <= tolerance * scale;
    (0..5).all(|k| near(k, e_scale))
        && near(5, exact[5].abs())
        && near(6, exact[6].abs().max(exact[7].abs()))
        && near(7, exact[7].abs())
}

impl Model {
    /// The field of this model over `grid` by `method` (Polar falls back to Exact off the plane
    /// `y = 0`), its points found by `fill`, reporting progress to `progress`.
    pub fn field(
        &self,
        grid: &FieldGrid,
        method: FieldMethod,
        fill: Fill,
        progress: &dyn Progress,
    ) -> Result<Field, Error> {
        match method {
            FieldMethod::Polar { directions, radii } if grid.y_m == 0.0 => {
                self.polar_field(grid, directions.max(2), radii.max(2), fill, progress)
            }
            _ => self.exact_field(grid, fill, progress),
        }
    }

    /// `E_Tsum` per level and `L_T` at `a` (the parts' first six; the rest zero).
    fn target_parts(&self, a: Vec3) -> Option<Parts> {
        let (received, target) = self.surface_luminance(a, self.scene().target.reflectance()).ok()?;
        let e = received.sum_lx().0;
        Some([e[0], e[1], e[2], e[3], e[4], target.total(), 0.0, 0.0])
    }

    /// The field point at `a` from its parts, path luminance and background.
    fn point_from(&self, a: Vec3, parts: &Parts, path: f64, background: f64) -> FieldPoint {
        let target = parts[5];
        let range_al = self.scene().water.range_al(a.length());
        FieldPoint {
            e_tsum_lx: PerLevel([parts[0], parts[1], parts[2], parts[3], parts[4]]),
            target_luminance: target,
            path_luminance: path,
            background_luminance: background,
            contrast: apparent_contrast(target, path, background),
            layer: self.options().levels.classify(range_al),
        }
    }

    fn exact_field(&self, grid: &FieldGrid, fill: Fill, progress: &dyn Progress) -> Result<Field, Error> {
        let (nx, nz) = (grid.xs_m.len(), grid.zs_m.len());
        let eval = |ix: usize, iz: usize| -> Option<Parts> {
            let e = self.evaluate_point(grid.point(ix, iz)).ok()?;
            let mut parts = self.target_parts(e.point_m)?;
            parts[6] = e.path_luminance.total();
            parts[7] = e.background_luminance.total();
            Some(parts)
        };
        let total = fill.block_count((nx, nz));
        let (values, evaluated) = fill_grid((nx, nz), fill, &eval, &parts_close, (progress, 0, total))?;
        let points = values
            .iter()
            .enumerate()
            .map(|(i, v)| v.map(|p| self.point_from(grid.point(i % nx, i / nx), &p, p[6], p[7])))
            .collect();
        Ok(Field { grid: grid.clone(), method: FieldMethod::Exact, points, evaluated })
    }

    fn polar_field(
        &self,
        grid: &FieldGrid,
        n_dir: usize,
        n_rad: usize,
        fill: Fill,
        progress: &dyn Progress,
    ) -> Result<Field, Error> {
        let (nx, nz) = (grid.xs_m.len(), grid.zs_m.len());
        // The angular and radial span of the grid.
        let (mut a_lo, mut a_hi, mut r_lo, mut r_hi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &z in &grid.zs_m {
            for &x in &grid.xs_m {
                let (a, r) = (x.atan2(z), x.hypot(z));
                a_lo = a_lo.min(a);
                a_hi = a_hi.max(a);
                r_lo = r_lo.min(r);
                r_hi = r_hi.max(r);
            }
        }
        let lin = |a: f64, b: f64, n: usize, i: usize| a + (b - a) * i as f64 / (n - 1) as f64;
        let radii: Vec<f64> = (0..n_rad).map(|j| lin(r_lo, r_hi, n_rad, j)).collect();
        // Per ray: cumulative path luminance at each radius, then the background; NaN where
        // the ray has no value (through a source, beyond a backdrop).
        let done = std::sync::atomic::AtomicUsize::new(0);
        let point_blocks = fill.block_count((nx, nz));
        let total = n_dir + point_blocks;
        let rays: Vec<Vec<f64>> = (0..n_dir)
            .into_par_iter()
            .map(|k| {
                if progress.cancelled() {
                    return Err(Error::Cancelled);
                }
                let alpha = lin(a_lo, a_hi, n_dir, k);
                let dir =
                    UnitVec3::new("field direction", Vec3::new(alpha.sin(), 0.0, alpha.cos())).expect("unit");
                let values = match self.line_of_sight(dir) {
                    Err(_) => vec![f64::NAN; n_rad + 1],
                    Ok(los) => {
                        let (mut values, background) = los.cumulative_at(&radii);
                        values.push(background + self.backdrop_luminance(dir).total());
                        values
                    }
                };
                progress.advance(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, total);
                Ok(values)
            })
            .collect::<Result<_, _>>()?;

        let locate = |v: f64, lo: f64, hi: f64, n: usize| -> (usize, f64) {
            if hi <= lo {
                return (0, 0.0);
            }
            let t = ((v - lo) / (hi - lo) * (n - 1) as f64).clamp(0.0, (n - 1) as f64);
            let i = (t.floor() as usize).min(n - 2);
            (i, t - i as f64)
        };
        // The shared rays' path luminance and background at `a`, bilinear in (angle, range).
        let shared = |a: Vec3| -> (f64, f64) {
            let (k, ta) = locate(a.x.atan2(a.z), a_lo, a_hi, n_dir);
            let (j, tr) = locate(a.x.hypot(a.z), r_lo, r_hi, n_rad);
            let k1 = (k + 1).min(n_dir - 1);
            let p = |kk: usize, jj: usize| rays[kk][jj];
            let path = (1.0 - ta) * ((1.0 - tr) * p(k, j) + tr * p(k, j + 1))
                + ta * ((1.0 - tr) * p(k1, j) + tr * p(k1, j + 1));
            (path, (1.0 - ta) * rays[k][n_rad] + ta * rays[k1][n_rad])
        };
        // The target's light and its shadow where they bend, interpolated elsewhere.
        let eval = |ix: usize, iz: usize| -> Option<Parts> {
            let a = grid.point(ix, iz);
            let mut parts = self.target_parts(a)?;
            // The rays were integrated without a target: the shadow of the multiple-scattering
            // model is still to come off (docs/multiple-scattering.md §3).
            parts[6] = self.target_shadow(a).map_or(0.0, |s| s.total());
            parts[7] = shared(a).0;
            Some(parts)
        };
        // The last part, the rays' path, is known at every point: it only scales the shadow's
        // tolerance (none beyond a backdrop, where the point has no value).
        let close = |exact: &Parts, interpolated: &Parts, tolerance: f64| {
            let (mut exact, mut interpolated) = (*exact, *interpolated);
            let path = if exact[7].is_finite() { exact[7] } else { 0.0 };
            (exact[7], interpolated[7]) = (path, path);
            parts_close(&exact, &interpolated, tolerance)
        };
        let (values, evaluated) = fill_grid((nx, nz), fill, &eval, &close, (progress, n_dir, total))?;
        let points = values
            .par_iter()
            .enumerate()
            .map(|(idx, parts)| {
                let a = grid.point(idx % nx, idx / nx);
                let (path, background) = shared(a);
                let parts = parts.as_ref()?;
                if !(path.is_finite() && background.is_finite()) {
                    return None;
                }
                Some(self.point_from(a, parts, path - parts[6], background))
            })
            .collect();
        Ok(Field {
            grid: grid.clone(),
            method: FieldMethod::Polar { directions: n_dir, radii: n_rad },
            points,
            evaluated,
        })
    }
}
