//! The thesis vehicles used by several tables and figures, built once here.

use anyhow::Result;
use ridehold_vehicle::closed_form::quarter_car as qc;
use ridehold_vehicle::{AxleParameters, PitchHalfCar, PitchHalfCarParameters};

/// Table 5.1's symmetric car with the comfort springs $\pi^2 m_{s,i}$ of Eq. (5.24) and the
/// QCM comfort dampers (the start of the comfort studies); head height 0.6 m (Table 4.1).
pub fn table_5_1_comfort() -> Result<PitchHalfCar> {
    let k = std::f64::consts::PI.powi(2) * 300.0;
    let axle = AxleParameters {
        unsprung_mass: 40.0,
        tyre_stiffness: 110e3,
        spring_stiffness: k,
        damping: 500.0,
    };
    Ok(PitchHalfCar::new(PitchHalfCarParameters {
        sprung_mass: 600.0,
        pitch_inertia: 1100.0,
        cg_to_front_axle: 1.25,
        cg_to_rear_axle: 1.25,
        head_height: 0.6,
        front: axle,
        rear: axle,
    })?)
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

/// The Table 5.2 car (b2 = L - b1 = 1.538 m, errata E9; l = 0.6 m) with the given rates.
pub fn table_5_2(kf: f64, cf: f64, kr: f64, cr: f64) -> Result<PitchHalfCar> {
    let ax = |mu: f64, kt: f64, k: f64, c: f64| AxleParameters {
        unsprung_mass: mu,
        tyre_stiffness: kt,
        spring_stiffness: k,
        damping: c,
    };
    Ok(PitchHalfCar::new(PitchHalfCarParameters {
        sprung_mass: 600.0,
        pitch_inertia: 1100.0,
        cg_to_front_axle: 1.538,
        cg_to_rear_axle: 1.062,
        head_height: 0.6,
        front: ax(26.0, 105e3, kf, cf),
        rear: ax(56.0, 121e3, kr, cr),
    })?)
}
