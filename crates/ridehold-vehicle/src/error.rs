use thiserror::Error;

/// Everything that can be wrong with a vehicle description.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum VehicleError {
    /// A mass, inertia, stiffness, damping or distance that must be positive and finite is not.
    #[error("{field} must be a positive finite number, got {value}")]
    NotPositive {
        /// The parameter's name as written in a vehicle file (`front.damping`, ...).
        field: String,
        /// The value given.
        value: f64,
    },
    /// A quantity that may be zero (an anti-roll bar, a head height) is negative or not finite.
    #[error("{field} must be a finite number >= 0, got {value}")]
    Negative {
        /// The parameter's name as written in a vehicle file.
        field: String,
        /// The value given.
        value: f64,
    },
    /// A quantity that may take any sign (a head position) is not finite.
    #[error("{field} must be a finite number, got {value}")]
    NotFinite {
        /// The parameter's name as written in a vehicle file.
        field: String,
        /// The value given.
        value: f64,
    },
    /// A model name that is not one of [`crate::MODELS`].
    #[error("unknown model {name:?}: expected one of {known}")]
    UnknownModel {
        /// The name given.
        name: String,
        /// The models, comma separated.
        known: String,
    },
    /// A parameter the model needs was not given.
    #[error("{name}: missing parameter")]
    MissingParameter {
        /// The parameter's name, as written in a vehicle file.
        name: String,
    },
    /// A parameter name the model does not have.
    #[error("unknown parameter {name:?} for the {model} model; known: {known}")]
    UnknownParameter {
        /// The name asked for.
        name: String,
        /// The model's name.
        model: &'static str,
        /// The model's parameter names, comma separated.
        known: String,
    },
    /// Parameter names and values of different lengths ([`crate::VehicleModel::with_parameters`]).
    #[error("{names} parameter names but {values} values")]
    Count {
        /// The number of names.
        names: usize,
        /// The number of values.
        values: usize,
    },
}

/// [`VehicleError::Count`] unless `names` and `values` have one length.
pub(crate) fn count(names: &[&str], values: &[f64]) -> Result<(), VehicleError> {
    if names.len() == values.len() {
        Ok(())
    } else {
        Err(VehicleError::Count {
            names: names.len(),
            values: values.len(),
        })
    }
}

pub(crate) fn positive(field: &str, value: f64) -> Result<f64, VehicleError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(VehicleError::NotPositive {
            field: field.to_string(),
            value,
        })
    }
}

pub(crate) fn non_negative(field: &str, value: f64) -> Result<f64, VehicleError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(VehicleError::Negative {
            field: field.to_string(),
            value,
        })
    }
}

pub(crate) fn finite(field: &str, value: f64) -> Result<f64, VehicleError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(VehicleError::NotFinite {
            field: field.to_string(),
            value,
        })
    }
}
