use num_complex::Complex;
use ridehold_road::RoadError;
use ridehold_vehicle::VehicleError;
use thiserror::Error;

/// Everything that can go wrong computing a stationary response.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ResponseError {
    /// The state matrix has an eigenvalue with non-negative real part: there is no stationary
    /// covariance (for example a mode without damping).
    #[error("the system is not asymptotically stable (eigenvalue {eigenvalue}): it has no stationary covariance")]
    Unstable {
        /// The eigenvalue with the largest real part.
        eigenvalue: Complex<f64>,
    },
    /// The Lyapunov operator is singular to working precision although no eigenvalue was found
    /// on or right of the imaginary axis.
    #[error("the Lyapunov equation is singular to working precision")]
    Singular,
    /// The real Schur decomposition did not converge in the allowed iterations.
    #[error("the real Schur decomposition did not converge in {iterations} iterations")]
    SchurDidNotConverge {
        /// The iteration limit.
        iterations: usize,
    },
    /// Matrices of incompatible sizes were combined.
    #[error("dimension mismatch: {what}")]
    Dimension {
        /// What did not fit.
        what: String,
    },
    /// The mass matrix is not symmetric positive definite.
    #[error("the mass matrix is not positive definite")]
    MassNotPositiveDefinite,
    /// The stiffness matrix is singular: the vehicle has no static equilibrium on the road.
    #[error("the stiffness matrix is singular: the vehicle has a free rigid-body motion")]
    StiffnessSingular,
    /// An output depends on the absolute road displacement, which has no stationary variance
    /// for an ISO 8608 road (waviness 2).
    #[error(
        "output {name:?} depends on the absolute road displacement and has no stationary variance"
    )]
    NonStationaryOutput {
        /// The output's name.
        name: String,
    },
    /// A delay that is negative or not finite.
    #[error("input delay must be finite and >= 0, got {value}")]
    BadDelay {
        /// The value given.
        value: f64,
    },
    /// A simulation that cannot be run as asked.
    #[error("simulation: {what}")]
    BadSimulation {
        /// What is wrong.
        what: String,
    },
    /// A parameter that is not one of the model's design parameters (springs, dampers, bars).
    #[error("{name:?} is not a design parameter of the {model} model; design parameters: {known}")]
    NotADesignParameter {
        /// The name asked for.
        name: String,
        /// The model's name.
        model: &'static str,
        /// The model's design parameters, comma separated.
        known: String,
    },
    /// A vehicle error.
    #[error(transparent)]
    Vehicle(#[from] VehicleError),
    /// A road error.
    #[error(transparent)]
    Road(#[from] RoadError),
}
