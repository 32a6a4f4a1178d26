//! The quarter-car reference of each model: the QCM closed-form optima (Eqs. 3.30, 3.34, 3.35)
//! of every axle with the sprung-mass split of Eqs. (5.22), (5.23).

use ridehold_response::Index;
use ridehold_vehicle::closed_form::quarter_car as qc;
use ridehold_vehicle::VehicleModel;

use crate::OptimError;

/// One equivalent quarter car: which spring and damper parameter it stands for, and its masses.
#[derive(Debug, Clone, PartialEq)]
pub struct EquivalentQuarterCar {
    /// Name of the spring parameter it sets (`front.spring_stiffness`, ...).
    pub spring: String,
    /// Name of the damper parameter it sets.
    pub damper: String,
    /// Sprung mass $m_{s,i}$ \[kg\] carried by the corner.
    pub sprung_mass: f64,
    /// Unsprung mass \[kg\].
    pub unsprung_mass: f64,
    /// Tyre stiffness \[N/m\].
    pub tyre_stiffness: f64,
}

/// The equivalent quarter cars of a model: itself for the QCM; one corner with $m_s/2$ for the
/// roll half car; front and rear with $m_{s,f} = m_sb_1/L$, $m_{s,r} = m_sb_2/L$ (Eqs. 5.22,
/// 5.23) for the pitch half car.
///
/// # Errors
/// [`OptimError::Vehicle`] if the model lacks a parameter these need.
pub fn equivalent_quarter_cars<V: VehicleModel>(
    v: &V,
) -> Result<Vec<EquivalentQuarterCar>, OptimError> {
    let p = |n: &str| v.parameter(n);
    Ok(match v.model_name() {
        "half-car-roll" => vec![EquivalentQuarterCar {
            spring: "spring_stiffness".into(),
            damper: "damping".into(),
            sprung_mass: p("sprung_mass")? / 2.0,
            unsprung_mass: p("unsprung_mass")?,
            tyre_stiffness: p("tyre_stiffness")?,
        }],
        "half-car-pitch" => {
            let (b1, b2, ms) = (
                p("cg_to_rear_axle")?,
                p("cg_to_front_axle")?,
                p("sprung_mass")?,
            );
            let l = b1 + b2;
            vec![
                EquivalentQuarterCar {
                    spring: "front.spring_stiffness".into(),
                    damper: "front.damping".into(),
                    sprung_mass: ms * b1 / l,
                    unsprung_mass: p("front.unsprung_mass")?,
                    tyre_stiffness: p("front.tyre_stiffness")?,
                },
                EquivalentQuarterCar {
                    spring: "rear.spring_stiffness".into(),
                    damper: "rear.damping".into(),
                    sprung_mass: ms * b2 / l,
                    unsprung_mass: p("rear.unsprung_mass")?,
                    tyre_stiffness: p("rear.tyre_stiffness")?,
                },
            ]
        }
        _ => vec![EquivalentQuarterCar {
            spring: "spring_stiffness".into(),
            damper: "damping".into(),
            sprung_mass: p("sprung_mass")?,
            unsprung_mass: p("unsprung_mass")?,
            tyre_stiffness: p("tyre_stiffness")?,
        }],
    })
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
                if *name == c.spring {
                    return Ok(match index {
                        Index::RoadHolding => qc::road_holding_optimal_stiffness(ms, mu, kt),
                        Index::Comfort => v.parameter(name)?,
                    });
                }
                if *name == c.damper {
                    return Ok(match index {
                        Index::RoadHolding => qc::road_holding_optimal_damping(ms, mu, kt),
                        Index::Comfort => {
                            qc::comfort_optimal_damping(ms, mu, kt, v.parameter(&c.spring)?)
                        }
                    });
                }
            }
            Ok(v.parameter(name)?)
        })
        .collect()
}
