//! `modes`: every eigenvalue against the second-order characteristic equation, the undamped
//! limit against the symmetric eigenproblem of (K, M), overdamped modes, names; and
//! `statics` against the weights and the linearity of the roll stiffness.

mod common;

use common::*;
use nalgebra::{DMatrix, SymmetricEigen};
use num_complex::Complex;
use ridehold_response::{modes, pitch_bounce_ratio, Mode};
use ridehold_vehicle::statics::statics;
use ridehold_vehicle::{FullCar, VehicleModel, GRAVITY};

/// lambda = omega (-zeta + i sqrt(1 - zeta^2)), or -omega for an overdamped mode.
fn eigenvalue(m: &Mode) -> Complex<f64> {
    let omega = 2.0 * std::f64::consts::PI * m.frequency;
    if m.overdamped {
        Complex::new(-omega, 0.0)
    } else {
        let z = m.damping_ratio;
        Complex::new(-z * omega, omega * (1.0 - z * z).sqrt())
    }
}

/// The smallest singular value of lambda^2 M + lambda C + K relative to the norm of its
/// terms: zero, to rounding, at an eigenvalue (a route that never forms the first-order A).
fn characteristic_residual<V: VehicleModel>(car: &V, lambda: Complex<f64>) -> f64 {
    let s = car.system();
    let c = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
    let q = c(&s.mass) * (lambda * lambda) + c(&s.damping) * lambda + c(&s.stiffness);
    let l = lambda.norm();
    let scale = l * l * s.mass.norm() + l * s.damping.norm() + s.stiffness.norm();
    q.singular_values().min() / scale
}

fn check_all<V: VehicleModel>(car: &V) -> Vec<Mode> {
    let m = modes(car).unwrap();
    let n = car.system().dof();
    let roots: usize = m.iter().map(|m| if m.overdamped { 1 } else { 2 }).sum();
    assert_eq!(roots, 2 * n, "{}", car.model_name());
    for mode in &m {
        let r = characteristic_residual(car, eigenvalue(mode));
        assert!(r < 1e-12, "{} {mode:?}: {r:e}", car.model_name());
        let energy: f64 = mode.shape.iter().map(|e| e.energy).sum();
        assert!((energy - 1.0).abs() < 1e-9, "{mode:?}");
    }
    m
}

#[test]
fn every_eigenvalue_solves_the_characteristic_equation() {
    check_all(&qcm(16e3, 1200.0));
    check_all(&roll(10e3, 770.0, 7500.0));
    check_all(&pitch_table_5_2());
    check_all(&FullCar::example());
}

/// With the dampers scaled by 1e-6 the natural frequencies are those of the symmetric
/// eigenproblem K phi = omega^2 M phi (Cholesky congruence, nalgebra's SymmetricEigen) to the
/// damping's O(zeta^2) shift.
#[test]
fn the_undamped_limit_is_the_symmetric_eigenproblem() {
    let car = FullCar::example();
    let mut light = car;
    for name in car
        .design_parameters()
        .iter()
        .filter(|n| n.ends_with("damping"))
    {
        light = light
            .with_parameter(name, 1e-6 * car.parameter(name).unwrap())
            .unwrap();
    }
    let s = light.system();
    let l = s.mass.clone().cholesky().unwrap().l();
    let li = l.clone().try_inverse().unwrap();
    let k = &li * &s.stiffness * li.transpose();
    let mut expected: Vec<f64> = SymmetricEigen::new((&k + k.transpose()) * 0.5)
        .eigenvalues
        .iter()
        .map(|w2| w2.sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    expected.sort_by(f64::total_cmp);
    let got: Vec<f64> = modes(&light).unwrap().iter().map(|m| m.frequency).collect();
    assert_eq!(got.len(), expected.len());
    for (g, e) in got.iter().zip(&expected) {
        assert!((g / e - 1.0).abs() < 1e-9, "{got:?} vs {expected:?}");
    }
}

/// A quarter car with a damper of 1e5 N s/m: the body rides on the tyre through a nearly rigid
/// damper, one real pair of eigenvalues appears, and both are listed as overdamped modes.
#[test]
fn a_very_stiff_damper_gives_overdamped_modes() {
    let m = check_all(&qcm(16e3, 1e5));
    let over: Vec<&Mode> = m.iter().filter(|m| m.overdamped).collect();
    assert_eq!(over.len(), 2, "{m:?}");
    for o in over {
        assert!(
            o.damping_ratio.to_bits() == 1f64.to_bits()
                && o.damped_frequency.to_bits() == 0f64.to_bits(),
            "{o:?}"
        );
    }
}

#[test]
fn modes_are_named_for_their_coordinates() {
    let names = |m: Vec<Mode>| m.into_iter().map(|m| m.name).collect::<Vec<_>>();
    assert_eq!(
        names(modes(&roll(10e3, 770.0, 7500.0)).unwrap()),
        ["heave", "roll", "axle hop", "axle tramp"]
    );
    assert_eq!(
        names(modes(&qcm(16e3, 1200.0)).unwrap()),
        ["heave", "wheel hop"]
    );
    let full = names(modes(&FullCar::example()).unwrap());
    for name in [
        "roll",
        "front axle hop",
        "front axle tramp",
        "rear axle hop",
        "rear axle tramp",
    ] {
        assert!(full.iter().any(|n| n == name), "{full:?}");
    }
    // the Table 5.2 car: pitch below heave (Olley's ratio under 1)
    let ratio = pitch_bounce_ratio(&modes(&pitch_table_5_2()).unwrap()).unwrap();
    assert!(ratio > 0.8 && ratio < 1.0, "{ratio}");
    assert_eq!(
        pitch_bounce_ratio(&modes(&qcm(16e3, 1200.0)).unwrap()),
        None
    );
}

/// The corners carry the whole weight: twice each full-car corner (left and right) sums to
/// (m_s + 2 m_u,f + 2 m_u,r) g; the quarter car's ride frequency is the series rate's.
#[test]
fn statics_carry_the_weight_and_follow_the_closed_forms() {
    let car = FullCar::example();
    let s = statics(&car).unwrap();
    let weight: f64 = s.corners.iter().map(|c| 2.0 * c.tyre_load).sum();
    let p = |n: &str| car.parameter(n).unwrap();
    let expected =
        (p("sprung_mass") + 2.0 * p("front.unsprung_mass") + 2.0 * p("rear.unsprung_mass"))
            * GRAVITY;
    assert!(
        (weight / expected - 1.0).abs() < 1e-14,
        "{weight} {expected}"
    );
    let q = statics(&qcm(16e3, 1200.0)).unwrap();
    // Sec. 3.5: m_s = 250 kg, m_u = 35 kg, k_t = 150 kN/m
    let kr: f64 = 16e3 * 150e3 / (16e3 + 150e3);
    let f = (kr / 250.0).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((q.corners[0].ride_frequency / f - 1.0).abs() < 1e-14);
    assert_eq!(q.roll, None);
}

/// K is linear in the spring and bar rates, so doubling every front rate adds the front part
/// of K_phiphi once more: the front share is that increase over K_phiphi.
#[test]
fn the_roll_stiffness_front_share_is_the_front_rates_part() {
    let car = FullCar::example();
    let roll = statics(&car).unwrap().roll.unwrap();
    let mut doubled = car;
    for name in ["front.spring_stiffness", "front.anti_roll_bar_stiffness"] {
        doubled = doubled
            .with_parameter(name, 2.0 * car.parameter(name).unwrap())
            .unwrap();
    }
    let again = statics(&doubled).unwrap().roll.unwrap();
    let share = (again.stiffness - roll.stiffness) / roll.stiffness;
    assert!((roll.front_share.unwrap() / share - 1.0).abs() < 1e-12);
    let gradient = (car.parameter("sprung_mass").unwrap() * GRAVITY / roll.stiffness).to_degrees();
    assert!((roll.gradient_per_metre / gradient - 1.0).abs() < 1e-14);
}

/// The lift-off probability is the Gaussian tail beyond the static load: against Simpson's rule
/// on the standard normal density from a = F_s/sigma to a + 40/max(a, 1), where the density has
/// fallen by e^-40 at least.
#[test]
fn lift_off_is_the_gaussian_tail_beyond_the_static_load() {
    let density = |x: f64| (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
    for ratio in [0.05, 0.2, 1.0 / 3.0, 0.5, 1.0, 3.0] {
        let w = ridehold_response::WheelResponse {
            wheel: "front".into(),
            tyre_load_rms: 1000.0 * ratio,
            suspension_deflection_rms: 0.01,
        };
        let a = 1.0 / ratio;
        let tail = ridehold_testkit::simpson(density, a, a + 40.0 / a.max(1.0), 20_000);
        let p = w.lift_off_probability(1000.0);
        assert!(
            (p / tail - 1.0).abs() < 1e-9,
            "ratio {ratio}: {p:e} vs {tail:e}"
        );
    }
}
