//! The camera (docs/model.md §5, §7): lens transmittance `τ`, aperture ratio `D/f`, sensitivity
//! `E_min`, resolution and field of view.
//!
//! The field of view may be given in water, in air, or by the sensor and lens; a flat port
//! refracts it: `sin(fov_water / 2) = sin(fov_air / 2) / n_water` (docs/model.md §7).

use crate::error::{Error, OutOfRange, fraction, open_angle_rad, positive};

/// Refractive index of water used for the flat-port conversion (docs/model.md §7).
pub const N_WATER: f64 = 1.333;

/// Largest resolution along either side accepted \[px\].
pub const MAX_RESOLUTION_PX: u32 = 16_384;

/// How the diagonal field of view is known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FieldOfView {
    /// Diagonal angle in water, behind the flat port \[rad\].
    DiagonalInWater(f64),
    /// Diagonal angle in air (the lens alone) \[rad\].
    DiagonalInAir(f64),
    /// From the sensor diagonal and focal length \[m\], in air: `2 atan(d / 2f)`.
    Lens {
        /// Sensor diagonal \[m\].
        sensor_diagonal_m: f64,
        /// Focal length \[m\].
        focal_length_m: f64,
    },
}

/// A camera looking along +z from the origin.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    tau: f64,
    aperture_ratio: f64,
    sensitivity_lx: f64,
    exposure_s: f64,
    width_px: u32,
    height_px: u32,
    fov: FieldOfView,
    fov_air_rad: f64,
}

impl Camera {
    /// A camera of lens transmittance `tau` (in (0, 1]), aperture ratio `D/f`
    /// (`aperture_ratio`, 1 / f-number), sensitivity `sensitivity_lx` \[lx\], exposure time
    /// `exposure_s` \[s\], resolution `width_px × height_px` and field of view `fov`.
    pub fn new(
        tau: f64,
        aperture_ratio: f64,
        sensitivity_lx: f64,
        exposure_s: f64,
        (width_px, height_px): (u32, u32),
        fov: FieldOfView,
    ) -> Result<Self, Error> {
        let tau = fraction("tau", tau)?;
        if tau == 0.0 {
            return Err(Error::OutOfRange(OutOfRange {
                quantity: "tau",
                value: 0.0,
                unit: "1",
                range: "(0, 1]",
            }));
        }
        for (quantity, v) in [("width_px", width_px), ("height_px", height_px)] {
            if v == 0 || v > MAX_RESOLUTION_PX {
                return Err(Error::OutOfRange(OutOfRange {
                    quantity,
                    value: f64::from(v),
                    unit: "px",
                    range: "[1, 16384]",
                }));
            }
        }
        let fov_air_rad = match fov {
            FieldOfView::DiagonalInAir(a) => open_angle_rad("fov_diagonal_air_rad", a)?,
            FieldOfView::DiagonalInWater(w) => {
                let w = open_angle_rad("fov_diagonal_water_rad", w)?;
                let s = N_WATER * (0.5 * w).sin();
                if s >= 1.0 {
                    // Beyond 2 asin(1 / n) ≈ 97.2° no flat-port camera sees.
                    return Err(Error::OutOfRange(OutOfRange {
                        quantity: "fov_diagonal_water_rad",
                        value: w,
                        unit: "rad",
                        range: "(0, 2 asin(1/1.333)) = (0, 1.6966)",
                    }));
                }
                2.0 * s.asin()
            }
            FieldOfView::Lens { sensor_diagonal_m, focal_length_m } => {
                let d = positive("sensor_diagonal_m", sensor_diagonal_m, "m")?;
                let f = positive("focal_length_m", focal_length_m, "m")?;
                2.0 * (d / (2.0 * f)).atan()
            }
        };
        Ok(Camera {
            tau,
            aperture_ratio: positive("aperture_ratio", aperture_ratio, "1")?,
            sensitivity_lx: positive("sensitivity_lx", sensitivity_lx, "lx")?,
            exposure_s: positive("exposure_s", exposure_s, "s")?,
            width_px,
            height_px,
            fov,
            fov_air_rad,
        })
    }

    /// Lens transmittance `τ`.
    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// Aperture ratio `D/f`.
    pub fn aperture_ratio(&self) -> f64 {
        self.aperture_ratio
    }

    /// Sensitivity `E_min` \[lx\]: the least illuminance that makes an image.
    pub fn sensitivity_lx(&self) -> f64 {
        self.sensitivity_lx
    }

    /// Exposure time \[s\].
    pub fn exposure_s(&self) -> f64 {
        self.exposure_s
    }

    /// Resolution (width, height) \[px\].
    pub fn resolution_px(&self) -> (u32, u32) {
        (self.width_px, self.height_px)
    }

    /// The field of view as given.
    pub fn fov(&self) -> FieldOfView {
        self.fov
    }

    /// Factor from scene luminance to image-plane illuminance, `π τ (D/f)² / 4` [lx per cd/m²]
    /// (docs/model.md §6: `L_T = E_Rsum / (π τ (D/f)² / 4)`).
    pub fn luminance_to_illuminance(&self) -> f64 {
        std::f64::consts::PI * self.tau * self.aperture_ratio * self.aperture_ratio / 4.0
    }

    /// Diagonal field of view in air \[rad\].
    pub fn fov_diagonal_air_rad(&self) -> f64 {
        self.fov_air_rad
    }

    /// Diagonal field of view in water behind a flat port \[rad\]:
    /// `2 asin(sin(fov_air / 2) / n_water)`.
    pub fn fov_diagonal_water_rad(&self) -> f64 {
        2.0 * ((0.5 * self.fov_air_rad).sin() / N_WATER).asin()
    }

    /// Horizontal and vertical field of view in water \[rad\], from the diagonal and the aspect
    /// ratio of a rectilinear image: `tan(h/2) = tan(d/2) · W / √(W² + H²)`.
    pub fn fov_water_horizontal_vertical_rad(&self) -> (f64, f64) {
        let t = (0.5 * self.fov_diagonal_water_rad()).tan();
        let (w, h) = (f64::from(self.width_px), f64::from(self.height_px));
        let diag = w.hypot(h);
        (2.0 * (t * w / diag).atan(), 2.0 * (t * h / diag).atan())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uwc325() -> Camera {
        Camera::new(0.9, 1.0 / 1.4, 0.001, 0.04, (640, 480), FieldOfView::DiagonalInWater(70f64.to_radians()))
            .unwrap()
    }

    #[test]
    fn flat_port_round_trip() {
        let cam = uwc325();
        // 70° in water: sin(35°) · 1.333 = 0.764577 ⇒ 2 asin(0.764577) = 99.739° in air (by hand).
        assert!((cam.fov_diagonal_air_rad().to_degrees() - 99.739).abs() < 0.001);
        assert!((cam.fov_diagonal_water_rad().to_degrees() - 70.0).abs() < 1e-9);
    }

    #[test]
    fn horizontal_and_vertical() {
        let (h, v) = uwc325().fov_water_horizontal_vertical_rad();
        // 4:3 image: tan(35°) = 0.700208; × 0.8 → 0.560166 ⇒ 2 atan = 58.512°;
        // × 0.6 → 0.420125 ⇒ 2 atan = 45.577° (by hand).
        assert!((h.to_degrees() - 58.512).abs() < 0.001, "{}", h.to_degrees());
        assert!((v.to_degrees() - 45.577).abs() < 0.001, "{}", v.to_degrees());
    }

    #[test]
    fn lens_fov() {
        // A 1/3" sensor (6 mm diagonal) behind a 3.6 mm lens: 2 atan(6 / 7.2) = 79.61° in air.
        let cam = Camera::new(
            0.9,
            0.5,
            0.001,
            0.04,
            (640, 480),
            FieldOfView::Lens { sensor_diagonal_m: 6e-3, focal_length_m: 3.6e-3 },
        )
        .unwrap();
        assert!((cam.fov_diagonal_air_rad().to_degrees() - 79.611).abs() < 0.01);
    }

    #[test]
    fn optics_factor() {
        // π · 0.9 · (1/1.4)² / 4 = 2.827433 / 1.96 / 4 = 0.360642 (by hand).
        assert!((uwc325().luminance_to_illuminance() - 0.360_642).abs() < 1e-6);
    }

    #[test]
    fn bad_cameras() {
        let fov = FieldOfView::DiagonalInWater(1.0);
        assert!(Camera::new(0.0, 0.7, 1e-3, 0.04, (640, 480), fov).is_err());
        assert!(Camera::new(0.9, 0.7, 1e-3, 0.04, (0, 480), fov).is_err());
        assert!(Camera::new(0.9, 0.7, -1e-3, 0.04, (640, 480), fov).is_err());
        let wide = FieldOfView::DiagonalInWater(100f64.to_radians());
        assert!(Camera::new(0.9, 0.7, 1e-3, 0.04, (640, 480), wide).is_err());
    }
}
