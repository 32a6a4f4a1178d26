use nalgebra::DMatrix;

use crate::{
    Contact, FullCar, MechanicalSystem, Output, PitchHalfCar, QuarterCar, RollHalfCar,
    VehicleError, VehicleModel,
};

/// Any of the four models, for code that learns the model at run time (a vehicle file).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Vehicle {
    /// A quarter car.
    QuarterCar(QuarterCar),
    /// A single-axle half car in roll.
    RollHalfCar(RollHalfCar),
    /// A two-axle half car in pitch.
    PitchHalfCar(PitchHalfCar),
    /// The seven-degree-of-freedom full car.
    FullCar(FullCar),
}

macro_rules! each {
    ($self:expr, $v:ident => $e:expr) => {
        match $self {
            Vehicle::QuarterCar($v) => $e,
            Vehicle::RollHalfCar($v) => $e,
            Vehicle::PitchHalfCar($v) => $e,
            Vehicle::FullCar($v) => $e,
        }
    };
}

impl VehicleModel for Vehicle {
    fn model_name(&self) -> &'static str {
        each!(self, v => v.model_name())
    }
    fn system(&self) -> MechanicalSystem {
        each!(self, v => v.system())
    }
    fn outputs(&self) -> Vec<Output> {
        each!(self, v => v.outputs())
    }
    fn contacts(&self) -> Vec<Contact> {
        each!(self, v => v.contacts())
    }
    fn parameter_names(&self) -> &'static [&'static str] {
        each!(self, v => v.parameter_names())
    }
    fn static_wheel_loads(&self) -> Vec<f64> {
        each!(self, v => v.static_wheel_loads())
    }
    fn corners(&self) -> Vec<crate::Corner> {
        each!(self, v => v.corners())
    }
    fn design_parameters(&self) -> &'static [&'static str] {
        each!(self, v => v.design_parameters())
    }
    fn parameter(&self, name: &str) -> Result<f64, VehicleError> {
        each!(self, v => v.parameter(name))
    }
    fn with_parameter(&self, name: &str, value: f64) -> Result<Self, VehicleError> {
        Ok(match self {
            Vehicle::QuarterCar(v) => Vehicle::QuarterCar(v.with_parameter(name, value)?),
            Vehicle::RollHalfCar(v) => Vehicle::RollHalfCar(v.with_parameter(name, value)?),
            Vehicle::PitchHalfCar(v) => Vehicle::PitchHalfCar(v.with_parameter(name, value)?),
            Vehicle::FullCar(v) => Vehicle::FullCar(v.with_parameter(name, value)?),
        })
    }

    fn with_parameters(&self, names: &[&str], values: &[f64]) -> Result<Self, VehicleError> {
        Ok(match self {
            Vehicle::QuarterCar(v) => Vehicle::QuarterCar(v.with_parameters(names, values)?),
            Vehicle::RollHalfCar(v) => Vehicle::RollHalfCar(v.with_parameters(names, values)?),
            Vehicle::PitchHalfCar(v) => Vehicle::PitchHalfCar(v.with_parameters(names, values)?),
            Vehicle::FullCar(v) => Vehicle::FullCar(v.with_parameters(names, values)?),
        })
    }
    fn sensitivity(&self, name: &str) -> Result<(DMatrix<f64>, DMatrix<f64>), VehicleError> {
        each!(self, v => v.sensitivity(name))
    }
}

impl From<QuarterCar> for Vehicle {
    fn from(v: QuarterCar) -> Self {
        Vehicle::QuarterCar(v)
    }
}

impl From<RollHalfCar> for Vehicle {
    fn from(v: RollHalfCar) -> Self {
        Vehicle::RollHalfCar(v)
    }
}

impl From<PitchHalfCar> for Vehicle {
    fn from(v: PitchHalfCar) -> Self {
        Vehicle::PitchHalfCar(v)
    }
}

impl From<FullCar> for Vehicle {
    fn from(v: FullCar) -> Self {
        Vehicle::FullCar(v)
    }
}

/// The models a vehicle file may name (`model = "..."`), in the order the CLI lists them.
pub const MODELS: &[&str] = &["quarter-car", "half-car-roll", "half-car-pitch", "full-car"];

impl Vehicle {
    /// The parameter names of the model named `model` (as written in a vehicle file, axle
    /// parameters as `front.damping`), or `None` for an unknown model.
    pub fn parameter_names_of(model: &str) -> Option<&'static [&'static str]> {
        match model {
            "quarter-car" => Some(crate::quarter_car::NAMES),
            "half-car-roll" => Some(crate::roll_half_car::NAMES),
            "half-car-pitch" => Some(crate::pitch_half_car::NAMES),
            "full-car" => Some(crate::full_car::NAMES),
            _ => None,
        }
    }

    /// The value a parameter of the model named `model` takes when a vehicle file or a
    /// dictionary does not give it; `None` for a parameter that must be given. Only the pitch
    /// half car's `head_ahead` has one: 0, the thesis's head above the centre of gravity.
    pub fn parameter_default(model: &str, name: &str) -> Option<f64> {
        (model == "half-car-pitch" && name == "head_ahead").then_some(0.0)
    }

    /// Builds the model named `model` from `value(name)` for each of its parameter names
    /// ([`Self::parameter_names_of`]), validated by the model's constructor: the one place that
    /// maps a model's name to its type (a vehicle file, the Python bindings).
    ///
    /// # Errors
    /// [`VehicleError::UnknownModel`], [`VehicleError::MissingParameter`] for the first name
    /// `value` does not give, and the constructor's validation errors.
    pub fn from_values(
        model: &str,
        value: impl Fn(&str) -> Option<f64>,
    ) -> Result<Vehicle, VehicleError> {
        let get = |name: &str| {
            value(name).ok_or_else(|| VehicleError::MissingParameter {
                name: name.to_string(),
            })
        };
        Ok(match model {
            "quarter-car" => Vehicle::from(QuarterCar::new(crate::QuarterCarParameters {
                sprung_mass: get("sprung_mass")?,
                unsprung_mass: get("unsprung_mass")?,
                tyre_stiffness: get("tyre_stiffness")?,
                spring_stiffness: get("spring_stiffness")?,
                damping: get("damping")?,
            })?),
            "half-car-roll" => Vehicle::from(RollHalfCar::new(crate::RollHalfCarParameters {
                sprung_mass: get("sprung_mass")?,
                roll_inertia: get("roll_inertia")?,
                unsprung_mass: get("unsprung_mass")?,
                tyre_stiffness: get("tyre_stiffness")?,
                half_track: get("half_track")?,
                head_height: get("head_height")?,
                spring_stiffness: get("spring_stiffness")?,
                damping: get("damping")?,
                anti_roll_bar_stiffness: get("anti_roll_bar_stiffness")?,
            })?),
            "half-car-pitch" => {
                let axle = |a: &str| -> Result<crate::AxleParameters, VehicleError> {
                    Ok(crate::AxleParameters {
                        unsprung_mass: get(&format!("{a}.unsprung_mass"))?,
                        tyre_stiffness: get(&format!("{a}.tyre_stiffness"))?,
                        spring_stiffness: get(&format!("{a}.spring_stiffness"))?,
                        damping: get(&format!("{a}.damping"))?,
                    })
                };
                Vehicle::from(PitchHalfCar::new(crate::PitchHalfCarParameters {
                    sprung_mass: get("sprung_mass")?,
                    pitch_inertia: get("pitch_inertia")?,
                    cg_to_front_axle: get("cg_to_front_axle")?,
                    cg_to_rear_axle: get("cg_to_rear_axle")?,
                    head_height: get("head_height")?,
                    head_ahead: value("head_ahead")
                        .or(Self::parameter_default(model, "head_ahead"))
                        .unwrap_or(0.0),
                    front: axle("front")?,
                    rear: axle("rear")?,
                })?)
            }
            "full-car" => {
                let axle = |a: &str| -> Result<crate::FullCarAxle, VehicleError> {
                    Ok(crate::FullCarAxle {
                        half_track: get(&format!("{a}.half_track"))?,
                        unsprung_mass: get(&format!("{a}.unsprung_mass"))?,
                        tyre_stiffness: get(&format!("{a}.tyre_stiffness"))?,
                        spring_stiffness: get(&format!("{a}.spring_stiffness"))?,
                        damping: get(&format!("{a}.damping"))?,
                        anti_roll_bar_stiffness: get(&format!("{a}.anti_roll_bar_stiffness"))?,
                    })
                };
                Vehicle::from(FullCar::new(crate::FullCarParameters {
                    sprung_mass: get("sprung_mass")?,
                    pitch_inertia: get("pitch_inertia")?,
                    roll_inertia: get("roll_inertia")?,
                    cg_to_front_axle: get("cg_to_front_axle")?,
                    cg_to_rear_axle: get("cg_to_rear_axle")?,
                    head_height: get("head_height")?,
                    head_ahead: get("head_ahead")?,
                    head_left: get("head_left")?,
                    front: axle("front")?,
                    rear: axle("rear")?,
                })?)
            }
            other => {
                return Err(VehicleError::UnknownModel {
                    name: other.to_string(),
                    known: MODELS.join(", "),
                })
            }
        })
    }
}

#[cfg(test)]
mod registry_tests {
    use super::*;

    /// One vehicle of every model.
    fn bundled() -> Vec<Vehicle> {
        vec![
            crate::thesis::section_3_5(16e3, 1200.0).unwrap().into(),
            crate::thesis::table_4_1(10e3, 770.0, 7500.0)
                .unwrap()
                .into(),
            crate::thesis::table_5_2_road_holding().unwrap().into(),
            FullCar::example().into(),
        ]
    }

    /// Every model rebuilds itself from its own parameters, and the registry's names are the
    /// model's.
    #[test]
    fn every_model_round_trips_through_its_values() {
        for car in bundled() {
            let names = Vehicle::parameter_names_of(car.model_name()).unwrap();
            assert_eq!(names, car.parameter_names());
            let again = Vehicle::from_values(car.model_name(), |n| car.parameter(n).ok()).unwrap();
            assert_eq!(again, car);
        }
        assert!(matches!(
            Vehicle::from_values("bicycle", |_| Some(1.0)),
            Err(VehicleError::UnknownModel { .. })
        ));
        assert!(matches!(
            Vehicle::from_values("half-car-pitch", |n| (n != "rear.damping").then_some(1.0)),
            Err(VehicleError::MissingParameter { name }) if name == "rear.damping"
        ));
    }

    /// Setting several parameters at once is setting them one by one: the same vehicle for
    /// valid values, the same kind of error for an invalid one, on every model (the pitch
    /// half car and the full car set all, then validate once).
    #[test]
    fn setting_parameters_at_once_is_setting_them_in_turn() {
        use proptest::prelude::*;
        let cars = bundled();
        let mut runner = proptest::test_runner::TestRunner::deterministic();
        for car in &cars {
            let design = car.design_parameters();
            let strategy = prop::collection::vec(
                (
                    0..design.len(),
                    prop_oneof![4 => 1.0..1e5f64, 1 => Just(-1.0), 1 => Just(f64::NAN)],
                ),
                1..=design.len(),
            );
            runner
                .run(&strategy, |pairs| {
                    let names: Vec<&str> = pairs.iter().map(|&(i, _)| design[i]).collect();
                    let values: Vec<f64> = pairs.iter().map(|&(_, v)| v).collect();
                    let mut one_by_one = Ok(car.clone());
                    for (n, &v) in names.iter().zip(&values) {
                        one_by_one = one_by_one.and_then(|c| c.with_parameter(n, v));
                    }
                    let at_once = car.with_parameters(&names, &values);
                    // both fail, or both give the same vehicle
                    match (one_by_one, at_once) {
                        (Ok(a), Ok(b)) => prop_assert_eq!(a, b),
                        (Err(_), Err(_)) => {}
                        (a, b) => prop_assert!(false, "one by one {a:?}, at once {b:?}"),
                    }
                    Ok(())
                })
                .unwrap();
            assert!(matches!(
                car.with_parameters(&["no_such"], &[1.0]),
                Err(VehicleError::UnknownParameter { .. })
            ));
            assert_eq!(
                car.with_parameters(&[design[0]], &[1.0, 2.0]),
                Err(VehicleError::Count {
                    names: 1,
                    values: 2
                })
            );
        }
    }
}
