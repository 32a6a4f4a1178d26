//! The quarter-car reference of each model: the QCM closed-form optima (Eqs. 3.30, 3.34, 3.35)
//! of every axle with the sprung-mass split of Eqs. (5.22), (5.23).

use ridehold_response::Index;
use ridehold_vehicle::closed_form::quarter_car as qc;
use ridehold_vehicle::{Corner, VehicleModel};

use crate::OptimError;

/// The equivalent quarter cars of a model ([`VehicleModel::corners`]).
///
/// # Errors
/// None today; kept fallible for models whose corners need validation.
pub fn equivalent_quarter_cars<V: VehicleModel>(v: &V) -> Result<Vec<Corner>, OptimError> {
    Ok(v.corners())
}

/// The comfort reference spring of a corner carrying `sprung_mass` \[kg\]: a body frequency of
/// 0.5 Hz, $k = m_{s,i}(2\pi\cdot0.5)^2 = \pi^2m_{s,i}$ \[N/m\] (Eq. 5.24).
pub fn comfort_reference_spring(sprung_mass: f64) -> f64 {
    std::f64::consts::PI.powi(2) * sprung_mass
}

/// The QCM optimum of `index` for each named parameter, corner by corner: for road holding the
/// spring of Eq. (3.34) and the damper of (3.35); for comfort the damper of (3.30) for the
/// vehicle's *current* spring (the comfort-optimal spring is zero, Eq. 3.29, so springs keep their
/// value). Parameters the QCM says nothing about (an anti-roll bar) keep their value.
///
/// # Errors
/// [`OptimError::Vehicle`] for unknown names.
pub fn qcm_optimum<V: VehicleModel>(
    v: &V,
    index: Index,
    names: &[String],
) -> Result<Vec<f64>, OptimError> {
    let corners = equivalent_quarter_cars(v)?;
    names
        .iter()
        .map(|name| {
            for c in &corners {
                let (ms, mu, kt) = (c.sprung_mass, c.unsprung_mass, c.tyre_stiffness);
                if name == c.spring {
                    return Ok(match index {
                        Index::RoadHolding => qc::road_holding_optimal_stiffness(ms, mu, kt),
                        Index::Comfort | Index::ComfortIso2631 => v.parameter(name)?,
                    });
                }
                if name == c.damper {
                    return Ok(match index {
                        Index::RoadHolding => qc::road_holding_optimal_damping(ms, mu, kt),
                        Index::Comfort | Index::ComfortIso2631 => {
                            qc::comfort_optimal_damping(ms, mu, kt, v.parameter(c.spring)?)
                        }
                    });
                }
            }
            Ok(v.parameter(name)?)
        })
        .collect()
}
