//! Errors of the optics crate: each names the quantity, its value and its unit.
//!
//! [`OutOfRange`] is the one out-of-range error of the workspace: the optics, the design
//! method, the renderer and the Monte Carlo each wrap it in their own error type, so a value
//! outside its interval reads the same wherever it is refused (docs/scenario.md, "Bounds",
//! gives the intervals of a scenario's values).

use crate::phase::PhaseError;

/// A quantity outside its allowed interval: `{quantity} must lie in {range}, got {value} {unit}`
/// (no unit for a pure number), or `{quantity} must be a finite number, got NaN` for NaN.
///
/// ```
/// let e = uwllf_optics::OutOfRange { quantity: "tau", value: 1.5, unit: "1", range: "(0, 1]" };
/// assert_eq!(e.to_string(), "tau must lie in (0, 1], got 1.5");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("{quantity} {}", crate::units::must_lie_in(range, *value, unit))]
pub struct OutOfRange {
    /// Name of the quantity, as the API or the scenario file spells it (`tau`, `max_scatter`).
    pub quantity: &'static str,
    /// The value given.
    pub value: f64,
    /// Its unit (`1` for a pure number).
    pub unit: &'static str,
    /// The allowed interval, as text (`[0, 1]`, `(0, π)`, `1 … 4294967295`).
    pub range: &'static str,
}

/// A value that cannot describe a physical system.
///
/// Every variant carries the offending value and its unit, so a caller (the scenario
/// reader, a CLI) can report it without knowing where it came from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A quantity that must be finite and strictly positive is not.
    #[error("{quantity} {}", crate::units::must_be("positive", *value, unit))]
    NotPositive {
        /// Name of the quantity, as the API spells it (`c_per_m`).
        quantity: &'static str,
        /// The value given.
        value: f64,
        /// Its unit (`1/m`).
        unit: &'static str,
    },
    /// A quantity that must be finite and non-negative is not.
    #[error("{quantity} {}", crate::units::must_be("non-negative", *value, unit))]
    Negative {
        /// Name of the quantity.
        quantity: &'static str,
        /// The value given.
        value: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// A quantity lies outside its closed or open interval.
    #[error(transparent)]
    OutOfRange(#[from] OutOfRange),
    /// A vector that must be finite (a position) is not.
    #[error("{quantity} must be finite, got ({x}, {y}, {z}) m")]
    NonFiniteVector {
        /// Name of the quantity.
        quantity: &'static str,
        /// Components of the value given.
        x: f64,
        /// y component.
        y: f64,
        /// z component.
        z: f64,
    },
    /// A direction of zero length, or an aim point at the source itself.
    #[error("{quantity} has no direction: ({x}, {y}, {z})")]
    ZeroDirection {
        /// Name of the quantity.
        quantity: &'static str,
        /// x component.
        x: f64,
        /// y component.
        y: f64,
        /// z component.
        z: f64,
    },
    /// A pulse longer than its period.
    #[error("pulse width {width_s} s is longer than the pulse period {period_s} s (rate {rate_hz} Hz)")]
    PulseLongerThanPeriod {
        /// Pulse width \[s\].
        width_s: f64,
        /// 1 / rate \[s\].
        period_s: f64,
        /// Pulse rate \[Hz\].
        rate_hz: f64,
    },
    /// A phase function that cannot be built.
    #[error(transparent)]
    Phase(#[from] PhaseError),
}

impl OutOfRange {
    /// The value refused, as the message shows it, and its unit.
    pub fn given(&self) -> (String, &'static str) {
        (self.value.to_string(), self.unit)
    }
}

impl Error {
    /// The value refused, as the message shows it, and its unit (`1` for a pure number),
    /// where one value is at fault: for a caller (the scenario reader, a binding) that
    /// reports them as fields beside the message.
    pub fn given(&self) -> Option<(String, &'static str)> {
        match self {
            Error::NotPositive { value, unit, .. } | Error::Negative { value, unit, .. } => {
                Some((value.to_string(), unit))
            }
            Error::OutOfRange(o) => Some(o.given()),
            Error::NonFiniteVector { x, y, z, .. } => Some((format!("({x}, {y}, {z})"), "m")),
            Error::PulseLongerThanPeriod { width_s, .. } => Some((width_s.to_string(), "s")),
            Error::Phase(p) => p.given(),
            _ => None,
        }
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(quantity: &'static str, value: f64, unit: &'static str) -> Result<f64, Error> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::NotPositive { quantity, value, unit })
    }
}

/// Checks that an angle `value` \[rad\] lies in the open interval (0, π): a beam's full
/// divergence, a field of view.
pub fn open_angle_rad(quantity: &'static str, value: f64) -> Result<f64, Error> {
    if value.is_finite() && value > 0.0 && value < std::f64::consts::PI {
        Ok(value)
    } else {
        Err(OutOfRange { quantity, value, unit: "rad", range: "(0, π)" }.into())
    }
}

/// Checks that `value` lies in the closed unit interval.
pub(crate) fn fraction(quantity: &'static str, value: f64) -> Result<f64, Error> {
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(OutOfRange { quantity, value, unit: "1", range: "[0, 1]" }.into())
    }
}
