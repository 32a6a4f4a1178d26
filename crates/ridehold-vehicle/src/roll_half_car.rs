//! The single-axle half car in roll with an anti-roll bar, thesis sections 4.1-4.2.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{non_negative, positive};
use crate::system::{add_element, add_grounded, unit};
use crate::{Contact, MechanicalSystem, Output, Quantity, Role, VehicleError, VehicleModel};

/// Lumped parameters of the single-axle half car (Fig. 4.1, Table 4.1), per wheel where they
/// belong to a wheel. All SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RollHalfCarParameters {
    /// Sprung mass $m_s$ \[kg\] carried by the axle (half the body for a half car).
    pub sprung_mass: f64,
    /// Roll inertia $I_x$ of the sprung mass [kg m$^2$].
    pub roll_inertia: f64,
    /// Unsprung mass $m_u$ of each wheel \[kg\].
    pub unsprung_mass: f64,
    /// Tyre vertical stiffness $k_t$ of each wheel \[N/m\].
    pub tyre_stiffness: f64,
    /// Half track $a$ \[m\] (track $t = 2a$).
    pub half_track: f64,
    /// Height $l$ of the driver's head above the centre of gravity \[m\] (Eq. 4.5); zero allowed.
    pub head_height: f64,
    /// Suspension spring stiffness $k_s$ of each wheel \[N/m\].
    pub spring_stiffness: f64,
    /// Suspension damping $c_s$ of each wheel \[N s/m\].
    pub damping: f64,
    /// Anti-roll bar equivalent vertical stiffness $k_r$ \[N/m\]: the bar force is
    /// $F_\text{ARB} = k_r(2a\theta + z_{u,r} - z_{u,l})$ (section 4.2); zero means no bar.
    pub anti_roll_bar_stiffness: f64,
}

/// A validated roll half car. Coordinates $q = [z_{u,r}, z_{u,l}, z_s, \theta]$ (Eq. 4.3); the
/// body point above the right wheel is at $z_s - a\theta$, above the left at $z_s + a\theta$.
/// Road inputs $r_1$ (right) and $r_2$ (left) run in independent tracks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollHalfCar {
    p: RollHalfCarParameters,
}

pub(crate) const NAMES: &[&str] = &[
    "sprung_mass",
    "roll_inertia",
    "unsprung_mass",
    "tyre_stiffness",
    "half_track",
    "head_height",
    "spring_stiffness",
    "damping",
    "anti_roll_bar_stiffness",
];
const DESIGN: &[&str] = &["spring_stiffness", "damping", "anti_roll_bar_stiffness"];

impl RollHalfCar {
    /// Validates and builds a roll half car.
    ///
    /// # Errors
    /// [`VehicleError::NotPositive`] for a mass, inertia, stiffness, damping or half track that is
    /// not positive and finite; [`VehicleError::Negative`] for a negative or non-finite head
    /// height or anti-roll bar stiffness (both may be zero).
    pub fn new(p: RollHalfCarParameters) -> Result<Self, VehicleError> {
        positive("sprung_mass", p.sprung_mass)?;
        positive("roll_inertia", p.roll_inertia)?;
        positive("unsprung_mass", p.unsprung_mass)?;
        positive("tyre_stiffness", p.tyre_stiffness)?;
        positive("half_track", p.half_track)?;
        non_negative("head_height", p.head_height)?;
        positive("spring_stiffness", p.spring_stiffness)?;
        positive("damping", p.damping)?;
        non_negative("anti_roll_bar_stiffness", p.anti_roll_bar_stiffness)?;
        Ok(RollHalfCar { p })
    }

    /// The parameters.
    pub fn parameters(&self) -> &RollHalfCarParameters {
        &self.p
    }

    /// Spring deflections $d_r = z_{u,r} - z_s + a\theta$, $d_l = z_{u,l} - z_s - a\theta$.
    fn deflections(&self) -> (DVector<f64>, DVector<f64>) {
        let a = self.p.half_track;
        let right = DVector::from_column_slice(&[1.0, 0.0, -1.0, a]);
        let left = DVector::from_column_slice(&[0.0, 1.0, -1.0, -a]);
        (right, left)
    }
}

impl VehicleModel for RollHalfCar {
    fn model_name(&self) -> &'static str {
        "half-car-roll"
    }

    fn corners(&self) -> Vec<crate::Corner> {
        vec![crate::Corner {
            spring: "spring_stiffness",
            damper: "damping",
            sprung_mass: 0.5 * self.p.sprung_mass,
            unsprung_mass: self.p.unsprung_mass,
            tyre_stiffness: self.p.tyre_stiffness,
        }]
    }

    /// $(m_s/2 + m_u)g$ on each side: the centre of gravity is on the centre line.
    fn static_wheel_loads(&self) -> Vec<f64> {
        let w = (0.5 * self.p.sprung_mass + self.p.unsprung_mass) * crate::GRAVITY;
        vec![w, w]
    }

    /// $M = \mathrm{diag}[m_u, m_u, m_s, I_x]$, $C$, $K$, $f_1$, $f_2$ of Eq. (4.1), assembled
    /// element by element: two spring-damper struts and the bar acting on $d_r - d_l$.
    fn system(&self) -> MechanicalSystem {
        let p = &self.p;
        let mass = DMatrix::from_diagonal(&DVector::from_vec(vec![
            p.unsprung_mass,
            p.unsprung_mass,
            p.sprung_mass,
            p.roll_inertia,
        ]));
        let (right, left) = self.deflections();
        let mut damping = DMatrix::zeros(4, 4);
        add_element(&mut damping, p.damping, &right);
        add_element(&mut damping, p.damping, &left);
        let mut stiffness = DMatrix::zeros(4, 4);
        add_element(&mut stiffness, p.spring_stiffness, &right);
        add_element(&mut stiffness, p.spring_stiffness, &left);
        add_element(&mut stiffness, p.anti_roll_bar_stiffness, &(&right - &left));
        add_grounded(&mut stiffness, p.tyre_stiffness, 0);
        add_grounded(&mut stiffness, p.tyre_stiffness, 1);
        let mut road_input = DMatrix::zeros(4, 2);
        road_input[(0, 0)] = p.tyre_stiffness;
        road_input[(1, 1)] = p.tyre_stiffness;
        MechanicalSystem {
            mass,
            damping,
            stiffness,
            road_input,
            coordinates: vec!["z_ur", "z_ul", "z_s", "theta"],
        }
    }

    /// $\ddot z_s$ and $l\ddot\theta$ (Eqs. 4.9, 4.10), the tyre loads $k_t(r_1 - z_{u,r})$ and
    /// $k_t(r_2 - z_{u,l})$ (Eq. 4.6) and the suspension deflections $-d_r$, $-d_l$.
    fn outputs(&self) -> Vec<Output> {
        let p = &self.p;
        let (right, left) = self.deflections();
        let kt = p.tyre_stiffness;
        let tyre = |i: usize| Quantity::Kinematic {
            coordinates: unit(4, i) * -kt,
            road: unit(2, i) * kt,
        };
        vec![
            Output {
                name: "vertical_acceleration",
                role: Role::ComfortVertical,
                quantity: Quantity::Acceleration(unit(4, 2)),
            },
            Output {
                name: "roll_acceleration_at_head",
                role: Role::ComfortLateral,
                quantity: Quantity::Acceleration(unit(4, 3) * p.head_height),
            },
            Output {
                name: "tyre_load.right",
                role: Role::TyreLoad(0),
                quantity: tyre(0),
            },
            Output {
                name: "tyre_load.left",
                role: Role::TyreLoad(1),
                quantity: tyre(1),
            },
            Output {
                name: "suspension_deflection.right",
                role: Role::SuspensionDeflection(0),
                quantity: Quantity::Kinematic {
                    coordinates: -right,
                    road: DVector::zeros(2),
                },
            },
            Output {
                name: "suspension_deflection.left",
                role: Role::SuspensionDeflection(1),
                quantity: Quantity::Kinematic {
                    coordinates: -left,
                    road: DVector::zeros(2),
                },
            },
        ]
    }

    fn contacts(&self) -> Vec<Contact> {
        vec![
            Contact {
                wheel: "right",
                track: 0,
                position: 0.0,
                lateral: -self.p.half_track,
            },
            Contact {
                wheel: "left",
                track: 1,
                position: 0.0,
                lateral: self.p.half_track,
            },
        ]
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
            "roll_inertia" => p.roll_inertia,
            "unsprung_mass" => p.unsprung_mass,
            "tyre_stiffness" => p.tyre_stiffness,
            "half_track" => p.half_track,
            "head_height" => p.head_height,
            "spring_stiffness" => p.spring_stiffness,
            "damping" => p.damping,
            "anti_roll_bar_stiffness" => p.anti_roll_bar_stiffness,
            _ => return Err(self.unknown(name)),
        })
    }

    fn with_parameter(&self, name: &str, value: f64) -> Result<Self, VehicleError> {
        let mut p = self.p;
        match name {
            "sprung_mass" => p.sprung_mass = value,
            "roll_inertia" => p.roll_inertia = value,
            "unsprung_mass" => p.unsprung_mass = value,
            "tyre_stiffness" => p.tyre_stiffness = value,
            "half_track" => p.half_track = value,
            "head_height" => p.head_height = value,
            "spring_stiffness" => p.spring_stiffness = value,
            "damping" => p.damping = value,
            "anti_roll_bar_stiffness" => p.anti_roll_bar_stiffness = value,
            _ => return Err(self.unknown(name)),
        }
        RollHalfCar::new(p)
    }

    fn sensitivity(&self, name: &str) -> Result<(DMatrix<f64>, DMatrix<f64>), VehicleError> {
        // The bar may be zero, so the generic difference quotient does not apply: assemble.
        let (right, left) = self.deflections();
        let mut dc = DMatrix::zeros(4, 4);
        let mut dk = DMatrix::zeros(4, 4);
        match name {
            "spring_stiffness" => {
                add_element(&mut dk, 1.0, &right);
                add_element(&mut dk, 1.0, &left);
            }
            "damping" => {
                add_element(&mut dc, 1.0, &right);
                add_element(&mut dc, 1.0, &left);
            }
            "anti_roll_bar_stiffness" => add_element(&mut dk, 1.0, &(&right - &left)),
            _ => return Err(self.unknown(name)),
        }
        Ok((dc, dk))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Table 4.1 with k_s = 10 kN/m, c_s = 1000 N s/m and the bar `kr`.
    fn table_4_1(kr: f64) -> RollHalfCar {
        crate::thesis::table_4_1(10e3, 1000.0, kr).unwrap()
    }

    #[test]
    fn matrices_match_eq_4_1() {
        let car = table_4_1(7500.0);
        let s = car.system();
        let (a, ks, kr, kt, cs) = (1.25, 10e3, 7500.0, 110e3, 1000.0);
        #[rustfmt::skip]
        let k = DMatrix::from_row_slice(4, 4, &[
            kt + ks + kr, -kr, -ks, a * ks + 2.0 * a * kr,
            -kr, kt + ks + kr, -ks, -a * ks - 2.0 * a * kr,
            -ks, -ks, 2.0 * ks, 0.0,
            a * ks + 2.0 * a * kr, -a * ks - 2.0 * a * kr, 0.0, 2.0 * a * a * ks + 4.0 * a * a * kr,
        ]);
        #[rustfmt::skip]
        let c = DMatrix::from_row_slice(4, 4, &[
            cs, 0.0, -cs, a * cs,
            0.0, cs, -cs, -a * cs,
            -cs, -cs, 2.0 * cs, 0.0,
            a * cs, -a * cs, 0.0, 2.0 * a * a * cs,
        ]);
        assert_relative_eq!(s.stiffness, k, epsilon = 1e-9);
        assert_relative_eq!(s.damping, c, epsilon = 1e-9);
    }

    #[test]
    fn zero_bar_is_allowed_negative_is_not() {
        assert!(RollHalfCar::new(RollHalfCarParameters {
            anti_roll_bar_stiffness: 0.0,
            ..*table_4_1(0.0).parameters()
        })
        .is_ok());
        let bad = RollHalfCarParameters {
            anti_roll_bar_stiffness: -1.0,
            ..*table_4_1(0.0).parameters()
        };
        assert!(
            matches!(RollHalfCar::new(bad), Err(VehicleError::Negative { ref field, .. }) if field == "anti_roll_bar_stiffness")
        );
        let bad = RollHalfCarParameters {
            half_track: 0.0,
            ..*table_4_1(0.0).parameters()
        };
        assert!(
            matches!(RollHalfCar::new(bad), Err(VehicleError::NotPositive { ref field, .. }) if field == "half_track")
        );
    }

    #[test]
    fn sensitivity_matches_difference_of_systems() {
        let car = table_4_1(7500.0);
        for name in DESIGN {
            let (dc, dk) = car.sensitivity(name).unwrap();
            let v = car.parameter(name).unwrap();
            let s1 = car.with_parameter(name, v + 3.0).unwrap().system();
            let s0 = car.system();
            assert_relative_eq!((s1.damping - s0.damping) / 3.0, dc, epsilon = 1e-9);
            assert_relative_eq!((s1.stiffness - s0.stiffness) / 3.0, dk, epsilon = 1e-9);
        }
    }
}
