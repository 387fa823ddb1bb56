//! Errors of the design crate: each names the quantity, its value and its unit.

/// A design problem that cannot be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The model refused the scene.
    #[error(transparent)]
    Model(#[from] uwllf_model::Error),
    /// An invalid optical quantity.
    #[error(transparent)]
    Optics(#[from] uwllf_optics::Error),
    /// A quantity that must be positive and finite is not.
    #[error("{quantity} must be positive and finite, got {value}{}", uwllf_optics::units::unit_suffix(unit))]
    NotPositive {
        /// Name of the quantity.
        quantity: &'static str,
        /// The value given.
        value: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// A quantity outside its interval.
    #[error(transparent)]
    OutOfRange(#[from] uwllf_optics::OutOfRange),
    /// Sweep bounds that are empty or reversed.
    #[error("{quantity}: {from} {unit} to {to} {unit} is not an increasing interval")]
    EmptyBounds {
        /// Which bounds.
        quantity: &'static str,
        /// Lower bound.
        from: f64,
        /// Upper bound.
        to: f64,
        /// Unit.
        unit: &'static str,
    },
    /// A sweep of too few or too many points.
    #[error("{quantity} must have between 2 and {max} points, got {count}")]
    SweepSize {
        /// Which axis.
        quantity: &'static str,
        /// Points asked for.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// The swept source does not exist.
    #[error("source index {index} is out of range: the scene has {count} source(s)")]
    NoSuchSource {
        /// Index asked for.
        index: usize,
        /// Sources in the scene.
        count: usize,
    },
    /// More units than a design can sensibly hold.
    #[error("the design needs {units} units, more than {max}")]
    TooManyUnits {
        /// Units needed.
        units: f64,
        /// The limit.
        max: f64,
    },
}

impl Error {
    /// The value refused, as the message shows it, and its unit (`1` for a count), where one
    /// value is at fault (`uwllf_optics::Error::given`).
    pub fn given(&self) -> Option<(String, &'static str)> {
        match self {
            Error::Model(m) => m.given(),
            Error::Optics(o) => o.given(),
            Error::NotPositive { value, unit, .. } => Some((value.to_string(), unit)),
            Error::OutOfRange(o) => Some(o.given()),
            Error::SweepSize { count, .. } => Some((count.to_string(), "1")),
            Error::TooManyUnits { units, .. } => Some((units.to_string(), "1")),
            _ => None,
        }
    }
}

pub(crate) fn positive(quantity: &'static str, value: f64, unit: &'static str) -> Result<f64, Error> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::NotPositive { quantity, value, unit })
    }
}
