//! Unit conversions used at the edges of the program (docs/model.md §1).
//!
//! Inside the library every quantity is SI. Degrees, attenuation lengths (AL) and Secchi
//! visibility appear only in scenario files, on the command line and in reports; they are
//! converted here, once, by functions whose names say both units.

/// Secchi-disk constant of the paper's white-light rule `c = 3.912 / visibility` (Table 2
/// footnote; Duntley 1960).
pub const SECCHI_CONSTANT: f64 = 3.912;

/// Degrees to radians.
pub fn deg_to_rad(deg: f64) -> f64 {
    deg.to_radians()
}

/// Radians to degrees.
pub fn rad_to_deg(rad: f64) -> f64 {
    rad.to_degrees()
}

/// Beam attenuation coefficient `c` [1/m] from Secchi visibility \[m\]: `c = 3.912 / V`
/// (docs/model.md §1, paper Table 2 footnote).
///
/// ```
/// // A 2.85 m visibility gives c ≈ 1.3726 /m, the paper's design water (7 AL at 5.10 m).
/// let c = uwllf_optics::units::attenuation_from_visibility_m(2.85);
/// assert!((c - 1.372_63).abs() < 1e-5);
/// ```
pub fn attenuation_from_visibility_m(visibility_m: f64) -> f64 {
    SECCHI_CONSTANT / visibility_m
}

/// Secchi visibility \[m\] of water with beam attenuation `c` [1/m] (inverse of
/// [`attenuation_from_visibility_m`]).
pub fn visibility_m_from_attenuation(c_per_m: f64) -> f64 {
    SECCHI_CONSTANT / c_per_m
}

/// A range in metres expressed in attenuation lengths of `c_ref` [1/m]:
/// `range_al = range_m · c_ref` (docs/model.md §1).
///
/// ```
/// // The paper's reference: c_ref = 1.43 /m at 532 nm, so 0.70 m is 1 AL.
/// let al = uwllf_optics::units::m_to_al(0.7, 1.43);
/// assert!((al - 1.001).abs() < 1e-12);
/// ```
pub fn m_to_al(range_m: f64, c_ref_per_m: f64) -> f64 {
    range_m * c_ref_per_m
}

/// A range in attenuation lengths of `c_ref` [1/m] expressed in metres.
pub fn al_to_m(range_al: f64, c_ref_per_m: f64) -> f64 {
    range_al / c_ref_per_m
}

/// Optical length `OL = c · r` (paper Table 2 footnote): the number of attenuation lengths
/// of the water itself along a path of `r` metres.
pub fn optical_length(c_per_m: f64, range_m: f64) -> f64 {
    c_per_m * range_m
}

/// `" unit"` for messages, or nothing for a pure number (unit `"1"` or empty): "got 1.2",
/// "got -1 1/m".
pub fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() || unit == "1" { String::new() } else { format!(" {unit}") }
}

/// The end of a message about a value that must be `what` ("positive", "non-negative"):
/// "must be positive and finite, got -1 1/m", or for NaN "must be a finite number, got NaN".
pub fn must_be(what: &str, value: f64, unit: &str) -> String {
    if value.is_nan() {
        format!("must be a finite number, got NaN{}", unit_suffix(unit))
    } else {
        format!("must be {what} and finite, got {value}{}", unit_suffix(unit))
    }
}

/// "must lie in [0, 1], got 2", or for NaN "must be a finite number, got NaN".
pub fn must_lie_in(range: &str, value: f64, unit: &str) -> String {
    if value.is_nan() {
        format!("must be a finite number, got NaN{}", unit_suffix(unit))
    } else {
        format!("must lie in {range}, got {value}{}", unit_suffix(unit))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn al_round_trip() {
        for r in [0.2, 1.0, 5.1, 20.0] {
            assert!((al_to_m(m_to_al(r, 1.43), 1.43) - r).abs() < 1e-12);
        }
    }

    #[test]
    fn paper_design_water() {
        // Table 2: OL = 7 AL at r = 5.10 m, so c = 7 / 5.10 = 1.372549 /m.
        let c = 7.0 / 5.10;
        assert!((optical_length(c, 5.10) - 7.0).abs() < 1e-12);
        // Its Secchi visibility: 3.912 / 1.372549 = 2.850171 m (by hand).
        assert!((visibility_m_from_attenuation(c) - 2.850_171).abs() < 1e-6);
    }

    #[test]
    fn degrees() {
        assert!((deg_to_rad(180.0) - std::f64::consts::PI).abs() < 1e-15);
        assert!((rad_to_deg(0.14) - 8.021_409_131_831_525).abs() < 1e-12);
    }
}
