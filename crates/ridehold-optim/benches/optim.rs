#![allow(missing_docs)] // criterion_group! generates undocumented items
//! Optimiser benchmarks: the 4-parameter road-holding optimum of the Table 5.2 vehicle with
//! delayed input, the comfort speed sweep of Fig. 5.8 (1 to 70 m/s) and a 300 x 300 grid of J2,
//! against a baseline
//! measured in the same run (one evaluation with gradient).

use std::cell::Cell;

use argmin::core::{CostFunction, Error, Executor, Gradient};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use ridehold_optim::studies::speed_sweep;
use ridehold_optim::{optimise, Options};
use ridehold_response::{index_gradient, Correlation, Index, RoadExcitation};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::thesis;

/// A 4-parameter problem whose cost is negligible, $\sum_i (i + 1)(x_i - 1)^2 + x_i^4/10$: what
/// argmin's L-BFGS costs per evaluation by itself (its vectors, states and line-search executors).
struct Quartic {
    evaluations: Cell<u64>,
}

impl CostFunction for Quartic {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        self.evaluations.set(self.evaluations.get() + 1);
        Ok(x.iter()
            .enumerate()
            .map(|(i, v)| (1.0 + i as f64) * (v - 1.0).powi(2) + 0.1 * v.powi(4))
            .sum())
    }
}

impl Gradient for Quartic {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, x: &Vec<f64>) -> Result<Vec<f64>, Error> {
        Ok(x.iter()
            .enumerate()
            .map(|(i, v)| 2.0 * (1.0 + i as f64) * (v - 1.0) + 0.4 * v.powi(3))
            .collect())
    }
}

/// L-BFGS with the library's settings (memory 8, More-Thuente, the same tolerances) on
/// [`Quartic`]; returns the number of cost evaluations.
fn argmin_alone() -> u64 {
    let solver = LBFGS::new(MoreThuenteLineSearch::new(), 8)
        .with_tolerance_grad(1e-7)
        .unwrap()
        .with_tolerance_cost(1e-13)
        .unwrap();
    let result = Executor::new(
        Quartic {
            evaluations: Cell::new(0),
        },
        solver,
    )
    .configure(|s| s.param(vec![0.5, 0.9, 1.2, 0.7]).max_iters(100))
    .run()
    .unwrap();
    result.problem.problem.map_or(0, |p| p.evaluations.get())
}

fn bench(c: &mut Criterion) {
    let t52 = thesis::table_5_2(10e3, 1500.0, 10e3, 1500.0).unwrap();
    let ex = RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Delayed,
    )
    .unwrap();
    let names = [
        "front.spring_stiffness",
        "front.damping",
        "rear.spring_stiffness",
        "rear.damping",
    ];
    let mut g = c.benchmark_group("optimiser");
    // argmin's own LBFGS and its cost per evaluation on Vec<f64> (the library runs the same
    // iterates by `Lbfgs` on stack vectors, without argmin's per-iteration line-search
    // executor: `src/lbfgs.rs`), for comparison between builds
    eprintln!(
        "argmin L-BFGS alone: {} cost evaluations per run",
        argmin_alone()
    );
    g.bench_function(
        "argmin L-BFGS alone on a 4-parameter quartic (its cost negligible)",
        |b| b.iter(argmin_alone),
    );
    g.bench_function(
        "baseline: one J2 evaluation with its 4-parameter gradient",
        |b| b.iter(|| index_gradient(black_box(&t52), &ex, Index::RoadHolding, &names).unwrap()),
    );
    g.bench_function(
        "Table 5.2 road-holding optimum, delayed, 4 parameters",
        |b| b.iter(|| optimise(black_box(&t52), &ex, &Options::new(Index::RoadHolding)).unwrap()),
    );
    let full = ridehold_vehicle::FullCar::example();
    g.bench_function(
        "full car: one J2 evaluation with its 4-parameter gradient",
        |b| b.iter(|| index_gradient(black_box(&full), &ex, Index::RoadHolding, &names).unwrap()),
    );
    g.bench_function(
        "full car road-holding optimum, delayed, 4 parameters",
        |b| b.iter(|| optimise(black_box(&full), &ex, &Options::new(Index::RoadHolding)).unwrap()),
    );
    let pi2 = std::f64::consts::PI.powi(2);
    let sym = thesis::table_5_1(pi2 * 300.0, 1500.0).unwrap();
    let speeds: Vec<f64> = (1..=70).map(f64::from).collect();
    g.sample_size(10);
    g.bench_function("Fig. 5.8 comfort sweep, 1 to 70 m/s", |b| {
        b.iter(|| {
            speed_sweep(black_box(&sym), &ex, &Options::new(Index::Comfort), &speeds).unwrap()
        })
    });
    let ks: Vec<f64> = (0..300).map(|i| 5e3 + 50.0 * i as f64).collect();
    let cs: Vec<f64> = (0..300).map(|i| 500.0 + 10.0 * i as f64).collect();
    g.bench_function("300 x 300 grid of J2, Table 5.2, delayed (rayon)", |b| {
        b.iter(|| {
            ridehold_optim::studies::grid(
                black_box(&t52),
                &ex,
                Index::RoadHolding,
                ("front.spring_stiffness", &ks),
                ("front.damping", &cs),
            )
            .unwrap()
        })
    });
    g.finish();

    // Issue 9's end-to-end ratio in one run, in process and on one thread: the cost per
    // optimiser evaluation of `ridehold sweep table-5-2-pitch.toml --objective road-holding
    // --speeds 1:70:0.1` against one point of the 300 x 300 damper grid of the same car
    let pitch = thesis::table_5_2_road_holding().unwrap();
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let sweep_speeds: Vec<f64> = (0..=690).map(|i| 1.0 + 0.1 * f64::from(i)).collect();
    // as the CLI's CSV, which has no column for the file's own design
    let holding = Options {
        report_initial: false,
        ..Options::new(Index::RoadHolding)
    };
    let evaluations: u64 = speed_sweep(&pitch, &ex, &holding, &sweep_speeds)
        .unwrap()
        .iter()
        .map(|p| p.optimum.evaluations)
        .sum();
    eprintln!(
        "road-holding sweep 1:70:0.1: {evaluations} optimiser evaluations; the grid: 90000 points"
    );
    let dampers: Vec<f64> = (0..300)
        .map(|i| 500.0 + 2500.0 * f64::from(i) / 299.0)
        .collect();
    let mut g = c.benchmark_group("issue 9: sweep per evaluation against a grid point, one thread");
    g.sample_size(10);
    g.bench_function(
        "road-holding sweep 1:70:0.1 m/s, Table 5.2 pitch car",
        |b| b.iter(|| speed_sweep(black_box(&pitch), &ex, &holding, &sweep_speeds).unwrap()),
    );
    g.bench_function("300 x 300 grid of J2 over the two dampers, same car", |b| {
        b.iter(|| {
            one_thread.install(|| {
                ridehold_optim::studies::grid(
                    black_box(&pitch),
                    &ex,
                    Index::RoadHolding,
                    ("front.damping", &dampers),
                    ("rear.damping", &dampers),
                )
                .unwrap()
            })
        })
    });
    g.finish();
}

/// Issue 34's targets, each against its baseline in the same run: a three-case mean optimum
/// against the single-case one, and a tolerance Monte Carlo of 1e5 designs against a grid of as
/// many points (one thread each).
fn robust_design(c: &mut Criterion) {
    use ridehold_optim::{optimise_cases, tolerance_study, Aggregate, LoadCase, ToleranceOptions};
    use ridehold_vehicle::load_case::{with_point_masses, PointMass};
    use ridehold_vehicle::Vehicle;
    let car: Vehicle = thesis::table_5_2_road_holding().unwrap().into();
    let road =
        |class, v| RoadExcitation::new(Road::from_class(class), v, Correlation::Delayed).unwrap();
    let laden =
        |m: f64, x: f64| with_point_masses(&car, &[PointMass { mass: m, x, z: 0.1 }]).unwrap();
    let cases = vec![
        LoadCase {
            name: "alone".into(),
            weight: 0.5,
            vehicle: car.clone(),
            excitation: road(Iso8608Class::B, 25.0),
        },
        LoadCase {
            name: "laden".into(),
            weight: 0.3,
            vehicle: laden(120.0, -0.9),
            excitation: road(Iso8608Class::C, 15.0),
        },
        LoadCase {
            name: "towing".into(),
            weight: 0.2,
            vehicle: laden(60.0, -1.6),
            excitation: road(Iso8608Class::B, 20.0),
        },
    ];
    let comfort = Options::new(Index::Comfort);
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("issue 34: robust design against its baselines");
    g.sample_size(10);
    g.bench_function(
        "single-case comfort optimum, Table 5.2 car (baseline)",
        |b| b.iter(|| optimise(black_box(&car), &cases[0].excitation, &comfort).unwrap()),
    );
    g.bench_function(
        "three-case mean comfort optimum, same car (target <= 3x)",
        |b| b.iter(|| optimise_cases(black_box(&cases), &comfort, Aggregate::Mean).unwrap()),
    );
    let dampers: Vec<f64> = (0..316)
        .map(|i| 1000.0 + 1500.0 * f64::from(i) / 315.0)
        .collect();
    g.bench_function(
        "316 x 316 grid of J1 over the two dampers, one thread (baseline)",
        |b| {
            b.iter(|| {
                one_thread.install(|| {
                    ridehold_optim::studies::grid(
                        black_box(&car),
                        &cases[0].excitation,
                        Index::Comfort,
                        ("front.damping", &dampers),
                        ("rear.damping", &dampers),
                    )
                    .unwrap()
                })
            })
        },
    );
    let tolerances = vec![
        ("front.damping".to_string(), 0.1),
        ("rear.damping".to_string(), 0.1),
    ];
    let options = ToleranceOptions {
        samples: 99_856,
        seed: 1,
        constraints: Vec::new(),
        interrupt: None,
    };
    g.bench_function(
        "tolerance Monte Carlo of 99856 designs, one thread (target <= 2x)",
        |b| {
            b.iter(|| {
                one_thread.install(|| {
                    tolerance_study(black_box(&car), &cases[0].excitation, &tolerances, &options)
                        .unwrap()
                })
            })
        },
    );
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(3));
    targets = bench, robust_design
}
criterion_main!(benches);
