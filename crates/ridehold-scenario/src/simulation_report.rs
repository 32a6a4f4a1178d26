//! The report of `ridehold simulate`: each simulated value with its standard error beside the
//! covariance, its standard score, and whether the two agree.

use ridehold_response::SimulationSummary;
use ridehold_vehicle::VehicleModel;
use serde_json::{json, Value};

use crate::report::relative_error;
use crate::vehicle_file::Scenario;

/// How many standard errors the simulated value `sim` lies from the covariance value `cov`,
/// $z = (\bar y - y)/s$: `None` without a standard error (an output the road does not excite).
pub fn standard_score(sim: f64, standard_error: f64, cov: f64) -> Option<f64> {
    (standard_error > 0.0).then(|| (sim - cov) / standard_error)
}

/// The agreement the simulation report checks: every value within three standard errors.
pub const AGREEMENT_SIGMAS: f64 = 3.0;

/// A simulated value with its standard error beside its covariance value.
fn simulated_value(sim: f64, standard_error: f64, cov: f64) -> Value {
    json!({
        "simulated": sim,
        "standard_error": standard_error,
        "covariance": cov,
        "relative_error": relative_error(sim, cov),
        "standard_score": standard_score(sim, standard_error, cov),
    })
}

/// Every simulated value of `sim` as (name, simulated, standard error, covariance): the
/// indices, the head accelerations, each wheel's, and the weighted values where certified.
pub fn simulated_values(sim: &SimulationSummary) -> Vec<(String, f64, f64, f64)> {
    let (m, e, c) = (&sim.simulated, &sim.standard_error, &sim.covariance);
    let mut rows = vec![
        ("j1".to_string(), m.j1, e.j1, c.j1),
        ("j2".to_string(), m.j2, e.j2, c.j2),
        (
            "vertical_acceleration".to_string(),
            m.vertical_acceleration_rms,
            e.vertical_acceleration_rms,
            c.vertical_acceleration_rms,
        ),
        (
            "angular_acceleration".to_string(),
            m.angular_acceleration_rms,
            e.angular_acceleration_rms,
            c.angular_acceleration_rms,
        ),
    ];
    for ((wm, we), wc) in m.wheels.iter().zip(&e.wheels).zip(&c.wheels) {
        rows.push((
            format!("tyre_load.{}", wc.wheel),
            wm.tyre_load_rms,
            we.tyre_load_rms,
            wc.tyre_load_rms,
        ));
        rows.push((
            format!("suspension_deflection.{}", wc.wheel),
            wm.suspension_deflection_rms,
            we.suspension_deflection_rms,
            wc.suspension_deflection_rms,
        ));
    }
    if let Some(wc) = &sim.iso2631_covariance {
        let (wm, we) = (&sim.iso2631_simulated, &sim.iso2631_standard_error);
        rows.extend([
            (
                "iso2631.vertical".to_string(),
                wm.vertical,
                we.vertical,
                wc.vertical,
            ),
            (
                "iso2631.fore_aft".to_string(),
                wm.fore_aft,
                we.fore_aft,
                wc.fore_aft,
            ),
            (
                "iso2631.lateral".to_string(),
                wm.lateral,
                we.lateral,
                wc.lateral,
            ),
            ("iso2631.total".to_string(), wm.total, we.total, wc.total),
        ]);
    }
    rows
}

/// Whether every value of `sim` lies within [`AGREEMENT_SIGMAS`] standard errors plus the
/// band's allowance ([`ridehold_response::BAND_ALLOWANCE`] of the value) of its covariance
/// value, and the largest $|z|$.
pub fn agreement(sim: &SimulationSummary) -> (bool, f64) {
    let values = simulated_values(sim);
    let within = values.iter().all(|(_, m, e, c)| {
        (m - c).abs() <= AGREEMENT_SIGMAS * e + ridehold_response::BAND_ALLOWANCE * c.abs()
    });
    let largest = values
        .iter()
        .filter_map(|(_, m, e, c)| standard_score(*m, *e, *c))
        .fold(0.0, |a: f64, z| a.max(z.abs()));
    (within, largest)
}

/// `ridehold simulate --json`: each value with its standard error beside the covariance, the
/// band, the step, and whether every covariance value lies within three standard errors plus
/// the band's allowance (`"agrees"`).
pub fn simulation_json(s: &Scenario, sim: &SimulationSummary, duration: f64, seed: u64) -> Value {
    let (m, e, c) = (&sim.simulated, &sim.standard_error, &sim.covariance);
    let wheels: Vec<_> = m
        .wheels
        .iter()
        .zip(&e.wheels)
        .zip(&c.wheels)
        .map(|((wm, we), wc)| {
            json!({
                "wheel": wc.wheel,
                "tyre_load": simulated_value(wm.tyre_load_rms, we.tyre_load_rms, wc.tyre_load_rms),
                "suspension_deflection": simulated_value(wm.suspension_deflection_rms, we.suspension_deflection_rms, wc.suspension_deflection_rms),
            })
        })
        .collect();
    let (within, largest) = agreement(sim);
    json!({
        "model": s.vehicle.model_name(),
        "j1": simulated_value(m.j1, e.j1, c.j1),
        "j2": simulated_value(m.j2, e.j2, c.j2),
        "vertical_acceleration": simulated_value(m.vertical_acceleration_rms, e.vertical_acceleration_rms, c.vertical_acceleration_rms),
        "angular_acceleration": simulated_value(m.angular_acceleration_rms, e.angular_acceleration_rms, c.angular_acceleration_rms),
        "wheels": wheels,
        "iso2631": sim.iso2631_covariance.as_ref().map(|c| {
            let (w, we) = (&sim.iso2631_simulated, &sim.iso2631_standard_error);
            json!({
                "vertical": simulated_value(w.vertical, we.vertical, c.vertical),
                "fore_aft": simulated_value(w.fore_aft, we.fore_aft, c.fore_aft),
                "lateral": simulated_value(w.lateral, we.lateral, c.lateral),
                "total": simulated_value(w.total, we.total, c.total),
            })
        }),
        "agrees": within,
        "largest_standard_score": largest,
        "band": {"n_min": sim.band.0, "n_max": sim.band.1, "f_min": sim.band.0 * s.speed, "f_max": sim.band.1 * s.speed, "warning": sim.band_warning},
        "dt": sim.dt,
        "steps": sim.steps,
        "duration": duration,
        "runs": sim.runs,
        "standard_errors": if sim.runs > 1 { "spread of the runs" } else { "batch means" },
        "seed": seed,
    })
}
