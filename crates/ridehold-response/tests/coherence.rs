//! Coherent left and right tracks: the spectral route against independent assemblies of the
//! same integral, its limits against the covariance route, and its exact gradient.

use nalgebra::DMatrix;
use num_complex::Complex;
use ridehold_response::{
    frequency_response, noise_term, spectral_response, spectral_variances_coherent,
    stationary_covariance, CoherentTracks, Correlation, Engine, Measure, ResponseError,
    RoadExcitation, RoadShape, Solver, StateSpace, SPECTRAL_TOLERANCE,
};
use ridehold_road::{Coherence, Iso8608Class, Road};
use ridehold_vehicle::{FullCar, FullCarParameters, Role, RollHalfCar, VehicleModel};

fn road(coherence: Coherence, shape: RoadShape) -> RoadExcitation {
    RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Delayed,
    )
    .unwrap()
    .with_shape(shape)
    .with_coherence(coherence)
}

/// The car of [`FullCar::example`] with the rear half track `rear`.
fn car_with_rear_track(rear: f64) -> FullCar {
    let mut p: FullCarParameters = *FullCar::example().parameters();
    p.rear.half_track = rear;
    FullCar::new(p).unwrap()
}

/// Output `o`'s variance at unit intensity as $\frac1\pi\int_0^\infty
/// \sum_{jk}\Gamma_{jk}{\rm Re}\,H_j\bar H_k\,\rho\,d\omega$, assembled wheel by wheel from
/// [`frequency_response`] (each wheel its own track, its road height $g_j/({\rm i}\omega)$
/// added here), by Simpson's rule in $\ln\omega$ over $[10^{-5}, 10^5]$ rad/s with the
/// $\omega^{-2}$ tail beyond: no line grouping, no cancellation-free rewriting, no adaptive
/// quadrature of the route under test.
fn direct_variance(state: &StateSpace, lines: &CoherentTracks, o: usize, points: usize) -> f64 {
    let wheels: Vec<(usize, f64, usize)> = lines
        .tracks
        .iter()
        .enumerate()
        .flat_map(|(t, track)| track.iter().map(move |&(j, tau)| (j, tau, t)))
        .collect();
    let integrand = |omega: f64| {
        let f = omega / (2.0 * std::f64::consts::PI);
        let h: Vec<Complex<f64>> = wheels
            .iter()
            .map(|&(j, tau, _)| {
                let v = frequency_response(state, &[vec![(j, tau)]], o, f).unwrap()[0];
                v + Complex::new(0.0, -state.outputs[o].road[j] / omega)
            })
            .collect();
        let n = f / lines.speed;
        let mut s = 0.0;
        for (a, &(_, _, t)) in wheels.iter().enumerate() {
            for (b, &(_, _, u)) in wheels.iter().enumerate() {
                let separation = if t == u {
                    0.0
                } else {
                    (lines.lateral[t] - lines.lateral[u]).abs()
                };
                let g = lines.coherence.value(n, separation, lines.shape);
                s += g * (h[a] * h[b].conj()).re;
            }
        }
        s * lines.shape.velocity_ratio(omega, lines.speed)
    };
    let (lo, hi) = (1e-5f64.ln(), 1e5f64.ln());
    let step = (hi - lo) / points as f64;
    let mut sum = 0.0;
    for k in 0..=points {
        let omega = (lo + k as f64 * step).exp();
        let weight = if k == 0 || k == points {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += weight * integrand(omega) * omega;
    }
    let top = hi.exp();
    (sum * step / 3.0 + integrand(top) * top) / std::f64::consts::PI
}

fn outputs_of(state: &StateSpace, wanted: &[Role]) -> Vec<usize> {
    wanted
        .iter()
        .map(|r| state.outputs.iter().position(|o| o.role == *r).unwrap())
        .collect()
}

#[test]
fn isotropic_full_car_is_the_wheel_by_wheel_integral() {
    // equal half tracks on white and cut-off roads; unequal ones on a cut-off road, where the
    // wheel-by-wheel sum is regular at omega -> 0 (rho ~ omega^2)
    let cases = [
        (FullCar::example(), RoadShape::white()),
        (
            car_with_rear_track(0.70),
            RoadShape::new(2.0, 0.01).unwrap(),
        ),
    ];
    for (car, shape) in cases {
        let state = StateSpace::new(&car.system(), &car.outputs()).unwrap();
        let ex = road(Coherence::Isotropic, shape);
        let lines = CoherentTracks::new(&ex, &car.contacts()).unwrap().unwrap();
        let s = spectral_variances_coherent(&state, &lines, SPECTRAL_TOLERANCE).unwrap();
        let chosen = outputs_of(
            &state,
            &[
                Role::ComfortVertical,
                Role::ComfortLateral,
                Role::TyreLoad(0),
            ],
        );
        for o in chosen {
            let direct = direct_variance(&state, &lines, o, 6000);
            // Simpson at 600 points per decade and the omega^-2 tail's next order: 1e-6
            let rel = (s.variances[o] / direct - 1.0).abs();
            assert!(
                rel < 1e-6,
                "{}: {} against {direct} ({rel:.1e})",
                state.outputs[o].name,
                s.variances[o]
            );
        }
    }
}

#[test]
fn unequal_half_tracks_have_a_stationary_warp_on_the_isotropic_surface() {
    let car = car_with_rear_track(0.70);
    // independent tracks: a whole track raised twists the body, the tyre loads drift
    let independent = road(Coherence::Independent, RoadShape::white());
    assert!(matches!(
        ridehold_response::evaluate(&car, &independent),
        Err(ResponseError::NonStationaryOutput { .. })
    ));
    // one isotropic surface: the four wheel paths are coherent at long wavelengths
    let iso =
        spectral_response(&car, &road(Coherence::Isotropic, RoadShape::white()), 1e-10).unwrap();
    assert!(iso.j2.is_finite() && iso.j2 > 0.0);
    // and the limit of a vanishing cut-off, where every route is regular: the warp's
    // spectrum (1 - gamma) G_d ~ n^2 log(1/n) n^-2 is log-integrable, so the cut-off's share
    // falls as nc log(1/nc)
    let mut last = f64::INFINITY;
    for nc in [1e-3, 1e-4, 1e-5] {
        let cut = spectral_response(
            &car,
            &road(Coherence::Isotropic, RoadShape::new(2.0, nc).unwrap()),
            1e-10,
        )
        .unwrap();
        let gap = (cut.j2 / iso.j2 - 1.0).abs();
        assert!(gap < last, "nc {nc}: {gap:.2e} after {last:.2e}");
        last = gap;
    }
    assert!(last < 1e-4, "{last:.2e}");
}

#[test]
fn rational_coherence_limits_are_independent_and_identical_tracks() {
    let car = FullCar::example();
    let shape = RoadShape::white();
    // corner -> 0: gamma -> 0, the thesis's independent tracks (the covariance route)
    let far = spectral_response(
        &car,
        &road(Coherence::rational(1e-9).unwrap(), shape),
        1e-10,
    )
    .unwrap();
    let independent =
        ridehold_response::evaluate(&car, &road(Coherence::Independent, shape)).unwrap();
    for (a, b) in [
        (far.j1, independent.j1),
        (far.j2, independent.j2),
        (
            far.lateral_acceleration_rms,
            independent.lateral_acceleration_rms,
        ),
    ] {
        assert!((a / b - 1.0).abs() < 1e-8, "{a} against {b}");
    }
    // corner -> infinity: gamma -> 1, left = right; the covariance of all four wheels on one
    // track (noise_term of one delayed track), on the outputs without road heights
    let near = road(Coherence::rational(1e7).unwrap(), shape);
    let state = StateSpace::new(&car.system(), &car.outputs()).unwrap();
    let lines = CoherentTracks::new(&near, &car.contacts())
        .unwrap()
        .unwrap();
    let one_track = vec![lines.tracks.iter().flatten().copied().collect::<Vec<_>>()];
    let q = noise_term(&state.a, &state.b, 1.0, &one_track).unwrap();
    let p: DMatrix<f64> = stationary_covariance(&state, &q, Solver::default()).unwrap();
    let s = spectral_variances_coherent(&state, &lines, SPECTRAL_TOLERANCE).unwrap();
    let mut compared = 0;
    for (o, out) in state.outputs.iter().enumerate() {
        if out.road.iter().any(|&g| g != 0.0) {
            continue;
        }
        let covariance = (out.row.transpose() * &p * &out.row)[(0, 0)];
        let scale = p.diagonal().amax();
        if out.role == Role::ComfortLateral {
            // no roll input at all: rounding next to the vertical acceleration's variance
            assert!(
                s.variances[o] < 1e-9 * s.variances[0].abs(),
                "{}",
                s.variances[o]
            );
            continue;
        }
        assert!(
            (s.variances[o] - covariance).abs() < 1e-8 * covariance.abs().max(1e-12 * scale),
            "{}: {} against {covariance}",
            out.name,
            s.variances[o]
        );
        compared += 1;
    }
    assert!(compared >= 2, "{compared} compared");
}

#[test]
fn coherence_lowers_roll_and_leaves_bounce() {
    let car = FullCar::example();
    let white = RoadShape::white();
    let independent =
        ridehold_response::evaluate(&car, &road(Coherence::Independent, white)).unwrap();
    let iso = spectral_response(&car, &road(Coherence::Isotropic, white), 1e-10).unwrap();
    // the sum of the tracks carries (1 + gamma) G / 2 >= G / 2, the difference (1 - gamma)
    // G / 2: roll falls, bounce rises
    assert!(iso.lateral_acceleration_rms < 0.9 * independent.lateral_acceleration_rms);
    assert!(iso.vertical_acceleration_rms > independent.vertical_acceleration_rms);
}

#[test]
fn gradient_on_a_coherent_road_is_the_central_difference() {
    let car = car_with_rear_track(0.72);
    for coherence in [Coherence::Isotropic, Coherence::rational(0.05).unwrap()] {
        let ex = road(coherence, RoadShape::new(2.0, 0.005).unwrap());
        let names = ["front.damping", "rear.anti_roll_bar_stiffness"];
        let mut e = Engine::new(&car, &ex, &names, false).unwrap();
        // the isotropic coherence has no finite state; the rational one is composed
        match coherence {
            Coherence::Isotropic => assert!(matches!(e, Engine::Spectral(_))),
            _ => assert!(matches!(e, Engine::Composed(_))),
        }
        let x0: Vec<f64> = names.iter().map(|n| car.parameter(n).unwrap()).collect();
        let measure = [
            (Measure::Index(ridehold_response::Index::Comfort), 1.0),
            (Measure::Index(ridehold_response::Index::RoadHolding), 1e-4),
        ];
        e.response(&x0).unwrap();
        let (_, g) = e.gradient(&measure).unwrap();
        for k in 0..names.len() {
            let h = 1e-4 * x0[k];
            let mut value = |s: f64| {
                let mut x = x0.clone();
                x[k] += s * h;
                e.response(&x).unwrap();
                e.gradient(&measure).unwrap().0
            };
            let fd = (value(1.0) - value(-1.0)) / (2.0 * h);
            // central difference: O(h^2) truncation, quadrature tolerance 1e-10 / h
            assert!(
                (g[k] - fd).abs() < 1e-5 * g[k].abs(),
                "{}: {} against {fd}",
                names[k],
                g[k]
            );
        }
    }
}

#[test]
fn coherence_on_one_track_and_uncorrelated_wheels_is_refused() {
    let pitch = ridehold_vehicle::thesis::table_5_2_road_holding().unwrap();
    let ex = road(Coherence::Isotropic, RoadShape::white());
    assert!(matches!(
        spectral_response(&pitch, &ex, 1e-10),
        Err(ResponseError::CoherenceOnOneTrack { tracks: 1 })
    ));
    let uncorrelated = RoadExcitation::new(
        Road::from_class(Iso8608Class::B),
        25.0,
        Correlation::Uncorrelated,
    )
    .unwrap()
    .with_coherence(Coherence::Isotropic);
    assert!(matches!(
        spectral_response(&FullCar::example(), &uncorrelated, 1e-10),
        Err(ResponseError::CoherenceUncorrelated)
    ));
    // the routes without cross-spectra refuse, never ignore, a coherent road
    let roll: RollHalfCar = ridehold_vehicle::thesis::table_4_1(16e3, 1500.0, 5e3).unwrap();
    let coherent = road(Coherence::Isotropic, RoadShape::white());
    assert!(matches!(
        ridehold_response::covariance(&roll, &coherent, Solver::default()),
        Err(ResponseError::CoherentRoad { .. })
    ));
    assert!(matches!(
        ridehold_response::Evaluator::new(&roll, &coherent, &[]),
        Err(ResponseError::CoherentRoad { .. })
    ));
    assert!(ridehold_response::evaluate(&roll, &coherent).is_ok());
}

#[test]
fn coherent_output_spectrum_integrates_to_the_variance() {
    let car = FullCar::example();
    let ex = road(Coherence::Isotropic, RoadShape::white());
    // 1e-3 to 1e3 Hz, 600 points per decade: trapezoids in ln f to 1e-5, the tails beyond
    // (below 1e-3 Hz the PSD of an acceleration vanishes as f^2, above 1e3 Hz it is 1e-7)
    let frequencies: Vec<f64> = (0..=3600)
        .map(|k| 10f64.powf(-3.0 + k as f64 / 600.0))
        .collect();
    let spectra = ridehold_response::output_spectra(&car, &ex, &frequencies).unwrap();
    let r = spectral_response(&car, &ex, 1e-10).unwrap();
    let lateral = spectra
        .iter()
        .find(|s| s.name == "lateral_acceleration")
        .unwrap();
    let band = lateral.cumulative_rms.last().unwrap();
    let rel = (band / r.lateral_acceleration_rms - 1.0).abs();
    assert!(
        rel < 1e-4,
        "{band} against {} ({rel:.1e})",
        r.lateral_acceleration_rms
    );
}
