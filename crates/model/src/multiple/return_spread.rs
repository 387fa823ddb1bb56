//! Where a ray from the camera meets a plane in front of it: the spread that carries a target's
//! light back to the camera (docs/multiple-scattering.md §4).
//!
//! By reciprocity, the share of a Lambertian target's luminance `L(x)` that the camera sees at
//! the target's centre is the irradiance that a pencil of unit power from the camera, aimed at
//! that centre, puts on the target's face: `L_T = ∫ L(x) E_pencil(x) dA`. The pencil table's
//! photons (crates/model/src/multiple/green.rs) are that pencil; each time a photon first
//! passes one of a set of planes across the beam, at optical depth `τ_k`, its weight is
//! tallied by the apparent angle at which it crosses, `u = ρ / τ_k` (`ρ` its distance from the
//! axis there, so `u` is the tangent of the angle under which the camera sees the point).
//! Only the first passage counts: the target takes the light where it first meets it, and a
//! photon that passed the plane beside the target reaches the target's face later only by
//! turning back twice. The unscattered pencil (`e^{−τ}` at `u = 0`) is left out of the tally
//! and added exactly. All orders and all angles of scattering are in it, the wide ones
//! included, which a small-angle spread would lose.

use crate::quadrature::gauss_legendre8;
use std::sync::LazyLock;

/// Planes across the beam: logarithmic in `τ` from [`PLANE_FIRST`] to [`PLANE_LAST`].
pub const PLANES: usize = 100;
const PLANE_FIRST: f64 = 0.01;
const PLANE_LAST: f64 = 30.0;
/// Bins of `u`: `[0, U_MIN)`, then logarithmic up to [`U_MAX`], then all beyond.
const U_BINS: usize = 80;
const U_MIN: f64 = 1e-4;
const U_MAX: f64 = 20.0;
/// Values a plane holds: the bins' upper edges, and one for all light past the last.
const PER_PLANE: usize = U_BINS + 2;

/// The first passages of photons through the planes, summed over photons (the tally while a
/// table is traced).
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneCrossings {
    /// `weights[k · PER_PLANE + i]`: weight that first crossed plane `k` in bin `i`.
    weights: Vec<f64>,
}

impl Default for PlaneCrossings {
    fn default() -> Self {
        PlaneCrossings { weights: vec![0.0; PLANES * PER_PLANE] }
    }
}

impl PlaneCrossings {
    /// Notes a photon's straight step from `from` to `to` (optical units, the pencil along
    /// `+z`) with weight `w`; `deepest` is the largest `z` the photon has reached before it,
    /// and is moved on. Planes between `deepest` and the step's end are crossed for the first
    /// time.
    pub fn step(&mut self, from: [f64; 3], to: [f64; 3], w: f64, deepest: &mut f64) {
        if to[2] <= *deepest {
            return;
        }
        let first = first_plane_above(*deepest);
        *deepest = to[2];
        for k in first..PLANES {
            let tau = plane(k);
            if tau > to[2] {
                break;
            }
            let f = (tau - from[2]) / (to[2] - from[2]);
            let (x, y) = (from[0] + f * (to[0] - from[0]), from[1] + f * (to[1] - from[1]));
            self.weights[k * PER_PLANE + u_bin((x * x + y * y).sqrt() / tau)] += w;
        }
    }

    /// Adds another batch's tally.
    pub fn add(&mut self, other: &PlaneCrossings) {
        self.weights.iter_mut().zip(&other.weights).for_each(|(a, b)| *a += b);
    }

    /// The spread of `photons` traced photons.
    pub fn into_spread(self, photons: usize) -> ReturnSpread {
        let mut cumulative = self.weights;
        for row in cumulative.chunks_exact_mut(PER_PLANE) {
            let mut acc = 0.0;
            for v in row.iter_mut() {
                acc += *v / photons as f64;
                *v = acc;
            }
        }
        ReturnSpread::with_logs(cumulative)
    }
}

/// The scattered light's spread on every plane (see the module docs), per unit power.
#[derive(Debug, Clone, PartialEq)]
pub struct ReturnSpread {
    /// `cumulative[k · PER_PLANE + i]`: the scattered share first crossing plane `k` within
    /// bin `i`'s upper edge (the last: all of it).
    cumulative: Vec<f64>,
    /// Their logarithms (−∞ for none), for the reading between planes.
    ln_cumulative: Vec<f64>,
}

impl ReturnSpread {
    /// No scattered light at all (water that does not scatter).
    pub fn none() -> Self {
        ReturnSpread::with_logs(vec![0.0; PLANES * PER_PLANE])
    }

    fn with_logs(cumulative: Vec<f64>) -> Self {
        let ln_cumulative = cumulative.iter().map(|v| v.ln()).collect();
        ReturnSpread { cumulative, ln_cumulative }
    }

    /// The numbers, for the cache file.
    pub fn values(&self) -> &[f64] {
        &self.cumulative
    }

    /// Number of values [`ReturnSpread::values`] holds.
    pub const fn len() -> usize {
        PLANES * PER_PLANE
    }

    /// From the cache file's numbers; `None` if there are not [`ReturnSpread::len`] of them
    /// or a row is not a cumulative share (negative, not finite or falling).
    pub fn from_values(values: Vec<f64>) -> Option<Self> {
        let valid = values.len() == Self::len()
            && values.chunks_exact(PER_PLANE).all(|row| {
                row.iter().all(|v| v.is_finite() && *v >= 0.0) && row.windows(2).all(|w| w[1] >= w[0])
            });
        valid.then(|| ReturnSpread::with_logs(values))
    }

    /// The spread at optical depth `tau`: each bin's share read between the planes about it,
    /// geometrically where both are positive (the light falls about exponentially with depth),
    /// linearly otherwise; in proportion to `tau` in front of the first (single scattering),
    /// none past the last. Made once for the many look-ups of a target's return.
    pub fn at(&self, tau: f64) -> SpreadAt {
        let tau = tau.max(0.0);
        let (lo, hi, f, scale) = if tau < PLANE_FIRST {
            (0, 0, 0.0, tau / PLANE_FIRST)
        } else if tau >= PLANE_LAST {
            (PLANES - 1, PLANES - 1, 0.0, 0.0)
        } else {
            let x = (tau / PLANE_FIRST).ln() / plane_log_step();
            let k = (x as usize).min(PLANES - 2);
            (k, k + 1, x - k as f64, 1.0)
        };
        let (a, b) = (lo * PER_PLANE, hi * PER_PLANE);
        let scattered = std::array::from_fn(|i| {
            let (la, lb) = (self.ln_cumulative[a + i], self.ln_cumulative[b + i]);
            let between = if la.is_finite() && lb.is_finite() {
                (la + f * (lb - la)).exp()
            } else {
                self.cumulative[a + i] + f * (self.cumulative[b + i] - self.cumulative[a + i])
            };
            scale * between
        });
        SpreadAt { unscattered: (-tau).exp(), scattered }
    }
}

/// The spread at one depth ([`ReturnSpread::at`]).
#[derive(Debug, Clone, Copy)]
pub struct SpreadAt {
    unscattered: f64,
    /// The scattered share within each bin's upper edge (the last: all of it).
    scattered: [f64; PER_PLANE],
}

impl SpreadAt {
    /// The unscattered share `e^{−τ}`.
    pub fn unscattered(&self) -> f64 {
        self.unscattered
    }

    /// The share of the pencil's power that first meets the plane within the apparent angle
    /// whose tangent is `u`, unscattered included (linear in `u` inside a bin).
    pub fn within(&self, u: f64) -> f64 {
        if u <= 0.0 {
            return self.unscattered;
        }
        let row = &self.scattered;
        let scattered = if u >= U_MAX {
            row[PER_PLANE - 1]
        } else {
            let k = u_bin(u);
            let (lower, below) = if k == 0 { (0.0, 0.0) } else { (u_edge(k - 1), row[k - 1]) };
            below + (u - lower) / (u_edge(k) - lower) * (row[k] - below)
        };
        self.unscattered + scattered
    }

    /// The share of the pencil's power that first meets the plane within the rectangle of
    /// apparent angles `|u_x| ≤ a`, `|u_y| ≤ b` (tangents), unscattered included. The spread
    /// is the same in every direction about the pencil, so this is the mean over direction of
    /// [`SpreadAt::within`] out to the rectangle's edge, `(2/π) ∫_0^{π/2} F(R(θ)) dθ` with
    /// `R(θ) = min(a / cos θ, b / sin θ)`, by Gauss–Legendre on either side of the corner
    /// (docs/multiple-scattering.md §4).
    pub fn within_rectangle(&self, a: f64, b: f64) -> f64 {
        if a <= 0.0 || b <= 0.0 {
            return self.unscattered;
        }
        let corner = (b / a).atan();
        let below = gauss_legendre8(|t| self.within(a / t.cos()), 0.0, corner);
        let above = gauss_legendre8(|t| self.within(b / t.sin()), corner, std::f64::consts::FRAC_PI_2);
        std::f64::consts::FRAC_2_PI * (below + above)
    }
}

/// The planes' depths and the bins' upper edges, computed once (a table's photons cross
/// planes some ten million times).
struct Grid {
    planes: [f64; PLANES],
    u_edges: [f64; U_BINS + 1],
}

static GRID: LazyLock<Grid> = LazyLock::new(|| Grid {
    planes: std::array::from_fn(|k| PLANE_FIRST * (k as f64 * plane_log_step()).exp()),
    u_edges: std::array::from_fn(|i| U_MIN * (i as f64 * u_log_step()).exp()),
});

fn plane_log_step() -> f64 {
    (PLANE_LAST / PLANE_FIRST).ln() / (PLANES - 1) as f64
}

/// The depth of plane `k`.
fn plane(k: usize) -> f64 {
    GRID.planes[k]
}

/// The first plane deeper than `z`.
fn first_plane_above(z: f64) -> usize {
    if z < PLANE_FIRST {
        return 0;
    }
    let mut k = (((z / PLANE_FIRST).ln() / plane_log_step()) as usize).min(PLANES);
    while k > 0 && plane(k - 1) > z {
        k -= 1;
    }
    while k < PLANES && plane(k) <= z {
        k += 1;
    }
    k
}

fn u_log_step() -> f64 {
    (U_MAX / U_MIN).ln() / U_BINS as f64
}

/// The upper edge of bin `i` (bin 0 is `[0, U_MIN)`).
fn u_edge(i: usize) -> f64 {
    GRID.u_edges[i]
}

/// The bin of `u`: the first whose upper edge is above it (the last for all past [`U_MAX`]).
fn u_bin(u: f64) -> usize {
    if u >= U_MAX {
        return PER_PLANE - 1;
    }
    GRID.u_edges.partition_point(|&e| e <= u)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multiple::PencilField;
    use uwllf_optics::{HenyeyGreenstein, Phase};

    /// X-Val: at small optical depth the scattered light that meets the plane has been scattered
    /// once, at depth `z` by the angle `θ`, and crosses at `u = (τ − z) tan θ / τ`:
    /// `P(u < U) = ω₀ ∫_0^τ e^{−z} ∫_{θ < π/2, u < U} p(θ) e^{−(τ − z)/cos θ} 2π sin θ dθ dz`
    /// (midpoint sums), against the table's photons.
    #[test]
    fn a_thin_layer_returns_the_light_it_scatters_once() {
        let (g, albedo, tau) = (0.8, 0.5, 0.05);
        let pencil = PencilField::build_with(
            albedo,
            &Phase::HenyeyGreenstein(HenyeyGreenstein::new(g).unwrap()),
            200_000,
        );
        let spread = pencil.return_spread().at(tau);
        let hg = |t: f64| {
            (1.0 - g * g) / (4.0 * std::f64::consts::PI * (1.0 + g * g - 2.0 * g * t.cos()).powf(1.5))
        };
        let once = |u_max: f64| {
            let (nz, nt) = (200, 4000);
            let mut sum = 0.0;
            for i in 0..nz {
                let z = tau * (i as f64 + 0.5) / nz as f64;
                for j in 0..nt {
                    let t = std::f64::consts::FRAC_PI_2 * (j as f64 + 0.5) / nt as f64;
                    if (tau - z) * t.tan() < u_max * tau {
                        sum += hg(t)
                            * (-(tau - z) / t.cos()).exp()
                            * std::f64::consts::TAU
                            * t.sin()
                            * (-z).exp();
                    }
                }
            }
            albedo * sum * (tau / nz as f64) * (std::f64::consts::FRAC_PI_2 / nt as f64)
        };
        for u in [0.05, 0.3, 1.0, 1e3] {
            let (table, exact) = (spread.within(u) - spread.unscattered(), once(u));
            assert!((table / exact - 1.0).abs() < 0.05, "u < {u}: {table} vs {exact}");
        }
        assert!((spread.unscattered() - (-tau).exp()).abs() < 1e-15);
    }

    /// Energy: a photon that first meets a deeper plane met every shallower one first, so in
    /// water that does not absorb (no roulette: weights stay 1) the share that meets a plane
    /// never grows with depth and never exceeds the pencil's power, up to the noise of the
    /// photons' unscattered share against the exact `e^{−τ}` (about 2e-3 at 40 000 photons).
    #[test]
    fn no_more_light_meets_a_deeper_plane() {
        let pencil = PencilField::build_with(
            1.0,
            &Phase::HenyeyGreenstein(HenyeyGreenstein::new(0.8).unwrap()),
            40_000,
        );
        let spread = pencil.return_spread();
        let all = |k: usize| spread.at(plane(k)).within(f64::INFINITY);
        for k in 0..PLANES {
            assert!(all(k) <= 1.0 + 6e-3, "plane {k} at {}: {}", plane(k), all(k));
            if k > 0 {
                assert!(all(k) <= all(k - 1) + 6e-3, "plane {k}: {} after {}", all(k), all(k - 1));
            }
        }
        // Scattering is not loss: near the source almost all of the power meets the plane.
        assert!(all(0) > 0.99, "{}", all(0));
    }

    /// X-Val: the share within a rectangle is the spread's density summed over it, cell by
    /// cell of a fine grid (the density `F'(u) / 2πu` of the table's piecewise-linear `F`),
    /// with the small disc about the pencil, where the density is steep, taken whole; a square
    /// lies between its inner and outer discs.
    #[test]
    fn the_share_within_a_rectangle_is_the_density_summed_over_it() {
        let pencil = PencilField::build_with(
            0.8,
            &Phase::HenyeyGreenstein(HenyeyGreenstein::new(0.8).unwrap()),
            40_000,
        );
        for tau in [0.5, 3.0, 7.0] {
            let spread = pencil.return_spread().at(tau);
            let density = |u: f64| {
                let h = 1e-4 * u;
                (spread.within(u + h) - spread.within(u - h)) / (2.0 * h) / (std::f64::consts::TAU * u)
            };
            for (a, b) in [(0.1, 0.08), (0.02, 0.05)] {
                let n = 800;
                let (dx, dy) = (a / n as f64, b / n as f64);
                let disc = 3.0 * dx.max(dy);
                let mut sum = 0.0;
                for i in 0..n {
                    for j in 0..n {
                        let u = ((i as f64 + 0.5) * dx).hypot((j as f64 + 0.5) * dy);
                        if u > disc {
                            sum += density(u) * dx * dy;
                        }
                    }
                }
                // The quarter's sum for the whole rectangle, and the disc's share (its
                // quarter's cells were left out) whole.
                let by_cells = 4.0 * sum + spread.within(disc);
                let rect = spread.within_rectangle(a, b);
                assert!((rect / by_cells - 1.0).abs() < 2e-3, "τ {tau}, {a} × {b}: {rect} vs {by_cells}");
            }
            let (inner, outer) = (spread.within(0.05), spread.within(0.05 * std::f64::consts::SQRT_2));
            let square = spread.within_rectangle(0.05, 0.05);
            assert!(inner < square && square < outer, "τ {tau}: {inner} < {square} < {outer}");
            assert_eq!(spread.within_rectangle(0.0, 0.1), spread.unscattered());
        }
    }

    #[test]
    fn water_that_absorbs_all_returns_only_the_unscattered_light() {
        // X-Val: Beer–Lambert, e^{−τ} whatever the angle.
        let pencil = PencilField::build_with(
            0.0,
            &Phase::HenyeyGreenstein(HenyeyGreenstein::new(0.9).unwrap()),
            10_000,
        );
        for tau in [0.001, 0.5, 3.0, 12.0, 40.0] {
            for u in [0.0, 0.01, 1.0, 100.0] {
                assert_eq!(pencil.return_spread().at(tau).within(u), (-tau).exp());
            }
        }
    }

    #[test]
    fn bins_and_planes_are_found_as_a_search_finds_them() {
        for i in 0..5000 {
            let u = 1e-6 * 1.004_f64.powi(i);
            let expected =
                if u >= U_MAX { PER_PLANE - 1 } else { (0..=U_BINS).find(|&k| u_edge(k) > u).unwrap() };
            assert_eq!(u_bin(u), expected, "u = {u}");
            let z = 1e-4 * 1.003_f64.powi(i);
            assert_eq!(
                first_plane_above(z),
                (0..PLANES).find(|&k| plane(k) > z).unwrap_or(PLANES),
                "z = {z}"
            );
        }
    }

    #[test]
    fn a_step_counts_each_plane_once_where_it_first_crosses_it() {
        let mut c = PlaneCrossings::default();
        let mut deepest = 0.0;
        // Out along the axis, back, and out again: the planes of the first leg only.
        c.step([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1.0, &mut deepest);
        c.step([0.0, 0.0, 1.0], [0.0, 0.0, 0.5], 1.0, &mut deepest);
        c.step([0.0, 0.0, 0.5], [0.3, 0.0, 2.0], 0.5, &mut deepest);
        let spread = c.into_spread(1);
        for k in 0..PLANES {
            let last = spread.cumulative[k * PER_PLANE + PER_PLANE - 1];
            let expected = if plane(k) <= 1.0 {
                1.0
            } else if plane(k) <= 2.0 {
                0.5
            } else {
                0.0
            };
            assert_eq!(last, expected, "plane {k} at {}", plane(k));
        }
        // The second leg crosses the plane at τ = 1.5 at x = 0.2, u = 0.133.
        let k = first_plane_above(1.5);
        let row = &spread.cumulative[k * PER_PLANE..(k + 1) * PER_PLANE];
        let x = 0.3 * (plane(k) - 0.5) / 1.5;
        let i = u_bin(x / plane(k));
        assert_eq!((row[i - 1], row[i]), (0.0, 0.5));
    }
}
