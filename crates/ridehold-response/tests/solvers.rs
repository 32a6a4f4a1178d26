//! The three Lyapunov solvers against each other, residuals, symmetry, definiteness, and the
//! typed error for systems without a stationary covariance.

mod common;

use approx::assert_relative_eq;
use common::*;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use ridehold_response::lyapunov::{bartels_stewart, direct, residual, second_order, RealSchur};
use ridehold_response::{
    covariance, evaluate_with, stationary_covariance, Correlation, ResponseError, Solver,
    StateSpace,
};
use ridehold_road::Iso8608Class;
use ridehold_vehicle::{MechanicalSystem, VehicleModel};

fn assert_psd(p: &DMatrix<f64>) {
    let sym = (p - p.transpose()).norm() / p.norm();
    assert!(sym < 1e-13, "asymmetry {sym}");
    let ev = p.clone().symmetric_eigen().eigenvalues;
    let max = ev.max();
    assert!(
        ev.min() >= -1e-11 * max,
        "negative eigenvalue {} of {}",
        ev.min(),
        max
    );
}

/// A random mechanical system: n masses on a chain of springs and dampers, grounded by tyres.
fn random_mechanical(n: usize, seed: &[f64]) -> MechanicalSystem {
    let mut mass = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(n, n);
    let mut s = seed.iter().cycle();
    let mut next = || *s.next().unwrap();
    for i in 0..n {
        mass[(i, i)] = 10.0 + 500.0 * next();
        k[(i, i)] += 1e4 + 1e5 * next();
        c[(i, i)] += 5.0 + 10.0 * next();
    }
    for i in 0..n.saturating_sub(1) {
        let mut d = DVector::zeros(n);
        d[i] = 1.0;
        d[i + 1] = -1.0 - next();
        k.ger(5e3 + 5e4 * next(), &d, &d, 1.0);
        c.ger(200.0 + 3000.0 * next(), &d, &d, 1.0);
    }
    let mut f = DMatrix::zeros(n, 1);
    f[(0, 0)] = k[(0, 0)];
    MechanicalSystem {
        mass,
        damping: c,
        stiffness: k,
        road_input: f,
        coordinates: vec!["q"; n],
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Up to 8 degrees of freedom (16 states): the three solvers agree and solve the equation.
    #[test]
    fn solvers_agree_on_random_mechanical_systems(n in 1usize..=8, seed in prop::collection::vec(0.0f64..1.0, 40)) {
        let sys = random_mechanical(n, &seed);
        let state = StateSpace::new(&sys, &[]).unwrap();
        let q = &state.b * state.b.transpose() * 1e-3;
        let pb = bartels_stewart(&state.a, &q).unwrap();
        let pd = direct(&state.a, &q).unwrap();
        let ps = second_order(&state.f, &state.h, &q).unwrap();
        let scale = pb.norm();
        prop_assert!((&pb - &pd).norm() < 1e-8 * scale, "BS vs direct {}", (&pb - &pd).norm() / scale);
        prop_assert!((&pb - &ps).norm() < 1e-8 * scale, "BS vs second order {}", (&pb - &ps).norm() / scale);
        for p in [&pb, &pd, &ps] {
            prop_assert!(residual(&state.a, p, &q) < 100.0 * 16.0 * f64::EPSILON);
        }
    }

    /// Bartels-Stewart and the direct method on general stable matrices (no mechanical
    /// structure, as with shaping filters), Q positive definite.
    #[test]
    fn general_solvers_agree_on_random_stable_matrices(n in 1usize..=12, seed in prop::collection::vec(-1.0f64..1.0, 144)) {
        let mut a = DMatrix::from_iterator(n, n, seed.iter().copied().chain(std::iter::repeat(0.3)).take(n * n));
        // shift the spectrum left of the imaginary axis
        let shift = RealSchur::new(&a).unwrap().rightmost_eigenvalue().re + 0.5;
        for i in 0..n { a[(i, i)] -= shift; }
        let g = DMatrix::from_iterator(n, n, seed.iter().rev().copied().chain(std::iter::repeat(0.1)).take(n * n));
        let q = &g * g.transpose() + DMatrix::identity(n, n);
        let pb = bartels_stewart(&a, &q).unwrap();
        let pd = direct(&a, &q).unwrap();
        prop_assert!((&pb - &pd).norm() < 1e-8 * pb.norm());
        prop_assert!(residual(&a, &pb, &q) < 100.0 * 12.0 * f64::EPSILON);
        prop_assert!(pb.clone().cholesky().is_some(), "P must be positive definite for Q > 0");
    }
}

#[test]
fn covariances_of_the_models_are_symmetric_psd_with_small_residuals() {
    type Case = Box<dyn Fn(Solver) -> ridehold_response::Covariance>;
    let cases: Vec<(Case, &str)> = vec![
        (
            Box::new(|s| {
                covariance(
                    &qcm(16e3, 1200.0),
                    &class(Iso8608Class::C, 25.0, Correlation::Uncorrelated),
                    s,
                )
                .unwrap()
            }),
            "qcm",
        ),
        (
            Box::new(|s| {
                covariance(
                    &roll(10e3, 1000.0, 7500.0),
                    &class(Iso8608Class::C, 25.0, Correlation::Uncorrelated),
                    s,
                )
                .unwrap()
            }),
            "roll",
        ),
        (
            Box::new(|s| {
                covariance(
                    &pitch_table_5_2(),
                    &class(Iso8608Class::B, 25.0, Correlation::Delayed),
                    s,
                )
                .unwrap()
            }),
            "pitch delayed",
        ),
        (
            Box::new(|s| {
                covariance(
                    &pitch_symmetric(3000.0, 800.0),
                    &class(Iso8608Class::B, 25.0, Correlation::InPhase),
                    s,
                )
                .unwrap()
            }),
            "pitch in-phase",
        ),
    ];
    for (case, name) in &cases {
        for s in [Solver::SecondOrder, Solver::BartelsStewart, Solver::Direct] {
            let c = case(s);
            let r = residual(&c.state.a, &c.p, &c.noise);
            // |AP + PA^T + Q| <= c n eps (2|A||P| + |Q|), c = 10, n = 8.
            assert!(r < 10.0 * 8.0 * f64::EPSILON, "{name} {s:?}: residual {r}");
            assert_psd(&c.p);
        }
    }
}

/// A model without damping has eigenvalues on the imaginary axis: a typed error, never a NaN.
/// The fast path knows the mechanical structure and names the undamped mode exactly
/// (`Unstable` at $i\omega$, $\omega$ the lower undamped frequency of the quarter car); the
/// general solvers see only eigenvalues within rounding of the axis and say that stability
/// cannot be certified.
#[test]
fn undamped_system_is_an_error_with_its_eigenvalue() {
    let mut sys = qcm(16e3, 1200.0).system();
    sys.damping.fill(0.0);
    let state = StateSpace::new(&sys, &qcm(16e3, 1200.0).outputs()).unwrap();
    let q = &state.b * state.b.transpose();
    // det(K - w^2 M) = 0 for m_s = 250, m_u = 35, k_s = 16e3, k_t = 150e3
    let (a, b, c): (f64, f64, f64) = (250.0 * 35.0, -(16e3 * 35.0 + 166e3 * 250.0), 16e3 * 150e3);
    let body = ((-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a)).sqrt();
    match stationary_covariance(&state, &q, Solver::SecondOrder) {
        Err(ResponseError::Unstable { eigenvalue }) => {
            assert!(eigenvalue.re.abs() < 1e-300, "{eigenvalue}");
            assert_relative_eq!(eigenvalue.im, body, max_relative = 1e-10);
        }
        other => panic!("second order: expected Unstable, got {other:?}"),
    }
    for s in [Solver::BartelsStewart, Solver::Direct] {
        match stationary_covariance(&state, &q, s) {
            Err(ResponseError::Unstable { eigenvalue })
            | Err(ResponseError::StabilityUncertain { eigenvalue, .. }) => {
                assert!(
                    eigenvalue.re.abs() < 1e-6 && eigenvalue.im.abs() > 1.0,
                    "{s:?}: {eigenvalue}"
                );
            }
            other => panic!("{s:?}: expected Unstable, got {other:?}"),
        }
    }
}

/// Negative damping: unstable, reported with a positive real part.
#[test]
fn negative_damping_is_unstable() {
    let mut sys = qcm(16e3, 1200.0).system();
    sys.damping *= -1.0;
    let state = StateSpace::new(&sys, &[]).unwrap();
    let q = &state.b * state.b.transpose();
    for s in [Solver::SecondOrder, Solver::BartelsStewart, Solver::Direct] {
        assert!(
            matches!(stationary_covariance(&state, &q, s), Err(ResponseError::Unstable { eigenvalue }) if eigenvalue.re > 0.0),
            "{s:?}"
        );
    }
}

#[test]
fn nan_input_is_an_error_not_a_nan() {
    let a = DMatrix::from_element(2, 2, f64::NAN);
    assert!(matches!(
        bartels_stewart(&a, &DMatrix::identity(2, 2)),
        Err(ResponseError::NotFinite { .. })
    ));
    assert!(matches!(
        direct(&a, &DMatrix::identity(2, 2)),
        Err(ResponseError::NotFinite { .. })
    ));
}

/// In-phase inputs on a symmetric car do not excite pitch: P is only semi-definite, so the fast
/// path falls back to the eigenvalue check; all solvers still agree.
#[test]
fn in_phase_symmetric_car_uses_the_eigenvalue_check_and_agrees() {
    let car = pitch_symmetric(3000.0, 800.0);
    let ex = class(Iso8608Class::B, 25.0, Correlation::InPhase);
    let a = evaluate_with(&car, &ex, Solver::SecondOrder).unwrap();
    let b = evaluate_with(&car, &ex, Solver::BartelsStewart).unwrap();
    assert!((a.j1 - b.j1).abs() < 1e-10 * b.j1 && (a.j2 - b.j2).abs() < 1e-10 * b.j2);
    // No pitch response at all.
    // No pitch response: the variance is zero to rounding (1e-14 relative), the RMS to 1e-7.
    assert!(a.angular_acceleration_rms < 1e-7 * a.vertical_acceleration_rms);
}
