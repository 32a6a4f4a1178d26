use thiserror::Error;

/// Everything that can be wrong with a road description.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RoadError {
    /// A quantity that must be a positive finite number is not.
    #[error("{field} must be a positive finite number, got {value}")]
    NotPositive {
        /// Name of the offending quantity, as a user would write it.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A road class name that is not one of ISO 8608's A to H.
    #[error("unknown ISO 8608 road class {name:?}: expected one of A, B, C, D, E, F, G, H")]
    UnknownClass {
        /// The name given.
        name: String,
    },
    /// A frequency band whose lower end is not below its upper end.
    #[error("frequency band [{low}, {high}] is empty: the lower end must be below the upper end")]
    EmptyBand {
        /// Lower end of the band [cycle/m].
        low: f64,
        /// Upper end of the band [cycle/m].
        high: f64,
    },
}

/// Checks that `value` is positive and finite.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, RoadError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(RoadError::NotPositive { field, value })
    }
}
