//! A tabulated inverse CDF of one angle: the polar-angle sampler of the peaked phase functions
//! (docs/model.md §1, [`crate::sampling`]) and the two tables of the glow strategies
//! ([`crate::glow`]).
//!
//! A density `f(θ) ≥ 0` on a grid of nodes is cut into cells; each cell's mass is 8-point
//! Gauss–Legendre of `f` (in `ln θ` on the logarithmic cells of the forward peak, where `f θ`
//! is smooth). Within a cell the density is a power law `∝ θ^k` through `f` at both ends on
//! the logarithmic cells (exact for a power-law peak) and linear in θ on the others, scaled to
//! the cell's mass; both shapes invert in closed form, so sampling is a guided search of a few
//! nodes (`crate::guide`) and a few transcendental functions, and [`InverseCdf::density`] and [`InverseCdf::cdf_at`] give
//! exactly the distribution that [`InverseCdf::sample`] draws from.

use crate::guide::{Binning, Guide};

/// 8-point Gauss–Legendre nodes (positive half) and weights on [−1, 1] (Abramowitz & Stegun
/// 25.4.30), exact for polynomials of degree 15.
const GL8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
];

/// `∫_a^b f(x) dx` by 8-point Gauss–Legendre.
pub(crate) fn gauss_legendre8(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    GL8.iter().map(|&(x, w)| w * (f(mid - half * x) + f(mid + half * x))).sum::<f64>() * half
}

/// The shape of the sampled density `f(θ)` within one cell `[θ_a, θ_b]`, scaled so that the
/// cell holds its mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum CellShape {
    /// `f ∝ (θ/θ_a)^k` through the values of `f` at both ends.
    PowerLaw {
        /// Exponent `k` (dimensionless).
        k: f64,
        /// `ln(θ_b/θ_a)`, worked out once.
        ln_r: f64,
        /// `e^q − 1` with `q = (k + 1) ln(θ_b/θ_a)`, worked out once.
        exp_m1_q: f64,
    },
    /// `f` linear in θ between its values at both ends (up to the cell's scale).
    Linear {
        /// `f(θ_a)`.
        fa: f64,
        /// `f(θ_b)`.
        fb: f64,
    },
}

/// One cell of the table: everything a look-up reads, in one cache line.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
struct Cell {
    /// Its first node θ_a \[rad\].
    a: f64,
    /// The CDF at θ_a.
    cdf: f64,
    /// Its last node θ_b \[rad\].
    b: f64,
    /// Its normalised mass.
    mass: f64,
    shape: CellShape,
}

/// Bins of the CDF's guide, about one a cell or more (the tables have 2 000–6 000 cells).
const CDF_BINS: usize = 8192;

/// The inverse CDF of a density of one angle on a grid.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct InverseCdf {
    /// The cells between the grid's increasing nodes, each with the normalised CDF at its first
    /// node (0 at the first cell; 1 exactly at the last node) and its normalised mass (kept
    /// apart from the CDF so that small cells near `P = 1` keep their digits).
    cells: Vec<Cell>,
    /// Where among the cells' first nodes an angle falls, and among their CDFs a probability
    /// (`crate::guide`).
    node_guide: Guide,
    cdf_guide: Guide,
    /// `∫ f dθ` over the grid before normalising.
    pub(crate) raw_total: f64,
}

impl InverseCdf {
    /// The table of `f` on `nodes_rad` (increasing, at least two). Cells `[a, b]` with `a > 0`
    /// and `b ≤ log_end_rad` are logarithmic (a power law through `f(a)` and `f(b)`, both
    /// > 0); the others linear.
    pub(crate) fn new(nodes_rad: Vec<f64>, f: impl Fn(f64) -> f64, log_end_rad: f64) -> Self {
        let cells = nodes_rad.len() - 1;
        let mut mass = Vec::with_capacity(cells);
        let mut shape = Vec::with_capacity(cells);
        for w in nodes_rad.windows(2) {
            let (a, b) = (w[0], w[1]);
            if a > 0.0 && b <= log_end_rad * (1.0 + 1e-12) {
                let m = gauss_legendre8(
                    |s| {
                        let t = s.exp();
                        f(t) * t
                    },
                    a.ln(),
                    b.ln(),
                );
                mass.push(m);
                let (k, ln_r) = ((f(b).ln() - f(a).ln()) / (b / a).ln(), (b / a).ln());
                shape.push(CellShape::PowerLaw { k, ln_r, exp_m1_q: ((k + 1.0) * ln_r).exp_m1() });
            } else {
                mass.push(gauss_legendre8(&f, a, b));
                shape.push(CellShape::Linear { fa: f(a), fb: f(b) });
            }
        }
        let raw_total: f64 = mass.iter().sum();
        let mut cdf = Vec::with_capacity(nodes_rad.len());
        let mut running = 0.0;
        cdf.push(0.0);
        for m in &mut mass {
            *m /= raw_total;
            running += *m;
            cdf.push(running);
        }
        // Exactly 1 at the end, so that ξ < 1 never falls beyond the last cell.
        let last = cdf.len() - 1;
        cdf[last] = 1.0;
        let cells = (0..cells)
            .map(|i| Cell {
                a: nodes_rad[i],
                cdf: cdf[i],
                b: nodes_rad[i + 1],
                mass: mass[i],
                shape: shape[i],
            })
            .collect();
        // The last node and the CDF's 1 are left out of the guides: a value at or beyond them
        // falls in the last cell either way.
        let lo = nodes_rad.iter().copied().find(|&t| t > 0.0).unwrap_or(f64::MIN_POSITIVE);
        let node_guide = Guide::new(&nodes_rad[..last], Binning::Octaves { lo });
        let cdf_guide = Guide::new(&cdf[..last], Binning::Unit { bins: CDF_BINS });
        Self { cells, node_guide, cdf_guide, raw_total }
    }

    /// The grid's first and last node \[rad\].
    pub(crate) fn domain(&self) -> (f64, f64) {
        (self.cells[0].a, self.cells[self.cells.len() - 1].b)
    }

    /// The cells of the table.
    #[cfg(test)]
    pub(crate) fn cell_count(&self) -> usize {
        self.cells.len()
    }

    /// Cell `i`: its nodes `(θ_a, θ_b)` \[rad\], the CDF at `θ_a` and its mass.
    #[cfg(test)]
    pub(crate) fn cell(&self, i: usize) -> ((f64, f64), f64, f64) {
        let c = &self.cells[i];
        ((c.a, c.b), c.cdf, c.mass)
    }

    /// The cell whose nodes hold `theta` (the first or last beyond the grid).
    fn cell_of(&self, theta: f64) -> &Cell {
        let cells = &self.cells;
        let i = self.node_guide.count_at_most(theta, |i| cells[i].a).saturating_sub(1).min(cells.len() - 1);
        &cells[i]
    }

    /// θ \[rad\] for `xi` in [0, 1].
    pub(crate) fn sample(&self, xi: f64) -> f64 {
        let target = xi.clamp(0.0, 1.0);
        let cells = &self.cells;
        let i = self.cdf_guide.count_at_most(target, |i| cells[i].cdf).saturating_sub(1).min(cells.len() - 1);
        let &Cell { a, b, cdf, mass: m, shape } = &cells[i];
        let u = if m > 0.0 { ((target - cdf) / m).clamp(0.0, 1.0) } else { 0.0 };
        let theta = match shape {
            CellShape::PowerLaw { k, ln_r, exp_m1_q } => {
                if ((k + 1.0) * ln_r).abs() < 1e-12 {
                    a * (u * ln_r).exp()
                } else {
                    a * ((u * exp_m1_q).ln_1p() / (k + 1.0)).exp()
                }
            }
            CellShape::Linear { fa, fb } => {
                // The root of the quadratic CDF in the form without cancellation; its
                // denominator is 0 only at u = 0 with fa = 0.
                let (sum, denom) = (fa + fb, fa + (fa * fa * (1.0 - u) + u * fb * fb).sqrt());
                let t = if sum <= 0.0 {
                    u
                } else if denom > 0.0 {
                    u * sum / denom
                } else {
                    0.0
                };
                a + t * (b - a)
            }
        };
        theta.clamp(a, b)
    }

    /// The CDF at `theta` \[rad\] (clamped to the grid): the inverse of
    /// [`sample`](Self::sample).
    pub(crate) fn cdf_at(&self, theta: f64) -> f64 {
        let (lo, hi) = self.domain();
        let theta = theta.clamp(lo, hi);
        let &Cell { a, b, cdf, mass, shape } = self.cell_of(theta);
        let u = match shape {
            CellShape::PowerLaw { k, ln_r, exp_m1_q } => {
                if ((k + 1.0) * ln_r).abs() < 1e-12 {
                    (theta / a).ln() / ln_r
                } else {
                    ((k + 1.0) * (theta / a).ln()).exp_m1() / exp_m1_q
                }
            }
            CellShape::Linear { fa, fb } => {
                let t = (theta - a) / (b - a);
                let sum = fa + fb;
                if sum > 0.0 { (fa * t + 0.5 * (fb - fa) * t * t) / (0.5 * sum) } else { t }
            }
        };
        (cdf + mass * u.clamp(0.0, 1.0)).min(1.0)
    }

    /// The normalised density the table draws θ with, per radian, at `theta` (0 outside the
    /// grid).
    pub(crate) fn density(&self, theta: f64) -> f64 {
        let (lo, hi) = self.domain();
        if !(theta >= lo && theta <= hi) {
            return 0.0;
        }
        let &Cell { a, b, mass: m, shape, .. } = self.cell_of(theta);
        match shape {
            CellShape::PowerLaw { k, ln_r, exp_m1_q } => {
                let q = (k + 1.0) * ln_r;
                let integral = if q.abs() < 1e-12 { a * ln_r } else { a * exp_m1_q / (k + 1.0) };
                m * (k * (theta / a).ln()).exp() / integral
            }
            CellShape::Linear { fa, fb } => {
                let sum = fa + fb;
                if sum > 0.0 {
                    let t = (theta - a) / (b - a);
                    m * (fa + (fb - fa) * t) / (0.5 * sum * (b - a))
                } else {
                    m / (b - a)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `f = θ^−1.3` on [1e-6, 0.1] (log cells) and `1 + θ` on [0.1, 3] (linear).
    fn table() -> InverseCdf {
        let mut nodes: Vec<f64> = (0..=100).map(|j| 1e-6 * 10f64.powf(j as f64 / 20.0)).collect();
        nodes.extend((1..=29).map(|j| 0.1 * (1.0 + j as f64)));
        let f = |t: f64| if t <= 0.1 { t.powf(-1.3) } else { 0.1f64.powf(-1.3) * (1.0 + t) / 1.1 };
        InverseCdf::new(nodes, f, 0.1)
    }

    #[test]
    fn cdf_at_inverts_sample_and_density_is_its_slope() {
        let t = table();
        for j in 0..=1000 {
            let xi = j as f64 / 1000.0;
            let theta = t.sample(xi);
            assert!((t.cdf_at(theta) - xi).abs() < 1e-9, "xi {xi}: {}", t.cdf_at(theta));
            let h = 1e-6 * theta;
            let (lo, hi) = t.domain();
            if theta - h > lo && theta + h < hi {
                let slope = (t.cdf_at(theta + h) - t.cdf_at(theta - h)) / (2.0 * h);
                let d = t.density(theta);
                assert!((slope - d).abs() <= 1e-4 * d, "θ {theta}: slope {slope}, density {d}");
            }
        }
    }

    #[test]
    fn power_law_cells_are_exact() {
        // ∫_1e-6^0.1 θ^−1.3 dθ in closed form against the table's raw mass of those cells.
        let t = table();
        let exact = (1e-6f64.powf(-0.3) - 0.1f64.powf(-0.3)) / 0.3;
        let cut = (0..t.cell_count()).find(|&i| (t.cell(i).0.0 - 0.1).abs() < 1e-12).unwrap();
        let got = t.cell(cut).1 * t.raw_total;
        assert!((got - exact).abs() < 1e-9 * exact, "{got} vs {exact}");
    }
}
