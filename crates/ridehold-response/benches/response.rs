#![allow(missing_docs)] // criterion_group! generates undocumented items
//! Benchmarks of one evaluation of J1 and J2 (build A, expm for the delay, solve, weight).
//!
//! The numbers in `docs/performance.md` are ratios against baselines measured in the same run:
//! the same evaluation with Bartels-Stewart on nalgebra's Schur form, and with the direct method.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use ridehold_response::lyapunov::{bartels_stewart, RealSchur};
use ridehold_response::{
    evaluate_with, iso2631, noise_term, Composed, Correlation, Evaluator, Index, Measure,
    RoadExcitation, Solver, StateSpace,
};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::{thesis, VehicleModel};

/// The values and a copy 1e-9 apart in relative terms, in turn: the prepared evaluator returns
/// its buffers for a repeat of its last values, and a benchmark must measure the evaluation.
struct Alternating {
    values: [Vec<f64>; 2],
    flip: bool,
}

impl Alternating {
    fn new(values: &[f64]) -> Self {
        let nudged = values.iter().map(|v| v * (1.0 + 1e-9)).collect();
        Alternating {
            values: [values.to_vec(), nudged],
            flip: false,
        }
    }

    fn next(&mut self) -> &[f64] {
        self.flip = !self.flip;
        &self.values[usize::from(self.flip)]
    }
}

fn bench(c: &mut Criterion) {
    let car = thesis::table_5_2_road_holding().unwrap();
    let delayed = RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Delayed,
    )
    .unwrap();
    let mut g = c.benchmark_group("pitch half car, delayed input: J1 and J2 from parameters");
    g.bench_function("default (second-order solver)", |b| {
        b.iter(|| evaluate_with(black_box(&car), &delayed, Solver::SecondOrder).unwrap())
    });
    let names = car.design_parameters();
    let values: Vec<f64> = names.iter().map(|n| car.parameter(n).unwrap()).collect();
    let mut prepared = Evaluator::new(&car, &delayed, names).unwrap();
    g.bench_function("prepared evaluator, 4 design parameters", |b| {
        let mut pair = Alternating::new(&values);
        b.iter(|| prepared.evaluate(black_box(pair.next())).unwrap())
    });
    let holding = [(Measure::Index(Index::RoadHolding), 1.0)];
    let mut gradient = vec![0.0; names.len()];
    g.bench_function("prepared value and 4-parameter gradient of J2", |b| {
        let mut pair = Alternating::new(&values);
        b.iter(|| {
            prepared.evaluate(black_box(pair.next())).unwrap();
            prepared.gradient_into(&holding, &mut gradient).unwrap()
        })
    });
    g.bench_function("baseline: Bartels-Stewart on nalgebra Schur", |b| {
        b.iter(|| evaluate_with(black_box(&car), &delayed, Solver::BartelsStewart).unwrap())
    });
    g.bench_function("baseline: direct method, faer LU", |b| {
        b.iter(|| evaluate_with(black_box(&car), &delayed, Solver::Direct).unwrap())
    });
    g.finish();

    let state = StateSpace::new(&car.system(), &car.outputs()).unwrap();
    let tracks = delayed.tracks(&car.contacts());
    let q = noise_term(&state.a, &state.b, delayed.intensity(), &tracks).unwrap();
    let mut g = c.benchmark_group("pitch half car, delayed input: parts");
    g.bench_function("state space from parameters", |b| {
        b.iter(|| StateSpace::new(&black_box(&car).system(), &car.outputs()).unwrap())
    });
    g.bench_function("noise term with expm(A t_d)", |b| {
        b.iter(|| noise_term(black_box(&state.a), &state.b, 1e-3, &tracks).unwrap())
    });
    let b0 = state.b.column(0).into_owned();
    g.bench_function("expm action e^(A t_d) b", |b| {
        b.iter(|| ridehold_response::expm::expm_action(black_box(&state.a), 0.104, &b0).unwrap())
    });
    g.bench_function("balancing of A", |b| {
        b.iter(|| ridehold_response::expm::balance(black_box(&state.a)))
    });
    g.bench_function("nalgebra expm of the 8x8 A t_d", |b| {
        b.iter(|| (black_box(&state.a) * 0.104).exp())
    });
    g.bench_function("second-order Lyapunov solve", |b| {
        b.iter(|| {
            ridehold_response::lyapunov::second_order(black_box(&state.f), &state.h, &q).unwrap()
        })
    });
    g.bench_function("nalgebra real Schur", |b| {
        b.iter(|| RealSchur::new(black_box(&state.a)).unwrap())
    });
    g.bench_function("Bartels-Stewart solve", |b| {
        b.iter(|| bartels_stewart(black_box(&state.a), &q).unwrap())
    });
    g.bench_function("nalgebra Cholesky of P", |b| {
        let p = ridehold_response::lyapunov::second_order(&state.f, &state.h, &q).unwrap();
        b.iter(|| black_box(&p).clone().cholesky().is_some())
    });
    g.finish();

    // the full car: 14 states, two tracks, four contacts, the warp
    let full = ridehold_vehicle::FullCar::example();
    let mut g = c.benchmark_group("full car, delayed input: J1 and J2 from parameters");
    let full_names = [
        "front.spring_stiffness",
        "front.damping",
        "rear.spring_stiffness",
        "rear.damping",
    ];
    let full_values: Vec<f64> = full_names
        .iter()
        .map(|n| full.parameter(n).unwrap())
        .collect();
    let mut prepared = Evaluator::new(&full, &delayed, &full_names).unwrap();
    g.bench_function("prepared evaluator, 4 design parameters", |b| {
        let mut pair = Alternating::new(&full_values);
        b.iter(|| prepared.evaluate(black_box(pair.next())).unwrap())
    });
    let holding = [(
        ridehold_response::Measure::Index(ridehold_response::Index::RoadHolding),
        1.0,
    )];
    g.bench_function("prepared value and 4-parameter gradient of J2", |b| {
        let mut pair = Alternating::new(&full_values);
        b.iter(|| {
            prepared.evaluate(black_box(pair.next())).unwrap();
            prepared.gradient(&holding).unwrap()
        })
    });
    g.bench_function("baseline: Bartels-Stewart on nalgebra Schur", |b| {
        b.iter(|| evaluate_with(black_box(&full), &delayed, Solver::BartelsStewart).unwrap())
    });
    g.finish();

    // ISO 2631-1 weighted comfort (issue 12): the composed engine (plant + Wk + Wd filters, 22
    // states), against the prepared unweighted value and the spectral-certified `iso2631`
    let mut g = c.benchmark_group("pitch half car, delayed input: ISO 2631-1 weighted");
    let mut unweighted = Evaluator::new(&car, &delayed, names).unwrap();
    g.bench_function("baseline: prepared unweighted J1, J2", |b| {
        let mut pair = Alternating::new(&values);
        b.iter(|| unweighted.evaluate(black_box(pair.next())).unwrap())
    });
    let mut composed = Composed::new(&car, &delayed, names, true).unwrap();
    g.bench_function("composed engine, weighted, 4 design parameters", |b| {
        let mut pair = Alternating::new(&values);
        b.iter(|| composed.response(black_box(pair.next())).unwrap())
    });
    let iso = [(Measure::Index(Index::ComfortIso2631), 1.0)];
    g.bench_function(
        "composed engine, weighted value and 4-parameter gradient",
        |b| {
            let mut pair = Alternating::new(&values);
            b.iter(|| {
                composed.response(black_box(pair.next())).unwrap();
                composed.gradient(&iso).unwrap()
            })
        },
    );
    g.bench_function("iso2631 with its spectral certificate", |b| {
        b.iter(|| iso2631(black_box(&car), &delayed).unwrap())
    });
    g.finish();

    // the same on the full car: 14 plant states, W_k and two W_d (the fast
    // gradient), against its prepared unweighted value
    let mut g = c.benchmark_group("full car, delayed input: ISO 2631-1 weighted");
    let mut unweighted = Evaluator::new(&full, &delayed, &full_names).unwrap();
    g.bench_function("baseline: prepared unweighted J1, J2", |b| {
        let mut pair = Alternating::new(&full_values);
        b.iter(|| unweighted.evaluate(black_box(pair.next())).unwrap())
    });
    let mut composed = Composed::new(&full, &delayed, &full_names, true).unwrap();
    g.bench_function("composed engine, weighted, 4 design parameters", |b| {
        let mut pair = Alternating::new(&full_values);
        b.iter(|| composed.response(black_box(pair.next())).unwrap())
    });
    g.bench_function(
        "composed engine, weighted value and 4-parameter gradient",
        |b| {
            let mut pair = Alternating::new(&full_values);
            b.iter(|| {
                composed.response(black_box(pair.next())).unwrap();
                composed.gradient(&iso).unwrap()
            })
        },
    );
    g.finish();

    let qcm = thesis::section_3_5(16e3, 1200.0).unwrap();
    let road = RoadExcitation::new(
        Road::from_class(Iso8608Class::C),
        25.0,
        Correlation::Uncorrelated,
    )
    .unwrap();
    let mut g = c.benchmark_group("quarter car: J1 and J2");
    g.bench_function("default (second-order solver)", |b| {
        b.iter(|| evaluate_with(black_box(&qcm), &road, Solver::SecondOrder).unwrap())
    });
    g.bench_function("closed form Eqs. 3.16, 3.17", |b| {
        b.iter(|| {
            let p = black_box(&qcm).parameters();
            let q = road.intensity();
            (
                ridehold_vehicle::closed_form::quarter_car::comfort_index(p, q),
                ridehold_vehicle::closed_form::quarter_car::road_holding_index(p, q),
            )
        })
    });
    g.finish();
}

/// Issue 32: the full car's value on coherent tracks against its independent-track value, in
/// the same run.
fn coherent(c: &mut Criterion) {
    use ridehold_response::Engine;
    use ridehold_road::Coherence;
    let car = ridehold_vehicle::FullCar::example();
    let road = RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Delayed,
    )
    .unwrap();
    let mut g = c.benchmark_group("issue 32: full car on coherent tracks, value");
    g.sample_size(10);
    for (name, coherence) in [
        ("independent tracks (baseline)", Coherence::Independent),
        (
            "rational coherence, corner 0.05 cycle/m",
            Coherence::rational(0.05).unwrap(),
        ),
        ("isotropic surface", Coherence::Isotropic),
    ] {
        let ex = road.with_coherence(coherence);
        let mut e = Engine::new(&car, &ex, &["front.damping"], false).unwrap();
        g.bench_function(name, |b| {
            let mut pair = Alternating::new(&[1730.0]);
            b.iter(|| e.response(black_box(pair.next())).unwrap())
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench, coherent
}
criterion_main!(benches);
