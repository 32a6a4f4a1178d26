//! Runs the Table 5.2 road-holding sweep of issue 9's end-to-end measurement (1 to 70 m/s in
//! steps of 0.1), for profilers (`perf record target/release/examples/pitch_sweep`);
//! `pitch_sweep N` runs it N times and reports the fastest (for A/B timings).

use ridehold_optim::studies::speed_sweep;
use ridehold_optim::Options;
use ridehold_response::{Correlation, Index, RoadExcitation};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::thesis;

fn main() {
    let car = thesis::table_5_2_road_holding().expect("car");
    let road = RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Delayed,
    )
    .expect("road");
    let speeds: Vec<f64> = (10..=700).map(|i| f64::from(i) / 10.0).collect();
    let repeats: usize = std::env::args()
        .nth(1)
        .map_or(1, |a| a.parse().expect("a number of repeats"));
    let (mut dt, mut points) = (f64::INFINITY, Vec::new());
    for _ in 0..repeats.max(1) {
        let t = std::time::Instant::now();
        points =
            speed_sweep(&car, &road, &Options::new(Index::RoadHolding), &speeds).expect("sweep");
        dt = dt.min(t.elapsed().as_secs_f64());
    }
    let evaluations: u64 = points.iter().map(|p| p.optimum.evaluations).sum();
    println!(
        "{} speeds, {evaluations} evaluations, {:.2} ms, {:.3} us per evaluation",
        points.len(),
        dt * 1e3,
        dt * 1e6 / evaluations as f64
    );
}
