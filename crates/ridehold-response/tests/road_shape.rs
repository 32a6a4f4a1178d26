//! The spectral route on roads beyond the white velocity (`RoadShape`): against an exact
//! covariance where one exists (waviness 2 with a cut-off is a first-order shaping filter per
//! contact: the road heights become Ornstein-Uhlenbeck states), and against a brute-force
//! frequency-domain integral for other waviness.

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use ridehold_response::lyapunov::bartels_stewart;
use ridehold_response::{
    frequency_response, noise_term, spectral_variances_on, Correlation, RoadExcitation, RoadShape,
    StateSpace,
};
use ridehold_road::Iso8608Class;
use ridehold_testkit::{half_line_simpson, rel};
use ridehold_vehicle::{FullCar, VehicleModel};

/// Every output's variance (unit intensity) for waviness 2 and cut-off `nc`: the state
/// z = [x; r_1 .. r_m] with r_j' = -omega_c r_j + w(t - tau_j), omega_c = 2 pi V nc, and
/// x' = A x + sum_j b_j r_j'; an output is c^T x + g^T r, the road heights being states.
fn ou_covariance<V: VehicleModel>(car: &V, ex: &RoadExcitation, nc: f64) -> Vec<f64> {
    let state = StateSpace::new(&car.system(), &car.outputs()).unwrap_or_else(|_| {
        panic!("state space of {}", car.model_name());
    });
    let tracks = ex.tracks(&car.contacts());
    let (n, m) = (state.a.nrows(), state.inputs());
    let wc = 2.0 * std::f64::consts::PI * ex.speed() * nc;
    let mut a = DMatrix::<f64>::zeros(n + m, n + m);
    a.view_mut((0, 0), (n, n)).copy_from(&state.a);
    a.view_mut((0, n), (n, m)).copy_from(&(&state.b * -wc));
    for j in 0..m {
        a[(n + j, n + j)] = -wc;
    }
    let mut b = DMatrix::<f64>::zeros(n + m, m);
    b.view_mut((0, 0), (n, m)).copy_from(&state.b);
    for j in 0..m {
        b[(n + j, j)] = 1.0;
    }
    let q = noise_term(&a, &b, 1.0, &tracks).unwrap();
    let p = bartels_stewart(&a, &q).unwrap();
    state
        .outputs
        .iter()
        .map(|o| {
            let mut c = DVector::<f64>::zeros(n + m);
            c.rows_mut(0, n).copy_from(&o.row);
            c.rows_mut(n, m).copy_from(&o.road);
            (c.transpose() * &p * &c)[(0, 0)]
        })
        .collect()
}

fn unequal_full_car() -> FullCar {
    FullCar::example()
        .with_parameter("rear.half_track", 0.70)
        .unwrap()
}

/// Waviness 2 with a cut-off: the spectral route equals the exact covariance of the shaped
/// road to 1e-8 on every output, for the pitch car and for the full car with unequal half
/// tracks (whose warp a cut-off makes stationary: white velocity refuses it).
#[test]
fn cutoff_matches_the_shaping_filter_covariance() {
    let nc = 0.01; // ISO 8608's fitted band starts at 0.011 cycle/m
    let shape = RoadShape::new(2.0, nc).unwrap();
    fn one<V: VehicleModel>(car: &V, ex: &RoadExcitation, shape: RoadShape, nc: f64) {
        let state = StateSpace::new(&car.system(), &car.outputs()).unwrap();
        let tracks = ex.tracks(&car.contacts());
        let spectral = spectral_variances_on(&state, &tracks, shape, ex.speed(), 1e-10).unwrap();
        let exact = ou_covariance(car, ex, nc);
        for ((o, s), e) in state.outputs.iter().zip(&spectral.variances).zip(&exact) {
            let scale = s.abs().max(e.abs());
            assert!(
                (s - e).abs() <= 1e-8 * scale,
                "{} {}: spectral {s:.12e} covariance {e:.12e}",
                car.model_name(),
                o.name
            );
        }
    }
    for corr in [Correlation::Delayed, Correlation::InPhase] {
        let ex = class(Iso8608Class::B, 25.0, corr);
        one(&pitch_table_5_2(), &ex, shape, nc);
        one(&unequal_full_car(), &ex, shape, nc);
    }
    // without the cut-off the unequal full car's warp is refused by name
    let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    let car = unequal_full_car();
    let state = StateSpace::new(&car.system(), &car.outputs()).unwrap();
    let tracks = ex.tracks(&car.contacts());
    assert!(matches!(
        spectral_variances_on(
            &state,
            &tracks,
            RoadShape::new(2.0, 0.0).unwrap(),
            25.0,
            1e-10
        ),
        Err(ridehold_response::ResponseError::NonStationaryOutput { .. })
    ));
}

/// Waviness 1.5 and 3 (with a small cut-off): the spectral route against composite Simpson on
/// the mapped half line of rho(omega) sum_t |H_t|^2 (the frequency response of `spectra.rs`)
/// to 1e-6, the accuracy of that brute-force integral. At w = 1.5 a tyre load's integrand
/// decays as omega^-1.5, which the mapped Simpson rule cannot resolve at its singular end
/// point: those outputs are checked at w = 3 only (their tail, the closed form the spectral
/// route adds, is the one the cut-off test above holds to the exact covariance).
#[test]
fn other_waviness_matches_a_brute_force_integral() {
    let car = pitch_table_5_2();
    let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    let state = StateSpace::new(&car.system(), &car.outputs()).unwrap();
    let tracks = ex.tracks(&car.contacts());
    for w in [1.5, 3.0] {
        let shape = RoadShape::new(w, 0.005).unwrap();
        let spectral = spectral_variances_on(&state, &tracks, shape, 25.0, 1e-10).unwrap();
        for (k, o) in state.outputs.iter().enumerate() {
            let slow = (0..state.inputs())
                .any(|j| (o.row.dot(&state.b.column(j)) + o.road[j]).abs() > 0.0);
            if w < 2.0 && slow {
                continue;
            }
            let g = |omega: f64| {
                if omega == 0.0 {
                    return 0.0;
                }
                let f = omega / (2.0 * std::f64::consts::PI);
                let h: f64 = frequency_response(&state, &tracks, k, f)
                    .unwrap()
                    .iter()
                    .map(|h| h.norm_sqr())
                    .sum();
                shape.velocity_ratio(omega, 25.0) * h
            };
            let brute = half_line_simpson(g, 30.0, 400_000) / std::f64::consts::PI;
            assert!(
                rel(spectral.variances[k], brute) < 1e-6,
                "w = {w} {}: spectral {:.10e} brute force {brute:.10e}",
                o.name,
                spectral.variances[k]
            );
        }
    }
    assert!(RoadShape::new(0.5, 0.0).is_err());
    assert!(RoadShape::new(2.0, -1.0).is_err());
}

/// Near w = 5 without a cut-off every variance is finite but its integrand rho |H|^2 behaves as
/// omega^(4 - w) at omega -> 0 (rho ~ omega^(2 - w), and every stationary output follows the
/// road's acceleration at long wavelengths, |H|^2 ~ omega^2): against the mapped Simpson rule
/// after the substitution omega = u^k, k = 1/(5 - w), which makes the integrand regular at
/// u = 0: to 1e-6 at w = 4.5, and to 3e-6 at w = 4.9, where the brute-force integral is itself
/// no better (on the front travel it moves by 7.6e-7 from 4e5 to 1.6e6 panels, towards the
/// spectral value, which it then meets to 2.6e-7). Below 1e-5 rad/s |H|^2 is taken as its
/// leading omega^2 from its value there: computed, it is rounding (about 1e-32) times the road's
/// omega^(2-w), which would swamp the integral; the region holds a fraction (1e-5 / omega_body)^
/// (5 - w) of the variance of an output that follows the road, and nothing of one that does not.
/// The spectral route was refused there as "not finite" before it treated the end point so.
#[test]
fn waviness_near_five_has_finite_variances() {
    let car = pitch_table_5_2();
    let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    let state = StateSpace::new(&car.system(), &car.outputs()).unwrap();
    let tracks = ex.tracks(&car.contacts());
    for w in [4.5, 4.9] {
        let shape = RoadShape::new(w, 0.0).unwrap();
        let spectral = spectral_variances_on(&state, &tracks, shape, 25.0, 1e-10).unwrap();
        let k = 1.0 / (5.0 - w);
        for (index, o) in state.outputs.iter().enumerate() {
            let g = |u: f64| {
                if u == 0.0 {
                    return 0.0;
                }
                let omega = u.powf(k);
                let floor = 1e-5;
                let f = omega.max(floor) / (2.0 * std::f64::consts::PI);
                let h: f64 = frequency_response(&state, &tracks, index, f)
                    .unwrap()
                    .iter()
                    .map(|h| h.norm_sqr())
                    .sum::<f64>()
                    * (omega / floor).min(1.0).powi(2);
                shape.velocity_ratio(omega, 25.0) * h * k * u.powf(k - 1.0)
            };
            let brute = half_line_simpson(g, 1.0, 400_000) / std::f64::consts::PI;
            let tolerance = if w < 4.8 { 1e-6 } else { 3e-6 };
            assert!(
                rel(spectral.variances[index], brute) < tolerance,
                "w = {w} {}: spectral {:.10e} brute force {brute:.10e}",
                o.name,
                spectral.variances[index]
            );
        }
    }
}
