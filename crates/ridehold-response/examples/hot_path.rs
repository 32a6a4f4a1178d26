//! Runs the default evaluation of the Table 5.2 pitch car in a loop, for profilers
//! (`perf record --call-graph dwarf target/release/examples/hot_path`).

use ridehold_response::{evaluate, Correlation, RoadExcitation};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::{AxleParameters, PitchHalfCar, PitchHalfCarParameters};

fn main() {
    let car = PitchHalfCar::new(PitchHalfCarParameters {
        sprung_mass: 600.0,
        pitch_inertia: 1100.0,
        cg_to_front_axle: 1.538,
        cg_to_rear_axle: 1.062,
        head_height: 0.6,
        front: AxleParameters {
            unsprung_mass: 26.0,
            tyre_stiffness: 105e3,
            spring_stiffness: 8497.0,
            damping: 1440.0,
        },
        rear: AxleParameters {
            unsprung_mass: 56.0,
            tyre_stiffness: 121e3,
            spring_stiffness: 14944.0,
            damping: 2125.0,
        },
    })
    .expect("valid vehicle");
    let road = RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Delayed,
    )
    .expect("valid road");
    let n = 300_000;
    let t = std::time::Instant::now();
    let mut s = 0.0;
    for _ in 0..n {
        s += evaluate(std::hint::black_box(&car), &road)
            .expect("stable")
            .j2;
    }
    println!(
        "{:.3} us per evaluation ({s:.1})",
        t.elapsed().as_secs_f64() * 1e6 / n as f64
    );
}
