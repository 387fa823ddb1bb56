//! From a contrast-vs-distance curve to the paper's findings (docs/model.md §9): the detection distance
//! (the largest measured distance with `C >= C_th`, the crossing interpolated linearly to the
//! next measured distance), the depth-of-field intervals (`|C| >= C_th`) and the
//! negative-contrast zone next to the camera.
//!
//! Where the camera is calibrated (a manifest's `dn_per_lx`), each point also knows the
//! illuminance the target sends it against the energy threshold (docs/model.md §7): a point counts only
//! when both hold, and a crossing is interpolated on the smaller margin,
//! `min(C/C_th, E/E_th) − 1`.

use serde::Serialize;

/// What a curve says.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurveAnalysis {
    /// Detection distance [m]; `None` when no distance reaches `C_th`.
    pub detection_distance_m: Option<f64>,
    /// Whether the curve still meets `C_th` at its last distance (DD is then at least that).
    pub at_last_distance: bool,
    /// Intervals of `|C| >= C_th` [m].
    pub dof_intervals_m: Vec<[f64; 2]>,
    /// Where a negative contrast at the nearest distance turns non-negative [m].
    pub negative_contrast_until_m: Option<f64>,
}

/// One measured distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// Distance [m].
    pub distance_m: f64,
    /// Apparent contrast.
    pub contrast: f64,
    /// Received illuminance over the energy threshold, `E / E_th`, where known.
    pub energy_ratio: Option<f64>,
}

impl CurvePoint {
    /// A point judged on contrast alone.
    pub fn contrast_only(distance_m: f64, contrast: f64) -> Self {
        CurvePoint { distance_m, contrast, energy_ratio: None }
    }

    /// The margin of `value` against `c_th` and of the energy: ≥ 0 when both hold.
    fn margin(&self, value: f64, c_th: f64) -> f64 {
        let mc = value / c_th - 1.0;
        self.energy_ratio.map_or(mc, |r| mc.min(r - 1.0))
    }
}

/// Where `f` crosses `level` between `(x0, f0)` and `(x1, f1)`, linearly.
fn crossing(x0: f64, f0: f64, x1: f64, f1: f64, level: f64) -> f64 {
    if f1 == f0 { x0 } else { x0 + (level - f0) / (f1 - f0) * (x1 - x0) }
}

/// The one detection distance of a curve sampled at distances (sorted, docs/model.md §7):
/// `points` are `(distance [m], margin)`, the margin non-negative where the target is
/// detectable (e.g. `min(|C|/C_th, E/E_th) − 1`, or its logarithm) and `None` where it is unknown (skipped). The
/// detection distance is the last detectable distance, moved by linear interpolation of the
/// margin to its zero towards the next distance where that is undetectable; `None` where no
/// distance is detectable. [`analyse`] and the Monte Carlo's sampled curves
/// (`uwllf_workflow::check::sampled_dd`) both read it so.
pub fn detection_distance(points: &[(f64, Option<f64>)]) -> Option<f64> {
    let k = points.iter().rposition(|&(_, m)| m.is_some_and(|m| m >= 0.0))?;
    let (x0, m0) = (points[k].0, points[k].1?);
    Some(match points.get(k + 1) {
        Some(&(x1, Some(m1))) if m1 < 0.0 => x0 + (x1 - x0) * m0 / (m0 - m1),
        _ => x0,
    })
}

/// Analyses `points`, sorted by distance, at contrast threshold `c_th`.
pub fn analyse(points: &[CurvePoint], c_th: f64) -> CurveAnalysis {
    let n = points.len();
    let mut out = CurveAnalysis {
        detection_distance_m: None,
        at_last_distance: false,
        dof_intervals_m: Vec::new(),
        negative_contrast_until_m: None,
    };
    if n == 0 {
        return out;
    }
    let x = |i: usize| points[i].distance_m;
    // Detection: C >= C_th (and the energy) — the margins' last non-negative point.
    let m_dd = |i: usize| points[i].margin(points[i].contrast, c_th);
    let margins: Vec<(f64, Option<f64>)> = (0..n).map(|i| (x(i), Some(m_dd(i)))).collect();
    out.detection_distance_m = detection_distance(&margins);
    out.at_last_distance = m_dd(n - 1) >= 0.0;
    // Depth of field: runs of |C| >= C_th (and the energy), the ends interpolated likewise.
    let m_dof = |i: usize| points[i].margin(points[i].contrast.abs(), c_th);
    let mut i = 0;
    while i < n {
        if m_dof(i) < 0.0 {
            i += 1;
            continue;
        }
        let start = if i == 0 { x(0) } else { crossing(x(i - 1), m_dof(i - 1), x(i), m_dof(i), 0.0) };
        let mut k = i;
        while k + 1 < n && m_dof(k + 1) >= 0.0 {
            k += 1;
        }
        let end = if k == n - 1 { x(k) } else { crossing(x(k), m_dof(k), x(k + 1), m_dof(k + 1), 0.0) };
        out.dof_intervals_m.push([start, end]);
        i = k + 1;
    }
    if points[0].contrast < 0.0 {
        out.negative_contrast_until_m = Some(match points.iter().position(|p| p.contrast >= 0.0) {
            Some(j) => crossing(x(j - 1), points[j - 1].contrast, x(j), points[j].contrast, 0.0),
            None => x(n - 1),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossings_by_hand() {
        // C: −0.3 at 0.2 m, 0.5 at 0.6 m, 0.3 at 1.0 m, 0.05 at 1.4 m.
        let pts: Vec<CurvePoint> = [(0.2, -0.3), (0.6, 0.5), (1.0, 0.3), (1.4, 0.05)]
            .map(|(d, c)| CurvePoint::contrast_only(d, c))
            .to_vec();
        let a = analyse(&pts, 0.1);
        // DD: margins C/0.1 − 1 are 2 at 1.0 m and −0.5 at 1.4 m: 1.0 + 2/2.5 · 0.4 = 1.32 (the
        // same as interpolating C itself to 0.1).
        assert!((a.detection_distance_m.unwrap() - 1.32).abs() < 1e-12);
        assert!(!a.at_last_distance);
        // |C| ≥ 0.1 from 0.2 m (|−0.3|) without a gap to 1.32 m: one interval.
        assert_eq!(a.dof_intervals_m.len(), 1);
        // Negative until the zero crossing between 0.2 and 0.6: 0.2 + 0.3/0.8 · 0.4 = 0.35.
        assert!((a.negative_contrast_until_m.unwrap() - 0.35).abs() < 1e-12);
    }

    #[test]
    fn a_gap_in_the_depth_of_field() {
        let pts: Vec<CurvePoint> = [(0.2, -0.5), (0.4, -0.05), (0.6, 0.4), (0.8, 0.2)]
            .map(|(d, c)| CurvePoint::contrast_only(d, c))
            .to_vec();
        let a = analyse(&pts, 0.1);
        assert_eq!(a.dof_intervals_m.len(), 2);
        assert_eq!(a.detection_distance_m, Some(0.8));
        assert!(a.at_last_distance);
        assert_eq!(analyse(&[CurvePoint::contrast_only(1.0, 0.01)], 0.1).detection_distance_m, None);
    }

    #[test]
    fn the_detection_distance_skips_unknown_margins_and_interpolates_only_to_a_known_one() {
        // Margins 1 at 1 m, −1 at 2 m: the zero halfway, 1.5 m.
        assert_eq!(detection_distance(&[(1.0, Some(1.0)), (2.0, Some(-1.0))]), Some(1.5));
        // An unknown margin after the last detectable distance: no interpolation across it.
        assert_eq!(detection_distance(&[(1.0, Some(1.0)), (2.0, None), (3.0, Some(-1.0))]), Some(1.0));
        // An unknown margin before it is skipped; the last detectable one counts.
        assert_eq!(detection_distance(&[(1.0, None), (2.0, Some(0.0)), (3.0, Some(-3.0))]), Some(2.0));
        assert_eq!(detection_distance(&[(1.0, Some(-0.5)), (2.0, None)]), None);
        assert_eq!(detection_distance(&[]), None);
    }

    #[test]
    fn energy_ends_the_detection_first() {
        // Contrast high throughout, energy ratio 3, 1.5, 0.5: DD where E/E_th = 1, between
        // 1.0 m (margin 0.5) and 1.5 m (margin −0.5): 1.25 m.
        let pts = [(0.5, 1.0, 3.0), (1.0, 1.0, 1.5), (1.5, 1.0, 0.5)].map(|(d, c, r)| CurvePoint {
            distance_m: d,
            contrast: c,
            energy_ratio: Some(r),
        });
        let a = analyse(&pts, 0.1);
        assert!((a.detection_distance_m.unwrap() - 1.25).abs() < 1e-12);
    }
}
