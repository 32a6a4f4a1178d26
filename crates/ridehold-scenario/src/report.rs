//! The JSON reports of the command line, shared with the other front ends (the Python
//! package returns the same objects): one function per report, so that every front end prints
//! the same keys and the same numbers.

use ridehold_optim::{Constraint, DesignSummary, NameList, OptimError, Optimum};
use ridehold_response::{Correlation, Index, Iso2631, ResponseError, RideResponse};
use ridehold_vehicle::{Vehicle, VehicleModel};
use serde_json::{json, Map, Value};

use crate::vehicle_file::Scenario;

pub use crate::simulation_report::{
    agreement, simulated_values, simulation_json, standard_score, AGREEMENT_SIGMAS,
};

/// A number as Rust writes it when that is short (`25`, `0.5`), in scientific notation when
/// Rust's shortest form is long (`1e-300` instead of 300 zeros).
pub fn short(v: f64) -> String {
    let plain = format!("{v}");
    if plain.len() > 16 {
        format!("{v:e}")
    } else {
        plain
    }
}

/// `text` with every number that [`short`] would write shorter so written: a message built
/// from a library error's `{value}` (`0.000...1` with 300 zeros) reads `1e-300`. A number is
/// a run of digits and points not preceded by a letter, a digit, `_` or `.`.
pub fn short_numbers(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut previous: Option<char> = None;
    let mut rest = text.char_indices().peekable();
    while let Some((i, c)) = rest.next() {
        let starts = c.is_ascii_digit()
            && !previous.is_some_and(|p| p.is_alphanumeric() || p == '_' || p == '.');
        if !starts {
            out.push(c);
            previous = Some(c);
            continue;
        }
        let mut end = i + 1;
        while let Some(&(j, d)) = rest.peek() {
            if d.is_ascii_digit() || d == '.' {
                end = j + 1;
                rest.next();
            } else {
                break;
            }
        }
        let token = &text[i..end];
        match token.parse::<f64>() {
            Ok(v) if token.len() > 16 => out.push_str(&short(v)),
            _ => out.push_str(token),
        }
        previous = token.chars().last();
    }
    out
}

/// The name of a correlation as a vehicle file writes it.
pub fn correlation_name(c: Correlation) -> &'static str {
    match c {
        Correlation::Uncorrelated => "uncorrelated",
        Correlation::InPhase => "in-phase",
        Correlation::Delayed => "delayed",
    }
}

/// The longest input delay of the scenario's road \[s\] (the wheelbase delay $L/V$ of a pitch car
/// with delayed inputs), from the model's contacts; `None` when every input is simultaneous.
pub fn delay(s: &Scenario) -> Option<f64> {
    let ex = s.excitation().ok()?;
    let longest = ex
        .tracks(&s.vehicle.contacts())
        .iter()
        .flatten()
        .map(|&(_, d)| d)
        .fold(0.0f64, f64::max);
    (longest > 0.0).then_some(longest)
}

/// `eval --json`: the indices, the head components, the ISO 2631-1 weighted values (`null`,
/// with `"iso2631_refused"` saying why, when they cannot be certified), the wheels and the
/// road.
pub fn eval_json(
    s: &Scenario,
    r: &RideResponse,
    iso: &Result<Iso2631, ResponseError>,
) -> serde_json::Value {
    let mut v = json!({
        "model": s.vehicle.model_name(),
        "j1": r.j1,
        "j2": r.j2,
        "vertical_acceleration_rms": r.vertical_acceleration_rms,
        "angular_acceleration_rms": r.angular_acceleration_rms,
        "fore_aft_acceleration_rms": r.fore_aft_acceleration_rms,
        "lateral_acceleration_rms": r.lateral_acceleration_rms,
        "iso2631": iso.as_ref().ok(),
        "wheels": wheels_json(&s.vehicle, r),
        "road": {
            "class": s.class.map(|c| c.to_string()),
            "gd_n0": s.road.gd_n0(),
            "speed": s.speed,
            "correlation": correlation_name(s.correlation),
            "delay": delay(s),
            "intensity": r.intensity,
            "waviness": s.shape.waviness(),
            "cutoff": s.shape.cutoff(),
            "coherence": s.coherence.name(),
        },
        "units": {
            "j1": "m/s^2", "j2": "N", "iso2631": "m/s^2", "tyre_load_rms": "N", "suspension_deflection_rms": "m", "static_load": "N",
            "gd_n0": "m^3", "speed": "m/s", "delay": "s", "intensity": "m^2/s", "cutoff": "cycle/m", "coherence_corner": "cycle/m",
        },
    });
    if let Err(e) = iso {
        v["iso2631_refused"] = json!(e.to_string());
    }
    if let ridehold_road::Coherence::Rational { corner } = s.coherence {
        v["road"]["coherence_corner"] = json!(corner);
    }
    v
}

/// Every wheel of `eval --json`: its RMS tyre load and travel, its static load \[N\]
/// ([`VehicleModel::static_wheel_loads`]), the tyre-load ratio (RMS dynamic over static) and the
/// probability of lift-off for a Gaussian tyre load
/// ([`ridehold_response::WheelResponse::lift_off_probability`]).
pub fn wheels_json(vehicle: &Vehicle, r: &RideResponse) -> Value {
    let loads = vehicle.static_wheel_loads();
    r.wheels
        .iter()
        .zip(loads)
        .map(|(w, load)| {
            json!({
                "wheel": w.wheel,
                "tyre_load_rms": w.tyre_load_rms,
                "suspension_deflection_rms": w.suspension_deflection_rms,
                "static_load": load,
                "tyre_load_ratio": w.tyre_load_rms / load,
                "lift_off_probability": w.lift_off_probability(load),
            })
        })
        .collect()
}

/// The response of `vehicle` on `excitation` with its ISO 2631-1 weighted values, or the
/// numerical refusal that keeps those from being certified (a nearly undamped mode, an
/// eigenvalue computation of the weighted state that does not converge) beside the unweighted
/// response. On a road of waviness 2 this is the prepared engine's route, the one the optimiser
/// takes ([`ridehold_response::evaluate_weighted`]); `ridehold eval --verify` checks it against
/// the spectral integral.
///
/// # Errors
/// The errors of the unweighted response, and those of the weighted one that are not
/// numerical refusals.
pub fn weighted_response<V: ridehold_vehicle::VehicleModel>(
    vehicle: &V,
    excitation: &ridehold_response::RoadExcitation,
) -> Result<(RideResponse, Result<Iso2631, ResponseError>), ResponseError> {
    match ridehold_response::evaluate_weighted(vehicle, excitation) {
        Ok(mut r) => match r.iso2631.take() {
            Some(iso) => Ok((r, Ok(iso))),
            None => Err(ResponseError::NotWeighted),
        },
        Err(e) if e.is_refusal() => Ok((ridehold_response::evaluate(vehicle, excitation)?, Err(e))),
        Err(e) => Err(e),
    }
}

/// `eval --verify --json`: the second route, the tolerance, and each quantity by both routes.
pub fn cross_check_json(c: &ridehold_response::CrossCheck) -> Value {
    let checks: Map<String, Value> = c
        .checks
        .iter()
        .map(|k| {
            (
                k.quantity.clone(),
                json!({"value": k.value, "second": k.second, "relative_difference": k.relative_difference()}),
            )
        })
        .collect();
    json!({
        "route": c.route,
        "tolerance": c.tolerance,
        "passed": c.passed(),
        "largest_relative_difference": c.worst().map(|w| w.relative_difference()),
        "checks": checks,
    })
}

/// The objective named on the command line (`comfort`, `road-holding`, `comfort-iso2631`).
///
/// # Errors
/// One line naming `--objective` for another name.
pub fn index(name: &str) -> Result<Index, String> {
    index_named(name, "--objective")
}

/// [`index`], the error naming the input `input` (`objective` in Python).
///
/// # Errors
/// One line naming `input` for another name.
pub fn index_named(name: &str, input: &str) -> Result<Index, String> {
    match name {
        "comfort" => Ok(Index::Comfort),
        "road-holding" => Ok(Index::RoadHolding),
        "comfort-iso2631" => Ok(Index::ComfortIso2631),
        other => Err(format!(
            "{input}: unknown objective {other:?}: expected \"comfort\", \"road-holding\" or \"comfort-iso2631\""
        )),
    }
}

/// The name of an index as the command line writes it.
pub fn index_name(i: Index) -> &'static str {
    match i {
        Index::Comfort => "comfort",
        Index::RoadHolding => "road-holding",
        Index::ComfortIso2631 => "comfort-iso2631",
    }
}

/// The SI unit of an index.
pub fn index_unit(i: Index) -> &'static str {
    match i {
        Index::Comfort | Index::ComfortIso2631 => "m/s^2",
        Index::RoadHolding => "N",
    }
}

/// The column name of an index in CSV output.
pub fn index_column(i: Index) -> &'static str {
    match i {
        Index::Comfort => "j1",
        Index::RoadHolding => "j2",
        Index::ComfortIso2631 => "iso2631_total",
    }
}

/// `NAME<=LIMIT` for `vehicle`.
pub fn constraint(vehicle: &Vehicle, text: &str) -> Result<Constraint, String> {
    let (n, v) = text
        .split_once("<=")
        .ok_or_else(|| format!("--constraint: expected NAME<=LIMIT, got {text:?}"))?;
    let limit: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("--constraint: {v:?} is not a number (in {text:?})"))?;
    Constraint::new(vehicle, n.trim(), limit).map_err(optim_message)
}

/// How a front end names the inputs of an optimisation in its messages: the command line's
/// flags ([`FLAGS`]) or Python's keyword arguments ([`KEYWORDS`]).
#[derive(Debug, Clone, Copy)]
pub struct Vocabulary {
    /// The varied parameters (`--vary`).
    pub vary: &'static str,
    /// The bounds (`--min/--max`).
    pub bounds: &'static str,
    /// The constraints (`--constraint`).
    pub constraints: &'static str,
    /// A grid's axes (`--x/--y`).
    pub axes: &'static str,
    /// A front's number of points (`--points`).
    pub points: &'static str,
    /// Where the design parameters are listed.
    pub listing: &'static str,
}

/// The command line's names.
pub const FLAGS: Vocabulary = Vocabulary {
    vary: "--vary",
    bounds: "--min/--max",
    constraints: "--constraint",
    axes: "--x/--y",
    points: "--points",
    listing: "see `ridehold params FILE`",
};

/// Python's names.
pub const KEYWORDS: Vocabulary = Vocabulary {
    vary: "vary",
    bounds: "bounds",
    constraints: "constraints",
    axes: "x/y",
    points: "points",
    listing: "see Vehicle.design_parameters()",
};

/// One line for an optimiser error, naming the flag it comes from.
pub fn optim_message(e: OptimError) -> String {
    optim_message_in(e, &FLAGS)
}

/// One line for an optimiser error, naming the input it comes from in `names`.
pub fn optim_message_in(e: OptimError, names: &Vocabulary) -> String {
    match e {
        OptimError::NotADesignParameter { name, model, known } => {
            format!(
                "{}: {name:?} is not a design parameter of the {model} model (known: {known}; {})",
                names.vary, names.listing
            )
        }
        OptimError::BoundOnFixedParameter { name } => {
            format!("{}: {name:?} is not varied", names.bounds)
        }
        OptimError::BadBounds { name, reason } => format!("{}: {name}: {reason}", names.bounds),
        OptimError::Repeated { list, name } => {
            let (input, each) = match list {
                NameList::Varied => (names.vary, "parameter"),
                NameList::Bounds => (names.bounds, "bound"),
                NameList::Constraints => (names.constraints, "constraint"),
                NameList::Cases => ("case", "load case"),
                NameList::Tolerances => ("tolerance", "tolerance"),
                _ => ("input", "entry"),
            };
            format!("{input}: {name:?} is given more than once; name each {each} once")
        }
        OptimError::BadRange { what, reason } if what == "grid" => {
            format!("{}: {reason}", names.axes)
        }
        OptimError::BadRange { what, reason } if what == "points" => {
            format!("{}: {reason}", names.points)
        }
        e @ (OptimError::BadConstraint { .. }
        | OptimError::Infeasible { .. }
        | OptimError::Stalled { .. }) => {
            format!("{}: {e}", names.constraints)
        }
        OptimError::BadRange { what, reason } => format!("{what}: {reason}"),
        other => other.to_string(),
    }
}

/// A JSON object of named values.
pub fn object(pairs: &[(String, f64)]) -> Value {
    let mut m = Map::new();
    for (n, v) in pairs {
        m.insert(n.clone(), json!(v));
    }
    Value::Object(m)
}

/// A design's indices and per-wheel travel and tyre-load ratio.
pub fn summary_json(d: &DesignSummary) -> Value {
    json!({"j1": d.j1, "j2": d.j2, "wheels": d.wheels})
}

/// `optimise --json`.
pub fn optimum_json(o: &Optimum<Vehicle>) -> Value {
    json!({
        "objective": index_name(o.index),
        "j": o.j,
        "unit": index_unit(o.index),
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
        "initial": o.initial.as_ref().map(summary_json),
        "qcm": {
            "parameters": object(&o.qcm.parameters),
            "j": o.qcm.j,
            "ratios": object(&o.qcm.ratios),
            "penalty": o.qcm.penalty,
            "violated": object(&o.qcm.violated),
        },
    })
}

/// `sim / cov - 1`; 0 when both are 0, `None` when only the covariance value is.
pub fn relative_error(sim: f64, cov: f64) -> Option<f64> {
    if cov != 0.0 {
        Some(sim / cov - 1.0)
    } else if sim == 0.0 {
        Some(0.0)
    } else {
        None
    }
}

/// `eval --sensitivity --json`: `{NAME: {"j1", "j2", "iso2631"}}`, the elasticities
/// $(p/J)\,\partial J/\partial p$ of each design parameter.
pub fn sensitivity_json(s: &[ridehold_response::Sensitivity]) -> Value {
    let mut out = Map::new();
    for p in s {
        out.insert(
            p.name.to_string(),
            json!({"j1": p.j1, "j2": p.j2, "iso2631": p.iso2631}),
        );
    }
    Value::Object(out)
}

/// The ranked table of `eval --sensitivity`: the parameters by the largest of their three
/// elasticities in magnitude.
pub fn sensitivity_table(s: &[ridehold_response::Sensitivity]) -> String {
    let mut ranked: Vec<&ridehold_response::Sensitivity> = s.iter().collect();
    let largest =
        |p: &ridehold_response::Sensitivity| p.j1.abs().max(p.j2.abs()).max(p.iso2631.abs());
    ranked.sort_by(|a, b| largest(b).total_cmp(&largest(a)));
    let width = s.iter().map(|p| p.name.len()).fold(9, usize::max);
    let mut out = format!(
        "sensitivity (p/J) dJ/dp from the exact adjoint: +0.3 raises J by 0.3 % per 1 % of p\n  {:<width$} {:>9} {:>9} {:>10}\n",
        "parameter", "J1", "J2", "ISO 2631"
    );
    for p in ranked {
        out += &format!(
            "  {:<width$} {:>+9.4} {:>+9.4} {:>+10.4}\n",
            p.name, p.j1, p.j2, p.iso2631
        );
    }
    out.pop();
    out
}

/// One speed of `sweep --json`: the optimum's object with `"speed"` and `"status"`
/// (converged, unconverged), or, for a speed without one, `{"speed", "status", "reason"}`
/// (infeasible, failed).
pub fn sweep_point_json(
    speed: f64,
    status: &str,
    result: Result<&Optimum<Vehicle>, &str>,
) -> Value {
    match result {
        Ok(o) => {
            let mut v = optimum_json(o);
            v["speed"] = json!(speed);
            v["status"] = json!(status);
            v
        }
        Err(why) => json!({"speed": speed, "status": status, "reason": why}),
    }
}

/// `pareto --json`: the points and the file's own design; each point with its `status`, a
/// weight without a point as `{"weight", "status", "reason"}`.
pub fn pareto_json(
    front: &[(f64, &str, Result<ridehold_optim::ParetoPoint, String>)],
    initial: &DesignSummary,
) -> Value {
    let v: Vec<Value> = front
        .iter()
        .map(|(weight, status, point)| match point {
            Ok(p) => {
                let mut v = json!({"weight": p.weight, "j1": p.j1, "j2": p.j2, "parameters": object(&p.parameters), "converged": p.converged, "on_bound": p.on_bound, "degenerate": p.degenerate, "constraints": p.constraints, "design": summary_json(&p.design), "status": status});
                if let Some(t) = p.iso2631_total {
                    v["iso2631_total"] = json!(t);
                }
                v
            }
            Err(why) => json!({"weight": weight, "status": status, "reason": why}),
        })
        .collect();
    json!({"points": v, "initial": summary_json(initial)})
}

/// [`pareto_json`] of a front whose every weight has its point ([`ridehold_optim::pareto_front`]).
pub fn pareto_front_json(front: &[ridehold_optim::ParetoPoint], initial: &DesignSummary) -> Value {
    let rows: Vec<_> = front
        .iter()
        .map(|p| {
            let status = if p.converged {
                "converged"
            } else {
                "unconverged"
            };
            (p.weight, status, Ok(p.clone()))
        })
        .collect();
    pareto_json(&rows, initial)
}

/// `grid --json`.
pub fn grid_json(index: Index, x: (&str, &[f64]), y: (&str, &[f64]), j: &[f64]) -> Value {
    json!({
        "objective": index_name(index), "x": {"name": x.0, "values": x.1}, "y": {"name": y.0, "values": y.1},
        "j": j, "layout": "j[iy * len(x) + ix]",
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_repeated_name_is_named_with_its_own_list() {
        let repeated = |list| {
            optim_message(OptimError::Repeated {
                list,
                name: "laden".into(),
            })
        };
        assert_eq!(
            repeated(NameList::Cases),
            "case: \"laden\" is given more than once; name each load case once"
        );
        assert!(repeated(NameList::Tolerances).starts_with("tolerance: "));
        assert!(repeated(NameList::Constraints).starts_with("--constraint: "));
    }

    #[test]
    fn long_numbers_in_messages_are_written_short() {
        let tiny = format!("speed: must be positive, got -{}", 1e-300);
        assert!(tiny.len() > 300);
        assert_eq!(short_numbers(&tiny), "speed: must be positive, got -1e-300");
        let huge = format!("got {} and {}", 1e300, 0.1 + 0.2);
        assert_eq!(short_numbers(&huge), "got 1e300 and 3.0000000000000004e-1");
        // names, paths, short numbers and text around them are untouched
        let plain = "table-5-2-pitch.toml: front.damping = 1440.5 N s/m, row 12; w in (1, 5).";
        assert_eq!(short_numbers(plain), plain);
        assert_eq!(
            short_numbers("x1234567890123456789 é 25"),
            "x1234567890123456789 é 25"
        );
    }
}
