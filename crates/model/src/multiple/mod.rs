//! The project's multiple-scattering model (`scattering = "multiple"`,
//! docs/multiple-scattering.md).
//!
//! The paper's Eq. 1–7 keep their structure (the received illuminance from the target's
//! luminance, the path luminance integrated along the line of sight, the contrast of Eq. 7);
//! what changes is the light in the water and on the way back:
//!
//! - [`green`]: the light field of a pencil beam in infinite water, in optical units,
//!   tabulated once per water by photon transport and cached on disk;
//! - [`lamp_field`]: one lamp's scattered light, the pencil's summed over its cone;
//! - [`kernel`]: the small-angle spread of forward-scattered light, per phase function, for
//! - [`return_transmittance`]: the share of a target's luminance that reaches the camera
//!   within the target's image, unscattered or forward-scattered.
//!
//! The unscattered beam stays exact (`I e^{−c l} / l²` inside the cone, as in
//! `crate::beam_spread` without Duntley's spread term); the path luminance is the exact
//! integral form of the radiative transfer equation along the line of sight,
//! `L = ∫ e^{−c s} j(s) ds`, with the emission `j` of the unscattered beam (single
//! scattering) and of the lamps' scattered light (the tables).

pub mod green;
pub mod kernel;
pub mod lamp_field;

pub use green::PencilField;
pub use kernel::SpreadKernel;
pub use lamp_field::LampField;

/// The transmittance of a target's luminance to the camera over `range_m` \[m\]: the
/// unscattered `e^{−c r}` plus the forward-scattered light that stays within the target's
/// angular radius `radius_rad` (docs/multiple-scattering.md §4):
///
/// ```text
/// T(r) = e^{−(c − b_f) r} · [e^{−b_f r} + Σ_n Pois(n; b_f r) · P(|u_n| < radius)]
/// ```
pub fn return_transmittance(
    kernel: &SpreadKernel,
    c_per_m: f64,
    b_forward_per_m: f64,
    range_m: f64,
    radius_rad: f64,
) -> f64 {
    let mean = b_forward_per_m * range_m;
    (-(c_per_m - b_forward_per_m) * range_m).exp() * kernel.fraction_within(mean, radius_rad)
}
