//! Our relative-coordinate state against the thesis's differentiated state
//! $x_\text{th} = [\dot q; \ddot q]$, $B_\text{th} = [0; M^{-1}F]$ (Eqs. 3.4, 4.2-4.4), with the
//! thesis's weighting vectors (Eqs. 3.12-3.13, 4.9-4.18, 5.8-5.11).

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use ridehold_response::lyapunov::bartels_stewart;
use ridehold_response::{covariance, noise_term, Correlation, RoadExcitation, Solver};
use ridehold_road::Iso8608Class;
use ridehold_vehicle::VehicleModel;

/// Solves the thesis's Lyapunov equation and returns (P_th, A P A^T, intensity).
fn both<V: VehicleModel>(car: &V, ex: &RoadExcitation) -> (DMatrix<f64>, DMatrix<f64>) {
    let cov = covariance(car, ex, Solver::SecondOrder).unwrap();
    let n = cov.state.dof();
    let mut b_th = DMatrix::zeros(2 * n, cov.state.inputs());
    b_th.view_mut((n, 0), (n, cov.state.inputs()))
        .copy_from(&cov.state.force_input);
    let tracks = ex.tracks(&car.contacts());
    let q_th = noise_term(&cov.state.a, &b_th, ex.intensity(), &tracks).unwrap();
    let p_th = bartels_stewart(&cov.state.a, &q_th).unwrap();
    let ours = &cov.state.a * &cov.p * cov.state.a.transpose();
    (p_th, ours)
}

fn var(w: &[f64], p: &DMatrix<f64>) -> f64 {
    let w = DVector::from_column_slice(w);
    (w.transpose() * p * &w)[(0, 0)]
}

#[test]
fn thesis_state_covariance_is_a_p_a_transpose() {
    let ex_u = class(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let ex_d = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    let ex_i = class(Iso8608Class::B, 25.0, Correlation::InPhase);
    let cases = [
        both(&qcm(16e3, 1200.0), &ex_u),
        both(&roll(10e3, 1000.0, 7500.0), &ex_u),
        both(&pitch_table_5_2(), &ex_d),
        both(&pitch_table_5_2(), &ex_i),
    ];
    for (p_th, ours) in cases {
        assert!(
            (&p_th - &ours).norm() < 1e-9 * p_th.norm(),
            "{}",
            (&p_th - &ours).norm() / p_th.norm()
        );
    }
}

#[test]
fn thesis_weights_give_our_indices() {
    // QCM, Eqs. (3.12)-(3.15).
    let car = qcm(16e3, 1200.0);
    let ex = class(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let (p_th, _) = both(&car, &ex);
    let r = ridehold_response::evaluate(&car, &ex).unwrap();
    assert!((var(&[0.0, 0.0, 1.0, 0.0], &p_th).sqrt() / r.j1 - 1.0).abs() < 1e-9);
    assert!((var(&[0.0, 0.0, 250.0, 35.0], &p_th).sqrt() / r.j2 - 1.0).abs() < 1e-9);

    // Roll half car, Eqs. (4.17)-(4.19).
    let car = roll(10e3, 1000.0, 7500.0);
    let (p_th, _) = both(&car, &ex);
    let r = ridehold_response::evaluate(&car, &ex).unwrap();
    let (ms, ix, mu, a, l) = (600.0, 1050.0, 40.0, 1.25, 0.6);
    let j1 = (p_th[(6, 6)] + l * l * p_th[(7, 7)]).sqrt();
    assert!((j1 / r.j1 - 1.0).abs() < 1e-9);
    let wr = [0.0, 0.0, 0.0, 0.0, mu, 0.0, ms / 2.0, -ix / (2.0 * a)];
    let wl = [0.0, 0.0, 0.0, 0.0, 0.0, mu, ms / 2.0, ix / (2.0 * a)];
    assert!((var(&wr, &p_th).sqrt() / r.wheels[0].tyre_load_rms - 1.0).abs() < 1e-9);
    assert!((var(&wl, &p_th).sqrt() / r.wheels[1].tyre_load_rms - 1.0).abs() < 1e-9);

    // Pitch half car, Eqs. (5.8), (5.9): the front carries b1/L of the body.
    let car = pitch_table_5_2();
    let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    let (p_th, _) = both(&car, &ex);
    let r = ridehold_response::evaluate(&car, &ex).unwrap();
    let (ms, iy, mf, mr, b1, b2) = (600.0, 1100.0, 26.0, 56.0, 1.062, 1.538);
    let len = b1 + b2;
    let wf = [0.0, 0.0, 0.0, 0.0, mf, 0.0, b1 / len * ms, -iy / len];
    let wr = [0.0, 0.0, 0.0, 0.0, 0.0, mr, b2 / len * ms, iy / len];
    assert!((var(&wf, &p_th).sqrt() / r.wheels[0].tyre_load_rms - 1.0).abs() < 1e-9);
    assert!((var(&wr, &p_th).sqrt() / r.wheels[1].tyre_load_rms - 1.0).abs() < 1e-9);
    // The printed weighting vectors (5.10), (5.11) swap b1 and b2 (errata E8): wrong whenever
    // b1 != b2, here by more than 1 %.
    let wf_printed = [0.0, 0.0, 0.0, 0.0, mf, 0.0, b2 / len * ms, -iy / len];
    let err = (var(&wf_printed, &p_th).sqrt() / r.wheels[0].tyre_load_rms - 1.0).abs();
    assert!(err > 0.01, "printed (5.10) off by {err}");
}
