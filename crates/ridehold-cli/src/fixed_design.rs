//! `ridehold eval | params`: a fixed design's response (at one speed or over speeds) and the
//! vehicle's parameters.

use anyhow::Context;
use ridehold_response::{evaluate, RideResponse};
use ridehold_vehicle::VehicleModel;
use serde_json::json;

use crate::output::{self, fixed};
use crate::{overrides, ranges, EvalArgs, ParamsArgs};
use ridehold_cli::report::{correlation_name, delay, eval_json, iso2631_or_refusal};
use ridehold_cli::scenario::{self, load, Overrides, Scenario};

/// `ridehold params FILE`.
pub(crate) fn params(args: ParamsArgs) -> Result<String, String> {
    let s = load(&args.file, &Overrides::default())?;
    let v = &s.vehicle;
    let rows: Vec<(&str, f64, &str, bool)> = v
        .parameter_names()
        .iter()
        .map(|n| {
            let value = v.parameter(n).map_err(|e| e.to_string())?;
            Ok((
                *n,
                value,
                ridehold_vehicle::parameter_unit(n),
                v.design_parameters().contains(n),
            ))
        })
        .collect::<Result<_, String>>()?;
    if args.json {
        let list: Vec<serde_json::Value> = rows
            .iter()
            .map(|(n, value, unit, design)| json!({"name": n, "value": value, "unit": unit, "design": design}))
            .collect();
        return scenario::to_json(&json!({"model": v.model_name(), "parameters": list}));
    }
    let mut out = format!(
        "{} parameters (* = design parameter: --vary, --x/--y, --min/--max)\n",
        v.model_name()
    );
    for (n, value, unit, design) in rows {
        out += &format!(
            "  {} {n:<32} {:>14} {unit}\n",
            if design { "*" } else { " " },
            output::short(value)
        );
    }
    out.pop();
    Ok(out)
}

/// `ridehold eval FILE --speeds START:STOP:STEP`: the fixed design over speeds.
fn eval_speeds(args: &EvalArgs, text: &str) -> Result<String, String> {
    let scenario = load(&args.file, &overrides(&args.road))?;
    let speeds = ranges::stepped_range("--speeds", text)?;
    let mut rows = Vec::with_capacity(speeds.len());
    for &v in &speeds {
        let ex = scenario
            .excitation_at(v)
            .map_err(|e| format!("--speeds: at {v} m/s: {e}"))?;
        let r = evaluate(&scenario.vehicle, &ex)
            .map_err(|e| scenario::scenario_message(&args.file, &scenario, &e))?;
        let iso = if args.json {
            Some(
                iso2631_or_refusal(&scenario.vehicle, &ex)
                    .map_err(|e| scenario::scenario_message(&args.file, &scenario, &e))?,
            )
        } else {
            None
        };
        rows.push((v, r, iso));
    }
    if args.json {
        let list: Vec<serde_json::Value> = rows
            .iter()
            .map(|(v, r, iso)| {
                let mut one = scenario.clone();
                one.speed = *v;
                eval_json(&one, r, iso.as_ref().expect("computed for --json"))
            })
            .collect();
        return scenario::to_json(&serde_json::Value::Array(list));
    }
    let wheels: Vec<String> = rows[0].1.wheels.iter().map(|w| w.wheel.clone()).collect();
    let mut out = String::new();
    if args.csv {
        out += "speed,j1,j2";
        for w in &wheels {
            out += &format!(",tyre_load.{w},suspension_deflection.{w}");
        }
        out.push('\n');
        for (v, r, _) in &rows {
            out += &format!("{v},{},{}", r.j1, r.j2);
            for w in &r.wheels {
                out += &format!(",{},{}", w.tyre_load_rms, w.suspension_deflection_rms);
            }
            out.push('\n');
        }
    } else {
        out += &format!(
            "{} over speeds: J1 [m/s^2], J2 [N], per wheel tyre load RMS [N] / travel RMS [mm]\n",
            scenario.vehicle.model_name()
        );
        out += &format!("  {:>8} {:>12} {:>12}", "V [m/s]", "J1", "J2");
        for w in &wheels {
            out += &format!(" {:>22}", w);
        }
        out.push('\n');
        for (v, r, _) in &rows {
            out += &format!(
                "  {:>8} {:>12} {:>12}",
                output::short(*v),
                fixed(r.j1, 6),
                fixed(r.j2, 3)
            );
            for w in &r.wheels {
                out += &format!(
                    " {:>22}",
                    format!(
                        "{} / {}",
                        fixed(w.tyre_load_rms, 3),
                        fixed(1e3 * w.suspension_deflection_rms, 3)
                    )
                );
            }
            out.push('\n');
        }
    }
    out.pop();
    Ok(out)
}

pub(crate) fn eval(args: EvalArgs) -> anyhow::Result<String> {
    if let Some(text) = args.speeds.clone() {
        return eval_speeds(&args, &text).map_err(anyhow::Error::msg);
    }
    let scenario = load(&args.file, &overrides(&args.road)).map_err(anyhow::Error::msg)?;
    let ex = scenario.excitation().map_err(anyhow::Error::msg)?;
    // the typed error, or with the likely parameter appended for a numerical refusal
    let refusal = |e: ridehold_response::ResponseError| {
        let hint = scenario::refusal_hint(&scenario, &e);
        if hint.is_empty() {
            anyhow::Error::new(e)
        } else {
            anyhow::anyhow!("{e}{hint}")
        }
    };
    let r = evaluate(&scenario.vehicle, &ex)
        .map_err(refusal)
        .with_context(|| args.file.display().to_string())?;
    let iso = iso2631_or_refusal(&scenario.vehicle, &ex)
        .map_err(refusal)
        .with_context(|| args.file.display().to_string())?;
    Ok(if args.json {
        scenario::to_json(&eval_json(&scenario, &r, &iso)).map_err(anyhow::Error::msg)?
    } else {
        eval_table(&scenario, &r, &iso)
    })
}

fn eval_table(
    s: &Scenario,
    r: &RideResponse,
    iso: &Result<ridehold_response::Iso2631, ridehold_response::ResponseError>,
) -> String {
    let mut road = match s.class {
        Some(c) => format!("ISO 8608 class {c} (Gd(n0) = {:.3e} m^3)", s.road.gd_n0()),
        None => format!("Gd(n0) = {:.3e} m^3", s.road.gd_n0()),
    };
    if !s.shape.is_white() {
        road += &format!(
            ", waviness {}, cut-off {} cycle/m",
            crate::output::short(s.shape.waviness()),
            crate::output::short(s.shape.cutoff())
        );
    }
    let mut out = format!(
        "{} on {road} at {} m/s, {} inputs{}\n",
        s.vehicle.model_name(),
        crate::output::short(s.speed),
        correlation_name(s.correlation),
        delay(s)
            .map(|t| format!(" (t_d = {} s)", fixed(t, 4)))
            .unwrap_or_default()
    );
    out += &format!("  J1 comfort index        {:>12} m/s^2\n", fixed(r.j1, 6));
    out += &format!(
        "     vertical at head     {:>12} m/s^2\n",
        fixed(r.vertical_acceleration_rms, 6)
    );
    out += &format!(
        "     angular at head      {:>12} m/s^2\n",
        fixed(r.angular_acceleration_rms, 6)
    );
    if r.fore_aft_acceleration_rms > 0.0 && r.lateral_acceleration_rms > 0.0 {
        // both rotations: the angular part's two axes
        out += &format!(
            "       fore-aft (pitch)   {:>12} m/s^2\n",
            fixed(r.fore_aft_acceleration_rms, 6)
        );
        out += &format!(
            "       lateral (roll)     {:>12} m/s^2\n",
            fixed(r.lateral_acceleration_rms, 6)
        );
    }
    match iso {
        Ok(iso) => {
            out += &format!(
                "  ISO 2631-1 weighted     {:>12} m/s^2 ({})\n",
                fixed(iso.total, 6),
                iso.comfort
            );
            out += &format!(
                "     vertical (Wk)        {:>12} m/s^2\n",
                fixed(iso.vertical, 6)
            );
            out += &format!(
                "     fore-aft (Wd)        {:>12} m/s^2\n",
                fixed(iso.fore_aft, 6)
            );
            out += &format!(
                "     lateral (Wd)         {:>12} m/s^2\n",
                fixed(iso.lateral, 6)
            );
        }
        Err(e) => out += &format!("  ISO 2631-1 weighted     not certified: {e}\n"),
    }
    out += &format!("  J2 road-holding index   {:>12} N\n", fixed(r.j2, 3));
    out += "  wheel      tyre load RMS [N]   suspension deflection RMS [mm]\n";
    for w in &r.wheels {
        out += &format!(
            "  {:<11} {:>16} {:>32}\n",
            w.wheel,
            fixed(w.tyre_load_rms, 3),
            fixed(1e3 * w.suspension_deflection_rms, 3)
        );
    }
    out.pop();
    out
}
