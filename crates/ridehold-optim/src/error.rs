use ridehold_response::ResponseError;
use ridehold_vehicle::VehicleError;
use thiserror::Error;

/// Everything that can go wrong in an optimisation or a study.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum OptimError {
    /// A parameter to vary is not one of the model's design parameters.
    #[error("{name:?} is not a design parameter of the {model} model; design parameters: {known}")]
    NotADesignParameter {
        /// The name given.
        name: String,
        /// The model.
        model: &'static str,
        /// The model's design parameters.
        known: String,
    },
    /// A bound names a parameter that is not varied.
    #[error("bound on {name:?}, which is not varied")]
    BoundOnFixedParameter {
        /// The name given.
        name: String,
    },
    /// A lower bound at or above the upper bound, or a bound that is negative or not finite.
    #[error("bounds on {name}: {reason}")]
    BadBounds {
        /// The parameter.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// Nothing to vary.
    #[error("no parameter to vary")]
    NothingToVary,
    /// A range (sweep, grid) that is empty or malformed.
    #[error("bad range for {what}: {reason}")]
    BadRange {
        /// What the range is for.
        what: String,
        /// What is wrong.
        reason: String,
    },
    /// The optimiser itself failed.
    #[error("the optimiser failed: {0}")]
    Solver(String),
    /// A response error.
    #[error(transparent)]
    Response(#[from] ResponseError),
    /// A vehicle error.
    #[error(transparent)]
    Vehicle(#[from] VehicleError),
}
