//! The composed engine's weighted value in a loop, for profilers.
use ridehold_response::{Composed, Correlation, Index, Measure, RoadExcitation};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::{thesis, VehicleModel};

fn main() {
    let car = thesis::table_5_2_road_holding().expect("valid vehicle");
    let road = RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Delayed,
    )
    .expect("valid road");
    let names = car.design_parameters();
    let values: Vec<f64> = names
        .iter()
        .map(|p| car.parameter(p).expect("known"))
        .collect();
    let mut composed = Composed::new(&car, &road, names, true).expect("valid");
    let n = 100_000;
    let t = std::time::Instant::now();
    let mut v = values.clone();
    let mut s = 0.0;
    for i in 0..n {
        v[0] = values[0] * (1.0 + 1e-6 * (i % 7) as f64);
        s += composed
            .response(std::hint::black_box(&v))
            .expect("stable")
            .j1;
    }
    println!(
        "composed weighted value: {:.3} us ({s:.3})",
        t.elapsed().as_secs_f64() * 1e6 / n as f64
    );
    // with the 4-parameter gradient of the ISO total (the dense route), `composed_path gradient`
    if std::env::args().any(|a| a == "gradient") {
        let iso = [(Measure::Index(Index::ComfortIso2631), 1.0)];
        let m = 5_000;
        let t = std::time::Instant::now();
        for i in 0..m {
            v[0] = values[0] * (1.0 + 1e-6 * (i % 7) as f64);
            composed.response(std::hint::black_box(&v)).expect("stable");
            s += composed.gradient(&iso).expect("differentiable").0;
        }
        println!(
            "composed weighted value and gradient: {:.3} us ({s:.3})",
            t.elapsed().as_secs_f64() * 1e6 / m as f64
        );
    }
}
