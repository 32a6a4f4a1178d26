//! Runs the prepared evaluator of the bundled full car (14 states, two delayed tracks) in a
//! loop, for profilers (`perf record --call-graph dwarf target/release/examples/full_car_path`).

use ridehold_response::{Correlation, Evaluator, Index, Measure, RoadExcitation};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::{FullCar, VehicleModel};

fn main() {
    let car = FullCar::example();
    let road = RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Delayed,
    )
    .expect("valid road");
    let names = [
        "front.spring_stiffness",
        "front.damping",
        "rear.spring_stiffness",
        "rear.damping",
    ];
    let values: Vec<f64> = names
        .iter()
        .map(|p| car.parameter(p).expect("known"))
        .collect();
    let mut prepared = Evaluator::new(&car, &road, &names).expect("valid");
    let n = 50_000;
    let t = std::time::Instant::now();
    let mut s = 0.0;
    let mut v = values.clone();
    for i in 0..n {
        v[1] = values[1] * (1.0 + 1e-9 * (i % 7) as f64);
        s += prepared
            .evaluate(std::hint::black_box(&v))
            .expect("stable")
            .j2;
    }
    println!(
        "prepared full car: {:.3} us per evaluation ({s:.1})",
        t.elapsed().as_secs_f64() * 1e6 / n as f64
    );
    // with the 4-parameter gradient of J2
    let holding = [(Measure::Index(Index::RoadHolding), 1.0)];
    let mut gradient = vec![0.0; names.len()];
    let t = std::time::Instant::now();
    for i in 0..n {
        v[1] = values[1] * (1.0 + 1e-9 * (i % 7) as f64);
        prepared.evaluate(std::hint::black_box(&v)).expect("stable");
        s += prepared
            .gradient_into(&holding, &mut gradient)
            .expect("differentiable");
    }
    println!(
        "prepared full car, value and gradient: {:.3} us ({s:.1})",
        t.elapsed().as_secs_f64() * 1e6 / n as f64
    );
}
