//! Step 4 of the method: split the chosen intensity over lens light sources in arrays
//! (paper Section II-B 4, Eq. 10; docs/model.md §8).
//!
//! Given a unit of intensity `I'` and divergence `φ'` (or a lamp of flux `Φ` behind a lens of
//! efficiency `η`, `I' = η Φ / Ω(φ')`, `Ω(φ) = 2π (1 − cos(φ/2))`) and the units per array, the
//! number of units is `N = ⌈I_A / I'⌉` rounded up to whole arrays, and the tested total is
//! `I_n = N · I'` (Eq. 10). The design holds when `φ' <= φ_A` and `I_n >= I_A`.

use crate::error::{Error, positive};

/// Solid angle of a cone of full apex angle `φ` [rad]: `Ω = 2π (1 − cos(φ/2))` [sr].
///
/// ```
/// // A 0.14 rad beam: 2π (1 − cos 0.07) = 0.015387 sr (by hand).
/// assert!((uwllf_design::light_source::cone_solid_angle_sr(0.14) - 0.015_387).abs() < 1e-6);
/// ```
pub fn cone_solid_angle_sr(divergence_rad: f64) -> f64 {
    uwllf_optics::Cone::new(uwllf_optics::Vec3::ZERO, uwllf_optics::UnitVec3::Z, divergence_rad)
        .solid_angle_sr()
}

/// One lens light source (the paper's biconvex-lens unit, BLLS).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// On-axis intensity `I'` [cd].
    pub intensity_cd: f64,
    /// Full divergence `φ'` [rad].
    pub divergence_rad: f64,
}

impl Unit {
    /// A unit of intensity `I'` [cd] and divergence `φ'` [rad].
    pub fn new(intensity_cd: f64, divergence_rad: f64) -> Result<Self, Error> {
        Ok(Unit {
            intensity_cd: positive("unit_intensity_cd", intensity_cd, "cd")?,
            divergence_rad: divergence("unit_divergence_rad", divergence_rad)?,
        })
    }

    /// A unit from its lamp: flux `Φ` [lm] through a lens of efficiency `η` (in (0, 1]) into a
    /// top-hat cone `φ'`: `I' = η Φ / Ω(φ')`.
    pub fn from_lamp(flux_lm: f64, lens_efficiency: f64, divergence_rad: f64) -> Result<Self, Error> {
        let flux = positive("lamp_flux_lm", flux_lm, "lm")?;
        if !(lens_efficiency.is_finite() && lens_efficiency > 0.0 && lens_efficiency <= 1.0) {
            return Err(Error::OutOfRange {
                quantity: "lens_efficiency",
                value: lens_efficiency,
                unit: "1",
                range: "(0, 1]",
            });
        }
        let phi = divergence("unit_divergence_rad", divergence_rad)?;
        Unit::new(lens_efficiency * flux / cone_solid_angle_sr(phi), phi)
    }
}

fn divergence(quantity: &'static str, v: f64) -> Result<f64, Error> {
    Ok(uwllf_optics::error::open_angle_rad(quantity, v)?)
}

/// The light source built of units in arrays (Eq. 10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourceDesign {
    /// The unit.
    pub unit: Unit,
    /// Units per array.
    pub units_per_array: u32,
    /// Number of units `N`, a whole number of arrays.
    pub units: u32,
    /// Number of arrays.
    pub arrays: u32,
    /// Tested total intensity `I_n = N · I'` [cd].
    pub total_intensity_cd: f64,
    /// `φ' <= φ_A`: the unit's beam is no wider than the design's.
    pub divergence_ok: bool,
    /// `I_n >= I_A`.
    pub intensity_ok: bool,
}

impl SourceDesign {
    /// Both checks hold.
    pub fn feasible(&self) -> bool {
        self.divergence_ok && self.intensity_ok
    }
}

/// Most units a design may ask for.
pub const MAX_UNITS: f64 = 1e6;

/// Splits the design point (`φ_A` [rad], `I_A` [cd]) over `unit`s in arrays of
/// `units_per_array` (Eq. 10).
///
/// ```
/// use uwllf_design::light_source::{Unit, design_source};
/// // Paper Eq. (10): 2.24e5 cd over BLLS units of 3.28e4 cd at 0.135 rad, 4 to an array:
/// // ⌈6.83⌉ = 7 units, rounded up to 2 arrays = 8 units, I_n = 2.624e5 cd.
/// let d = design_source(0.14, 2.24e5, Unit::new(3.28e4, 0.135).unwrap(), 4).unwrap();
/// assert_eq!((d.units, d.arrays), (8, 2));
/// assert!((d.total_intensity_cd - 2.624e5).abs() < 1e-6 && d.feasible());
/// ```
pub fn design_source(
    phi_a_rad: f64,
    i_a_cd: f64,
    unit: Unit,
    units_per_array: u32,
) -> Result<SourceDesign, Error> {
    let phi_a = divergence("phi_a_rad", phi_a_rad)?;
    let i_a = positive("i_a_cd", i_a_cd, "cd")?;
    if units_per_array == 0 {
        return Err(Error::NotPositive { quantity: "units_per_array", value: 0.0, unit: "1" });
    }
    let needed = (i_a / unit.intensity_cd).ceil();
    let per = f64::from(units_per_array);
    let arrays = (needed / per).ceil().max(1.0);
    if arrays * per > MAX_UNITS {
        return Err(Error::TooManyUnits { units: arrays * per, max: MAX_UNITS });
    }
    let units = (arrays * per) as u32;
    let total = f64::from(units) * unit.intensity_cd;
    Ok(SourceDesign {
        unit,
        units_per_array,
        units,
        arrays: arrays as u32,
        total_intensity_cd: total,
        divergence_ok: unit.divergence_rad <= phi_a,
        intensity_ok: total >= i_a,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lamp_unit() {
        // A 1000 lm lamp, 60 % into 0.135 rad: Ω = 2π (1 − cos 0.0675) = 0.0143072 sr,
        // I' = 600 / 0.0143072 = 41 937 cd (by hand).
        let u = Unit::from_lamp(1000.0, 0.6, 0.135).unwrap();
        assert!((u.intensity_cd / 41_937.0 - 1.0).abs() < 1e-4, "{}", u.intensity_cd);
        assert!(Unit::from_lamp(1000.0, 1.5, 0.135).is_err());
    }

    #[test]
    fn exact_multiple_needs_no_extra_array() {
        // 8 × 3.28e4 = 2.624e5 exactly: 8 units, 2 arrays.
        let d = design_source(0.14, 2.624e5, Unit::new(3.28e4, 0.135).unwrap(), 4).unwrap();
        assert_eq!((d.units, d.arrays), (8, 2));
    }

    #[test]
    fn too_wide_a_unit_fails_the_check() {
        let d = design_source(0.14, 2.24e5, Unit::new(3.28e4, 0.2).unwrap(), 4).unwrap();
        assert!(!d.divergence_ok && d.intensity_ok && !d.feasible());
    }
}
