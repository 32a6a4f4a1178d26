//! The quarter car model (QCM), thesis section 3.1.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::positive;
use crate::system::{add_element, unit};
use crate::{Contact, MechanicalSystem, Output, Quantity, Role, VehicleError, VehicleModel};

/// Lumped parameters of a quarter car (Fig. 3.1). All SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuarterCarParameters {
    /// Sprung mass $m_s$ \[kg\] (a quarter of the body).
    pub sprung_mass: f64,
    /// Unsprung mass $m_u$ \[kg\] (wheel, hub, arms).
    pub unsprung_mass: f64,
    /// Tyre vertical stiffness $k_t$ \[N/m\].
    pub tyre_stiffness: f64,
    /// Suspension spring stiffness $k_s$ \[N/m\] at the wheel.
    pub spring_stiffness: f64,
    /// Suspension damping $c_s$ \[N s/m\] at the wheel.
    pub damping: f64,
}

/// A validated quarter car: $m_s\ddot z_s + c_s(\dot z_s-\dot z_u) + k_s(z_s-z_u) = 0$,
/// $m_u\ddot z_u - c_s(\dot z_s-\dot z_u) - k_s(z_s-z_u) + k_t z_u = k_t r$ (Eqs. 3.1, 3.2).
///
/// Coordinates $q = [z_s, z_u]$.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuarterCar {
    p: QuarterCarParameters,
}

pub(crate) const NAMES: &[&str] = &[
    "sprung_mass",
    "unsprung_mass",
    "tyre_stiffness",
    "spring_stiffness",
    "damping",
];
const DESIGN: &[&str] = &["spring_stiffness", "damping"];

impl QuarterCar {
    /// Validates and builds a quarter car.
    ///
    /// # Errors
    /// [`VehicleError::NotPositive`] for any parameter that is not positive and finite.
    pub fn new(p: QuarterCarParameters) -> Result<Self, VehicleError> {
        positive("sprung_mass", p.sprung_mass)?;
        positive("unsprung_mass", p.unsprung_mass)?;
        positive("tyre_stiffness", p.tyre_stiffness)?;
        positive("spring_stiffness", p.spring_stiffness)?;
        positive("damping", p.damping)?;
        Ok(QuarterCar { p })
    }

    /// The parameters.
    pub fn parameters(&self) -> &QuarterCarParameters {
        &self.p
    }
}

impl VehicleModel for QuarterCar {
    fn model_name(&self) -> &'static str {
        "quarter-car"
    }

    fn corners(&self) -> Vec<crate::Corner> {
        vec![crate::Corner {
            spring: "spring_stiffness",
            damper: "damping",
            sprung_mass: self.p.sprung_mass,
            unsprung_mass: self.p.unsprung_mass,
            tyre_stiffness: self.p.tyre_stiffness,
        }]
    }

    /// $(m_s + m_u)g$.
    fn static_wheel_loads(&self) -> Vec<f64> {
        vec![(self.p.sprung_mass + self.p.unsprung_mass) * crate::GRAVITY]
    }

    /// $M = \mathrm{diag}[m_s, m_u]$, $C$, $K$ and $F = [0, k_t]^T$ of Eq. (3.3).
    fn system(&self) -> MechanicalSystem {
        let p = &self.p;
        let mut mass = DMatrix::zeros(2, 2);
        mass[(0, 0)] = p.sprung_mass;
        mass[(1, 1)] = p.unsprung_mass;
        let suspension = unit(2, 0) - unit(2, 1); // z_s - z_u
        let mut damping = DMatrix::zeros(2, 2);
        add_element(&mut damping, p.damping, &suspension);
        let mut stiffness = DMatrix::zeros(2, 2);
        add_element(&mut stiffness, p.spring_stiffness, &suspension);
        add_element(&mut stiffness, p.tyre_stiffness, &unit(2, 1));
        let mut road_input = DMatrix::zeros(2, 1);
        road_input[(1, 0)] = p.tyre_stiffness;
        MechanicalSystem {
            mass,
            damping,
            stiffness,
            road_input,
            coordinates: vec!["z_s", "z_u"],
        }
    }

    /// Body acceleration $\ddot z_s$ (Eq. 3.6), tyre load $k_t(r - z_u)$ (Eq. 3.7) and
    /// suspension deflection $z_s - z_u$.
    fn outputs(&self) -> Vec<Output> {
        let kt = self.p.tyre_stiffness;
        vec![
            Output {
                name: "body_acceleration",
                role: Role::ComfortVertical,
                quantity: Quantity::Acceleration(unit(2, 0)),
            },
            Output {
                name: "tyre_load",
                role: Role::TyreLoad(0),
                quantity: Quantity::Kinematic {
                    coordinates: DVector::from_vec(vec![0.0, -kt]),
                    road: DVector::from_vec(vec![kt]),
                },
            },
            Output {
                name: "suspension_deflection",
                role: Role::SuspensionDeflection(0),
                quantity: Quantity::Kinematic {
                    coordinates: unit(2, 0) - unit(2, 1),
                    road: DVector::zeros(1),
                },
            },
        ]
    }

    fn contacts(&self) -> Vec<Contact> {
        vec![Contact {
            wheel: "wheel",
            track: 0,
            position: 0.0,
            lateral: 0.0,
        }]
    }

    fn parameter_names(&self) -> &'static [&'static str] {
        NAMES
    }

    fn design_parameters(&self) -> &'static [&'static str] {
        DESIGN
    }

    fn parameter(&self, name: &str) -> Result<f64, VehicleError> {
        let p = &self.p;
        Ok(match name {
            "sprung_mass" => p.sprung_mass,
            "unsprung_mass" => p.unsprung_mass,
            "tyre_stiffness" => p.tyre_stiffness,
            "spring_stiffness" => p.spring_stiffness,
            "damping" => p.damping,
            _ => return Err(self.unknown(name)),
        })
    }

    fn with_parameter(&self, name: &str, value: f64) -> Result<Self, VehicleError> {
        let mut p = self.p;
        match name {
            "sprung_mass" => p.sprung_mass = value,
            "unsprung_mass" => p.unsprung_mass = value,
            "tyre_stiffness" => p.tyre_stiffness = value,
            "spring_stiffness" => p.spring_stiffness = value,
            "damping" => p.damping = value,
            _ => return Err(self.unknown(name)),
        }
        QuarterCar::new(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The section 3.5 QCM with k_s = 16 kN/m, c_s = 1200 N s/m.
    fn section_3_5() -> QuarterCar {
        crate::thesis::section_3_5(16e3, 1200.0).unwrap()
    }

    #[test]
    fn matrices_match_eq_3_3() {
        let s = section_3_5().system();
        let (ks, kt, cs) = (16e3, 150e3, 1200.0);
        let k = DMatrix::from_row_slice(2, 2, &[ks, -ks, -ks, ks + kt]);
        let c = DMatrix::from_row_slice(2, 2, &[cs, -cs, -cs, cs]);
        assert_relative_eq!(s.stiffness, k, max_relative = 1e-15);
        assert_relative_eq!(s.damping, c, max_relative = 1e-15);
        assert_relative_eq!(s.road_input[(1, 0)], kt);
        assert_relative_eq!(s.mass[(0, 0)], 250.0);
    }

    #[test]
    fn new_rejects_zero_damping() {
        let mut p = *section_3_5().parameters();
        p.damping = 0.0;
        assert!(
            matches!(QuarterCar::new(p), Err(VehicleError::NotPositive { ref field, .. }) if field == "damping")
        );
        p.damping = f64::NAN;
        assert!(matches!(
            QuarterCar::new(p),
            Err(VehicleError::NotPositive { .. })
        ));
    }

    #[test]
    fn parameters_by_name_round_trip() {
        let q = section_3_5();
        for name in NAMES {
            let v = q.parameter(name).unwrap();
            let q2 = q.with_parameter(name, 2.0 * v).unwrap();
            assert_relative_eq!(q2.parameter(name).unwrap(), 2.0 * v);
        }
        assert!(matches!(
            q.parameter("mass"),
            Err(VehicleError::UnknownParameter { .. })
        ));
        assert!(matches!(
            q.with_parameter("spring_stiffness", -1.0),
            Err(VehicleError::NotPositive { .. })
        ));
    }

    #[test]
    fn sensitivity_is_the_element_matrix() {
        let (dc, dk) = section_3_5().sensitivity("damping").unwrap();
        assert_relative_eq!(
            dc,
            DMatrix::from_row_slice(2, 2, &[1.0, -1.0, -1.0, 1.0]),
            epsilon = 1e-12
        );
        assert_relative_eq!(dk.norm(), 0.0);
        assert!(matches!(
            section_3_5().sensitivity("sprung_mass"),
            Err(VehicleError::UnknownParameter { .. })
        ));
    }
}
