//! The elasticities (p/J) dJ/dp from the adjoint against central differences of the response
//! itself, on the delayed pitch car and the full car (J1, J2 and the ISO 2631-1 total).

mod common;

use common::*;
use ridehold_response::{sensitivities, Correlation, Engine, Index};
use ridehold_road::Iso8608Class;
use ridehold_vehicle::VehicleModel;

/// Central differences with a relative step of 1e-5: truncation about (1e-5)^2 of the
/// elasticity's curvature, rounding about 1e-16 / 1e-5 of J; 1e-6 absolute allowed on
/// elasticities of order 0.01-1.
fn check<V: VehicleModel>(car: &V) {
    let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    let s = sensitivities(car, &ex).unwrap();
    assert_eq!(s.len(), car.design_parameters().len());
    let names = car.design_parameters();
    let values: Vec<f64> = names.iter().map(|n| car.parameter(n).unwrap()).collect();
    let mut engine = Engine::new(car, &ex, names, true).unwrap();
    let mut at = |v: &[f64]| {
        let r = engine.response(v).unwrap();
        [Index::Comfort, Index::RoadHolding, Index::ComfortIso2631].map(|i| i.of(&r))
    };
    let base = at(&values);
    let h = 1e-5;
    for (k, sk) in s.iter().enumerate() {
        assert_eq!(sk.name, names[k]);
        let (mut up, mut down) = (values.clone(), values.clone());
        up[k] *= 1.0 + h;
        down[k] *= 1.0 - h;
        let (a, b) = (at(&up), at(&down));
        for (i, got) in [sk.j1, sk.j2, sk.iso2631].into_iter().enumerate() {
            let fd = (a[i] - b[i]) / (2.0 * h * base[i]);
            assert!(
                (got - fd).abs() < 1e-6,
                "{} index {i}: adjoint {got}, differences {fd}",
                sk.name
            );
        }
    }
}

#[test]
fn pitch_car_elasticities_match_differences() {
    check(&pitch_table_5_2());
}

#[test]
fn full_car_elasticities_match_differences() {
    check(&ridehold_vehicle::FullCar::example());
}
