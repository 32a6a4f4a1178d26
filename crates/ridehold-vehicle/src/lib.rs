//! # ridehold-vehicle: the vehicle models (thesis chapters 3, 4 and 5.1)
//!
//! The bottom layer, beside `ridehold-road`. Three validated models, each a linear mechanical
//! system $M\ddot q + C\dot q + Kq = Fr$ with named outputs and design parameters:
//!
//! - [`QuarterCar`]: the quarter car (QCM), Eqs. (3.1)-(3.5);
//! - [`RollHalfCar`]: the single-axle half car in roll with an anti-roll bar, Eq. (4.1);
//! - [`PitchHalfCar`]: the two-axle half car in pitch, Eqs. (5.1)-(5.5).
//!
//! The matrices are assembled element by element ($K = \sum_e k_e d_e d_e^T$ over springs,
//! bar and tyres acting on deflections $d_e^T q$), so they are symmetric by construction and
//! their derivatives with respect to a rate are the element matrices. The closed forms of
//! chapters 3 and 4 are in [`closed_form`], the thesis's reference vehicles in [`thesis`].
//!
//! ```
//! use ridehold_vehicle::{QuarterCar, QuarterCarParameters, VehicleModel};
//!
//! let car = QuarterCar::new(QuarterCarParameters {
//!     sprung_mass: 250.0, unsprung_mass: 35.0, tyre_stiffness: 150e3,
//!     spring_stiffness: 16e3, damping: 1200.0,
//! })?;
//! let softer = car.with_parameter("spring_stiffness", 12e3)?;
//! assert_eq!(softer.system().stiffness[(0, 0)], 12e3);
//! assert!(QuarterCar::new(QuarterCarParameters { damping: 0.0, ..*car.parameters() }).is_err());
//! # Ok::<(), ridehold_vehicle::VehicleError>(())
//! ```

pub mod closed_form;
mod error;
mod full_car;
pub mod load_case;
mod model;
mod pitch_half_car;
mod quarter_car;
mod roll_half_car;
pub mod statics;
mod system;
pub mod thesis;
mod vehicle;

pub use error::VehicleError;
pub use full_car::{FullCar, FullCarAxle, FullCarParameters, FULL_CAR_WHEELS};
pub use model::{check_model, parameter_unit, Corner, VehicleModel, GRAVITY};
pub use pitch_half_car::{AxleParameters, PitchHalfCar, PitchHalfCarParameters};
pub use quarter_car::{QuarterCar, QuarterCarParameters};
pub use roll_half_car::{RollHalfCar, RollHalfCarParameters};
pub use system::{Contact, MechanicalSystem, Output, Quantity, Role};
pub use vehicle::{Vehicle, MODELS};
