//! Runs the default evaluation and the prepared evaluator of the Table 5.2 pitch car in a loop, for profilers
//! (`perf record --call-graph dwarf target/release/examples/hot_path`; `hot_path gradient` runs the
//! gradient alone).

use ridehold_response::{evaluate, Correlation, Evaluator, Index, Measure, RoadExcitation};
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
    let n = 300_000;
    // `hot_path prepared` profiles the prepared evaluator alone.
    let only_prepared =
        std::env::args().any(|a| a == "prepared" || a == "value" || a == "gradient");
    let t = std::time::Instant::now();
    let mut s = 0.0;
    for _ in 0..if only_prepared { 0 } else { n } {
        s += evaluate(std::hint::black_box(&car), &road)
            .expect("stable")
            .j2;
    }
    println!(
        "evaluate: {:.3} us per evaluation ({s:.1})",
        t.elapsed().as_secs_f64() * 1e6 / n as f64
    );
    // The prepared evaluator over the four design parameters, values varied slightly.
    let names = car.design_parameters();
    let values: Vec<f64> = names
        .iter()
        .map(|p| car.parameter(p).expect("known"))
        .collect();
    let mut prepared = Evaluator::new(&car, &road, names).expect("valid");
    let t = std::time::Instant::now();
    let mut s = 0.0;
    let mut v = values.clone();
    for i in 0..n {
        v[0] = values[0] * (1.0 + 1e-6 * (i % 7) as f64);
        s += prepared
            .evaluate(std::hint::black_box(&v))
            .expect("stable")
            .j2;
    }
    println!(
        "prepared evaluator: {:.3} us per evaluation ({s:.1})",
        t.elapsed().as_secs_f64() * 1e6 / n as f64
    );
    // The prepared value and the 4-parameter gradient of J2 (the optimiser's step); not with
    // `hot_path value`, which profiles the value alone.
    if std::env::args().any(|a| a == "value") {
        return;
    }
    let holding = [(Measure::Index(Index::RoadHolding), 1.0)];
    let mut gradient = vec![0.0; names.len()];
    // `hot_path gradient` profiles the gradient alone, again and again at one evaluated point.
    if std::env::args().any(|a| a == "gradient") {
        prepared.evaluate(&values).expect("stable");
        let t = std::time::Instant::now();
        let mut s = 0.0;
        for _ in 0..n {
            s += prepared
                .gradient_into(std::hint::black_box(&holding), &mut gradient)
                .expect("differentiable");
        }
        println!(
            "prepared gradient alone: {:.3} us per gradient ({s:.1})",
            t.elapsed().as_secs_f64() * 1e6 / n as f64
        );
        return;
    }
    let t = std::time::Instant::now();
    let mut s = 0.0;
    for i in 0..n {
        v[0] = values[0] * (1.0 + 1e-6 * (i % 7) as f64);
        prepared.evaluate(std::hint::black_box(&v)).expect("stable");
        s += prepared
            .gradient_into(&holding, &mut gradient)
            .expect("differentiable");
    }
    println!(
        "prepared value and gradient: {:.3} us per evaluation ({s:.1})",
        t.elapsed().as_secs_f64() * 1e6 / n as f64
    );
}
