//! Single scattering along a line of sight by Monte Carlo (issue: Monte Carlo): the light of
//! each source's direct beam scattered once towards the camera,
//!
//! ```text
//! L₁(0, s_max) = ∫ Σ_i in_cone_i · (I_i / l_i²) e^{−c l_i} · b p(θ_i) · e^{−c s} ds
//! ```
//!
//! estimated by equiangular sampling of the distance along the ray towards each light (Kulla &
//! Fajardo 2012), restricted to the stretches of the ray inside that light's cone, so that
//! every sample lands in the beam. This is the physics of the model's Eq. 6 with only the
//! direct-beam term, computed independently: random samples here, adaptive quadrature there.
//! Streams are keyed by (seed, light, batch), so a result does not depend on the thread count.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uwllf_optics::{LightSource, PhaseFunction, Ray, UnitVec3, Vec3, Water};

pub use crate::estimate::Estimate;

/// The stretches `[a, b]` of `ray` within `[0, s_max]` that lie inside `source`'s cone.
pub fn beam_intervals(source: &LightSource, ray: &Ray, s_max: f64) -> Vec<(f64, f64)> {
    let cone = source.cone();
    let mut cuts = vec![0.0];
    cone.crossings(ray, |s| {
        if s < s_max {
            cuts.push(s);
        }
    });
    cuts.sort_by(f64::total_cmp);
    // Past the last cut the ray is inside the cone for good or not at all: test a point far on.
    let last = *cuts.last().expect("0 is a cut");
    let end = if s_max.is_finite() { s_max } else { f64::INFINITY };
    cuts.push(end);
    let mut out: Vec<(f64, f64)> = Vec::new();
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        let probe = if b.is_finite() { 0.5 * (a + b) } else { last + 1.0 + a.abs() };
        if cone.contains(ray.at(probe)) {
            match out.last_mut() {
                Some(prev) if (prev.1 - a).abs() < 1e-12 => prev.1 = b,
                _ => out.push((a, b)),
            }
        }
    }
    out
}

/// The single-scattering path luminance [cd/m²] along the ray from the camera in `direction`,
/// from 0 to `s_max` [m] (∞ for open water), with `samples` samples per beam stretch.
pub fn path_luminance(
    water: &Water,
    sources: &[LightSource],
    exposure_s: f64,
    direction: UnitVec3,
    s_max: f64,
    samples: u64,
    seed: u64,
) -> Estimate {
    let ray = Ray { origin: Vec3::ZERO, direction };
    let v = direction.get();
    let c = water.c_per_m();
    let (mut mean, mut var) = (0.0, 0.0);
    for (i, source) in sources.iter().enumerate() {
        let p = source.position_m();
        let intensity = source.exposure_averaged_intensity_cd(exposure_s);
        // Equiangular parameters: Δ along the ray to the light's foot, D its distance off it.
        let delta = (p - ray.origin).dot(v);
        let dist = (ray.at(delta) - p).length();
        if dist < 1e-12 {
            continue; // a light on the line: the model refuses it too
        }
        for (k, (a, b)) in beam_intervals(source, &ray, s_max).into_iter().enumerate() {
            let ta = ((a - delta) / dist).atan();
            let tb = if b.is_finite() { ((b - delta) / dist).atan() } else { std::f64::consts::FRAC_PI_2 };
            let mut rng = ChaCha8Rng::seed_from_u64(seed ^ ((i as u64) << 32) ^ (k as u64) ^ 0x5EED_5EED);
            let (mut sum, mut sum2) = (0.0, 0.0);
            for _ in 0..samples {
                let angle = ta + (tb - ta) * rng.random::<f64>();
                let s = delta + dist * angle.tan();
                let pdf = dist / ((tb - ta) * (dist * dist + (s - delta) * (s - delta)));
                let point = ray.at(s);
                let d = point - p;
                let l = d.length();
                let cos_theta = -d.dot(v) / l;
                let f = intensity / (l * l)
                    * (-c * l).exp()
                    * water.b_per_m()
                    * water.phase().value(cos_theta)
                    * (-c * s).exp();
                let x = f / pdf;
                sum += x;
                sum2 += x * x;
            }
            let n = samples as f64;
            let m = sum / n;
            mean += m;
            var += (sum2 / n - m * m).max(0.0) / (n - 1.0).max(1.0);
        }
    }
    Estimate { mean, stderr: var.sqrt() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwllf_optics::paper;

    #[test]
    fn the_axis_crosses_the_paper_beam_once() {
        let s = paper::source(paper::PHI_A_RAD, paper::I_A_CD);
        let ray = Ray { origin: Vec3::ZERO, direction: UnitVec3::Z };
        let iv = beam_intervals(&s, &ray, f64::INFINITY);
        assert_eq!(iv.len(), 1, "{iv:?}");
        // The aim point 5.10 m is inside it.
        assert!(iv[0].0 < 5.10 && iv[0].1 > 5.10);
        // Cut at 5 m: the stretch ends there.
        let cut = beam_intervals(&s, &ray, 5.0);
        assert_eq!(cut.last().unwrap().1, 5.0);
    }
}
