//! Detection thresholds, detection distance and depth of field (paper Section II-B step 2,
//! Section III; docs/model.md §7).
//!
//! - detectable at `r`: `E_Rsum(r) >= E_th` and `|C(r)| >= C_th` (a dark target on a bright
//!   background is still detected: the paper's "no-imaging zone");
//! - detection distance DD: the largest detectable range, found by a scan and refined by
//!   bisection to 1e-6 m;
//! - depth of field: the detectable intervals of `[r_near, DD]`; "full DOF" when that is one
//!   interval starting at `r_near`.

use crate::error::{Error, positive};

/// The paper's margin on both thresholds (Section II-B step 2).
pub const PAPER_MARGIN: f64 = 5.0;

/// Contrast limit of the human eye (Section II-B step 2).
pub const EYE_CONTRAST_LIMIT: f64 = 0.02;

/// Bisection stops when the bracket is this narrow \[m\] (docs/model.md §7).
pub const RANGE_TOLERANCE_M: f64 = 1e-6;

/// The energy and contrast thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    energy_lx: f64,
    contrast: f64,
}

impl Thresholds {
    /// `E_th` \[lx\] and `C_th`.
    pub fn new(energy_lx: f64, contrast: f64) -> Result<Self, Error> {
        Ok(Thresholds {
            energy_lx: positive("energy_lx", energy_lx, "lx")?,
            contrast: positive("contrast", contrast, "1")?,
        })
    }

    /// The paper's rule: the camera's sensitivity and the eye's contrast limit, each times a
    /// margin (0.001 lx · 5 = 0.005 lx, 0.02 · 5 = 0.1).
    pub fn from_sensitivity(sensitivity_lx: f64, margin: f64) -> Result<Self, Error> {
        Thresholds::new(sensitivity_lx * margin, EYE_CONTRAST_LIMIT * margin)
    }

    /// `E_th` \[lx\].
    pub fn energy_lx(&self) -> f64 {
        self.energy_lx
    }

    /// `C_th`.
    pub fn contrast(&self) -> f64 {
        self.contrast
    }
}

impl Default for Thresholds {
    /// 0.005 lx and 0.1 (the paper's).
    fn default() -> Self {
        Thresholds { energy_lx: 0.005, contrast: 0.1 }
    }
}

/// Where and how finely to scan for detection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectionSettings {
    near_range_m: f64,
    max_range_m: f64,
    scan_step_m: f64,
}

/// Most scan points a detection may take.
pub const MAX_SCAN_POINTS: u64 = 10_000_000;

impl DetectionSettings {
    /// Scan from `near_range_m` (the nearest range of interest; 0.2 m in the experiment) to
    /// `max_range_m` in steps of `scan_step_m` \[m\]. Intervals narrower than a step may be
    /// missed; boundaries found are refined to 1e-6 m.
    pub fn new(near_range_m: f64, max_range_m: f64, scan_step_m: f64) -> Result<Self, Error> {
        let near = positive("near_range_m", near_range_m, "m")?;
        let max = positive("max_range_m", max_range_m, "m")?;
        let step = positive("scan_step_m", scan_step_m, "m")?;
        if max > crate::model::MAX_RANGE_M {
            return Err(Error::TooFar {
                quantity: "max_range_m",
                value_m: max,
                max_m: crate::model::MAX_RANGE_M,
            });
        }
        if max <= near {
            return Err(Error::EmptyInterval { quantity: "detection scan", from_m: near, to_m: max });
        }
        // In floating point: a step of 5e-324 m gives a count no integer holds.
        let count_f = ((max - near) / step).ceil() + 1.0;
        if count_f > MAX_SCAN_POINTS as f64 {
            // `as` saturates: an enormous count reads as u64::MAX.
            let count = count_f as u64;
            return Err(Error::TooManyPoints { quantity: "detection scan", count, limit: MAX_SCAN_POINTS });
        }
        Ok(DetectionSettings { near_range_m: near, max_range_m: max, scan_step_m: step })
    }

    /// Nearest range \[m\].
    pub fn near_range_m(&self) -> f64 {
        self.near_range_m
    }

    /// Farthest range \[m\].
    pub fn max_range_m(&self) -> f64 {
        self.max_range_m
    }

    /// Scan step \[m\].
    pub fn scan_step_m(&self) -> f64 {
        self.scan_step_m
    }

    /// The scan ranges, `near, near + step, …`, ending exactly at `max` (or at `limit_m` if
    /// that is nearer, for a backdrop).
    pub fn ranges(&self, limit_m: f64) -> Vec<f64> {
        let end = self.max_range_m.min(limit_m);
        let n = ((end - self.near_range_m) / self.scan_step_m).ceil().max(1.0) as usize;
        let mut r: Vec<f64> = (0..n).map(|i| self.near_range_m + i as f64 * self.scan_step_m).collect();
        r.push(end);
        r
    }
}

/// Which threshold ends the detection range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    /// Beyond DD the received illuminance falls below `E_th`.
    Energy,
    /// Beyond DD the contrast falls below `C_th`.
    Contrast,
    /// The target is detectable to the end of the scan.
    ScanLimit,
}

impl Limit {
    /// `"energy"`, `"contrast"` or `"scan_limit"`.
    pub fn name(self) -> &'static str {
        match self {
            Limit::Energy => "energy",
            Limit::Contrast => "contrast",
            Limit::ScanLimit => "scan_limit",
        }
    }
}

/// The result of a detection scan.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// The detection distance \[m\], `None` when never detectable.
    pub detection_distance_m: Option<f64>,
    /// The detection distance in attenuation lengths of `c_ref`.
    pub detection_distance_al: Option<f64>,
    /// What ends the detection range (at `r_near` when never detectable).
    pub limited_by: Limit,
    /// Detectable intervals `[from, to]` \[m\] within `[r_near, DD]`.
    pub dof_intervals_m: Vec<(f64, f64)>,
    /// One interval starting at `r_near`.
    pub full_dof: bool,
    /// The largest range where `E_Rsum >= E_th` \[m\] (`None` if nowhere).
    pub energy_limit_m: Option<f64>,
    /// Where a negative contrast next to the camera turns positive \[m\] (`None` if `C >= 0` at
    /// `r_near`).
    pub negative_contrast_until_m: Option<f64>,
    /// The scan's start \[m\].
    pub near_range_m: f64,
    /// The scan's end \[m\].
    pub max_range_m: f64,
    /// Caveats.
    pub warnings: Vec<crate::warning::Warning>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_thresholds() {
        // 5 × 0.001 lx and 5 × 0.02 (Section II-B step 2).
        let t = Thresholds::from_sensitivity(0.001, PAPER_MARGIN).unwrap();
        assert!((t.energy_lx() - 0.005).abs() < 1e-15);
        assert!((t.contrast() - 0.1).abs() < 1e-15);
    }

    #[test]
    fn scan_ranges_end_exactly() {
        let s = DetectionSettings::new(0.2, 1.0, 0.3).unwrap();
        let r = s.ranges(f64::INFINITY);
        assert_eq!(r.len(), 4);
        assert!((r[2] - 0.8).abs() < 1e-12);
        assert_eq!(*r.last().unwrap(), 1.0);
        assert_eq!(*s.ranges(0.5).last().unwrap(), 0.5);
        assert!(DetectionSettings::new(1.0, 0.5, 0.1).is_err());
        assert!(DetectionSettings::new(0.2, 1e6, 1e-9).is_err());
    }
}
