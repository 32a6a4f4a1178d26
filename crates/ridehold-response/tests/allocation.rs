//! The prepared evaluator's hot path allocates nothing (issue 9): a value, a value with its
//! exact gradient, a repeat of the last values, and the optimiser's response written into the
//! one it keeps, on the pitch half car and the full car with
//! their delays. Counted on this thread by `allocation-counter`'s global allocator, which this
//! binary alone links.

use ridehold_response::{Correlation, Engine, Evaluator, Index, Measure, RoadExcitation};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::{thesis, FullCar, VehicleModel};

fn hot_path_allocates_nothing<V: VehicleModel>(car: &V, names: &[&str]) {
    let road = RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Delayed,
    )
    .unwrap();
    let values: Vec<f64> = names.iter().map(|n| car.parameter(n).unwrap()).collect();
    let mut other = values.clone();
    other[0] *= 1.001;
    let mut e = Evaluator::new(car, &road, names).unwrap();
    let holding = [(Measure::Index(Index::RoadHolding), 1.0)];
    let mut gradient = vec![0.0; names.len()];
    // the first gradient builds the kept buffers, the first response the one kept by its
    // caller (the optimiser's); every later call reuses them
    e.evaluate(&values).unwrap();
    e.gradient_into(&holding, &mut gradient).unwrap();
    let mut kept = e.response(&values).unwrap();
    let counted = allocation_counter::measure(|| {
        for v in [&other, &values, &values] {
            e.evaluate(v).unwrap();
            e.gradient_into(&holding, &mut gradient).unwrap();
        }
        for v in [&values, &other] {
            e.response_into(v, &mut kept).unwrap();
            e.gradient_into(&holding, &mut gradient).unwrap();
        }
    });
    assert_eq!(
        counted.count_total, 0,
        "{} allocations",
        counted.count_total
    );
    // the counter counts: the allocating form of the gradient is seen
    let seen = allocation_counter::measure(|| {
        e.gradient(&holding).unwrap();
    });
    assert!(seen.count_total > 0);
}

#[test]
fn the_prepared_pitch_car_allocates_nothing() {
    let car = thesis::table_5_2_road_holding().unwrap();
    let names = car.design_parameters();
    hot_path_allocates_nothing(&car, names);
}

#[test]
fn the_prepared_full_car_allocates_nothing() {
    let car = FullCar::example();
    hot_path_allocates_nothing(
        &car,
        &[
            "front.spring_stiffness",
            "front.damping",
            "rear.spring_stiffness",
            "rear.damping",
        ],
    );
}

/// The ISO 2631-1 weighted engine's white-road fast path (plant plus the weighting filters in
/// their modal coordinates) writes its response, the weighted values and their comfort
/// reaction included, into the one its caller keeps without allocating; and its exact
/// gradient of the ISO total with J2 (`Engine::gradient_into`) allocates nothing either.
fn weighted_fast_path_allocates_nothing<V: VehicleModel>(car: &V) {
    let road = RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Delayed,
    )
    .unwrap();
    let dampers = ["front.damping", "rear.damping"];
    let mut e = Engine::new(car, &road, &dampers, true).unwrap();
    let values: Vec<f64> = dampers.iter().map(|n| car.parameter(n).unwrap()).collect();
    let other = [values[0] * 1.01, values[1] * 0.99];
    let combination = [
        (Measure::Index(Index::ComfortIso2631), 1.0),
        (Measure::Index(Index::RoadHolding), 1e-4),
    ];
    let mut gradient = vec![0.0; dampers.len()];
    let mut kept = e.response(&values).unwrap();
    e.response_into(&other, &mut kept).unwrap();
    e.gradient_into(&combination, &mut gradient).unwrap();
    let counted = allocation_counter::measure(|| {
        for v in [&values[..], &other[..], &values[..]] {
            e.response_into(v, &mut kept).unwrap();
            e.gradient_into(&combination, &mut gradient).unwrap();
        }
    });
    assert_eq!(
        counted.count_total, 0,
        "{} allocations",
        counted.count_total
    );
    // the kept response is the fresh one
    assert_eq!(kept, e.response(&values).unwrap());
    assert!(kept.iso2631.as_ref().is_some_and(|w| w.total > 0.0));
}

/// W_k and W_d on the pitch car with its delay.
#[test]
fn the_weighted_fast_path_allocates_nothing_on_the_pitch_car() {
    weighted_fast_path_allocates_nothing(&thesis::table_5_2_road_holding().unwrap());
}

/// W_k and two W_d on the full car with its two delayed tracks.
#[test]
fn the_weighted_fast_path_allocates_nothing_on_the_full_car() {
    weighted_fast_path_allocates_nothing(&FullCar::example());
}

/// A speed sweep moves its engines to every speed ([`Evaluator::set_excitation`]): once the
/// evaluator's buffers hold a road of that shape (its tracks, noise pairs, delays and delay
/// groups), a move to another speed and the evaluation there allocate nothing, on the pitch
/// half car and on the full car.
#[test]
fn moving_to_another_speed_allocates_nothing() {
    fn check<V: VehicleModel>(car: &V) {
        let at = |v: f64| {
            RoadExcitation::new(Road::from_class(Iso8608Class::B), v, Correlation::Delayed).unwrap()
        };
        let names = car.design_parameters();
        let values: Vec<f64> = names.iter().map(|n| car.parameter(n).unwrap()).collect();
        let mut e = Evaluator::new(car, &at(25.0), names).unwrap();
        // the first move fills the spare buffers
        e.set_excitation(&at(26.0)).unwrap();
        e.evaluate(&values).unwrap();
        let roads: Vec<RoadExcitation> = [3.0, 40.0, 70.0].into_iter().map(at).collect();
        let counted = allocation_counter::measure(|| {
            for road in &roads {
                e.set_excitation(road).unwrap();
                e.evaluate(&values).unwrap();
            }
        });
        assert_eq!(
            counted.count_total,
            0,
            "{}: {} allocations",
            car.model_name(),
            counted.count_total
        );
    }
    check(&thesis::table_5_2_road_holding().unwrap());
    check(&FullCar::example());
}

/// A simulation's memory does not grow with its duration (issue 32): the road is streamed
/// block by block and the statistics accumulate as it runs, so the peak of a 5000 s drive of
/// the quarter car (8.6 million steps, beyond the 2^23 samples a road synthesised in one piece
/// could hold) is that of a 500 s drive, to 1 %.
#[test]
fn a_simulation_s_memory_does_not_grow_with_its_duration() {
    let car = thesis::section_3_5(16e3, 1200.0).unwrap();
    let road = RoadExcitation::new(
        Road::from_class(Iso8608Class::C),
        25.0,
        Correlation::Uncorrelated,
    )
    .unwrap();
    let peak = |duration: f64| {
        let options = ridehold_response::SimulationOptions {
            duration,
            ..Default::default()
        };
        let mut steps = 0;
        let info = allocation_counter::measure(|| {
            steps = ridehold_response::simulate(&car, &road, &options)
                .unwrap()
                .steps;
        });
        (info.bytes_max, steps)
    };
    let (short, _) = peak(500.0);
    let (long, steps) = peak(5000.0);
    assert!(steps > 1 << 23, "{steps} steps");
    assert!(
        (long as f64 / short as f64 - 1.0).abs() < 0.01,
        "peak {long} bytes over 5000 s against {short} over 500 s"
    );
}
