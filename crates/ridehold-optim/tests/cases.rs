//! Multi-case optima (`optimise_cases`) against independent solvers: a golden-section search on
//! the aggregate computed by `evaluate` for one varied damper, Nelder-Mead from several starts
//! for two, central differences of the weighted mean, the single-case optimiser for identical
//! cases, and perturbations of the worst case.

use ridehold_optim::{
    optimise, optimise_cases, Aggregate, Constraint, LoadCase, OptimError, Options,
};
use ridehold_response::{evaluate, Correlation, Index, RoadExcitation};
use ridehold_road::{Iso8608Class, Road};
use ridehold_vehicle::{thesis, Vehicle, VehicleModel};

fn road(class: Iso8608Class, speed: f64, correlation: Correlation) -> RoadExcitation {
    RoadExcitation::new(Road::from_class(class), speed, correlation).unwrap()
}

/// The section 3.5 quarter car alone on class B at 25 m/s, and laden (+80 kg) on class C at
/// 15 m/s.
fn quarter_cases() -> Vec<LoadCase<Vehicle>> {
    let car: Vehicle = thesis::section_3_5(16e3, 1200.0).unwrap().into();
    let laden = car
        .with_parameter("sprung_mass", car.parameter("sprung_mass").unwrap() + 80.0)
        .unwrap();
    vec![
        LoadCase {
            name: "alone".into(),
            weight: 0.7,
            vehicle: car,
            excitation: road(Iso8608Class::B, 25.0, Correlation::Uncorrelated),
        },
        LoadCase {
            name: "laden".into(),
            weight: 0.3,
            vehicle: laden,
            excitation: road(Iso8608Class::C, 15.0, Correlation::Uncorrelated),
        },
    ]
}

/// The Table 5.2 car alone on class B at 25 m/s (weight 2), and laden with 120 kg behind the
/// centre of gravity on class C at 15 m/s (weight 1).
fn pitch_cases() -> Vec<LoadCase<Vehicle>> {
    let car: Vehicle = thesis::table_5_2_road_holding().unwrap().into();
    let laden = ridehold_vehicle::load_case::with_point_masses(
        &car,
        &[ridehold_vehicle::load_case::PointMass {
            mass: 120.0,
            x: -0.9,
            z: 0.1,
        }],
    )
    .unwrap();
    vec![
        LoadCase {
            name: "alone".into(),
            weight: 2.0,
            vehicle: car,
            excitation: road(Iso8608Class::B, 25.0, Correlation::Delayed),
        },
        LoadCase {
            name: "laden".into(),
            weight: 1.0,
            vehicle: laden,
            excitation: road(Iso8608Class::C, 15.0, Correlation::Delayed),
        },
    ]
}

/// The aggregate of `index` over `cases` at damping `c`, by `evaluate` on each vehicle.
fn aggregate(cases: &[LoadCase<Vehicle>], index: Index, how: Aggregate, c: f64) -> f64 {
    let total: f64 = cases.iter().map(|k| k.weight).sum();
    let js = cases.iter().map(|k| {
        let v = k.vehicle.with_parameter("damping", c).unwrap();
        (
            k.weight / total,
            index.of(&evaluate(&v, &k.excitation).unwrap()),
        )
    });
    match how {
        Aggregate::Mean => js.map(|(s, j)| s * j).sum(),
        Aggregate::Worst => js.map(|(_, j)| j).fold(f64::NEG_INFINITY, f64::max),
    }
}

/// Golden-section search of `f` on `[a, b]` to a relative width of 1e-10.
fn golden(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    while (b - a) > 1e-10 * b {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

/// One varied damper: the mean and the worst case against a golden-section search of the
/// aggregate computed by `evaluate` (no gradient, no engine). The worst case of comfort at one
/// damper is a kink where the two cases cross, or one case's own optimum: the search finds
/// either.
#[test]
fn one_damper_matches_a_golden_section_search() {
    let cases = quarter_cases();
    for index in [Index::Comfort, Index::RoadHolding] {
        for how in [Aggregate::Mean, Aggregate::Worst] {
            let mut o = Options::new(index);
            o.vary = Some(vec!["damping".into()]);
            let best = optimise_cases(&cases, &o, how).unwrap();
            let c = best.parameters[0].1;
            let reference = golden(|c| aggregate(&cases, index, how, c), 100.0, 2e4);
            assert!(best.converged, "{index:?} {how:?}: {}", best.termination);
            // a smooth minimum is flat: its location to about sqrt(eps) of J, its value to 1e-9
            let j_ref = aggregate(&cases, index, how, reference);
            assert!(
                (best.j / j_ref - 1.0).abs() < 1e-9,
                "{index:?} {how:?}: J {} against {j_ref}",
                best.j
            );
            assert!(
                (c / reference - 1.0).abs() < 1e-4,
                "{index:?} {how:?}: c {c} against {reference}"
            );
            assert!(best.j <= best.j_initial * (1.0 + 1e-12));
            let cases_j: Vec<f64> = best.cases.iter().map(|k| k.j).collect();
            match how {
                Aggregate::Mean => {
                    assert!((best.j - (0.7 * cases_j[0] + 0.3 * cases_j[1])).abs() < 1e-12 * best.j)
                }
                Aggregate::Worst => {
                    assert_eq!(best.j.to_bits(), cases_j[0].max(cases_j[1]).to_bits())
                }
            }
        }
    }
}

/// Two identical cases are one case: the single-case optimum, on the pitch half car over all
/// four springs and dampers.
#[test]
fn identical_cases_give_the_single_case_optimum() {
    let car: Vehicle = thesis::table_5_2_road_holding().unwrap().into();
    let ex = road(Iso8608Class::B, 25.0, Correlation::Delayed);
    let o = Options::new(Index::RoadHolding);
    let single = optimise(&car, &ex, &o).unwrap();
    let case = |name: &str, weight| LoadCase {
        name: name.into(),
        weight,
        vehicle: car.clone(),
        excitation: ex,
    };
    for how in [Aggregate::Mean, Aggregate::Worst] {
        let both = optimise_cases(&[case("a", 1.0), case("b", 3.0)], &o, how).unwrap();
        assert!(
            (both.j / single.j - 1.0).abs() < 1e-8,
            "{how:?}: {} vs {}",
            both.j,
            single.j
        );
        for ((n, v), (m, w)) in both.parameters.iter().zip(&single.parameters) {
            assert_eq!(n, m);
            assert!((v / w - 1.0).abs() < 1e-3, "{how:?} {n}: {v} vs {w}");
        }
    }
}

/// The mean over the pitch car laden at the rear and alone: stationary, by central differences
/// of the weighted mean computed by `evaluate` in log parameters; the worst case: no
/// perturbation of the dampers lowers the larger case's index.
#[test]
fn the_pitch_car_optima_are_stationary_and_the_worst_is_not_improved_by_perturbation() {
    let cases = pitch_cases();
    let names = ["front.damping", "rear.damping"];
    let mut o = Options::new(Index::Comfort);
    o.vary = Some(names.iter().map(|n| n.to_string()).collect());
    let at = |how: Aggregate, values: &[f64]| -> f64 {
        let js: Vec<(f64, f64)> = cases
            .iter()
            .map(|k| {
                let v = k.vehicle.with_parameters(&names, values).unwrap();
                (k.weight / 3.0, evaluate(&v, &k.excitation).unwrap().j1)
            })
            .collect();
        match how {
            Aggregate::Mean => js.iter().map(|(s, j)| s * j).sum(),
            Aggregate::Worst => js.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max),
        }
    };
    let mean = optimise_cases(&cases, &o, Aggregate::Mean).unwrap();
    assert!(mean.converged, "{}", mean.termination);
    let x: Vec<f64> = mean.parameters.iter().map(|p| p.1).collect();
    for i in 0..2 {
        let h: f64 = 1e-4;
        let mut up = x.clone();
        let mut down = x.clone();
        up[i] *= h.exp();
        down[i] *= (-h).exp();
        let slope = (at(Aggregate::Mean, &up) - at(Aggregate::Mean, &down)) / (2.0 * h);
        // |dJ/d ln c| / J: zero at the optimum to the finite difference's truncation (h^2)
        assert!(
            slope.abs() / mean.j < 1e-6,
            "d mean / d ln {}: {slope}",
            names[i]
        );
    }
    let worst = optimise_cases(&cases, &o, Aggregate::Worst).unwrap();
    assert!(worst.converged, "{}", worst.termination);
    let x: Vec<f64> = worst.parameters.iter().map(|p| p.1).collect();
    assert!((at(Aggregate::Worst, &x) / worst.j - 1.0).abs() < 1e-12);
    for (d0, d1) in [
        (1.0, 0.0),
        (0.0, 1.0),
        (1.0, 1.0),
        (1.0, -1.0),
        (-1.0, 0.0),
        (0.0, -1.0),
        (-1.0, -1.0),
        (-1.0, 1.0),
    ] {
        let step: f64 = 1e-3;
        let y = [x[0] * (step * d0).exp(), x[1] * (step * d1).exp()];
        assert!(
            at(Aggregate::Worst, &y) >= worst.j * (1.0 - 1e-9),
            "{d0} {d1}"
        );
    }
    // the worst case is no better than the mean's own worst, and the mean no better than the worst's mean
    assert!(
        worst.j
            <= at(
                Aggregate::Worst,
                &mean.parameters.iter().map(|p| p.1).collect::<Vec<_>>()
            ) * (1.0 + 1e-9)
    );
    assert!(mean.j <= at(Aggregate::Mean, &x) * (1.0 + 1e-9));
}

/// A limit holds in every case, and binds in the case that needs it.
#[test]
fn limits_hold_in_every_case() {
    let cases = quarter_cases();
    let mut o = Options::new(Index::Comfort);
    o.vary = Some(vec!["spring_stiffness".into(), "damping".into()]);
    let free = optimise_cases(&cases, &o, Aggregate::Mean);
    // comfort alone softens the spring without end: limit the travel in every case
    let travel = |k: &ridehold_optim::CaseOptimum| k.design.wheels[0].suspension_deflection_rms;
    let limit = 0.012;
    o.constraints =
        vec![Constraint::new(&cases[0].vehicle, "suspension_deflection.wheel", limit).unwrap()];
    let held = optimise_cases(&cases, &o, Aggregate::Mean).unwrap();
    assert!(held.converged, "{}", held.termination);
    for k in &held.cases {
        assert!(
            travel(k) <= limit * (1.0 + 1e-6),
            "{}: {}",
            k.name,
            travel(k)
        );
        assert_eq!(k.constraints.len(), 1);
    }
    assert!(held.cases.iter().any(|k| k.constraints[0].active));
    if let Ok(free) = free {
        assert!(free.j <= held.j * (1.0 + 1e-9));
    }
}

/// Bad cases are refused by name.
#[test]
fn bad_cases_are_refused() {
    let o = Options::new(Index::Comfort);
    let none: Vec<LoadCase<Vehicle>> = Vec::new();
    assert!(matches!(
        optimise_cases(&none, &o, Aggregate::Mean),
        Err(OptimError::BadCase { .. })
    ));
    let mut cases = quarter_cases();
    cases[1].weight = 0.0;
    let e = optimise_cases(&cases, &o, Aggregate::Mean).unwrap_err();
    assert!(e.to_string().starts_with("case laden: the weight"), "{e}");
    let mut cases = quarter_cases();
    cases[1].name = "alone".into();
    assert!(matches!(
        optimise_cases(&cases, &o, Aggregate::Worst),
        Err(OptimError::Repeated { .. })
    ));
    let mut cases = quarter_cases();
    cases[1].vehicle = cases[1].vehicle.with_parameter("damping", 900.0).unwrap();
    let e = optimise_cases(&cases, &o, Aggregate::Mean).unwrap_err();
    assert!(e.to_string().contains("sets damping to 900"), "{e}");
}

/// The aggregate of J1 over the cases of [`pitch_cases`] at the two dampers (their logarithms),
/// by `evaluate` on each vehicle: no engine, no gradient.
struct PitchCases {
    cases: Vec<LoadCase<Vehicle>>,
    how: Aggregate,
}

impl argmin::core::CostFunction for PitchCases {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, ln_c: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let values: Vec<f64> = ln_c.iter().map(|v| v.exp()).collect();
        let total: f64 = self.cases.iter().map(|k| k.weight).sum();
        let js = self.cases.iter().map(|k| {
            let v = k
                .vehicle
                .with_parameters(&["front.damping", "rear.damping"], &values)
                .unwrap();
            (k.weight / total, evaluate(&v, &k.excitation).unwrap().j1)
        });
        Ok(match self.how {
            Aggregate::Mean => js.map(|(s, j)| s * j).sum(),
            Aggregate::Worst => js.map(|(_, j)| j).fold(f64::NEG_INFINITY, f64::max),
        })
    }
}

/// An independent solver from several starts: Nelder-Mead (argmin's, derivative free) on the
/// aggregate computed by `evaluate`, from four simplices spread over a decade of each damper.
/// No start finds a lower mean or worst case than the multi-case optimiser's, and the best of
/// them finds its value (the worst case's kink, where the two cases cross, slows the simplex:
/// its value is held to 1e-6, the mean's to 1e-9).
#[test]
fn nelder_mead_from_several_starts_finds_no_better_design() {
    use argmin::core::Executor;
    use argmin::solver::neldermead::NelderMead;
    let cases = pitch_cases();
    let mut o = Options::new(Index::Comfort);
    o.vary = Some(vec!["front.damping".into(), "rear.damping".into()]);
    for (how, tolerance) in [(Aggregate::Mean, 1e-9), (Aggregate::Worst, 1e-6)] {
        let optimum = optimise_cases(&cases, &o, how).unwrap();
        let mut best = f64::INFINITY;
        for (c0, c1) in [
            (400.0, 400.0),
            (4000.0, 4000.0),
            (400.0, 4000.0),
            (4000.0, 400.0),
        ] {
            let start: Vec<f64> = vec![f64::ln(c0), f64::ln(c1)];
            let simplex = vec![
                start.clone(),
                vec![start[0] + 0.5, start[1]],
                vec![start[0], start[1] + 0.5],
            ];
            let solver = NelderMead::new(simplex).with_sd_tolerance(1e-14).unwrap();
            let problem = PitchCases {
                cases: cases.clone(),
                how,
            };
            let result = Executor::new(problem, solver)
                .configure(|s| s.max_iters(600))
                .run()
                .unwrap();
            let found = result.state().get_best_cost();
            assert!(
                found >= optimum.j * (1.0 - 1e-9),
                "{how:?} from ({c0}, {c1}): {found} below the optimiser's {}",
                optimum.j
            );
            best = best.min(found);
        }
        assert!(
            (best / optimum.j - 1.0).abs() < tolerance,
            "{how:?}: the best start found {best}, the optimiser {}",
            optimum.j
        );
    }
}
