//! Every closed form of chapters 3 and 4 against the three Lyapunov solvers, over wide random
//! ranges of physically plausible parameters.

mod common;

use approx::assert_relative_eq;
use common::*;
use proptest::prelude::*;
use ridehold_response::{covariance, evaluate_with, Correlation, RoadExcitation, Solver};
use ridehold_road::Iso8608Class;
use ridehold_testkit::log_derivative;
use ridehold_vehicle::closed_form::{quarter_car as qc, roll_half_car as rc};
use ridehold_vehicle::*;

const SOLVERS: [Solver; 3] = [Solver::SecondOrder, Solver::BartelsStewart, Solver::Direct];

fn excitation(gd: f64, v: f64) -> RoadExcitation {
    RoadExcitation::new(
        ridehold_road::Road::from_gd_n0(gd).unwrap(),
        v,
        Correlation::Uncorrelated,
    )
    .unwrap()
}

/// J of the numerics as a function of (ks, cs) for a quarter car.
fn qcm_j(p: QuarterCarParameters, ex: &RoadExcitation) -> (f64, f64) {
    let r = evaluate_with(&QuarterCar::new(p).unwrap(), ex, Solver::SecondOrder).unwrap();
    (r.j1, r.j2)
}

fn roll_j(p: RollHalfCarParameters, ex: &RoadExcitation) -> (f64, f64) {
    let r = evaluate_with(&RollHalfCar::new(p).unwrap(), ex, Solver::SecondOrder).unwrap();
    (r.j1, r.j2)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Eqs. (3.16), (3.17) against all three solvers.
    #[test]
    fn qcm_indices_match_numerics(
        ms in 100.0f64..800.0, mu in 15.0f64..90.0, kt in 80e3f64..400e3,
        ks in 3e3f64..90e3, cs in 150.0f64..9000.0, gd in 1e-6f64..1e-3, v in 1.0f64..70.0,
    ) {
        let p = QuarterCarParameters { sprung_mass: ms, unsprung_mass: mu, tyre_stiffness: kt, spring_stiffness: ks, damping: cs };
        let ex = excitation(gd, v);
        let q = ex.intensity();
        for s in SOLVERS {
            let r = evaluate_with(&QuarterCar::new(p).unwrap(), &ex, s).unwrap();
            // Different algorithms on a 4x4 system: agreement to ~1e-9 relative.
            prop_assert!((r.j1 / qc::comfort_index(&p, q) - 1.0).abs() < 1e-9, "{s:?} J1");
            prop_assert!((r.j2 / qc::road_holding_index(&p, q) - 1.0).abs() < 1e-9, "{s:?} J2");
            // The working space: the damper's alone. The travel's variance can be thousands of
            // times below the largest entry of P (the velocities'): a normwise backward-stable
            // solver (Bartels-Stewart) errs by a small multiple of eps |P| in every entry, so an
            // entry that small is held to 1e-9 relative plus 1e-11 max|P| absolute. Measured at
            // the worst case found (the regression file: max|P| = 5000 x the travel, heavily
            // damped), Bartels-Stewart's error is 1.2e-12 max|P| (6e-9 relative); the
            // second-order and direct solvers stay below 1e-12 relative there.
            let travel = r.wheels[0].suspension_deflection_rms.powi(2);
            let exact = qc::suspension_deflection_variance(&p, q);
            let p_max = covariance(&QuarterCar::new(p).unwrap(), &ex, s)
                .unwrap()
                .p
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            prop_assert!(
                (travel - exact).abs() < 1e-9 * exact + 1e-11 * p_max,
                "{s:?} travel: {travel} against {exact}, max|P| {p_max}"
            );
        }
    }

    /// Eqs. (4.24), (4.25) (with the factor 2 of errata E6) and the covariance entries of
    /// section 4.4 against all three solvers.
    #[test]
    fn roll_closed_forms_match_numerics(
        ms in 250.0f64..1200.0, ix in 150.0f64..2500.0, mu in 15.0f64..90.0, kt in 80e3f64..400e3,
        a in 0.5f64..1.0, l in 0.0f64..1.2, ks in 3e3f64..90e3, cs in 150.0f64..9000.0,
        kr in 0.0f64..40e3, v in 1.0f64..70.0,
    ) {
        let p = RollHalfCarParameters {
            sprung_mass: ms, roll_inertia: ix, unsprung_mass: mu, tyre_stiffness: kt,
            half_track: a, head_height: l, spring_stiffness: ks, damping: cs, anti_roll_bar_stiffness: kr,
        };
        let ex = excitation(256e-6, v);
        let q = ex.intensity();
        let car = RollHalfCar::new(p).unwrap();
        for s in SOLVERS {
            let r = evaluate_with(&car, &ex, s).unwrap();
            prop_assert!((r.j1 / rc::comfort_index(&p, q) - 1.0).abs() < 1e-8, "{s:?} J1");
            prop_assert!((r.j2 / rc::road_holding_index(&p, q) - 1.0).abs() < 1e-8, "{s:?} J2");
            prop_assert!((r.wheels[0].tyre_load_rms / r.wheels[1].tyre_load_rms - 1.0).abs() < 1e-8);
            let cov = covariance(&car, &ex, s).unwrap();
            // The thesis's state [qdot; qddot] is A x, so its covariance is A P A^T.
            let pth = &cov.state.a * &cov.p * cov.state.a.transpose();
            let scale = pth[(4, 4)].abs().max(pth[(6, 6)]).max(pth[(7, 7)]);
            let close = |num: f64, cf: f64| (num - cf).abs() <= 1e-8 * scale;
            prop_assert!(close(pth[(6, 6)], rc::vertical_acceleration_variance(&p, q)), "P77");
            prop_assert!(close(pth[(7, 7)], rc::roll_acceleration_variance(&p, q)), "P88");
            prop_assert!(close(pth[(6, 7)], rc::vertical_roll_covariance()), "P78");
            prop_assert!(close(pth[(4, 6)], rc::wheel_vertical_covariance(&p, q)), "P57");
            prop_assert!(close(pth[(5, 6)], rc::wheel_vertical_covariance(&p, q)), "P67");
            prop_assert!(close(pth[(4, 7)], rc::wheel_roll_covariance(&p, q)), "P58");
            prop_assert!(close(pth[(5, 7)], -rc::wheel_roll_covariance(&p, q)), "P68");
        }
    }

    /// Eqs. (3.30), (3.34), (3.35): the numerical gradient of the numerical J vanishes at the
    /// closed-form optima.
    #[test]
    fn qcm_optima_are_stationary_in_the_numerics(
        ms in 100.0f64..800.0, mu in 15.0f64..90.0, kt in 80e3f64..400e3, ks in 3e3f64..90e3,
    ) {
        let ex = excitation(64e-6, 20.0);
        let base = QuarterCarParameters { sprung_mass: ms, unsprung_mass: mu, tyre_stiffness: kt, spring_stiffness: ks, damping: 1.0 };
        let h = 1e-5;
        // comfort: dJ1/dc = 0 at c*(ks)
        let c1 = qc::comfort_optimal_damping(ms, mu, kt, ks);
        let j = |c: f64| qcm_j(QuarterCarParameters { damping: c, ..base }, &ex).0;
        let d = log_derivative(j, c1, h);
        prop_assert!(d.abs() < 1e-6 * j(c1));
        // road holding: grad J2 = 0 at (k*, c*)
        let (k2, c2) = (qc::road_holding_optimal_stiffness(ms, mu, kt), qc::road_holding_optimal_damping(ms, mu, kt));
        let j2 = |k: f64, c: f64| qcm_j(QuarterCarParameters { spring_stiffness: k, damping: c, ..base }, &ex).1;
        let dk = log_derivative(|k| j2(k, c2), k2, h);
        let dc = log_derivative(|c| j2(k2, c), c2, h);
        let j0 = j2(k2, c2);
        prop_assert!(dk.abs() < 1e-6 * j0 && dc.abs() < 1e-6 * j0);
        // and it is a minimum: 1 % away in either direction is worse
        for (fk, fc) in [(1.01, 1.0), (0.99, 1.0), (1.0, 1.01), (1.0, 0.99)] {
            prop_assert!(j2(k2 * fk, c2 * fc) > j0);
        }
    }

    /// Eqs. (4.28), (4.31), (4.32) and (4.33) against the numerics.
    #[test]
    fn roll_optima_are_stationary_in_the_numerics(
        ms in 250.0f64..1200.0, ix in 150.0f64..2500.0, mu in 15.0f64..90.0, kt in 80e3f64..400e3,
        a in 0.5f64..1.0, l in 0.0f64..1.2, ks in 3e3f64..90e3, fr in 0.0f64..0.9,
    ) {
        let ex = excitation(64e-6, 20.0);
        let mut p = RollHalfCarParameters {
            sprung_mass: ms, roll_inertia: ix, unsprung_mass: mu, tyre_stiffness: kt,
            half_track: a, head_height: l, spring_stiffness: ks, damping: 1.0, anti_roll_bar_stiffness: 0.0,
        };
        let kcrit = rc::critical_anti_roll_bar_stiffness(&p);
        p.anti_roll_bar_stiffness = fr * kcrit;
        // (4.33): the optimal spring of (4.31) vanishes at the critical bar.
        let at_crit = RollHalfCarParameters { anti_roll_bar_stiffness: kcrit, ..p };
        prop_assert!(rc::road_holding_optimal_stiffness(&at_crit).abs() < 1e-9 * kt);
        let h = 1e-5;
        let c1 = rc::comfort_optimal_damping(&p);
        let j1 = |c: f64| roll_j(RollHalfCarParameters { damping: c, ..p }, &ex).0;
        let d = log_derivative(j1, c1, h);
        prop_assert!(d.abs() < 1e-6 * j1(c1), "dJ1/dc at (4.28)");
        let (k2, c2) = (rc::road_holding_optimal_stiffness(&p), rc::road_holding_optimal_damping(&p));
        prop_assert!(k2 > 0.0);
        let j2 = |k: f64, c: f64| roll_j(RollHalfCarParameters { spring_stiffness: k, damping: c, ..p }, &ex).1;
        let j0 = j2(k2, c2);
        let dk = log_derivative(|k| j2(k, c2), k2, h);
        let dc = log_derivative(|c| j2(k2, c), c2, h);
        prop_assert!(dk.abs() < 1e-6 * j0, "dJ2/dk at (4.31): {dk} vs {j0}");
        prop_assert!(dc.abs() < 1e-6 * j0, "dJ2/dc at (4.32): {dc} vs {j0}");
        // (4.27): below zero for a bar, zero without one.
        prop_assert!(rc::comfort_optimal_stiffness(&p) <= 0.0);
    }
}

#[test]
fn roll_comfort_damping_reduces_to_eq_4_29_without_head_height() {
    let mut p = *roll(10e3, 1000.0, 7500.0).parameters();
    p.head_height = 0.0;
    let expected = p.spring_stiffness
        * ((p.sprung_mass + 2.0 * p.unsprung_mass) / (2.0 * p.tyre_stiffness)).sqrt();
    assert_relative_eq!(
        rc::comfort_optimal_damping(&p),
        expected,
        max_relative = 1e-14
    );
    // and with l = 0 and no bar, (4.27) gives k* = 0 like the QCM (3.29)
    p.anti_roll_bar_stiffness = 0.0;
    assert_relative_eq!(rc::comfort_optimal_stiffness(&p), 0.0);
}

/// Eq. (4.25) as printed is one wheel's RMS load, not the sum J2 (errata E6). This test pins
/// the evidence: the printed expression is half the numerical J2 for the Table 4.1 vehicle.
#[test]
fn printed_eq_4_25_is_one_wheel() {
    let car = roll(10e3, 1000.0, 7500.0);
    let ex = class(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let q = ex.intensity();
    let printed = rc::tyre_load_variance(car.parameters(), q).sqrt();
    let r = evaluate_with(&car, &ex, Solver::BartelsStewart).unwrap();
    assert_relative_eq!(printed, r.wheels[0].tyre_load_rms, max_relative = 1e-10);
    assert_relative_eq!(2.0 * printed, r.j2, max_relative = 1e-10);
}

/// Table 4.1 vehicle: the critical bar of Eq. (4.33) and the optima quoted in section 4.4.
#[test]
fn table_4_1_reference_values() {
    let p = *roll(10e3, 1000.0, 7500.0).parameters();
    // k_r,crit for Table 4.1 (Eq. 4.33), computed here to 6 digits: 10523.97 N/m.
    assert_relative_eq!(
        rc::critical_anti_roll_bar_stiffness(&p),
        10523.97,
        max_relative = 1e-6
    );
    // The bar of Fig. 4.3 (7.5 kN/m) is below it, so (4.31) gives a positive spring.
    assert!(rc::road_holding_optimal_stiffness(&p) > 0.0);
}
