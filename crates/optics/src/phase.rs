//! Phase functions `p(θ)` [1/sr] of the scattering coefficient `β(θ) = b · p(θ)` (docs/model.md §1).
//!
//! Every phase function here is normalised over the sphere, `2π ∫₀^π p(θ) sin θ dθ = 1`,
//! and knows its backscatter fraction `B = 2π ∫_{π/2}^{π} p(θ) sin θ dθ`. Three kinds:
//!
//! - [`Tabulated`]: a measured table, interpolated linearly in `ln p` against the angle in
//!   degrees, continued below its first angle by the power law through its first two points and
//!   held constant beyond its last, then renormalised (the factor is reported). The default of
//!   the project is Petzold's turbid-harbor table ([`Tabulated::petzold`]): T. J. Petzold,
//!   "Volume scattering functions for selected ocean waters", SIO Ref. 72-78 (1972), as
//!   tabulated by C. D. Mobley, *Light and Water* (1994), Table 3.10; shipped in
//!   `data/petzold_1972.tsv` (see `data/README.md`).
//! - [`FournierForand`]: the analytic form of G. R. Fournier and J. L. Forand, normalised as in
//!   C. D. Mobley, L. K. Sundman and E. Boss, "Phase function effects on oceanic light fields",
//!   Appl. Opt. 41, 1035–1050 (2002).
//! - [`HenyeyGreenstein`]: L. G. Henyey and J. L. Greenstein, "Diffuse radiation in the
//!   galaxy", Astrophys. J. 93, 70–83 (1941).
//!
//! [`Phase`] holds any of them, for scenario files and reports.
//!
//! The forward peak of Fournier–Forand and of a table whose power law falls towards 0° is
//! infinite at θ = 0 (integrably so); every `value` is evaluated at no less than
//! [`MIN_ANGLE_RAD`], so θ = 0 (`cos θ = 1`) gives a large finite number, never `inf` or NaN.

use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::OnceLock;

/// The smallest scattering angle a phase function is evaluated at \[rad\]; smaller angles
/// (θ = 0, `cos θ = 1` exactly) are evaluated here.
///
/// Why so small: the evaluated function must keep the normalisation of the exact one. Near 0
/// the cumulative of Fournier–Forand grows like `δ^(−ν)` (a power `μ − 3` of θ), so for a
/// Junge slope near 3 a sizeable share of the scattering lies below any "physical" cut-off:
/// for `n = 1.02, μ = 3.05` half of it is below 1e-8 rad, but only 4e-8 of it below 1e-150
/// rad. 1e-150 rad still keeps every `p` finite (below about 1e300 /sr): `p(cos θ = 1)` is
/// about 1e212 /sr for Fournier–Forand with `n = 1.10, μ = 3.5835` and about 1e199 /sr for
/// Petzold's turbid-harbor table.
pub const MIN_ANGLE_RAD: f64 = 1e-150;

/// A phase function `p(θ)` [1/sr], normalised so that `∫ p dΩ = 2π ∫₀^π p(θ) sin θ dθ = 1`
/// over the sphere (docs/model.md §1).
///
/// θ is the scattering angle, 0 in the forward direction.
pub trait PhaseFunction {
    /// `p` at the scattering angle θ given as `cos θ` (θ = 0 forward) [1/sr].
    ///
    /// `cos_theta` is clamped to `[−1, 1]`; θ below [`MIN_ANGLE_RAD`] is evaluated at it, so
    /// `cos_theta = 1` gives a large finite value. A NaN argument gives NaN.
    fn value(&self, cos_theta: f64) -> f64;

    /// Backscatter fraction `B = 2π ∫_{π/2}^{π} p(θ) sin θ dθ` (dimensionless, in `(0, 1)`).
    fn backscatter_fraction(&self) -> f64;

    /// `p` at the scattering angle `theta_rad` \[rad\] given directly [1/sr].
    ///
    /// Same function as [`value`](PhaseFunction::value), for callers that hold the angle:
    /// an `f64` cosine cannot tell angles below 1.5e-8 rad apart (`1 − 2⁻⁵³` is the largest
    /// cosine below 1), and loses relative precision in θ well above that, which matters where
    /// the forward peak is steep. `theta_rad` is clamped to `[MIN_ANGLE_RAD, π]`.
    ///
    /// The provided implementation calls `value(theta_rad.cos())`; the phase functions of this
    /// module override it with an evaluation that does not go through the cosine.
    fn value_at_angle(&self, theta_rad: f64) -> f64 {
        self.value(theta_rad.cos())
    }
}

/// Why a phase function cannot be built.
///
/// Every variant carries the offending value with its unit; table errors name the point
/// (0-based index into the table), and errors of a parsed text name its line (1-based).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PhaseError {
    /// Henyey–Greenstein asymmetry parameter outside `(−1, 1)`.
    #[error("asymmetry parameter g of Henyey-Greenstein must lie in (-1, 1), got {g} (dimensionless)")]
    AsymmetryOutOfRange {
        /// The `g` given (dimensionless).
        g: f64,
    },
    /// Fournier–Forand refractive index not finite or not above 1.
    #[error(
        "real refractive index n of Fournier-Forand (relative to water) must be finite and > 1, \
         got {n} (dimensionless)"
    )]
    RefractiveIndexOutOfRange {
        /// The `n` given (dimensionless, relative to water).
        n: f64,
    },
    /// Fournier–Forand Junge slope outside `(3, 5)`.
    #[error("junge slope mu of Fournier-Forand must lie in (3, 5), got {junge_slope} (dimensionless)")]
    JungeSlopeOutOfRange {
        /// The `μ` given (dimensionless).
        junge_slope: f64,
    },
    /// A backscatter fraction that no Fournier–Forand function reaches: it must be in `(0, 0.5)`.
    #[error(
        "backscatter fraction of Fournier-Forand must lie in (0, 0.5), \
         got {backscatter_fraction} (dimensionless)"
    )]
    BackscatterFractionOutOfRange {
        /// The `B` given (dimensionless).
        backscatter_fraction: f64,
    },
    /// A Petzold water name that is not known.
    #[error(
        "unknown Petzold water '{name}' \
         (expected clear, coastal, turbid-harbor or average-particle)"
    )]
    UnknownWater {
        /// The name given.
        name: String,
    },
    /// Angle and value lists of different lengths.
    #[error("a phase function table needs one value per angle, got {angles} angles and {values} values")]
    LengthMismatch {
        /// Number of angles given.
        angles: usize,
        /// Number of values given.
        values: usize,
    },
    /// A table of fewer than two points.
    #[error("a phase function table needs at least 2 points, got {points}")]
    TooShort {
        /// Number of points given.
        points: usize,
    },
    /// An angle that is NaN or infinite.
    #[error("table point {index}: angle must be finite, got {angle_deg} deg")]
    NonFiniteAngle {
        /// 0-based index of the point.
        index: usize,
        /// The angle given \[deg\].
        angle_deg: f64,
    },
    /// A first angle at or below 0°: the power law below it needs a positive angle.
    #[error("table point 0: the first angle must be > 0 deg, got {angle_deg} deg")]
    FirstAngleNotPositive {
        /// The angle given \[deg\].
        angle_deg: f64,
    },
    /// An angle beyond 180°.
    #[error("table point {index}: angle must be <= 180 deg, got {angle_deg} deg")]
    AngleAbove180 {
        /// 0-based index of the point.
        index: usize,
        /// The angle given \[deg\].
        angle_deg: f64,
    },
    /// Angles that do not strictly increase.
    #[error(
        "table point {index}: angles must increase strictly, \
         got {angle_deg} deg after {previous_deg} deg"
    )]
    NotIncreasing {
        /// 0-based index of the point.
        index: usize,
        /// The angle given \[deg\].
        angle_deg: f64,
        /// The angle of the point before \[deg\].
        previous_deg: f64,
    },
    /// A value that is not finite and positive (the interpolation works on `ln p`).
    #[error(
        "table point {index} ({angle_deg} deg): value must be finite and > 0, \
         got {value_per_sr} 1/sr"
    )]
    NonPositive {
        /// 0-based index of the point.
        index: usize,
        /// Its angle \[deg\].
        angle_deg: f64,
        /// The value given [1/sr].
        value_per_sr: f64,
    },
    /// The power law through the first two points is not integrable on the sphere.
    #[error(
        "the power law p ~ theta^{exponent} through the first two table points \
         ({first_deg} deg and {second_deg} deg) is not integrable on the sphere \
         (the exponent must be > -2)"
    )]
    NotIntegrable {
        /// Its exponent `m = ln(p₁/p₀) / ln(θ₁/θ₀)` (dimensionless).
        exponent: f64,
        /// First angle \[deg\].
        first_deg: f64,
        /// Second angle \[deg\].
        second_deg: f64,
    },
    /// A field of a text table that is not a number. The message names the line and field,
    /// never their text: a path that names the wrong file must not print its content.
    #[error("line {line}, field {field} is not a number")]
    InvalidNumber {
        /// 1-based line number.
        line: usize,
        /// 1-based field number.
        field: usize,
        /// The text of the field.
        text: String,
    },
    /// A line of a text table without the field asked for.
    #[error("line {line}: field {field} is missing (the line has {found} fields)")]
    MissingField {
        /// 1-based line number.
        line: usize,
        /// 1-based number of the field asked for.
        field: usize,
        /// Number of fields on the line.
        found: usize,
    },
    /// A column asked for by name that the header does not have.
    #[error(
        "no column named '{column}' in the table header (the header has {} columns; \
         give the column's name as the file's first line spells it)",
        .available.len()
    )]
    UnknownColumn {
        /// The name asked for.
        column: String,
        /// The names of the header.
        available: Vec<String>,
    },
    /// A column asked for by name in a table without a header line.
    #[error("column '{column}' was asked for, but the table has no header line naming its columns")]
    NoHeader {
        /// The name asked for.
        column: String,
    },
    /// A table error at a line of a text table.
    #[error("line {line}: {error}")]
    AtLine {
        /// 1-based line number.
        line: usize,
        /// The error of the table point on that line.
        error: Box<PhaseError>,
    },
    /// A table file that cannot be read.
    #[error("cannot read phase function table {}: {message}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error text.
        message: String,
    },
    /// An error in a table file.
    #[error("{}: {error}", .path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// What is wrong in it.
        error: Box<PhaseError>,
    },
}

impl PhaseError {
    /// The parameter refused and its unit (`1`: all are pure numbers), where one is at fault.
    pub fn given(&self) -> Option<(String, &'static str)> {
        match self {
            PhaseError::AsymmetryOutOfRange { g: v }
            | PhaseError::RefractiveIndexOutOfRange { n: v }
            | PhaseError::JungeSlopeOutOfRange { junge_slope: v }
            | PhaseError::BackscatterFractionOutOfRange { backscatter_fraction: v } => {
                Some((v.to_string(), "1"))
            }
            PhaseError::UnknownWater { name } => Some((name.clone(), "1")),
            PhaseError::InFile { error, .. } => error.given(),
            _ => None,
        }
    }

    /// The 0-based table point an error of [`Tabulated::new`] is about, if any.
    fn point_index(&self) -> Option<usize> {
        match self {
            Self::NonFiniteAngle { index, .. }
            | Self::AngleAbove180 { index, .. }
            | Self::NotIncreasing { index, .. }
            | Self::NonPositive { index, .. } => Some(*index),
            Self::FirstAngleNotPositive { .. } => Some(0),
            // The exponent is set by the second point as much as by the first.
            Self::NotIntegrable { .. } => Some(1),
            _ => None,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Henyey–Greenstein

/// Henyey–Greenstein phase function (Henyey & Greenstein 1941):
///
/// `p(θ) = (1 − g²) / (4π (1 + g² − 2g cos θ)^{3/2})` [1/sr],
///
/// with asymmetry parameter `g = ⟨cos θ⟩ ∈ (−1, 1)` (dimensionless; `g > 0` forward).
/// Backscatter fraction `B = (1 − g)/(2g) · [(1 + g)/√(1 + g²) − 1]`, 1/2 at `g = 0`.
///
/// ```
/// use uwllf_optics::phase::{HenyeyGreenstein, PhaseFunction};
/// let hg = HenyeyGreenstein::new(0.924)?;
/// // The printed form (1 − g)/(2g) · [(1 + g)/√(1 + g²) − 1] at g = 0.924: 0.016989.
/// assert!((hg.backscatter_fraction() - 0.016989).abs() < 1e-6);
/// # Ok::<(), uwllf_optics::phase::PhaseError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct HenyeyGreenstein {
    g: f64,
}

impl HenyeyGreenstein {
    /// Henyey–Greenstein with asymmetry parameter `g` (dimensionless), which must lie in
    /// `(−1, 1)`.
    pub fn new(g: f64) -> Result<Self, PhaseError> {
        // The negated form also refuses NaN.
        if !(g > -1.0 && g < 1.0) {
            return Err(PhaseError::AsymmetryOutOfRange { g });
        }
        Ok(Self { g })
    }

    /// The asymmetry parameter `g = ⟨cos θ⟩` (dimensionless).
    pub fn g(&self) -> f64 {
        self.g
    }

    /// `p` given `1 − cos θ = 2 sin²(θ/2)`, the form that keeps the forward peak accurate for
    /// `g → 1` (`1 + g² − 2g cos θ = (1 − g)² + 2g (1 − cos θ)` has no cancellation there).
    fn at_one_minus_cos(&self, one_minus_cos: f64) -> f64 {
        let g = self.g;
        let d = (1.0 - g) * (1.0 - g) + 2.0 * g * one_minus_cos;
        (1.0 - g) * (1.0 + g) / (4.0 * PI * d * d.sqrt())
    }
}

impl PhaseFunction for HenyeyGreenstein {
    fn value(&self, cos_theta: f64) -> f64 {
        self.at_one_minus_cos(1.0 - cos_theta.clamp(-1.0, 1.0))
    }

    fn value_at_angle(&self, theta_rad: f64) -> f64 {
        let s = (0.5 * theta_rad.clamp(0.0, PI)).sin();
        self.at_one_minus_cos(2.0 * s * s)
    }

    /// `B = (1 − g)/(2g) · [(1 + g)/√(1 + g²) − 1]`, computed as the equal
    /// `(1 − g) / (√(1 + g²) (1 + g + √(1 + g²)))`, which has no cancellation at small `|g|`
    /// and gives 1/2 at `g = 0`.
    fn backscatter_fraction(&self) -> f64 {
        let g = self.g;
        let r = (1.0 + g * g).sqrt();
        (1.0 - g) / (r * (1.0 + g + r))
    }
}

// ---------------------------------------------------------------------------------------------
// Fournier–Forand

/// Fournier–Forand phase function [1/sr], in the normalised form of Mobley, Sundman & Boss
/// (2002):
///
/// ```text
/// p(θ) = 1 / (4π (1 − δ)² δ^ν) · { ν(1 − δ) − (1 − δ^ν) + [δ(1 − δ^ν) − ν(1 − δ)] / sin²(θ/2) }
///      + (1 − δ₁₈₀^ν) / (16π (δ₁₈₀ − 1) δ₁₈₀^ν) · (3 cos²θ − 1)
/// ν = (3 − μ)/2,   δ = δ(θ) = 4 / (3 (n − 1)²) · sin²(θ/2),   δ₁₈₀ = δ(π)
/// ```
///
/// `n` is the real refractive index of the particles relative to water and `μ` the slope of
/// their Junge (hyperbolic) size distribution. Backscatter fraction
/// `B = 1 − [1 − δ₉₀^(ν+1) − 0.5 (1 − δ₉₀^ν)] / [(1 − δ₉₀) δ₉₀^ν]`, `δ₉₀ = δ(π/2)`.
/// docs/model.md §1: `n = 1.10, μ = 3.5835` gives `B = 0.0183` (Petzold's average particle).
///
/// ```
/// use uwllf_optics::phase::{FournierForand, PhaseFunction};
/// let ff = FournierForand::new(1.10, 3.5835)?;
/// assert!((ff.backscatter_fraction() - 0.0183).abs() < 5e-5);
/// # Ok::<(), uwllf_optics::phase::PhaseError>(())
/// ```
///
/// Numerics: `δ = 1` at `sin²(θ/2) = 3(n − 1)²/4`, inside `[0, π]` for every `n < 1 + 2/√3 ≈
/// 2.155` (at about 9.9° for `n = 1.10`); the printed form is 0/0 there (a removable
/// singularity) and loses digits near it, so the first term is evaluated in the equal form
/// `[(δ₁₈₀ − 1) f(ε)/ε² − ν/δ] / (4π δ^ν)`, `ε = 1 − δ`, `f = 1 − δ^ν − νε/δ`, with `f/ε²` from
/// its Taylor series in `ε` where `|ε| < 0.1`. The same holds for `δ₁₈₀ = 1` and `δ₉₀ = 1`
/// in the second term and in `B`.
#[derive(Debug, Clone, PartialEq)]
pub struct FournierForand {
    n: f64,
    junge_slope: f64,
    /// ν = (3 − μ)/2, in (−1, 0).
    nu: f64,
    /// δ₁₈₀ = 4 / (3 (n − 1)²).
    delta_180: f64,
    /// The coefficient of (3 cos²θ − 1): (1 − δ₁₈₀^ν) / (16π (δ₁₈₀ − 1) δ₁₈₀^ν) [1/sr].
    legendre_coefficient: f64,
    backscatter_fraction: f64,
}

/// Below this `δ`, `1/δ` would come near overflow; only reached for θ near
/// [`MIN_ANGLE_RAD`] with `n` well above 1.5.
const FF_DELTA_MIN: f64 = 1e-300;

/// Where `|1 − δ|` is below this, `f/ε²` comes from its series (the direct form loses about
/// `−log10 |ε|` digits to cancellation, the series converges like `ε^k`).
const FF_SERIES_EPS: f64 = 0.1;

impl FournierForand {
    /// Fournier–Forand for particles of real refractive index `n` (relative to water,
    /// dimensionless, finite and `> 1`) with a Junge size distribution of slope `junge_slope`
    /// (`μ`, dimensionless, in `(3, 5)`).
    pub fn new(n: f64, junge_slope: f64) -> Result<Self, PhaseError> {
        if !(n.is_finite() && n > 1.0) {
            return Err(PhaseError::RefractiveIndexOutOfRange { n });
        }
        if !(junge_slope > 3.0 && junge_slope < 5.0) {
            return Err(PhaseError::JungeSlopeOutOfRange { junge_slope });
        }
        let nu = 0.5 * (3.0 - junge_slope);
        let delta_180 = 4.0 / (3.0 * (n - 1.0) * (n - 1.0));
        // (1 − A^ν) / ((A − 1) A^ν) → −ν as A → 1; expm1 keeps it accurate near there.
        let ln_a = delta_180.ln();
        let ratio =
            if ln_a == 0.0 { -nu } else { -(nu * ln_a).exp_m1() / (ln_a.exp_m1() * (nu * ln_a).exp()) };
        let legendre_coefficient = ratio / (16.0 * PI);
        // B = 1 − [1 − δ^(ν+1) − (1 − δ^ν)/2] / [(1 − δ) δ^ν] simplifies to
        // (1 − δ^(−ν)) / (2 (1 − δ)) at δ = δ₉₀, whose limit at δ₉₀ = 1 is −ν/2.
        let ln_d90 = (0.5 * delta_180).ln();
        let backscatter_fraction =
            if ln_d90 == 0.0 { -0.5 * nu } else { 0.5 * (-nu * ln_d90).exp_m1() / ln_d90.exp_m1() };
        Ok(Self { n, junge_slope, nu, delta_180, legendre_coefficient, backscatter_fraction })
    }

    /// The Fournier–Forand function of refractive index `n` whose backscatter fraction is `b`
    /// (dimensionless, in `(0, 0.5)`): the Junge slope solves the `B` formula in closed form,
    /// `μ = 3 + 2 ln(1 − 2B(1 − δ₉₀)) / ln δ₉₀` (Mobley et al. 2002 tabulate the same relation).
    pub fn from_backscatter_fraction(n: f64, b: f64) -> Result<Self, PhaseError> {
        if !(n.is_finite() && n > 1.0) {
            return Err(PhaseError::RefractiveIndexOutOfRange { n });
        }
        if !(b > 0.0 && b < 0.5) {
            return Err(PhaseError::BackscatterFractionOutOfRange { backscatter_fraction: b });
        }
        let d90 = 2.0 / (3.0 * (n - 1.0) * (n - 1.0));
        let ln_d90 = d90.ln();
        // −ν = ln(1 − 2B(1 − δ₉₀)) / ln δ₉₀, and 2B at δ₉₀ = 1.
        let minus_nu = if ln_d90 == 0.0 { 2.0 * b } else { (-2.0 * b * (1.0 - d90)).ln_1p() / ln_d90 };
        Self::new(n, 3.0 + 2.0 * minus_nu)
    }

    /// The real refractive index `n` of the particles relative to water (dimensionless).
    pub fn n(&self) -> f64 {
        self.n
    }

    /// The slope `μ` of the Junge size distribution (dimensionless).
    pub fn junge_slope(&self) -> f64 {
        self.junge_slope
    }

    /// `p` from `s² = sin²(θ/2)` and `cos θ`.
    fn evaluate(&self, sin2_half: f64, cos_theta: f64) -> f64 {
        let nu = self.nu;
        let a = self.delta_180;
        let delta = (a * sin2_half).max(FF_DELTA_MIN);
        let eps = 1.0 - delta;
        let ln_delta = delta.ln();
        let delta_nu = (nu * ln_delta).exp();
        let f_over_eps2 = if eps.abs() < FF_SERIES_EPS {
            ff_f_over_eps2_series(nu, eps)
        } else {
            // 1 − δ^ν by expm1: accurate however close δ^ν is to 1.
            (-(nu * ln_delta).exp_m1() - nu * eps / delta) / (eps * eps)
        };
        let first = ((a - 1.0) * f_over_eps2 - nu / delta) / (4.0 * PI * delta_nu);
        first + self.legendre_coefficient * (3.0 * cos_theta * cos_theta - 1.0)
    }
}

/// `f(ε)/ε²` with `f = 1 − (1 − ε)^ν − νε/(1 − ε)`, by its series: with
/// `(1 − ε)^ν = Σ a_k ε^k` (`a₀ = 1`, `a_k = a_{k−1} (k − 1 − ν)/k`) and
/// `νε/(1 − ε) = ν Σ_{k≥1} ε^k`, `f = −Σ_{k≥2} (a_k + ν) ε^k` (the `k = 1` terms cancel).
/// `|a_k + ν| ≤ 2` for `ν ∈ (−1, 0)`, so stopping when `|ε|^k < 1e-18` is safe.
fn ff_f_over_eps2_series(nu: f64, eps: f64) -> f64 {
    let mut a_k = -nu;
    let mut power = 1.0;
    let mut sum = 0.0;
    for k in 2..64 {
        a_k *= (k as f64 - 1.0 - nu) / k as f64;
        sum += (a_k + nu) * power;
        power *= eps;
        if power.abs() < 1e-18 {
            break;
        }
    }
    -sum
}

impl PhaseFunction for FournierForand {
    fn value(&self, cos_theta: f64) -> f64 {
        let c = cos_theta.clamp(-1.0, 1.0);
        // sin²(θ/2) = (1 − cos θ)/2 directly: exact subtraction near the forward peak, no acos.
        let floor = (0.5 * MIN_ANGLE_RAD).sin();
        self.evaluate((0.5 * (1.0 - c)).max(floor * floor), c)
    }

    fn value_at_angle(&self, theta_rad: f64) -> f64 {
        let theta = theta_rad.clamp(MIN_ANGLE_RAD, PI);
        let s = (0.5 * theta).sin();
        self.evaluate(s * s, theta.cos())
    }

    /// `B = 1 − [1 − δ₉₀^(ν+1) − 0.5 (1 − δ₉₀^ν)] / [(1 − δ₉₀) δ₉₀^ν]` (Mobley et al. 2002),
    /// computed in the equal form `(1 − δ₉₀^(−ν)) / (2 (1 − δ₉₀))`.
    fn backscatter_fraction(&self) -> f64 {
        self.backscatter_fraction
    }
}

// ---------------------------------------------------------------------------------------------
// Tabulated

/// The waters of Petzold's (1972) measurements, as tabulated by Mobley (1994), Table 3.10,
/// shipped in `data/petzold_1972.tsv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PetzoldWater {
    /// Clear ocean water (Bahamas; c = 0.151 /m, b = 0.037 /m).
    Clear,
    /// Coastal ocean water (c = 0.398 /m, b = 0.219 /m).
    Coastal,
    /// Turbid harbor water (San Diego harbor; c = 2.190 /m, b = 1.824 /m): the project's default.
    TurbidHarbor,
    /// Mobley's "average particle" phase function, from the three waters.
    AverageParticle,
}

impl PetzoldWater {
    /// Every water, in table order.
    pub const ALL: [PetzoldWater; 4] =
        [Self::Clear, Self::Coastal, Self::TurbidHarbor, Self::AverageParticle];

    /// The name scenario files and the CLI use: `clear`, `coastal`, `turbid-harbor`,
    /// `average-particle`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Clear => "clear",
            Self::Coastal => "coastal",
            Self::TurbidHarbor => "turbid-harbor",
            Self::AverageParticle => "average-particle",
        }
    }

    /// The column of `data/petzold_1972.tsv` holding its phase function [1/sr].
    pub fn column(&self) -> &'static str {
        match self {
            Self::Clear => "pf_clear",
            Self::Coastal => "pf_coastal",
            Self::TurbidHarbor => "pf_turbid",
            Self::AverageParticle => "pf_avg_particle",
        }
    }

    /// Label of its table, e.g. "Petzold turbid harbor".
    fn label(&self) -> &'static str {
        match self {
            Self::Clear => "Petzold clear",
            Self::Coastal => "Petzold coastal",
            Self::TurbidHarbor => "Petzold turbid harbor",
            Self::AverageParticle => "Petzold average particle",
        }
    }
}

impl fmt::Display for PetzoldWater {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PetzoldWater {
    type Err = PhaseError;

    /// Accepts [`name`](PetzoldWater::name)s and `turbid-harbour`, `turbid`, `average`, in any
    /// case, with `_` or a space in place of `-`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let key = s.trim().to_ascii_lowercase().replace(['_', ' '], "-");
        match key.as_str() {
            "clear" => Ok(Self::Clear),
            "coastal" => Ok(Self::Coastal),
            "turbid-harbor" | "turbid-harbour" | "turbid" => Ok(Self::TurbidHarbor),
            "average-particle" | "average" => Ok(Self::AverageParticle),
            _ => Err(PhaseError::UnknownWater { name: s.to_string() }),
        }
    }
}

/// Petzold's table (Mobley 1994, Table 3.10): angle \[deg\], VSFs [1/(m sr)], phase functions
/// [1/sr]; see `data/README.md`.
const PETZOLD_TSV: &str = include_str!("../../../data/petzold_1972.tsv");

/// A phase function from a table of `p` [1/sr] at angles \[deg\] (docs/model.md §1).
///
/// Between table points `ln p` is linear in the angle in degrees; below the first angle `θ₀`
/// the power law through the first two points, `p = p₀ (θ/θ₀)^m`,
/// `m = ln(p₁/p₀) / ln(θ₁/θ₀)` (`m > −2`, else `p` is not integrable on the sphere); beyond
/// the last angle the last value. The result is multiplied by
/// [`normalisation_factor`](Tabulated::normalisation_factor) so that
/// `2π ∫₀^π p sin θ dθ = 1`: the power-law piece is integrated exactly (series of `sin θ`),
/// each table segment by 16-point Gauss–Legendre (on pieces short enough for 1e-15), the
/// constant tail exactly.
///
/// ```
/// use uwllf_optics::phase::{PetzoldWater, PhaseFunction, Tabulated};
/// let turbid = Tabulated::petzold(PetzoldWater::TurbidHarbor);
/// assert!((turbid.normalisation_factor() - 1.0).abs() < 0.05);
/// assert!((turbid.backscatter_fraction() - 0.02).abs() < 0.002);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Tabulated {
    label: String,
    angles_deg: Vec<f64>,
    values_per_sr: Vec<f64>,
    /// ln of the normalised values, `ln(factor · p_i)`.
    ln_values: Vec<f64>,
    /// Slope of `ln p` on segment `i` (from point `i` to `i + 1`) [1/deg].
    slopes_per_deg: Vec<f64>,
    /// Exponent `m` of the power law below the first angle (dimensionless).
    exponent: f64,
    normalisation_factor: f64,
    backscatter_fraction: f64,
}

/// The largest phase-function table file [`Tabulated::from_file`] reads: 64 MiB, far above any
/// measured table (Petzold's is 3 KiB).
pub const MAX_TABLE_BYTES: u64 = 64 << 20;

impl Tabulated {
    /// A table of `values_per_sr` [1/sr] at `angles_deg` \[deg\], named `label` (for reports).
    ///
    /// Needs at least 2 points; angles finite, strictly increasing, the first `> 0`, the last
    /// `<= 180`; values finite and `> 0`; the power law through the first two points
    /// integrable (`m > −2`). The values need not be normalised (a VSF [1/(m sr)] will do):
    /// they are renormalised, and the factor is reported.
    pub fn new(
        label: impl Into<String>,
        angles_deg: Vec<f64>,
        values_per_sr: Vec<f64>,
    ) -> Result<Self, PhaseError> {
        if angles_deg.len() != values_per_sr.len() {
            return Err(PhaseError::LengthMismatch { angles: angles_deg.len(), values: values_per_sr.len() });
        }
        if angles_deg.len() < 2 {
            return Err(PhaseError::TooShort { points: angles_deg.len() });
        }
        for (index, (&angle_deg, &value_per_sr)) in angles_deg.iter().zip(&values_per_sr).enumerate() {
            if !angle_deg.is_finite() {
                return Err(PhaseError::NonFiniteAngle { index, angle_deg });
            }
            if index == 0 && angle_deg <= 0.0 {
                return Err(PhaseError::FirstAngleNotPositive { angle_deg });
            }
            if angle_deg > 180.0 {
                return Err(PhaseError::AngleAbove180 { index, angle_deg });
            }
            if index > 0 && angle_deg <= angles_deg[index - 1] {
                return Err(PhaseError::NotIncreasing {
                    index,
                    angle_deg,
                    previous_deg: angles_deg[index - 1],
                });
            }
            if !(value_per_sr.is_finite() && value_per_sr > 0.0) {
                return Err(PhaseError::NonPositive { index, angle_deg, value_per_sr });
            }
        }
        let ln_values: Vec<f64> = values_per_sr.iter().map(|p| p.ln()).collect();
        let slopes_per_deg: Vec<f64> = (0..angles_deg.len() - 1)
            .map(|i| (ln_values[i + 1] - ln_values[i]) / (angles_deg[i + 1] - angles_deg[i]))
            .collect();
        let exponent = (ln_values[1] - ln_values[0]) / (angles_deg[1] / angles_deg[0]).ln();
        if exponent.is_nan() || exponent <= -2.0 {
            return Err(PhaseError::NotIntegrable {
                exponent,
                first_deg: angles_deg[0],
                second_deg: angles_deg[1],
            });
        }
        let mut table = Self {
            label: label.into(),
            angles_deg,
            values_per_sr,
            ln_values,
            slopes_per_deg,
            exponent,
            normalisation_factor: 1.0,
            backscatter_fraction: 0.0,
        };
        // Integrals of the raw interpolant (ln_values still unscaled).
        let total = 2.0 * PI * table.integral_sin(0.0, PI);
        let backward = 2.0 * PI * table.integral_sin(FRAC_PI_2, PI);
        let factor = 1.0 / total;
        let ln_factor = factor.ln();
        for v in &mut table.ln_values {
            *v += ln_factor;
        }
        table.normalisation_factor = factor;
        table.backscatter_fraction = backward * factor;
        Ok(table)
    }

    /// One of Petzold's phase functions, from the shipped `data/petzold_1972.tsv`
    /// (Petzold 1972; Mobley 1994, Table 3.10), labelled e.g. "Petzold turbid harbor".
    pub fn petzold(water: PetzoldWater) -> Tabulated {
        Self::parse(water.label(), PETZOLD_TSV, Some(water.column()))
            .expect("the shipped Petzold table is valid (checked by the tests)")
    }

    /// A table read from `text`, named `label`.
    ///
    /// Lines that are blank or start with `#` are skipped. The first other line is a header
    /// naming the columns if its first field is not a number. Fields are separated by commas
    /// if the line has any, else by tabs if it has any, else by runs of whitespace. The first
    /// column is the angle \[deg\]; the value column [1/sr] is the one the header names
    /// `column`, or the second without `column`. Errors name the 1-based line and field.
    pub fn parse(label: impl Into<String>, text: &str, column: Option<&str>) -> Result<Self, PhaseError> {
        let mut header: Option<Vec<String>> = None;
        let mut value_field: Option<usize> = None;
        let mut angles_deg = Vec::new();
        let mut values_per_sr = Vec::new();
        let mut lines = Vec::new();
        // A byte-order mark would hide a numeric first field and pass the line off as a header.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let trimmed = raw.trim();
            if trimmed.is_empty() || trimmed.starts_with('#') {
                continue;
            }
            let fields = split_fields(trimmed);
            if lines.is_empty() && header.is_none() && fields[0].parse::<f64>().is_err() {
                header = Some(fields.iter().map(|f| f.to_string()).collect());
                continue;
            }
            let field = match value_field {
                Some(field) => field,
                None => *value_field.insert(value_column(header.as_deref(), column)?),
            };
            let number = |index: usize| -> Result<f64, PhaseError> {
                let text = fields.get(index).ok_or(PhaseError::MissingField {
                    line,
                    field: index + 1,
                    found: fields.len(),
                })?;
                text.parse::<f64>().map_err(|_| PhaseError::InvalidNumber {
                    line,
                    field: index + 1,
                    text: text.to_string(),
                })
            };
            angles_deg.push(number(0)?);
            values_per_sr.push(number(field)?);
            lines.push(line);
        }
        if value_field.is_none() {
            // No data: still report a column that is not there before "too short".
            value_column(header.as_deref(), column)?;
        }
        Self::new(label, angles_deg, values_per_sr).map_err(|error| match error.point_index() {
            Some(index) => PhaseError::AtLine { line: lines[index], error: Box::new(error) },
            None => error,
        })
    }

    /// A table read from the file at `path` (format of [`parse`](Tabulated::parse)), labelled
    /// with the file name. Only a regular file of at most [`MAX_TABLE_BYTES`] is read: a device
    /// or a FIFO is refused before it is opened, so the read can neither block nor run on.
    pub fn from_file(path: &Path, column: Option<&str>) -> Result<Self, PhaseError> {
        let io = |message: String| PhaseError::Io { path: path.to_path_buf(), message };
        let regular = |m: &std::fs::Metadata| {
            if m.is_file() {
                Ok(())
            } else {
                Err(io("not a regular file (a device, FIFO, socket or directory)".into()))
            }
        };
        regular(&std::fs::metadata(path).map_err(|e| io(e.to_string()))?)?;
        let file = std::fs::File::open(path).map_err(|e| io(e.to_string()))?;
        let meta = file.metadata().map_err(|e| io(e.to_string()))?;
        regular(&meta)?;
        if meta.len() > MAX_TABLE_BYTES {
            return Err(io(format!(
                "the file holds {} bytes, more than the limit of {MAX_TABLE_BYTES}",
                meta.len()
            )));
        }
        let mut text = String::new();
        std::io::Read::read_to_string(&mut std::io::Read::take(file, MAX_TABLE_BYTES), &mut text)
            .map_err(|e| io(e.to_string()))?;
        let label =
            path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        Self::parse(label, &text, column)
            .map_err(|error| PhaseError::InFile { path: path.to_path_buf(), error: Box::new(error) })
    }

    /// The name of the table (for reports).
    pub fn label(&self) -> &str {
        &self.label
    }

    /// The table's angles \[deg\].
    pub fn angles_deg(&self) -> &[f64] {
        &self.angles_deg
    }

    /// The table's values as given, before normalisation [1/sr, or the table's own unit].
    pub fn values_per_sr(&self) -> &[f64] {
        &self.values_per_sr
    }

    /// The factor the table's values were multiplied by to integrate to 1 over the sphere
    /// (dimensionless); the raw table's integral `2π ∫ p sin θ dθ` is its inverse.
    pub fn normalisation_factor(&self) -> f64 {
        self.normalisation_factor
    }

    /// The exponent `m` of the power law below the first angle, `p ∝ θ^m` (dimensionless).
    pub fn power_law_exponent(&self) -> f64 {
        self.exponent
    }

    /// The interpolant (scaled by whatever `ln_values` holds) at `theta_deg` \[deg\], which the
    /// callers keep in `[MIN_ANGLE_RAD in deg, 180]`. Binary search, no allocation.
    fn at_deg(&self, theta_deg: f64) -> f64 {
        let angles = &self.angles_deg;
        let j = angles.partition_point(|&a| a <= theta_deg);
        if j == 0 {
            (self.ln_values[0] + self.exponent * (theta_deg / angles[0]).ln()).exp()
        } else if j == angles.len() {
            self.ln_values[j - 1].exp()
        } else {
            let i = j - 1;
            (self.ln_values[i] + self.slopes_per_deg[i] * (theta_deg - angles[i])).exp()
        }
    }

    /// `∫_a^b p(θ) sin θ dθ` of the interpolant as it stands, `0 <= a <= b <= π` \[rad\].
    fn integral_sin(&self, a: f64, b: f64) -> f64 {
        let angles = &self.angles_deg;
        let mut sum = 0.0;

        // Power law on [0, θ₀]: exact.
        let theta0 = angles[0].to_radians();
        let (lo, hi) = (a, b.min(theta0));
        if hi > lo {
            let p0 = self.ln_values[0].exp();
            let s = |x: f64| power_law_integral(p0, theta0, self.exponent, x);
            sum += s(hi) - if lo > 0.0 { s(lo) } else { 0.0 };
        }

        // Segments: exp(linear) · sin θ, smooth: Gauss–Legendre on short enough pieces.
        for i in 0..angles.len() - 1 {
            let (ta, tb) = (angles[i].to_radians(), angles[i + 1].to_radians());
            let (lo, hi) = (a.max(ta), b.min(tb));
            if hi <= lo {
                continue;
            }
            let (ln0, slope, deg0) = (self.ln_values[i], self.slopes_per_deg[i], angles[i]);
            let f = |t: f64| (ln0 + slope * (t.to_degrees() - deg0)).exp() * t.sin();
            // 16-point Gauss–Legendre is exact to rounding for exp(c x) with |c| <= 1/2 on
            // [−1, 1] and for sin over 0.25 rad; split longer or steeper pieces.
            let width_deg = (hi - lo).to_degrees();
            let pieces = ((hi - lo) / 0.25).max((slope * width_deg).abs()).ceil().max(1.0) as usize;
            let step = (hi - lo) / pieces as f64;
            for k in 0..pieces {
                let x0 = lo + k as f64 * step;
                let x1 = if k + 1 == pieces { hi } else { x0 + step };
                sum += gauss_legendre(&f, x0, x1);
            }
        }

        // Constant tail on [θ_last, π]: p_last (cos lo − cos hi), written without cancellation.
        let last = angles[angles.len() - 1].to_radians();
        let (lo, hi) = (a.max(last), b);
        if hi > lo {
            let p_last = self.ln_values[angles.len() - 1].exp();
            sum += p_last * 2.0 * (0.5 * (lo + hi)).sin() * (0.5 * (hi - lo)).sin();
        }
        sum
    }
}

/// `∫₀^x p₀ (θ/θ₀)^m sin θ dθ` for `m > −2`, `0 < x <= π`, by the series of `sin θ`:
/// `p₀ x² (x/θ₀)^m Σ_k (−1)^k x^{2k} / ((2k + 1)! (m + 2k + 2))`. At `x = π` the terms fall
/// below 1e-19 by `k = 15`; they alternate, so the sum loses at most a digit.
fn power_law_integral(p0: f64, theta0: f64, m: f64, x: f64) -> f64 {
    let x2 = x * x;
    let mut term = 1.0; // (−1)^k x^{2k} / (2k + 1)!
    let mut sum = 0.0;
    for k in 0..40 {
        let kf = k as f64;
        sum += term / (m + 2.0 * kf + 2.0);
        term *= -x2 / ((2.0 * kf + 2.0) * (2.0 * kf + 3.0));
        if term.abs() < 1e-18 * sum.abs() {
            break;
        }
    }
    p0 * x2 * (m * (x / theta0).ln()).exp() * sum
}

/// Number of Gauss–Legendre points.
const GL_POINTS: usize = 16;

/// 16-point Gauss–Legendre nodes and weights on [−1, 1], by Newton's method on `P₁₆`
/// (computed once; accurate to rounding).
fn gauss_legendre_nodes() -> &'static [(f64, f64); GL_POINTS] {
    static NODES: OnceLock<[(f64, f64); GL_POINTS]> = OnceLock::new();
    NODES.get_or_init(|| {
        let n = GL_POINTS;
        // P_n(x) and P_n'(x) by the three-term recurrence.
        let legendre = |x: f64| {
            let (mut p_prev, mut p) = (1.0, x);
            for k in 2..=n {
                let kf = k as f64;
                let next = ((2.0 * kf - 1.0) * x * p - (kf - 1.0) * p_prev) / kf;
                p_prev = p;
                p = next;
            }
            let dp = n as f64 * (x * p - p_prev) / (x * x - 1.0);
            (p, dp)
        };
        let mut nodes = [(0.0, 0.0); GL_POINTS];
        for i in 0..n.div_ceil(2) {
            // Tricomi's first guess, then Newton.
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            for _ in 0..100 {
                let (p, dp) = legendre(x);
                let dx = p / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let (_, dp) = legendre(x);
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            nodes[i] = (x, w);
            nodes[n - 1 - i] = (-x, w);
        }
        nodes
    })
}

/// `∫_a^b f` by 16-point Gauss–Legendre.
fn gauss_legendre(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    half * gauss_legendre_nodes().iter().map(|&(x, w)| w * f(mid + half * x)).sum::<f64>()
}

/// The fields of a table line: comma-separated if it has a comma, else tab-separated if it
/// has a tab (so an empty field stays a field), else whitespace-separated.
fn split_fields(line: &str) -> Vec<&str> {
    if line.contains(',') {
        line.split(',').map(str::trim).collect()
    } else if line.contains('\t') {
        line.split('\t').map(str::trim).collect()
    } else {
        line.split_whitespace().collect()
    }
}

/// The 0-based field holding the values: the header's `column`, or the second field.
fn value_column(header: Option<&[String]>, column: Option<&str>) -> Result<usize, PhaseError> {
    let Some(name) = column else { return Ok(1) };
    let Some(header) = header else {
        return Err(PhaseError::NoHeader { column: name.to_string() });
    };
    header
        .iter()
        .position(|h| h.eq_ignore_ascii_case(name.trim()))
        .ok_or_else(|| PhaseError::UnknownColumn { column: name.to_string(), available: header.to_vec() })
}

impl PhaseFunction for Tabulated {
    fn value(&self, cos_theta: f64) -> f64 {
        let theta_deg = cos_theta.clamp(-1.0, 1.0).acos().to_degrees();
        self.at_deg(theta_deg.max(MIN_ANGLE_RAD.to_degrees()))
    }

    fn value_at_angle(&self, theta_rad: f64) -> f64 {
        self.at_deg(theta_rad.clamp(MIN_ANGLE_RAD, PI).to_degrees())
    }

    /// `2π ∫_{π/2}^{π} p sin θ dθ` of the normalised interpolant, integrated at construction
    /// (split at 90° wherever that falls).
    fn backscatter_fraction(&self) -> f64 {
        self.backscatter_fraction
    }
}

// ---------------------------------------------------------------------------------------------
// Any of them

/// Any phase function of this module (what a scenario names).
///
/// The default is Petzold's turbid-harbor table (docs/model.md §1).
#[derive(Debug, Clone, PartialEq)]
pub enum Phase {
    /// Henyey–Greenstein.
    HenyeyGreenstein(HenyeyGreenstein),
    /// Fournier–Forand.
    FournierForand(FournierForand),
    /// A table (Petzold's or a user's).
    Tabulated(Tabulated),
}

impl Phase {
    /// A one-line description for reports, e.g. "Petzold turbid harbor (tabulated)",
    /// "Henyey-Greenstein g = 0.924", "Fournier-Forand n = 1.1, mu = 3.5835".
    pub fn describe(&self) -> String {
        match self {
            Self::HenyeyGreenstein(hg) => format!("Henyey-Greenstein g = {}", hg.g()),
            Self::FournierForand(ff) => {
                format!("Fournier-Forand n = {}, mu = {}", ff.n(), ff.junge_slope())
            }
            Self::Tabulated(t) => format!("{} (tabulated)", t.label()),
        }
    }
}

impl Default for Phase {
    /// Petzold's turbid-harbor phase function, the default of docs/model.md §1.
    fn default() -> Self {
        Self::Tabulated(Tabulated::petzold(PetzoldWater::TurbidHarbor))
    }
}

impl From<HenyeyGreenstein> for Phase {
    fn from(p: HenyeyGreenstein) -> Self {
        Self::HenyeyGreenstein(p)
    }
}

impl From<FournierForand> for Phase {
    fn from(p: FournierForand) -> Self {
        Self::FournierForand(p)
    }
}

impl From<Tabulated> for Phase {
    fn from(p: Tabulated) -> Self {
        Self::Tabulated(p)
    }
}

impl PhaseFunction for Phase {
    fn value(&self, cos_theta: f64) -> f64 {
        match self {
            Self::HenyeyGreenstein(p) => p.value(cos_theta),
            Self::FournierForand(p) => p.value(cos_theta),
            Self::Tabulated(p) => p.value(cos_theta),
        }
    }

    fn backscatter_fraction(&self) -> f64 {
        match self {
            Self::HenyeyGreenstein(p) => p.backscatter_fraction(),
            Self::FournierForand(p) => p.backscatter_fraction(),
            Self::Tabulated(p) => p.backscatter_fraction(),
        }
    }

    fn value_at_angle(&self, theta_rad: f64) -> f64 {
        match self {
            Self::HenyeyGreenstein(p) => p.value_at_angle(theta_rad),
            Self::FournierForand(p) => p.value_at_angle(theta_rad),
            Self::Tabulated(p) => p.value_at_angle(theta_rad),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Brute-force `2π ∫_a^b f(θ) sin θ dθ`: the midpoint rule with `n` cells in `u = θ^q`.
    ///
    /// Independent of the integration in the code (no Gauss–Legendre, no series, no table
    /// pieces). Near 0 a phase function behaves like `θ^m`; with `q` at or below `(m + 2)/2`
    /// the integrand in `u` is smooth down to `u = 0`, so the forward peak is resolved however
    /// steep it is (`dθ = θ/(q u) du`).
    fn sphere_integral(f: impl Fn(f64) -> f64, q: f64, a: f64, b: f64, n: usize) -> f64 {
        let (ua, ub) = (a.powf(q), b.powf(q));
        let h = (ub - ua) / n as f64;
        let mut sum = 0.0;
        for i in 0..n {
            let u = ua + (i as f64 + 0.5) * h;
            let theta = u.powf(1.0 / q);
            sum += f(theta) * theta.sin() * theta / (q * u);
        }
        2.0 * PI * h * sum
    }

    const CELLS: usize = 200_000;

    fn assert_close(what: &str, got: f64, expected: f64, tol: f64) {
        assert!(
            (got - expected).abs() <= tol,
            "{what}: got {got}, expected {expected} (|diff| = {:e} > {tol:e})",
            (got - expected).abs()
        );
    }

    // --- numerical building blocks -----------------------------------------------------------

    #[test]
    fn gauss_legendre_is_exact_for_degree_31() {
        let weights: f64 = gauss_legendre_nodes().iter().map(|&(_, w)| w).sum();
        assert_close("sum of weights", weights, 2.0, 1e-14);
        // ∫_{−1}^{1} x^30 dx = 2/31 and ∫_0^1 x^31 dx = 1/32: exact for 16 points.
        assert_close("x^30", gauss_legendre(&|x: f64| x.powi(30), -1.0, 1.0), 2.0 / 31.0, 1e-15);
        assert_close("x^31", gauss_legendre(&|x: f64| x.powi(31), 0.0, 1.0), 1.0 / 32.0, 1e-15);
    }

    #[test]
    fn power_law_integral_matches_closed_forms() {
        // m = 0: ∫_0^x sin θ dθ = 1 − cos x.  m = 1 (θ₀ = 1): ∫_0^x θ sin θ dθ = sin x − x cos x.
        for x in [1e-3, 0.5, 2.0, PI] {
            assert_close("m = 0", power_law_integral(2.0, 0.3, 0.0, x), 2.0 * (1.0 - x.cos()), 1e-14);
            assert_close("m = 1", power_law_integral(1.0, 1.0, 1.0, x), x.sin() - x * x.cos(), 1e-14);
        }
        // m = −1 (θ₀ = 1): ∫_0^x sin θ / θ dθ = Si(x); Si(π) = 1.851937051982466 (A&S Table 5.1).
        assert_close("Si(pi)", power_law_integral(1.0, 1.0, -1.0, PI), 1.851_937_051_982_466, 1e-14);
    }

    // --- Henyey–Greenstein -------------------------------------------------------------------

    #[test]
    fn hg_is_normalised_and_its_mean_cosine_is_g() {
        for g in [-0.9, -0.5, 0.0, 0.3, 0.9, 0.99] {
            let hg = HenyeyGreenstein::new(g).unwrap();
            let total = sphere_integral(|t| hg.value_at_angle(t), 0.5, 0.0, PI, CELLS);
            assert_close(&format!("HG g = {g}: integral"), total, 1.0, 1e-6);
            let mean_cos = sphere_integral(|t| hg.value_at_angle(t) * t.cos(), 0.5, 0.0, PI, CELLS);
            assert_close(&format!("HG g = {g}: mean cosine"), mean_cos, g, 1e-6);
        }
    }

    #[test]
    fn hg_backscatter_fraction() {
        for g in [-0.5, 0.0, 0.5, 0.9] {
            let hg = HenyeyGreenstein::new(g).unwrap();
            let brute = sphere_integral(|t| hg.value_at_angle(t), 1.0, FRAC_PI_2, PI, CELLS);
            assert_close(&format!("HG g = {g}: B"), hg.backscatter_fraction(), brute, 1e-9);
        }
        // The printed form (1 − g)/(2g) · [(1 + g)/√(1 + g²) − 1], safe at g = 0.5.
        let g: f64 = 0.5;
        let printed = (1.0 - g) / (2.0 * g) * ((1.0 + g) / (1.0 + g * g).sqrt() - 1.0);
        assert_close(
            "HG printed B",
            HenyeyGreenstein::new(g).unwrap().backscatter_fraction(),
            printed,
            1e-15,
        );
        // Small g: p ≈ (1 + 3g cos θ)/(4π) to first order, so B ≈ 1/2 − 3g/4 (error O(g²)).
        let small = HenyeyGreenstein::new(1e-7).unwrap().backscatter_fraction();
        assert_close("HG B at g = 1e-7", small, 0.5 - 0.75e-7, 1e-13);
        assert_eq!(HenyeyGreenstein::new(0.0).unwrap().backscatter_fraction(), 0.5);
    }

    #[test]
    fn hg_values() {
        let hg = HenyeyGreenstein::new(0.8).unwrap();
        // p(0) = (1 + g) / (4π (1 − g)²), p(π) = (1 − g) / (4π (1 + g)²) from the formula.
        assert_close("HG forward", hg.value(1.0), 1.8 / (4.0 * PI * 0.04), 1e-12);
        assert_close("HG backward", hg.value(-1.0), 0.2 / (4.0 * PI * 3.24), 1e-15);
        for t in [1e-3f64, 0.3, 1.0, 2.5] {
            assert_close(
                "HG value vs value_at_angle",
                hg.value(t.cos()),
                hg.value_at_angle(t),
                1e-12 * hg.value_at_angle(t),
            );
        }
        // Isotropic at g = 0.
        assert_close("HG isotropic", HenyeyGreenstein::new(0.0).unwrap().value(0.3), 1.0 / (4.0 * PI), 1e-16);
        for g in [-1.0, 1.0, f64::NAN, 2.0] {
            assert!(matches!(HenyeyGreenstein::new(g), Err(PhaseError::AsymmetryOutOfRange { .. })));
        }
    }

    // --- Fournier–Forand ---------------------------------------------------------------------

    /// Fournier & Jonasz (1999), cumulative of the normalised FF over [0, θ]:
    /// `F(θ) = [1 − δ^(ν+1) − (1 − δ^ν) sin²(θ/2)] / ((1 − δ) δ^ν)
    ///        + (1 − δ₁₈₀^ν) / (8 (δ₁₈₀ − 1) δ₁₈₀^ν) · cos θ sin²θ`, written out from the paper,
    /// not from the code (valid away from δ = 1).
    fn ff_cumulative(n: f64, mu: f64, theta: f64) -> f64 {
        let nu = (3.0 - mu) / 2.0;
        let s2 = (theta / 2.0).sin().powi(2);
        let d = 4.0 / (3.0 * (n - 1.0).powi(2)) * s2;
        let d180 = 4.0 / (3.0 * (n - 1.0).powi(2));
        (1.0 - d.powf(nu + 1.0) - (1.0 - d.powf(nu)) * s2) / ((1.0 - d) * d.powf(nu))
            + (1.0 - d180.powf(nu)) / (8.0 * (d180 - 1.0) * d180.powf(nu)) * theta.cos() * theta.sin().powi(2)
    }

    #[test]
    fn ff_spec_case_backscatter_fraction() {
        // docs/model.md §1 and Mobley et al. (2002): n = 1.10, μ = 3.5835 give B = 0.0183 (4 digits).
        let ff = FournierForand::new(1.10, 3.5835).unwrap();
        assert!((ff.backscatter_fraction() - 0.0183).abs() < 5e-5, "B = {}", ff.backscatter_fraction());
        let brute = sphere_integral(|t| ff.value_at_angle(t), 1.0, FRAC_PI_2, PI, CELLS);
        assert_close("FF B brute force", ff.backscatter_fraction(), brute, 1e-10);
        // The printed form 1 − [1 − δ₉₀^(ν+1) − 0.5 (1 − δ₉₀^ν)] / [(1 − δ₉₀) δ₉₀^ν].
        let (nu, d90) = ((3.0 - 3.5835) / 2.0, 2.0 / (3.0 * 0.1f64.powi(2)));
        let printed =
            1.0 - (1.0 - d90.powf(nu + 1.0) - 0.5 * (1.0 - d90.powf(nu))) / ((1.0 - d90) * d90.powf(nu));
        assert_close("FF printed B", ff.backscatter_fraction(), printed, 1e-14);
    }

    #[test]
    fn ff_is_normalised_and_matches_the_published_cumulative() {
        for (n, mu) in [(1.10, 3.5835), (1.02, 3.2), (1.05, 4.0), (1.2, 4.5), (1.15, 3.05), (1.5, 3.8)] {
            let ff = FournierForand::new(n, mu).unwrap();
            let q = (mu - 3.0) / 2.0;
            let total = sphere_integral(|t| ff.value_at_angle(t), q, 0.0, PI, CELLS);
            assert_close(&format!("FF ({n}, {mu}) integral"), total, 1.0, 1e-6);
            let brute_b = sphere_integral(|t| ff.value_at_angle(t), 1.0, FRAC_PI_2, PI, CELLS);
            assert_close(&format!("FF ({n}, {mu}) B"), ff.backscatter_fraction(), brute_b, 1e-9);
            for deg in [0.1f64, 1.0, 30.0, 90.0, 150.0] {
                let theta = deg.to_radians();
                let brute = sphere_integral(|t| ff.value_at_angle(t), q, 0.0, theta, CELLS);
                assert_close(
                    &format!("FF ({n}, {mu}) cumulative at {deg} deg"),
                    brute,
                    ff_cumulative(n, mu, theta),
                    1e-6,
                );
            }
        }
    }

    #[test]
    fn ff_is_smooth_where_delta_is_one() {
        let (n, mu) = (1.10, 3.5835);
        let ff = FournierForand::new(n, mu).unwrap();
        let nu = (3.0 - mu) / 2.0;
        let a = 4.0 / (3.0 * (n - 1.0).powi(2));
        // δ = 1 at sin²(θ/2) = 1/δ₁₈₀ (9.93° here).
        let theta_c = 2.0 * (1.0 / a).sqrt().asin();
        // Limit of the first term at δ = 1, by expanding the printed brace to O(ε²) by hand:
        // brace → −ε² [(δ₁₈₀ − 1) ν(ν + 1)/2 + ν], so p₁ → −[(δ₁₈₀ − 1) ν(ν + 1)/2 + ν] / (4π).
        let first = -((a - 1.0) * nu * (nu + 1.0) / 2.0 + nu) / (4.0 * PI);
        let c = theta_c.cos();
        let second = (1.0 - a.powf(nu)) / (16.0 * PI * (a - 1.0) * a.powf(nu)) * (3.0 * c * c - 1.0);
        assert_close("FF at delta = 1", ff.value_at_angle(theta_c), first + second, 1e-12);
        // Either side of the switch between series and direct form (|1 − δ| = 0.1) the printed
        // formula, evaluated as printed, is accurate to about 1e-13: they must agree.
        let printed = |theta: f64| {
            let s2 = (theta / 2.0).sin().powi(2);
            let d = a * s2;
            let dn = d.powf(nu);
            (nu * (1.0 - d) - (1.0 - dn) + (d * (1.0 - dn) - nu * (1.0 - d)) / s2)
                / (4.0 * PI * (1.0 - d).powi(2) * dn)
                + (1.0 - a.powf(nu)) / (16.0 * PI * (a - 1.0) * a.powf(nu))
                    * (3.0 * theta.cos().powi(2) - 1.0)
        };
        for delta in [0.5, 0.85, 0.899_999, 0.900_001, 0.95, 1.05, 1.099_999, 1.100_001, 1.3, 30.0] {
            let theta = 2.0 * (delta / a).sqrt().asin();
            let p = ff.value_at_angle(theta);
            assert_close(&format!("FF at delta = {delta}"), p, printed(theta), 1e-11 * p);
        }
        // And the series alone against the direct f/ε² at |ε| = 0.09.
        for eps in [-0.09, 0.09] {
            let d: f64 = 1.0 - eps;
            let direct = (1.0 - d.powf(nu) - nu * eps / d) / (eps * eps);
            assert_close("f/eps^2", ff_f_over_eps2_series(nu, eps), direct, 1e-13);
        }
    }

    #[test]
    fn ff_removable_singularities_of_the_constants() {
        // δ₉₀ = 1 at n = 1 + √(2/3): B → −ν/2 (limit of (1 − δ^(−ν)) / (2 (1 − δ))).
        let n90 = 1.0 + (2.0f64 / 3.0).sqrt();
        let ff = FournierForand::new(n90, 3.5).unwrap();
        assert_close("B at delta90 = 1", ff.backscatter_fraction(), 0.125, 1e-12);
        let brute = sphere_integral(|t| ff.value_at_angle(t), 1.0, FRAC_PI_2, PI, CELLS);
        assert_close("B at delta90 = 1, brute", ff.backscatter_fraction(), brute, 1e-9);
        // δ₁₈₀ = 1 at n = 1 + 2/√3: normalisation still holds (checked by brute force).
        let ff = FournierForand::new(1.0 + 2.0 / 3.0f64.sqrt(), 3.5).unwrap();
        let total = sphere_integral(|t| ff.value_at_angle(t), 0.25, 0.0, PI, CELLS);
        assert_close("integral at delta180 = 1", total, 1.0, 1e-6);
    }

    #[test]
    fn ff_forward_value_is_finite() {
        let ff = FournierForand::new(1.10, 3.5835).unwrap();
        let p0 = ff.value(1.0);
        assert!(p0.is_finite() && p0 > 1e200, "p(cos = 1) = {p0}");
        assert_eq!(p0, ff.value_at_angle(0.0));
        assert!(p0 > ff.value((1e-6f64).cos()));
        for t in [1e-3f64, 0.1, 1.0, 2.0, PI] {
            let p = ff.value_at_angle(t);
            assert_close("FF value vs value_at_angle", ff.value(t.cos()), p, 1e-9 * p);
        }
    }

    #[test]
    fn ff_from_backscatter_fraction() {
        // Mobley et al. (2002): B = 0.0183 with n = 1.10 is μ = 3.5835 (to the 4 digits of B).
        let ff = FournierForand::from_backscatter_fraction(1.10, 0.0183).unwrap();
        assert!((ff.junge_slope() - 3.5835).abs() < 2e-3, "mu = {}", ff.junge_slope());
        for (n, b) in [(1.05, 0.01), (1.2, 0.3), (1.0 + (2.0f64 / 3.0).sqrt(), 0.1), (3.0, 0.2)] {
            let ff = FournierForand::from_backscatter_fraction(n, b).unwrap();
            assert_close("round trip B", ff.backscatter_fraction(), b, 1e-12);
            assert_eq!(ff.n(), n);
        }
        assert!(matches!(
            FournierForand::from_backscatter_fraction(1.1, 0.5),
            Err(PhaseError::BackscatterFractionOutOfRange { .. })
        ));
    }

    #[test]
    fn ff_rejects_bad_parameters() {
        for n in [1.0, 0.9, f64::NAN, f64::INFINITY] {
            assert!(matches!(FournierForand::new(n, 3.5), Err(PhaseError::RefractiveIndexOutOfRange { .. })));
        }
        for mu in [3.0, 5.0, 2.0, f64::NAN] {
            assert!(matches!(FournierForand::new(1.1, mu), Err(PhaseError::JungeSlopeOutOfRange { .. })));
        }
    }

    // --- Tabulated: Petzold ------------------------------------------------------------------

    /// `m = ln(p₁/p₀) / ln(θ₁/θ₀)` from the raw table, for the brute-force substitution.
    fn table_exponent(t: &Tabulated) -> f64 {
        let (a, v) = (t.angles_deg(), t.values_per_sr());
        (v[1] / v[0]).ln() / (a[1] / a[0]).ln()
    }

    #[test]
    fn petzold_tables_are_normalised() {
        for water in PetzoldWater::ALL {
            let t = Tabulated::petzold(water);
            assert_eq!(t.angles_deg().len(), 55);
            let q = (table_exponent(&t) + 2.0) / 2.0;
            let total = sphere_integral(|x| t.value_at_angle(x), q, 0.0, PI, CELLS);
            assert_close(&format!("{}: integral", t.label()), total, 1.0, 1e-6);
        }
    }

    #[test]
    fn petzold_normalisation_factors() {
        // Measured (this code): clear 0.986445, coastal 0.993702, turbid harbor 0.993808,
        // average particle 0.997474: the raw tables integrate to 1.0137, 1.0063, 1.0062, 1.0025.
        // docs/model.md §1 expects "within a few per cent of 1".
        let expected = [0.986_445, 0.993_702, 0.993_808, 0.997_474];
        for (water, f) in PetzoldWater::ALL.into_iter().zip(expected) {
            let t = Tabulated::petzold(water);
            assert!((t.normalisation_factor() - 1.0).abs() < 0.05, "{water}");
            assert_close(&format!("{water}: factor"), t.normalisation_factor(), f, 1e-5);
            // Independent: the raw table's brute-force integral is 1/factor.
            let q = (table_exponent(&t) + 2.0) / 2.0;
            let raw = sphere_integral(|x| t.value_at_angle(x), q, 0.0, PI, CELLS) / t.normalisation_factor();
            assert_close(&format!("{water}: raw integral"), raw, 1.0 / f, 2e-5);
        }
    }

    #[test]
    fn petzold_backscatter_fractions() {
        // Measured (this code): clear 0.043801, coastal 0.013301, turbid harbor 0.019809,
        // average particle 0.018139.
        let expected = [0.043_801, 0.013_301, 0.019_809, 0.018_139];
        for (water, b) in PetzoldWater::ALL.into_iter().zip(expected) {
            let t = Tabulated::petzold(water);
            let brute = sphere_integral(|x| t.value_at_angle(x), 1.0, FRAC_PI_2, PI, CELLS);
            assert_close(&format!("{water}: B brute force"), t.backscatter_fraction(), brute, 1e-9);
            assert_close(&format!("{water}: B"), t.backscatter_fraction(), b, 1e-6);
        }
        // Mobley, Light and Water (1994): turbid harbor b_b/b ≈ 0.019–0.02 (as quoted to the
        // project; not re-checked against the book).
        let turbid = Tabulated::petzold(PetzoldWater::TurbidHarbor).backscatter_fraction();
        assert!((0.019..=0.021).contains(&turbid), "turbid harbor B = {turbid}");
        // Mobley et al. (2002): Petzold's average particle has B = 0.0183, which FF(1.10,
        // 3.5835) was chosen to match; this interpolation gives 0.01814 (0.9 % lower).
        let avg = Tabulated::petzold(PetzoldWater::AverageParticle).backscatter_fraction();
        assert!((avg - 0.0183).abs() < 0.02 * 0.0183, "average particle B = {avg}");
    }

    #[test]
    fn petzold_vsf_columns_integrate_to_petzold_b() {
        // The table's VSF columns [1/(m sr)], interpolated and extrapolated by the same rule,
        // integrate to the scattering coefficient b. Petzold's b (file header; Mobley 1994,
        // Table 3.10): clear 0.037, coastal 0.219, turbid harbor 1.824 /m. Measured here:
        // 0.03751, 0.22041, 1.83545 /m, i.e. 1.4 %, 0.6 %, 0.6 % above (b is given to 3 digits).
        for (column, b_per_m) in [("vsf_clear", 0.037), ("vsf_coastal", 0.219), ("vsf_turbid", 1.824)] {
            let vsf = Tabulated::parse(column, PETZOLD_TSV, Some(column)).unwrap();
            let b = 1.0 / vsf.normalisation_factor();
            assert!((b / b_per_m - 1.0).abs() < 0.015, "{column}: b = {b} /m");
            // Its normalised shape is the phase function column's, to the table's 4 digits.
            let pf = Tabulated::petzold(match column {
                "vsf_clear" => PetzoldWater::Clear,
                "vsf_coastal" => PetzoldWater::Coastal,
                _ => PetzoldWater::TurbidHarbor,
            });
            assert_close(
                column,
                vsf.backscatter_fraction(),
                pf.backscatter_fraction(),
                2e-4 * pf.backscatter_fraction(),
            );
        }
    }

    #[test]
    fn petzold_forward_value_is_finite() {
        for water in PetzoldWater::ALL {
            let t = Tabulated::petzold(water);
            let p0 = t.value(1.0);
            assert!(p0.is_finite() && p0 > t.value((1e-4f64).cos()), "{water}: p(0) = {p0}");
            assert_eq!(p0, t.value_at_angle(0.0));
        }
    }

    #[test]
    fn petzold_water_names() {
        for water in PetzoldWater::ALL {
            assert_eq!(water.name().parse::<PetzoldWater>().unwrap(), water);
            assert_eq!(water.to_string(), water.name());
        }
        assert_eq!(PetzoldWater::TurbidHarbor.name(), "turbid-harbor");
        assert_eq!(PetzoldWater::AverageParticle.column(), "pf_avg_particle");
        for alias in ["turbid-harbour", "Turbid", "TURBID-HARBOR", "turbid_harbor"] {
            assert_eq!(alias.parse::<PetzoldWater>().unwrap(), PetzoldWater::TurbidHarbor);
        }
        assert_eq!("average".parse::<PetzoldWater>().unwrap(), PetzoldWater::AverageParticle);
        assert_eq!("murky".parse::<PetzoldWater>(), Err(PhaseError::UnknownWater { name: "murky".into() }));
        assert_eq!(Tabulated::petzold(PetzoldWater::TurbidHarbor).label(), "Petzold turbid harbor");
    }

    // --- Tabulated: interpolation rule -------------------------------------------------------

    fn small_table() -> Tabulated {
        Tabulated::new(
            "test",
            vec![1.0, 2.0, 10.0, 80.0, 100.0, 170.0],
            vec![50.0, 20.0, 2.0, 0.05, 0.04, 0.06],
        )
        .unwrap()
    }

    #[test]
    fn table_points_are_reproduced_times_the_factor() {
        let t = small_table();
        let k = t.normalisation_factor();
        for (&a, &v) in t.angles_deg().iter().zip(t.values_per_sr()) {
            assert_close(&format!("p({a} deg)"), t.value_at_angle(a.to_radians()), v * k, 1e-13 * v * k);
            assert_close(&format!("p(cos {a} deg)"), t.value(a.to_radians().cos()), v * k, 1e-9 * v * k);
        }
    }

    #[test]
    fn midpoints_are_geometric_means() {
        let t = small_table();
        let k = t.normalisation_factor();
        let (a, v) = (t.angles_deg(), t.values_per_sr());
        for i in 0..a.len() - 1 {
            let mid = 0.5 * (a[i] + a[i + 1]);
            let expected = (v[i] * v[i + 1]).sqrt() * k;
            assert_close(
                &format!("p({mid} deg)"),
                t.value_at_angle(mid.to_radians()),
                expected,
                1e-13 * expected,
            );
        }
    }

    #[test]
    fn power_law_below_and_constant_beyond() {
        let t = small_table();
        let k = t.normalisation_factor();
        // m = ln(20/50)/ln(2/1) = −1.3219 by hand.
        let m = (0.4f64).ln() / 2.0f64.ln();
        assert_close("exponent", t.power_law_exponent(), m, 1e-15);
        for theta_deg in [0.5f64, 0.1, 1e-3] {
            let expected = 50.0 * k * theta_deg.powf(m);
            assert_close(
                &format!("p({theta_deg} deg)"),
                t.value_at_angle(f64::to_radians(theta_deg)),
                expected,
                1e-12 * expected,
            );
        }
        for theta_deg in [170.0, 175.0, 180.0] {
            assert_close("tail", t.value_at_angle(f64::to_radians(theta_deg)), 0.06 * k, 1e-15);
        }
        assert_close("tail via cos", t.value(-1.0), 0.06 * k, 1e-15);
    }

    #[test]
    fn small_table_is_normalised_and_b_is_split_at_90() {
        let t = small_table();
        let q = (t.power_law_exponent() + 2.0) / 2.0;
        let total = sphere_integral(|x| t.value_at_angle(x), q, 0.0, PI, CELLS);
        assert_close("integral", total, 1.0, 1e-6);
        // 90° falls inside the segment 80°–100°.
        let brute = sphere_integral(|x| t.value_at_angle(x), 1.0, FRAC_PI_2, PI, CELLS);
        assert_close("B", t.backscatter_fraction(), brute, 1e-9);
        // A table whose first angle lies beyond 90°: B comes partly from the power law.
        let wide = Tabulated::new("wide", vec![120.0, 150.0], vec![0.5, 1.0]).unwrap();
        let q = (wide.power_law_exponent() + 2.0) / 2.0;
        let total = sphere_integral(|x| wide.value_at_angle(x), q, 0.0, PI, CELLS);
        assert_close("wide integral", total, 1.0, 1e-6);
        let brute = sphere_integral(|x| wide.value_at_angle(x), 1.0, FRAC_PI_2, PI, CELLS);
        assert_close("wide B", wide.backscatter_fraction(), brute, 1e-9);
    }

    // --- Tabulated: bad tables ---------------------------------------------------------------

    #[test]
    fn bad_tables_are_refused() {
        let new = |a: Vec<f64>, v: Vec<f64>| Tabulated::new("bad", a, v).unwrap_err();
        assert_eq!(new(vec![1.0], vec![1.0]), PhaseError::TooShort { points: 1 });
        assert_eq!(new(vec![1.0, 2.0], vec![1.0]), PhaseError::LengthMismatch { angles: 2, values: 1 });
        assert_eq!(new(vec![0.0, 2.0], vec![1.0, 1.0]), PhaseError::FirstAngleNotPositive { angle_deg: 0.0 });
        assert_eq!(
            new(vec![1.0, 3.0, 3.0], vec![1.0, 1.0, 1.0]),
            PhaseError::NotIncreasing { index: 2, angle_deg: 3.0, previous_deg: 3.0 }
        );
        assert_eq!(
            new(vec![1.0, 2.0, 3.0], vec![1.0, 0.0, 1.0]),
            PhaseError::NonPositive { index: 1, angle_deg: 2.0, value_per_sr: 0.0 }
        );
        assert!(matches!(new(vec![1.0, 2.0], vec![1.0, f64::NAN]), PhaseError::NonPositive { index: 1, .. }));
        assert_eq!(
            new(vec![1.0, 181.0], vec![1.0, 1.0]),
            PhaseError::AngleAbove180 { index: 1, angle_deg: 181.0 }
        );
        assert!(matches!(
            new(vec![1.0, f64::NAN], vec![1.0, 1.0]),
            PhaseError::NonFiniteAngle { index: 1, .. }
        ));
        // p ∝ θ^−2 below the first angle: ∫ θ^−2 θ dθ diverges at 0.
        assert!(matches!(new(vec![1.0, 2.0], vec![4.0, 1.0]), PhaseError::NotIntegrable { .. }));
        let message = new(vec![1.0, 2.0, 3.0], vec![1.0, -2.0, 1.0]).to_string();
        assert!(message.contains("1/sr") && message.contains("2 deg"), "{message}");
    }

    // --- Tabulated: text tables --------------------------------------------------------------

    #[test]
    fn parse_formats() {
        let tsv = "# a comment\n\nangle\tp\n1\t50\n2\t20\n10\t2\n";
        let csv = "angle_deg, p_per_sr\n1, 50\n2, 20\n10, 2\n";
        let plain = "1  50\n 2 20 \n10    2\n";
        let direct = Tabulated::new("x", vec![1.0, 2.0, 10.0], vec![50.0, 20.0, 2.0]).unwrap();
        for text in [tsv, csv, plain] {
            let t = Tabulated::parse("x", text, None).unwrap();
            assert_eq!(t, direct, "{text}");
        }
        let bom = Tabulated::parse("x", "\u{feff}1 50\n2 20\n10 2\n", None).unwrap();
        assert_eq!(bom, direct);
        let picked = Tabulated::parse("x", "a,b,c\n1,9,50\n2,9,20\n10,9,2\n", Some("c")).unwrap();
        assert_eq!(picked, direct);
    }

    #[test]
    fn parse_errors_name_the_line() {
        assert_eq!(
            Tabulated::parse("x", "# c\nangle\tp\n1\t50\n2\tlots\n", None).unwrap_err(),
            PhaseError::InvalidNumber { line: 4, field: 2, text: "lots".into() }
        );
        assert_eq!(
            Tabulated::parse("x", "1 50\n2\n", None).unwrap_err(),
            PhaseError::MissingField { line: 2, field: 2, found: 1 }
        );
        assert_eq!(
            Tabulated::parse("x", "angle p\n1 50\n2 20\n", Some("q")).unwrap_err(),
            PhaseError::UnknownColumn { column: "q".into(), available: vec!["angle".into(), "p".into()] }
        );
        assert_eq!(
            Tabulated::parse("x", "angle p\n", Some("q")).unwrap_err(),
            PhaseError::UnknownColumn { column: "q".into(), available: vec!["angle".into(), "p".into()] }
        );
        assert_eq!(
            Tabulated::parse("x", "1 50\n2 20\n", Some("p")).unwrap_err(),
            PhaseError::NoHeader { column: "p".into() }
        );
        assert_eq!(
            Tabulated::parse("x", "# only\nangle p\n", None).unwrap_err(),
            PhaseError::TooShort { points: 0 }
        );
        // A table error at its line.
        let err = Tabulated::parse("x", "angle p\n1 50\n\n3 20\n2 10\n", None).unwrap_err();
        assert_eq!(
            err,
            PhaseError::AtLine {
                line: 5,
                error: Box::new(PhaseError::NotIncreasing { index: 2, angle_deg: 2.0, previous_deg: 3.0 })
            }
        );
        assert!(err.to_string().starts_with("line 5: "), "{err}");
    }

    #[test]
    fn from_file() {
        let dir = std::env::temp_dir();
        let path = dir.join(format!("uwllf-phase-test-{}.csv", std::process::id()));
        std::fs::write(&path, "angle,p\n1,50\n2,20\n10,2\n").unwrap();
        let t = Tabulated::from_file(&path, Some("p")).unwrap();
        assert_eq!(t.label(), path.file_name().unwrap().to_str().unwrap());
        std::fs::write(&path, "angle,p\n1,50\n2,x\n").unwrap();
        let err = Tabulated::from_file(&path, None).unwrap_err();
        let PhaseError::InFile { path: in_path, error } = &err else { panic!("{err:?}") };
        assert_eq!(in_path, &path);
        assert!(matches!(**error, PhaseError::InvalidNumber { line: 3, .. }), "{error:?}");
        assert!(err.to_string().contains("line 3, field 2"), "{err}");
        std::fs::remove_file(&path).unwrap();
        let err = Tabulated::from_file(&path, None).unwrap_err();
        assert!(matches!(&err, PhaseError::Io { path: p, .. } if *p == path), "{err}");
        assert!(err.to_string().contains("uwllf-phase-test"), "{err}");
    }

    #[cfg(unix)]
    #[test]
    fn from_file_reads_only_regular_files() {
        let fifo = std::env::temp_dir().join(format!("uwllf-phase-fifo-{}", std::process::id()));
        let made = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
        assert!(made.success());
        for path in [Path::new("/dev/zero"), fifo.as_path(), Path::new("/")] {
            let err = Tabulated::from_file(path, None).unwrap_err();
            assert!(matches!(&err, PhaseError::Io { .. }), "{err}");
            assert!(err.to_string().contains("not a regular file"), "{err}");
        }
        std::fs::remove_file(&fifo).unwrap();
    }

    // --- Phase -------------------------------------------------------------------------------

    #[test]
    fn phase_delegates_and_describes() {
        let phases: [(Phase, &str); 3] = [
            (Phase::default(), "Petzold turbid harbor (tabulated)"),
            (HenyeyGreenstein::new(0.924).unwrap().into(), "Henyey-Greenstein g = 0.924"),
            (FournierForand::new(1.1, 3.5835).unwrap().into(), "Fournier-Forand n = 1.1, mu = 3.5835"),
        ];
        for (phase, text) in &phases {
            assert_eq!(phase.describe(), *text);
            let inner: &dyn PhaseFunction = match phase {
                Phase::HenyeyGreenstein(p) => p,
                Phase::FournierForand(p) => p,
                Phase::Tabulated(p) => p,
            };
            assert_eq!(phase.backscatter_fraction(), inner.backscatter_fraction());
            for c in [-1.0, 0.0, 0.7, 1.0] {
                assert_eq!(phase.value(c), inner.value(c));
            }
            assert_eq!(phase.value_at_angle(0.3), inner.value_at_angle(0.3));
        }
    }

    // --- invariants --------------------------------------------------------------------------

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        #[test]
        fn hg_normalised_with_mean_cosine_g(g in -0.95f64..0.95) {
            let hg = HenyeyGreenstein::new(g).unwrap();
            let total = sphere_integral(|t| hg.value_at_angle(t), 0.5, 0.0, PI, 100_000);
            prop_assert!((total - 1.0).abs() < 1e-6, "g = {}: integral {}", g, total);
            let mean_cos =
                sphere_integral(|t| hg.value_at_angle(t) * t.cos(), 0.5, 0.0, PI, 100_000);
            prop_assert!((mean_cos - g).abs() < 1e-6, "g = {}: mean cosine {}", g, mean_cos);
            let back = sphere_integral(|t| hg.value_at_angle(t), 1.0, FRAC_PI_2, PI, 100_000);
            prop_assert!((back - hg.backscatter_fraction()).abs() < 1e-8);
        }

        #[test]
        fn ff_normalised_and_positive(n in 1.02f64..1.2, mu in 3.05f64..4.5) {
            let ff = FournierForand::new(n, mu).unwrap();
            let q = (mu - 3.0) / 2.0;
            let total = sphere_integral(|t| ff.value_at_angle(t), q, 0.0, PI, 100_000);
            prop_assert!((total - 1.0).abs() < 1e-6, "n = {}, mu = {}: integral {}", n, mu, total);
            let back = sphere_integral(|t| ff.value_at_angle(t), 1.0, FRAC_PI_2, PI, 100_000);
            prop_assert!((back - ff.backscatter_fraction()).abs() < 1e-8);
            for deg in [0.0f64, 0.1, 5.0, 10.0, 45.0, 90.0, 135.0, 180.0] {
                let p = ff.value_at_angle(deg.to_radians());
                prop_assert!(p.is_finite() && p > 0.0, "p({} deg) = {}", deg, p);
            }
        }
    }
}
