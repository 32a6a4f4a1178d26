//! `ridehold optimise | sweep | grid`: argument parsing and printing around `ridehold-optim`.

use indicatif::{ProgressBar, ProgressStyle};
use ridehold_optim::studies::grid_with_progress;
use ridehold_optim::{optimise, Bounds, DesignSummary, OptimError, Options, ParetoPoint};
use ridehold_vehicle::{Vehicle, VehicleModel};

use crate::output::{fixed, short, warn};
use crate::ranges::counted_range;
use crate::{overrides, DesignArgs, GridArgs, OptimiseArgs, ParetoArgs};
use ridehold_scenario::report::{
    constraint, grid_json, index, index_name, optim_message, optimum_json, pareto_json,
};
use ridehold_scenario::vehicle_file::{load, numerical_hint, to_json};

/// A progress bar on stderr; indicatif draws nothing when stderr is not a terminal, and the
/// first draw waits a moment, so quick runs show nothing.
pub(crate) fn progress_bar(len: u64, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    if let Ok(style) =
        ProgressStyle::with_template(&format!("{{bar:40}} {{pos}}/{{len}} {what} ({{elapsed}})"))
    {
        bar.set_style(style);
    }
    bar
}

fn name_value(flag: &str, text: &str) -> Result<(String, f64), String> {
    let (n, v) = text
        .split_once('=')
        .ok_or_else(|| format!("{flag}: expected NAME=VALUE, got {text:?}"))?;
    let v: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("{flag}: {v:?} is not a number (in {text:?})"))?;
    Ok((n.trim().to_string(), v))
}

pub(crate) fn options(d: &DesignArgs, vehicle: &Vehicle) -> Result<Options, String> {
    let mut o = Options::new(index(&d.objective)?);
    o.vary = d.vary.clone();
    o.constraints = d
        .constraint
        .iter()
        .map(|t| constraint(vehicle, t))
        .collect::<Result<_, _>>()?;
    let mut bounds: Vec<(String, Bounds)> = Vec::new();
    for (flag, list, is_min) in [("--min", &d.min, true), ("--max", &d.max, false)] {
        for t in list {
            let (n, v) = name_value(flag, t)?;
            let entry = match bounds.iter_mut().find(|(m, _)| *m == n) {
                Some(e) => e,
                None => {
                    bounds.push((n.clone(), Bounds::default()));
                    bounds.last_mut().expect("just pushed")
                }
            };
            let bound = if is_min {
                &mut entry.1.min
            } else {
                &mut entry.1.max
            };
            if bound.is_some() {
                return Err(format!(
                    "{flag}: {n:?} is given more than once; give each bound once"
                ));
            }
            *bound = Some(v);
        }
    }
    o.bounds = bounds;
    Ok(o)
}

/// [`optim_message`] with the numerical hint for `vehicle` (see `vehicle_file::numerical_hint`).
pub(crate) fn optim_message_for(vehicle: &Vehicle) -> impl Fn(OptimError) -> String + '_ {
    move |e| {
        let hint = match &e {
            OptimError::Response(r) => {
                let h = numerical_hint(vehicle, r);
                if h.is_empty() && r.is_refusal() {
                    "; the parameters of the file are ordinary, so look at the values tried: \
                     --min/--max bounds and the varied parameters (--vary)"
                        .to_string()
                } else {
                    h
                }
            }
            _ => String::new(),
        };
        format!("{}{hint}", optim_message(e))
    }
}

/// `j1,j2` then per wheel the RMS travel [m] and the tyre-load ratio, appended to `out` (a
/// sweep writes thousands of rows).
pub(crate) fn write_summary_csv(out: &mut String, d: &DesignSummary) {
    use std::fmt::Write;
    // writing to a String cannot fail
    let _ = write!(out, "{},{}", d.j1, d.j2);
    for w in &d.wheels {
        let _ = write!(
            out,
            ",{},{}",
            w.suspension_deflection_rms, w.tyre_load_ratio
        );
    }
}

/// The text lines of a summary: both indices and per wheel the travel and the tyre-load ratio.
pub(crate) fn summary_text(label: &str, d: &DesignSummary) -> String {
    let mut out = format!(
        "  {label:<10} J1 = {} m/s^2, J2 = {} N;",
        fixed(d.j1, 6),
        fixed(d.j2, 3)
    );
    let wheels: Vec<String> = d
        .wheels
        .iter()
        .map(|w| {
            format!(
                "{}: travel {} mm, tyre load {} of static",
                w.wheel,
                fixed(1e3 * w.suspension_deflection_rms, 3),
                fixed(w.tyre_load_ratio, 4)
            )
        })
        .collect();
    out += " ";
    out += &wheels.join("; ");
    out
}

pub fn optimise_cmd(a: OptimiseArgs) -> Result<String, String> {
    let s = load(&a.file, &overrides(&a.road))?;
    let ex = s.excitation()?;
    let opts = options(&a.design, &s.vehicle)?;
    if let Some(name) = &a.cases {
        return crate::cases::optimise_cases_cmd(&s, name, &opts, a.json);
    }
    let o = optimise(&s.vehicle, &ex, &opts).map_err(optim_message_for(&s.vehicle))?;
    if a.json {
        return to_json(&optimum_json(&o));
    }
    let unit = ridehold_scenario::report::index_unit(o.index);
    let mut out = format!(
        "{} optimum of {} at {} m/s: J = {} {unit} ({} iterations, {} evaluations, {})\n",
        index_name(o.index),
        s.vehicle.model_name(),
        crate::output::short(s.speed),
        fixed(o.j, 6),
        o.iterations,
        o.evaluations,
        if o.converged {
            "converged"
        } else {
            "NOT converged"
        }
    );
    out += "  parameter                  optimum          QCM   optimum/QCM\n";
    for ((n, v), ((_, q), (_, r))) in o
        .parameters
        .iter()
        .zip(o.qcm.parameters.iter().zip(&o.qcm.ratios))
    {
        out += &format!("  {n:<24} {v:>10.2} {q:>12.2} {r:>13.4}\n");
    }
    // the penalty is negative where the QCM values beat a constrained optimum (they need
    // not meet its limits): one sign, never "+-"
    let penalty = 100.0 * o.qcm.penalty;
    out += &format!(
        "  J with the QCM values: {} {unit} ({}{} %)",
        fixed(o.qcm.j, 6),
        if penalty >= 0.0 { "+" } else { "" },
        fixed(penalty, 4)
    );
    if !o.qcm.violated.is_empty() {
        let broken: Vec<String> = o
            .qcm
            .violated
            .iter()
            .map(|(n, v)| format!("{n} = {}", fixed(*v, 6)))
            .collect();
        out += &format!("; the QCM values break the limits: {}", broken.join(", "));
    }
    out += "\n";
    out += &summary_text("optimum", &o.design);
    if let Some(initial) = &o.initial {
        out += "\n";
        out += &summary_text("your file", initial);
    }
    for c in &o.constraints {
        out += &format!(
            "\n  constraint {} <= {}: {} ({})",
            c.name,
            short(c.limit),
            fixed(c.value, 6),
            if c.active { "active" } else { "inactive" }
        );
    }
    if !o.on_bound.is_empty() {
        out += &format!("\n  on a bound: {}", o.on_bound.join(", "));
    }
    if let Some(d) = &o.degenerate {
        out += &format!("\n  {d}");
    }
    if !o.converged {
        out += &format!("\n  not converged: {}", o.termination);
    }
    Ok(out)
}

fn axis(flag: &str, text: &str) -> Result<(String, Vec<f64>), String> {
    let (n, r) = text
        .split_once('=')
        .ok_or_else(|| format!("{flag}: expected NAME=START:STOP:COUNT, got {text:?}"))?;
    let values = counted_range(flag, r)?;
    Ok((n.trim().to_string(), values))
}

pub fn grid_cmd(a: GridArgs) -> Result<String, String> {
    let s = load(&a.file, &overrides(&a.road))?;
    let ex = s.excitation()?;
    let idx = index(&a.objective)?;
    let (xn, xs) = axis("--x", &a.x)?;
    let (yn, ys) = axis("--y", &a.y)?;
    for (flag, n) in [("--x", &xn), ("--y", &yn)] {
        if !s.vehicle.parameter_names().contains(&n.as_str()) {
            return Err(format!(
                "{flag}: unknown parameter {n:?} for the {} model (known: {}; see `ridehold params FILE`)",
                s.vehicle.model_name(),
                s.vehicle.parameter_names().join(", ")
            ));
        }
    }
    let bar = progress_bar(ys.len() as u64, "grid rows");
    let tick = || bar.inc(1);
    let j = grid_with_progress(&s.vehicle, &ex, idx, (&xn, &xs), (&yn, &ys), &tick).map_err(
        |e| match e {
            OptimError::Vehicle(v) => format!("--x/--y: {v}"),
            other => optim_message_for(&s.vehicle)(other),
        },
    )?;
    bar.finish_and_clear();
    if a.json {
        return serde_json::to_string(&grid_json(idx, (&xn, &xs), (&yn, &ys), &j))
            .map_err(|e| format!("cannot format the JSON output: {e}"));
    }
    // the header names what it holds: the two parameters and the index
    let mut out = format!(
        "{xn},{yn},{}\n",
        ridehold_scenario::report::index_column(idx)
    );
    for (iy, yv) in ys.iter().enumerate() {
        for (ix, xv) in xs.iter().enumerate() {
            out += &format!("{xv},{yv},{}\n", j[iy * xs.len() + ix]);
        }
    }
    out.pop();
    Ok(out)
}

pub fn pareto_cmd(a: ParetoArgs) -> Result<String, String> {
    let s = load(&a.file, &overrides(&a.road))?;
    let ex = s.excitation()?;
    let comfort = ridehold_scenario::report::index(&a.comfort)
        .map_err(|e| e.replace("--objective", "--comfort"))?;
    if comfort == ridehold_response::Index::RoadHolding {
        return Err(
            "--comfort: expected \"comfort\" or \"comfort-iso2631\", got \"road-holding\" (the front's other end)"
                .into(),
        );
    }
    let design = DesignArgs {
        objective: a.comfort.clone(),
        vary: a.vary.clone(),
        min: a.min.clone(),
        max: a.max.clone(),
        constraint: a.constraint.clone(),
    };
    let opts = options(&design, &s.vehicle)?;
    if let Some(name) = &a.cases {
        return crate::cases::pareto_cases_cmd(&s, name, &opts, a.points, a.json);
    }
    let mut outcomes: Vec<ridehold_optim::ParetoOutcome> = Vec::with_capacity(a.points);
    ridehold_optim::pareto_front_kept(&s.vehicle, &ex, &opts, a.points, |o| {
        outcomes.push(o);
        Ok::<(), ridehold_optim::OptimError>(())
    })
    .map_err(optim_message_for(&s.vehicle))?;
    let rows: Vec<(f64, &'static str, Result<ParetoPoint, String>)> = outcomes
        .into_iter()
        .map(|o| {
            let status = o.status();
            let result = o.result.map_err(optim_message_for(&s.vehicle));
            (o.weight, status, result)
        })
        .collect();
    let failed: Vec<String> = rows
        .iter()
        .filter(|(_, _, r)| r.is_err())
        .map(|(w, _, _)| w.to_string())
        .collect();
    if !failed.is_empty() {
        warn(&format!(
            "--points: no point at {} of {} weights (w = {}): see the status and reason of each",
            failed.len(),
            rows.len(),
            failed.join(", ")
        ));
    }
    if a.json {
        let initial = DesignSummary::new(
            &s.vehicle,
            &ridehold_response::evaluate(&s.vehicle, &ex).map_err(|e| e.to_string())?,
        );
        return to_json(&pareto_json(&rows, &initial));
    }
    Ok(pareto_csv(&rows))
}

/// `pareto --csv`: one row per weight; a weight without a point has its weight, empty fields,
/// its status and its reason. The road-holding end (w = 0) always has a point.
fn pareto_csv(rows: &[(f64, &'static str, Result<ParetoPoint, String>)]) -> String {
    let Some(first) = rows.iter().find_map(|(_, _, r)| r.as_ref().ok()) else {
        return String::new();
    };
    let names: Vec<&str> = first.parameters.iter().map(|(n, _)| n.as_str()).collect();
    let iso = first.iso2631_total.is_some();
    let mut out = format!(
        "weight,j1,j2,{}{},converged,degenerate",
        if iso { "iso2631_total," } else { "" },
        names.join(",")
    );
    for w in &first.design.wheels {
        out += &format!(",suspension_deflection.{0},tyre_load_ratio.{0}", w.wheel);
    }
    out += ",status,reason\n";
    let empty = 4 + usize::from(iso) + names.len() + 2 * first.design.wheels.len();
    for (weight, status, result) in rows {
        let Ok(p) = result else {
            let why = result
                .as_ref()
                .err()
                .map_or(String::new(), |w| w.replace([',', '"', '\n'], ";"));
            out += &format!("{weight}{},{status},{why}\n", ",".repeat(empty));
            continue;
        };
        let vals: Vec<String> = p.parameters.iter().map(|(_, v)| format!("{v}")).collect();
        out += &format!(
            "{},{},{},{}{},{},{}",
            p.weight,
            p.j1,
            p.j2,
            p.iso2631_total.map_or(String::new(), |t| format!("{t},")),
            vals.join(","),
            p.converged,
            p.degenerate.is_some()
        );
        for w in &p.design.wheels {
            out += &format!(",{},{}", w.suspension_deflection_rms, w.tyre_load_ratio);
        }
        out += &format!(",{status},\n");
    }
    out.pop();
    out
}
