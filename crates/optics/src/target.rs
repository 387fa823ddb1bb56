//! The target board: a Lambertian rectangle facing the camera on its axis (docs/model.md §5, §9).

use crate::error::{Error, fraction, positive};

/// A Lambertian target of reflectance `ρ` and size `width × height`, facing the camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    reflectance: f64,
    width_m: f64,
    height_m: f64,
    range_m: f64,
}

impl Target {
    /// A board of reflectance `reflectance` (in [0, 1]), `width_m × height_m` \[m\], centred on
    /// the optical axis at `range_m` \[m\] from the camera.
    pub fn new(reflectance: f64, width_m: f64, height_m: f64, range_m: f64) -> Result<Self, Error> {
        Ok(Target {
            reflectance: fraction("reflectance", reflectance)?,
            width_m: positive("width_m", width_m, "m")?,
            height_m: positive("height_m", height_m, "m")?,
            range_m: positive("range_m", range_m, "m")?,
        })
    }

    /// Reflectance `ρ`.
    pub fn reflectance(&self) -> f64 {
        self.reflectance
    }

    /// Width \[m\].
    pub fn width_m(&self) -> f64 {
        self.width_m
    }

    /// Height \[m\].
    pub fn height_m(&self) -> f64 {
        self.height_m
    }

    /// Diagonal \[m\].
    pub fn diagonal_m(&self) -> f64 {
        self.width_m.hypot(self.height_m)
    }

    /// Range from the camera \[m\].
    pub fn range_m(&self) -> f64 {
        self.range_m
    }

    /// The same board at another range \[m\].
    pub fn at_range(&self, range_m: f64) -> Result<Self, Error> {
        Target::new(self.reflectance, self.width_m, self.height_m, range_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_board() {
        let t = Target::new(0.6, 0.54, 0.45, 5.10).unwrap();
        // √(0.54² + 0.45²) = 0.702922 m (by hand).
        assert!((t.diagonal_m() - 0.702_922).abs() < 1e-6);
        assert!(Target::new(1.1, 0.54, 0.45, 5.10).is_err());
        assert!(Target::new(0.6, 0.54, 0.45, 0.0).is_err());
    }
}
