//! Sampling the phase functions of docs/model.md §1: scattering angles drawn from `p(θ)` [1/sr] for
//! photon transport.
//!
//! - Henyey–Greenstein is inverted analytically (isotropic below `|g| < 1e-3`, where the
//!   analytic inverse divides by `g`).
//! - Fournier–Forand and tabulated phase functions (Petzold) are sampled from an inverse CDF of
//!   the polar angle, tabulated once in [`PhaseSampler::new`] on a grid that resolves the
//!   forward peak down to [`MIN_ANGLE_RAD`]; see [`PhaseSampler`] for the grid and for the
//!   density the sampler actually produces ([`PhaseSampler::pdf`] returns that density).
//!
//! Sampling allocates nothing: one binary search and a few transcendental functions a sample.

use std::f64::consts::PI;

use uwllf_optics::Vec3;
use uwllf_optics::phase::{MIN_ANGLE_RAD, Phase, PhaseFunction};

use crate::inverse_cdf::InverseCdf;

/// Below this `|g|` Henyey–Greenstein is sampled as isotropic (the analytic inverse divides
/// by `g`; at `|g| = 1e-3` the two pdfs differ by at most 0.3 %).
pub const HG_ISOTROPIC_BELOW: f64 = 1e-3;

/// End of the sparse logarithmic part of the grid \[rad\]: below it every phase function of
/// the project is a power law of θ (or constant below [`MIN_ANGLE_RAD`]), which the cells
/// there reproduce exactly, so few nodes suffice.
pub(crate) const DEEP_END_RAD: f64 = 1e-7;
/// Nodes a decade between [`MIN_ANGLE_RAD`] and [`DEEP_END_RAD`].
const DEEP_PER_DECADE: usize = 4;
/// End of the dense logarithmic part of the grid (the forward peak) \[rad\].
pub(crate) const PEAK_END_RAD: f64 = 0.1;
/// Nodes a decade between [`DEEP_END_RAD`] and [`PEAK_END_RAD`].
const PEAK_PER_DECADE: usize = 200;
/// Equal cells between [`PEAK_END_RAD`] and π (0.00076 rad each).
const UNIFORM_CELLS: usize = 4000;

/// The inverse CDF of the polar angle of a tabulated or Fournier–Forand phase function: the
/// density in θ is `2π p(θ) sin θ` on [`grid`].
fn phase_table(phase: &Phase) -> InverseCdf {
    InverseCdf::new(grid(phase), |theta| 2.0 * PI * phase.value_at_angle(theta) * theta.sin(), PEAK_END_RAD)
}

/// The density per steradian that `table` (of `2π p sin θ`) draws directions with at `theta_rad`.
fn table_pdf_at_angle(table: &InverseCdf, theta_rad: f64) -> f64 {
    // Below MIN_ANGLE_RAD the density is constant per steradian; evaluating at half of it
    // avoids 0/0 at θ = 0.
    let theta = theta_rad.clamp(0.5 * MIN_ANGLE_RAD, PI);
    let sin = theta.sin();
    if sin > 0.0 { table.density(theta) / (2.0 * PI * sin) } else { 0.0 }
}

/// The grid of the inverse CDF \[rad\]: 0, then logarithmic from [`MIN_ANGLE_RAD`] to
/// [`DEEP_END_RAD`] (4 a decade) and on to [`PEAK_END_RAD`] (200 a decade), then uniform to π
/// (4000 cells), with a table's own angles added (its interpolant has kinks there).
pub(crate) fn grid(phase: &Phase) -> Vec<f64> {
    let mut nodes = vec![0.0];
    let log_start = MIN_ANGLE_RAD.log10();
    let deep_decades = (DEEP_END_RAD.log10() - log_start).round() as usize;
    for j in 0..deep_decades * DEEP_PER_DECADE {
        nodes.push(10f64.powf(log_start + j as f64 / DEEP_PER_DECADE as f64));
    }
    let peak_start = DEEP_END_RAD.log10();
    let peak_decades = (PEAK_END_RAD.log10() - peak_start).round() as usize;
    for j in 0..peak_decades * PEAK_PER_DECADE {
        nodes.push(10f64.powf(peak_start + j as f64 / PEAK_PER_DECADE as f64));
    }
    for j in 0..UNIFORM_CELLS {
        nodes.push(PEAK_END_RAD + (PI - PEAK_END_RAD) * j as f64 / UNIFORM_CELLS as f64);
    }
    nodes.push(PI);
    if let Phase::Tabulated(table) = phase {
        nodes
            .extend(table.angles_deg().iter().map(|d| d.to_radians().min(PI)).filter(|&t| t > MIN_ANGLE_RAD));
    }
    nodes.sort_by(f64::total_cmp);
    // Drop nodes within rounding of the previous one (a table angle on a grid node, 180°).
    let mut merged: Vec<f64> = Vec::with_capacity(nodes.len());
    for t in nodes {
        match merged.last() {
            Some(&prev) if t <= prev * (1.0 + 1e-12) && prev > 0.0 => {}
            Some(&prev) if t <= prev => {}
            _ => merged.push(t),
        }
    }
    let last = merged.len() - 1;
    merged[last] = PI;
    merged
}

/// How a [`PhaseSampler`] draws the polar angle.
#[derive(Debug, Clone, PartialEq)]
enum Method {
    /// Uniform on the sphere (Henyey–Greenstein with `|g| <` [`HG_ISOTROPIC_BELOW`]).
    Isotropic,
    /// Henyey–Greenstein's analytic inverse, asymmetry `g`.
    HenyeyGreenstein { g: f64 },
    /// The tabulated inverse CDF (Fournier–Forand, tabulated).
    Table(InverseCdf),
}

/// Draws scattering angles from a phase function `p(θ)` [1/sr] (docs/model.md §1).
///
/// - Henyey–Greenstein: `cos θ = (1 + g² − ((1 − g²)/(1 − g + 2gξ))²) / (2g)`, exact; for
///   `|g| <` [`HG_ISOTROPIC_BELOW`], `cos θ = 2ξ − 1` (isotropic).
/// - Fournier–Forand and [`Tabulated`](uwllf_optics::phase::Tabulated): the CDF
///   `P(θ) = 2π ∫₀^θ p(θ') sin θ' dθ'` is tabulated on about 5800 nodes: one cell `[0,`
///   [`MIN_ANGLE_RAD`]`]`, a log grid from there to 1e-7 rad (4 a decade; the peak is a power
///   law there) and to 0.1 rad (200 a decade), uniform 0.00076 rad cells to π, plus a table's
///   own angles. Each cell's mass is 8-point Gauss–Legendre of `p sin θ` (in `ln θ` on the
///   log cells), from [`PhaseFunction::value_at_angle`]; the masses are normalised to sum to
///   exactly 1 ([`raw_total`](Self::raw_total) reports the sum before, ≈ 1).
///
///   Inversion: binary search for the cell, then within it the density in θ, `dP/dθ`, is a
///   power law `∝ θ^k` on the log cells (through `p sin θ` at both ends; exact for a
///   power-law peak) and linear in θ on the others (0 at θ = 0, so `p` is constant below
///   [`MIN_ANGLE_RAD`] as in the optics crate), scaled to the cell's mass; both invert in
///   closed form. [`pdf`](Self::pdf) returns this piecewise density, which is continuous to
///   within the grid's error and matches `p` to better than 1e-4 relative (tested).
///
/// ```
/// use uwllf_montecarlo::sampling::PhaseSampler;
/// use uwllf_optics::phase::{HenyeyGreenstein, Phase};
/// let sampler = PhaseSampler::new(&Phase::from(HenyeyGreenstein::new(0.9)?));
/// assert!((sampler.sample_cos_theta(0.0) + 1.0).abs() < 1e-12); // ξ = 0: backwards
/// # Ok::<(), uwllf_optics::phase::PhaseError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseSampler {
    method: Method,
}

impl PhaseSampler {
    /// A sampler of `phase`; builds the inverse CDF of a Fournier–Forand or tabulated phase
    /// function once (a few thousand evaluations of `p`).
    pub fn new(phase: &Phase) -> Self {
        let method = match phase {
            Phase::HenyeyGreenstein(hg) if hg.g().abs() < HG_ISOTROPIC_BELOW => Method::Isotropic,
            Phase::HenyeyGreenstein(hg) => Method::HenyeyGreenstein { g: hg.g() },
            Phase::FournierForand(_) | Phase::Tabulated(_) => Method::Table(phase_table(phase)),
        };
        Self { method }
    }

    /// `2π ∫₀^π p sin θ dθ` of the tabulated CDF before it was normalised to 1
    /// (dimensionless, ≈ 1); exactly 1 for the analytic samplers.
    pub fn raw_total(&self) -> f64 {
        match &self.method {
            Method::Table(table) => table.raw_total,
            _ => 1.0,
        }
    }

    /// Whether the sampler uses a tabulated inverse CDF (else it is exact).
    pub fn is_tabulated(&self) -> bool {
        matches!(self.method, Method::Table(_))
    }

    /// `(cos θ, sin θ)` of a scattering angle for `xi` uniform in [0, 1).
    fn sample_cos_sin(&self, xi: f64) -> (f64, f64) {
        match &self.method {
            Method::Table(table) => {
                let theta = table.sample(xi);
                (theta.cos(), theta.sin())
            }
            _ => {
                let c = self.sample_cos_theta(xi);
                (c, ((1.0 - c) * (1.0 + c)).max(0.0).sqrt())
            }
        }
    }

    /// `cos θ` of a scattering angle drawn from `p`, for `xi` uniform in [0, 1)
    /// (monotone in `xi`: 0 gives θ = π).
    pub fn sample_cos_theta(&self, xi: f64) -> f64 {
        match &self.method {
            Method::Isotropic => (2.0 * xi - 1.0).clamp(-1.0, 1.0),
            Method::HenyeyGreenstein { g } => {
                let g = *g;
                let s = (1.0 - g * g) / (1.0 - g + 2.0 * g * xi);
                ((1.0 + g * g - s * s) / (2.0 * g)).clamp(-1.0, 1.0)
            }
            Method::Table(table) => table.sample(xi).cos(),
        }
    }

    /// The scattering angle θ \[rad\] drawn from `p`, for `xi` uniform in [0, 1): the same
    /// angle as [`sample_cos_theta`](Self::sample_cos_theta), without the loss of digits of
    /// `acos` near 0 for the tabulated samplers.
    pub fn sample_theta_rad(&self, xi: f64) -> f64 {
        match &self.method {
            Method::Table(table) => table.sample(xi),
            _ => self.sample_cos_theta(xi).acos(),
        }
    }

    /// A scattered direction (unit): polar angle from `xi1` (see
    /// [`sample_cos_theta`](Self::sample_cos_theta)) about `incoming` (unit), azimuth
    /// `φ = 2π xi2`, both `xi` uniform in [0, 1).
    ///
    /// The basis about `incoming` is the branch-free one of Duff et al., "Building an
    /// orthonormal basis, revisited", JCGT 6(1) (2017), continuous and accurate at both poles.
    /// The result is renormalised, so rounding does not build up along a photon's path.
    pub fn sample_direction(&self, incoming: Vec3, xi1: f64, xi2: f64) -> Vec3 {
        let (cos, sin) = self.sample_cos_sin(xi1);
        let (sin_phi, cos_phi) = (2.0 * PI * xi2).sin_cos();
        let (t1, t2) = orthonormal_basis(incoming);
        (incoming * cos + (t1 * cos_phi + t2 * sin_phi) * sin).normalize()
    }

    /// The density the sampler draws directions with, per steradian, at `cos_theta`: `p` itself
    /// for Henyey–Greenstein, `1/(4π)` for the isotropic case, the tabulated piecewise density
    /// (within 1e-4 of `p`) otherwise. `cos_theta` is clamped to [−1, 1].
    pub fn pdf(&self, cos_theta: f64) -> f64 {
        match &self.method {
            Method::Table(table) => table_pdf_at_angle(table, cos_theta.clamp(-1.0, 1.0).acos()),
            _ => self.pdf_exact(cos_theta.clamp(-1.0, 1.0)),
        }
    }

    /// [`pdf`](Self::pdf) at the angle `theta_rad` \[rad\] (clamped to [0, π]), precise in the
    /// forward peak where `cos θ` rounds to 1.
    pub fn pdf_at_angle(&self, theta_rad: f64) -> f64 {
        match &self.method {
            Method::Table(table) => table_pdf_at_angle(table, theta_rad),
            _ => self.pdf_exact(theta_rad.clamp(0.0, PI).cos()),
        }
    }

    fn pdf_exact(&self, cos_theta: f64) -> f64 {
        match &self.method {
            Method::HenyeyGreenstein { g } => {
                let g = *g;
                (1.0 - g * g) / (4.0 * PI * (1.0 + g * g - 2.0 * g * cos_theta).powf(1.5))
            }
            _ => 1.0 / (4.0 * PI),
        }
    }
}

/// A cosine-distributed unit direction about the unit `normal` (Lambertian reflection: the
/// weight `f cos / pdf` is the reflectance `ρ`).
pub fn cosine_direction(normal: Vec3, rng: &mut impl rand::Rng) -> Vec3 {
    let (u1, u2): (f64, f64) = (rng.random(), rng.random());
    let r = u1.sqrt();
    let (s, c) = (2.0 * PI * u2).sin_cos();
    let (t1, t2) = orthonormal_basis(normal);
    (normal * (1.0 - u1).max(0.0).sqrt() + t1 * (r * c) + t2 * (r * s)).normalize()
}

/// Two unit vectors completing the unit `n` to a right-handed orthonormal basis
/// (Duff et al. 2017, Listing 3).
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), Vec3::new(b, sign + n.y * n.y * a, -n.y))
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwllf_optics::phase::{FournierForand, PetzoldWater, Tabulated};

    fn tabulated_phases() -> Vec<(&'static str, Phase)> {
        vec![
            ("FF", Phase::from(FournierForand::new(1.10, 3.5835).unwrap())),
            ("turbid", Phase::from(Tabulated::petzold(PetzoldWater::TurbidHarbor))),
            ("clear", Phase::from(Tabulated::petzold(PetzoldWater::Clear))),
        ]
    }

    #[test]
    fn basis_is_orthonormal_at_the_poles_and_between() {
        for n in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::new(1e-9, 0.0, -1.0).normalize(),
            Vec3::new(0.3, -0.4, 0.5).normalize(),
            Vec3::X,
        ] {
            let (t1, t2) = orthonormal_basis(n);
            for (u, v) in [(t1, t2), (t1, n), (t2, n)] {
                assert!(u.dot(v).abs() < 1e-15);
            }
            assert!((t1.length() - 1.0).abs() < 1e-15 && (t2.length() - 1.0).abs() < 1e-15);
            assert!((t1.cross(t2) - n).length() < 1e-15);
        }
    }

    #[test]
    fn tables_integrate_to_one_before_normalising() {
        for (name, phase) in tabulated_phases() {
            let sampler = PhaseSampler::new(&phase);
            let raw = sampler.raw_total();
            assert!((raw - 1.0).abs() < 1e-6, "{name}: raw total {raw}");
        }
    }

    #[test]
    fn grid_holds_the_table_angles() {
        let table = Tabulated::petzold(PetzoldWater::TurbidHarbor);
        let nodes = grid(&Phase::from(table.clone()));
        assert!(nodes.windows(2).all(|w| w[0] < w[1]));
        assert_eq!((nodes[0], nodes[nodes.len() - 1]), (0.0, PI));
        for d in table.angles_deg() {
            let t = d.to_radians().min(PI);
            assert!(nodes.iter().any(|&n| (n - t).abs() <= 1e-12 * t), "{d} deg missing");
        }
    }

    #[test]
    fn sampled_theta_inverts_the_cdf_cell_by_cell() {
        // The sampled θ lies in the cell the CDF value falls in, and is monotone in ξ.
        for (_, phase) in tabulated_phases() {
            let Method::Table(table) = PhaseSampler::new(&phase).method else { unreachable!() };
            let mut prev = 0.0;
            for j in 0..=10_000 {
                let xi = j as f64 / 10_001.0;
                let t = table.sample(xi);
                assert!(t >= prev && (0.0..=PI).contains(&t), "xi {xi}: {t} after {prev}");
                prev = t;
            }
            for i in (1..table.cell_count()).step_by(97) {
                let ((a, b), cdf, mass) = table.cell(i);
                let t = table.sample(cdf + 0.5 * mass);
                assert!(t >= a && t <= b);
            }
        }
    }
}
