//! The closed loop (`uwllf experiment loop`; docs/model.md §9, "closes the circle"): a simulated
//! plan analysed with the same scenario, and each configuration's measured detection distance
//! held against the model's `detect` (docs/model.md §7): they agree within one distance step of
//! the plan. Where the images show no detection at all, they agree when the model's own
//! detectable range also falls between the plan's distances (the model sampled at them, by the
//! same rule, detects nothing either). Each image's measured contrast is also held against its
//! noise-free scene contrast, as one family of images at a false-alarm rate of [`NOISE_ALPHA`]
//! (Bonferroni). [`judge`] returns the verdict as data; the fronts format it.

use serde::Serialize;
use uwllf_render::experiment::Plan;
use uwllf_report::{num, opt_num};
use uwllf_scenario::Loaded;

use super::analyze::Analysis;
use super::measure::Measured;
use super::model_for;
use crate::error::{Error, Result};

/// The chance that the closed loop's noise check fails a correct analysis by chance: 0.27 %,
/// what 3σ is for one image.
pub const NOISE_ALPHA: f64 = 0.0027;

/// One configuration's verdict.
#[derive(Debug, Clone, Serialize)]
pub struct LoopRow {
    /// The lamps' intensity fraction.
    pub intensity_fraction: f64,
    /// The divergence [deg].
    pub divergence_deg: f64,
    /// The images' detection distance [m].
    pub measured_dd_m: Option<f64>,
    /// The model's, at most the plan's farthest distance [m].
    pub model_dd_m: Option<f64>,
    /// The model's sampled at the plan's distances, by the images' rule [m].
    pub model_at_plan_dd_m: Option<f64>,
    /// The median of `|C_measured − C_model| / |C_model|` where `|C_model| ≥ C_th` (the
    /// board's average against the model's on-axis point target).
    pub median_contrast_deviation: Option<f64>,
    /// Images whose measured contrast lies within 3 standard errors of their noise-free
    /// scene contrast.
    pub images_within_3_stderr: usize,
    /// Images whose scene contrast is known.
    pub images_judged: usize,
    /// The detection distances agree within one distance step.
    pub dd_within_step: bool,
}

/// The closed loop's verdict.
#[derive(Debug, Clone, Serialize)]
pub struct ClosedLoop {
    /// Every configuration agrees and no image lies beyond the noise threshold.
    pub agree: bool,
    /// The plan's smallest distance step [m].
    pub step_m: f64,
    /// The per-image threshold of `|ΔC| / stderr` ([`bonferroni_sigma`]).
    pub noise_threshold_sigma: f64,
    /// Images held against their scene contrast.
    pub images_judged: usize,
    /// Why the loop fails, one line a reason.
    pub reasons: Vec<String>,
    /// One row a configuration, in the analysis's order.
    pub rows: Vec<LoopRow>,
}

/// `|deviation| / stderr`, with a zero standard error allowing only rounding (1e-9).
pub fn z_score(deviation: f64, stderr: f64) -> f64 {
    if stderr > 0.0 {
        deviation.abs() / stderr
    } else if deviation.abs() <= 1e-9 {
        0.0
    } else {
        f64::INFINITY
    }
}

/// The complementary error function, `erfc(x)` for `x >= 0`, to a relative 1.2e-7 (Numerical
/// Recipes' Chebyshev fit).
fn erfc(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.5 * x);
    let poly = -x * x - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    t * poly.exp()
}

/// The `z` whose two-sided normal tail `P(|Z| > z)` is `alpha / n`: the per-image threshold of a
/// family of `n` images held at the false-alarm rate `alpha` (Bonferroni). 3.0 for one image at
/// 0.27 %.
pub fn bonferroni_sigma(alpha: f64, n: usize) -> f64 {
    let target = alpha / n as f64;
    let (mut lo, mut hi) = (0.0f64, 40.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if erfc(mid / std::f64::consts::SQRT_2) > target { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// Holds `analysis` (of a simulation of `plan`) against the model of `loaded`.
pub fn judge(plan: &Plan, loaded: &Loaded, analysis: &Analysis) -> Result<ClosedLoop> {
    let measure_c_th = loaded.resolved.options.thresholds.contrast();
    let mut d = plan.distances_m.clone();
    d.sort_by(f64::total_cmp);
    let step = d.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    let last = d.last().copied().unwrap_or(0.0);
    let mut rows = Vec::new();
    let mut all = true;
    // (image, measured C, true C, |ΔC| / stderr) of every image with a known truth.
    let mut deviations_sigma: Vec<(String, f64, f64, f64)> = Vec::new();
    let mut reasons: Vec<String> = Vec::new();
    for s in &analysis.summaries {
        let (m, p) = (s.detection_distance_m, s.model_detection_distance_m.map(|x| x.min(last)));
        // How closely the measured contrast follows the model's at the same distances, where
        // the model's contrast is at least the threshold (the curve a reader compares).
        let group: Vec<&Measured> = analysis
            .measured
            .iter()
            .filter(|x| x.intensity_fraction == s.intensity_fraction && x.divergence_deg == s.divergence_deg)
            .collect();
        let model = model_for(loaded, s.intensity_fraction, s.divergence_deg)?;
        let distances: Vec<f64> = group.iter().map(|x| x.distance_m).collect();
        let predicted = model.curve(&distances).map_err(Error::Refused)?;
        let mut deviations: Vec<f64> = group
            .iter()
            .zip(&predicted)
            .filter_map(|(x, e)| {
                e.contrast.filter(|c| c.abs() >= measure_c_th).map(|c| (x.contrast - c).abs() / c.abs())
            })
            .collect();
        deviations.sort_by(f64::total_cmp);
        let median = deviations.get(deviations.len() / 2).copied();
        // The analysis against the truth of each image: its noise-free scene contrast, within
        // three of the measurement's standard errors.
        let judged: Vec<bool> = group
            .iter()
            .filter_map(|x| {
                x.scene_contrast.map(|t| (x.contrast - t).abs() <= 3.0 * x.contrast_stderr + 1e-9)
            })
            .collect();
        let within_noise = judged.iter().filter(|&&ok| ok).count();
        for x in &group {
            if let Some(t) = x.scene_contrast {
                deviations_sigma.push((
                    format!(
                        "{} m, {} %, {}°",
                        num(x.distance_m),
                        num(100.0 * x.intensity_fraction),
                        num(x.divergence_deg)
                    ),
                    x.contrast,
                    t,
                    z_score(x.contrast - t, x.contrast_stderr),
                ));
            }
        }
        let agree = match (m, p) {
            (Some(m), Some(p)) => (m - p).abs() <= step + 1e-9,
            (None, Some(_)) => s.model_sampled_detection_distance_m.is_none(),
            (None, None) => true,
            (Some(_), None) => false,
        };
        all &= agree;
        if !agree {
            reasons.push(format!(
                "{} %, {}°: measured DD {} m against the model's {} m (at the plan's distances {} m), more than one step ({} m) apart",
                num(100.0 * s.intensity_fraction),
                num(s.divergence_deg),
                opt_num(m),
                opt_num(p),
                opt_num(s.model_sampled_detection_distance_m),
                num(step)
            ));
        }
        rows.push(LoopRow {
            intensity_fraction: s.intensity_fraction,
            divergence_deg: s.divergence_deg,
            measured_dd_m: m,
            model_dd_m: p,
            model_at_plan_dd_m: s.model_sampled_detection_distance_m,
            median_contrast_deviation: median,
            images_within_3_stderr: within_noise,
            images_judged: judged.len(),
            dd_within_step: agree,
        });
    }
    // The images against their truth, as one family: each image's |ΔC| / stderr against the
    // two-sided normal threshold that keeps the chance of any false alarm among all N images at
    // NOISE_ALPHA (Bonferroni), not 3σ for each (which fails by chance in a large run).
    let n = deviations_sigma.len();
    let threshold = bonferroni_sigma(NOISE_ALPHA, n.max(1));
    let mut outside: Vec<&(String, f64, f64, f64)> =
        deviations_sigma.iter().filter(|(_, _, _, z)| z.is_nan() || *z > threshold).collect();
    outside.sort_by(|a, b| b.3.total_cmp(&a.3));
    if !outside.is_empty() {
        all = false;
        let worst = outside[0];
        reasons.push(format!(
            "{} of {n} images differ from their noise-free scene contrast by more than {}σ (the threshold that \
             keeps the false-alarm rate of all {n} at {} %); the worst, at {}: C = {} against {} ({}σ)",
            outside.len(),
            num(threshold),
            num(100.0 * NOISE_ALPHA),
            worst.0,
            num(worst.1),
            num(worst.2),
            num(worst.3)
        ));
    }
    Ok(ClosedLoop {
        agree: all,
        step_m: step,
        noise_threshold_sigma: threshold,
        images_judged: n,
        reasons,
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_noise_threshold_holds_the_family_false_alarm_rate() {
        assert!((bonferroni_sigma(NOISE_ALPHA, 1) - 3.0).abs() < 1e-3);
        let t200 = bonferroni_sigma(NOISE_ALPHA, 200);
        assert!((4.2..4.4).contains(&t200), "{t200}");
        // One image of 200 at 3.2σ is what chance gives; the old all-within-3σ rule failed it.
        let mut z = vec![0.7; 199];
        z.push(3.2);
        assert!(z.iter().any(|&z| z > 3.0) && z.iter().all(|&z| z <= t200));
        assert_eq!(z_score(0.0, 0.0), 0.0);
        assert_eq!(z_score(1.0, 0.0), f64::INFINITY);
        assert!((z_score(-0.3, 0.1) - 3.0).abs() < 1e-12);
    }
}
