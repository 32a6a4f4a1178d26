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
    check_excitation(car, &class(class_, speed, corr).with_shape(shape), seed);
}

fn check_excitation<V: VehicleModel>(car: &V, ex: &ridehold_response::RoadExcitation, seed: u64) {
    let (speed, corr) = (ex.speed(), ex.correlation());
    let opts = SimulationOptions {
        duration: 1200.0,
        transient: 20.0,
        seed,
        band: None,
        history_every: 0,
        interrupt: None,
    };
    let s = simulate(car, ex, &opts).unwrap();
    let (c, m, e) = (&s.covariance, &s.simulated, &s.standard_error);
    println!(
        "{} {corr:?} {speed} m/s: J1 sim {:.5} +- {:.5} cov {:.5} ({:+.2} %), J2 sim {:.3} +- {:.3} cov {:.3} ({:+.2} %), dt {:.2e}, band {:?}",
        car.model_name(), m.j1, e.j1, c.j1, 100.0 * (m.j1 / c.j1 - 1.0), m.j2, e.j2, c.j2, 100.0 * (m.j2 / c.j2 - 1.0), s.dt, s.band
    );
    // each simulated value within four of its standard errors (batch means of a Gaussian road:
    // about 0.5 % of the value over 1200 s) plus the band's truncation, below 0.5 % with the
    // default band (a tenth of the lowest natural frequency to forty times the highest)
    let agrees = |name: &str, sim: f64, se: f64, cov: f64| {
        assert!(
            se > 0.0 && se < 0.02 * cov,
            "{name}: standard error {se} of {cov}"
        );
        assert!(
            (sim - cov).abs() < 4.0 * se + 5e-3 * cov,
            "{name}: simulated {sim} +- {se}, covariance {cov}"
        );
    };
    agrees("J1", m.j1, e.j1, c.j1);
    agrees("J2", m.j2, e.j2, c.j2);
    // ISO 2631-1 weighted values through the discretised weighting filters in the simulated
    // state, against the exact weighted covariance
    let wc = s
        .iso2631_covariance
        .as_ref()
        .expect("certified weighted values");
    let (wm, we) = (&s.iso2631_simulated, &s.iso2631_standard_error);
    agrees("ISO total", wm.total, we.total, wc.total);
    for (name, a, se, b) in [
        ("vertical", wm.vertical, we.vertical, wc.vertical),
        ("fore-aft", wm.fore_aft, we.fore_aft, wc.fore_aft),
        ("lateral", wm.lateral, we.lateral, wc.lateral),
    ] {
        if b > 1e-6 * wc.total {
            agrees(name, a, se, b);
        }
    }
    for ((ws, wc), we) in m.wheels.iter().zip(&c.wheels).zip(&e.wheels) {
        agrees(
            &format!("{} tyre load", wc.wheel),
            ws.tyre_load_rms,
            we.tyre_load_rms,
            wc.tyre_load_rms,
        );
        agrees(
            &format!("{} deflection", wc.wheel),
            ws.suspension_deflection_rms,
            we.suspension_deflection_rms,
            wc.suspension_deflection_rms,
        );
    }
}

/// The batch-means standard error of one drive is the spread of independent drives: the sample
/// standard deviation of J1 and J2 over twelve 300 s drives of the quarter car (the study's
/// standard error times sqrt(12)) within a factor 1.6 of one drive's batch standard error (a
/// standard deviation of 12 values is within about 40 % of the truth at two standard
/// deviations; the batch estimate of 20 values within about 30 %).
#[test]
fn standard_errors_are_the_spread_of_independent_drives() {
    let car = qcm(16e3, 1200.0);
    let ex = class(Iso8608Class::C, 25.0, Correlation::Uncorrelated);
    let opts = SimulationOptions {
        duration: 300.0,
        seed: 40,
        ..SimulationOptions::default()
    };
    let runs = 12;
    let study = ridehold_response::simulate_runs(&car, &ex, &opts, runs).unwrap();
    let one = simulate(&car, &ex, &opts).unwrap();
    for (name, spread, batch) in [
        ("J1", study.standard_error.j1, one.standard_error.j1),
        ("J2", study.standard_error.j2, one.standard_error.j2),
    ] {
        let spread = spread * (runs as f64).sqrt();
        assert!(
            spread / batch > 1.0 / 1.6 && spread / batch < 1.6,
            "{name}: spread of the drives {spread}, batch standard error {batch}"
        );
    }
    assert!(
        (study.simulated.j1 - study.covariance.j1).abs()
            < 4.0 * study.standard_error.j1 + 5e-3 * study.covariance.j1
    );
    assert!(matches!(
        ridehold_response::simulate_runs(&car, &ex, &opts, 1),
        Err(ridehold_response::ResponseError::BadRuns { value: 1 })
    ));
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

/// Coherent left and right tracks synthesised as one coherent stream of the lines: the
/// simulation against the spectral route's cross-spectra, for the isotropic surface (equal half
/// tracks, and unequal ones whose warp only the coherence makes stationary) and the rational
/// coherence.
#[test]
fn full_car_on_coherent_tracks_simulation_matches_the_spectral_route() {
    use ridehold_road::Coherence;
    let mut unequal = *ridehold_vehicle::FullCar::example().parameters();
    unequal.rear.half_track = 0.70;
    let cars = [
        (ridehold_vehicle::FullCar::example(), Coherence::Isotropic),
        (
            ridehold_vehicle::FullCar::new(unequal).unwrap(),
            Coherence::Isotropic,
        ),
        (
            ridehold_vehicle::FullCar::example(),
            Coherence::rational(0.05).unwrap(),
        ),
    ];
    for (k, (car, coherence)) in cars.into_iter().enumerate() {
        let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed).with_coherence(coherence);
        check_excitation(&car, &ex, 21 + k as u64);
    }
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
/// states) and the spectral route (waviness 3), within the same standard errors; and the full
/// car with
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

/// A measured profile, here a streamed class B road written out at 5 cm as a profilometer
/// would: 30 km driven by the delayed pitch car at 25 m/s agrees with the delayed covariance
/// within four standard errors plus 1 % (the profile's band ends at its Nyquist frequency,
/// 250 Hz, 25 times the wheel hop rather than 40). The rear wheel reads the front's heights a
/// wheelbase later: the in-phase covariance, 24 % higher in J1, is far outside. A one-track
/// profile for the full car is refused.
#[test]
fn a_measured_profile_is_driven_with_the_wheelbase_delay() {
    let car = pitch_table_5_2();
    let ex = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    let dx = 0.05;
    let heights: Vec<f64> =
        ridehold_road::RoadStream::new(ex.road(), RoadShape::white(), dx, (0.004, 10.0), 3)
            .unwrap()
            .take((30_000.0 / dx) as usize)
            .collect();
    let opts = SimulationOptions::default();
    let s =
        ridehold_response::simulate_profile(&car, &ex, std::slice::from_ref(&heights), dx, &opts)
            .unwrap();
    let (m, e, c) = (&s.simulated, &s.standard_error, &s.covariance);
    for (name, sim, se, cov) in [("J1", m.j1, e.j1, c.j1), ("J2", m.j2, e.j2, c.j2)] {
        assert!(
            (sim - cov).abs() < 4.0 * se + 1e-2 * cov,
            "{name}: simulated {sim} +- {se}, covariance {cov}"
        );
    }
    let in_phase =
        ridehold_response::evaluate(&car, &class(Iso8608Class::B, 25.0, Correlation::InPhase))
            .unwrap();
    assert!(
        (m.j1 - in_phase.j1).abs() > 10.0 * e.j1,
        "{} against in phase {}",
        m.j1,
        in_phase.j1
    );
    assert!(
        s.steps as f64 * s.dt > 1150.0,
        "{} s",
        s.steps as f64 * s.dt
    );
    let full = ridehold_vehicle::FullCar::example();
    assert!(matches!(
        ridehold_response::simulate_profile(&full, &ex, std::slice::from_ref(&heights), dx, &opts),
        Err(ridehold_response::ResponseError::ProfileTracks {
            needed: 2,
            given: 1,
            ..
        })
    ));
}
