//! `ridehold optimise | sweep | grid`: argument parsing and printing around `ridehold-optim`.

use indicatif::{ProgressBar, ProgressStyle};
use ridehold_optim::studies::{grid_with_progress, speed_sweep_with_progress};
use ridehold_optim::{
    optimise, pareto_front, Bounds, Constraint, DesignSummary, OptimError, Optimum, Options,
};
use ridehold_response::Index;
use ridehold_vehicle::{Vehicle, VehicleModel};
use serde_json::{json, Map, Value};

use crate::output::{fixed, short};
use crate::ranges::{counted_range, stepped_range};
use crate::scenario::{load, numerical_hint, to_json, Overrides};
use crate::{overrides, DesignArgs, GridArgs, OptimiseArgs, ParetoArgs, SweepArgs};

/// A progress bar on stderr; indicatif draws nothing when stderr is not a terminal, and the
/// first draw waits a moment, so quick runs show nothing.
fn progress_bar(len: u64, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    if let Ok(style) =
        ProgressStyle::with_template(&format!("{{bar:40}} {{pos}}/{{len}} {what} ({{elapsed}})"))
    {
        bar.set_style(style);
    }
    bar
}

fn index(name: &str) -> Result<Index, String> {
    match name {
        "comfort" => Ok(Index::Comfort),
        "road-holding" => Ok(Index::RoadHolding),
        other => Err(format!(
            "--objective: unknown objective {other:?}: expected \"comfort\" or \"road-holding\""
        )),
    }
}

fn index_name(i: Index) -> &'static str {
    match i {
        Index::Comfort => "comfort",
        Index::RoadHolding => "road-holding",
    }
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

/// `NAME<=LIMIT` for `vehicle`.
fn constraint(vehicle: &Vehicle, text: &str) -> Result<Constraint, String> {
    let (n, v) = text
        .split_once("<=")
        .ok_or_else(|| format!("--constraint: expected NAME<=LIMIT, got {text:?}"))?;
    let limit: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("--constraint: {v:?} is not a number (in {text:?})"))?;
    Constraint::new(vehicle, n.trim(), limit).map_err(optim_message)
}

fn options(d: &DesignArgs, vehicle: &Vehicle) -> Result<Options, String> {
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
            if is_min {
                entry.1.min = Some(v);
            } else {
                entry.1.max = Some(v);
            }
        }
    }
    o.bounds = bounds;
    Ok(o)
}

/// [`optim_message`] with the numerical hint for `vehicle` (see `scenario::numerical_hint`).
fn optim_message_for(vehicle: &Vehicle) -> impl Fn(OptimError) -> String + '_ {
    move |e| {
        let hint = match &e {
            OptimError::Response(r) => {
                let h = numerical_hint(vehicle, r);
                if h.is_empty() && is_numerical(r) {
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

/// A refusal of the numerics (as opposed to a bad input the model names itself).
fn is_numerical(e: &ridehold_response::ResponseError) -> bool {
    use ridehold_response::ResponseError as E;
    matches!(
        e,
        E::NotFinite { .. } | E::Inaccurate { .. } | E::StabilityUncertain { .. } | E::Singular
    )
}

fn optim_message(e: OptimError) -> String {
    match e {
        OptimError::NotADesignParameter { name, model, known } => {
            format!(
                "--vary: {name:?} is not a design parameter of the {model} model (known: {known}; see `ridehold params FILE`)"
            )
        }
        OptimError::BoundOnFixedParameter { name } => {
            format!("--min/--max: {name:?} is not varied")
        }
        OptimError::BadBounds { name, reason } => format!("--min/--max: {name}: {reason}"),
        OptimError::BadRange { what, reason } if what == "grid" => format!("--x/--y: {reason}"),
        OptimError::BadRange { what, reason } if what == "points" => {
            format!("--points: {reason}")
        }
        e @ (OptimError::BadConstraint { .. } | OptimError::Infeasible { .. }) => {
            format!("--constraint: {e}")
        }
        OptimError::BadRange { what, reason } => format!("{what}: {reason}"),
        other => other.to_string(),
    }
}

fn object(pairs: &[(String, f64)]) -> Value {
    let mut m = Map::new();
    for (n, v) in pairs {
        m.insert(n.clone(), json!(v));
    }
    Value::Object(m)
}

/// `j1,j2,` then per wheel the RMS travel [m] and the tyre-load ratio.
fn summary_csv(d: &DesignSummary) -> String {
    let mut cells = vec![format!("{}", d.j1), format!("{}", d.j2)];
    for w in &d.wheels {
        cells.push(format!("{}", w.suspension_deflection_rms));
        cells.push(format!("{}", w.tyre_load_ratio));
    }
    cells.join(",")
}

fn summary_json(d: &DesignSummary) -> Value {
    json!({"j1": d.j1, "j2": d.j2, "wheels": d.wheels})
}

/// The text lines of a summary: both indices and per wheel the travel and the tyre-load ratio.
fn summary_text(label: &str, d: &DesignSummary) -> String {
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

fn optimum_json(o: &Optimum<Vehicle>) -> Value {
    json!({
        "objective": index_name(o.index),
        "j": o.j,
        "unit": match o.index { Index::Comfort => "m/s^2", Index::RoadHolding => "N" },
        "parameters": object(&o.parameters),
        "evaluations": o.evaluations,
        "iterations": o.iterations,
        "converged": o.converged,
        "gradient_norm": o.gradient_norm,
        "termination": o.termination,
        "on_bound": o.on_bound,
        "degenerate": o.degenerate,
        "constraints": o.constraints,
        "design": summary_json(&o.design),
        "initial": summary_json(&o.initial),
        "qcm": {
            "parameters": object(&o.qcm.parameters),
            "j": o.qcm.j,
            "ratios": object(&o.qcm.ratios),
            "penalty": o.qcm.penalty,
        },
    })
}

pub fn optimise_cmd(a: OptimiseArgs) -> Result<String, String> {
    let s = load(&a.file, &overrides(&a.road))?;
    let ex = s.excitation()?;
    let opts = options(&a.design, &s.vehicle)?;
    let o = optimise(&s.vehicle, &ex, &opts).map_err(optim_message_for(&s.vehicle))?;
    if a.json {
        return to_json(&optimum_json(&o));
    }
    let unit = match o.index {
        Index::Comfort => "m/s^2",
        Index::RoadHolding => "N",
    };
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
    out += &format!(
        "  J with the QCM values: {} {unit} (+{} %)",
        fixed(o.qcm.j, 6),
        fixed(100.0 * o.qcm.penalty, 4)
    );
    out += "\n";
    out += &summary_text("optimum", &o.design);
    out += "\n";
    out += &summary_text("your file", &o.initial);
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
    Ok(out)
}

pub fn sweep_cmd(a: SweepArgs) -> Result<String, String> {
    let ov = Overrides {
        speed: None,
        class: a.road.clone(),
        gd_n0: a.gd_n0,
    };
    let s = load(&a.file, &ov)?;
    let speeds = stepped_range("--speeds", &a.speeds)?;
    if speeds[0] <= 0.0 {
        return Err("--speeds: speeds must be positive".into());
    }
    let ex = s.excitation()?;
    let opts = options(&a.design, &s.vehicle)?;
    let bar = progress_bar(speeds.len() as u64, "speeds");
    let tick = || bar.inc(1);
    let points = speed_sweep_with_progress(&s.vehicle, &ex, &opts, &speeds, &tick)
        .map_err(optim_message_for(&s.vehicle))?;
    bar.finish_and_clear();
    if a.json {
        let v: Vec<Value> = points
            .iter()
            .map(|p| {
                let mut o = optimum_json(&p.optimum);
                o["speed"] = json!(p.speed);
                o
            })
            .collect();
        return to_json(&Value::Array(v));
    }
    let names: Vec<&str> = points[0]
        .optimum
        .parameters
        .iter()
        .map(|(n, _)| n.as_str())
        .collect();
    let wheel_columns = |d: &DesignSummary| -> Vec<String> {
        d.wheels
            .iter()
            .flat_map(|w| {
                [
                    format!("suspension_deflection.{}", w.wheel),
                    format!("tyre_load_ratio.{}", w.wheel),
                ]
            })
            .collect()
    };
    let mut out = format!(
        "speed,j,{},qcm_j,qcm_penalty,converged,j1,j2,{}\n",
        names.join(","),
        wheel_columns(&points[0].optimum.design).join(",")
    );
    for p in &points {
        let vals: Vec<String> = p
            .optimum
            .parameters
            .iter()
            .map(|(_, v)| format!("{v}"))
            .collect();
        out += &format!(
            "{},{},{},{},{},{},{}\n",
            p.speed,
            p.optimum.j,
            vals.join(","),
            p.optimum.qcm.j,
            p.optimum.qcm.penalty,
            p.optimum.converged,
            summary_csv(&p.optimum.design)
        );
    }
    out.pop();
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
        return serde_json::to_string(&json!({
            "objective": index_name(idx), "x": {"name": xn, "values": xs}, "y": {"name": yn, "values": ys},
            "j": j, "layout": "j[iy * len(x) + ix]",
        }))
        .map_err(|e| format!("cannot format the JSON output: {e}"));
    }
    // the header names what it holds: the two parameters and the index
    let mut out = format!(
        "{xn},{yn},{}\n",
        match idx {
            Index::Comfort => "j1",
            Index::RoadHolding => "j2",
        }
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
    let design = DesignArgs {
        objective: "road-holding".into(),
        vary: a.vary.clone(),
        min: a.min.clone(),
        max: a.max.clone(),
        constraint: a.constraint.clone(),
    };
    let opts = options(&design, &s.vehicle)?;
    let front =
        pareto_front(&s.vehicle, &ex, &opts, a.points).map_err(optim_message_for(&s.vehicle))?;
    if a.json {
        let v: Vec<Value> = front
            .iter()
            .map(|p| json!({"weight": p.weight, "j1": p.j1, "j2": p.j2, "parameters": object(&p.parameters), "converged": p.converged, "constraints": p.constraints, "design": summary_json(&p.design)}))
            .collect();
        let initial = DesignSummary::new(
            &s.vehicle,
            &ridehold_response::evaluate(&s.vehicle, &ex).map_err(|e| e.to_string())?,
        );
        return to_json(&json!({"points": v, "initial": summary_json(&initial)}));
    }
    let names: Vec<&str> = front[0]
        .parameters
        .iter()
        .map(|(n, _)| n.as_str())
        .collect();
    let mut out = format!("weight,j1,j2,{},converged", names.join(","));
    for w in &front[0].design.wheels {
        out += &format!(",suspension_deflection.{0},tyre_load_ratio.{0}", w.wheel);
    }
    out.push('\n');
    for p in &front {
        let vals: Vec<String> = p.parameters.iter().map(|(_, v)| format!("{v}")).collect();
        out += &format!(
            "{},{},{},{},{}",
            p.weight,
            p.j1,
            p.j2,
            vals.join(","),
            p.converged
        );
        for w in &p.design.wheels {
            out += &format!(",{},{}", w.suspension_deflection_rms, w.tyre_load_ratio);
        }
        out.push('\n');
    }
    out.pop();
    Ok(out)
}
