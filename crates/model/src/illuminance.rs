//! Illuminance the camera receives from a Lambertian target (paper Eq. 1, 3–5; docs/model.md §5).
//!
//! ```text
//! E_Rd   = E_src(l) · exp(−c r) · ρ τ (D/f)² / 4                                  (3)
//! E_Rs   = E_src(l) · exp(−k r) · ρ τ (D/f)² · r k (1 + 7√2 exp(−k r)) / 7.81    (4)
//! E_Rsum = E_Rd + E_Rs                                                           (5)
//! ```
//!
//! `E_src` summed over the sources (Eq. 1) multiplies factors that depend on the camera and
//! the range only, so the per-level split costs nothing extra.
//!
//! Departs from the paper: in water that does not scatter (albedo 0) `E_Rs = 0`, as there is
//! no scattered light (see [`crate::beam_spread`]).

use uwllf_optics::{Camera, Water};

use crate::per_level::PerLevel;

/// `exp(−c r) · ρ τ (D/f)² / 4`: the factor from `E_src` to `E_Rd` (Eq. 3).
pub fn direct_factor(water: &Water, camera: &Camera, reflectance: f64, range_m: f64) -> f64 {
    let df = camera.aperture_ratio();
    (-water.c_per_m() * range_m).exp() * reflectance * camera.tau() * df * df / 4.0
}

/// `exp(−k r) · ρ τ (D/f)² · r k (1 + 7√2 exp(−k r)) / 7.81`: the factor from `E_src` to
/// `E_Rs` (Eq. 4); 0 in water that does not scatter.
pub fn scattered_factor(water: &Water, camera: &Camera, reflectance: f64, range_m: f64) -> f64 {
    if !water.scatters() {
        return 0.0;
    }
    let k = water.k_per_m();
    let df = camera.aperture_ratio();
    let ekr = (-k * range_m).exp();
    if ekr == 0.0 {
        return 0.0; // and not 0 · ∞ at absurd ranges
    }
    ekr * reflectance * camera.tau() * df * df * range_m * k * (1.0 + 7.0 * std::f64::consts::SQRT_2 * ekr)
        / 7.81
}

/// The illuminance received from a target, direct and scattered, per level \[lx\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReceivedIlluminance {
    /// `E_Rd` per level (Eq. 3).
    pub direct_lx: PerLevel,
    /// `E_Rs` per level (Eq. 4).
    pub scattered_lx: PerLevel,
}

impl ReceivedIlluminance {
    /// `E_Rd` and `E_Rs` from the per-level source irradiance `e_src` \[lx\] at a target of
    /// reflectance `reflectance` at range `range_m` \[m\].
    pub fn new(e_src: PerLevel, water: &Water, camera: &Camera, reflectance: f64, range_m: f64) -> Self {
        ReceivedIlluminance {
            direct_lx: e_src * direct_factor(water, camera, reflectance, range_m),
            scattered_lx: e_src * scattered_factor(water, camera, reflectance, range_m),
        }
    }

    /// `E_Rsum = E_Rd + E_Rs` per level (Eq. 5).
    pub fn sum_lx(&self) -> PerLevel {
        self.direct_lx + self.scattered_lx
    }

    /// `E_Tsum`: the total over sources and levels (Eq. 1).
    pub fn total_lx(&self) -> f64 {
        self.sum_lx().total()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwllf_optics::{FieldOfView, PetzoldWater, Phase, Tabulated};

    #[test]
    fn paper_factors() {
        let phase = Phase::Tabulated(Tabulated::petzold(PetzoldWater::TurbidHarbor));
        let water = Water::with_default_k(7.0 / 5.10, 0.833, phase).unwrap();
        let camera =
            Camera::new(0.9, 1.0 / 1.4, 1e-3, 0.04, (640, 480), FieldOfView::DiagonalInWater(1.2)).unwrap();
        // X-Val by hand: exp(−7) = 9.118820e-4; ρ τ (D/f)² / 4 = 0.6 · 0.9 / 1.96 / 4 = 0.0688776;
        // direct factor = 6.28086e-5.
        let d = direct_factor(&water, &camera, 0.6, 5.10);
        assert!((d / 6.280_86e-5 - 1.0).abs() < 1e-5, "{d}");
        // k r = 7 / 2.7 = 2.592593, exp(−k r) = 0.0748258; 7√2 · that = 0.740738;
        // r k = 2.592593; ρ τ (D/f)² = 0.275510;
        // scattered = 0.0748258 · 0.275510 · 2.592593 · 1.740738 / 7.81 = 0.0119126.
        let s = scattered_factor(&water, &camera, 0.6, 5.10);
        assert!((s / 0.011_912_6 - 1.0).abs() < 1e-5, "{s}");
    }
}
