//! # ridehold
//!
//! Ride comfort and road holding of passive suspensions on ISO 8608 random roads, exactly, by
//! covariance analysis: the facade over the member crates.
//!
//! - [`road`]: ISO 8608 spectra and the white-noise intensity of the road velocity;
//! - [`vehicle`]: the quarter car, the roll half car with anti-roll bar, the pitch half car,
//!   and the closed forms of chapters 3 and 4;
//! - [`response`]: Lyapunov solvers, delayed inputs, $J_1$ and $J_2$ and their gradients;
//! - [`optim`]: optimal springs and dampers with argmin's L-BFGS.
//!
//! ```
//! use ridehold::response::{evaluate, Correlation, RoadExcitation};
//! use ridehold::road::{Iso8608Class, Road};
//! use ridehold::vehicle::{QuarterCar, QuarterCarParameters};
//!
//! let car = QuarterCar::new(QuarterCarParameters {
//!     sprung_mass: 250.0, unsprung_mass: 35.0, tyre_stiffness: 150e3,
//!     spring_stiffness: 16e3, damping: 1200.0,
//! })?;
//! let road = RoadExcitation::new(Road::from_class(Iso8608Class::C), 25.0, Correlation::Uncorrelated)?;
//! let r = evaluate(&car, &road)?;
//! println!("J1 = {:.4} m/s^2, J2 = {:.1} N", r.j1, r.j2);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub use ridehold_optim as optim;
pub use ridehold_response as response;
pub use ridehold_road as road;
pub use ridehold_vehicle as vehicle;
