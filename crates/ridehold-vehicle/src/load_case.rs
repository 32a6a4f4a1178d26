//! Point masses added to the body (a load case: passengers, luggage, a full tank): the new
//! sprung mass, centre of gravity, inertias, axle distances and head position, the head fixed
//! to the body.
//!
//! Frame: the file's centre of gravity, $x$ ahead, $z$ up, on the centre plane. Masses $m_i$ at
//! $(x_i, z_i)$ added to a body of mass $m$ and inertias $I_y$ (pitch), $I_x$ (roll) about its
//! own centre of gravity move the centre of gravity to
//! $$\bar x = \frac{\sum_i m_i x_i}{m'}, \qquad \bar z = \frac{\sum_i m_i z_i}{m'}, \qquad
//! m' = m + \sum_i m_i,$$
//! and by parallel axes (Steiner) the inertias about it become
//! $$I_y' = I_y + m(\bar x^2 + \bar z^2) + \sum_i m_i\big((x_i - \bar x)^2 + (z_i - \bar z)^2\big),$$
//! $$I_x' = I_x + m\bar z^2 + \sum_i m_i(z_i - \bar z)^2$$
//! (point masses on the centre plane: no lateral arm). Distances measured from the centre of
//! gravity follow it: an axle $a$ ahead becomes $a - \bar x$, one $b$ behind $b + \bar x$; the
//! head at height $h$ and $x_h$ ahead moves to $h - \bar z$ and $x_h - \bar x$ (its lateral
//! position stays: $\bar y = 0$).

use crate::{Vehicle, VehicleError, VehicleModel};

/// A point mass on the body's centre plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMass {
    /// Mass $m_i$ \[kg\].
    pub mass: f64,
    /// Position $x_i$ ahead of the file's centre of gravity \[m\] (negative behind it).
    pub x: f64,
    /// Position $z_i$ above the file's centre of gravity \[m\] (negative below it).
    pub z: f64,
}

/// The sprung body's mass properties about its centre of gravity, with that centre's shift
/// from the file's: what [`with_point_masses`] writes into a model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Sprung mass $m'$ \[kg\].
    pub mass: f64,
    /// Pitch inertia $I_y'$ about the centre of gravity [kg m$^2$].
    pub pitch_inertia: f64,
    /// Roll inertia $I_x'$ about the centre of gravity [kg m$^2$].
    pub roll_inertia: f64,
    /// Shift $\bar x$ of the centre of gravity ahead \[m\].
    pub cg_ahead: f64,
    /// Shift $\bar z$ of the centre of gravity up \[m\].
    pub cg_up: f64,
}

/// The mass properties of a body of `mass` \[kg\] and inertias `pitch_inertia`, `roll_inertia`
/// [kg m$^2$] about its centre of gravity with `masses` added (the module's equations).
///
/// # Errors
/// [`VehicleError::NotPositive`] for a mass that is not positive and finite,
/// [`VehicleError::NotFinite`] for a position that is not finite (each named `masses[i].mass`,
/// `masses[i].x`, `masses[i].z`).
pub fn mass_properties(
    mass: f64,
    pitch_inertia: f64,
    roll_inertia: f64,
    masses: &[PointMass],
) -> Result<MassProperties, VehicleError> {
    for (i, p) in masses.iter().enumerate() {
        crate::error::positive(&format!("masses[{i}].mass"), p.mass)?;
        crate::error::finite(&format!("masses[{i}].x"), p.x)?;
        crate::error::finite(&format!("masses[{i}].z"), p.z)?;
    }
    let total = mass + masses.iter().map(|p| p.mass).sum::<f64>();
    let x = masses.iter().map(|p| p.mass * p.x).sum::<f64>() / total;
    let z = masses.iter().map(|p| p.mass * p.z).sum::<f64>() / total;
    let arm = |p: &PointMass| (p.x - x).powi(2) + (p.z - z).powi(2);
    let pitch = pitch_inertia
        + mass * (x * x + z * z)
        + masses.iter().map(|p| p.mass * arm(p)).sum::<f64>();
    let roll = roll_inertia
        + mass * z * z
        + masses
            .iter()
            .map(|p| p.mass * (p.z - z).powi(2))
            .sum::<f64>();
    Ok(MassProperties {
        mass: total,
        pitch_inertia: pitch,
        roll_inertia: roll,
        cg_ahead: x,
        cg_up: z,
    })
}

/// `vehicle` carrying `masses` on its body: the sprung mass, the inertias, the axle distances and
/// the head position of the model moved as the module states (a parameter the model does not
/// have is not written: a quarter car takes the mass alone, a roll half car no fore-aft shift).
///
/// # Errors
/// [`mass_properties`]'s, and the model's validation of the moved values (an axle distance
/// that is no longer positive when the centre of gravity passes an axle, a head below the
/// centre of gravity).
pub fn with_point_masses(vehicle: &Vehicle, masses: &[PointMass]) -> Result<Vehicle, VehicleError> {
    if masses.is_empty() {
        return Ok(vehicle.clone());
    }
    let has = |n: &str| vehicle.parameter_names().contains(&n);
    let get = |n: &str| {
        if has(n) {
            vehicle.parameter(n)
        } else {
            Ok(0.0)
        }
    };
    let p = mass_properties(
        get("sprung_mass")?,
        get("pitch_inertia")?,
        get("roll_inertia")?,
        masses,
    )?;
    let two_axles = has("cg_to_front_axle");
    let moved: [(&str, f64); 7] = [
        ("sprung_mass", p.mass),
        ("pitch_inertia", p.pitch_inertia),
        ("roll_inertia", p.roll_inertia),
        ("cg_to_front_axle", get("cg_to_front_axle")? - p.cg_ahead),
        ("cg_to_rear_axle", get("cg_to_rear_axle")? + p.cg_ahead),
        ("head_height", get("head_height")? - p.cg_up),
        // a single axle has no fore-aft geometry: its head stays over the centre of gravity
        (
            "head_ahead",
            get("head_ahead")? - if two_axles { p.cg_ahead } else { 0.0 },
        ),
    ];
    let (names, values): (Vec<&str>, Vec<f64>) =
        moved.iter().filter(|(n, _)| has(n)).copied().unzip();
    vehicle.with_parameters(&names, &values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{FullCar, Output, Quantity};
    use approx::assert_relative_eq;

    /// The body and the masses as a cloud of points in 3-D, summed directly about the new
    /// centre of gravity. The body is four points of $m/4$ about its centre of gravity: two at
    /// $x = \pm r_x$ with $r_x = \sqrt{2I_y/m}$ (pitch inertia $2(m/4)r_x^2 = I_y$, none in
    /// roll) and two at $y = \pm r_y$ with $r_y = \sqrt{2I_x/m}$ (the converse).
    fn direct(m: f64, iy: f64, ix: f64, masses: &[PointMass]) -> (f64, f64, f64, f64, f64) {
        let (rx, ry) = ((2.0 * iy / m).sqrt(), (2.0 * ix / m).sqrt());
        // (mass, x, y, z)
        let mut pts: Vec<(f64, f64, f64, f64)> = vec![
            (m / 4.0, rx, 0.0, 0.0),
            (m / 4.0, -rx, 0.0, 0.0),
            (m / 4.0, 0.0, ry, 0.0),
            (m / 4.0, 0.0, -ry, 0.0),
        ];
        pts.extend(masses.iter().map(|p| (p.mass, p.x, 0.0, p.z)));
        let total: f64 = pts.iter().map(|p| p.0).sum();
        let cx = pts.iter().map(|p| p.0 * p.1).sum::<f64>() / total;
        let cz = pts.iter().map(|p| p.0 * p.3).sum::<f64>() / total;
        // about the new centre: I_y = sum m (dx^2 + dz^2), I_x = sum m (dy^2 + dz^2)
        let iy2 = pts
            .iter()
            .map(|p| p.0 * ((p.1 - cx).powi(2) + (p.3 - cz).powi(2)))
            .sum();
        let ix2 = pts
            .iter()
            .map(|p| p.0 * (p.2.powi(2) + (p.3 - cz).powi(2)))
            .sum();
        (total, iy2, ix2, cx, cz)
    }

    /// The closed forms against the mass properties of the point cloud, summed directly.
    #[test]
    fn mass_properties_match_a_direct_sum_over_points() {
        let masses = [
            PointMass {
                mass: 75.0,
                x: 0.3,
                z: 0.1,
            },
            PointMass {
                mass: 150.0,
                x: -0.6,
                z: 0.15,
            },
            PointMass {
                mass: 40.0,
                x: -1.9,
                z: -0.05,
            },
        ];
        let (m, iy, ix) = (1150.0, 1895.0, 414.0);
        let p = mass_properties(m, iy, ix, &masses).unwrap();
        let (total, iy2, ix2, cx, cz) = direct(m, iy, ix, &masses);
        assert_relative_eq!(p.mass, total, max_relative = 1e-14);
        assert_relative_eq!(p.pitch_inertia, iy2, max_relative = 1e-12);
        assert_relative_eq!(p.roll_inertia, ix2, max_relative = 1e-12);
        assert_relative_eq!(p.cg_ahead, cx, max_relative = 1e-12);
        assert_relative_eq!(p.cg_up, cz, max_relative = 1e-12);
        // no mass, no change
        let none = mass_properties(m, iy, ix, &[]).unwrap();
        assert_eq!(
            [none.mass, none.pitch_inertia, none.roll_inertia].map(f64::to_bits),
            [m, iy, ix].map(f64::to_bits)
        );
    }

    /// The head is fixed to the body: its position in the road's frame (file's centre of
    /// gravity plus its offsets) is the same before and after, and so are the axles'.
    #[test]
    fn the_head_and_the_axles_stay_where_they_are_on_the_body() {
        let car: Vehicle = FullCar::example().into();
        let masses = [PointMass {
            mass: 300.0,
            x: -0.8,
            z: 0.2,
        }];
        let laden = with_point_masses(&car, &masses).unwrap();
        let p = mass_properties(1150.0, 1895.0, 414.0, &masses).unwrap();
        let at = |v: &Vehicle, n: &str| v.parameter(n).unwrap();
        assert_relative_eq!(
            at(&laden, "cg_to_front_axle") + p.cg_ahead,
            1.03,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            at(&laden, "cg_to_rear_axle") - p.cg_ahead,
            1.60,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            at(&laden, "head_ahead") + p.cg_ahead,
            -0.3,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            at(&laden, "head_height") + p.cg_up,
            0.6,
            max_relative = 1e-14
        );
        assert_eq!(at(&laden, "head_left").to_bits(), 0.37f64.to_bits());
        assert_relative_eq!(at(&laden, "sprung_mass"), 1450.0);
        // the static loads follow the lever rule of the laden body: the front wheels carry
        // the file's share plus each mass's share by the lever about the rear axle
        let loads = laden.static_wheel_loads();
        let front: f64 = loads[0] + loads[1];
        let l = 2.63;
        let expected = (1150.0 * 1.60 / l + 300.0 * (1.60 - 0.8) / l + 80.0) * crate::GRAVITY;
        assert_relative_eq!(front, expected, max_relative = 1e-12);
    }

    /// On the pitch half car the head's vertical acceleration is taken at $x_h$ ahead of the
    /// centre of gravity, so a fore-aft shift keeps the comfort point on the body.
    #[test]
    fn the_pitch_half_car_keeps_its_head_above_the_file_centre_of_gravity() {
        let car: Vehicle = crate::thesis::table_5_2_road_holding().unwrap().into();
        let laden = with_point_masses(
            &car,
            &[PointMass {
                mass: 80.0,
                x: -0.9,
                z: 0.0,
            }],
        )
        .unwrap();
        let x_bar = -0.9 * 80.0 / 680.0;
        assert_relative_eq!(
            laden.parameter("head_ahead").unwrap(),
            -x_bar,
            max_relative = 1e-14
        );
        let vertical: Vec<Output> = laden.outputs();
        match &vertical[0].quantity {
            Quantity::Acceleration(c) => assert_relative_eq!(c[3], x_bar, max_relative = 1e-14),
            other => panic!("{other:?}"),
        }
    }

    /// A quarter car takes the mass alone; a bad mass is named by its index.
    #[test]
    fn a_quarter_car_takes_the_mass_and_bad_masses_are_named() {
        let car: Vehicle = crate::thesis::section_3_5(16e3, 1200.0).unwrap().into();
        let laden = with_point_masses(
            &car,
            &[PointMass {
                mass: 50.0,
                x: 1.0,
                z: 1.0,
            }],
        )
        .unwrap();
        assert_relative_eq!(
            laden.parameter("sprung_mass").unwrap(),
            car.parameter("sprung_mass").unwrap() + 50.0
        );
        let bad = with_point_masses(
            &car,
            &[
                PointMass {
                    mass: 50.0,
                    x: 0.0,
                    z: 0.0,
                },
                PointMass {
                    mass: -1.0,
                    x: 0.0,
                    z: 0.0,
                },
            ],
        );
        assert!(
            matches!(bad, Err(VehicleError::NotPositive { field, .. }) if field == "masses[1].mass")
        );
        let far = with_point_masses(
            &crate::thesis::table_5_2_road_holding().unwrap().into(),
            &[PointMass {
                mass: 5000.0,
                x: 3.0,
                z: 0.0,
            }],
        );
        assert!(
            matches!(far, Err(VehicleError::NotPositive { field, .. }) if field == "cg_to_front_axle")
        );
    }
}
