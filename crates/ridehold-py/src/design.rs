//! The design arguments of the Python API (bounds, options) and the load cases: what the
//! methods of `Vehicle` share.

use std::path::Path;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use ridehold_optim::{Bounds, Options};
use ridehold_scenario::report;
use ridehold_scenario::{cases_report, load_cases, Scenario};
use ridehold_vehicle::Vehicle;

use crate::convert::{to_python, to_toml};
use crate::errors::{numerical_error, optim_error};
use crate::{args, signals, type_error, value_error};

/// `{name: (min, max)}` from Python, either bound `None`, sorted by name.
///
/// # Errors
/// `TypeError` for a value that is not a pair, those of [`args::real`].
pub(crate) fn bounds_arg(bounds: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, Bounds)>> {
    let mut out = Vec::new();
    for (k, v) in bounds.into_iter().flat_map(|d| d.iter()) {
        let name: String = k
            .extract()
            .map_err(|_| type_error("bounds: keys must be parameter names"))?;
        let field = format!("bounds[{name:?}]");
        let (min, max): (Bound<'_, PyAny>, Bound<'_, PyAny>) = v
            .extract()
            .map_err(|_| type_error(format!("{field}: expected a pair (min, max), either None")))?;
        let min = args::optional_real(&format!("{field} min"), Some(&min))?;
        let max = args::optional_real(&format!("{field} max"), Some(&max))?;
        out.push((name, Bounds { min, max }));
    }
    out.sort_by(|x, y| x.0.cmp(&y.0));
    Ok(out)
}

/// The options of an optimisation, as the command line builds them from its flags.
pub(crate) fn options(
    vehicle: &Vehicle,
    objective: &str,
    vary: Option<Vec<String>>,
    bounds: Option<&Bound<'_, PyDict>>,
    constraints: Option<Vec<String>>,
) -> PyResult<Options> {
    let mut o = Options::new(report::index_named(objective, "objective").map_err(value_error)?);
    o.vary = vary;
    o.interrupt = Some(signals::interrupt());
    o.bounds = bounds_arg(bounds)?;
    o.constraints = constraints
        .unwrap_or_default()
        .iter()
        .map(|t| report::constraint(vehicle, t))
        .collect::<Result<_, _>>()
        .map_err(value_error)?;
    Ok(o)
}

/// `eval`'s `"cases"` and `"duty_cycle"` added to `out` when the vehicle has load cases.
///
/// # Errors
/// `NumericalError` for a case whose response is refused, naming the case.
pub(crate) fn add_cases(
    py: Python<'_>,
    out: &mut serde_json::Value,
    source: &Path,
    s: &Scenario,
) -> PyResult<()> {
    if s.cases.is_empty() {
        return Ok(());
    }
    let cases = py
        .allow_threads(|| cases_report::respond(source, &s.cases))
        .map_err(numerical_error)?;
    out["cases"] = cases_report::cases_json(&cases);
    out["duty_cycle"] = cases_report::DutyCycle::new(&cases).json();
    Ok(())
}

/// `s` with the load cases of the dicts `cases`.
///
/// # Errors
/// `TypeError` for an entry that is not a dict; `ValueError` naming the case and the key.
pub(crate) fn with_cases(s: &Scenario, cases: &Bound<'_, PyList>) -> PyResult<Scenario> {
    let tables = cases
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let d = c
                .downcast::<PyDict>()
                .map_err(|_| type_error(format!("cases[{i}]: expected a dict")))?;
            to_toml(d, "")
        })
        .collect::<PyResult<Vec<_>>>()?;
    load_cases::with_cases(s, tables).map_err(value_error)
}

/// The optimum of one design over the load cases of `s` (`cases`: `"mean"` or `"worst"`).
///
/// # Errors
/// `ValueError` for another name or a vehicle without cases; the optimiser's errors.
pub(crate) fn cases_optimum(
    py: Python<'_>,
    s: &Scenario,
    o: &Options,
    cases: &str,
) -> PyResult<PyObject> {
    let how = cases_report::aggregate(cases, s)
        .map_err(|e| value_error(e.replace("--cases", "cases")))?;
    let list = cases_report::optimiser_cases(s).map_err(value_error)?;
    let best = py
        .allow_threads(|| ridehold_optim::optimise_cases(&list, o, how))
        .map_err(|e| optim_error(&s.vehicle, e))?;
    to_python(py, &cases_report::cases_optimum_json(&best))
}

/// `points` of `pareto`: 2 to 10 000, 11 when absent.
///
/// # Errors
/// `ValueError` naming `points`.
pub(crate) fn front_points(points: Option<&Bound<'_, PyAny>>) -> PyResult<usize> {
    match points {
        Some(p) if !p.is_none() => Ok(args::count("points", p, 2, 10_000)? as usize),
        _ => Ok(11),
    }
}

/// `comfort` of `pareto`, checked: `"comfort"` or `"comfort-iso2631"`.
///
/// # Errors
/// `ValueError` naming `comfort` for any other value.
pub(crate) fn front_comfort(comfort: &str) -> PyResult<&str> {
    if matches!(comfort, "comfort" | "comfort-iso2631") {
        Ok(comfort)
    } else {
        Err(value_error(format!(
            "comfort: expected \"comfort\" or \"comfort-iso2631\", got {comfort:?}"
        )))
    }
}

/// The multi-case front of `s` under `o` ([`ridehold_optim::cases_pareto_front`]): the dict of
/// `ridehold pareto --cases --json`.
///
/// # Errors
/// `ValueError` naming `cases`; the optimiser's errors at the road-holding end.
pub(crate) fn cases_front(
    py: Python<'_>,
    s: &Scenario,
    o: &Options,
    points: usize,
    cases: &str,
) -> PyResult<PyObject> {
    let how = cases_report::aggregate(cases, s)
        .map_err(|e| value_error(e.replace("--cases", "cases")))?;
    let list = cases_report::optimiser_cases(s).map_err(value_error)?;
    let mut outcomes = Vec::with_capacity(points);
    py.allow_threads(|| {
        ridehold_optim::cases_pareto_front(&list, o, how, points, |outcome| {
            outcomes.push(outcome);
            Ok::<(), ridehold_optim::OptimError>(())
        })
    })
    .map_err(|e| optim_error(&s.vehicle, e))?;
    let points: Vec<serde_json::Value> = outcomes
        .into_iter()
        .map(|outcome| {
            let status = outcome.status();
            let result = outcome.result.map_err(crate::errors::python_message);
            let point = result.as_ref().map_err(String::as_str);
            cases_report::cases_front_point_json(outcome.weight, status, point)
        })
        .collect();
    to_python(
        py,
        &serde_json::json!({ "aggregate": how, "points": points }),
    )
}

/// [`ridehold_optim::tolerance_study`] of `s` on `ex`: the tolerances of the dict, else the
/// file's.
///
/// # Errors
/// `ValueError` naming the tolerance, `samples`, `seed` or a constraint; the study's errors.
pub(crate) fn tolerance(
    py: Python<'_>,
    s: &Scenario,
    ex: &ridehold_response::RoadExcitation,
    tolerances: Option<&Bound<'_, PyDict>>,
    samples: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    constraints: Option<Vec<String>>,
) -> PyResult<PyObject> {
    let samples = match samples.filter(|v| !v.is_none()) {
        Some(v) => args::count("samples", v, 1, ridehold_optim::MAX_SAMPLES as u64)? as usize,
        None => 10_000,
    };
    let seed = match seed.filter(|v| !v.is_none()) {
        Some(v) => args::count("seed", v, 0, u64::MAX)?,
        None => 1,
    };
    let spreads = match tolerances {
        Some(d) => d
            .iter()
            .map(|(k, v)| {
                let name: String = k
                    .extract()
                    .map_err(|_| type_error("tolerances: keys must be parameter names"))?;
                let t = args::real(&format!("tolerances[{name:?}]"), &v)?;
                Ok((name, t))
            })
            .collect::<PyResult<Vec<_>>>()?,
        None => s.tolerances.clone(),
    };
    let options = ridehold_optim::ToleranceOptions {
        samples,
        seed,
        constraints: constraints
            .unwrap_or_default()
            .iter()
            .map(|t| report::constraint(&s.vehicle, t))
            .collect::<Result<_, _>>()
            .map_err(value_error)?,
        interrupt: Some(signals::interrupt()),
    };
    let study = py
        .allow_threads(|| ridehold_optim::tolerance_study(&s.vehicle, ex, &spreads, &options))
        .map_err(|e| optim_error(&s.vehicle, e))?;
    to_python(py, &ridehold_scenario::tolerances::tolerance_json(&study))
}
