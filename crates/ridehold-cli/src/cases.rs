//! `ridehold optimise --cases mean|worst`: one design for the file's load cases.

use ridehold_optim::{optimise_cases, Aggregate, Options};
use ridehold_scenario::cases_report::{aggregate, cases_optimum_json, optimiser_cases};
use ridehold_scenario::report::{index_name, index_unit};
use ridehold_scenario::vehicle_file::to_json;
use ridehold_scenario::Scenario;
use ridehold_vehicle::VehicleModel;

use crate::design::{optim_message_for, summary_text};
use crate::output::{fixed, short};

/// The multi-case optimum of `s` under `opts`, as JSON or a table.
pub(crate) fn optimise_cases_cmd(
    s: &Scenario,
    name: &str,
    opts: &Options,
    json: bool,
) -> Result<String, String> {
    let how = aggregate(name, s)?;
    let cases = optimiser_cases(s)?;
    let o = optimise_cases(&cases, opts, how).map_err(optim_message_for(&s.vehicle))?;
    if json {
        return to_json(&cases_optimum_json(&o));
    }
    let unit = index_unit(o.index);
    let what = match how {
        Aggregate::Mean => "the weighted mean",
        Aggregate::Worst => "the worst case",
    };
    let mut out = format!(
        "{} optimum of {} over {} load cases ({what}): J = {} {unit}, {} with the file's design ({} iterations, {} evaluations, {})\n",
        index_name(o.index),
        s.vehicle.model_name(),
        o.cases.len(),
        fixed(o.j, 6),
        fixed(o.j_initial, 6),
        o.iterations,
        o.evaluations,
        if o.converged { "converged" } else { "NOT converged" }
    );
    out += "  parameter                  optimum    your file\n";
    for (n, v) in &o.parameters {
        let own = s.vehicle.parameter(n).map_err(|e| e.to_string())?;
        out += &format!("  {n:<24} {v:>10.2} {own:>12.2}\n");
    }
    out += &format!("  case                 weight   J optimum  J your file [{unit}]\n");
    for c in &o.cases {
        out += &format!(
            "  {:<20} {:>6} {:>11} {:>12}\n",
            c.name,
            short(c.weight),
            fixed(c.j, 6),
            fixed(c.j_initial, 6)
        );
    }
    for c in &o.cases {
        out += &format!("  case {}:\n", c.name);
        out += &summary_text("  optimum", &c.design);
        out += "\n";
        out += &summary_text("  your file", &c.initial);
        out += "\n";
        for k in &c.constraints {
            out += &format!(
                "    constraint {} <= {}: {} ({})\n",
                k.name,
                short(k.limit),
                fixed(k.value, 6),
                if k.active { "active" } else { "inactive" }
            );
        }
    }
    if !o.on_bound.is_empty() {
        out += &format!("  on a bound: {}\n", o.on_bound.join(", "));
    }
    if !o.converged {
        out += &format!("  not converged: {}\n", o.termination);
    }
    out.pop();
    Ok(out)
}

/// `ridehold sweep --cases mean|worst`: the multi-case optimum at every speed, each speed kept
/// with its status and reason (as the single-case sweep).
pub(crate) fn sweep_cases_cmd(
    s: &Scenario,
    name: &str,
    opts: &Options,
    speeds: &[f64],
    json: bool,
) -> Result<String, String> {
    use std::fmt::Write;
    let how = aggregate(name, s)?;
    let cases = optimiser_cases(s)?;
    let message = optim_message_for(&s.vehicle);
    let mut rows: Vec<serde_json::Value> = Vec::new();
    let names = opts
        .vary
        .clone()
        .unwrap_or_else(|| ridehold_optim::default_parameters(&s.vehicle, opts.index));
    let js: Vec<String> = s.cases.iter().map(|c| format!("j.{}", c.name)).collect();
    let mut csv = format!(
        "speed,j,{},converged,{},status,reason\n",
        names.join(","),
        js.join(",")
    );
    // a failed speed's empty fields: j, the parameters, converged and each case's j
    let empty = ",".repeat(names.len() + js.len() + 2);
    let mut failed: Vec<f64> = Vec::new();
    ridehold_optim::studies::cases_speed_sweep(&cases, opts, how, speeds, |outcome| {
        let status = outcome.status();
        let speed = outcome.speed;
        match outcome.result {
            Ok(o) => {
                if csv.is_empty() {
                    let names: Vec<&str> = o.parameters.iter().map(|p| p.0.as_str()).collect();
                    let js: Vec<String> = o.cases.iter().map(|c| format!("j.{}", c.name)).collect();
                    csv = format!(
                        "speed,j,{},converged,{},status,reason\n",
                        names.join(","),
                        js.join(",")
                    );
                }
                let values: Vec<String> = o.parameters.iter().map(|p| p.1.to_string()).collect();
                let js: Vec<String> = o.cases.iter().map(|c| c.j.to_string()).collect();
                // writing to a String cannot fail
                let _ = writeln!(
                    csv,
                    "{speed},{},{},{},{},{status},",
                    o.j,
                    values.join(","),
                    o.converged,
                    js.join(",")
                );
                let mut v = cases_optimum_json(&o);
                v["speed"] = serde_json::json!(speed);
                v["status"] = serde_json::json!(status);
                rows.push(v);
            }
            Err(e) => {
                let why = message(e);
                failed.push(speed);
                rows.push(serde_json::json!({"speed": speed, "status": status, "reason": why}));
                let _ = writeln!(
                    csv,
                    "{speed}{empty},{status},{}",
                    why.replace([',', '"', '\n'], ";")
                );
            }
        }
        Ok::<(), ridehold_optim::OptimError>(())
    })
    .map_err(&message)?;
    if failed.len() == speeds.len() {
        return Err(format!(
            "--speeds: no optimum at any speed; at {} m/s: {}",
            speeds[0],
            rows[0]["reason"].as_str().unwrap_or_default()
        ));
    }
    if !failed.is_empty() {
        let list: Vec<String> = failed.iter().map(|v| v.to_string()).collect();
        crate::output::warn(&format!(
            "--speeds: no optimum at {} of {} speeds ({} m/s): see the status and reason of each",
            failed.len(),
            speeds.len(),
            list.join(", ")
        ));
    }
    if json {
        return to_json(&serde_json::Value::Array(rows));
    }
    csv.pop();
    Ok(csv)
}

/// `ridehold pareto --cases mean|worst`: the multi-case front, one row per weight with the
/// aggregated comfort measure and J2, the parameters, each case's J1 and J2, the status and the
/// reason ([`ridehold_scenario::cases_report::cases_front_csv_row`]).
pub(crate) fn pareto_cases_cmd(
    s: &Scenario,
    name: &str,
    opts: &Options,
    points: usize,
    json: bool,
) -> Result<String, String> {
    use ridehold_scenario::cases_report::{
        cases_front_csv_header, cases_front_csv_row, cases_front_point_json,
    };
    let how = aggregate(name, s)?;
    let cases = optimiser_cases(s)?;
    let message = optim_message_for(&s.vehicle);
    let names = opts
        .vary
        .clone()
        .unwrap_or_else(|| ridehold_optim::default_parameters(&s.vehicle, opts.index));
    let case_names: Vec<&str> = s.cases.iter().map(|c| c.name.as_str()).collect();
    let comfort = if opts.index == ridehold_response::Index::ComfortIso2631 {
        "iso2631_total"
    } else {
        "j1"
    };
    let mut csv = vec![cases_front_csv_header(comfort, &names, &case_names)];
    let (mut rows, mut failed) = (Vec::new(), Vec::new());
    ridehold_optim::cases_pareto_front(&cases, opts, how, points, |outcome| {
        let (status, weight) = (outcome.status(), outcome.weight);
        let result = outcome.result.map_err(&message);
        if result.is_err() {
            failed.push(weight.to_string());
        }
        let point = result.as_ref().map_err(String::as_str);
        rows.push(cases_front_point_json(weight, status, point));
        csv.push(cases_front_csv_row(
            weight,
            status,
            point,
            names.len(),
            case_names.len(),
        ));
        Ok::<(), ridehold_optim::OptimError>(())
    })
    .map_err(&message)?;
    if !failed.is_empty() {
        crate::output::warn(&format!(
            "--points: no point at {} of {points} weights (w = {}): see the status and reason of each",
            failed.len(),
            failed.join(", ")
        ));
    }
    if json {
        return to_json(&serde_json::json!({ "aggregate": how, "points": rows }));
    }
    Ok(csv.join("\n"))
}
