//! Physical caveats of a result: data, not log lines.

use std::fmt;

/// Something a user should know about a result.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Warning {
    /// `F(φ) < 0` for this source's divergence; the model clamped it at 0, so its beam spread
    /// adds no light outside the direct beam (docs/model.md §4).
    SpreadFactorClamped {
        /// The source's name.
        source: String,
        /// Its divergence \[rad\].
        divergence_rad: f64,
        /// `F(φ)` before the clamp.
        spread_factor: f64,
    },
    /// The background luminance is zero (water without scattering and no lit backdrop), so the
    /// contrast is undefined; detectability then rests on energy alone.
    ContrastUndefined {
        /// Target range \[m\].
        range_m: f64,
    },
    /// The target is still detectable at the far end of the scan: the detection distance is
    /// at least this.
    DetectableAtScanLimit {
        /// The end of the scan \[m\].
        max_range_m: f64,
    },
    /// The multiple-scattering model's cache file of this water's pencil field could not be
    /// used (truncated, corrupt, of another version or another water) and was rebuilt
    /// (docs/multiple-scattering.md §2).
    ScatteringTableRebuilt {
        /// The file.
        path: String,
        /// What was wrong with it.
        reason: String,
    },
    /// The target is not detectable anywhere in the scan.
    NeverDetectable {
        /// Start of the scan \[m\].
        near_range_m: f64,
        /// End of the scan \[m\].
        max_range_m: f64,
    },
    /// An integral of the path luminance stopped at the quadrature's budget (depth or
    /// evaluations, [`crate::quadrature::MAX_RULES`]) before its error estimate met `rel_tol`:
    /// the result is the best estimate reached, less accurate than asked.
    IntegrationBudget {
        /// The relative tolerance asked for.
        rel_tol: f64,
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::SpreadFactorClamped { source, divergence_rad, spread_factor } => write!(
                f,
                "source `{source}`: divergence {divergence_rad:.4} rad is below 0.1354 rad, so Duntley's \
                 F(φ) = {spread_factor:.4} < 0 was clamped at 0 (no beam-spread light; docs/model.md §4)"
            ),
            Warning::ContrastUndefined { range_m } => write!(
                f,
                "at {range_m} m the background luminance is 0 (no scattering, no lit backdrop): \
                 contrast undefined, detectability judged on energy alone"
            ),
            Warning::DetectableAtScanLimit { max_range_m } => write!(
                f,
                "the target is still detectable at the end of the scan ({max_range_m:.3} m): \
                 the detection distance is at least that; raise max_range"
            ),
            Warning::ScatteringTableRebuilt { path, reason } => write!(
                f,
                "the multiple-scattering table {path} could not be used ({reason}) and was rebuilt (docs/multiple-scattering.md §2)"
            ),
            Warning::IntegrationBudget { rel_tol } => write!(
                f,
                "a path-luminance integral stopped at the quadrature's budget ({} rules) before its \
                 error estimate met rel_tol = {rel_tol:e}: the result is less accurate than asked \
                 (docs/model.md §6)",
                crate::quadrature::MAX_RULES
            ),
            Warning::NeverDetectable { near_range_m, max_range_m } => write!(
                f,
                "the target is not detectable anywhere between {near_range_m} m and {max_range_m:.3} m"
            ),
        }
    }
}
