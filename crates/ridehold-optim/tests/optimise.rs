//! The optimiser against the closed-form optima of the QCM and the roll half car, the QCM
//! optima of the in-phase pitch cases, first-order conditions, bounds and errors.

use ridehold_optim::{optimise, Bounds, OptimError, Options};
use ridehold_response::{index_gradient, Correlation, Index};
use ridehold_road::Iso8608Class;
use ridehold_vehicle::closed_form::{quarter_car as qc, roll_half_car as rc};
use ridehold_vehicle::*;

use ridehold_testkit::rel;

/// An ISO 8608 class road (a test's own values, valid by construction).
fn road(
    class: ridehold_road::Iso8608Class,
    speed: f64,
    correlation: ridehold_response::Correlation,
) -> ridehold_response::RoadExcitation {
    ridehold_response::RoadExcitation::from_class(class, speed, correlation).unwrap()
}

#[test]
fn qcm_reaches_closed_form_optima() {
    let car = thesis::section_3_5(30e3, 600.0).unwrap();
    let ex = road(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let q = ex.intensity();
    // road holding from a poor start
    let mut o = Options::new(Index::RoadHolding);
    o.start = Some(vec![30e3, 600.0]);
    let best = optimise(&car, &ex, &o).unwrap();
    let (k, c) = (
        qc::road_holding_optimal_stiffness(250.0, 35.0, 150e3),
        qc::road_holding_optimal_damping(250.0, 35.0, 150e3),
    );
    let j_cf = qc::road_holding_index(
        &QuarterCarParameters {
            spring_stiffness: k,
            damping: c,
            ..*car.parameters()
        },
        q,
    );
    assert!(best.converged, "{}", best.termination);
    assert!(rel(best.j, j_cf) < 1e-6, "J {} vs {}", best.j, j_cf);
    assert!(rel(best.parameters[0].1, k) < 1e-3 && rel(best.parameters[1].1, c) < 1e-3);
    // the QCM baseline of a QCM is the optimum itself
    assert!(best.qcm.penalty.abs() < 1e-6);
    // comfort: dampers only, spring held at 30 kN/m -> Eq. (3.30)
    let mut o = Options::new(Index::Comfort);
    o.start = Some(vec![3000.0]);
    let best = optimise(&car, &ex, &o).unwrap();
    let c1 = qc::comfort_optimal_damping(250.0, 35.0, 150e3, 30e3);
    assert_eq!(best.parameters.len(), 1);
    assert!(rel(best.parameters[0].1, c1) < 1e-3);
    let j1 = qc::comfort_index(
        &QuarterCarParameters {
            damping: c1,
            ..*car.parameters()
        },
        q,
    );
    assert!(rel(best.j, j1) < 1e-6);
}

fn table_4_1(kr: f64) -> RollHalfCar {
    thesis::table_4_1(10e3, 1000.0, kr).unwrap()
}

#[test]
fn roll_car_reaches_closed_form_optima() {
    let ex = road(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    for kr in [0.0, 7500.0] {
        let car = table_4_1(kr);
        let p = *car.parameters();
        let best = optimise(&car, &ex, &Options::new(Index::RoadHolding)).unwrap();
        let (k, c) = (
            rc::road_holding_optimal_stiffness(&p),
            rc::road_holding_optimal_damping(&p),
        );
        let j = rc::road_holding_index(
            &RollHalfCarParameters {
                spring_stiffness: k,
                damping: c,
                ..p
            },
            ex.intensity(),
        );
        assert!(rel(best.j, j) < 1e-6, "kr {kr}: {} vs {}", best.j, j);
        assert!(
            rel(best.parameters[0].1, k) < 1e-3 && rel(best.parameters[1].1, c) < 1e-3,
            "{:?} vs {k} {c}",
            best.parameters
        );
        let best = optimise(&car, &ex, &Options::new(Index::Comfort)).unwrap();
        let c1 = rc::comfort_optimal_damping(&p);
        assert!(rel(best.parameters[0].1, c1) < 1e-3);
        assert!(
            rel(
                best.j,
                rc::comfort_index(&RollHalfCarParameters { damping: c1, ..p }, ex.intensity())
            ) < 1e-6
        );
        // with a bar the QCM comfort damping costs something (section 4.4.1)
        if kr > 0.0 {
            assert!(best.qcm.penalty > 0.01);
        }
    }
}

/// Above the critical bar (Eq. 4.33) the optimal spring is not positive: it ends on its bound.
#[test]
fn roll_car_above_critical_bar_ends_on_the_spring_bound() {
    let ex = road(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let kcrit = rc::critical_anti_roll_bar_stiffness(table_4_1(0.0).parameters());
    let car = table_4_1(1.5 * kcrit);
    let mut o = Options::new(Index::RoadHolding);
    o.bounds = vec![(
        "spring_stiffness".into(),
        Bounds {
            min: Some(500.0),
            max: None,
        },
    )];
    let best = optimise(&car, &ex, &o).unwrap();
    assert!(
        best.on_bound.contains(&"spring_stiffness".to_string()),
        "{:?}",
        best.parameters
    );
    assert!(best.parameters[0].1 < 510.0);
}

/// Sections 5.2.1 and 5.2.2: with in-phase inputs, the symmetric and the proportionally
/// asymmetric (60/40) vehicles have the QCM optima.
#[test]
fn in_phase_cases_land_on_the_qcm_optima() {
    let ex = road(Iso8608Class::B, 25.0, Correlation::InPhase);
    let pi2 = std::f64::consts::PI.powi(2);
    let cases = [
        thesis::table_5_1(pi2 * 300.0, 1000.0).unwrap(),
        thesis::section_5_2_2(pi2 * 360.0, 1000.0, pi2 * 240.0, 1000.0).unwrap(),
    ];
    for car in cases {
        for index in [Index::RoadHolding, Index::Comfort] {
            let best = optimise(&car, &ex, &Options::new(index)).unwrap();
            // the QCM values are optimal to within the optimiser's tolerance
            assert!(
                best.qcm.penalty.abs() < 1e-6,
                "{index:?}: penalty {:e}, {:?} vs {:?}",
                best.qcm.penalty,
                best.parameters,
                best.qcm.parameters
            );
            for (_, r) in &best.qcm.ratios {
                assert!((r - 1.0).abs() < 2e-3, "{index:?}: ratio {r}");
            }
        }
    }
}

/// Table 5.2 vehicle with delayed input: converges with few evaluations and satisfies the
/// first-order conditions; the optimum differs from the QCM by a few per cent (Table 5.2).
#[test]
fn table_5_2_road_holding_delayed() {
    let ex = road(Iso8608Class::B, 25.0, Correlation::Delayed);
    let car = thesis::table_5_2(10e3, 1500.0, 10e3, 1500.0).unwrap();
    let best = optimise(&car, &ex, &Options::new(Index::RoadHolding)).unwrap();
    assert!(best.converged, "{}", best.termination);
    assert!(best.evaluations <= 40, "{} evaluations", best.evaluations);
    let names: Vec<&str> = best.parameters.iter().map(|(n, _)| n.as_str()).collect();
    let g = index_gradient(&best.vehicle, &ex, Index::RoadHolding, &names).unwrap();
    for ((n, v), d) in best.parameters.iter().zip(&g.gradient) {
        // relative sensitivity dJ/dlog(theta) / J
        assert!((d * v / g.value).abs() < 1e-6, "{n}: {}", d * v / g.value);
    }
    assert!(best.qcm.penalty > 0.0 && best.qcm.penalty < 0.01);
}

#[test]
fn bad_options_are_errors() {
    let ex = road(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let car = table_4_1(0.0);
    let mut o = Options::new(Index::RoadHolding);
    o.vary = Some(vec!["sprung_mass".into()]);
    assert!(matches!(
        optimise(&car, &ex, &o),
        Err(OptimError::NotADesignParameter { .. })
    ));
    let mut o = Options::new(Index::RoadHolding);
    o.bounds = vec![(
        "damping".into(),
        Bounds {
            min: Some(2000.0),
            max: Some(1000.0),
        },
    )];
    assert!(matches!(
        optimise(&car, &ex, &o),
        Err(OptimError::BadBounds { .. })
    ));
    let mut o = Options::new(Index::Comfort);
    o.bounds = vec![(
        "spring_stiffness".into(),
        Bounds {
            min: Some(1.0),
            max: None,
        },
    )];
    assert!(matches!(
        optimise(&car, &ex, &o),
        Err(OptimError::BoundOnFixedParameter { .. })
    ));
    let mut o = Options::new(Index::Comfort);
    o.vary = Some(vec![]);
    assert!(matches!(
        optimise(&car, &ex, &o),
        Err(OptimError::NothingToVary)
    ));
}

/// A caller's interrupt stops an optimisation at its next evaluation, wherever that is: at the
/// start, or inside a line search (which otherwise ends a run on an evaluation's error and
/// restarts). It asks once, as Python's Ctrl-C does: its signal is handled when checked.
#[test]
fn an_interrupt_stops_an_optimisation() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static CALLS: AtomicUsize = AtomicUsize::new(0);
    static AFTER: AtomicUsize = AtomicUsize::new(0);
    fn once_after_some_calls() -> bool {
        CALLS.fetch_add(1, Ordering::SeqCst) == AFTER.load(Ordering::SeqCst)
    }
    let ex = road(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let car = table_4_1(0.0);
    let mut o = Options::new(Index::RoadHolding);
    let unstopped = optimise(&car, &ex, &o).unwrap();
    assert!(unstopped.evaluations > 6, "{}", unstopped.evaluations);
    o.interrupt = Some(ridehold_response::Interrupt(once_after_some_calls));
    for after in [0, 1, 3, 6] {
        CALLS.store(0, Ordering::SeqCst);
        AFTER.store(after, Ordering::SeqCst);
        let stopped = optimise(&car, &ex, &o);
        assert!(
            matches!(
                stopped,
                Err(OptimError::Response(
                    ridehold_response::ResponseError::Interrupted
                ))
            ),
            "interrupt after {after} evaluations: {stopped:?}"
        );
    }
}

/// A name given twice in any list is refused: varied twice, each step would move it twice and
/// the optimum reported would not be the design that was evaluated.
#[test]
fn a_name_given_twice_is_refused() {
    use ridehold_optim::{Constraint, NameList};
    let ex = road(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let car = table_4_1(0.0);
    let repeated = |o: &Options| match optimise(&car, &ex, o) {
        Err(OptimError::Repeated { list, name }) => Some((list, name)),
        _ => None,
    };
    let mut o = Options::new(Index::Comfort);
    o.vary = Some(vec![
        "damping".into(),
        "spring_stiffness".into(),
        "damping".into(),
    ]);
    assert_eq!(repeated(&o), Some((NameList::Varied, "damping".into())));
    let bound = Bounds {
        min: Some(100.0),
        max: None,
    };
    let mut o = Options::new(Index::Comfort);
    o.bounds = vec![("damping".into(), bound), ("damping".into(), bound)];
    assert_eq!(repeated(&o), Some((NameList::Bounds, "damping".into())));
    let limit = Constraint::new(&car, "j2", 900.0).unwrap();
    let mut o = Options::new(Index::Comfort);
    o.constraints = vec![limit.clone(), limit];
    assert_eq!(repeated(&o), Some((NameList::Constraints, "j2".into())));
}

/// Fig. 3.6: the weighted-sum front of the QCM is monotone, starts at the road-holding optimum,
/// and no sampled (k, c) dominates any of its points.
#[test]
fn qcm_pareto_front_is_monotone_and_not_dominated() {
    use ridehold_optim::pareto_front;
    use ridehold_response::evaluate;
    let car = thesis::section_3_5(16e3, 1200.0).unwrap();
    let ex = road(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let mut o = Options::new(Index::RoadHolding);
    o.bounds = vec![
        (
            "spring_stiffness".into(),
            Bounds {
                min: Some(1000.0),
                max: None,
            },
        ),
        (
            "damping".into(),
            Bounds {
                min: Some(50.0),
                max: None,
            },
        ),
    ];
    let front = pareto_front(&car, &ex, &o, 12).unwrap();
    assert_eq!(front.len(), 12);
    let (k, c) = (
        qc::road_holding_optimal_stiffness(250.0, 35.0, 150e3),
        qc::road_holding_optimal_damping(250.0, 35.0, 150e3),
    );
    let j2_star = qc::road_holding_index(
        &QuarterCarParameters {
            spring_stiffness: k,
            damping: c,
            ..*car.parameters()
        },
        ex.intensity(),
    );
    assert!(rel(front[0].j2, j2_star) < 1e-6);
    for w in front.windows(2) {
        assert!(
            w[1].j1 <= w[0].j1 * (1.0 + 1e-9),
            "J1 must fall as the comfort weight grows"
        );
        assert!(w[1].j2 >= w[0].j2 * (1.0 - 1e-9), "J2 must rise");
    }
    for ks in [2e3, 5e3, 1e4, 2e4, 4e4] {
        for cs in [100.0, 300.0, 700.0, 1500.0, 3000.0] {
            let r = evaluate(
                &car.with_parameter("spring_stiffness", ks)
                    .unwrap()
                    .with_parameter("damping", cs)
                    .unwrap(),
                &ex,
            )
            .unwrap();
            for p in &front {
                let dominates = r.j1 < p.j1 * (1.0 - 1e-6) && r.j2 < p.j2 * (1.0 - 1e-6);
                assert!(
                    !dominates,
                    "({ks}, {cs}) dominates the front point at w = {}",
                    p.weight
                );
            }
        }
    }
}
