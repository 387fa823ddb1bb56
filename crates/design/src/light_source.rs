//! Step 4 of the method: split the chosen intensity over lens light sources in arrays
//! (paper Section II-B 4, Eq. 10; docs/model.md §8).
//!
//! Given a unit of intensity `I'` and divergence `φ'` (or a lamp of flux `Φ` behind a lens of
//! efficiency `η`, `I' = η Φ / Ω(φ')`, `Ω(φ) = 2π (1 − cos(φ/2))`) and the units per array, the
//! number of units is `N = ⌈I_A / I'⌉` rounded up to whole arrays, and the tested total is
//! `I_n = N · I'` (Eq. 10). The design holds when `φ' <= φ_A` and `I_n >= I_A`; `I_n / I_A`
//! says how far the build exceeds the need. [`smallest_source`] fits the build to the need:
//! the least `N`, in the fewest equal arrays no larger than the given size.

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
            return Err(Error::OutOfRange(uwllf_optics::OutOfRange {
                quantity: "lens_efficiency",
                value: lens_efficiency,
                unit: "1",
                range: "(0, 1]",
            }));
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
    /// The need `I_A` [cd].
    pub needed_intensity_cd: f64,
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

    /// `I_n / I_A`: how many times the need the build delivers.
    pub fn excess_ratio(&self) -> f64 {
        self.total_intensity_cd / self.needed_intensity_cd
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
    build(phi_a, i_a, unit, per, arrays)
}

/// The smallest build of `unit`s that meets `I_A` [cd] at `φ_A` [rad]: the least number of
/// units `⌈I_A / I'⌉`, in the fewest equal arrays of at most `max_units_per_array`, each as
/// small as that allows (Eq. 10 fitted to the need rather than to a given array size).
///
/// ```
/// use uwllf_design::light_source::{Unit, design_source, smallest_source};
/// let unit = Unit::new(3.28e4, 0.135).unwrap();
/// // 1.6e5 cd needs ⌈4.88⌉ = 5 units: arrays of 4 make it 2 arrays = 8 units (×1.64 the
/// // need); the smallest fit is 2 arrays of 3 = 6 units, I_n = 1.968e5 cd (×1.23).
/// let given = design_source(0.14, 1.6e5, unit, 4).unwrap();
/// let fit = smallest_source(0.14, 1.6e5, unit, 4).unwrap();
/// assert_eq!((given.units, fit.units, fit.arrays, fit.units_per_array), (8, 6, 2, 3));
/// assert!((fit.excess_ratio() - 1.23).abs() < 1e-12 && fit.feasible());
/// ```
pub fn smallest_source(
    phi_a_rad: f64,
    i_a_cd: f64,
    unit: Unit,
    max_units_per_array: u32,
) -> Result<SourceDesign, Error> {
    let phi_a = divergence("phi_a_rad", phi_a_rad)?;
    let i_a = positive("i_a_cd", i_a_cd, "cd")?;
    if max_units_per_array == 0 {
        return Err(Error::NotPositive { quantity: "units_per_array", value: 0.0, unit: "1" });
    }
    let needed = (i_a / unit.intensity_cd).ceil().max(1.0);
    let arrays = (needed / f64::from(max_units_per_array)).ceil();
    build(phi_a, i_a, unit, (needed / arrays).ceil(), arrays)
}

/// `arrays` arrays of `per` units each.
fn build(phi_a: f64, i_a: f64, unit: Unit, per: f64, arrays: f64) -> Result<SourceDesign, Error> {
    if arrays * per > MAX_UNITS {
        return Err(Error::TooManyUnits { units: arrays * per, max: MAX_UNITS });
    }
    let units = (arrays * per) as u32;
    let total = f64::from(units) * unit.intensity_cd;
    Ok(SourceDesign {
        unit,
        units_per_array: per as u32,
        units,
        arrays: arrays as u32,
        total_intensity_cd: total,
        needed_intensity_cd: i_a,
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
    fn the_smallest_fit_never_has_more_units_than_the_given_arrays() {
        let unit = Unit::new(3.28e4, 0.135).unwrap();
        for i_a in [1.0, 3.28e4, 3.29e4, 1.6e5, 2.24e5, 1e6, 3.3e6] {
            for per in [1, 3, 4, 7] {
                let given = design_source(0.14, i_a, unit, per).unwrap();
                let fit = smallest_source(0.14, i_a, unit, per).unwrap();
                let least = (i_a / unit.intensity_cd).ceil().max(1.0) as u32;
                assert!(fit.intensity_ok && fit.units >= least && fit.units <= given.units, "{i_a} {per}");
                assert!(fit.units_per_array <= per && fit.arrays <= given.arrays);
                // Equal arrays: within one unit per array of the least.
                assert!(fit.units - least < fit.arrays, "{i_a} {per}: {fit:?}");
            }
        }
        // The default design's need of 1103 cd: one unit, ×29.7 the need.
        let fit = smallest_source(0.136, 1103.0, unit, 4).unwrap();
        assert_eq!((fit.units, fit.arrays), (1, 1));
        assert!((fit.excess_ratio() - 3.28e4 / 1103.0).abs() < 1e-12);
    }

    #[test]
    fn too_wide_a_unit_fails_the_check() {
        let d = design_source(0.14, 2.24e5, Unit::new(3.28e4, 0.2).unwrap(), 4).unwrap();
        assert!(!d.divergence_ok && d.intensity_ok && !d.feasible());
    }
}
