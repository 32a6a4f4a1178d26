use nalgebra::DMatrix;

use crate::{
    Contact, MechanicalSystem, Output, PitchHalfCar, QuarterCar, RollHalfCar, VehicleError,
    VehicleModel,
};

/// Any of the three models, for code that learns the model at run time (a vehicle file).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Vehicle {
    /// A quarter car.
    QuarterCar(QuarterCar),
    /// A single-axle half car in roll.
    RollHalfCar(RollHalfCar),
    /// A two-axle half car in pitch.
    PitchHalfCar(PitchHalfCar),
}

macro_rules! each {
    ($self:expr, $v:ident => $e:expr) => {
        match $self {
            Vehicle::QuarterCar($v) => $e,
            Vehicle::RollHalfCar($v) => $e,
            Vehicle::PitchHalfCar($v) => $e,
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
