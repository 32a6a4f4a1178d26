//! `output_spectra`: each PSD's integral over frequency is the covariance route's variance,
//! unweighted and ISO 2631-1 weighted, on white and cut-off roads.

mod common;

use common::*;
use ridehold_response::{
    evaluate_weighted, log_frequencies, output_spectra, Correlation, RideResponse, RoadExcitation,
    RoadShape,
};
use ridehold_road::Iso8608Class;
use ridehold_vehicle::{FullCar, VehicleModel};

/// The covariance route's RMS value of a spectrum's output.
fn rms_of(r: &RideResponse, name: &str) -> f64 {
    let iso = r.iso2631.as_ref().unwrap();
    match name {
        "vertical_acceleration" => r.vertical_acceleration_rms,
        "fore_aft_acceleration" => r.fore_aft_acceleration_rms,
        "lateral_acceleration" => r.lateral_acceleration_rms,
        "vertical_acceleration_weighted" => iso.vertical,
        "fore_aft_acceleration_weighted" => iso.fore_aft,
        "lateral_acceleration_weighted" => iso.lateral,
        other => {
            let (quantity, wheel) = other.split_once('.').unwrap();
            let w = r.wheels.iter().find(|w| w.wheel == wheel).unwrap();
            match quantity {
                "tyre_load" => w.tyre_load_rms,
                "suspension_deflection" => w.suspension_deflection_rms,
                _ => panic!("{other}"),
            }
        }
    }
}

/// Simpson's rule on ln f over a grid of 1e-5 to 1e5 Hz: the integral of G(f) f d(ln f), plus
/// the tail beyond f_max, G(f_max) f_max, exact for the f^-2 decay of a tyre load or an
/// acceleration on a white road velocity (a faster decay makes it an overestimate, asserted
/// small), and the part below f_min, G(f_min) f_min, exact for a PSD flat there (the full car's
/// travel, which holds road-height differences) and negligible for one vanishing as f^2.
fn check<V: VehicleModel>(car: &V, ex: &RoadExcitation) {
    let f = log_frequencies(1e-5, 1e5, 100_001).unwrap();
    let r = evaluate_weighted(car, ex).unwrap();
    let h = (f[1] / f[0]).ln();
    for s in output_spectra(car, ex, &f).unwrap() {
        let g: Vec<f64> = s.psd.iter().zip(&f).map(|(p, f)| p * f).collect();
        let n = g.len() - 1;
        let mut sum = g[0] + g[n];
        for (k, v) in g.iter().enumerate().take(n).skip(1) {
            sum += if k % 2 == 1 { 4.0 } else { 2.0 } * v;
        }
        let variance = sum * h / 3.0 + g[n] + g[0];
        let expected = rms_of(&r, &s.name).powi(2);
        if expected < 1e-20 * r.j1 * r.j1 {
            continue; // an axis the model does not excite (lateral on a pitch car)
        }
        assert!(
            g[n] + g[0] < 1e-4 * expected,
            "{}: tails {}",
            s.name,
            (g[n] + g[0]) / expected
        );
        assert!(
            (variance / expected - 1.0).abs() < 1e-6,
            "{} {}: {variance} vs {expected}",
            car.model_name(),
            s.name
        );
        // the cumulative RMS ends at the grid's RMS (trapezoids, to the grid's resolution)
        let last = *s.cumulative_rms.last().unwrap();
        assert!((last * last / variance - 1.0).abs() < 1e-4, "{}", s.name);
    }
}

#[test]
fn each_psd_integrates_to_the_covariance_variance() {
    let road = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    check(&pitch_table_5_2(), &road);
    check(
        &pitch_table_5_2(),
        &road.with_shape(RoadShape::new(2.0, 0.011).unwrap()),
    );
    check(&FullCar::example(), &road);
    check(
        &qcm(16e3, 1200.0),
        &class(Iso8608Class::C, 20.0, Correlation::Uncorrelated),
    );
}

#[test]
fn a_bad_grid_is_refused() {
    assert!(log_frequencies(1.0, 1.0, 10).is_err());
    assert!(log_frequencies(0.0, 1.0, 10).is_err());
    assert!(log_frequencies(0.1, 10.0, 1).is_err());
    let road = class(Iso8608Class::B, 25.0, Correlation::Delayed);
    assert!(output_spectra(&pitch_table_5_2(), &road, &[2.0, 1.0]).is_err());
}
