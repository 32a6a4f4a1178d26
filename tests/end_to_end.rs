//! End-to-end tests of the facade crate: the three models through `ridehold::*` only.

use approx::assert_relative_eq;
use ridehold::response::{evaluate, evaluate_with, Correlation, Solver};
use ridehold::road::Iso8608Class;
use ridehold::vehicle::closed_form::quarter_car as qc;
use ridehold::vehicle::{
    thesis, AxleParameters, PitchHalfCar, PitchHalfCarParameters, QuarterCar, QuarterCarParameters,
    VehicleModel,
};

fn qcm() -> QuarterCar {
    thesis::section_3_5(16e3, 1200.0).unwrap()
}

#[test]
fn rms_scales_with_the_square_root_of_roughness_times_speed() {
    let car = qcm();
    let r1 = evaluate(
        &car,
        &ridehold_response::RoadExcitation::from_class(
            Iso8608Class::B,
            10.0,
            Correlation::Uncorrelated,
        )
        .unwrap(),
    )
    .unwrap();
    let r2 = evaluate(
        &car,
        &ridehold_response::RoadExcitation::from_class(
            Iso8608Class::D,
            40.0,
            Correlation::Uncorrelated,
        )
        .unwrap(),
    )
    .unwrap();
    assert_relative_eq!(r2.j1, 8.0 * r1.j1, max_relative = 1e-12);
    assert_relative_eq!(r2.j2, 8.0 * r1.j2, max_relative = 1e-12);
}

/// The heave acceleration of a roll half car is that of a QCM with half the sprung mass, with
/// half the variance because the two sides' inputs are uncorrelated (section 4.4, P77).
#[test]
fn roll_car_heave_is_half_a_quarter_car_variance() {
    let car = thesis::table_4_1(20e3, 1500.0, 0.0).unwrap();
    let ex = ridehold_response::RoadExcitation::from_class(
        Iso8608Class::C,
        20.0,
        Correlation::Uncorrelated,
    )
    .unwrap();
    let r = evaluate(&car, &ex).unwrap();
    let quarter = QuarterCarParameters {
        sprung_mass: 300.0,
        unsprung_mass: 40.0,
        tyre_stiffness: 110e3,
        spring_stiffness: 20e3,
        damping: 1500.0,
    };
    let q = ex.intensity();
    assert_relative_eq!(
        r.vertical_acceleration_rms,
        qc::comfort_index(&quarter, q) / 2f64.sqrt(),
        max_relative = 1e-9
    );
    assert_eq!(car.design_parameters().len(), 3);
}

#[test]
fn pitch_car_decouples_into_two_quarter_cars_at_dynamic_index_one() {
    // I_y = m_s b1 b2: the body's mass splits into two point masses over the axles, which then
    // move independently; with in-phase or delayed input each axle is a QCM.
    let axle = AxleParameters {
        unsprung_mass: 40.0,
        tyre_stiffness: 110e3,
        spring_stiffness: 15e3,
        damping: 1400.0,
    };
    let car = PitchHalfCar::new(PitchHalfCarParameters {
        sprung_mass: 600.0,
        pitch_inertia: 600.0 * 1.2 * 1.3,
        cg_to_front_axle: 1.2,
        cg_to_rear_axle: 1.3,
        head_height: 0.0,
        head_ahead: 0.0,
        front: axle,
        rear: axle,
    })
    .unwrap();
    let ex =
        ridehold_response::RoadExcitation::from_class(Iso8608Class::B, 25.0, Correlation::Delayed)
            .unwrap();
    let r = evaluate_with(&car, &ex, Solver::BartelsStewart).unwrap();
    let q = ex.intensity();
    for (wheel, ms) in [(0, 600.0 * 1.3 / 2.5), (1, 600.0 * 1.2 / 2.5)] {
        let quarter = QuarterCarParameters {
            sprung_mass: ms,
            unsprung_mass: 40.0,
            tyre_stiffness: 110e3,
            spring_stiffness: 15e3,
            damping: 1400.0,
        };
        assert_relative_eq!(
            r.wheels[wheel].tyre_load_rms,
            qc::road_holding_index(&quarter, q),
            max_relative = 1e-9
        );
    }
}
