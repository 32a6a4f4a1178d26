//! Time-domain simulation on synthesised ISO 8608 roads against the covariance analysis: the test
//! that settles the white-noise intensity (errata E1). If it fails, the convention is wrong.

mod common;

use common::*;
use ridehold_response::{simulate, Correlation, RoadShape, SimulationOptions};
use ridehold_road::Iso8608Class;
use ridehold_vehicle::VehicleModel;

fn check<V: VehicleModel>(car: &V, class_: Iso8608Class, speed: f64, corr: Correlation, seed: u64) {
    check_on(car, class_, speed, corr, seed, RoadShape::white());
}

fn check_on<V: VehicleModel>(
    car: &V,
    class_: Iso8608Class,
    speed: f64,
    corr: Correlation,
    seed: u64,
    shape: RoadShape,
) {
    let ex = class(class_, speed, corr).with_shape(shape);
    let opts = SimulationOptions {
        duration: 1200.0,
        transient: 20.0,
        seed,
        band: None,
        history_every: 0,
        interrupt: None,
    };
    let s = simulate(car, &ex, &opts).unwrap();
    use ridehold_testkit::rel;
    let (c, m) = (&s.covariance, &s.simulated);
    println!(
        "{} {corr:?} {speed} m/s: J1 sim {:.5} cov {:.5} ({:+.2} %), J2 sim {:.3} cov {:.3} ({:+.2} %), dt {:.2e}, band {:?}",
        car.model_name(), m.j1, c.j1, 100.0 * (m.j1 / c.j1 - 1.0), m.j2, c.j2, 100.0 * (m.j2 / c.j2 - 1.0), s.dt, s.band
    );
    // 1200 s records: statistical error about 1 %, band truncation below 0.5 %; 2 % allowed.
    assert!(
        rel(m.j1, c.j1) < 0.02,
        "J1: simulated {} covariance {}",
        m.j1,
        c.j1
    );
    assert!(
        rel(m.j2, c.j2) < 0.02,
        "J2: simulated {} covariance {}",
        m.j2,
        c.j2
    );
    // ISO 2631-1 weighted values through the discretised weighting filters in the simulated
    // state, against the exact weighted covariance: the same 2 % (3 % per axis)
    let wc = s
        .iso2631_covariance
        .as_ref()
        .expect("certified weighted values");
    let wm = &s.iso2631_simulated;
    assert!(
        rel(wm.total, wc.total) < 0.02,
        "ISO total: simulated {} covariance {}",
        wm.total,
        wc.total
    );
    for (name, a, b) in [
        ("vertical", wm.vertical, wc.vertical),
        ("fore-aft", wm.fore_aft, wc.fore_aft),
        ("lateral", wm.lateral, wc.lateral),
    ] {
        if b > 1e-6 * wc.total {
            assert!(rel(a, b) < 0.03, "ISO {name}: simulated {a} covariance {b}");
        }
    }
    for (ws, wc) in m.wheels.iter().zip(&c.wheels) {
        assert!(
            rel(ws.tyre_load_rms, wc.tyre_load_rms) < 0.03,
            "{} tyre load",
            wc.wheel
        );
        assert!(
            rel(ws.suspension_deflection_rms, wc.suspension_deflection_rms) < 0.03,
            "{} deflection",
            wc.wheel
        );
    }
}

#[test]
fn quarter_car_simulation_matches_covariance() {
    check(
        &qcm(16e3, 1200.0),
        Iso8608Class::C,
        25.0,
        Correlation::Uncorrelated,
        11,
    );
}

#[test]
fn roll_car_with_bar_simulation_matches_covariance() {
    check(
        &roll(10e3, 770.0, 7500.0),
        Iso8608Class::C,
        25.0,
        Correlation::Uncorrelated,
        12,
    );
}

#[test]
fn pitch_car_delayed_simulation_matches_covariance() {
    check(
        &pitch_table_5_2(),
        Iso8608Class::B,
        25.0,
        Correlation::Delayed,
        13,
    );
    check(
        &pitch_table_5_2(),
        Iso8608Class::B,
        8.0,
        Correlation::Delayed,
        14,
    );
}

/// Four wheels driven from two synthesised tracks with the wheelbase delay: the tyre loads
/// include the warp's road heights, read from the synthesised profiles.
#[test]
fn full_car_delayed_simulation_matches_covariance() {
    check(
        &ridehold_vehicle::FullCar::example(),
        Iso8608Class::B,
        25.0,
        Correlation::Delayed,
        15,
    );
}

#[test]
fn pitch_car_in_phase_simulation_matches_covariance() {
    check(
        &pitch_table_5_2(),
        Iso8608Class::B,
        25.0,
        Correlation::InPhase,
        15,
    );
}

#[test]
fn bad_simulations_are_errors() {
    let ex = class(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let car = qcm(16e3, 1200.0);
    let mut o = SimulationOptions {
        duration: -1.0,
        ..Default::default()
    };
    assert!(matches!(
        simulate(&car, &ex, &o),
        Err(ridehold_response::ResponseError::BadDuration { value }) if value.to_bits() == (-1.0f64).to_bits()
    ));
    // a record of a few periods of the body mode is no RMS estimate
    o.duration = 2.0;
    match simulate(&car, &ex, &o) {
        Err(ridehold_response::ResponseError::DurationTooShort {
            frequency, minimum, ..
        }) => {
            assert!(frequency > 0.5 && frequency < 3.0, "{frequency} Hz");
            assert!((minimum * frequency - ridehold_response::MIN_PERIODS).abs() < 1e-9);
        }
        other => panic!("{other:?}"),
    }
    // a caller's interrupt stops the run
    fn always() -> bool {
        true
    }
    o.duration = 1200.0;
    o.interrupt = Some(ridehold_response::Interrupt(always));
    assert!(matches!(
        simulate(&car, &ex, &o),
        Err(ridehold_response::ResponseError::Interrupted)
    ));
    o.interrupt = None;
    o.duration = 10.0;
    o.band = Some((0.5, 1.0)); // 12.5 to 25 Hz: misses the body mode and the tyre-load tail
    match simulate(&car, &ex, &o) {
        Err(e @ ridehold_response::ResponseError::BandMissesDynamics { low, high, .. }) => {
            assert!(low.to_bits() == 0.5f64.to_bits() && high.to_bits() == 1.0f64.to_bits());
            assert!(
                e.to_string().contains("does not contain the dynamics"),
                "{e}"
            );
        }
        other => panic!("{other:?}"),
    }
    o.band = Some((1.0, 0.5));
    assert!(matches!(
        simulate(&car, &ex, &o),
        Err(ridehold_response::ResponseError::BadBand { .. })
    ));
    o.band = None;
    o.transient = f64::NAN;
    assert!(matches!(
        simulate(&car, &ex, &o),
        Err(ridehold_response::ResponseError::BadTransient { .. })
    ));
}

/// Roads beyond the white velocity: the profiles synthesised from the shaped spectrum against
/// the composed covariance (waviness 2 with a cut-off, road heights as Ornstein-Uhlenbeck
/// states) and the spectral route (waviness 3), within the same 2 %; and the full car with
/// unequal half tracks, whose warp only the cut-off makes stationary.
#[test]
fn shaped_roads_simulation_matches_covariance() {
    let cutoff = RoadShape::new(2.0, 0.02).unwrap();
    check_on(
        &pitch_table_5_2(),
        Iso8608Class::B,
        25.0,
        Correlation::Delayed,
        21,
        cutoff,
    );
    check_on(
        &pitch_table_5_2(),
        Iso8608Class::B,
        25.0,
        Correlation::Delayed,
        22,
        RoadShape::new(3.0, 0.0).unwrap(),
    );
    check_on(
        &ridehold_vehicle::FullCar::example()
            .with_parameter("rear.half_track", 0.70)
            .unwrap(),
        Iso8608Class::B,
        25.0,
        Correlation::Delayed,
        23,
        cutoff,
    );
}
