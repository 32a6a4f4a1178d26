//! `ridehold eval | params`: a fixed design's response (at one speed or over speeds) and the
//! vehicle's parameters.

use anyhow::Context;
use ridehold_response::{CrossCheck, Iso2631, ResponseError, RideResponse};
use ridehold_vehicle::VehicleModel;
use serde_json::json;

use crate::output::{self, fixed};
use crate::{overrides, ranges, EvalArgs, ParamsArgs};
use ridehold_scenario::report::{correlation_name, delay, eval_json, weighted_response};
use ridehold_scenario::vehicle_file::{self, load, Overrides, Scenario};
use ridehold_scenario::{cases_report, tolerances};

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
        return vehicle_file::to_json(&json!({"model": v.model_name(), "parameters": list}));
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

/// `ridehold modes FILE`.
pub(crate) fn modes(args: ParamsArgs) -> Result<String, String> {
    let s = load(&args.file, &Overrides::default())?;
    let report = ridehold_scenario::modes_report::ModesReport::new(&s.vehicle)
        .map_err(|e| vehicle_file::response_message(&args.file, &s.vehicle, &e))?;
    if args.json {
        vehicle_file::to_json(&report.json())
    } else {
        Ok(report.text())
    }
}

/// One row of `eval` over classes or speeds: the load case (`""` for the file's own design), the
/// scenario at that class and speed, its response and its ISO 2631-1 values or their refusal.
type Row = (
    String,
    Scenario,
    RideResponse,
    Result<Iso2631, ResponseError>,
);

/// `ridehold eval FILE --speeds START:STOP:STEP` or `--road B,C,...`: the fixed design at every
/// class of the list and every speed of the range.
fn eval_rows(args: &EvalArgs) -> Result<String, String> {
    let classes: Vec<Option<String>> = match &args.road.road {
        Some(list) if list.contains(',') => list
            .split(',')
            .map(|c| Some(c.trim().to_string()))
            .collect(),
        other => vec![other.clone()],
    };
    let listed = classes.len() > 1;
    let mut rows: Vec<Row> = Vec::new();
    for class in classes {
        let mut o = overrides(&args.road);
        o.class = class;
        let file = load(&args.file, &o)?;
        // the file's design, then each load case (its own road unless the command line names one)
        let mut scenarios = vec![(String::new(), file.clone())];
        scenarios.extend(
            file.cases
                .iter()
                .map(|c| (c.name.clone(), c.scenario.clone())),
        );
        for (case, scenario) in scenarios {
            let speeds = match &args.speeds {
                Some(text) => ranges::stepped_range("--speeds", text)?,
                None => vec![scenario.speed],
            };
            for v in speeds {
                let at = if case.is_empty() {
                    String::new()
                } else {
                    format!("case {case}: ")
                };
                let ex = scenario
                    .excitation_at(v)
                    .map_err(|e| format!("--speeds: {at}at {v} m/s: {e}"))?;
                let (r, iso) = weighted_response(&scenario.vehicle, &ex).map_err(|e| {
                    format!(
                        "{at}{}",
                        vehicle_file::scenario_message(&args.file, &scenario, &e)
                    )
                })?;
                let mut one = scenario.clone();
                one.speed = v;
                rows.push((case.clone(), one, r, iso));
            }
        }
    }
    let cased = rows.iter().any(|r| !r.0.is_empty());
    if args.json {
        let list: Vec<serde_json::Value> = rows
            .iter()
            .map(|(case, s, r, iso)| {
                let mut v = eval_json(s, r, iso);
                if cased {
                    v["case"] = serde_json::json!(case);
                }
                v
            })
            .collect();
        return vehicle_file::to_json(&serde_json::Value::Array(list));
    }
    let mut out = if args.csv {
        rows_csv(&rows, listed, cased)
    } else {
        rows_table(&rows, listed, cased)
    };
    out.pop();
    Ok(out)
}

/// The road class of a row, for the class column.
fn class_of(s: &Scenario) -> String {
    s.class.map(|c| c.to_string()).unwrap_or_default()
}

/// `eval --csv` over classes or speeds: an ISO 2631-1 total that cannot be certified is an
/// empty field; with load cases the first column names the case (empty for the file's design).
fn rows_csv(rows: &[Row], listed: bool, cased: bool) -> String {
    let mut out = if cased { "case," } else { "" }.to_string();
    out += if listed { "class," } else { "" };
    out += "speed,j1,j2,iso2631_total";
    for w in &rows[0].2.wheels {
        out += &format!(",tyre_load.{0},suspension_deflection.{0}", w.wheel);
    }
    out.push('\n');
    for (case, s, r, iso) in rows {
        if cased {
            out += &format!("{case},");
        }
        if listed {
            out += &format!("{},", class_of(s));
        }
        let total = iso
            .as_ref()
            .map(|i| i.total.to_string())
            .unwrap_or_default();
        out += &format!("{},{},{},{total}", s.speed, r.j1, r.j2);
        for w in &r.wheels {
            out += &format!(",{},{}", w.tyre_load_rms, w.suspension_deflection_rms);
        }
        out.push('\n');
    }
    out
}

/// The text table of `eval` over classes or speeds.
fn rows_table(rows: &[Row], listed: bool, cased: bool) -> String {
    let over = if listed {
        "classes and speeds"
    } else {
        "speeds"
    };
    let mut out = format!(
        "{} over {over}: J1 [m/s^2], ISO 2631-1 total [m/s^2], J2 [N], per wheel tyre load RMS [N] / travel RMS [mm]\n ",
        rows[0].1.vehicle.model_name()
    );
    let width = rows.iter().map(|r| r.0.len()).max().unwrap_or(0).max(4);
    if cased {
        out += &format!(" {:<width$}", "case");
    }
    if listed {
        out += &format!(" {:>5}", "class");
    }
    out += &format!(
        " {:>8} {:>12} {:>12} {:>12}",
        "V [m/s]", "J1", "ISO 2631-1", "J2"
    );
    for w in &rows[0].2.wheels {
        out += &format!(" {:>22}", w.wheel);
    }
    out.push('\n');
    for (case, s, r, iso) in rows {
        let total = match iso {
            Ok(i) => fixed(i.total, 6),
            Err(_) => "refused".to_string(),
        };
        out.push(' ');
        if cased {
            let label = if case.is_empty() {
                "file"
            } else {
                case.as_str()
            };
            out += &format!(" {label:<width$}");
        }
        if listed {
            out += &format!(" {:>5}", class_of(s));
        }
        out += &format!(
            " {:>8} {:>12} {:>12} {:>12}",
            output::short(s.speed),
            fixed(r.j1, 6),
            total,
            fixed(r.j2, 3)
        );
        for w in &r.wheels {
            let pair = format!(
                "{} / {}",
                fixed(w.tyre_load_rms, 3),
                fixed(1e3 * w.suspension_deflection_rms, 3)
            );
            out += &format!(" {pair:>22}");
        }
        out.push('\n');
    }
    out
}

pub(crate) fn eval(args: EvalArgs) -> anyhow::Result<String> {
    let listed = args.road.road.as_ref().is_some_and(|r| r.contains(','));
    if args.speeds.is_some() || listed {
        if args.verify || args.sensitivity || args.tolerance {
            let flag = if args.verify {
                "--verify"
            } else if args.sensitivity {
                "--sensitivity"
            } else {
                "--tolerance"
            };
            anyhow::bail!(
                "{flag}: takes one speed and one class, not --speeds or a list of classes"
            );
        }
        return eval_rows(&args).map_err(anyhow::Error::msg);
    }
    if args.csv {
        anyhow::bail!("--csv: needs --speeds or a list of classes (--road B,C)");
    }
    let scenario = load(&args.file, &overrides(&args.road)).map_err(anyhow::Error::msg)?;
    let ex = scenario.excitation().map_err(anyhow::Error::msg)?;
    // the typed error, or with the likely parameter appended for a numerical refusal
    let refusal = |e: ridehold_response::ResponseError| {
        let hint = vehicle_file::refusal_hint(&scenario, &e);
        if hint.is_empty() {
            anyhow::Error::new(e)
        } else {
            anyhow::anyhow!("{e}{hint}")
        }
    };
    let (r, iso) = weighted_response(&scenario.vehicle, &ex)
        .map_err(refusal)
        .with_context(|| args.file.display().to_string())?;
    let checked = if args.verify {
        Some(verify(&scenario, &ex, &r, &iso).with_context(|| args.file.display().to_string())?)
    } else {
        None
    };
    let elasticities = if args.sensitivity {
        Some(
            ridehold_response::sensitivities(&scenario.vehicle, &ex)
                .map_err(refusal)
                .with_context(|| format!("{}: --sensitivity", args.file.display()))?,
        )
    } else {
        None
    };
    let tolerance = if args.tolerance {
        Some(tolerance_study(&args, &scenario, &ex)?)
    } else {
        None
    };
    let cases = cases_report::respond(&args.file, &scenario.cases).map_err(anyhow::Error::msg)?;
    Ok(if args.json {
        let mut v = eval_json(&scenario, &r, &iso);
        if let Some(t) = &tolerance {
            v["tolerance"] = tolerances::tolerance_json(t);
        }
        if !cases.is_empty() {
            v["cases"] = cases_report::cases_json(&cases);
            v["duty_cycle"] = cases_report::DutyCycle::new(&cases).json();
        }
        if let Some(c) = &checked {
            v["verify"] = ridehold_scenario::report::cross_check_json(c);
        }
        if let Some(s) = &elasticities {
            v["sensitivity"] = ridehold_scenario::report::sensitivity_json(s);
        }
        vehicle_file::to_json(&v).map_err(anyhow::Error::msg)?
    } else {
        let mut text = eval_table(&scenario, &r, &iso);
        if let Some(c) = &checked {
            text += &format!("\n{}", verify_line(c));
        }
        if let Some(s) = &elasticities {
            text += &format!("\n{}", ridehold_scenario::report::sensitivity_table(s));
        }
        if let Some(t) = &tolerance {
            text += &format!("\n{}", tolerances::tolerance_text(t));
        }
        if !cases.is_empty() {
            text += &cases_text(&cases);
        }
        text
    })
}

/// `eval --tolerance`: the study of the file's `[tolerance]` table.
fn tolerance_study(
    args: &EvalArgs,
    s: &Scenario,
    ex: &ridehold_response::RoadExcitation,
) -> anyhow::Result<ridehold_optim::ToleranceStudy> {
    if s.tolerances.is_empty() {
        anyhow::bail!(
            "--tolerance: the file has no [tolerance] table (relative spreads such as \"front.damping\" = 0.1)"
        );
    }
    let constraints = args
        .constraint
        .iter()
        .map(|t| ridehold_scenario::report::constraint(&s.vehicle, t))
        .collect::<Result<Vec<_>, _>>()
        .map_err(anyhow::Error::msg)?;
    let options = ridehold_optim::ToleranceOptions {
        samples: args.samples,
        seed: args.seed,
        constraints,
        interrupt: None,
    };
    ridehold_optim::tolerance_study(&s.vehicle, ex, &s.tolerances, &options).map_err(|e| {
        let file = args.file.display();
        match e {
            ridehold_optim::OptimError::BadTolerance { name, reason } if name == "samples" => {
                anyhow::anyhow!("--samples: {reason}")
            }
            e @ ridehold_optim::OptimError::NotADesignParameter { .. } => {
                anyhow::anyhow!(
                    "{file}: tolerance: {}",
                    ridehold_scenario::report::optim_message(e)
                )
            }
            e => anyhow::anyhow!(
                "{file}: --tolerance: {}",
                ridehold_scenario::report::optim_message(e)
            ),
        }
    })
}

/// The load cases of `eval`: each case's table under its name, then the duty cycle.
fn cases_text(cases: &[cases_report::CaseResponse<'_>]) -> String {
    let total: f64 = cases.iter().map(|c| c.case.weight).sum();
    let mut out = String::new();
    for c in cases {
        out += &format!(
            "\n\ncase {} (weight {}, {} % of the duty cycle)\n",
            c.case.name,
            output::short(c.case.weight),
            fixed(100.0 * c.case.weight / total, 1)
        );
        out += &eval_table(&c.case.scenario, &c.response, &c.iso2631);
    }
    let d = cases_report::DutyCycle::new(cases);
    let iso = |v: Option<f64>| v.map_or("refused".to_string(), |x| fixed(x, 6));
    out += &format!(
        "\n\nduty cycle over {} cases       {:>12} {:>12}\n",
        cases.len(),
        "mean",
        "worst"
    );
    out += &format!(
        "  J1 comfort index [m/s^2]   {:>12} {:>12}\n",
        fixed(d.mean_j1, 6),
        fixed(d.worst_j1, 6)
    );
    out += &format!(
        "  ISO 2631-1 total [m/s^2]   {:>12} {:>12}\n",
        iso(d.mean_iso2631),
        iso(d.worst_iso2631)
    );
    out += &format!(
        "  J2 road-holding [N]        {:>12} {:>12}",
        fixed(d.mean_j2, 3),
        fixed(d.worst_j2, 3)
    );
    out
}

/// `eval --verify`: the response checked against the second route, refused beyond its
/// tolerance.
fn verify(
    s: &Scenario,
    ex: &ridehold_response::RoadExcitation,
    r: &RideResponse,
    iso: &Result<Iso2631, ResponseError>,
) -> anyhow::Result<CrossCheck> {
    let mut weighted = r.clone();
    weighted.iso2631 = iso.as_ref().ok().cloned();
    let c = ridehold_response::cross_check(&s.vehicle, ex, &weighted)?;
    match c.worst() {
        Some(w) if !c.passed() => anyhow::bail!(
            "--verify: {} is {} by the engine and {} by {}: they differ by {:.1e} relative, beyond {:.0e}",
            w.quantity,
            w.value,
            w.second,
            c.route,
            w.relative_difference(),
            c.tolerance
        ),
        _ => Ok(c),
    }
}

/// The line `eval --verify` adds to the table.
fn verify_line(c: &CrossCheck) -> String {
    let worst = c
        .worst()
        .map(|w| format!("{:.1e} ({})", w.relative_difference(), w.quantity))
        .unwrap_or_default();
    format!(
        "  verified: {} values against {}; largest relative difference {worst}, tolerance {:.0e}",
        c.checks.len(),
        c.route,
        c.tolerance
    )
}

fn eval_table(
    s: &Scenario,
    r: &RideResponse,
    iso: &Result<ridehold_response::Iso2631, ridehold_response::ResponseError>,
) -> String {
    let road = s.road_description();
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
    out +=
        "  wheel      tyre load RMS [N]   travel RMS [mm]   static load [N]   ratio   lift-off\n";
    for (w, load) in r.wheels.iter().zip(s.vehicle.static_wheel_loads()) {
        out += &format!(
            "  {:<11} {:>16} {:>17} {:>17} {:>7} {:>10}\n",
            w.wheel,
            fixed(w.tyre_load_rms, 3),
            fixed(1e3 * w.suspension_deflection_rms, 3),
            fixed(load, 1),
            fixed(w.tyre_load_rms / load, 4),
            format!("{:.2e}", w.lift_off_probability(load))
        );
    }
    out.pop();
    out
}
