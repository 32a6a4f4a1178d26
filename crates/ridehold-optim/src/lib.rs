//! # ridehold-optim: optimal springs and dampers (thesis sections 3.5, 4.4, 5.2)
//!
//! The layer above `ridehold-response`. [`optimise`] minimises the comfort index $J_1$ or the
//! road-holding index $J_2$ over any subset of a model's springs and dampers with argmin's
//! L-BFGS, on log-parameters ($\theta = e^x$: positivity for free, and $k \sim 10^4$ beside
//! $c \sim 10^3$ becomes well scaled) or on a smooth map into user bounds, with the exact adjoint
//! gradients of `ridehold_response::index_gradient`. It starts from the QCM closed-form optimum of
//! every axle and reports that baseline, the ratios and the penalty of using it.
//!
//! ```
//! use ridehold_optim::{optimise, Options};
//! use ridehold_response::{Correlation, Index, RoadExcitation};
//! use ridehold_road::{Iso8608Class, Road};
//! use ridehold_vehicle::{QuarterCar, QuarterCarParameters};
//! use ridehold_vehicle::closed_form::quarter_car as qc;
//!
//! let car = QuarterCar::new(QuarterCarParameters {
//!     sprung_mass: 250.0, unsprung_mass: 35.0, tyre_stiffness: 150e3,
//!     spring_stiffness: 10e3, damping: 500.0,
//! })?;
//! let road = RoadExcitation::new(Road::from_class(Iso8608Class::C), 25.0, Correlation::Uncorrelated)?;
//! let mut options = Options::new(Index::RoadHolding);
//! options.start = Some(vec![10e3, 500.0]); // start away from the closed form
//! let best = optimise(&car, &road, &options)?;
//! let k = qc::road_holding_optimal_stiffness(250.0, 35.0, 150e3); // Eq. (3.34)
//! assert!((best.parameters[0].1 / k - 1.0).abs() < 1e-4);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod cases;
mod constraints;
mod error;
mod lbfgs;
mod minimise;
mod optimise;
mod pareto;
mod point;
mod problem;
pub mod qcm;
mod solve;
pub mod studies;
mod summary;
mod tolerance;

pub use cases::{
    cases_pareto_front, optimise_cases, Aggregate, CaseOptimum, CasesOptimum, CasesParetoOutcome,
    CasesParetoPoint, LoadCase,
};
pub use constraints::{constraint_names, Constraint, ConstraintReport, Quantity};
pub use error::{NameList, OptimError};
pub use optimise::{default_parameters, optimise, Bounds, Optimum, Options, QcmBaseline};
pub use pareto::{pareto_front, pareto_front_kept, ParetoOutcome, ParetoPoint};
pub use summary::{DesignSummary, WheelSummary};
pub use tolerance::{tolerance_study, Spread, ToleranceOptions, ToleranceStudy, MAX_SAMPLES};
