//! The apparent contrast of one image under its mask (docs/model.md §9, Figure 5(f)):
//!
//! ```text
//! C = (mean(target) − mean(background)) / mean(background)
//! ```
//!
//! after subtracting the camera's black level and, if the image carries a gamma, linearising.
//! The background is the frame's own unoccluded region around the target (the mask's ring) or,
//! where the board fills the frame and there is none, a background frame: the same
//! configuration photographed without the board, over the target's own pixels — the lines of
//! sight the board hides, Eq. 7's `L_B`, as the paper measured near the camera (Figure 5(d);
//! docs/model.md §9). Its standard error follows from the two means' standard errors,
//! `σ_C² = σ_T² / (n_T B²) + T² σ_B² / (n_B B⁴)`.

use serde::Serialize;
use uwllf_imageio::mask::{BACKGROUND, TARGET, label_mask};
use uwllf_imageio::{Decoded, Gray};

/// Which value of a pixel is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// Rec. 709 luminance of RGB, or the grey value.
    Luminance,
    /// One channel (0-based).
    Index(u8),
}

/// How pixels become linear values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasureOptions {
    /// The channel.
    pub channel: Channel,
    /// Black level to subtract [DN].
    pub black_level: f64,
    /// Gamma of the image (values are raised to it after normalising), if not linear.
    pub gamma: Option<f64>,
    /// Background ring width [px] for a target-only mask.
    pub ring_px: u32,
}

impl Default for MeasureOptions {
    /// Luminance, no black level, linear, a 12 px ring.
    fn default() -> Self {
        MeasureOptions { channel: Channel::Luminance, black_level: 0.0, gamma: None, ring_px: 12 }
    }
}

/// Statistics of one region.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RegionStats {
    /// Mean (linear, black subtracted).
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
    /// Pixels.
    pub pixels: usize,
    /// Pixels at the largest code value.
    pub saturated: usize,
}

/// The measurement of one image.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Measurement {
    /// The target region.
    pub target: RegionStats,
    /// The background region.
    pub background: RegionStats,
    /// Apparent contrast.
    pub contrast: f64,
    /// Its standard error.
    pub contrast_stderr: f64,
    /// Either region has saturated pixels.
    pub saturated: bool,
    /// The background was measured on a background frame, not on the image's ring.
    pub background_frame: bool,
}

/// Why an image cannot be measured.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeasureError {
    /// The background frame differs from the image in size or bit depth.
    #[error(
        "the background frame is {background_w} × {background_h} px of {background_bits} bits but the image {image_w} × {image_h} px of {image_bits} bits"
    )]
    BackgroundMismatch {
        /// Image width.
        image_w: u32,
        /// Image height.
        image_h: u32,
        /// Image bits per sample.
        image_bits: u8,
        /// Background frame width.
        background_w: u32,
        /// Background frame height.
        background_h: u32,
        /// Its bits per sample.
        background_bits: u8,
    },
    /// Image and mask differ in size.
    #[error("the mask is {mask_w} × {mask_h} px but the image {image_w} × {image_h} px")]
    SizeMismatch {
        /// Image width.
        image_w: u32,
        /// Image height.
        image_h: u32,
        /// Mask width.
        mask_w: u32,
        /// Mask height.
        mask_h: u32,
    },
    /// A region has no pixels.
    #[error("the {region} region of the mask is empty")]
    EmptyRegion {
        /// `target` or `background`.
        region: &'static str,
    },
    /// The background's mean is not positive after the black level.
    #[error("the background mean is {mean} DN after subtracting the black level: no contrast can be formed")]
    DarkBackground {
        /// The mean.
        mean: f64,
    },
    /// The black level leaves the image no range: at or above its largest value.
    #[error(
        "the black level {black_level_dn} DN is at or above {max_dn} DN, the largest value of a {bit_depth}-bit image: nothing would be left to measure"
    )]
    BlackLevelOutOfRange {
        /// The black level [DN].
        black_level_dn: f64,
        /// The image's largest value [DN].
        max_dn: f64,
        /// Its bits per sample.
        bit_depth: u8,
    },
    /// The channel does not exist or an option is invalid.
    #[error("{0}")]
    Options(String),
}

/// The mean of `values` (one a pixel, row-major) over the pixels `mask` labels `label`
/// ([`TARGET`], [`BACKGROUND`]); `None` where it labels none.
pub fn mean_under(values: impl IntoIterator<Item = f64>, mask: &[u8], label: u8) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0usize);
    for (v, &m) in values.into_iter().zip(mask) {
        if m == label {
            sum += v;
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// The apparent contrast of two region means, `C = (mean_T − mean_B) / mean_B` (Eq. 7 on an
/// image); `None` without background light (`mean_B ≤ 0`).
pub fn contrast_of_means(target_mean: f64, background_mean: f64) -> Option<f64> {
    (background_mean > 0.0).then(|| (target_mean - background_mean) / background_mean)
}

/// The one masked contrast: `values` (one a pixel, black level already subtracted) under
/// `mask`, its [`TARGET`] pixels against its [`BACKGROUND`] ring, or, given `background` (the
/// frame without the board), against that frame's values over the same target pixels — the
/// lines of sight the board hides. `None` without target or background pixels or background
/// light. [`measure`] adds the statistics and the standard error.
pub fn masked_contrast(values: &[f64], mask: &[u8], background: Option<&[f64]>) -> Option<f64> {
    let t = mean_under(values.iter().copied(), mask, TARGET)?;
    let b = match background {
        None => mean_under(values.iter().copied(), mask, BACKGROUND)?,
        Some(frame) => mean_under(frame.iter().copied(), mask, TARGET)?,
    };
    contrast_of_means(t, b)
}

/// Measures `image` under `mask` (255 target, 128 background; a mask with no 128 is a
/// target-only mask and gets a ring of `ring_px`).
pub fn measure(image: &Decoded, mask: &Gray<u8>, opts: &MeasureOptions) -> Result<Measurement, MeasureError> {
    measure_with_background(image, mask, None, opts)
}

/// [`measure`], with `background`, the background frame, measured over the target's pixels
/// where the mask leaves no background region (the board fills the frame); a mask with one
/// uses it, and the frame is not consulted.
pub fn measure_with_background(
    image: &Decoded,
    mask: &Gray<u8>,
    background: Option<&Decoded>,
    opts: &MeasureOptions,
) -> Result<Measurement, MeasureError> {
    if (image.width, image.height) != (mask.width, mask.height) {
        return Err(MeasureError::SizeMismatch {
            image_w: image.width,
            image_h: image.height,
            mask_w: mask.width,
            mask_h: mask.height,
        });
    }
    if let Some(b) = background
        && (b.width, b.height, b.bit_depth) != (image.width, image.height, image.bit_depth)
    {
        return Err(MeasureError::BackgroundMismatch {
            image_w: image.width,
            image_h: image.height,
            image_bits: image.bit_depth,
            background_w: b.width,
            background_h: b.height,
            background_bits: b.bit_depth,
        });
    }
    let values_of = |image: &Decoded| match opts.channel {
        Channel::Luminance => Ok(image.luminance()),
        Channel::Index(c) => image.channel(c).map_err(|e| MeasureError::Options(e.to_string())),
    };
    let values = values_of(image)?;
    let max = image.max_value();
    if opts.black_level >= max {
        return Err(MeasureError::BlackLevelOutOfRange {
            black_level_dn: opts.black_level,
            max_dn: max,
            bit_depth: image.bit_depth,
        });
    }
    let ringed;
    let mask = if mask.data.contains(&BACKGROUND) {
        mask
    } else {
        let is_target: Vec<bool> = mask.data.iter().map(|&v| v == TARGET).collect();
        ringed = label_mask(mask.width, mask.height, &is_target, opts.ring_px);
        &ringed
    };
    let scale = max - opts.black_level;
    let linear = |v: f64| -> f64 {
        let v = v - opts.black_level;
        match opts.gamma {
            Some(g) if scale > 0.0 => scale * (v.max(0.0) / scale).powf(g),
            _ => v,
        }
    };
    let region = |values: &Gray<f64>, label: u8| -> RegionStats {
        let (mut n, mut sum, mut sum2, mut sat) = (0usize, 0.0, 0.0, 0usize);
        for (&v, &m) in values.data.iter().zip(&mask.data) {
            if m == label {
                let x = linear(v);
                n += 1;
                sum += x;
                sum2 += x * x;
                if v >= max {
                    sat += 1;
                }
            }
        }
        let mean = if n > 0 { sum / n as f64 } else { 0.0 };
        let var = if n > 1 { ((sum2 - n as f64 * mean * mean) / (n - 1) as f64).max(0.0) } else { 0.0 };
        RegionStats { mean, std: var.sqrt(), pixels: n, saturated: sat }
    };
    let t = region(&values, TARGET);
    if t.pixels == 0 {
        return Err(MeasureError::EmptyRegion { region: "target" });
    }
    let mut b = region(&values, BACKGROUND);
    let background_frame = b.pixels == 0 && background.is_some();
    if let Some(frame) = background.filter(|_| background_frame) {
        b = region(&values_of(frame)?, TARGET);
    }
    if b.pixels == 0 {
        return Err(MeasureError::EmptyRegion { region: "background" });
    }
    let contrast = contrast_of_means(t.mean, b.mean).ok_or(MeasureError::DarkBackground { mean: b.mean })?;
    let var_t = t.std * t.std / t.pixels as f64;
    let var_b = b.std * b.std / b.pixels as f64;
    let stderr = (var_t / (b.mean * b.mean) + t.mean * t.mean * var_b / b.mean.powi(4)).sqrt();
    Ok(Measurement {
        target: t,
        background: b,
        contrast,
        contrast_stderr: stderr,
        saturated: t.saturated + b.saturated > 0,
        background_frame,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grey(values: Vec<f64>, w: u32, h: u32, depth: u8) -> Decoded {
        Decoded { width: w, height: h, channels: 1, bit_depth: depth, samples: values }
    }

    #[test]
    fn contrast_and_its_error_by_hand() {
        // Target 3 pixels of 300, 310, 290 (mean 300, sd 10); background 2 of 100, 100 plus
        // black level 50: T = 250, B = 50 ⇒ C = 4; σ_C² = 100/3/2500 + 0 ⇒ σ_C = 0.11547.
        let img = grey(vec![300.0, 310.0, 290.0, 100.0, 100.0, 0.0], 6, 1, 16);
        let mask = Gray { width: 6, height: 1, data: vec![255, 255, 255, 128, 128, 0] };
        let m = measure(&img, &mask, &MeasureOptions { black_level: 50.0, ..Default::default() }).unwrap();
        assert!((m.contrast - 4.0).abs() < 1e-12);
        assert!((m.contrast_stderr - (100.0f64 / 3.0 / 2500.0).sqrt()).abs() < 1e-12);
        assert!(!m.saturated);
    }

    #[test]
    fn target_only_mask_gets_a_ring_and_saturation_is_flagged() {
        let mut data = vec![10.0; 25];
        data[12] = 255.0;
        let img = grey(data, 5, 5, 8);
        let mut mask = Gray { width: 5, height: 5, data: vec![0; 25] };
        mask.data[12] = 255;
        let m = measure(&img, &mask, &MeasureOptions { ring_px: 1, ..Default::default() }).unwrap();
        assert_eq!(m.background.pixels, 8);
        assert!(m.saturated && (m.contrast - 24.5).abs() < 1e-12);
    }

    #[test]
    fn gamma_is_undone() {
        // 8-bit values 128 and 64 with gamma 2.2: linear 255·(128/255)^2.2 and 255·(64/255)^2.2.
        let img = grey(vec![128.0, 64.0], 2, 1, 8);
        let mask = Gray { width: 2, height: 1, data: vec![255, 128] };
        let m = measure(&img, &mask, &MeasureOptions { gamma: Some(2.2), ..Default::default() }).unwrap();
        assert!((m.contrast - (2f64.powf(2.2) - 1.0)).abs() < 1e-12);
    }

    #[test]
    fn a_board_that_fills_the_frame_is_measured_against_its_background_frame() {
        // Target 60 and 80 DN after a black level of 10; the background frame 110 and 130 DN
        // on the same pixels: T = 60, B = 110 ⇒ C = −0.4545…; σ_T = σ_B = 14.142.
        let img = grey(vec![60.0, 80.0], 2, 1, 8);
        let frame = grey(vec![110.0, 130.0], 2, 1, 8);
        let mask = Gray { width: 2, height: 1, data: vec![255, 255] };
        let opts = MeasureOptions { black_level: 10.0, ring_px: 0, ..Default::default() };
        assert!(matches!(
            measure(&img, &mask, &opts),
            Err(MeasureError::EmptyRegion { region: "background" })
        ));
        let m = measure_with_background(&img, &mask, Some(&frame), &opts).unwrap();
        assert!(m.background_frame);
        assert!((m.contrast - (60.0 - 110.0) / 110.0).abs() < 1e-12);
        let (t, b, var) = (60.0f64, 110.0f64, 200.0 / 2.0);
        let stderr = (var / (b * b) + t * t * var / b.powi(4)).sqrt();
        assert!((m.contrast_stderr - stderr).abs() < 1e-12);
        // A ring, where there is one, is the background: the frame is not consulted.
        let ringed = Gray { width: 2, height: 1, data: vec![255, 128] };
        let r = measure_with_background(&img, &ringed, Some(&frame), &opts).unwrap();
        assert!(!r.background_frame && (r.contrast - (50.0 - 70.0) / 70.0).abs() < 1e-12);
        let other = grey(vec![1.0; 3], 3, 1, 8);
        let e = measure_with_background(&img, &mask, Some(&other), &opts).unwrap_err().to_string();
        assert!(
            e.contains("the background frame is 3 × 1 px of 8 bits but the image 2 × 1 px of 8 bits"),
            "{e}"
        );
    }

    #[test]
    fn the_masked_contrast_by_hand_against_the_ring_or_a_background_frame() {
        let mask = [TARGET, TARGET, BACKGROUND, 0];
        // Target mean 3, ring mean 1: C = (3 − 1) / 1 = 2; the unlabelled pixel is ignored.
        assert_eq!(masked_contrast(&[2.0, 4.0, 1.0, 100.0], &mask, None), Some(2.0));
        // Against a frame without the board over the target's pixels: mean 1.5, C = 1.
        assert_eq!(masked_contrast(&[2.0, 4.0, 1.0, 100.0], &mask, Some(&[1.0, 2.0, 9.0, 9.0])), Some(1.0));
        // No background light, or no ring: no contrast.
        assert_eq!(masked_contrast(&[2.0, 4.0, 0.0, 0.0], &mask, None), None);
        assert_eq!(masked_contrast(&[2.0, 4.0], &[TARGET, TARGET], None), None);
        assert_eq!(contrast_of_means(3.0, 1.0), Some(2.0));
        assert_eq!(mean_under([1.0, 2.0, 3.0], &[TARGET, 0, TARGET], TARGET), Some(2.0));
    }

    #[test]
    fn bad_masks() {
        let img = grey(vec![1.0; 4], 2, 2, 8);
        let small = Gray { width: 1, height: 1, data: vec![255] };
        assert!(matches!(
            measure(&img, &small, &MeasureOptions::default()),
            Err(MeasureError::SizeMismatch { .. })
        ));
        let dark = MeasureOptions { black_level: 1024.0, ..Default::default() };
        assert!(matches!(
            measure(&img, &Gray { width: 2, height: 2, data: vec![255, 255, 128, 128] }, &dark),
            Err(MeasureError::BlackLevelOutOfRange { bit_depth: 8, .. })
        ));
        let none = Gray { width: 2, height: 2, data: vec![0, 0, 128, 128] };
        assert!(matches!(
            measure(&img, &none, &MeasureOptions::default()),
            Err(MeasureError::EmptyRegion { region: "target" })
        ));
    }
}
