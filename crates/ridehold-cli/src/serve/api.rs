//! The JSON endpoints of `ridehold serve`: each takes the file's scenario and a request object
//! and answers what the matching command prints with `--json`. Nothing is computed here: the
//! scenario crate reads the request and writes the report, the library crates compute.

use ridehold_optim::{pareto_front, DesignSummary, OptimError, Options};
use ridehold_response::{Interrupt, ResponseError};
use ridehold_scenario::report::{self, KEYWORDS};
use ridehold_scenario::request::{design, kind, only};
use ridehold_scenario::vehicle_file::{refusal_hint, track_count};
use ridehold_scenario::Scenario;
use ridehold_vehicle::VehicleModel;
use serde_json::{json, Map, Value};

/// A refused request: its HTTP status and one line.
#[derive(Debug)]
pub(crate) struct Refusal {
    /// 400 for bad input, 422 for a result that cannot be certified or found, 503 past the
    /// time limit.
    pub(crate) status: u16,
    pub(crate) message: String,
}

/// A bad input.
fn bad(message: impl Into<String>) -> Refusal {
    Refusal {
        status: 400,
        message: message.into(),
    }
}

/// A response error of `s`: a numerical refusal (422, with its likely cause) or bad input.
fn response(s: &Scenario, e: &ResponseError) -> Refusal {
    if matches!(e, ResponseError::Interrupted) {
        return over_time();
    }
    Refusal {
        status: if e.is_refusal() { 422 } else { 400 },
        message: format!("{e}{}", refusal_hint(s, e)),
    }
}

/// Past the request's time limit.
fn over_time() -> Refusal {
    Refusal {
        status: 503,
        message: format!(
            "the request took longer than its limit of {} s",
            super::TIME_LIMIT.as_secs()
        ),
    }
}

/// An optimiser error of `s`: bad input (400), or an optimum that cannot be found (422).
fn optim(s: &Scenario, e: OptimError) -> Refusal {
    match e {
        OptimError::Response(r) => response(s, &r),
        e
        @ (OptimError::Infeasible { .. } | OptimError::Stalled { .. } | OptimError::Solver(_)) => {
            Refusal {
                status: 422,
                message: report::optim_message_in(e, &KEYWORDS),
            }
        }
        e => bad(report::optim_message_in(e, &KEYWORDS)),
    }
}

/// `GET /api/design`: the file, its model, every parameter (value, unit, design or not), the
/// road, the constrainable outputs and the number of tracks.
pub(crate) fn file_design(s: &Scenario, file: &str) -> Value {
    let v = &s.vehicle;
    let parameters: Vec<Value> = v
        .parameter_names()
        .iter()
        .map(|n| {
            json!({
                "name": n,
                "value": v.parameter(n).unwrap_or(f64::NAN),
                "unit": ridehold_vehicle::parameter_unit(n),
                "design": v.design_parameters().contains(n),
            })
        })
        .collect();
    let mut road = json!({
        "gd_n0": s.road.gd_n0(),
        "speed": s.speed,
        "coherence": s.coherence.name(),
        "waviness": s.shape.waviness(),
        "cutoff": s.shape.cutoff(),
    });
    if let Some(c) = s.class {
        road["class"] = json!(c.to_string());
    }
    if let ridehold_road::Coherence::Rational { corner } = s.coherence {
        road["coherence_corner"] = json!(corner);
    }
    json!({
        "file": file,
        "model": v.model_name(),
        "parameters": parameters,
        "road": road,
        "tracks": track_count(v),
        "constraints": ridehold_optim::constraint_names(v),
    })
}

/// The scenario of a request: the file's with the request's `parameters` and `road`, the request's
/// keys limited to `allowed`.
fn scenario(
    base: &Scenario,
    body: &Map<String, Value>,
    allowed: &[&str],
) -> Result<Scenario, Refusal> {
    only(body, allowed).map_err(bad)?;
    design(base, body).map_err(bad)
}

/// `POST /api/evaluate`: the object of `ridehold eval --json` for the request's design and road.
pub(crate) fn evaluate(base: &Scenario, body: &Map<String, Value>) -> Result<Value, Refusal> {
    let s = scenario(base, body, &["parameters", "road"])?;
    let ex = s.excitation().map_err(bad)?;
    let (r, iso) = report::weighted_response(&s.vehicle, &ex).map_err(|e| response(&s, &e))?;
    Ok(report::eval_json(&s, &r, &iso))
}

/// A number of the request, `default` when absent, refused outside `range`.
fn number(
    body: &Map<String, Value>,
    key: &str,
    default: f64,
    range: (f64, f64),
) -> Result<f64, Refusal> {
    let x = match body.get(key) {
        None | Some(Value::Null) => return Ok(default),
        Some(Value::Number(n)) => n.as_f64().unwrap_or(f64::NAN),
        Some(other) => {
            return Err(bad(format!(
                "{key}: expected a number, got {}",
                kind(other)
            )))
        }
    };
    if x.is_finite() && (range.0..=range.1).contains(&x) {
        Ok(x)
    } else {
        Err(bad(format!(
            "{key}: must be from {} to {}, got {x}",
            range.0, range.1
        )))
    }
}

/// A whole number of the request, `default` when absent, refused outside `range`.
fn count(
    body: &Map<String, Value>,
    key: &str,
    default: usize,
    range: (usize, usize),
) -> Result<usize, Refusal> {
    let x = number(body, key, default as f64, (range.0 as f64, range.1 as f64))?;
    if x.fract() == 0.0 {
        Ok(x as usize)
    } else {
        Err(bad(format!("{key}: expected a whole number, got {x}")))
    }
}

/// A string of the request, `default` when absent.
fn text<'a>(body: &'a Map<String, Value>, key: &str, default: &'a str) -> Result<&'a str, Refusal> {
    match body.get(key) {
        None | Some(Value::Null) => Ok(default),
        Some(Value::String(s)) => Ok(s),
        Some(other) => Err(bad(format!(
            "{key}: expected a string, got {}",
            kind(other)
        ))),
    }
}

/// A list of strings of the request (empty when absent).
fn strings(body: &Map<String, Value>, key: &str) -> Result<Vec<String>, Refusal> {
    match body.get(key) {
        None | Some(Value::Null) => Ok(Vec::new()),
        Some(Value::Array(items)) => items
            .iter()
            .enumerate()
            .map(|(i, v)| match v {
                Value::String(s) => Ok(s.clone()),
                other => Err(bad(format!(
                    "{key}[{i}]: expected a string, got {}",
                    kind(other)
                ))),
            })
            .collect(),
        Some(other) => Err(bad(format!(
            "{key}: expected an array of strings, got {}",
            kind(other)
        ))),
    }
}

/// `POST /api/spectrum`: the object of `ridehold spectrum --json` (`f_min`, `f_max` [Hz] and
/// `points` optional: 0.1 to 50 Hz at 200 points).
pub(crate) fn spectrum(base: &Scenario, body: &Map<String, Value>) -> Result<Value, Refusal> {
    let s = scenario(
        base,
        body,
        &["parameters", "road", "f_min", "f_max", "points"],
    )?;
    let f_min = number(body, "f_min", 0.1, (1e-6, 1e6))?;
    let f_max = number(body, "f_max", 50.0, (1e-6, 1e6))?;
    if f_max <= f_min {
        return Err(bad(format!(
            "f_max: must be above f_min ({f_min}), got {f_max}"
        )));
    }
    let points = count(body, "points", 200, (2, 5000))?;
    let ex = s.excitation().map_err(bad)?;
    let frequencies = ridehold_response::log_frequencies(f_min, f_max, points)
        .map_err(|e| bad(format!("f_min/f_max: {e}")))?;
    let spectra = ridehold_response::output_spectra(&s.vehicle, &ex, &frequencies)
        .map_err(|e| response(&s, &e))?;
    Ok(ridehold_scenario::spectrum_report::spectrum_json(
        &frequencies,
        &spectra,
    ))
}

/// The optimiser's options of a request: `objective`, `vary` and `constraints`.
fn options(s: &Scenario, body: &Map<String, Value>, objective: &str) -> Result<Options, Refusal> {
    let mut o = Options::new(report::index_named(objective, "objective").map_err(bad)?);
    let vary = strings(body, "vary")?;
    o.vary = (!vary.is_empty()).then_some(vary);
    o.constraints = strings(body, "constraints")?
        .iter()
        .map(|t| {
            report::constraint(&s.vehicle, t)
                .map_err(|e| bad(e.replace("--constraint", "constraints")))
        })
        .collect::<Result<_, _>>()?;
    o.interrupt = Some(Interrupt(super::past_deadline));
    Ok(o)
}

/// `POST /api/optimise`: the object of `ridehold optimise --json` (`objective` required:
/// `comfort`, `road-holding` or `comfort-iso2631`; `vary` and `constraints` optional).
pub(crate) fn optimise(base: &Scenario, body: &Map<String, Value>) -> Result<Value, Refusal> {
    let s = scenario(
        base,
        body,
        &["parameters", "road", "objective", "vary", "constraints"],
    )?;
    let objective = match body.get("objective") {
        None => {
            return Err(bad(
                "objective: missing key (comfort, road-holding or comfort-iso2631)",
            ))
        }
        Some(_) => text(body, "objective", "")?,
    };
    let o = options(&s, body, objective)?;
    let ex = s.excitation().map_err(bad)?;
    let best = ridehold_optim::optimise(&s.vehicle, &ex, &o).map_err(|e| optim(&s, e))?;
    Ok(report::optimum_json(&best))
}

/// `POST /api/pareto`: the object of `ridehold pareto --json` (`points` 2 to 21, 9 by default;
/// `comfort`, `vary` and `constraints` optional).
pub(crate) fn pareto(base: &Scenario, body: &Map<String, Value>) -> Result<Value, Refusal> {
    let allowed = [
        "parameters",
        "road",
        "points",
        "comfort",
        "vary",
        "constraints",
    ];
    let s = scenario(base, body, &allowed)?;
    let points = count(body, "points", 9, (2, 21))?;
    let comfort = text(body, "comfort", "comfort")?;
    if comfort == "road-holding" {
        return Err(bad("comfort: expected comfort or comfort-iso2631, got road-holding (the front's other end)"));
    }
    let o = options(&s, body, comfort)?;
    let ex = s.excitation().map_err(bad)?;
    let front = pareto_front(&s.vehicle, &ex, &o, points).map_err(|e| optim(&s, e))?;
    let initial = ridehold_response::evaluate(&s.vehicle, &ex).map_err(|e| response(&s, &e))?;
    Ok(report::pareto_front_json(
        &front,
        &DesignSummary::new(&s.vehicle, &initial),
    ))
}

/// `POST /api/map`: the object of `ridehold grid --json` around the request's design: `x` and
/// `y` (design parameters, the first two by default) each over `points` values (21 by default,
/// at most 41) spaced evenly in log from the design's value over `span` to times `span` (2).
pub(crate) fn map(base: &Scenario, body: &Map<String, Value>) -> Result<Value, Refusal> {
    let allowed = [
        "parameters",
        "road",
        "objective",
        "x",
        "y",
        "points",
        "span",
    ];
    let s = scenario(base, body, &allowed)?;
    let design = s.vehicle.design_parameters();
    let x = text(body, "x", design[0])?;
    let y = text(body, "y", design.get(1).copied().unwrap_or(design[0]))?;
    let index =
        report::index_named(text(body, "objective", "comfort")?, "objective").map_err(bad)?;
    let points = count(body, "points", 21, (2, 41))?;
    let span = number(body, "span", 2.0, (1.0 + 1e-9, 100.0))?;
    let axis = |key: &str, name: &str| -> Result<Vec<f64>, Refusal> {
        let v = s
            .vehicle
            .parameter(name)
            .map_err(|e| bad(format!("{key}: {e}")))?;
        if !design.contains(&name) {
            return Err(bad(format!(
                "{key}: {name:?} is not a design parameter (known: {})",
                design.join(", ")
            )));
        }
        let (lo, hi) = ((v / span).max(f64::MIN_POSITIVE).ln(), (v * span).ln());
        Ok((0..points)
            .map(|i| (lo + (hi - lo) * i as f64 / (points - 1) as f64).exp())
            .collect())
    };
    let (xs, ys) = (axis("x", x)?, axis("y", y)?);
    let ex = s.excitation().map_err(bad)?;
    // the map's cost from its centre's, refused up front beyond the request's time limit (a
    // coherent road takes the spectral route: a second or more per point in a debug build)
    let started = std::time::Instant::now();
    let (cx, cy) = ([xs[points / 2]], [ys[points / 2]]);
    ridehold_optim::studies::grid(&s.vehicle, &ex, index, (x, &cx), (y, &cy))
        .map_err(|e| optim(&s, e))?;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    let estimate = started.elapsed().as_secs_f64() * (points * points) as f64 / threads;
    if estimate > super::TIME_LIMIT.as_secs_f64() / 2.0 {
        return Err(Refusal {
            status: 422,
            message: format!(
                "the map would take about {estimate:.0} s, beyond the request's limit of {} s: ask for fewer points",
                super::TIME_LIMIT.as_secs()
            ),
        });
    }
    let j = ridehold_optim::studies::grid(&s.vehicle, &ex, index, (x, &xs), (y, &ys))
        .map_err(|e| optim(&s, e))?;
    Ok(report::grid_json(index, (x, &xs), (y, &ys), &j))
}
