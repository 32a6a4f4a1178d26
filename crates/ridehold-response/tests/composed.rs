//! The composed engine (plant + road shaping filters + ISO 2631-1 weighting filters) against
//! the independent routes: the spectral-certified `iso2631`, the spectral route on a road with
//! a cut-off, the prepared second-order evaluator, and its exact gradients against central
//! finite differences.

mod common;

use common::*;
use ridehold_response::{
    evaluate, iso2631, spectral_response, Composed, Correlation, Evaluator, Index, Measure,
    RoadShape, SPECTRAL_TOLERANCE,
};
use ridehold_road::Iso8608Class;
use ridehold_testkit::rel;
use ridehold_vehicle::{FullCar, VehicleModel};

fn models() -> Vec<(&'static str, ridehold_vehicle::Vehicle)> {
    vec![
        ("quarter", qcm(20e3, 1500.0).into()),
        ("roll", roll(20e3, 1500.0, 8e3).into()),
        ("pitch", pitch_table_5_2().into()),
        ("full", FullCar::example().into()),
    ]
}

/// On a white road the composed weighting equals `iso2631` (Bartels-Stewart on the augmented
/// system certified by the spectral route, itself held to an independent |W|^2 |H|^2 integral
/// in `tests/iso2631.rs`) to 1e-9 per axis, and the plant part is the prepared evaluator's.
#[test]
fn weighted_values_match_iso2631_on_every_model() {
    for corr in [Correlation::Delayed, Correlation::InPhase] {
        for (name, car) in models() {
            let ex = class(Iso8608Class::B, 25.0, corr);
            let mut engine = Composed::new(&car, &ex, &[], true).unwrap();
            let r = engine.response(&[]).unwrap();
            let w = r.iso2631.clone().unwrap();
            let want = iso2631(&car, &ex).unwrap();
            for (axis, got, want) in [
                ("vertical", w.vertical, want.vertical),
                ("fore_aft", w.fore_aft, want.fore_aft),
                ("lateral", w.lateral, want.lateral),
            ] {
                // an axis iso2631 calls unexcited (rounding) is below 1e-6 of the total here
                if want == 0.0 {
                    assert!(got <= 1e-6 * w.total, "{name} {corr:?} {axis}: {got}");
                } else {
                    assert!(
                        rel(got, want) < 1e-9,
                        "{name} {corr:?} {axis}: {got} {want}"
                    );
                }
            }
            let plain = evaluate(&car, &ex).unwrap();
            assert_eq!(r.j1.to_bits(), plain.j1.to_bits());
            assert_eq!(r.j2.to_bits(), plain.j2.to_bits());
        }
    }
}

/// Waviness 2 with a cut-off: every RMS value of the composed state (road heights as
/// Ornstein-Uhlenbeck states) equals the spectral route on the same road to 1e-8, on every
/// model and on the full car with unequal half tracks, whose warp only the cut-off makes
/// finite; and `evaluate` dispatches to it.
#[test]
fn cutoff_road_matches_the_spectral_route() {
    let shape = RoadShape::new(2.0, 0.011).unwrap();
    let mut cars = models();
    cars.push((
        "full, unequal tracks",
        FullCar::example()
            .with_parameter("rear.half_track", 0.70)
            .unwrap()
            .into(),
    ));
    for corr in [Correlation::Delayed, Correlation::InPhase] {
        for (name, car) in &cars {
            let ex = class(Iso8608Class::B, 25.0, corr).with_shape(shape);
            let composed = Composed::new(car, &ex, &[], false)
                .unwrap()
                .response(&[])
                .unwrap();
            let spectral = spectral_response(car, &ex, SPECTRAL_TOLERANCE).unwrap();
            assert!(rel(composed.j1, spectral.j1) < 1e-8, "{name} {corr:?} J1");
            assert!(rel(composed.j2, spectral.j2) < 1e-8, "{name} {corr:?} J2");
            for (a, b) in composed.wheels.iter().zip(&spectral.wheels) {
                assert!(
                    rel(a.tyre_load_rms, b.tyre_load_rms) < 1e-8,
                    "{name} {}",
                    a.wheel
                );
                assert!(
                    rel(a.suspension_deflection_rms, b.suspension_deflection_rms) < 1e-8,
                    "{name} {}",
                    a.wheel
                );
            }
            assert_eq!(evaluate(car, &ex).unwrap(), composed);
            // a cut-off lowers every value (it removes long-wavelength content)
            let white = class(Iso8608Class::B, 25.0, corr);
            if let Ok(w) = evaluate(car, &white) {
                assert!(composed.j2 < w.j2, "{name}");
            }
        }
    }
}

/// The prepared second-order evaluator refuses a shaped road instead of ignoring its shape.
#[test]
fn the_second_order_evaluator_refuses_a_shaped_road() {
    let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed)
        .with_shape(RoadShape::new(2.0, 0.01).unwrap());
    assert!(matches!(
        Evaluator::new(&pitch_table_5_2(), &ex, &[]),
        Err(ridehold_response::ResponseError::WhiteRoadOnly)
    ));
    let wavy = ex.with_shape(RoadShape::new(2.5, 0.0).unwrap());
    assert!(matches!(
        Composed::new(&pitch_table_5_2(), &wavy, &[], true),
        Err(ridehold_response::ResponseError::NeedsSpectralRoute { .. })
    ));
}

/// The exact gradient of a weighted sum of measures (the ISO total, J1, J2, a tyre load)
/// against central differences of the composed engine's own values, on the delayed pitch car
/// and the full car, white and with a cut-off. The fourth-order stencil at a step of 1e-4
/// relative: its truncation error (~h^4) and the values' rounding (~1e-13 relative, over h)
/// are both far below the 1e-6 tolerance.
#[test]
fn gradients_match_finite_differences() {
    let cases: Vec<(ridehold_vehicle::Vehicle, Vec<&str>)> = vec![
        (
            pitch_table_5_2().into(),
            vec![
                "front.spring_stiffness",
                "front.damping",
                "rear.spring_stiffness",
                "rear.damping",
            ],
        ),
        (
            FullCar::example().into(),
            vec![
                "front.damping",
                "rear.spring_stiffness",
                "front.anti_roll_bar_stiffness",
                "rear.damping",
            ],
        ),
    ];
    let combination = [
        (Measure::Index(Index::ComfortIso2631), 1.0),
        (Measure::Index(Index::Comfort), 0.3),
        (Measure::Index(Index::RoadHolding), 2e-4),
        (Measure::TyreLoad(1), 1e-4),
    ];
    for (car, names) in &cases {
        for cutoff in [0.0, 0.02] {
            let ex = class(Iso8608Class::C, 20.0, Correlation::Delayed)
                .with_shape(RoadShape::new(2.0, cutoff).unwrap());
            let mut engine = Composed::new(car, &ex, names, true).unwrap();
            let x0: Vec<f64> = names.iter().map(|n| car.parameter(n).unwrap()).collect();
            let value = |e: &mut Composed<_>, x: &[f64]| {
                let r = e.response(x).unwrap();
                combination
                    .iter()
                    .map(|(m, w)| w * m.of(&r).unwrap())
                    .sum::<f64>()
            };
            let f0 = value(&mut engine, &x0);
            let (v, g) = engine.gradient(&combination).unwrap();
            // the gradient reports the values the response gave (the fast modal path's)
            assert!(rel(v, f0) < 1e-14, "value {v} {f0}");
            for k in 0..names.len() {
                let h = 1e-4 * x0[k];
                let mut at = |t: f64| {
                    let mut x = x0.clone();
                    x[k] += t * h;
                    value(&mut engine, &x)
                };
                // the fourth-order central stencil
                let fd = (8.0 * (at(1.0) - at(-1.0)) - (at(2.0) - at(-2.0))) / (12.0 * h);
                assert!(
                    (g[k] - fd).abs() <= 1e-6 * fd.abs().max(1e-3 * f0 / x0[k]),
                    "{} cutoff {cutoff} {}: exact {:e} fd {fd:e}",
                    car.model_name(),
                    names[k],
                    g[k]
                );
            }
        }
    }
}

/// The spectral engine (values by the spectral route, gradients by polarisation of the tangent
/// system): on waviness 2 with a cut-off it equals the composed engine, values to 1e-8 and
/// gradients to 1e-6; on waviness 2.5 and 3 (with a cut-off for the full car's warp) its
/// gradients equal the fourth-order stencil of its own values to 1e-5 (the values carry the
/// quadrature's 1e-10, over a step of 1e-3).
#[test]
fn spectral_engine_values_and_gradients() {
    use ridehold_response::SpectralEngine;
    let pitch: ridehold_vehicle::Vehicle = pitch_table_5_2().into();
    let full: ridehold_vehicle::Vehicle = FullCar::example().into();
    let names = ["front.damping", "rear.spring_stiffness", "rear.damping"];
    let combination = [
        (Measure::Index(Index::ComfortIso2631), 1.0),
        (Measure::Index(Index::RoadHolding), 2e-4),
        (Measure::SuspensionDeflection(0), 10.0),
    ];
    for car in [&pitch, &full] {
        let x0: Vec<f64> = names.iter().map(|n| car.parameter(n).unwrap()).collect();
        let base = class(Iso8608Class::B, 25.0, Correlation::Delayed);
        // against the composed engine
        let ex = base.with_shape(RoadShape::new(2.0, 0.02).unwrap());
        let mut spectral = SpectralEngine::new(car, &ex, &names, true).unwrap();
        let mut composed = Composed::new(car, &ex, &names, true).unwrap();
        let a = spectral.response(&x0).unwrap();
        let b = composed.response(&x0).unwrap();
        assert!(rel(a.j1, b.j1) < 1e-8 && rel(a.j2, b.j2) < 1e-8);
        let (ia, ib) = (a.iso2631.unwrap(), b.iso2631.unwrap());
        assert!(rel(ia.total, ib.total) < 1e-8, "{} {}", ia.total, ib.total);
        let (_, ga) = spectral.gradient(&combination).unwrap();
        let (_, gb) = composed.gradient(&combination).unwrap();
        for k in 0..names.len() {
            assert!(
                (ga[k] - gb[k]).abs()
                    <= 1e-6
                        * gb[k]
                            .abs()
                            .max(1e-3 * gb.iter().map(|g| g.abs()).fold(0.0, f64::max)),
                "{} {}: spectral {} composed {}",
                car.model_name(),
                names[k],
                ga[k],
                gb[k]
            );
        }
        // against its own values on a road no state realises
        for (w, nc) in [(2.5, 0.0), (3.0, 0.01)] {
            let ex = base.with_shape(RoadShape::new(w, nc).unwrap());
            let mut e = SpectralEngine::new(car, &ex, &names, true).unwrap();
            let mut value = |x: &[f64]| {
                let r = e.response(x).unwrap();
                combination
                    .iter()
                    .map(|(m, c)| c * m.of(&r).unwrap())
                    .sum::<f64>()
            };
            let f0 = value(&x0);
            let mut g = vec![0.0; names.len()];
            for k in 0..names.len() {
                let h = 1e-3 * x0[k];
                let mut at = |t: f64| {
                    let mut x = x0.clone();
                    x[k] += t * h;
                    value(&x)
                };
                g[k] = (8.0 * (at(1.0) - at(-1.0)) - (at(2.0) - at(-2.0))) / (12.0 * h);
            }
            let mut e = SpectralEngine::new(car, &ex, &names, true).unwrap();
            e.response(&x0).unwrap();
            let (v, exact) = e.gradient(&combination).unwrap();
            assert!(rel(v, f0) < 1e-14);
            for k in 0..names.len() {
                assert!(
                    (exact[k] - g[k]).abs() <= 1e-5 * g[k].abs().max(1e-3 * f0 / x0[k]),
                    "{} w {w} {}: exact {} stencil {}",
                    car.model_name(),
                    names[k],
                    exact[k],
                    g[k]
                );
            }
        }
    }
}

/// The white road's fast path (filters in modal coordinates on the prepared plant) against
/// `iso2631` (Bartels-Stewart on each augmented system, certified by the spectral route), at
/// designs across the range the optimiser visits (0.2 to 5 times the file's rates): every
/// weighted axis to 1e-9.
#[test]
fn the_modal_fast_path_equals_the_dense_state() {
    let cases: Vec<(ridehold_vehicle::Vehicle, Vec<&str>)> = vec![
        (
            pitch_table_5_2().into(),
            vec!["front.damping", "rear.spring_stiffness"],
        ),
        (
            FullCar::example().into(),
            vec!["front.damping", "rear.anti_roll_bar_stiffness"],
        ),
        (
            roll(20e3, 1500.0, 8e3).into(),
            vec!["damping", "spring_stiffness"],
        ),
    ];
    for (car, names) in &cases {
        for corr in [Correlation::Delayed, Correlation::InPhase] {
            let ex = class(Iso8608Class::B, 25.0, corr);
            let mut fast = Composed::new(car, &ex, names, true).unwrap();
            let x0: Vec<f64> = names.iter().map(|n| car.parameter(n).unwrap()).collect();
            for (fa, fb) in [(1.0, 1.0), (0.2, 5.0), (5.0, 0.2), (0.5, 0.5)] {
                let x = [x0[0] * fa, x0[1] * fb];
                let a = fast.response(&x).unwrap().iso2631.unwrap();
                let mut v = car.clone();
                for (n, xv) in names.iter().zip(x) {
                    v = v.with_parameter(n, xv).unwrap();
                }
                let b = iso2631(&v, &ex).unwrap();
                for (axis, p, q) in [
                    ("vertical", a.vertical, b.vertical),
                    ("fore_aft", a.fore_aft, b.fore_aft),
                    ("lateral", a.lateral, b.lateral),
                ] {
                    if q == 0.0 {
                        assert!(p <= 1e-6 * a.total, "{} {axis}", car.model_name());
                    } else {
                        assert!(
                            rel(p, q) < 1e-9,
                            "{} {corr:?} {axis} at {x:?}: {p} {q}",
                            car.model_name()
                        );
                    }
                }
            }
        }
    }
}

/// A user's output filter (`Composed::with_filters`): a second-order low pass at 3 Hz on the
/// head's vertical acceleration and a first-order one at 1 Hz on a suspension deflection,
/// against an independent frequency-domain integral (the plant's frequency response times the
/// filter's transfer function, composite Simpson on the mapped half line) to 1e-8, delayed and
/// in phase; with a cut-off the warp's road heights drive a filter on the full car's tyre load,
/// held to the spectral route of the same composed state to 1e-8; and the gradient of
/// `Measure::Filtered` against the fourth-order stencil to 1e-6.
#[test]
fn user_filters_match_an_independent_integral_and_their_gradients() {
    use nalgebra::{DMatrix, DVector};
    use num_complex::Complex;
    use ridehold_response::{frequency_response, OutputFilter, StateSpace};
    use ridehold_testkit::half_line_simpson;
    use ridehold_vehicle::VehicleModel;
    let two_pi = 2.0 * std::f64::consts::PI;
    let (w2, z2) = (two_pi * 3.0, 0.5);
    let low_pass_2 = OutputFilter {
        name: "seat".into(),
        output: "vertical_acceleration".into(),
        a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w2 * w2, -2.0 * z2 * w2]),
        b: DVector::from_vec(vec![0.0, 1.0]),
        c: DVector::from_vec(vec![w2 * w2, 0.0]),
    };
    let w1 = two_pi * 1.0;
    let low_pass_1 = OutputFilter {
        name: "travel".into(),
        output: "suspension_deflection.rear".into(),
        a: DMatrix::from_element(1, 1, -w1),
        b: DVector::from_element(1, w1),
        c: DVector::from_element(1, 1.0),
    };
    let transfer = |f: &OutputFilter, omega: f64| -> f64 {
        let n = f.a.nrows();
        let mut m: DMatrix<Complex<f64>> = f.a.map(|v| Complex::new(-v, 0.0));
        for k in 0..n {
            m[(k, k)] += Complex::new(0.0, omega);
        }
        let x = m.lu().solve(&f.b.map(|v| Complex::new(v, 0.0))).unwrap();
        f.c.iter()
            .zip(x.iter())
            .map(|(c, x)| x * *c)
            .sum::<Complex<f64>>()
            .norm_sqr()
    };
    let car = pitch_table_5_2();
    let filters = [low_pass_2.clone(), low_pass_1.clone()];
    for corr in [Correlation::Delayed, Correlation::InPhase] {
        let ex = class(Iso8608Class::B, 25.0, corr);
        let mut e = Composed::with_filters(&car, &ex, &[], false, &filters).unwrap();
        e.response(&[]).unwrap();
        let got = e.filtered();
        let state = StateSpace::new(&car.system(), &car.outputs()).unwrap();
        let tracks = ex.tracks(&car.contacts());
        for (f, (name, rms)) in filters.iter().zip(&got) {
            assert_eq!(*name, f.name);
            let k = state
                .outputs
                .iter()
                .position(|o| o.name == f.output)
                .unwrap();
            let g = |freq: f64| {
                if freq == 0.0 {
                    return 0.0;
                }
                let h: f64 = frequency_response(&state, &tracks, k, freq)
                    .unwrap()
                    .iter()
                    .map(|h| h.norm_sqr())
                    .sum();
                transfer(f, two_pi * freq) * h
            };
            let want = (2.0 * ex.intensity() * half_line_simpson(g, 3.0, 20_000)).sqrt();
            assert!(rel(*rms, want) < 1e-8, "{corr:?} {name}: {rms} vs {want}");
        }
    }
    // the warp with a cut-off: a filter on the unequal full car's tyre load
    let full = FullCar::example()
        .with_parameter("rear.half_track", 0.70)
        .unwrap();
    let on_load = OutputFilter {
        output: "tyre_load.front_left".into(),
        ..low_pass_1.clone()
    };
    let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed)
        .with_shape(RoadShape::new(2.0, 0.02).unwrap());
    let mut e =
        Composed::with_filters(&full, &ex, &[], false, std::slice::from_ref(&on_load)).unwrap();
    e.response(&[]).unwrap();
    let rms = e.filtered()[0].1;
    let state = StateSpace::new(&full.system(), &full.outputs()).unwrap();
    let tracks = ex.tracks(&full.contacts());
    let k = state
        .outputs
        .iter()
        .position(|o| o.name == on_load.output)
        .unwrap();
    // the integrand of the spectral route on the same road, times the filter
    let shape = ex.shape();
    let g = |freq: f64| {
        if freq == 0.0 {
            return 0.0;
        }
        let omega = two_pi * freq;
        let resp = frequency_response(&state, &tracks, k, freq).unwrap();
        // the track's own height, (sum g) r_lead with r_lead = v / (i omega), which the
        // white-velocity frequency response leaves out
        let net: Vec<f64> = tracks
            .iter()
            .map(|t| t.iter().map(|&(j, _)| state.outputs[k].road[j]).sum())
            .collect();
        let total: f64 = resp
            .iter()
            .zip(&net)
            .map(|(h, n)| (h + Complex::new(0.0, -n / omega)).norm_sqr())
            .sum();
        shape.velocity_ratio(omega, ex.speed()) * transfer(&on_load, omega) * total
    };
    let want = (2.0 * ex.intensity() * half_line_simpson(g, 3.0, 40_000)).sqrt();
    assert!(rel(rms, want) < 1e-7, "warp filter: {rms} vs {want}");
    // gradients
    let names = ["front.damping", "rear.spring_stiffness"];
    let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    let mut e = Composed::with_filters(&car, &ex, &names, false, &filters).unwrap();
    let x0: Vec<f64> = names.iter().map(|n| car.parameter(n).unwrap()).collect();
    let combination = [(Measure::Filtered(0), 1.0), (Measure::Filtered(1), 300.0)];
    let mut value = |x: &[f64]| {
        e.response(x).unwrap();
        let f = e.filtered();
        f[0].1 + 300.0 * f[1].1
    };
    let f0 = value(&x0);
    let mut fd = [0.0; 2];
    for k in 0..2 {
        let h = 1e-4 * x0[k];
        let mut at = |t: f64| {
            let mut x = x0.clone();
            x[k] += t * h;
            value(&x)
        };
        fd[k] = (8.0 * (at(1.0) - at(-1.0)) - (at(2.0) - at(-2.0))) / (12.0 * h);
    }
    let mut e = Composed::with_filters(&car, &ex, &names, false, &filters).unwrap();
    e.response(&x0).unwrap();
    let (v, g) = e.gradient(&combination).unwrap();
    assert!(rel(v, f0) < 1e-14);
    for k in 0..2 {
        assert!(
            (g[k] - fd[k]).abs() <= 1e-6 * fd[k].abs().max(1e-3 * f0 / x0[k]),
            "{}: exact {} stencil {}",
            names[k],
            g[k],
            fd[k]
        );
    }
    // errors by name
    let bad = OutputFilter {
        output: "seat_height".into(),
        ..low_pass_1.clone()
    };
    assert!(matches!(
        Composed::with_filters(&car, &ex, &[], false, &[bad]),
        Err(ridehold_response::ResponseError::UnknownOutput { .. })
    ));
    let unstable = OutputFilter {
        a: DMatrix::from_element(1, 1, 1.0),
        ..low_pass_1
    };
    assert!(matches!(
        Composed::with_filters(&car, &ex, &[], false, &[unstable]),
        Err(ridehold_response::ResponseError::Unstable { .. })
    ));
}

/// Issue 35.3: the weighted full car on small cut-offs, where the QR iteration of the composed
/// state stalled on the four road heights' repeated eigenvalue $-\omega_c$; now deflated first.
/// Each value against the spectral route of the augmented systems (to 1e-7, `iso2631`'s own
/// certificate compares the two and refuses beyond it).
#[test]
fn weighted_full_car_on_small_cutoffs() {
    let car = ridehold_vehicle::FullCar::example();
    for cutoff in [3e-5, 1e-4, 1e-3, 5e-3] {
        let ex = ridehold_response::RoadExcitation::new(
            ridehold_road::Road::from_class(ridehold_road::Iso8608Class::B),
            25.0,
            ridehold_response::Correlation::Delayed,
        )
        .unwrap()
        .with_shape(ridehold_response::RoadShape::new(2.0, cutoff).unwrap());
        let composed = ridehold_response::evaluate_weighted(&car, &ex)
            .unwrap_or_else(|e| panic!("cut-off {cutoff}: {e}"))
            .iso2631
            .unwrap();
        let spectral = ridehold_response::iso2631(&car, &ex).unwrap();
        assert!(
            (composed.total / spectral.total - 1.0).abs() < 1e-7,
            "cut-off {cutoff}: {} against {}",
            composed.total,
            spectral.total
        );
    }
}
