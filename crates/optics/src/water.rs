//! The water's inherent optical properties (docs/model.md §1).
//!
//! `c` is the beam attenuation coefficient the model uses, `k` the diffuse attenuation
//! (default `c / 2.7`, paper Table 2), `albedo = b / c` the single-scattering albedo, and the
//! volume scattering function is `β(θ) = b · p(θ)` with a normalised phase function `p`.
//! Ranges are reported in attenuation lengths of a reference coefficient `c_ref` (the paper:
//! 1.43 /m at 532 nm), which defaults to `c`.

use crate::error::{Error, fraction, positive};
use crate::phase::{Phase, PhaseFunction};
use crate::units;

/// Default ratio `k / c` of the paper's Table 2 (`k = c / 2.7`).
pub const DEFAULT_K_OVER_C: f64 = 1.0 / 2.7;

/// Homogeneous water.
#[derive(Debug, Clone, PartialEq)]
pub struct Water {
    c_per_m: f64,
    k_per_m: f64,
    albedo: f64,
    c_ref_per_m: f64,
    phase: Phase,
}

impl Water {
    /// Water of beam attenuation `c_per_m` [1/m], diffuse attenuation `k_per_m` [1/m],
    /// single-scattering albedo `albedo` (b / c, in [0, 1]) and phase function `phase`.
    /// The reference coefficient for attenuation lengths is `c` until
    /// [`Water::with_reference_attenuation`] sets another.
    pub fn new(c_per_m: f64, k_per_m: f64, albedo: f64, phase: Phase) -> Result<Self, Error> {
        let c_per_m = positive("c_per_m", c_per_m, "1/m")?;
        Ok(Water {
            c_per_m,
            k_per_m: positive("k_per_m", k_per_m, "1/m")?,
            albedo: fraction("albedo", albedo)?,
            c_ref_per_m: c_per_m,
            phase,
        })
    }

    /// Water of beam attenuation `c` with the paper's default `k = c / 2.7`.
    pub fn with_default_k(c_per_m: f64, albedo: f64, phase: Phase) -> Result<Self, Error> {
        let c_per_m = positive("c_per_m", c_per_m, "1/m")?;
        Water::new(c_per_m, c_per_m * DEFAULT_K_OVER_C, albedo, phase)
    }

    /// Water whose `c` comes from Secchi visibility \[m\] (`c = 3.912 / V`, docs/model.md §1) and
    /// `k = c / 2.7`.
    pub fn from_visibility(visibility_m: f64, albedo: f64, phase: Phase) -> Result<Self, Error> {
        let v = positive("visibility_m", visibility_m, "m")?;
        Water::with_default_k(units::attenuation_from_visibility_m(v), albedo, phase)
    }

    /// The same water with ranges reported in attenuation lengths of `c_ref_per_m` [1/m].
    pub fn with_reference_attenuation(mut self, c_ref_per_m: f64) -> Result<Self, Error> {
        self.c_ref_per_m = positive("c_ref_per_m", c_ref_per_m, "1/m")?;
        Ok(self)
    }

    /// Beam attenuation coefficient `c` [1/m].
    pub fn c_per_m(&self) -> f64 {
        self.c_per_m
    }

    /// Diffuse attenuation coefficient `k` [1/m].
    pub fn k_per_m(&self) -> f64 {
        self.k_per_m
    }

    /// Single-scattering albedo `b / c`.
    pub fn albedo(&self) -> f64 {
        self.albedo
    }

    /// Scattering coefficient `b = albedo · c` [1/m].
    pub fn b_per_m(&self) -> f64 {
        self.albedo * self.c_per_m
    }

    /// Absorption coefficient `a = c − b` [1/m].
    pub fn a_per_m(&self) -> f64 {
        self.c_per_m - self.b_per_m()
    }

    /// Reference attenuation coefficient for attenuation lengths [1/m].
    pub fn c_ref_per_m(&self) -> f64 {
        self.c_ref_per_m
    }

    /// The phase function `p(θ)`.
    pub fn phase(&self) -> &Phase {
        &self.phase
    }

    /// Whether the water scatters at all (`b > 0`).
    pub fn scatters(&self) -> bool {
        self.albedo > 0.0
    }

    /// Volume scattering function `β(θ) = b · p(θ)` [1/(m·sr)] at `cos θ`.
    pub fn volume_scattering(&self, cos_theta: f64) -> f64 {
        self.b_per_m() * self.phase.value(cos_theta)
    }

    /// A range \[m\] in attenuation lengths of `c_ref` (docs/model.md §1).
    pub fn range_al(&self, range_m: f64) -> f64 {
        units::m_to_al(range_m, self.c_ref_per_m)
    }

    /// A range in attenuation lengths of `c_ref` in metres.
    pub fn range_m(&self, range_al: f64) -> f64 {
        units::al_to_m(range_al, self.c_ref_per_m)
    }

    /// Optical length `c · r` of a path of `range_m` metres (Table 2 footnote).
    pub fn optical_length(&self, range_m: f64) -> f64 {
        units::optical_length(self.c_per_m, range_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::phase::{HenyeyGreenstein, PetzoldWater, Tabulated};

    fn turbid() -> Phase {
        Phase::Tabulated(Tabulated::petzold(PetzoldWater::TurbidHarbor))
    }

    #[test]
    fn paper_water() {
        // Table 2: c = 7 / 5.10 /m, k = c / 2.7; albedo of Petzold's turbid harbor 1.824 / 2.190.
        let w = Water::with_default_k(7.0 / 5.10, 1.824 / 2.190, turbid())
            .unwrap()
            .with_reference_attenuation(1.43)
            .unwrap();
        assert!((w.k_per_m() - 0.508_351_5).abs() < 1e-7); // 1.3725490 / 2.7 = 0.5083515
        assert!((w.b_per_m() - 1.143_164).abs() < 1e-6); // 0.8328767 × 1.3725490 = 1.1431641
        // 5.10 m is 7 optical lengths of c but 7.293 AL of c_ref = 1.43 /m.
        assert!((w.optical_length(5.10) - 7.0).abs() < 1e-12);
        assert!((w.range_al(5.10) - 7.293).abs() < 1e-12);
    }

    #[test]
    fn visibility_gives_c() {
        let hg = Phase::HenyeyGreenstein(HenyeyGreenstein::new(0.9).unwrap());
        let w = Water::from_visibility(13.5, 0.8, hg).unwrap();
        assert!((w.c_per_m() - 3.912 / 13.5).abs() < 1e-15);
        assert_eq!(w.c_ref_per_m(), w.c_per_m());
    }

    #[test]
    fn bad_values_name_the_quantity() {
        let e = Water::new(-1.0, 0.5, 0.8, turbid()).unwrap_err();
        assert_eq!(e.to_string(), "c_per_m must be positive and finite, got -1 1/m");
        let e = Water::new(1.0, f64::NAN, 0.8, turbid()).unwrap_err();
        assert_eq!(e.to_string(), "k_per_m must be a finite number, got NaN 1/m");
        let e = Water::new(1.0, 0.5, 1.2, turbid()).unwrap_err();
        assert_eq!(e.to_string(), "albedo must lie in [0, 1], got 1.2");
    }
}
