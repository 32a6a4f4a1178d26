//! The two-axle half car in pitch, thesis section 5.1.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{count, finite, non_negative, positive};
use crate::system::{add_element, add_grounded, unit};
use crate::{Contact, MechanicalSystem, Output, Quantity, Role, VehicleError, VehicleModel};

/// One axle of the pitch half car (per side of the vehicle). All SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxleParameters {
    /// Unsprung mass $m_f$ or $m_r$ \[kg\].
    pub unsprung_mass: f64,
    /// Tyre vertical stiffness $k_{tf}$ or $k_{tr}$ \[N/m\].
    pub tyre_stiffness: f64,
    /// Suspension spring stiffness $k_f$ or $k_r$ \[N/m\] at the wheel.
    pub spring_stiffness: f64,
    /// Suspension damping $c_f$ or $c_r$ \[N s/m\] at the wheel.
    pub damping: f64,
}

/// Lumped parameters of the two-axle half car (Fig. 5.1, Tables 5.1, 5.2). All SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitchHalfCarParameters {
    /// Sprung mass $m_s$ \[kg\] (half the body).
    pub sprung_mass: f64,
    /// Pitch inertia $I_y$ of the sprung mass [kg m$^2$].
    pub pitch_inertia: f64,
    /// Distance $b_2$ from the centre of gravity to the front axle \[m\].
    pub cg_to_front_axle: f64,
    /// Distance $b_1$ from the centre of gravity to the rear axle \[m\].
    pub cg_to_rear_axle: f64,
    /// Height $l$ of the driver's head above the centre of gravity \[m\] (Eq. 5.6); zero allowed.
    pub head_height: f64,
    /// Position $x_h$ of the head ahead of the centre of gravity \[m\] (negative behind it; 0,
    /// above the centre of gravity, as in the thesis, when a file does not give it): the body
    /// point whose vertical acceleration is the comfort output, $\ddot z_s - x_h\ddot\theta$.
    #[serde(default)]
    pub head_ahead: f64,
    /// The front axle.
    pub front: AxleParameters,
    /// The rear axle.
    pub rear: AxleParameters,
}

/// A validated pitch half car. Coordinates $q = [z_f, z_r, z_s, \theta]$; the body point above
/// the front axle is at $z_s - b_2\theta$, above the rear at $z_s + b_1\theta$ (Eqs. 5.1-5.4).
/// Both wheels run in one track: the rear sees the front's road $t_d = L/V$ later.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchHalfCar {
    p: PitchHalfCarParameters,
}

pub(crate) const NAMES: &[&str] = &[
    "sprung_mass",
    "pitch_inertia",
    "cg_to_front_axle",
    "cg_to_rear_axle",
    "head_height",
    "head_ahead",
    "front.unsprung_mass",
    "front.tyre_stiffness",
    "front.spring_stiffness",
    "front.damping",
    "rear.unsprung_mass",
    "rear.tyre_stiffness",
    "rear.spring_stiffness",
    "rear.damping",
];
const DESIGN: &[&str] = &[
    "front.spring_stiffness",
    "front.damping",
    "rear.spring_stiffness",
    "rear.damping",
];

fn check_axle(names: [&str; 4], a: &AxleParameters) -> Result<(), VehicleError> {
    positive(names[0], a.unsprung_mass)?;
    positive(names[1], a.tyre_stiffness)?;
    positive(names[2], a.spring_stiffness)?;
    positive(names[3], a.damping)?;
    Ok(())
}

impl PitchHalfCar {
    /// Validates and builds a pitch half car.
    ///
    /// # Errors
    /// [`VehicleError::NotPositive`] for a mass, inertia, stiffness, damping or axle distance
    /// that is not positive and finite; [`VehicleError::Negative`] for a negative head height.
    pub fn new(p: PitchHalfCarParameters) -> Result<Self, VehicleError> {
        positive("sprung_mass", p.sprung_mass)?;
        positive("pitch_inertia", p.pitch_inertia)?;
        positive("cg_to_front_axle", p.cg_to_front_axle)?;
        positive("cg_to_rear_axle", p.cg_to_rear_axle)?;
        non_negative("head_height", p.head_height)?;
        finite("head_ahead", p.head_ahead)?;
        check_axle(
            [
                "front.unsprung_mass",
                "front.tyre_stiffness",
                "front.spring_stiffness",
                "front.damping",
            ],
            &p.front,
        )?;
        check_axle(
            [
                "rear.unsprung_mass",
                "rear.tyre_stiffness",
                "rear.spring_stiffness",
                "rear.damping",
            ],
            &p.rear,
        )?;
        Ok(PitchHalfCar { p })
    }

    /// The parameters.
    pub fn parameters(&self) -> &PitchHalfCarParameters {
        &self.p
    }

    /// Wheelbase $L = b_1 + b_2$ \[m\].
    pub fn wheelbase(&self) -> f64 {
        self.p.cg_to_front_axle + self.p.cg_to_rear_axle
    }

    /// Spring deflections $d_f = z_f - z_s + b_2\theta$ and $d_r = z_r - z_s - b_1\theta$.
    fn deflections(&self) -> (DVector<f64>, DVector<f64>) {
        let front = DVector::from_column_slice(&[1.0, 0.0, -1.0, self.p.cg_to_front_axle]);
        let rear = DVector::from_column_slice(&[0.0, 1.0, -1.0, -self.p.cg_to_rear_axle]);
        (front, rear)
    }

    fn field(&mut self, name: &str) -> Option<&mut f64> {
        let p = &mut self.p;
        Some(match name {
            "sprung_mass" => &mut p.sprung_mass,
            "pitch_inertia" => &mut p.pitch_inertia,
            "cg_to_front_axle" => &mut p.cg_to_front_axle,
            "cg_to_rear_axle" => &mut p.cg_to_rear_axle,
            "head_height" => &mut p.head_height,
            "head_ahead" => &mut p.head_ahead,
            "front.unsprung_mass" => &mut p.front.unsprung_mass,
            "front.tyre_stiffness" => &mut p.front.tyre_stiffness,
            "front.spring_stiffness" => &mut p.front.spring_stiffness,
            "front.damping" => &mut p.front.damping,
            "rear.unsprung_mass" => &mut p.rear.unsprung_mass,
            "rear.tyre_stiffness" => &mut p.rear.tyre_stiffness,
            "rear.spring_stiffness" => &mut p.rear.spring_stiffness,
            "rear.damping" => &mut p.rear.damping,
            _ => return None,
        })
    }
}

impl VehicleModel for PitchHalfCar {
    fn model_name(&self) -> &'static str {
        "half-car-pitch"
    }

    fn corners(&self) -> Vec<crate::Corner> {
        let (p, l) = (&self.p, self.wheelbase());
        vec![
            crate::Corner {
                spring: "front.spring_stiffness",
                damper: "front.damping",
                sprung_mass: p.sprung_mass * p.cg_to_rear_axle / l,
                unsprung_mass: p.front.unsprung_mass,
                tyre_stiffness: p.front.tyre_stiffness,
            },
            crate::Corner {
                spring: "rear.spring_stiffness",
                damper: "rear.damping",
                sprung_mass: p.sprung_mass * p.cg_to_front_axle / l,
                unsprung_mass: p.rear.unsprung_mass,
                tyre_stiffness: p.rear.tyre_stiffness,
            },
        ]
    }

    /// Front $(m_sb_1/L + m_f)g$, rear $(m_sb_2/L + m_r)g$ (lever rule; $b_2$ is the distance
    /// from the centre of gravity to the front axle, $b_1$ to the rear).
    fn static_wheel_loads(&self) -> Vec<f64> {
        let (p, l) = (&self.p, self.wheelbase());
        vec![
            (p.sprung_mass * p.cg_to_rear_axle / l + p.front.unsprung_mass) * crate::GRAVITY,
            (p.sprung_mass * p.cg_to_front_axle / l + p.rear.unsprung_mass) * crate::GRAVITY,
        ]
    }

    /// $M = \mathrm{diag}[m_f, m_r, m_s, I_y]$, $C$, $K$, $f_1$, $f_2$ of Eq. (5.5).
    fn system(&self) -> MechanicalSystem {
        let p = &self.p;
        let mass = DMatrix::from_diagonal(&DVector::from_vec(vec![
            p.front.unsprung_mass,
            p.rear.unsprung_mass,
            p.sprung_mass,
            p.pitch_inertia,
        ]));
        let (front, rear) = self.deflections();
        let mut damping = DMatrix::zeros(4, 4);
        add_element(&mut damping, p.front.damping, &front);
        add_element(&mut damping, p.rear.damping, &rear);
        let mut stiffness = DMatrix::zeros(4, 4);
        add_element(&mut stiffness, p.front.spring_stiffness, &front);
        add_element(&mut stiffness, p.rear.spring_stiffness, &rear);
        add_grounded(&mut stiffness, p.front.tyre_stiffness, 0);
        add_grounded(&mut stiffness, p.rear.tyre_stiffness, 1);
        let mut road_input = DMatrix::zeros(4, 2);
        road_input[(0, 0)] = p.front.tyre_stiffness;
        road_input[(1, 1)] = p.rear.tyre_stiffness;
        MechanicalSystem {
            mass,
            damping,
            stiffness,
            road_input,
            coordinates: vec!["z_f", "z_r", "z_s", "theta"],
        }
    }

    /// $\ddot z_s - x_h\ddot\theta$ at the head ($\ddot z_s$ of Eq. 5.6 for the thesis's head
    /// above the centre of gravity), $l\ddot\theta$ (Eq. 5.6), the tyre loads $k_{tf}(r_1 - z_f)$ and
    /// $k_{tr}(r_2 - z_r)$ (Eq. 5.7) and the suspension deflections $-d_f$, $-d_r$.
    fn outputs(&self) -> Vec<Output> {
        let p = &self.p;
        let (front, rear) = self.deflections();
        let tyre = |i: usize, kt: f64| Quantity::Kinematic {
            coordinates: unit(4, i) * -kt,
            road: unit(2, i) * kt,
        };
        vec![
            Output {
                name: "vertical_acceleration",
                role: Role::ComfortVertical,
                quantity: Quantity::Acceleration(unit(4, 2) - unit(4, 3) * p.head_ahead),
            },
            Output {
                name: "pitch_acceleration_at_head",
                role: Role::ComfortForeAft,
                quantity: Quantity::Acceleration(unit(4, 3) * p.head_height),
            },
            Output {
                name: "tyre_load.front",
                role: Role::TyreLoad(0),
                quantity: tyre(0, p.front.tyre_stiffness),
            },
            Output {
                name: "tyre_load.rear",
                role: Role::TyreLoad(1),
                quantity: tyre(1, p.rear.tyre_stiffness),
            },
            Output {
                name: "suspension_deflection.front",
                role: Role::SuspensionDeflection(0),
                quantity: Quantity::Kinematic {
                    coordinates: -front,
                    road: DVector::zeros(2),
                },
            },
            Output {
                name: "suspension_deflection.rear",
                role: Role::SuspensionDeflection(1),
                quantity: Quantity::Kinematic {
                    coordinates: -rear,
                    road: DVector::zeros(2),
                },
            },
        ]
    }

    fn contacts(&self) -> Vec<Contact> {
        vec![
            Contact {
                wheel: "front",
                track: 0,
                position: self.p.cg_to_front_axle,
                lateral: 0.0,
            },
            Contact {
                wheel: "rear",
                track: 0,
                position: -self.p.cg_to_rear_axle,
                lateral: 0.0,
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
        let mut copy = *self;
        copy.field(name)
            .map(|v| *v)
            .ok_or_else(|| self.unknown(name))
    }

    fn with_parameter(&self, name: &str, value: f64) -> Result<Self, VehicleError> {
        self.with_parameters(&[name], &[value])
    }

    /// Sets every named field, then validates once.
    fn with_parameters(&self, names: &[&str], values: &[f64]) -> Result<Self, VehicleError> {
        count(names, values)?;
        let mut copy = *self;
        for (name, &value) in names.iter().zip(values) {
            match copy.field(name) {
                Some(v) => *v = value,
                None => return Err(self.unknown(name)),
            }
        }
        PitchHalfCar::new(copy.p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn asymmetric() -> PitchHalfCar {
        crate::thesis::table_5_2_road_holding().unwrap()
    }

    /// The lever rule against the stiffness matrix: the static deflection under the weights,
    /// $Kq_0 = -g[m_f, m_r, m_s, 0]^T$, compresses each tyre by $-z_{u,0}$, so its load is
    /// $-k_tz_{u,0}$.
    #[test]
    fn static_wheel_loads_match_the_static_deflection_of_k() {
        let car = asymmetric();
        let s = car.system();
        let p = car.parameters();
        let weights = nalgebra::DVector::from_vec(vec![
            -p.front.unsprung_mass * crate::GRAVITY,
            -p.rear.unsprung_mass * crate::GRAVITY,
            -p.sprung_mass * crate::GRAVITY,
            0.0,
        ]);
        let q0 = s.stiffness.clone().lu().solve(&weights).unwrap();
        let loads = car.static_wheel_loads();
        assert_relative_eq!(
            loads[0],
            -p.front.tyre_stiffness * q0[0],
            max_relative = 1e-12
        );
        assert_relative_eq!(
            loads[1],
            -p.rear.tyre_stiffness * q0[1],
            max_relative = 1e-12
        );
    }

    #[test]
    fn matrices_match_eq_5_5() {
        let car = asymmetric();
        let s = car.system();
        let (b1, b2) = (1.062, 1.538);
        let (kf, kr, ktf, ktr) = (8497.0, 14944.0, 105e3, 121e3);
        let (cf, cr) = (1440.0, 2125.0);
        #[rustfmt::skip]
        let k = DMatrix::from_row_slice(4, 4, &[
            ktf + kf, 0.0, -kf, b2 * kf,
            0.0, ktr + kr, -kr, -b1 * kr,
            -kf, -kr, kf + kr, b1 * kr - b2 * kf,
            b2 * kf, -b1 * kr, b1 * kr - b2 * kf, b2 * b2 * kf + b1 * b1 * kr,
        ]);
        #[rustfmt::skip]
        let c = DMatrix::from_row_slice(4, 4, &[
            cf, 0.0, -cf, b2 * cf,
            0.0, cr, -cr, -b1 * cr,
            -cf, -cr, cf + cr, b1 * cr - b2 * cf,
            b2 * cf, -b1 * cr, b1 * cr - b2 * cf, b2 * b2 * cf + b1 * b1 * cr,
        ]);
        assert_relative_eq!(s.stiffness, k, epsilon = 1e-9);
        assert_relative_eq!(s.damping, c, epsilon = 1e-9);
        assert_relative_eq!(car.wheelbase(), 2.6, epsilon = 1e-12);
    }

    #[test]
    fn named_parameters_and_errors() {
        let car = asymmetric();
        assert_relative_eq!(car.parameter("rear.damping").unwrap(), 2125.0);
        let c2 = car
            .with_parameter("front.spring_stiffness", 9000.0)
            .unwrap();
        assert_relative_eq!(c2.parameters().front.spring_stiffness, 9000.0);
        assert!(
            matches!(car.with_parameter("front.damping", 0.0), Err(VehicleError::NotPositive { ref field, .. }) if field == "front.damping")
        );
        assert!(matches!(
            car.parameter("middle.damping"),
            Err(VehicleError::UnknownParameter { .. })
        ));
        for name in DESIGN {
            let (dc, dk) = car.sensitivity(name).unwrap();
            assert!(dc.norm() + dk.norm() > 0.5);
        }
    }
}
