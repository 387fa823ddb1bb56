//! Design margins: the chosen point must meet `X · E_th` and `Y · C_th`, not only the
//! thresholds themselves (docs/model.md §8 step 3; docs/scenario.md, `[design]`).
//!
//! The thresholds of `[thresholds]` already hold the paper's five-fold margin over the sensor's
//! sensitivity and the eye's contrast limit (SPEC §7); these margins are the engineer's on top
//! of them, for what the model does not know (the water, the lamp's ageing, the model's own
//! error). The detection distance stays defined by the thresholds alone.

use uwllf_model::Thresholds;

use crate::error::Error;

/// Largest margin accepted: beyond it a threshold leaves every lamp and camera behind.
pub const MAX_MARGIN: f64 = 1e6;

/// Factors on the energy and contrast thresholds that a design must meet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margins {
    energy: f64,
    contrast: f64,
}

impl Default for Margins {
    /// No margin: ×1 on each threshold.
    fn default() -> Self {
        Margins { energy: 1.0, contrast: 1.0 }
    }
}

impl Margins {
    /// `energy` `X` on `E_th` and `contrast` `Y` on `C_th`, each positive, finite and at most
    /// [`MAX_MARGIN`].
    ///
    /// ```
    /// use uwllf_design::Margins;
    /// let m = Margins::new(2.0, 1.5).unwrap();
    /// // The paper's thresholds, 0.005 lx and 0.1, become 0.01 lx and 0.15.
    /// let t = m.required(&uwllf_model::Thresholds::default()).unwrap();
    /// assert!((t.energy_lx() - 0.01).abs() < 1e-15 && (t.contrast() - 0.15).abs() < 1e-15);
    /// assert!(Margins::new(0.0, 1.0).is_err() && Margins::new(1.0, f64::NAN).is_err());
    /// ```
    pub fn new(energy: f64, contrast: f64) -> Result<Self, Error> {
        Ok(Margins {
            energy: factor("energy_margin", energy, "× E_th")?,
            contrast: factor("contrast_margin", contrast, "× C_th")?,
        })
    }

    /// `X`, the factor on `E_th`.
    pub fn energy(&self) -> f64 {
        self.energy
    }

    /// `Y`, the factor on `C_th`.
    pub fn contrast(&self) -> f64 {
        self.contrast
    }

    /// The thresholds a design must meet: `X · E_th` and `Y · C_th`.
    pub fn required(&self, t: &Thresholds) -> Result<Thresholds, Error> {
        Ok(Thresholds::new(self.energy * t.energy_lx(), self.contrast * t.contrast())?)
    }
}

fn factor(quantity: &'static str, v: f64, unit: &'static str) -> Result<f64, Error> {
    if v.is_finite() && v > 0.0 && v <= MAX_MARGIN {
        Ok(v)
    } else {
        Err(Error::OutOfRange(uwllf_optics::OutOfRange { quantity, value: v, unit, range: "(0, 1e6]" }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_margins_name_themselves() {
        for (e, c, needle) in [
            (-1.0, 1.0, "energy_margin must lie in (0, 1e6], got -1 × E_th"),
            (1.0, f64::INFINITY, "contrast_margin must lie in (0, 1e6], got inf × C_th"),
            (1.0, 2e6, "contrast_margin must lie in (0, 1e6], got 2000000 × C_th"),
        ] {
            let msg = Margins::new(e, c).unwrap_err().to_string();
            assert!(msg.contains(needle), "{msg}");
        }
    }

    #[test]
    fn unit_margins_leave_the_thresholds_as_they_are() {
        let t = Thresholds::new(0.005, 0.1).unwrap();
        assert_eq!(Margins::default().required(&t).unwrap(), t);
    }
}
