//! The project's multiple-scattering model (`scattering = "multiple"`,
//! docs/multiple-scattering.md).
//!
//! The paper's Eq. 1–7 keep their structure (the received illuminance from the target's
//! luminance, the path luminance integrated along the line of sight, the contrast of Eq. 7);
//! what changes is the light in the water and on the way back:
//!
//! - [`green`]: the light field of a pencil beam in infinite water, in optical units,
//!   tabulated once per water by photon transport and cached on disk;
//! - [`lamp_field`]: one lamp's scattered light, the pencil's summed over its cone;
//! - [`return_spread`]: where the scattered light of a ray from the camera meets a plane in
//!   front of it (tallied with the pencil's table), which carries a target's light back to the
//!   camera and sets the light that reaches the line of sight through the target's place.
//!
//! The unscattered beam stays exact (`I e^{−c l} / l²` inside the cone, as in
//! `crate::beam_spread` without Duntley's spread term); the path luminance is the exact
//! integral form of the radiative transfer equation along the line of sight,
//! `L = ∫ e^{−c s} j(s) ds`, with the emission `j` of the unscattered beam (single
//! scattering) and of the lamps' scattered light (the tables).

mod angle_sampler;
mod azimuth;
pub mod forward_share;
pub mod green;
pub mod lamp_field;
pub mod return_spread;
pub mod walls;

use std::sync::Arc;

use uwllf_optics::{Target, Water};

use crate::per_level::PerLevel;

pub use green::PencilField;
pub use lamp_field::LampField;
pub use return_spread::ReturnSpread;
use return_spread::SpreadAt;
pub use walls::{WallPath, Walls};

/// Gaps of the shadow's table \[m\]: logarithmic from this…
const GAP_MIN_M: f64 = 1e-4;
/// … over this many optical lengths, in so many points.
const GAP_OPTICAL_LENGTHS: f64 = 40.0;
const GAP_POINTS: usize = 121;

/// What the multiple-scattering model needs of the target, prepared once per model: its
/// size, the water's return spread (in the pencil's table), and the share of light leaving the
/// target's plane that reaches a point `gap` in front of it within the target's angular radius
/// (the shadow of [`crate::path::LineOfSight::target_shadow`]).
#[derive(Debug, Clone)]
pub struct TargetReturn {
    pencil: Arc<PencilField>,
    c: f64,
    half_w_m: f64,
    half_h_m: f64,
    radius_m: f64,
    ln_gap_min: f64,
    ln_gap_step: f64,
    /// `T(gap, R / gap)` on the gap grid.
    beyond: Vec<f64>,
}

impl TargetReturn {
    /// Prepares `target` in `water`, whose pencil table is `pencil`.
    pub fn new(water: &Water, target: &Target, pencil: Arc<PencilField>) -> Self {
        let c = water.c_per_m();
        let radius_m = (target.width_m() * target.height_m() / std::f64::consts::PI).sqrt();
        let ln_gap_min = GAP_MIN_M.ln();
        let ln_gap_step =
            ((GAP_OPTICAL_LENGTHS / c).max(2.0 * GAP_MIN_M).ln() - ln_gap_min) / (GAP_POINTS - 1) as f64;
        let beyond = (0..GAP_POINTS)
            .map(|i| {
                let gap = (ln_gap_min + i as f64 * ln_gap_step).exp();
                pencil.return_spread().at(c * gap).within(radius_m / gap)
            })
            .collect();
        TargetReturn {
            pencil,
            c,
            half_w_m: 0.5 * target.width_m(),
            half_h_m: 0.5 * target.height_m(),
            radius_m,
            ln_gap_min,
            ln_gap_step,
            beyond,
        }
    }

    /// The radius \[m\] of the disc of the target's area.
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    /// What the camera sees at the target's centre at `range_m` of a light as bright all over
    /// the target as at its centre, per unit of it: the unscattered share and the scattered
    /// share on the whole target ([`target_return`]'s evenly lit target).
    pub fn evenly_lit_share(&self, range_m: f64) -> f64 {
        self.pencil
            .return_spread()
            .at(self.c * range_m)
            .within_rectangle(self.half_w_m / range_m, self.half_h_m / range_m)
    }

    /// The share of the light leaving the target's plane that arrives `gap_m` \[m\] in front of
    /// it from within the target's angular radius (interpolated; 1 at the plane, 0 past the table).
    pub fn beyond(&self, gap_m: f64) -> f64 {
        if gap_m <= GAP_MIN_M {
            return self.beyond[0];
        }
        let x = (gap_m.ln() - self.ln_gap_min) / self.ln_gap_step;
        if x >= (GAP_POINTS - 1) as f64 {
            return 0.0;
        }
        let i = x as usize;
        let f = x - i as f64;
        self.beyond[i] + f * (self.beyond[i + 1] - self.beyond[i])
    }

    /// The luminance the camera sees at the target's centre at `range_m`, from its own
    /// luminance (or anything proportional to it), the sum of `parts` lights:
    /// `light_at(part, x, y, h, scattered)` ([`Lights`], [`target_return`]). `mirrored(part)`: that part's light
    /// is the same at `(x, y)` and `(x, −y)` (a lamp in the plane through the target's centre
    /// and the camera that holds its `x` axis), so half the target is evaluated for it.
    pub fn luminance(
        &self,
        range_m: f64,
        parts: usize,
        mirrored: impl Fn(usize) -> bool,
        light_at: impl Fn(usize, f64, f64, f64, bool) -> (PerLevel, PerLevel),
    ) -> PerLevel {
        target_return(
            self.pencil.return_spread(),
            self.c,
            range_m,
            Face { half_w_m: self.half_w_m, half_h_m: self.half_h_m },
            Lights { parts, mirrored, light_at },
        )
    }
}

/// Whether the target's luminance at its corners and edge midpoints is within 2 % of its
/// centre's, in every level: `luminance[i][j]` at `(i − 1, j − 1)` half-widths.
fn evenly_lit(luminance: &[[PerLevel; 3]; 3]) -> bool {
    let c = luminance[1][1].total();
    luminance.iter().flatten().all(|l| (l.total() - c).abs() <= 0.02 * c)
}

/// Whether the target's luminance, averaged over its four reflections `(±x, ±y)`, is within 2 %
/// of its centre's at its corners and edge midpoints (`luminance` as in [`evenly_lit`]). The
/// return's weights are the same at the four, so a light that varies linearly across the
/// target returns what one as bright as its centre does.
fn evenly_lit_on_average(luminance: &[[PerLevel; 3]; 3]) -> bool {
    let l = |i: usize, j: usize| luminance[i][j].total();
    let c = l(1, 1);
    let corners = 0.25 * (l(0, 0) + l(0, 2) + l(2, 0) + l(2, 2));
    let across = 0.5 * (l(0, 1) + l(2, 1));
    let up = 0.5 * (l(1, 0) + l(1, 2));
    [corners, across, up].iter().all(|v| (v - c).abs() <= 0.02 * c)
}

/// A rectangular target's face: `2 half_w × 2 half_h` \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Face {
    /// Half the width \[m\].
    pub half_w_m: f64,
    /// Half the height \[m\].
    pub half_h_m: f64,
}

/// The light on a target as a sum of `parts` (one a lamp). Part `k`'s luminance at `(x, y)`
/// from the target's centre, in its plane, is `light_at(k, x, y, h, scattered)`: (its
/// unscattered light averaged over a patch `h` \[m\] wide either way (0: the point), its
/// scattered light at the point when `scattered`, else zero); `mirrored(k)`: it is the same at
/// `(x, −y)`. The return is linear in the light, so each part takes the coarsest sum its own
/// light allows: a wide lamp that lights the target evenly needs no grid beside a narrow one
/// that does not.
pub struct Lights<M, L> {
    /// How many parts.
    pub parts: usize,
    /// Whether a part's light is the same at `(x, y)` and `(x, −y)`.
    pub mirrored: M,
    /// A part's (unscattered, scattered) luminance at `(x, y)`.
    pub light_at: L,
}

/// Points across the target (each way) at which the return's blur is summed.
const RETURN_GRID: usize = 11;

/// The return's weights of the grid's cells beside the centre, by `(|i|, |j|)`, and the centre
/// cell's scattered share.
struct GridShares {
    inner_share: f64,
    shares: [[f64; RETURN_GRID / 2 + 1]; RETURN_GRID / 2 + 1],
    dx: f64,
    dy: f64,
    cell_half_m: f64,
}

impl GridShares {
    /// The grid over `face` at `range_m`, the spread `spread_here`, whose scattered share on the
    /// whole target is `on_target`.
    fn new(spread_here: &SpreadAt, range_m: f64, face: Face, on_target: f64) -> Self {
        let Face { half_w_m, half_h_m } = face;
        let (dx, dy) = (2.0 * half_w_m / RETURN_GRID as f64, 2.0 * half_h_m / RETURN_GRID as f64);
        // Each cell's light is its patch's (half the side of a square of its area either way),
        // so a cone's edge that crosses the board moves the return smoothly.
        let cell_half_m = 0.5 * (dx * dy).sqrt();
        // The centre cell: the scattered share on it, where the spread is steepest.
        let inner_share =
            spread_here.within_rectangle(0.5 * dx / range_m, 0.5 * dy / range_m) - spread_here.unscattered();
        let inner = (dx * dy / std::f64::consts::PI).sqrt() / range_m;
        let within = |w: f64| spread_here.within(w) - spread_here.unscattered();
        // Every other cell: the spread's density at its centre times its solid angle, scaled so
        // the cells of one ring of the grid hold what the spread puts there, and then all of
        // them so that they hold what lands on the target beside the centre cell (an evenly lit
        // target returns the same by either branch). The share depends on |i| and |j| only.
        let share = |i: usize, j: usize| -> f64 {
            let (x, y) = (i as f64 * dx, j as f64 * dy);
            let w = x.hypot(y) / range_m;
            // P(w − h/2 < |u| < w + h/2) spread over the annulus, times the cell's share of it.
            let h = dx.min(dy) / range_m;
            let lo = (w - 0.5 * h).max(inner);
            let hi = w + 0.5 * h;
            let annulus = std::f64::consts::PI * (hi * hi - lo * lo);
            if annulus <= 0.0 {
                return 0.0;
            }
            (within(hi) - within(lo)).max(0.0) * (dx * dy / (range_m * range_m)) / annulus
        };
        let mut shares = [[0.0; RETURN_GRID / 2 + 1]; RETURN_GRID / 2 + 1];
        let mut held = 0.0;
        for (i, row) in shares.iter_mut().enumerate() {
            for (j, s) in row.iter_mut().enumerate() {
                *s = if i == 0 && j == 0 { 0.0 } else { share(i, j) };
                // Each (|i|, |j|) stands for 4 cells, or 2 on the centre lines.
                held += *s * if i == 0 || j == 0 { 2.0 } else { 4.0 };
            }
        }
        let scale = if held > 0.0 { (on_target - inner_share).max(0.0) / held } else { 0.0 };
        for s in shares.iter_mut().flatten() {
            *s *= scale;
        }
        GridShares { inner_share, shares, dx, dy, cell_half_m }
    }

    /// The scattered light the grid brings to the centre from a light whose centre is
    /// `centre` and whose light over a cell at `(x, y)` is `light_over(x, y, h)`.
    fn sum(
        &self,
        centre: PerLevel,
        mirrored: bool,
        light_over: impl Fn(f64, f64, f64) -> PerLevel,
    ) -> PerLevel {
        let mut total = centre * self.inner_share;
        let half = (RETURN_GRID / 2) as i64;
        for i in -half..=half {
            for j in if mirrored { 0..=half } else { -half..=half } {
                // A mirrored row above the centre stands for the one below it too.
                let s = self.shares[i.unsigned_abs() as usize][j.unsigned_abs() as usize]
                    * if mirrored && j > 0 { 2.0 } else { 1.0 };
                if s > 0.0 {
                    total += light_over(i as f64 * self.dx, j as f64 * self.dy, self.cell_half_m) * s;
                }
            }
        }
        total
    }
}

/// The luminance \[cd/m²\] the camera sees at the centre of a rectangular target `face` at
/// `range_m` \[m\] lit by `lights`: the unscattered centre plus the light from every part of
/// the target that scattering brings into the centre's line of sight
/// (docs/multiple-scattering.md §4). By reciprocity the weights are where a ray from the
/// camera first meets the target's plane, [`ReturnSpread`] at `τ = c r`; a ray that lands
/// beside the target brings none of its light. The target is cut into a grid of cells; each
/// takes the spread's share of the apparent angles it spans (the centre cell, the share on its
/// own rectangle), all of them together the share on the whole target. A light within 2 % of
/// its centre's at the corners and edge midpoints takes the share on the whole target at once.
///
/// ```text
/// L_T = e^{−c r} L(0) + Σ_cells P_τ(u ∈ cell) · L(cell)
/// ```
pub fn target_return<M: Fn(usize) -> bool, L: Fn(usize, f64, f64, f64, bool) -> (PerLevel, PerLevel)>(
    spread: &ReturnSpread,
    c_per_m: f64,
    range_m: f64,
    face: Face,
    lights: Lights<M, L>,
) -> PerLevel {
    let Face { half_w_m, half_h_m } = face;
    let spread_here = spread.at(c_per_m * range_m);
    let scatters = spread_here.unscattered() < 1.0;
    // The scattered share that lands on the whole target.
    let on_target = if scatters {
        spread_here.within_rectangle(half_w_m / range_m, half_h_m / range_m) - spread_here.unscattered()
    } else {
        0.0
    };
    // Built for the first light that needs it.
    let mut grid: Option<GridShares> = None;
    let mut total = PerLevel::ZERO;
    for part in 0..lights.parts {
        let at = |x: f64, y: f64, h: f64, scattered: bool| (lights.light_at)(part, x, y, h, scattered);
        let mirrored = (lights.mirrored)(part);
        let (direct, scattered) = at(0.0, 0.0, 0.0, true);
        let centre = direct + scattered;
        total += centre * spread_here.unscattered();
        if !scatters {
            continue;
        }
        // The corners, edge midpoints and centre first: an evenly lit target needs no more.
        let mut coarse = [[(PerLevel::ZERO, PerLevel::ZERO); 3]; 3];
        for (i, row) in coarse.iter_mut().enumerate() {
            for j in [1, 2, 0] {
                row[j] = if i == 1 && j == 1 {
                    (direct, scattered)
                } else if mirrored && j == 0 {
                    row[2]
                } else {
                    at((i as f64 - 1.0) * half_w_m, (j as f64 - 1.0) * half_h_m, 0.0, true)
                };
            }
        }
        if evenly_lit(&coarse.map(|row| row.map(|(d, s)| d + s))) {
            // The whole target as bright as its centre: the scattered share on it is all there
            // is to add.
            total += centre * on_target;
            continue;
        }
        let grid = grid.get_or_insert_with(|| GridShares::new(&spread_here, range_m, face, on_target));
        if evenly_lit_on_average(&coarse.map(|row| row.map(|(_, s)| s))) {
            // The scattered light is smooth, and here even but for a slope that the return's
            // symmetric weights cancel: the grid for the unscattered cone alone, which needs no
            // table.
            total += scattered * on_target;
            total += grid.sum(direct, mirrored, |x, y, h| at(x, y, h, false).0);
        } else {
            total += grid.sum(centre, mirrored, |x, y, h| {
                let (d, s) = at(x, y, h, true);
                d + s
            });
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use uwllf_optics::{Level, PetzoldWater, Phase, Tabulated};

    use super::{Face, Lights, PencilField, PerLevel, ReturnSpread, target_return};

    fn level(v: f64) -> PerLevel {
        let mut p = PerLevel::ZERO;
        p.add_to(Level::Rdlf, v);
        p
    }

    fn pencil() -> PencilField {
        let phase = Phase::Tabulated(Tabulated::petzold(PetzoldWater::TurbidHarbor));
        PencilField::build_with(0.8, &phase, 20_000)
    }

    const FACE: Face = Face { half_w_m: 0.27, half_h_m: 0.225 };

    /// A light's (unscattered, scattered) luminance at `(x, y)`.
    type Light = fn(f64, f64) -> (f64, f64);

    /// What a target `FACE` at `range_m` in water of `c` 1.37 /m returns of one light,
    /// `(unscattered, scattered)` at `(x, y)`, mirrored or not.
    fn returned(
        spread: &ReturnSpread,
        range_m: f64,
        mirrored: bool,
        light: impl Fn(f64, f64) -> (f64, f64),
    ) -> f64 {
        let lights = Lights {
            parts: 1,
            mirrored: move |_| mirrored,
            light_at: move |_, x, y, _, scattered| {
                let (d, s) = light(x, y);
                (level(d), level(if scattered { s } else { 0.0 }))
            },
        };
        target_return(spread, 1.37, range_m, FACE, lights).total()
    }

    #[test]
    fn a_mirrored_target_returns_what_the_whole_one_does() {
        let pencil = pencil();
        // Lit unevenly (so the grid is used, for the scattered light too), the same above and
        // below y = 0.
        let light = |x: f64, y: f64| {
            let l = if x > 0.05 { 3.0 } else { 1.0 } + 0.1 * y * y + 0.4 * x + 2.0 * y.abs();
            (l, 0.5 * l)
        };
        for range_m in [0.3, 2.0, 7.0] {
            let a = returned(pencil.return_spread(), range_m, false, light);
            let b = returned(pencil.return_spread(), range_m, true, light);
            assert!((a / b - 1.0).abs() < 1e-12, "{range_m} m: {a} vs {b}");
        }
    }

    /// A target lit evenly but for its corners takes the grid (the corners are off by more than
    /// the 2 % that lets the whole target be summed at once), whose cells never sample the
    /// corners: it must return what the evenly lit one does, the spread's share on the whole
    /// rectangle, whether the corners' light is unscattered or scattered. The cells' own
    /// density sums held 1–2 % less (0.981–0.993 of it at 0.3–8 m).
    #[test]
    fn an_evenly_lit_target_returns_the_same_by_the_grid_and_at_once() {
        let pencil = pencil();
        let (hw, hh) = (FACE.half_w_m, FACE.half_h_m);
        let corner = |x: f64, y: f64| {
            if (x.abs() - hw).abs() < 1e-12 && (y.abs() - hh).abs() < 1e-12 { 1.04 } else { 1.0 }
        };
        for range_m in [0.3, 1.0, 2.0, 5.1, 8.0] {
            let spread = pencil.return_spread();
            let even = returned(spread, range_m, false, |_, _| (1.0, 0.0));
            let on_target = spread.at(1.37 * range_m).within_rectangle(hw / range_m, hh / range_m);
            assert!((even / on_target - 1.0).abs() < 1e-12, "{range_m} m: {even} vs {on_target}");
            for scattered in [false, true] {
                let light = |x, y| if scattered { (0.0, corner(x, y)) } else { (corner(x, y), 0.0) };
                let by_grid = returned(spread, range_m, false, light);
                assert!(
                    (by_grid / even - 1.0).abs() < 1e-12,
                    "scattered {scattered}, {range_m} m: {by_grid} vs {even}"
                );
            }
        }
    }

    /// The return's weights are the same at `(±x, ±y)`, so a light that slopes across the
    /// target returns what its centre's does: the grid's sum of a sloping unscattered light is
    /// the scattered one's, taken at once.
    #[test]
    fn a_slope_across_the_target_returns_what_its_centre_does() {
        let pencil = pencil();
        let slope = |x: f64, y: f64| 1.0 + 0.6 * x - 0.5 * y;
        for range_m in [0.3, 1.0, 2.0, 5.1, 8.0] {
            let spread = pencil.return_spread();
            let g = returned(spread, range_m, false, |x, y| (slope(x, y), 0.0));
            let o = returned(spread, range_m, false, |x, y| (0.0, slope(x, y)));
            let c = returned(spread, range_m, false, |_, _| (1.0, 0.0));
            assert!(
                (g / c - 1.0).abs() < 1e-12 && (o / c - 1.0).abs() < 1e-12,
                "{range_m} m: {g}, {o} vs {c}"
            );
        }
    }

    /// Two lamps return what each does alone, summed: one lights the target evenly, the other
    /// crosses it with its cone's edge.
    #[test]
    fn two_lights_return_the_sum_of_each() {
        let pencil = pencil();
        let spread = pencil.return_spread();
        let lights: [Light; 2] =
            [|_, _| (2.0, 0.3), |x, y| (if x > 0.1 { 5.0 } else { 0.0 }, 1.0 + x * x + y * y)];
        for range_m in [0.3, 2.0, 7.0] {
            let alone: f64 = lights.iter().map(|&l| returned(spread, range_m, false, l)).sum();
            let both = Lights {
                parts: 2,
                mirrored: |_| false,
                light_at: |k: usize, x, y, _, scattered: bool| {
                    let (d, s) = lights[k](x, y);
                    (level(d), level(if scattered { s } else { 0.0 }))
                },
            };
            let together = target_return(spread, 1.37, range_m, FACE, both).total();
            assert!((together / alone - 1.0).abs() < 1e-12, "{range_m} m: {together} vs {alone}");
        }
    }
}
