//! The delayed-input right-hand side (Eq. 5.20) against an independent route: the
//! frequency-domain integral $\sigma_y^2 = \frac{q}{\pi}\int_0^\infty
//! |H_1(i\omega) + H_2(i\omega)e^{-i\omega t_d}|^2\,d\omega$ with $H_j = c^T(i\omega I - A)^{-1}b_j$.

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex;
use ridehold_response::{covariance, evaluate_with, Correlation, Solver};
use ridehold_road::Iso8608Class;
use ridehold_testkit::half_line_simpson;
use ridehold_vehicle::VehicleModel;

/// Variance of each output by the frequency-domain integral, composite Simpson in
/// $\omega = \omega_s\tan\vartheta$ (which maps the $\omega^{-2}$ tail of a tyre load to a finite
/// integrand).
fn spectral_variances(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    rows: &[DVector<f64>],
    q: f64,
    delays: &[f64],
) -> Vec<f64> {
    let n = a.nrows();
    let ac: DMatrix<Complex<f64>> = a.map(|v| Complex::new(v, 0.0));
    let bc: DMatrix<Complex<f64>> = b.map(|v| Complex::new(v, 0.0));
    // x(w) = (iwI - A)^-1 sum_j b_j e^{-i w tau_j}
    let response = |w: f64| {
        let mut m_iw = -ac.clone();
        for k in 0..n {
            m_iw[(k, k)] += Complex::new(0.0, w);
        }
        let mut u = DVector::<Complex<f64>>::zeros(n);
        for (j, &tau) in delays.iter().enumerate() {
            u += bc.column(j) * Complex::from_polar(1.0, -w * tau);
        }
        m_iw.lu().solve(&u).unwrap()
    };
    // omega = 0 contributes zero (|H|^2 ~ omega^2 for these outputs)
    rows.iter()
        .map(|row| {
            q / std::f64::consts::PI
                * half_line_simpson(
                    |w| {
                        let x = response(w);
                        let y: Complex<f64> = row.iter().zip(x.iter()).map(|(c, xi)| xi * *c).sum();
                        y.norm_sqr()
                    },
                    40.0,
                    40_000,
                )
        })
        .collect()
}

#[test]
fn delayed_covariance_matches_frequency_domain_integral() {
    let car = pitch_table_5_2();
    for speed in [4.0, 25.0, 60.0] {
        let ex = class(Iso8608Class::B, speed, Correlation::Delayed);
        let cov = covariance(&car, &ex, Solver::SecondOrder).unwrap();
        let td = car.wheelbase() / speed;
        let rows: Vec<DVector<f64>> = cov.state.outputs.iter().map(|o| o.row.clone()).collect();
        let spectral = spectral_variances(
            &cov.state.a,
            &cov.state.b,
            &rows,
            ex.intensity(),
            &[0.0, td],
        );
        for (out, s) in cov.state.outputs.iter().zip(spectral) {
            let c = (out.row.transpose() * &cov.p * &out.row)[(0, 0)];
            let rel = (c - s).abs() / c;
            // Simpson with 40 000 panels on a smooth integrand: better than 1e-6 relative.
            assert!(
                rel < 1e-6,
                "{} at {speed} m/s: covariance {c}, spectral {s}, rel {rel:e}",
                out.name
            );
        }
    }
}

#[test]
fn in_phase_is_the_zero_delay_limit_of_delayed() {
    let car = pitch_table_5_2();
    let ip = evaluate_with(
        &car,
        &class(Iso8608Class::B, 25.0, Correlation::InPhase),
        Solver::SecondOrder,
    )
    .unwrap();
    let cov = covariance(
        &car,
        &class(Iso8608Class::B, 25.0, Correlation::InPhase),
        Solver::SecondOrder,
    )
    .unwrap();
    // In phase: Q = q (b1 + b2)(b1 + b2)^T.
    let bsum = cov.state.b.column(0) + cov.state.b.column(1);
    let q_expected = &bsum * bsum.transpose() * ip.intensity;
    assert!((&cov.noise - q_expected).norm() < 1e-14 * cov.noise.norm());
    // and the delayed solution tends to it as the delay vanishes (very high speed, same q).
    let fast = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    let r = evaluate_with(&car, &fast, Solver::SecondOrder).unwrap();
    assert!(
        (r.j1 - ip.j1).abs() > 1e-3 * ip.j1,
        "at 25 m/s the delay matters"
    );
    // Equal intensity comparison: scale the road so that q is the same at 1e5 m/s.
    let far = ridehold_response::RoadExcitation::new(
        ridehold_road::Road::from_gd_n0(64e-6 * 25.0 / 1e5).unwrap(),
        1e5,
        Correlation::Delayed,
    )
    .unwrap();
    let r = evaluate_with(&car, &far, Solver::SecondOrder).unwrap();
    assert!((r.j1 - ip.j1).abs() < 1e-3 * ip.j1, "{} vs {}", r.j1, ip.j1);
    assert!((r.j2 - ip.j2).abs() < 1e-3 * ip.j2);
}

#[test]
fn uncorrelated_matches_frequency_domain_integral_for_the_roll_car() {
    let car = roll(10e3, 1000.0, 7500.0);
    let ex = class(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let cov = covariance(&car, &ex, Solver::SecondOrder).unwrap();
    let rows: Vec<DVector<f64>> = cov.state.outputs.iter().map(|o| o.row.clone()).collect();
    // Two independent inputs: variances add, one input at a time.
    let s0 = spectral_variances(
        &cov.state.a,
        &cov.state.b.columns(0, 1).into_owned(),
        &rows,
        ex.intensity(),
        &[0.0],
    );
    let s1 = spectral_variances(
        &cov.state.a,
        &cov.state.b.columns(1, 1).into_owned(),
        &rows,
        ex.intensity(),
        &[0.0],
    );
    for (k, out) in cov.state.outputs.iter().enumerate() {
        let c = (out.row.transpose() * &cov.p * &out.row)[(0, 0)];
        if c == 0.0 {
            continue;
        }
        let rel = (c - s0[k] - s1[k]).abs() / c;
        assert!(rel < 1e-6, "{}: {rel:e}", out.name);
    }
    let _ = car.contacts();
}

/// `output_psd` integrates to the covariance variance (delayed pitch car, every output).
#[test]
fn output_psd_integrates_to_the_variance() {
    let car = pitch_table_5_2();
    let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    let cov = covariance(&car, &ex, Solver::SecondOrder).unwrap();
    let tracks = ex.tracks(&car.contacts());
    for (k, out) in cov.state.outputs.iter().enumerate() {
        // f = f_s tan(theta), Simpson in theta (`half_line_simpson`)
        let integral = half_line_simpson(
            |f| ridehold_response::output_psd(&cov.state, &tracks, ex.intensity(), k, f).unwrap(),
            6.0,
            20_000,
        );
        let var = (out.row.transpose() * &cov.p * &out.row)[(0, 0)];
        assert!(
            (integral / var - 1.0).abs() < 1e-5,
            "{}: {integral} vs {var}",
            out.name
        );
    }
}

/// `frequency_response` of the QCM against the transfer functions of Eqs. (3.22), (3.23):
/// $\ddot z_s/\dot r = s(c_ss + k_s)k_t/D(s)$ and, for the tyre load $k_t(r - z_u)$,
/// $k_t s[m_sm_us^2 + c_s(m_s + m_u)s + k_s(m_s + m_u)]/D(s)$ with $D$ of Eq. (3.21). (Eq. 3.23 as
/// printed labels this $(z_u - r)/\dot r$ but carries the factor $k_t$: errata E17.)
#[test]
fn qcm_frequency_response_matches_eqs_3_22_3_23() {
    use num_complex::Complex;
    use ridehold_response::{frequency_response, StateSpace};
    let (ms, mu, kt, ks, cs) = (250.0, 35.0, 150e3, 16e3, 1200.0);
    let car = qcm(ks, cs);
    let ex = class(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let state = StateSpace::new(&car.system(), &car.outputs()).unwrap();
    let tracks = ex.tracks(&car.contacts());
    let index = |name: &str| state.outputs.iter().position(|o| o.name == name).unwrap();
    let (acc, load) = (index("body_acceleration"), index("tyre_load"));
    for f in [0.1, 0.7, 1.3, 4.0, 9.5, 30.0] {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        let d = ms * mu * s.powi(4)
            + cs * (ms + mu) * s.powi(3)
            + ((ks + kt) * ms + ks * mu) * s.powi(2)
            + cs * kt * s
            + kt * ks;
        let h1 = s * (cs * s + ks) * kt / d;
        let h2 = kt * s * (ms * mu * s * s + cs * (ms + mu) * s + ks * (ms + mu)) / d;
        let got1 = frequency_response(&state, &tracks, acc, f).unwrap()[0];
        let got2 = frequency_response(&state, &tracks, load, f).unwrap()[0];
        assert!(
            (got1 - h1).norm() < 1e-10 * h1.norm(),
            "f = {f}: {got1} vs {h1}"
        );
        assert!(
            (got2 - h2).norm() < 1e-10 * h2.norm(),
            "f = {f}: {got2} vs {h2}"
        );
    }
    assert!(matches!(
        frequency_response(&state, &tracks, 99, 1.0),
        Err(ridehold_response::ResponseError::OutOfRange {
            item: "output",
            index: 99,
            ..
        })
    ));
}
