//! `ridehold road` and `ridehold simulate`.

use std::fmt::Write as _;

use ridehold_response::{simulate, SimulationOptions};
use ridehold_road::{synthesize, Iso8608Class, Road, RoadError, ISO_BAND};
use ridehold_vehicle::VehicleModel;
use serde_json::json;

use crate::scenario::load;
use crate::{overrides, RoadProfileArgs, SimulateArgs};

fn road_error(e: RoadError) -> String {
    match e {
        RoadError::NotPositive { field, value } => {
            let flag = match field {
                "gd_n0" => "--gd-n0",
                "n_min" => "--n-min",
                "n_max" => "--n-max",
                "dx" => "--dx",
                "length" => "--length",
                other => other,
            };
            format!("{flag}: must be a positive finite number, got {value}")
        }
        RoadError::UnknownClass { name } => {
            format!("--class: unknown ISO 8608 class {name:?}: expected one of A-H")
        }
        RoadError::EmptyBand { low, high } => format!(
            "--n-min/--n-max: the band [{low}, {high}] cycle/m holds no frequency of the grid"
        ),
        other => other.to_string(),
    }
}

pub fn road_cmd(a: RoadProfileArgs) -> Result<String, String> {
    let road = match (&a.class, a.gd_n0) {
        (Some(c), _) => Road::from_class(c.parse::<Iso8608Class>().map_err(road_error)?),
        (None, Some(g)) => Road::from_gd_n0(g).map_err(road_error)?,
        (None, None) => return Err("--class or --gd-n0 is required".into()),
    };
    if !(1..=2).contains(&a.tracks) {
        return Err(format!("--tracks: 1 or 2, got {}", a.tracks));
    }
    if !(a.length.is_finite() && a.length > 0.0) {
        return Err(format!(
            "--length: must be a positive finite number, got {}",
            a.length
        ));
    }
    if !(a.dx.is_finite() && a.dx > 0.0) || a.dx >= a.length {
        return Err(format!(
            "--dx: must be positive and below the length, got {}",
            a.dx
        ));
    }
    let band = (
        a.n_min.unwrap_or(ISO_BAND.0),
        a.n_max.unwrap_or(ISO_BAND.1.min(0.5 / a.dx)),
    );
    let profiles: Vec<_> = (0..a.tracks)
        .map(|t| synthesize(&road, a.length, a.dx, band, a.seed.wrapping_add(t as u64)))
        .collect::<Result<_, _>>()
        .map_err(road_error)?;
    let count = (a.length / a.dx + 1e-9).floor() as usize + 1;
    let mut out = String::with_capacity(count * 40);
    out += if a.tracks == 2 { "x,r1,r2\n" } else { "x,r\n" };
    for j in 0..count.min(profiles[0].heights.len()) {
        let _ = write!(out, "{}", j as f64 * a.dx);
        for p in &profiles {
            let _ = write!(out, ",{:.9e}", p.heights[j]);
        }
        out.push('\n');
    }
    out.pop();
    Ok(out)
}

fn triple(sim: f64, cov: f64) -> serde_json::Value {
    json!({"simulated": sim, "covariance": cov, "relative_error": sim / cov - 1.0})
}

pub fn simulate_cmd(a: SimulateArgs) -> Result<String, String> {
    let s = load(&a.file, &overrides(&a.road))?;
    let ex = s.excitation()?;
    let opts = SimulationOptions {
        duration: a.duration,
        seed: a.seed,
        band: a.n_min.zip(a.n_max),
        history_every: if a.histories.is_some() { 10 } else { 0 },
        ..SimulationOptions::default()
    };
    let sim = simulate(&s.vehicle, &ex, &opts).map_err(|e| match e {
        ridehold_response::ResponseError::BadSimulation { what } => {
            if what.starts_with("duration") {
                format!("--duration: {what}")
            } else {
                format!("--n-min/--n-max: {what}")
            }
        }
        other => format!("{}: {other}", a.file.display()),
    })?;
    if let Some(path) = &a.histories {
        let mut text = format!("t,{}\n", sim.output_names.join(","));
        for (t, ys) in &sim.histories {
            let _ = write!(text, "{t}");
            for y in ys {
                let _ = write!(text, ",{y:.9e}");
            }
            text.push('\n');
        }
        std::fs::write(path, text)
            .map_err(|e| format!("--histories: cannot write {}: {e}", path.display()))?;
    }
    let (m, c) = (&sim.simulated, &sim.covariance);
    if a.json {
        let wheels: Vec<_> = m
            .wheels
            .iter()
            .zip(&c.wheels)
            .map(|(ws, wc)| {
                json!({
                    "wheel": wc.wheel,
                    "tyre_load": triple(ws.tyre_load_rms, wc.tyre_load_rms),
                    "suspension_deflection": triple(ws.suspension_deflection_rms, wc.suspension_deflection_rms),
                })
            })
            .collect();
        return Ok(serde_json::to_string_pretty(&json!({
            "model": s.vehicle.model_name(),
            "j1": triple(m.j1, c.j1),
            "j2": triple(m.j2, c.j2),
            "vertical_acceleration": triple(m.vertical_acceleration_rms, c.vertical_acceleration_rms),
            "angular_acceleration": triple(m.angular_acceleration_rms, c.angular_acceleration_rms),
            "wheels": wheels,
            "band": {"n_min": sim.band.0, "n_max": sim.band.1, "f_min": sim.band.0 * s.speed, "f_max": sim.band.1 * s.speed},
            "dt": sim.dt,
            "steps": sim.steps,
            "duration": a.duration,
            "seed": a.seed,
        }))
        .expect("plain JSON"));
    }
    let mut out = format!(
        "{} simulated for {} s at {} m/s (band {:.4}-{:.2} cycle/m = {:.3}-{:.1} Hz, dt = {:.3e} s, seed {})\n",
        s.vehicle.model_name(),
        a.duration,
        s.speed,
        sim.band.0,
        sim.band.1,
        sim.band.0 * s.speed,
        sim.band.1 * s.speed,
        sim.dt,
        a.seed
    );
    out += "                      simulated     covariance    difference\n";
    let mut row = |name: &str, x: f64, y: f64| {
        out += &format!(
            "  {name:<18} {x:>12.6} {y:>14.6} {:>+12.3} %\n",
            100.0 * (x / y - 1.0)
        );
    };
    row("J1 [m/s^2]", m.j1, c.j1);
    row("J2 [N]", m.j2, c.j2);
    for (ws, wc) in m.wheels.iter().zip(&c.wheels) {
        row(
            &format!("tyre load {} [N]", wc.wheel),
            ws.tyre_load_rms,
            wc.tyre_load_rms,
        );
    }
    out.pop();
    Ok(out)
}
