//! Errors of the model crate: each names the quantity, its value and its unit.

/// A model that cannot be evaluated as asked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An invalid optical quantity.
    #[error(transparent)]
    Optics(#[from] uwllf_optics::Error),
    /// The scene has no light source.
    #[error("the scene has no light source")]
    NoSources,
    /// The target (or an evaluated point) sits at a light source, where `E_src` has `l = 0`.
    #[error(
        "target at {range_m} m is {distance_m} m from source `{source_name}`: l = 0 has no irradiance (docs/model.md §4)"
    )]
    TargetAtSource {
        /// The source's name.
        source_name: String,
        /// Target range \[m\].
        range_m: f64,
        /// Distance from the target to the source \[m\].
        distance_m: f64,
    },
    /// The line of sight passes through a light source, where the path luminance diverges.
    #[error(
        "the line of sight passes {clearance_m} m from source `{source_name}`: the path luminance diverges \
         there; move the source off the line of sight"
    )]
    LineOfSightThroughSource {
        /// The source's name.
        source_name: String,
        /// Distance from the line of sight to the source \[m\].
        clearance_m: f64,
    },
    /// The target is at or behind the backdrop.
    #[error("target range {range_m} m is not in front of the backdrop at {backdrop_m} m")]
    TargetBeyondBackdrop {
        /// Target range \[m\].
        range_m: f64,
        /// Backdrop range \[m\].
        backdrop_m: f64,
    },
    /// A range, step or threshold that must be positive and finite is not.
    #[error("{quantity} {}", uwllf_optics::units::must_be("positive", *value, unit))]
    NotPositive {
        /// Name of the quantity.
        quantity: &'static str,
        /// The value given.
        value: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// A range beyond the farthest the model evaluates.
    #[error("{quantity} = {value_m:e} m is beyond the model's limit of {max_m} m")]
    TooFar {
        /// Name of the quantity.
        quantity: &'static str,
        /// The value given [m].
        value_m: f64,
        /// The limit [m].
        max_m: f64,
    },
    /// A range interval that is empty or reversed.
    #[error("{quantity}: {from_m} m to {to_m} m is not an increasing interval")]
    EmptyInterval {
        /// Name of the interval.
        quantity: &'static str,
        /// Start \[m\].
        from_m: f64,
        /// End \[m\].
        to_m: f64,
    },
    /// Level boundaries that are not positive and increasing.
    #[error(
        "level boundary {index} is {value_al} AL; boundaries must be finite and increase from {previous_al} AL"
    )]
    LevelBoundaries {
        /// Index of the offending boundary (0: LILF/HCLF).
        index: usize,
        /// Its value \[AL\].
        value_al: f64,
        /// The boundary before it \[AL\].
        previous_al: f64,
    },
    /// Too many points asked for.
    #[error("{quantity}: {count} {} is more than the limit of {limit}", points(*count))]
    TooManyPoints {
        /// What was asked for.
        quantity: &'static str,
        /// How many points.
        count: u64,
        /// The limit.
        limit: u64,
    },
    /// Too few points asked for.
    #[error("{quantity}: {count} {} is fewer than the least of {least}", points(*count))]
    TooFewPoints {
        /// What was asked for.
        quantity: &'static str,
        /// How many points.
        count: u64,
        /// The least allowed.
        least: u64,
    },
    /// The computation was stopped by its observer ([`crate::Progress::cancelled`]) before it
    /// finished: there is no result.
    #[error("cancelled before the computation finished")]
    Cancelled,
}

impl Error {
    /// The value refused, as the message shows it, and its unit (`1` for a count), where one
    /// value is at fault (`uwllf_optics::Error::given`).
    pub fn given(&self) -> Option<(String, &'static str)> {
        match self {
            Error::Optics(o) => o.given(),
            Error::NotPositive { value, unit, .. } => Some((value.to_string(), unit)),
            Error::TooFar { value_m, .. } => Some((format!("{value_m:e}"), "m")),
            Error::TargetAtSource { range_m, .. } => Some((range_m.to_string(), "m")),
            Error::LevelBoundaries { value_al, .. } => Some((value_al.to_string(), "AL")),
            Error::TooManyPoints { count, .. } | Error::TooFewPoints { count, .. } => {
                Some((count.to_string(), "1"))
            }
            _ => None,
        }
    }
}

/// "point" or "points", for `count`.
fn points(count: u64) -> &'static str {
    if count == 1 { "point" } else { "points" }
}

pub(crate) fn positive(quantity: &'static str, value: f64, unit: &'static str) -> Result<f64, Error> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::NotPositive { quantity, value, unit })
    }
}
