//! Duntley's beam-spread irradiance of one source (paper Eq. 3, docs/model.md §4).
//!
//! ```text
//! E_src(l) = (I / l²) · [ in_cone · exp(−c l) + G(l) ]
//! G(l)     = (l k / 4π) · exp(−k l) · F(φ) · [1 + 7 √(2π / φ) · exp(−k l)]
//! F(φ)     = 2.5 − 1.5 · log10(2π / φ)
//! ```
//!
//! The first term is the direct beam inside the top-hat cone; `G` is the light scattered out
//! of it. `F` is negative for `φ < 2π · 10^(−5/3) ≈ 0.1354 rad`; the model clamps it at 0 and
//! says so with a [`Warning`](crate::Warning). Where `G` applies is the [`Spread`] option.
//!
//! Departs from the paper: in water that does not scatter (albedo 0) there is no scattered
//! light, so `G = 0` and `E_src` is Beer–Lambert, `I exp(−c l) / l²` (the paper's fits are for
//! scattering water and would otherwise keep a spurious `G`).

use std::sync::Arc;

use uwllf_optics::{Cone, Level, LightSource, Vec3, Water};

use crate::multiple::{LampField, PencilField};
use crate::scattering::Scattering;

/// Divergence \[rad\] below which `F(φ) < 0`: `2π · 10^(−5/3)` (docs/model.md §4).
pub const SPREAD_FACTOR_ZERO_RAD: f64 = 2.0 * std::f64::consts::PI * 0.021_544_346_900_318_84;

/// Where the spread light `G` of a source goes (docs/model.md §4; the paper does not say).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Spread {
    /// Every point in front of the source (angle from the aim at most 90°): light scattered
    /// out of the beam fills the water around it. The default.
    #[default]
    Hemisphere,
    /// Only inside the beam cone.
    Cone,
}

impl Spread {
    /// The name used in scenario files and reports.
    pub fn name(self) -> &'static str {
        match self {
            Spread::Hemisphere => "hemisphere",
            Spread::Cone => "cone",
        }
    }
}

/// Duntley's divergence factor `F(φ) = 2.5 − 1.5 log10(2π / φ)`, unclamped (docs/model.md §4).
///
/// ```
/// // φ = 0.14 rad: 2π / 0.14 = 44.8799, log10 = 1.652052, F = 2.5 − 2.478078 = 0.021922.
/// let f = uwllf_model::beam_spread::spread_factor(0.14);
/// assert!((f - 0.021_922).abs() < 1e-6);
/// ```
pub fn spread_factor(divergence_rad: f64) -> f64 {
    2.5 - 1.5 * (2.0 * std::f64::consts::PI / divergence_rad).log10()
}

/// The spread term `G(l)` (dimensionless) at distance `l` \[m\] for diffuse attenuation `k`
/// [1/m], divergence `φ` \[rad\] and a (clamped) factor `f = max(F(φ), 0)`.
pub fn spread_term(l_m: f64, k_per_m: f64, divergence_rad: f64, f: f64) -> f64 {
    let ekl = (-k_per_m * l_m).exp();
    l_m * k_per_m / (4.0 * std::f64::consts::PI)
        * ekl
        * f
        * (1.0 + 7.0 * (2.0 * std::f64::consts::PI / divergence_rad).sqrt() * ekl)
}

/// A light source prepared for the model: its cone, its exposure-averaged intensity and the
/// constants of `E_src` computed once.
#[derive(Debug, Clone, PartialEq)]
pub struct Beam {
    /// The level the source serves.
    pub level: Level,
    /// Position \[m\].
    pub position_m: Vec3,
    /// The beam cone.
    pub cone: Cone,
    /// Exposure-averaged on-axis intensity `I` \[cd\] (docs/model.md §3).
    pub intensity_cd: f64,
    /// Full divergence `φ` \[rad\].
    pub divergence_rad: f64,
    /// `F(φ)` before the clamp.
    pub spread_factor_unclamped: f64,
    /// `max(F(φ), 0)`, or 0 in water that does not scatter.
    f: f64,
    /// `7 √(2π / φ)`.
    g_peak: f64,
    /// `sin(φ/2)`, for the ramp of [`Beam::unscattered_over`].
    sin_half_angle: f64,
    c: f64,
    k: f64,
    spread: Spread,
    /// The lamp's light under `scattering = "multiple"` (docs/multiple-scattering.md §3);
    /// `None` under Duntley's model.
    pub multiple: Option<Arc<LampField>>,
}

impl Beam {
    /// Prepares `source` in `water` for a camera exposure of `exposure_s` \[s\].
    pub fn new(source: &LightSource, water: &Water, exposure_s: f64, spread: Spread) -> Self {
        let phi = source.divergence_rad();
        let unclamped = spread_factor(phi);
        let f = if water.scatters() { unclamped.max(0.0) } else { 0.0 };
        Beam {
            level: source.level(),
            position_m: source.position_m(),
            cone: source.cone(),
            intensity_cd: source.exposure_averaged_intensity_cd(exposure_s),
            divergence_rad: phi,
            spread_factor_unclamped: unclamped,
            f,
            g_peak: 7.0 * (2.0 * std::f64::consts::PI / phi).sqrt(),
            sin_half_angle: (0.5 * phi).sin(),
            c: water.c_per_m(),
            k: water.k_per_m(),
            spread,
            multiple: None,
        }
    }

    /// The same lamp under `scattering`: for [`Scattering::Multiple`], its scattered light is
    /// tabulated once from the water's pencil field `pencil` (docs/multiple-scattering.md §3).
    pub fn with_scattering(
        mut self,
        scattering: Scattering,
        pencil: Option<&Arc<PencilField>>,
        water: &Water,
    ) -> Self {
        self.multiple = match (scattering, pencil) {
            (Scattering::Multiple, Some(p)) => {
                // The tables carry all scattered light: the beam itself is the unscattered cone.
                self.f = 0.0;
                Some(Arc::new(LampField::new(self.cone, self.divergence_rad, water.c_per_m(), p)))
            }
            _ => None,
        };
        self
    }

    /// Whether `F(φ)` was clamped at 0 (docs/model.md §4).
    pub fn spread_factor_clamped(&self) -> bool {
        self.spread_factor_unclamped < 0.0
    }

    /// The irradiance `E_src` \[lx\] at `p` (docs/model.md §4), with `d = p − position` and `l = |d|`
    /// already known (the hot loop needs them for the scattering angle too). `l` must be
    /// positive; the model refuses points at a source before it gets here.
    #[inline]
    pub fn irradiance_at(&self, d: Vec3, l: f64) -> f64 {
        // Far enough that both exponentials underflow: nothing arrives (and `l k e^{-kl}`
        // would be ∞ · 0 for an infinite `l`).
        if self.k * l > 745.0 && self.c * l > 745.0 || !l.is_finite() {
            return 0.0;
        }
        let axis = self.cone.axis.get();
        let along = d.dot(axis);
        let cos2 = self.cone.cos_half_angle * self.cone.cos_half_angle;
        let in_cone = along > 0.0 && along * along >= cos2 * l * l;
        let mut bracket = if in_cone { (-self.c * l).exp() } else { 0.0 };
        let spread_here = match self.spread {
            Spread::Hemisphere => along >= 0.0,
            Spread::Cone => in_cone,
        };
        if spread_here && self.f > 0.0 {
            let ekl = (-self.k * l).exp();
            bracket += l * self.k / (4.0 * std::f64::consts::PI) * ekl * self.f * (1.0 + self.g_peak * ekl);
        }
        self.intensity_cd / (l * l) * bracket
    }

    /// The unscattered cone's irradiance \[lx\] (normal to the light) averaged over a patch
    /// about `d` (from the lamp, `l = |d|`) that the lamp sees `half_width_rad` wide either way:
    /// `I e^{−c l} / l²` times the share of the patch inside the cone, taken as a linear ramp
    /// across its edge (0 when the patch lies outside, 1 inside; the step of
    /// [`Beam::irradiance_at`] when `half_width_rad` is 0). A target's return sums such
    /// patches, and a step at each patch's centre would make its light jump as the cone's edge
    /// passes one (docs/multiple-scattering.md §4).
    pub fn unscattered_over(&self, d: Vec3, l: f64, half_width_rad: f64) -> f64 {
        if self.c * l > 745.0 || !l.is_finite() || l <= 0.0 {
            return 0.0;
        }
        let cos_off = (d.dot(self.cone.axis.get()) / l).clamp(-1.0, 1.0);
        let (cos_a, sin_a) = (self.cone.cos_half_angle, self.sin_half_angle);
        // The ramp's ends, cos(α ∓ δ) to second order in δ (a patch is a small angle): most
        // patches lie wholly inside or outside and need no angle.
        let (c, s) = (1.0 - 0.5 * half_width_rad * half_width_rad, half_width_rad);
        let share = if cos_off >= cos_a * c + sin_a * s {
            1.0
        } else if cos_off <= cos_a * c - sin_a * s || half_width_rad <= 0.0 {
            0.0
        } else {
            // libm's acos (musl's), as the lamp tables' look-ups: within an ulp, in half the time.
            let inside = 0.5 * self.divergence_rad - libm::acos(cos_off);
            (0.5 + 0.5 * inside / half_width_rad).clamp(0.0, 1.0)
        };
        if share == 0.0 { 0.0 } else { share * self.intensity_cd / (l * l) * (-self.c * l).exp() }
    }

    /// `E_src` \[lx\] at the point `p` \[m\].
    pub fn irradiance(&self, p: Vec3) -> f64 {
        let d = p - self.position_m;
        self.irradiance_at(d, d.length())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwllf_optics::{Aim, paper};

    fn water(albedo: f64) -> Water {
        paper::water(albedo)
    }

    fn paper_beam(albedo: f64, spread: Spread) -> Beam {
        Beam::new(&paper::source(paper::PHI_A_RAD, paper::I_A_CD), &water(albedo), 0.04, spread)
    }

    #[test]
    fn threshold_divergence() {
        assert!(spread_factor(SPREAD_FACTOR_ZERO_RAD).abs() < 1e-12);
        assert!((SPREAD_FACTOR_ZERO_RAD - 0.135_367).abs() < 1e-6);
    }

    #[test]
    fn paper_design_point() {
        // X-Val: by hand for Table 2. l = √(1.35² + 5.10²) = 5.275652 m, c = 1.372549 /m,
        // k = 0.508352 /m. exp(−c l) = exp(−7.241090) = 7.165300e-4;
        // exp(−k l) = exp(−2.681885) = 0.0684340; 7 √(2π/0.14) = 46.89472;
        // G = 5.275652 · 0.508352 / 4π · 0.0684340 · 0.0219223 · (1 + 46.89472 · 0.0684340)
        //   = 0.2134177 · 0.0684340 · 0.0219223 · 4.209194 = 1.347679e-3;
        // E_src = 2.24e5 / 27.83250 · (7.165300e-4 + 1.347679e-3) = 8048.145 · 2.064209e-3
        //       = 16.61305 lx (tools/reference_model.py prints 16.613052).
        let b = paper_beam(0.833, Spread::Hemisphere);
        let e = b.irradiance(Vec3::new(0.0, 0.0, 5.10));
        assert!((e / 16.613_05 - 1.0).abs() < 1e-6, "{e}");
    }

    #[test]
    fn spread_outside_cone() {
        let p = Vec3::new(0.0, 0.0, 1.0); // outside the beam, in front of the source
        let hemi = paper_beam(0.833, Spread::Hemisphere);
        let cone = paper_beam(0.833, Spread::Cone);
        assert!(hemi.irradiance(p) > 0.0);
        assert_eq!(cone.irradiance(p), 0.0);
        // Behind the source nothing arrives in either mode.
        assert_eq!(hemi.irradiance(Vec3::new(3.0, 0.0, -1.0)), 0.0);
    }

    #[test]
    fn beer_lambert_without_scattering() {
        let b = paper_beam(0.0, Spread::Hemisphere);
        let p = Vec3::new(0.0, 0.0, 5.10);
        let l = (p - b.position_m).length();
        let expect = 2.24e5 / (l * l) * (-7.0 / 5.10 * l).exp();
        assert!((b.irradiance(p) - expect).abs() <= 1e-15 * expect);
    }

    #[test]
    fn narrow_beam_is_clamped() {
        let s = LightSource::new("n", Level::Hclf, Vec3::X, Aim::Direction(Vec3::Z), 0.135, 1.0).unwrap();
        let b = Beam::new(&s, &water(0.833), 0.04, Spread::Hemisphere);
        assert!(b.spread_factor_clamped());
        // Off the cone only G could arrive, and it is clamped to 0.
        assert_eq!(b.irradiance(Vec3::new(0.0, 0.0, 1.0)), 0.0);
    }
}
