//! # ridehold-response: stationary random response (thesis sections 2.4, 4.4, 5.1.1)
//!
//! The middle layer: it depends on `ridehold-road` and `ridehold-vehicle`, and the optimiser and
//! the command line depend on it. It turns a vehicle model into the state space
//! $\dot x = Ax + B\dot r$ ([`StateSpace`]), builds the white-noise term of the road inputs,
//! uncorrelated, in phase or delayed by $t_d = L/V$ with $e^{At_d}$ (Eq. 5.20, [`noise_term`]),
//! solves the Lyapunov equation $AP + PA^T + Q = 0$ (Eq. 2.16, [`lyapunov`]) and weights the
//! covariance into the comfort index $J_1$ and the road-holding index $J_2$ ([`evaluate`]).
//!
//! A system that is not asymptotically stable has no stationary covariance: every entry point
//! returns [`ResponseError::Unstable`] with the offending eigenvalue, never a NaN.
//!
//! ```
//! use ridehold_response::{evaluate, Correlation, RoadExcitation};
//! use ridehold_road::{Iso8608Class, Road};
//! use ridehold_vehicle::{AxleParameters, PitchHalfCar, PitchHalfCarParameters};
//!
//! let axle = AxleParameters { unsprung_mass: 40.0, tyre_stiffness: 110e3,
//!                             spring_stiffness: 15e3, damping: 1400.0 };
//! let car = PitchHalfCar::new(PitchHalfCarParameters {
//!     sprung_mass: 600.0, pitch_inertia: 1100.0, cg_to_front_axle: 1.25,
//!     cg_to_rear_axle: 1.25, head_height: 0.6, head_ahead: 0.0,
//!     front: axle, rear: axle,
//! })?;
//! let road = RoadExcitation::new(Road::from_class(Iso8608Class::B), 25.0, Correlation::Delayed)?;
//! let r = evaluate(&car, &road)?;
//! assert!(r.j1 > 0.0 && r.j2 > 0.0);
//! assert_eq!(r.wheels.len(), 2);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod coherent_tracks;
mod composed;
mod cross_check;
mod design;
mod engine;
mod error;
mod evaluator;
pub mod expm;
mod gradient;
mod input;
mod interrupt;
mod iso2631;
mod linalg;
pub mod lyapunov;
mod modes;
pub mod output_check;
mod response;
mod road_height;
mod sensitivity;
mod simd;
mod simulate;
mod spectra;
mod spectral;
mod spectral_engine;
mod stability;
mod state_space;

pub use coherent_tracks::CoherentTracks;
pub use composed::{Composed, OutputFilter};
pub use cross_check::{cross_check, Check, CrossCheck};
pub use engine::Engine;
pub use error::{ErrorKind, ResponseError};
pub use evaluator::{Evaluator, Indices};
pub use gradient::{index_gradient, measure_gradient, Index, IndexGradient, Measure};
pub use input::{noise_term, Correlation, RoadExcitation, Track};
pub use interrupt::Interrupt;
pub use iso2631::{comfort_reaction, evaluate_weighted, iso2631, Iso2631, Weighting};
pub use modes::{modes, pitch_bounce_ratio, Mode, ShapeEntry};
pub use response::{
    covariance, evaluate, evaluate_with, stationary_covariance, Covariance, RideResponse, Solver,
    WheelResponse,
};
/// The shape of a road spectrum beyond the white velocity (`ridehold_road::RoadShape`).
pub use ridehold_road::RoadShape;
pub use road_height::RoadHeights;
pub use sensitivity::{sensitivities, Sensitivity};
pub use simulate::{
    simulate, simulate_profile, simulate_runs, Iso2631Error, Simulation, SimulationOptions,
    SimulationSummary, BAND_ALLOWANCE, BATCHES, INTERRUPT_STEPS, MAX_STEPS, MIN_PERIODS,
};
pub use spectra::{
    frequency_response, log_frequencies, output_psd, output_spectra, OutputSpectrum,
};
pub use spectral::{
    spectral_response, spectral_variances, spectral_variances_coherent, spectral_variances_on,
    SpectralVariances, SPECTRAL_TOLERANCE,
};
pub use spectral_engine::SpectralEngine;
pub use state_space::{StateOutput, StateSpace};
