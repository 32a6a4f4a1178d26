//! The rule the prepared engines rely on (VehicleModel rule 2: C and K affine in a design
//! parameter with the slopes of `sensitivity`, M and F_r independent of it) is checked where it
//! is relied on: a model of one's own that breaks it is refused by name, not given wrong
//! gradients.

use nalgebra::DMatrix;
use ridehold_response::{Composed, Correlation, Evaluator, ResponseError, SpectralEngine};
use ridehold_road::{Iso8608Class, RoadShape};
use ridehold_vehicle::{
    thesis, Contact, Corner, MechanicalSystem, Output, QuarterCar, VehicleError, VehicleModel,
};

/// The section 3.5 quarter car with one rule broken.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Broken {
    /// The sprung mass grows with the spring.
    MassFollowsSpring,
    /// The sensitivity of the damper is half the true slope.
    WrongSlope,
    /// K goes with the square of the spring rate.
    Nonlinear,
}

#[derive(Debug, Clone)]
struct Wrapped(QuarterCar, Broken);

impl VehicleModel for Wrapped {
    fn model_name(&self) -> &'static str {
        "broken-quarter-car"
    }
    fn system(&self) -> MechanicalSystem {
        let mut s = self.0.system();
        let k = self.0.parameter("spring_stiffness").unwrap();
        match self.1 {
            Broken::MassFollowsSpring => s.mass[(0, 0)] += 1e-3 * k,
            Broken::Nonlinear => {
                let extra = 1e-5 * k * k;
                s.stiffness[(0, 0)] += extra;
                s.stiffness[(1, 1)] += extra;
                s.stiffness[(0, 1)] -= extra;
                s.stiffness[(1, 0)] -= extra;
            }
            Broken::WrongSlope => {}
        }
        s
    }
    fn outputs(&self) -> Vec<Output> {
        self.0.outputs()
    }
    fn contacts(&self) -> Vec<Contact> {
        self.0.contacts()
    }
    fn parameter_names(&self) -> &'static [&'static str] {
        self.0.parameter_names()
    }
    fn design_parameters(&self) -> &'static [&'static str] {
        self.0.design_parameters()
    }
    fn parameter(&self, name: &str) -> Result<f64, VehicleError> {
        self.0.parameter(name)
    }
    fn with_parameter(&self, name: &str, value: f64) -> Result<Self, VehicleError> {
        Ok(Wrapped(self.0.with_parameter(name, value)?, self.1))
    }
    fn corners(&self) -> Vec<Corner> {
        self.0.corners()
    }
    fn static_wheel_loads(&self) -> Vec<f64> {
        self.0.static_wheel_loads()
    }
    fn sensitivity(&self, name: &str) -> Result<(DMatrix<f64>, DMatrix<f64>), VehicleError> {
        let (dc, dk) = self.0.sensitivity(name)?;
        Ok(match (self.1, name) {
            (Broken::WrongSlope, "damping") => (dc * 0.5, dk),
            _ => (dc, dk),
        })
    }
}

#[test]
fn a_model_that_breaks_design_linearity_is_refused_by_name() {
    let car = thesis::section_3_5(16e3, 1200.0).unwrap();
    let ex = ridehold_response::RoadExcitation::from_class(
        Iso8608Class::C,
        25.0,
        Correlation::Uncorrelated,
    )
    .unwrap();
    let shaped = ex.with_shape(RoadShape::new(2.5, 0.0).unwrap());
    // the honest model passes
    Evaluator::new(&car, &ex, &["spring_stiffness", "damping"]).unwrap();
    for (broken, name, needle) in [
        (Broken::MassFollowsSpring, "spring_stiffness", "mass matrix"),
        (Broken::WrongSlope, "damping", "affine"),
        (Broken::Nonlinear, "spring_stiffness", "affine"),
    ] {
        let model = Wrapped(car, broken);
        let check = |r: Result<(), ResponseError>| match r {
            Err(ResponseError::ModelRule { parameter, rule }) => {
                assert_eq!(parameter, name, "{broken:?}");
                assert!(rule.contains(needle), "{broken:?}: {rule}");
            }
            other => panic!("{broken:?}: {other:?}"),
        };
        check(Evaluator::new(&model, &ex, &[name]).map(|_| ()));
        check(Composed::new(&model, &ex, &[name], true).map(|_| ()));
        check(SpectralEngine::new(&model, &shaped, &[name], false).map(|_| ()));
        // with the parameter not free, nothing relies on the rule
        Evaluator::new(&model, &ex, &[]).unwrap();
    }
}
