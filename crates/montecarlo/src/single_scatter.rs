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

use crate::scene::beam_interval;

pub use crate::estimate::Estimate;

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
        // A forward cone is convex: the ray meets it in one stretch at most (stream 0 of this
        // source, as when the stretches were numbered).
        if let Some((a, b)) = beam_interval(&source.cone(), &ray, s_max) {
            let k = 0u64;
            let ta = ((a - delta) / dist).atan();
            let tb = if b.is_finite() { ((b - delta) / dist).atan() } else { std::f64::consts::FRAC_PI_2 };
            let mut rng = ChaCha8Rng::seed_from_u64(seed ^ ((i as u64) << 32) ^ k ^ 0x5EED_5EED);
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
            let e = Estimate::from_moments(sum, sum2, samples);
            mean += e.mean;
            var += e.stderr * e.stderr;
        }
    }
    Estimate { mean, stderr: var.sqrt() }
}
