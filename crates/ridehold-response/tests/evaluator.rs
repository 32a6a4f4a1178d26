//! The prepared evaluator against the independent Bartels-Stewart path, over wide random
//! parameter ranges, for every model and input correlation; and its errors.

mod common;

use common::*;
use proptest::prelude::*;
use ridehold_response::{
    evaluate_with, Correlation, Evaluator, ResponseError, RoadExcitation, Solver,
};
use ridehold_road::Iso8608Class;
use ridehold_vehicle::{VehicleError, VehicleModel};

/// Every design parameter of `car` set to `values` through the model, evaluated by the thesis's
/// direct method (faer's LU on the $n(n+1)/2$ unknowns of $P$: no kernel shared with the
/// evaluator's second-order reduction), against the evaluator prepared at `car`'s own values.
/// Agreement to 1e-9 relative leaves four orders of magnitude for the conditioning of the
/// 8-state problems. The reference was Bartels-Stewart until a random case found its limit: on a
/// heavily overdamped quarter car ($k_s$ = 2399 N/m, $c_s$ = 16420 N s/m, 1 m/s; kept in the
/// regressions file) its Schur-form rounding puts the RMS travel 2.4e-9 off the closed form
/// $\sqrt{q(m_s + m_u)/(2c_s)}$, the direct method 2.4e-11 and the evaluator 4e-16.
fn agree<V: VehicleModel>(car: &V, ex: &RoadExcitation, values: &[f64]) {
    let names = car.design_parameters();
    let mut moved = car.clone();
    for (n, &v) in names.iter().zip(values) {
        moved = moved.with_parameter(n, v).unwrap();
    }
    let reference = evaluate_with(&moved, ex, Solver::Direct).unwrap();
    let mut eval = Evaluator::new(car, ex, names).unwrap();
    let fast = eval.evaluate(values).unwrap();
    let full = eval.response(values).unwrap();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
    assert!(
        rel(fast.j1, reference.j1) < 1e-9,
        "J1 {} vs {}",
        fast.j1,
        reference.j1
    );
    assert!(
        rel(fast.j2, reference.j2) < 1e-9,
        "J2 {} vs {}",
        fast.j2,
        reference.j2
    );
    for (w, r) in full.wheels.iter().zip(&reference.wheels) {
        assert_eq!(w.wheel, r.wheel);
        assert!(rel(w.tyre_load_rms, r.tyre_load_rms) < 1e-9);
        assert!(rel(w.suspension_deflection_rms, r.suspension_deflection_rms) < 1e-9);
    }
    assert!(
        rel(
            full.vertical_acceleration_rms,
            reference.vertical_acceleration_rms
        ) < 1e-9
    );
    if reference.angular_acceleration_rms > 0.0 {
        assert!(
            rel(
                full.angular_acceleration_rms,
                reference.angular_acceleration_rms
            ) < 1e-9
        );
    }
    assert!(eval.vehicle().parameter(names[0]).unwrap() - values[0] == 0.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn quarter_car_matches_the_direct_method(ks in 1e3f64..1e5, cs in 50.0f64..2e4, v in 1.0f64..70.0) {
        agree(&qcm(16e3, 1200.0), &class(Iso8608Class::C, v, Correlation::Uncorrelated), &[ks, cs]);
    }

    #[test]
    fn roll_car_matches_the_direct_method(ks in 1e3f64..1e5, cs in 50.0f64..2e4, kr in 0.0f64..1e5, v in 1.0f64..70.0) {
        agree(&roll(10e3, 1000.0, 7.5e3), &class(Iso8608Class::B, v, Correlation::Uncorrelated), &[ks, cs, kr]);
    }

    #[test]
    fn pitch_car_matches_the_direct_method(
        kf in 1e3f64..1e5, cf in 50.0f64..2e4, kr in 1e3f64..1e5, cr in 50.0f64..2e4,
        v in 1.0f64..70.0, delayed in any::<bool>(),
    ) {
        let corr = if delayed { Correlation::Delayed } else { Correlation::InPhase };
        let car = pitch_table_5_2();
        let names = car.design_parameters();
        // the model's order of design parameters
        let values: Vec<f64> = names.iter().map(|n| match *n {
            "front.spring_stiffness" => kf,
            "front.damping" => cf,
            "rear.spring_stiffness" => kr,
            _ => cr,
        }).collect();
        agree(&car, &class(Iso8608Class::B, v, corr), &values);
    }
}

#[test]
fn a_subset_of_parameters_and_repeated_evaluations() {
    let car = pitch_table_5_2();
    let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    let mut eval = Evaluator::new(&car, &ex, &["rear.damping"]).unwrap();
    assert_eq!(eval.parameters(), ["rear.damping"]);
    let first = eval.evaluate(&[3000.0]).unwrap();
    let _ = eval.evaluate(&[900.0]).unwrap();
    // buffers are reused: the same values give bit-identical results in any order
    assert_eq!(eval.evaluate(&[3000.0]).unwrap(), first);
    let reference = evaluate_with(
        &car.with_parameter("rear.damping", 3000.0).unwrap(),
        &ex,
        Solver::Direct,
    )
    .unwrap();
    assert!((first.j2 - reference.j2).abs() < 1e-9 * reference.j2);
    assert_eq!(eval.variances().len(), eval.output_names().count());
    assert_eq!(eval.covariance().len(), 64);
}

/// An evaluator moved to another road (`set_excitation`, what a speed sweep does at each speed)
/// gives the same values and gradients, to the bit, as one prepared on that road, for every
/// model, from a delayed road to an in-phase, an uncorrelated and two more delayed ones; and it
/// refuses a shaped road by name. The design stays the same, so every move but the one back to
/// a delayed road (which needs $A$ again) keeps the matrices and the Lyapunov factors of the
/// last evaluation: the reused factors give the bits of fresh ones.
#[test]
fn an_evaluator_moved_to_another_road_is_the_one_prepared_there() {
    use ridehold_response::{Index, Measure};
    fn check<V: VehicleModel>(car: &V) {
        let names = car.design_parameters();
        let values: Vec<f64> = names
            .iter()
            .map(|n| 1.1 * car.parameter(n).unwrap() + 1.0)
            .collect();
        let combination = [
            (Measure::Index(Index::Comfort), 0.5),
            (Measure::Index(Index::RoadHolding), 1e-3),
        ];
        let start = class(Iso8608Class::B, 25.0, Correlation::Delayed);
        let mut moved = Evaluator::new(car, &start, names).unwrap();
        moved.evaluate(&values).unwrap();
        for (v, corr) in [
            (3.0, Correlation::InPhase),
            (40.0, Correlation::Uncorrelated),
            (7.0, Correlation::Delayed),
            (12.0, Correlation::Delayed),
        ] {
            let road = class(Iso8608Class::C, v, corr);
            moved.set_excitation(&road).unwrap();
            let mut fresh = Evaluator::new(car, &road, names).unwrap();
            // the same result or the same refusal (the full car's warp has no stationary
            // variance on uncorrelated wheel tracks); Debug prints every bit of an f64
            let (a, b) = (moved.response(&values), fresh.response(&values));
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "{}", car.model_name());
            if a.is_ok() {
                assert_eq!(
                    moved.gradient(&combination).unwrap(),
                    fresh.gradient(&combination).unwrap(),
                    "{} at {v} m/s {corr:?}",
                    car.model_name()
                );
            }
        }
        let shaped = start.with_shape(ridehold_response::RoadShape::new(2.0, 0.01).unwrap());
        assert!(matches!(
            moved.set_excitation(&shaped),
            Err(ResponseError::WhiteRoadOnly)
        ));
    }
    check(&qcm(16e3, 1200.0));
    check(&roll(10e3, 1000.0, 7500.0));
    check(&pitch_table_5_2());
    check(&ridehold_vehicle::FullCar::example());
}

#[test]
fn bad_parameters_and_values_are_typed_errors() {
    let car = pitch_table_5_2();
    let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    assert!(matches!(
        Evaluator::new(&car, &ex, &["sprung_mass"]),
        Err(ResponseError::NotADesignParameter { ref name, .. }) if name == "sprung_mass"
    ));
    assert!(matches!(
        Evaluator::new(&car, &ex, &["front.dampng"]),
        Err(ResponseError::NotADesignParameter { .. })
    ));
    // a name given twice would move its parameter twice per step: refused by every engine
    assert!(matches!(
        Evaluator::new(&car, &ex, &["front.damping", "rear.damping", "front.damping"]),
        Err(ResponseError::RepeatedParameter { ref name }) if name == "front.damping"
    ));
    let mut eval = Evaluator::new(&car, &ex, &["front.damping", "rear.damping"]).unwrap();
    assert!(matches!(
        eval.evaluate(&[1000.0]),
        Err(ResponseError::Count { .. })
    ));
    for bad in [-5.0, 0.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            eval.evaluate(&[bad, 1000.0]),
            Err(ResponseError::Vehicle(VehicleError::NotPositive { ref field, .. })) if field == "front.damping"
        ));
    }
    // a failed evaluation leaves the evaluator usable
    assert!(eval.evaluate(&[1440.0, 2125.0]).unwrap().j2 > 0.0);
}
