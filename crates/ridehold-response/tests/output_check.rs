//! Outputs whose variance cancels (issue 35: a tiny pitch inertia printed a wrong J1 with exit
//! 0): every value is certified by a second solver or refused, never wrong.

use ridehold_response::output_check::{cancellation, CHECK_ABOVE};
use ridehold_response::{
    evaluate, evaluate_weighted, evaluate_with, Correlation, ResponseError, RoadExcitation, Solver,
};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::{thesis, VehicleModel};

fn road() -> RoadExcitation {
    RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Delayed,
    )
    .unwrap()
}

#[test]
fn the_bundled_cars_cancel_little() {
    // their factors are 6 to 13: the check costs them nothing and changes nothing
    let car = thesis::table_5_2_road_holding().unwrap();
    assert!(cancellation(&car, &road()).unwrap() < 100.0);
    let full = ridehold_vehicle::FullCar::example();
    assert!(cancellation(&full, &road()).unwrap() < 100.0);
}

#[test]
fn a_tiny_pitch_inertia_is_certified_by_a_second_solver_or_refused() {
    let base = thesis::table_5_2_road_holding().unwrap();
    // J1 tends to 3.335 m/s^2 as the pitch inertia vanishes (a massless pitch)
    let limit = 3.3352;
    for inertia in [1e-2, 1e-3, 1e-4, 1e-5, 1e-8] {
        let car = base.with_parameter("pitch_inertia", inertia).unwrap();
        assert!(
            cancellation(&car, &road()).unwrap() > CHECK_ABOVE,
            "{inertia}"
        );
        match evaluate(&car, &road()) {
            Ok(r) => {
                // accepted only where Bartels-Stewart and the direct method agree
                let bs = evaluate_with(&car, &road(), Solver::BartelsStewart).unwrap();
                let direct = evaluate_with(&car, &road(), Solver::Direct).unwrap();
                assert!(
                    (r.j1 / bs.j1 - 1.0).abs() < 1e-7 && (bs.j1 / direct.j1 - 1.0).abs() < 1e-7
                );
                assert!((r.j1 / limit - 1.0).abs() < 1e-3, "{inertia}: {}", r.j1);
            }
            Err(e) => assert!(
                matches!(e, ResponseError::Inaccurate { .. }),
                "{inertia}: {e}"
            ),
        }
        // the weighted route never prints the second-order solver's cancelled values
        if let Ok(r) = evaluate_weighted(&car, &road()) {
            assert!(
                (r.j1 / limit - 1.0).abs() < 1e-3,
                "{inertia}: weighted {}",
                r.j1
            );
        }
    }
    // at 1e-2 the second-order solver is 6.5e-7 off, and the response is Bartels-Stewart's
    let car = base.with_parameter("pitch_inertia", 1e-2).unwrap();
    let r = evaluate(&car, &road()).unwrap();
    let bs = evaluate_with(&car, &road(), Solver::BartelsStewart).unwrap();
    assert!((r.j1 / bs.j1 - 1.0).abs() < 1e-12);
}
