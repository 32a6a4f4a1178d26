//! Constrained optima (issue 13): a closed form, an independent constrained optimiser, the KKT
//! conditions, infeasibility and degenerate optima.

use ridehold_optim::{optimise, pareto_front, Constraint, OptimError, Options};
use ridehold_response::{evaluate, Correlation, Index};
use ridehold_road::Iso8608Class;
use ridehold_vehicle::*;

/// An ISO 8608 class road (a test's own values, valid by construction).
fn road(
    class: ridehold_road::Iso8608Class,
    speed: f64,
    correlation: ridehold_response::Correlation,
) -> ridehold_response::RoadExcitation {
    ridehold_response::RoadExcitation::from_class(class, speed, correlation).unwrap()
}

/// The four springs and dampers of a pitch car.
fn all_rates() -> Vec<String> {
    [
        "front.spring_stiffness",
        "front.damping",
        "rear.spring_stiffness",
        "rear.damping",
    ]
    .map(String::from)
    .to_vec()
}

/// Quarter car, comfort over the damper with the RMS travel limited to `s`.
///
/// The RMS suspension travel of the quarter car on a white-velocity road is
/// $\sqrt{q(m_s + m_u)/(2c)}$, independent of the spring and the tyre: checked here against the
/// Lyapunov solution first, over springs, dampers and tyres. So the limit is met at
/// $c = q(m_s + m_u)/(2s^2)$; with $s$ below the travel at the unconstrained comfort optimum
/// $c^* = k\sqrt{(m_s + m_u)/k_t}$ (Eq. 3.29 with the spring fixed), where $J_1$ rises with $c$,
/// the constrained optimum is exactly there.
#[test]
fn quarter_car_travel_limit_meets_the_closed_form() {
    let ex = road(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let q = ex.intensity();
    for (k, c, kt) in [
        (16e3, 1200.0, 150e3),
        (30e3, 500.0, 250e3),
        (8e3, 3000.0, 100e3),
    ] {
        let car = QuarterCar::new(QuarterCarParameters {
            sprung_mass: 250.0,
            unsprung_mass: 35.0,
            tyre_stiffness: kt,
            spring_stiffness: k,
            damping: c,
        })
        .unwrap();
        let travel = evaluate(&car, &ex).unwrap().wheels[0].suspension_deflection_rms;
        let closed = (q * 285.0 / (2.0 * c)).sqrt();
        assert!(
            (travel / closed - 1.0).abs() < 1e-12,
            "{travel} vs {closed}"
        );
    }
    let car = thesis::section_3_5(16e3, 1200.0).unwrap();
    let unconstrained_damping = 16e3 * (285.0f64 / 150e3).sqrt();
    let free_travel = (q * 285.0 / (2.0 * unconstrained_damping)).sqrt();
    let s = 0.012;
    assert!(s < free_travel, "the limit must bind: {s} vs {free_travel}");
    let mut o = Options::new(Index::Comfort);
    o.constraints = vec![Constraint::new(&car, "suspension_deflection.wheel", s).unwrap()];
    let best = optimise(&car, &ex, &o).unwrap();
    let c = best.parameters[0].1;
    let expected = q * 285.0 / (2.0 * s * s);
    // feasibility to 1e-6 of the limit (FEASIBILITY) is 2e-6 in c: 1e-5 is the tolerance
    assert!((c / expected - 1.0).abs() < 1e-5, "{c} vs {expected}");
    assert!(best.converged, "{}", best.termination);
    let report = &best.constraints[0];
    assert!(report.active && report.multiplier > 0.0, "{report:?}");
    assert!(report.value <= s * (1.0 + 1e-6));
    // the single-wheel model also takes the name without the wheel
    assert!(Constraint::new(&car, "suspension_deflection", s).is_ok());
}

/// The Table 5.2 pitch car, comfort over all four springs and dampers, with the RMS travel at
/// both axles within 12 mm and $J_2 \le 700$ N. The reference is SciPy 1.17.1's SLSQP with five
/// starts on `ridehold eval` values (`tests/reference/slsqp_pitch.py`; finite-difference
/// gradients, `ftol` 1e-12): every start ends at $J_1$ = 0.309027254 m/s$^2$,
/// $(k_f, c_f, k_r, c_r)$ = (434.35, 639.96, 2387.51, 834.21), with only the $J_2$ limit active.
#[test]
fn pitch_car_constrained_comfort_matches_slsqp() {
    let car = thesis::table_5_2_road_holding().unwrap();
    let ex = road(Iso8608Class::B, 25.0, Correlation::Delayed);
    let mut o = Options::new(Index::Comfort);
    o.vary = Some(all_rates());
    let limits = [
        ("suspension_deflection.front", 0.012),
        ("suspension_deflection.rear", 0.012),
        ("j2", 700.0),
    ];
    o.constraints = limits
        .iter()
        .map(|(n, l)| Constraint::new(&car, n, *l).unwrap())
        .collect();
    let best = optimise(&car, &ex, &o).unwrap();
    assert!(best.converged, "{}", best.termination);
    // re-evaluated independently of the optimiser: every limit met (to the 1e-6 feasibility)
    let r = evaluate(&best.vehicle, &ex).unwrap();
    assert!(r.wheels[0].suspension_deflection_rms <= 0.012 * (1.0 + 1e-6));
    assert!(r.wheels[1].suspension_deflection_rms <= 0.012 * (1.0 + 1e-6));
    assert!(r.j2 <= 700.0 * (1.0 + 1e-6), "{}", r.j2);
    // no worse than SLSQP, to what the feasibility tolerance can buy (1e-6)
    let slsqp = 0.309027254;
    assert!(r.j1 <= slsqp * (1.0 + 1e-6), "{} vs SLSQP {slsqp}", r.j1);
    assert!(
        (r.j1 / slsqp - 1.0).abs() < 1e-5,
        "{} vs SLSQP {slsqp}",
        r.j1
    );
    let reference = [434.35, 639.96, 2387.51, 834.21];
    for ((n, v), want) in best.parameters.iter().zip(reference) {
        assert!((v / want - 1.0).abs() < 1e-3, "{n}: {v} vs {want}");
    }
    let active: Vec<bool> = best.constraints.iter().map(|c| c.active).collect();
    assert_eq!(active, [false, false, true]);
    // complementarity: an inactive constraint has no multiplier
    for c in &best.constraints {
        assert!(c.multiplier >= 0.0);
        if !c.active {
            assert!(c.multiplier.abs() < 1e-12, "{c:?}");
        }
    }
}

#[test]
fn an_infeasible_problem_names_the_constraint() {
    let car = thesis::section_3_5(16e3, 1200.0).unwrap();
    let ex = road(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let mut o = Options::new(Index::Comfort);
    // the tyre load falls with nothing the damper can do below its minimum over c
    o.constraints = vec![Constraint::new(&car, "tyre_load.wheel", 1.0).unwrap()];
    match optimise(&car, &ex, &o) {
        Err(OptimError::Infeasible {
            name,
            limit,
            value,
            least,
        }) => {
            assert_eq!(name, "tyre_load.wheel");
            assert!((limit - 1.0).abs() < 1e-15 && value > 100.0, "{value}");
            assert!(!least, "a wheel's tyre load is not minimised alone");
        }
        other => panic!("expected Infeasible, got {other:?}"),
    }
}

/// A limit on J2 below its least value: the refusal names that least value, the road-holding
/// optimum over the same parameters (which `optimise` finds by itself), not the value at the
/// augmented Lagrangian's last design, which weighs comfort too.
#[test]
fn an_impossible_index_limit_names_the_least_value_reachable() {
    let car = thesis::table_5_2_road_holding().unwrap();
    let ex = road(Iso8608Class::B, 25.0, Correlation::Delayed);
    let vary: Vec<String> = vec!["front.damping".into(), "rear.damping".into()];
    let mut road_holding = Options::new(Index::RoadHolding);
    road_holding.vary = Some(vary.clone());
    let least_j2 = optimise(&car, &ex, &road_holding).unwrap().j;
    let mut o = Options::new(Index::Comfort);
    o.vary = Some(vary);
    o.constraints = vec![Constraint::new(&car, "j2", 1.0).unwrap()];
    match optimise(&car, &ex, &o) {
        Err(e @ OptimError::Infeasible { least: true, .. }) => {
            let OptimError::Infeasible { value, .. } = e else {
                unreachable!()
            };
            // both optima to the optimiser's tolerance on J/J0 (1e-13) and the gradient's
            assert!(
                (value / least_j2 - 1.0).abs() < 1e-9,
                "{value} vs {least_j2}"
            );
        }
        other => panic!("expected Infeasible with the least value, got {other:?}"),
    }
    // a limit just above the least value is met
    o.constraints = vec![Constraint::new(&car, "j2", least_j2 * 1.001).unwrap()];
    let met = optimise(&car, &ex, &o).unwrap();
    assert!(met.constraints[0].value <= least_j2 * 1.001 * (1.0 + 1e-6));
}

/// Free springs for comfort collapse to 0. A travel limit does not stop them: on a white road
/// velocity the travel depends on the dampers alone (the quarter car's
/// `suspension_deflection_variance`, $q(m_s+m_u)/(2c_s)$), so the limit raises the dampers and
/// the springs still go to 0, flagged with the advice of a lower bound. A floor on the springs,
/// the user's choice, makes the optimum proper.
#[test]
fn free_springs_for_comfort_are_flagged_degenerate_even_under_a_travel_limit() {
    let car = thesis::table_5_2_road_holding().unwrap();
    let ex = road(Iso8608Class::B, 25.0, Correlation::Delayed);
    let mut o = Options::new(Index::Comfort);
    o.vary = Some(all_rates());
    let free = optimise(&car, &ex, &o).unwrap();
    assert!(
        free.on_bound
            .contains(&"front.spring_stiffness".to_string()),
        "{:?}",
        free.on_bound
    );
    let why = free.degenerate.as_deref().unwrap_or("");
    assert!(why.contains("suspension_deflection"), "{why}");
    // the travel grows without bound as J1 goes to 0
    assert!(free.design.wheels[0].suspension_deflection_rms > 1.0);
    o.constraints = vec![
        Constraint::new(&car, "suspension_deflection.front", 0.02).unwrap(),
        Constraint::new(&car, "suspension_deflection.rear", 0.02).unwrap(),
    ];
    let limited = optimise(&car, &ex, &o).unwrap();
    assert!(limited.converged);
    for w in &limited.design.wheels {
        assert!(w.suspension_deflection_rms <= 0.02 * (1.0 + 1e-6), "{w:?}");
    }
    // the springs still collapse (below 1 N/m, against about 1e4 N/m at the road-holding
    // optimum), and the report says so and asks for a floor
    let spring = |o: &ridehold_optim::Optimum<_>, n: &str| {
        o.parameters.iter().find(|(m, _)| m == n).unwrap().1
    };
    assert!(spring(&limited, "front.spring_stiffness") < 1.0);
    assert!(spring(&limited, "rear.spring_stiffness") < 1.0);
    let why = limited.degenerate.as_deref().unwrap_or("");
    assert!(
        why.contains("although the travel is limited") && why.contains("--min"),
        "{why}"
    );
    // a floor on the springs of the user's choice (2 kN/m, about a quarter of the road-holding
    // optimum's front spring): the springs rest on it, and the optimum is not degenerate
    let floor = 2000.0;
    o.bounds = ["front.spring_stiffness", "rear.spring_stiffness"]
        .iter()
        .map(|n| {
            (
                n.to_string(),
                ridehold_optim::Bounds {
                    min: Some(floor),
                    max: None,
                },
            )
        })
        .collect();
    let floored = optimise(&car, &ex, &o).unwrap();
    assert!(floored.converged);
    assert!(floored.degenerate.is_none(), "{:?}", floored.degenerate);
    assert!(spring(&floored, "front.spring_stiffness") >= floor);
    assert!(floored.design.j1 > limited.design.j1);
}

#[test]
fn a_roll_bar_driven_to_zero_is_flagged() {
    // road holding of the roll car is best without a bar (Eq. 4.33's critical bar rate)
    let car = thesis::table_4_1(10e3, 770.0, 7500.0).unwrap();
    let ex = road(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let mut o = Options::new(Index::RoadHolding);
    o.vary = Some(vec![
        "spring_stiffness".into(),
        "damping".into(),
        "anti_roll_bar_stiffness".into(),
    ]);
    let best = optimise(&car, &ex, &o).unwrap();
    assert!(
        best.on_bound
            .contains(&"anti_roll_bar_stiffness".to_string()),
        "{:?}",
        best.parameters
    );
    assert!(best
        .degenerate
        .as_deref()
        .unwrap_or("")
        .contains("anti_roll_bar"));
    // a bar that starts at 0 and stays there is on the implicit bound too
    let no_bar = thesis::table_4_1(10e3, 770.0, 0.0).unwrap();
    let from_zero = optimise(&no_bar, &ex, &o).unwrap();
    assert!(
        from_zero
            .on_bound
            .contains(&"anti_roll_bar_stiffness".to_string()),
        "{:?}",
        from_zero.parameters
    );
    // a lower bound on the bar is the user's choice: then it is on that bound, not degenerate
    o.bounds = vec![(
        "anti_roll_bar_stiffness".into(),
        ridehold_optim::Bounds {
            min: Some(2000.0),
            max: None,
        },
    )];
    let bounded = optimise(&car, &ex, &o).unwrap();
    assert!(bounded
        .on_bound
        .contains(&"anti_roll_bar_stiffness".to_string()));
    assert!(bounded.degenerate.is_none(), "{:?}", bounded.degenerate);
}

#[test]
fn both_indices_and_per_wheel_ratios_at_the_optimum_and_the_file() {
    let car = thesis::table_5_2_road_holding().unwrap();
    let ex = road(Iso8608Class::B, 25.0, Correlation::Delayed);
    let best = optimise(&car, &ex, &Options::new(Index::RoadHolding)).unwrap();
    let r = evaluate(&best.vehicle, &ex).unwrap();
    assert!((best.design.j1 - r.j1).abs() < 1e-12 * r.j1);
    assert!((best.design.j2 - best.j).abs() < 1e-12 * best.j);
    let loads = car.static_wheel_loads();
    for (w, load) in best.design.wheels.iter().zip(&loads) {
        assert!((w.tyre_load_ratio * load - w.tyre_load_rms).abs() < 1e-9 * w.tyre_load_rms);
    }
    let mine = evaluate(&car, &ex).unwrap();
    let initial = best.initial.as_ref().expect("reported by default");
    assert!((initial.j1 - mine.j1).abs() < 1e-12 * mine.j1);
}

#[test]
fn a_constrained_pareto_front_honours_the_limit() {
    let car = thesis::table_5_2_road_holding().unwrap();
    let ex = road(Iso8608Class::B, 25.0, Correlation::Delayed);
    let mut o = Options::new(Index::RoadHolding);
    o.constraints = vec![
        Constraint::new(&car, "suspension_deflection.front", 0.008).unwrap(),
        Constraint::new(&car, "suspension_deflection.rear", 0.008).unwrap(),
    ];
    let front = pareto_front(&car, &ex, &o, 6).unwrap();
    for p in &front {
        // every point converges: with its multipliers restarted at 0, the w = 5/6 point's
        // first inner solve ran its front spring towards 0 (44 iterations, into designs whose
        // accuracy cannot be certified) and stopped there, unconverged and worse in J1 than
        // its neighbour
        assert!(p.converged, "{p:?}");
        for w in &p.design.wheels {
            assert!(w.suspension_deflection_rms <= 0.008 * (1.0 + 1e-6), "{p:?}");
        }
    }
    // along the front comfort improves as the weight on it grows
    for pair in front.windows(2) {
        assert!(pair[1].j1 <= pair[0].j1 * (1.0 + 1e-6));
    }
}

#[test]
fn bad_constraints_are_typed_errors() {
    let car = thesis::table_5_2_road_holding().unwrap();
    for (name, limit) in [
        ("suspension_deflection.middle", 0.01),
        ("suspension_deflection", 0.01),
        ("travel.front", 0.01),
        ("j1", -1.0),
        ("j2", f64::NAN),
    ] {
        assert!(
            matches!(
                Constraint::new(&car, name, limit),
                Err(OptimError::BadConstraint { .. })
            ),
            "{name} {limit}"
        );
    }
}

/// Comfort over all four rates of the Table 5.2 pitch car with only the front travel limited is
/// a degenerate problem: the rear's free spring and damper run towards 0 (comfort keeps
/// improving), and the iteration stalls among designs whose accuracy cannot be certified,
/// 4 % above the limit. That is reported as a stall naming the rear rates, not as a limit that
/// "cannot be met": the same limit is met, and the optimum converges, once the rear rates have
/// lower bounds. A start that meets the limit is reported (unconverged) when the iteration
/// ends outside it, rather than no design at all; so is a final design whose gradient alone
/// cannot be certified.
#[test]
fn a_stalled_degenerate_problem_is_not_called_infeasible() {
    let car = thesis::table_5_2_road_holding().unwrap();
    let ex = road(Iso8608Class::B, 10.0, Correlation::Delayed);
    let mut o = Options::new(Index::Comfort);
    o.vary = Some(all_rates());
    let front =
        |limit: f64| vec![Constraint::new(&car, "suspension_deflection.front", limit).unwrap()];
    o.constraints = front(0.006);
    match optimise(&car, &ex, &o) {
        Err(OptimError::Stalled {
            name,
            value,
            collapsed,
            ..
        }) => {
            assert_eq!(name, "suspension_deflection.front");
            assert!(value > 0.006, "{value}");
            assert!(
                collapsed.iter().any(|n| n.starts_with("rear.")),
                "{collapsed:?}"
            );
        }
        other => panic!("expected a stall, got {other:?}"),
    }
    let floor = |min: f64| ridehold_optim::Bounds {
        min: Some(min),
        max: None,
    };
    o.bounds = vec![
        ("rear.spring_stiffness".into(), floor(1000.0)),
        ("rear.damping".into(), floor(200.0)),
    ];
    let bounded = optimise(&car, &ex, &o).unwrap();
    assert!(bounded.converged, "{bounded:?}");
    assert!(bounded.design.wheels[0].suspension_deflection_rms <= 0.006 * (1.0 + 1e-6));
    o.bounds.clear();
    o.constraints = front(0.008);
    let fallback = optimise(&car, &ex, &o).unwrap();
    assert!(!fallback.converged);
    assert!(
        fallback.termination.contains("best design met within them"),
        "{}",
        fallback.termination
    );
    assert!(fallback.design.wheels[0].suspension_deflection_rms <= 0.008 * (1.0 + 1e-6));
    // Faster, the iteration can end where the response is certified but not the gradient: the
    // design is then reported (degenerate, unconverged, the gradient norm unknown), not
    // refused. Which of these degenerate problems ends there depends on the last bits of the
    // iteration (the rates run towards 0 along a path with no minimiser), so several limits
    // and speeds are tried: every outcome must be a stall naming a rear rate or a design
    // within the limit, and at least one must be such an edge design.
    let mut edges = 0;
    for (limit, speed) in [(0.008, 40.0), (0.0085, 35.0), (0.009, 35.0), (0.01, 40.0)] {
        o.constraints = front(limit);
        let fast = road(Iso8608Class::B, speed, Correlation::Delayed);
        match optimise(&car, &fast, &o) {
            Ok(r) => {
                assert!(
                    r.design.wheels[0].suspension_deflection_rms <= limit * (1.0 + 1e-6),
                    "{r:?}"
                );
                assert!(!r.gradient_norm.is_nan() || !r.converged, "{r:?}");
                if r.gradient_norm.is_nan() {
                    assert!(r.degenerate.is_some(), "{r:?}");
                    edges += 1;
                }
            }
            Err(OptimError::Stalled { collapsed, .. }) => {
                assert!(
                    collapsed.iter().any(|n| n.starts_with("rear.")),
                    "{collapsed:?}"
                )
            }
            Err(e) => panic!("{limit} at {speed} m/s: {e}"),
        }
    }
    assert!(edges > 0, "no edge design among the cases");
}
