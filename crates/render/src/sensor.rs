//! The sensor: from scene luminance to digital numbers (issue: renderer).
//!
//! ```text
//! E_image = π τ (D/f)² L / 4 · (cos⁴ θ, optional)          image-plane illuminance [lx]
//! μ       = E_image · t_exp · R                            mean electrons (R: responsivity, e⁻/(lx·s))
//! e       = Poisson(μ) + Normal(0, σ_read), clipped at the full well (read noise may go below 0)
//! DN      = round(black + g · e), g given or (2^bits − 1 − black) / full well, clipped to [0, 2^bits − 1]
//! ```
//!
//! Noise comes from a ChaCha8 generator seeded per row from (seed, row), so the image is the
//! same bytes whatever the thread count. `noise = false` gives the exact linear image.
//! Auto exposure (the default) scales the exposure so the 99.9th percentile pixel collects
//! `fraction` of the full well, as a camera's auto-exposure would; contrast after black-level
//! subtraction does not depend on it.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, Poisson};
use rayon::prelude::*;
use uwllf_optics::Camera;

use crate::error::RenderError;
use crate::image_io::Gray;
use crate::pinhole::Pinhole;

/// How long the sensor integrates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Exposure {
    /// The camera's own exposure time.
    Fixed,
    /// Scaled so the 99.9th percentile pixel collects this fraction of the full well.
    Auto {
        /// Fraction of the full well, in (0, 1].
        fraction: f64,
    },
}

/// The sensor's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensor {
    /// Bits per sample: 8 or 16.
    pub bits: u8,
    /// Full-well capacity [e⁻].
    pub full_well_e: f64,
    /// Read noise [e⁻ rms].
    pub read_noise_e: f64,
    /// Black level [DN].
    pub black_level_dn: f64,
    /// Electrons per lux-second of image-plane exposure [e⁻/(lx·s)].
    pub responsivity_e_per_lx_s: f64,
    /// Gain [DN/e⁻]; `None`: the full well maps to the largest DN.
    pub gain_dn_per_e: Option<f64>,
    /// Exposure control.
    pub exposure: Exposure,
    /// Apply the `cos⁴ θ` fall-off.
    pub cos4: bool,
    /// Shot and read noise.
    pub noise: bool,
}

/// The black level uwllf's sensor gives an image of `bits` bits per sample [DN]: 1024 at 16
/// bits ([`Sensor::default`]), 4 at 8 bits. An analysis of a uwllf image whose manifest names
/// no black level takes this one.
pub fn default_black_level_dn(bits: u8) -> f64 {
    if bits == 8 { 4.0 } else { 1024.0 }
}

impl Default for Sensor {
    /// A 16-bit sensor: 20 000 e⁻ full well, 5 e⁻ read noise, black level 1024 DN,
    /// 2e6 e⁻/(lx·s), auto exposure to 80 % of full well, no `cos⁴`, noise on.
    fn default() -> Self {
        Sensor {
            bits: 16,
            full_well_e: 20_000.0,
            read_noise_e: 5.0,
            black_level_dn: default_black_level_dn(16),
            responsivity_e_per_lx_s: 2e6,
            gain_dn_per_e: None,
            exposure: Exposure::Auto { fraction: 0.8 },
            cos4: false,
            noise: true,
        }
    }
}

/// A sensor image and how it was exposed.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Digital numbers (8-bit values in a 16-bit container when `bits = 8`).
    pub dn: Gray<u16>,
    /// The exposure time used [s].
    pub exposure_s: f64,
    /// DN per electron.
    pub gain_dn_per_e: f64,
    /// Pixels at the full well or at the largest DN.
    pub saturated_pixels: usize,
}

impl Sensor {
    /// Checks the parameters.
    pub fn validated(self) -> Result<Self, RenderError> {
        let bad = |quantity, value, unit, range| {
            Err(RenderError::OutOfRange(uwllf_optics::OutOfRange { quantity, value, unit, range }))
        };
        if self.bits != 8 && self.bits != 16 {
            return bad("bits", f64::from(self.bits), "1", "{8, 16}");
        }
        let max = self.max_dn();
        if !(self.black_level_dn.is_finite() && self.black_level_dn >= 0.0 && self.black_level_dn < max) {
            return bad("black_level_dn", self.black_level_dn, "DN", "[0, 2^bits − 1)");
        }
        for (q, v, u) in [
            ("full_well_e", self.full_well_e, "e-"),
            ("responsivity_e_per_lx_s", self.responsivity_e_per_lx_s, "e-/(lx s)"),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(q, v, u, "(0, ∞)");
            }
        }
        if let Some(g) = self.gain_dn_per_e
            && !(g.is_finite() && g > 0.0)
        {
            return bad("gain_dn_per_e", g, "DN/e-", "(0, ∞)");
        }
        if !(self.read_noise_e.is_finite() && self.read_noise_e >= 0.0) {
            return bad("read_noise_e", self.read_noise_e, "e-", "[0, ∞)");
        }
        if let Exposure::Auto { fraction } = self.exposure
            && !(fraction.is_finite() && fraction > 0.0 && fraction <= 1.0)
        {
            return bad("auto exposure fraction", fraction, "1", "(0, 1]");
        }
        Ok(self)
    }

    /// The largest DN.
    pub fn max_dn(&self) -> f64 {
        f64::from((1u32 << self.bits) - 1)
    }

    /// Exposes `luminance` [cd/m²] on `camera` seen through `pinhole`, with noise from `seed`,
    /// for the exposure time [`Sensor::exposure_time_s`] chooses.
    pub fn expose(&self, luminance: &Gray<f64>, camera: &Camera, pinhole: &Pinhole, seed: u64) -> Frame {
        let exposure_s = self.exposure_time_s(luminance, camera, pinhole);
        self.expose_for(luminance, camera, pinhole, seed, exposure_s)
    }

    /// The image-plane illuminance [lx] of each pixel.
    fn illuminance(&self, luminance: &Gray<f64>, camera: &Camera, pinhole: &Pinhole) -> Vec<f64> {
        let w = luminance.width;
        let k = camera.luminance_to_illuminance();
        (0..luminance.data.len())
            .map(|i| {
                let l = luminance.data[i];
                if self.cos4 {
                    let (x, y) = ((i % w as usize) as f64 + 0.5, (i / w as usize) as f64 + 0.5);
                    let c = pinhole.cos_to_axis(x, y);
                    k * l * c.powi(4)
                } else {
                    k * l
                }
            })
            .collect()
    }

    /// The exposure time [s] of `luminance`: the camera's ([`Exposure::Fixed`]), or the one
    /// that brings its 99.9th percentile pixel to the fraction of the full well
    /// ([`Exposure::Auto`]). Two frames that must be compared (an image and its background
    /// frame) take the shorter of their two and [`Sensor::expose_for`].
    pub fn exposure_time_s(&self, luminance: &Gray<f64>, camera: &Camera, pinhole: &Pinhole) -> f64 {
        match self.exposure {
            Exposure::Fixed => camera.exposure_s(),
            Exposure::Auto { fraction } => {
                let illuminance = self.illuminance(luminance, camera, pinhole);
                let mut sorted: Vec<f64> = illuminance.into_iter().filter(|v| *v > 0.0).collect();
                if sorted.is_empty() {
                    camera.exposure_s()
                } else {
                    let at = ((sorted.len() as f64 * 0.999) as usize).min(sorted.len() - 1);
                    let (_, p, _) = sorted.select_nth_unstable_by(at, f64::total_cmp);
                    fraction * self.full_well_e / (*p * self.responsivity_e_per_lx_s)
                }
            }
        }
    }

    /// [`Sensor::expose`] for the exposure time `exposure_s` [s].
    pub fn expose_for(
        &self,
        luminance: &Gray<f64>,
        camera: &Camera,
        pinhole: &Pinhole,
        seed: u64,
        exposure_s: f64,
    ) -> Frame {
        let (w, h) = (luminance.width, luminance.height);
        let illuminance = self.illuminance(luminance, camera, pinhole);
        let max = self.max_dn();
        let gain = self.gain_dn_per_e.unwrap_or((max - self.black_level_dn) / self.full_well_e);
        let read = Normal::new(0.0, self.read_noise_e.max(1e-300)).expect("finite σ");
        let rows: Vec<(Vec<u16>, usize)> = (0..h)
            .into_par_iter()
            .map(|y| {
                // A generator per row, keyed by (seed, row): the same bytes whatever the threads.
                let mut rng = ChaCha8Rng::seed_from_u64(splitmix64(seed ^ splitmix64(u64::from(y) + 1)));
                let mut saturated = 0;
                let row = (0..w)
                    .map(|x| {
                        let mu =
                            illuminance[(y * w + x) as usize] * exposure_s * self.responsivity_e_per_lx_s;
                        let mut e = mu;
                        if self.noise {
                            e = if mu > 0.0 {
                                Poisson::new(mu).map_or(mu, |p| p.sample(&mut rng))
                            } else {
                                0.0
                            };
                            if self.read_noise_e > 0.0 {
                                e += read.sample(&mut rng);
                            }
                        }
                        if e >= self.full_well_e {
                            saturated += 1;
                        }
                        // Read noise may take the signal below the black level, as on a real
                        // sensor: clipping it at 0 e⁻ would bias a dark region's mean upwards.
                        let dn =
                            (self.black_level_dn + gain * e.min(self.full_well_e)).round().clamp(0.0, max);
                        dn as u16
                    })
                    .collect();
                (row, saturated)
            })
            .collect();
        let saturated_pixels = rows.iter().map(|r| r.1).sum();
        let data = rows.into_iter().flat_map(|r| r.0).collect();
        Frame { dn: Gray { width: w, height: h, data }, exposure_s, gain_dn_per_e: gain, saturated_pixels }
    }
}

/// SplitMix64: a strong 64-bit mix (Steele et al. 2014), for keying streams.
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The apparent contrast of a sensor image under a label mask (docs/model.md §9):
/// `(mean_T − mean_B) / mean_B` after subtracting the black level from every pixel
/// ([`uwllf_lab::measure::masked_contrast`], the one masked contrast).
pub fn masked_contrast(dn: &Gray<u16>, mask: &Gray<u8>, black_level_dn: f64) -> Option<f64> {
    let values: Vec<f64> = dn.data.iter().map(|&v| f64::from(v) - black_level_dn).collect();
    uwllf_lab::measure::masked_contrast(&values, &mask.data, None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwllf_optics::paper;

    #[test]
    fn noiseless_exposure_is_linear() {
        let cam = paper::camera();
        let pin = Pinhole::new(&cam, 4, 1);
        let lum = Gray { width: 4, height: 1, data: vec![0.0, 1.0, 2.0, 4.0] };
        let s = Sensor { noise: false, exposure: Exposure::Fixed, ..Sensor::default() };
        let f = s.expose(&lum, &cam, &pin, 1);
        // μ = 0.360642 · L · 0.04 s · 2e6 = 28 851 e⁻ per cd/m²: 1 cd/m² is past the full well.
        let mu1 = cam.luminance_to_illuminance() * 0.04 * 2e6;
        assert!((mu1 - 28_851.4).abs() < 0.1, "{mu1}");
        assert_eq!(f.dn.data[0], 1024);
        assert_eq!(f.dn.data[3], 65535);
        assert_eq!(f.saturated_pixels, 3);
        // Auto exposure: the brightest pixel at 80 % of the full well, the others in proportion.
        let a = Sensor { noise: false, ..Sensor::default() }.expose(&lum, &cam, &pin, 1);
        let g = a.gain_dn_per_e;
        assert!((f64::from(a.dn.data[3]) - (1024.0 + g * 16_000.0)).abs() <= 0.5);
        assert!((f64::from(a.dn.data[1]) - (1024.0 + g * 4_000.0)).abs() <= 0.5);
    }

    #[test]
    fn noise_is_keyed_by_seed_and_row() {
        let cam = paper::camera();
        let pin = Pinhole::new(&cam, 64, 8);
        let lum = Gray { width: 64, height: 8, data: vec![1.0; 512] };
        let s = Sensor::default();
        let a = s.expose(&lum, &cam, &pin, 7);
        let b = s.expose(&lum, &cam, &pin, 7);
        let c = s.expose(&lum, &cam, &pin, 8);
        assert_eq!(a, b);
        assert_ne!(a.dn, c.dn);
        // Shot noise of 16 000 e⁻ is 126 e⁻ rms: the image is not flat.
        let mean = a.dn.data.iter().map(|&v| f64::from(v)).sum::<f64>() / 512.0;
        let var = a.dn.data.iter().map(|&v| (f64::from(v) - mean).powi(2)).sum::<f64>() / 511.0;
        let expect_dn = (16_000f64 + 25.0).sqrt() * a.gain_dn_per_e;
        assert!((var.sqrt() / expect_dn - 1.0).abs() < 0.15, "{} vs {expect_dn}", var.sqrt());
    }

    #[test]
    fn contrast_under_a_mask() {
        let dn = Gray { width: 4, height: 1, data: vec![1024 + 300, 1024 + 300, 1024 + 100, 0] };
        let mask = Gray { width: 4, height: 1, data: vec![255, 255, 128, 0] };
        // (300 − 100) / 100 = 2.
        assert_eq!(masked_contrast(&dn, &mask, 1024.0), Some(2.0));
    }
}
