//! The thesis set-ups used by several tables and figures, built once here.

use anyhow::Result;
use ridehold_response::{Correlation, RoadExcitation};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::closed_form::quarter_car as qc;
use ridehold_vehicle::{thesis, AxleParameters, PitchHalfCar, PitchHalfCarParameters};

/// Table 5.1's symmetric car with the comfort springs $\pi^2 m_{s,i}$ of Eq. (5.24); the
/// dampers (500 N s/m) are only a placeholder: every study varies them and starts from the QCM.
pub fn table_5_1_comfort() -> Result<PitchHalfCar> {
    Ok(thesis::table_5_1(
        std::f64::consts::PI.powi(2) * 300.0,
        500.0,
    )?)
}

/// The QCM comfort damper of either axle of [`table_5_1_comfort`], Eq. (3.30).
pub fn table_5_1_qcm_comfort_damping() -> f64 {
    qc::comfort_optimal_damping(300.0, 40.0, 110e3, std::f64::consts::PI.powi(2) * 300.0)
}

/// Table 5.1's car at the QCM road-holding optimum of each axle, Eqs. (3.34), (3.35).
pub fn table_5_1_road_holding() -> Result<PitchHalfCar> {
    let base = table_5_1_comfort()?;
    let axle = AxleParameters {
        spring_stiffness: qc::road_holding_optimal_stiffness(300.0, 40.0, 110e3),
        damping: qc::road_holding_optimal_damping(300.0, 40.0, 110e3),
        ..base.parameters().front
    };
    Ok(PitchHalfCar::new(PitchHalfCarParameters {
        front: axle,
        rear: axle,
        ..*base.parameters()
    })?)
}

/// The ISO 8608 class B road of chapter 5 at `speed` [m/s].
pub fn class_b(speed: f64, correlation: Correlation) -> Result<RoadExcitation> {
    Ok(RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        speed,
        correlation,
    )?)
}
