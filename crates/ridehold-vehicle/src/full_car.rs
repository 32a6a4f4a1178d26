//! The full vehicle: seven degrees of freedom, an anti-roll bar on each axle, four wheels on two
//! road tracks (beyond the thesis, which splits the car into half cars).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{count, finite, non_negative, positive};
use crate::system::{add_element, unit};
use crate::{Contact, MechanicalSystem, Output, Quantity, Role, VehicleError, VehicleModel};

/// One axle of the full car; every value is per wheel and the same left and right. All SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FullCarAxle {
    /// Half track $t$ \[m\]: the wheels are at $y = \pm t$ from the centre line.
    pub half_track: f64,
    /// Unsprung mass $m_u$ of each wheel \[kg\].
    pub unsprung_mass: f64,
    /// Tyre vertical stiffness $k_t$ of each wheel \[N/m\].
    pub tyre_stiffness: f64,
    /// Suspension spring stiffness $k$ of each wheel, as a wheel rate \[N/m\].
    pub spring_stiffness: f64,
    /// Suspension damping $c$ of each wheel, at the wheel \[N s/m\].
    pub damping: f64,
    /// Anti-roll bar rate $k_b$ \[N/m\], with the roll half car's convention: potential energy
    /// $\tfrac12k_b(d_\text{left} - d_\text{right})^2$ in the axle's two suspension deflections;
    /// zero means no bar.
    pub anti_roll_bar_stiffness: f64,
}

/// Lumped parameters of the full car. All SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FullCarParameters {
    /// Sprung mass $m_s$ \[kg\] (the whole body).
    pub sprung_mass: f64,
    /// Pitch inertia $I_y$ of the body about its centre of gravity [kg m$^2$].
    pub pitch_inertia: f64,
    /// Roll inertia $I_x$ of the body about its centre of gravity [kg m$^2$].
    pub roll_inertia: f64,
    /// Distance $a$ from the centre of gravity forward to the front axle \[m\].
    pub cg_to_front_axle: f64,
    /// Distance $b$ from the centre of gravity back to the rear axle \[m\].
    pub cg_to_rear_axle: f64,
    /// Height $h$ of the driver's head above the centre of gravity \[m\]; zero allowed.
    pub head_height: f64,
    /// Position $x_h$ of the head ahead of the centre of gravity \[m\] (negative behind it).
    pub head_ahead: f64,
    /// Position $y_h$ of the head left of the centre line \[m\] (negative to the right).
    pub head_left: f64,
    /// The front axle.
    pub front: FullCarAxle,
    /// The rear axle.
    pub rear: FullCarAxle,
}

/// A validated full car.
///
/// The physical coordinates are the body's heave $z$ (up), pitch $\theta$ (nose up) and roll
/// $\phi$ (left side up) at its centre of gravity and the four wheel heights $z_{u,i}$ (front
/// left, front right, rear left, rear right). The body corner above wheel $i$ at $(x_i, y_i)$
/// (ahead, left) is at $z + x_i\theta + y_i\phi$, so the suspension deflection, positive in
/// extension, is $d_i = z + x_i\theta + y_i\phi - z_{u,i}$. Per wheel a tyre spring
/// $k_t(z_{u,i} - r_i)$ (no tyre damping, as in the thesis), a spring $k$ and a damper $c$ on
/// $d_i$; per axle a bar $k_b$ on $d_\text{left} - d_\text{right}$.
///
/// The generalised coordinates are the symmetric and antisymmetric combinations
/// $q = [\bar z_f, \bar z_r, z, \theta, \hat z_f, \hat z_r, \phi]$ with
/// $\bar z_f = (z_{u,fl} + z_{u,fr})/2$, $\hat z_f = (z_{u,fl} - z_{u,fr})/2$ (and the same at the
/// rear), so $z_{u,fl} = \bar z_f + \hat z_f$, $z_{u,fr} = \bar z_f - \hat z_f$: the car is the
/// same left and right, so no mass, spring or damper couples the bounce-and-pitch group
/// $[\bar z_f, \bar z_r, z, \theta]$ with the roll-and-warp group $[\hat z_f, \hat z_r, \phi]$, and
/// the engine solves the two as separate blocks. Every output is still stated per wheel.
///
/// Road inputs $r = [r_{fl}, r_{fr}, r_{rl}, r_{rr}]$ on two tracks, left (0) and right (1);
/// a rear wheel reaches its track's road $L/V$ after the front one.
///
/// The four-point support is statically indeterminate: a road that raises one corner twists
/// the body against the springs and bars (warp) and changes the diagonal tyre loads, so a tyre
/// load depends on the road heights themselves, not only on the wheel motion. With equal front
/// and rear half tracks a track raised as a whole moves the car rigidly, so only the height
/// differences within a track load the tyres, and on a white-velocity road those are
/// stationary (`ridehold-response` computes them exactly; `docs/theory.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullCar {
    p: FullCarParameters,
}

pub(crate) const NAMES: &[&str] = &[
    "sprung_mass",
    "pitch_inertia",
    "roll_inertia",
    "cg_to_front_axle",
    "cg_to_rear_axle",
    "head_height",
    "head_ahead",
    "head_left",
    "front.half_track",
    "front.unsprung_mass",
    "front.tyre_stiffness",
    "front.spring_stiffness",
    "front.damping",
    "front.anti_roll_bar_stiffness",
    "rear.half_track",
    "rear.unsprung_mass",
    "rear.tyre_stiffness",
    "rear.spring_stiffness",
    "rear.damping",
    "rear.anti_roll_bar_stiffness",
];
const DESIGN: &[&str] = &[
    "front.spring_stiffness",
    "front.damping",
    "front.anti_roll_bar_stiffness",
    "rear.spring_stiffness",
    "rear.damping",
    "rear.anti_roll_bar_stiffness",
];

/// The wheels, in the order of the coordinates, road inputs and contacts.
pub const FULL_CAR_WHEELS: [&str; 4] = ["front_left", "front_right", "rear_left", "rear_right"];

/// Validates an axle; `names` are its parameters' names in the order of [`NAMES`]' axle part
/// (static strings: validation runs at every evaluation of the optimiser and allocates nothing).
fn check_axle(names: &[&str], a: &FullCarAxle) -> Result<(), VehicleError> {
    positive(names[0], a.half_track)?;
    positive(names[1], a.unsprung_mass)?;
    positive(names[2], a.tyre_stiffness)?;
    positive(names[3], a.spring_stiffness)?;
    positive(names[4], a.damping)?;
    non_negative(names[5], a.anti_roll_bar_stiffness)?;
    Ok(())
}

impl FullCar {
    /// Validates and builds a full car.
    ///
    /// # Errors
    /// [`VehicleError::NotPositive`] for a mass, inertia, stiffness, damping, axle distance or
    /// half track that is not positive and finite; [`VehicleError::Negative`] for a negative
    /// head height or bar rate; [`VehicleError::NotFinite`] for a head position that is not
    /// finite.
    pub fn new(p: FullCarParameters) -> Result<Self, VehicleError> {
        positive("sprung_mass", p.sprung_mass)?;
        positive("pitch_inertia", p.pitch_inertia)?;
        positive("roll_inertia", p.roll_inertia)?;
        positive("cg_to_front_axle", p.cg_to_front_axle)?;
        positive("cg_to_rear_axle", p.cg_to_rear_axle)?;
        non_negative("head_height", p.head_height)?;
        finite("head_ahead", p.head_ahead)?;
        finite("head_left", p.head_left)?;
        check_axle(&NAMES[8..14], &p.front)?;
        check_axle(&NAMES[14..20], &p.rear)?;
        Ok(FullCar { p })
    }

    /// A compact front-wheel-drive hatchback (not from the thesis): the car of
    /// `examples/vehicles/full-car.toml`, whose comments say where each number comes from.
    /// Sprung mass 1150 kg, wheelbase 2.63 m (61 % of the weight on the front), half tracks of
    /// 0.765 m, tyres of 230 kN/m, ride frequencies 1.25 / 1.45 Hz, dampers at 30 % of
    /// critical, bars of 15 and 3 kN/m.
    pub fn example() -> FullCar {
        let axle =
            |unsprung_mass, spring_stiffness, damping, anti_roll_bar_stiffness| FullCarAxle {
                half_track: 0.765,
                unsprung_mass,
                tyre_stiffness: 230e3,
                spring_stiffness,
                damping,
                anti_roll_bar_stiffness,
            };
        FullCar {
            p: FullCarParameters {
                sprung_mass: 1150.0,
                pitch_inertia: 1895.0,
                roll_inertia: 414.0,
                cg_to_front_axle: 1.03,
                cg_to_rear_axle: 1.60,
                head_height: 0.6,
                head_ahead: -0.3,
                head_left: 0.37,
                front: axle(40.0, 23800.0, 1730.0, 15e3),
                rear: axle(35.0, 20300.0, 1280.0, 3e3),
            },
        }
    }

    /// The parameters.
    pub fn parameters(&self) -> &FullCarParameters {
        &self.p
    }

    /// Wheelbase $L = a + b$ \[m\].
    pub fn wheelbase(&self) -> f64 {
        self.p.cg_to_front_axle + self.p.cg_to_rear_axle
    }

    /// The wheels' positions $(x_i, y_i)$ (ahead of the centre of gravity, left of the centre
    /// line) \[m\], in the order of [`FULL_CAR_WHEELS`].
    pub fn wheel_positions(&self) -> [(f64, f64); 4] {
        let p = &self.p;
        let (a, b) = (p.cg_to_front_axle, p.cg_to_rear_axle);
        let (tf, tr) = (p.front.half_track, p.rear.half_track);
        [(a, tf), (a, -tf), (-b, tr), (-b, -tr)]
    }

    fn axle(&self, wheel: usize) -> &FullCarAxle {
        if wheel < 2 {
            &self.p.front
        } else {
            &self.p.rear
        }
    }

    /// The height $z_{u,i}$ of wheel $i$ as a row of $q$: $\bar z \pm \hat z$ of its axle.
    pub fn wheel_height(i: usize) -> DVector<f64> {
        let mut u = DVector::zeros(7);
        let axle = i / 2;
        u[axle] = 1.0;
        u[4 + axle] = if i.is_multiple_of(2) { 1.0 } else { -1.0 };
        u
    }

    /// The suspension deflections $d_i = z + x_i\theta + y_i\phi - z_{u,i}$ as rows of $q$.
    fn deflections(&self) -> [DVector<f64>; 4] {
        let pos = self.wheel_positions();
        std::array::from_fn(|i| {
            let mut d = -Self::wheel_height(i);
            d[2] = 1.0;
            d[3] = pos[i].0;
            d[6] = pos[i].1;
            d
        })
    }

    fn field(&mut self, name: &str) -> Option<&mut f64> {
        let p = &mut self.p;
        let (axle, field) = match name.split_once('.') {
            Some(("front", f)) => (Some(&mut p.front), f),
            Some(("rear", f)) => (Some(&mut p.rear), f),
            Some(_) => return None,
            None => (None, name),
        };
        Some(match (axle, field) {
            (None, "sprung_mass") => &mut p.sprung_mass,
            (None, "pitch_inertia") => &mut p.pitch_inertia,
            (None, "roll_inertia") => &mut p.roll_inertia,
            (None, "cg_to_front_axle") => &mut p.cg_to_front_axle,
            (None, "cg_to_rear_axle") => &mut p.cg_to_rear_axle,
            (None, "head_height") => &mut p.head_height,
            (None, "head_ahead") => &mut p.head_ahead,
            (None, "head_left") => &mut p.head_left,
            (Some(a), "half_track") => &mut a.half_track,
            (Some(a), "unsprung_mass") => &mut a.unsprung_mass,
            (Some(a), "tyre_stiffness") => &mut a.tyre_stiffness,
            (Some(a), "spring_stiffness") => &mut a.spring_stiffness,
            (Some(a), "damping") => &mut a.damping,
            (Some(a), "anti_roll_bar_stiffness") => &mut a.anti_roll_bar_stiffness,
            _ => return None,
        })
    }
}

impl VehicleModel for FullCar {
    fn model_name(&self) -> &'static str {
        "full-car"
    }

    /// One corner per axle: the per-wheel spring and damper carry the wheel's share of the
    /// body, $m_sb/(2L)$ at the front and $m_sa/(2L)$ at the rear (the lever rule, split
    /// equally left and right by symmetry).
    fn corners(&self) -> Vec<crate::Corner> {
        let (p, l) = (&self.p, self.wheelbase());
        vec![
            crate::Corner {
                spring: "front.spring_stiffness",
                damper: "front.damping",
                sprung_mass: p.sprung_mass * p.cg_to_rear_axle / (2.0 * l),
                unsprung_mass: p.front.unsprung_mass,
                tyre_stiffness: p.front.tyre_stiffness,
            },
            crate::Corner {
                spring: "rear.spring_stiffness",
                damper: "rear.damping",
                sprung_mass: p.sprung_mass * p.cg_to_front_axle / (2.0 * l),
                unsprung_mass: p.rear.unsprung_mass,
                tyre_stiffness: p.rear.tyre_stiffness,
            },
        ]
    }

    /// $(m_sb/(2L) + m_{u,f})g$ on each front wheel and $(m_sa/(2L) + m_{u,r})g$ on each rear
    /// wheel. The support is statically indeterminate, but the car is symmetric left and right,
    /// so gravity does not load the warp mode and the lever rule holds exactly (tested against
    /// $K^{-1}$).
    fn static_wheel_loads(&self) -> Vec<f64> {
        let (p, l) = (&self.p, self.wheelbase());
        let front = (p.sprung_mass * p.cg_to_rear_axle / (2.0 * l) + p.front.unsprung_mass)
            * crate::GRAVITY;
        let rear = (p.sprung_mass * p.cg_to_front_axle / (2.0 * l) + p.rear.unsprung_mass)
            * crate::GRAVITY;
        vec![front, front, rear, rear]
    }

    /// From the energies: $M = \mathrm{diag}[2m_{u,f}, 2m_{u,r}, m_s, I_y, 2m_{u,f}, 2m_{u,r}, I_x]$
    /// (the kinetic energy $\tfrac12m_u(\dot z_{u,l}^2 + \dot z_{u,r}^2) = m_u(\dot{\bar z}^2 +
    /// \dot{\hat z}^2)$ of an axle's wheels);
    /// $K = \sum_i k_id_id_i^T + \sum_\text{axles}k_b(d_l - d_r)(d_l - d_r)^T + \sum_ik_{t,i}u_iu_i^T$
    /// and $C = \sum_ic_id_id_i^T$ with $u_i$ the wheel heights ([`Self::wheel_height`]);
    /// column $i$ of $F_r$ is $k_{t,i}u_i$.
    fn system(&self) -> MechanicalSystem {
        let p = &self.p;
        let mass = DMatrix::from_diagonal(&DVector::from_vec(vec![
            2.0 * p.front.unsprung_mass,
            2.0 * p.rear.unsprung_mass,
            p.sprung_mass,
            p.pitch_inertia,
            2.0 * p.front.unsprung_mass,
            2.0 * p.rear.unsprung_mass,
            p.roll_inertia,
        ]));
        let d = self.deflections();
        let mut damping = DMatrix::zeros(7, 7);
        let mut stiffness = DMatrix::zeros(7, 7);
        let mut road_input = DMatrix::zeros(7, 4);
        for (i, di) in d.iter().enumerate() {
            let axle = self.axle(i);
            add_element(&mut damping, axle.damping, di);
            add_element(&mut stiffness, axle.spring_stiffness, di);
            let u = Self::wheel_height(i);
            add_element(&mut stiffness, axle.tyre_stiffness, &u);
            road_input.set_column(i, &(u * axle.tyre_stiffness));
        }
        for (left, right, axle) in [(0, 1, &p.front), (2, 3, &p.rear)] {
            add_element(
                &mut stiffness,
                axle.anti_roll_bar_stiffness,
                &(&d[left] - &d[right]),
            );
        }
        MechanicalSystem {
            mass,
            damping,
            stiffness,
            road_input,
            coordinates: vec![
                "z_front_mean",
                "z_rear_mean",
                "z",
                "theta",
                "z_front_half_difference",
                "z_rear_half_difference",
                "phi",
            ],
        }
    }

    /// The head's vertical acceleration $\ddot z + x_h\ddot\theta + y_h\ddot\phi$, its fore-aft
    /// $h\ddot\theta$ and lateral $h\ddot\phi$ accelerations from the body's rotation (with
    /// $x_h = y_h = 0$ the half cars' Eqs. 4.5 and 5.6), the four dynamic tyre loads
    /// $k_t(r_i - z_{u,i})$ and the four suspension deflections $d_i$.
    fn outputs(&self) -> Vec<Output> {
        let p = &self.p;
        let mut head = unit(7, 2);
        head[3] = p.head_ahead;
        head[6] = p.head_left;
        let mut outputs = vec![
            Output {
                name: "vertical_acceleration",
                role: Role::ComfortVertical,
                quantity: Quantity::Acceleration(head),
            },
            Output {
                name: "pitch_acceleration_at_head",
                role: Role::ComfortForeAft,
                quantity: Quantity::Acceleration(unit(7, 3) * p.head_height),
            },
            Output {
                name: "roll_acceleration_at_head",
                role: Role::ComfortLateral,
                quantity: Quantity::Acceleration(unit(7, 6) * p.head_height),
            },
        ];
        const TYRE: [&str; 4] = [
            "tyre_load.front_left",
            "tyre_load.front_right",
            "tyre_load.rear_left",
            "tyre_load.rear_right",
        ];
        const TRAVEL: [&str; 4] = [
            "suspension_deflection.front_left",
            "suspension_deflection.front_right",
            "suspension_deflection.rear_left",
            "suspension_deflection.rear_right",
        ];
        for (i, name) in TYRE.iter().enumerate() {
            let kt = self.axle(i).tyre_stiffness;
            outputs.push(Output {
                name,
                role: Role::TyreLoad(i),
                quantity: Quantity::Kinematic {
                    coordinates: Self::wheel_height(i) * -kt,
                    road: unit(4, i) * kt,
                },
            });
        }
        for (i, (name, d)) in TRAVEL.iter().zip(self.deflections()).enumerate() {
            outputs.push(Output {
                name,
                role: Role::SuspensionDeflection(i),
                quantity: Quantity::Kinematic {
                    coordinates: d,
                    road: DVector::zeros(4),
                },
            });
        }
        outputs
    }

    /// Front left and rear left on track 0, front right and rear right on track 1.
    fn contacts(&self) -> Vec<Contact> {
        let pos = self.wheel_positions();
        FULL_CAR_WHEELS
            .iter()
            .zip(pos)
            .map(|(wheel, (x, y))| Contact {
                wheel,
                track: usize::from(y < 0.0),
                position: x,
                lateral: y,
            })
            .collect()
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
        FullCar::new(copy.p)
    }
}

#[cfg(test)]
mod tests;
