//! The `ridehold` Python package: pyo3 bindings over the ridehold crates.
//!
//! Nothing is computed here: every number comes from `ridehold-response` and `ridehold-optim`,
//! every vehicle file is read by the command line's parser and every result is the command
//! line's JSON report (`ridehold_scenario::report`), so Python and `ridehold ... --json` print the
//! same keys and the same numbers.

use std::collections::HashMap;
use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use ridehold_response::{Engine, ResponseError, RoadExcitation};
use ridehold_scenario::report;
use ridehold_scenario::vehicle_file::{self, Overrides, Scenario};
use ridehold_vehicle::{Vehicle, VehicleModel};

mod args;
mod convert;
mod design;
mod errors;
mod evaluator;
mod road;
mod signals;
mod simulation;

use convert::{to_python, to_toml};
use design::options;
pub(crate) use errors::{
    is_numerical, numerical_error, response_error, ridehold_error, shape_error, type_error,
    value_error, Error, NumericalError,
};
use errors::{optim_error, python_message};
use evaluator::PyEvaluator;
use road::road_profile;

/// A vehicle on a road: a vehicle file's contents.
#[pyclass(module = "ridehold", name = "Vehicle", frozen)]
#[derive(Clone)]
struct PyVehicle {
    scenario: Scenario,
    /// The file it was read from, or `<dict>`: the prefix of error messages.
    source: PathBuf,
}

impl PyVehicle {
    fn excitation(&self) -> PyResult<RoadExcitation> {
        self.scenario.excitation().map_err(value_error)
    }
}

#[pymethods]
impl PyVehicle {
    /// Reads a vehicle file (TOML, the command line's format).
    #[staticmethod]
    fn from_toml(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let scenario = vehicle_file::load(&path, &Overrides::default()).map_err(value_error)?;
        warn_implausible(py, &path, &scenario.vehicle)?;
        Ok(PyVehicle {
            scenario,
            source: path,
        })
    }

    /// A vehicle from a dict with the keys of a vehicle file (`model`, the parameters, the
    /// `front`/`rear` sections as dicts, and `road`).
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
        let text = toml::to_string(&to_toml(d, "")?)
            .map_err(|e| value_error(format!("cannot read the dict: {e}")))?;
        let scenario = vehicle_file::parse(&text, &Overrides::default())
            .map_err(|e| value_error(format!("<dict>: {e}")))?;
        let source = PathBuf::from("<dict>");
        warn_implausible(d.py(), &source, &scenario.vehicle)?;
        Ok(PyVehicle { scenario, source })
    }

    /// The model's name (`quarter-car`, `half-car-roll`, `half-car-pitch`, `full-car`).
    #[getter]
    fn model(&self) -> &'static str {
        self.scenario.vehicle.model_name()
    }

    /// The speed [m/s].
    #[getter]
    fn speed(&self) -> f64 {
        self.scenario.speed
    }

    /// Every named parameter and its value [SI].
    fn parameters(&self) -> PyResult<HashMap<String, f64>> {
        let v = &self.scenario.vehicle;
        v.parameter_names()
            .iter()
            .map(|n| {
                v.parameter(n)
                    .map(|x| (n.to_string(), x))
                    .map_err(|e| value_error(e.to_string()))
            })
            .collect()
    }

    /// The design parameters (springs, dampers, bars) that an optimiser may vary.
    fn design_parameters(&self) -> Vec<&'static str> {
        self.scenario.vehicle.design_parameters().to_vec()
    }

    /// A copy with the named parameters set, validated like a vehicle file.
    fn with_parameters(&self, values: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut pairs = Vec::with_capacity(values.len());
        for (k, v) in values.iter() {
            let name: String = k
                .extract()
                .map_err(|_| type_error("values: keys must be parameter names"))?;
            let value = args::real(&name, &v)?;
            pairs.push((name, value));
        }
        pairs.sort_by(|a, b| a.0.cmp(&b.0));
        let mut out = self.clone();
        for (n, value) in pairs {
            out.scenario.vehicle = out
                .scenario
                .vehicle
                .with_parameter(&n, value)
                .map_err(|e| value_error(format!("{}: {e}", self.source.display())))?;
        }
        warn_implausible(values.py(), &out.source, &out.scenario.vehicle)?;
        Ok(out)
    }

    /// A copy on another road: an ISO 8608 class (`"A"` ... `"H"`), or `gd_n0` [m^3], a
    /// speed [m/s], the correlation, the spectrum's `waviness` and `cutoff` [cycle/m], the tracks'
    /// `coherence` and `coherence_corner` [cycle/m] (the `[road]` keys); `None` keeps a value.
    #[pyo3(signature = (speed=None, road=None, gd_n0=None, correlation=None, waviness=None, cutoff=None, coherence=None, coherence_corner=None))]
    #[allow(clippy::too_many_arguments)]
    fn with_road(
        &self,
        speed: Option<&Bound<'_, PyAny>>,
        road: Option<String>,
        gd_n0: Option<&Bound<'_, PyAny>>,
        correlation: Option<String>,
        waviness: Option<&Bound<'_, PyAny>>,
        cutoff: Option<&Bound<'_, PyAny>>,
        coherence: Option<String>,
        coherence_corner: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let corner = args::optional_real("coherence_corner", coherence_corner)?;
        let speed = args::optional_real("speed", speed)?;
        let gd_n0 = args::optional_real("gd_n0", gd_n0)?;
        let waviness = args::optional_real("waviness", waviness)?;
        let cutoff = args::optional_real("cutoff", cutoff)?;
        if road.is_some() && gd_n0.is_some() {
            return Err(value_error(
                "road: give either road (an ISO 8608 class) or gd_n0, not both",
            ));
        }
        if correlation.is_some() && !vehicle_file::shares_a_track(&self.scenario.vehicle) {
            return Err(value_error(format!(
                "correlation: the {} model has no two wheels in one track, so no correlated inputs",
                self.model()
            )));
        }
        let mut out = self.clone();
        let s = &mut out.scenario;
        if waviness.is_some() || cutoff.is_some() {
            s.shape = ridehold_road::RoadShape::new(
                waviness.unwrap_or(s.shape.waviness()),
                cutoff.unwrap_or(s.shape.cutoff()),
            )
            .map_err(shape_error)?;
        }
        if let Some(c) = road {
            let class: ridehold_road::Iso8608Class = c
                .parse()
                .map_err(|e: ridehold_road::RoadError| value_error(format!("road: {e}")))?;
            s.road = ridehold_road::Road::from_class(class);
            s.class = Some(class);
        } else if let Some(g) = gd_n0 {
            s.road = ridehold_road::Road::from_gd_n0(g)
                .map_err(|e| value_error(format!("gd_n0: {e}")))?;
            s.class = None;
        }
        if let Some(v) = speed {
            s.road
                .velocity_intensity(v)
                .map_err(|e| value_error(format!("speed: {e}")))?;
            s.speed = v;
        }
        if let Some(c) = correlation {
            s.correlation =
                vehicle_file::parse_correlation("", &args::cut(&c)).map_err(value_error)?;
        }
        if coherence.is_some() || corner.is_some() {
            let model = (coherence.as_deref()).map_or_else(|| s.coherence.name().into(), args::cut);
            s.coherence = vehicle_file::parse_coherence("", Some(&model), corner, &s.vehicle)
                .map_err(value_error)?;
        }
        Ok(out)
    }

    /// J1, J2, the head's components, the ISO 2631-1 weighted values (`"iso2631"`) and every
    /// wheel: the dict of `ridehold eval --json`.
    fn evaluate(&self, py: Python<'_>) -> PyResult<PyObject> {
        let ex = self.excitation()?;
        let v = &self.scenario.vehicle;
        let (r, iso) = py
            .allow_threads(|| report::weighted_response(v, &ex))
            .map_err(|e| response_error(&self.source, v, &e))?;
        let mut out = report::eval_json(&self.scenario, &r, &iso);
        design::add_cases(py, &mut out, &self.source, &self.scenario)?;
        to_python(py, &out)
    }

    /// What relative tolerances do to J1, J2 and the ISO 2631-1 total: the dict under
    /// `"tolerance"` of `ridehold eval --tolerance --json`. `tolerances` maps a design
    /// parameter to its relative spread (default: the file's `[tolerance]` table); `samples`
    /// designs (10000 by default) are drawn with `seed` (1); `constraints` (`"NAME<=LIMIT"`)
    /// give the yield.
    #[pyo3(signature = (tolerances=None, samples=None, seed=None, constraints=None))]
    fn tolerance(
        &self,
        py: Python<'_>,
        tolerances: Option<&Bound<'_, PyDict>>,
        samples: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        constraints: Option<Vec<String>>,
    ) -> PyResult<PyObject> {
        let ex = self.excitation()?;
        design::tolerance(
            py,
            &self.scenario,
            &ex,
            tolerances,
            samples,
            seed,
            constraints,
        )
    }

    /// This vehicle with the load cases `cases` (a list of dicts, each a `[[case]]` table of a
    /// vehicle file: `name`, `weight`, road keys, `masses`, `parameters`) in place of its own.
    fn with_cases(&self, cases: &Bound<'_, pyo3::types::PyList>) -> PyResult<Self> {
        let scenario = design::with_cases(&self.scenario, cases)?;
        Ok(PyVehicle {
            scenario,
            source: self.source.clone(),
        })
    }

    /// The vibration modes (frequency [Hz], damping ratio, damped frequency, shape) and the
    /// static checks (sag, tyre loads, ride frequencies, roll stiffness): the dict of
    /// `ridehold modes --json`.
    fn modes(&self, py: Python<'_>) -> PyResult<PyObject> {
        let v = &self.scenario.vehicle;
        let report = ridehold_scenario::modes_report::ModesReport::new(v)
            .map_err(|e| response_error(&self.source, v, &e))?;
        to_python(py, &report.json())
    }

    /// One-sided PSDs of every output between `f_min` and `f_max` [Hz] at `points`
    /// log-spaced frequencies: the dict of `ridehold spectrum --json`.
    #[pyo3(signature = (f_min=None, f_max=None, points=None))]
    fn spectrum(
        &self,
        py: Python<'_>,
        f_min: Option<&Bound<'_, PyAny>>,
        f_max: Option<&Bound<'_, PyAny>>,
        points: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyObject> {
        let f_min = args::optional_real("f_min", f_min)?.unwrap_or(0.1);
        let f_max = args::optional_real("f_max", f_max)?.unwrap_or(100.0);
        let points = match points {
            Some(p) if !p.is_none() => args::count("points", p, 2, 1_000_000)? as usize,
            _ => 400,
        };
        if !(f_min > 0.0 && f_min.is_finite()) {
            return Err(value_error(format!(
                "f_min: must be positive and finite, got {f_min}"
            )));
        }
        if !(f_max > f_min && f_max.is_finite()) {
            return Err(value_error(format!(
                "f_max: must be finite and above f_min ({f_min}), got {f_max}"
            )));
        }
        let v = &self.scenario.vehicle;
        let ex = self.excitation()?;
        let frequencies = ridehold_response::log_frequencies(f_min, f_max, points)
            .map_err(|e| value_error(format!("f_min/f_max: {e}")))?;
        let spectra = py
            .allow_threads(|| ridehold_response::output_spectra(v, &ex, &frequencies))
            .map_err(|e| response_error(&self.source, v, &e))?;
        to_python(
            py,
            &ridehold_scenario::spectrum_report::spectrum_json(&frequencies, &spectra),
        )
    }

    /// Writes the self-contained HTML report of `ridehold report` to `path` (whole or not at
    /// all) and returns the path.
    fn report(&self, py: Python<'_>, path: PathBuf) -> PyResult<PathBuf> {
        let source = self.source.display().to_string();
        let html = py
            .allow_threads(|| ridehold_scenario::html_report::html_report(&self.scenario, &source))
            .map_err(|e| numerical_error(format!("{source}: {e}")))?;
        ridehold_scenario::write_whole("path", &path, &html).map_err(value_error)?;
        Ok(path)
    }

    /// A vectorised evaluator of J1 and J2 (and, when `weighted`, the ISO 2631-1 weighted
    /// total) over the named design parameters, on the vehicle's road whatever its shape (the
    /// engine the road needs: `ridehold_response::Engine`).
    #[pyo3(signature = (parameters, threads=None, weighted=false, outputs=None))]
    fn evaluator(
        &self,
        parameters: Vec<String>,
        threads: Option<&Bound<'_, PyAny>>,
        weighted: bool,
        outputs: Option<Vec<String>>,
    ) -> PyResult<PyEvaluator> {
        let threads = match threads {
            Some(t) if !t.is_none() => {
                Some(args::count("threads", t, 1, evaluator::MAX_THREADS as u64)? as usize)
            }
            _ => None,
        };
        let ex = self.excitation()?;
        if parameters.is_empty() {
            return Err(value_error(
                "parameters: name at least one design parameter (see design_parameters())",
            ));
        }
        let names: Vec<&str> = parameters.iter().map(String::as_str).collect();
        let v = &self.scenario.vehicle;
        let evaluator = Engine::new(v, &ex, &names, weighted).map_err(|e| match e {
            ResponseError::RepeatedParameter { name } => value_error(format!(
                "parameters: {name:?} is given more than once; name each parameter once"
            )),
            ResponseError::NotADesignParameter { name, model, known } => {
                value_error(format!(
                    "parameters: {name:?} is not a design parameter of the {model} model (known: {known})"
                ))
            }
            e => response_error(&self.source, v, &e),
        })?;
        let outputs = evaluator::outputs(v, outputs.unwrap_or_default())?;
        Ok(PyEvaluator {
            evaluator,
            weighted,
            outputs,
            vehicle: v.clone(),
            parameters,
            threads,
            source: self.source.clone(),
        })
    }

    /// The optimum of `objective` (`"comfort"` or `"road-holding"`): the dict of
    /// `ridehold optimise --json`. `vary` lists the parameters (default: the objective's),
    /// `bounds` maps a name to `(min, max)` (either may be None), `constraints` are
    /// `"NAME<=LIMIT"` strings as for `--constraint`. With `cases="mean"` or `"worst"`, one
    /// design for the vehicle's load cases: the dict of `ridehold optimise --cases --json`.
    #[pyo3(signature = (objective, vary=None, bounds=None, constraints=None, cases=None))]
    fn optimise(
        &self,
        py: Python<'_>,
        objective: &str,
        vary: Option<Vec<String>>,
        bounds: Option<&Bound<'_, PyDict>>,
        constraints: Option<Vec<String>>,
        cases: Option<&str>,
    ) -> PyResult<PyObject> {
        let v = &self.scenario.vehicle;
        let o = options(v, objective, vary, bounds, constraints)?;
        if let Some(name) = cases {
            return design::cases_optimum(py, &self.scenario, &o, name);
        }
        let ex = self.excitation()?;
        let best = py
            .allow_threads(|| ridehold_optim::optimise(v, &ex, &o))
            .map_err(|e| optim_error(v, e))?;
        to_python(py, &report::optimum_json(&best))
    }

    /// The optimum at every speed of `speeds` [m/s]: the list of `ridehold sweep --json`.
    #[pyo3(signature = (objective, speeds, vary=None, bounds=None, constraints=None))]
    fn sweep(
        &self,
        py: Python<'_>,
        objective: &str,
        speeds: &Bound<'_, PyAny>,
        vary: Option<Vec<String>>,
        bounds: Option<&Bound<'_, PyDict>>,
        constraints: Option<Vec<String>>,
    ) -> PyResult<PyObject> {
        let speeds = args::reals("speeds", speeds, ridehold_optim::studies::MAX_RANGE_POINTS)?;
        if speeds.is_empty() {
            return Err(value_error(format!(
                "speeds: give 1 to {} speeds",
                ridehold_optim::studies::MAX_RANGE_POINTS
            )));
        }
        if let Some(bad) = speeds.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
            return Err(value_error(format!(
                "speeds: speeds must be positive and finite, got {bad}"
            )));
        }
        let v = &self.scenario.vehicle;
        let o = options(v, objective, vary, bounds, constraints)?;
        let ex = self.excitation()?;
        // every speed kept, as `ridehold sweep --json`: a speed without an optimum is its
        // status and reason; a sweep without any optimum raises the first reason
        let mut points = Vec::with_capacity(speeds.len());
        let mut first_failure = None;
        py.allow_threads(|| {
            ridehold_optim::studies::speed_sweep_kept(v, &ex, &o, &speeds, |outcome| {
                let status = outcome.status();
                let result = outcome.result.map_err(python_message);
                if let (Err(why), None) = (&result, &first_failure) {
                    first_failure = Some(why.clone());
                }
                points.push(report::sweep_point_json(
                    outcome.speed,
                    status,
                    result.as_ref().map_err(|w| w.as_str()),
                ));
                Ok::<(), ridehold_optim::OptimError>(())
            })
        })
        .map_err(|e| optim_error(v, e))?;
        if let (Some(why), true) = (
            first_failure,
            points.iter().all(|p| p.get("reason").is_some()),
        ) {
            return Err(ridehold_error(format!(
                "speeds: no optimum at any speed: {why}"
            )));
        }
        to_python(py, &serde_json::Value::Array(points))
    }

    /// The comfort / road-holding front of `points` weights: the dict of
    /// `ridehold pareto --json`; `comfort` is `"comfort"` (J1) or `"comfort-iso2631"` (the
    /// ISO 2631-1 weighted total). With `cases="mean"` or `"worst"`, the front of one design
    /// for the vehicle's load cases: the dict of `ridehold pareto --cases --json`.
    #[pyo3(signature = (points=None, vary=None, bounds=None, constraints=None, comfort="comfort", cases=None))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of one Python method
    fn pareto(
        &self,
        py: Python<'_>,
        points: Option<&Bound<'_, PyAny>>,
        vary: Option<Vec<String>>,
        bounds: Option<&Bound<'_, PyDict>>,
        constraints: Option<Vec<String>>,
        comfort: &str,
        cases: Option<&str>,
    ) -> PyResult<PyObject> {
        let points = design::front_points(points)?;
        let (v, comfort) = (&self.scenario.vehicle, design::front_comfort(comfort)?);
        let o = options(v, comfort, vary, bounds, constraints)?;
        if let Some(name) = cases {
            return design::cases_front(py, &self.scenario, &o, points, name);
        }
        let ex = self.excitation()?;
        let front = py
            .allow_threads(|| ridehold_optim::pareto_front(v, &ex, &o, points))
            .map_err(|e| optim_error(v, e))?;
        let r =
            ridehold_response::evaluate(v, &ex).map_err(|e| response_error(&self.source, v, &e))?;
        let initial = ridehold_optim::DesignSummary::new(v, &r);
        to_python(py, &report::pareto_front_json(&front, &initial))
    }

    /// J of `objective` over the grid `x` x `y`, each `(name, values)`: the dict of
    /// `ridehold grid --json` (`j[iy * len(x) + ix]`).
    fn grid(
        &self,
        py: Python<'_>,
        objective: &str,
        x: (String, Bound<'_, PyAny>),
        y: (String, Bound<'_, PyAny>),
    ) -> PyResult<PyObject> {
        let most = ridehold_optim::studies::MAX_RANGE_POINTS;
        let x = (x.0, args::reals("x", &x.1, most)?);
        let y = (y.0, args::reals("y", &y.1, most)?);
        let index = report::index_named(objective, "objective").map_err(value_error)?;
        let v = &self.scenario.vehicle;
        let ex = self.excitation()?;
        let j = py
            .allow_threads(|| {
                ridehold_optim::studies::grid(v, &ex, index, (&x.0, &x.1), (&y.0, &y.1))
            })
            .map_err(|e| optim_error(v, e))?;
        to_python(
            py,
            &report::grid_json(index, (&x.0, &x.1), (&y.0, &y.1), &j),
        )
    }

    /// `ridehold simulate --json` as a dict: on a synthesised road against the covariance
    /// (`runs` is `--seeds`), or over a measured `profile` (its path, as `--profile`).
    #[pyo3(signature = (duration=None, seed=None, runs=None, profile=None))]
    fn simulate(
        &self,
        py: Python<'_>,
        duration: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        runs: Option<&Bound<'_, PyAny>>,
        profile: Option<std::path::PathBuf>,
    ) -> PyResult<PyObject> {
        if let Some(path) = profile {
            if duration.is_some_and(|d| !d.is_none()) || runs.is_some_and(|r| !r.is_none()) {
                return Err(value_error(
                    "profile: the profile sets the duration, and is one drive: drop duration and runs",
                ));
            }
            return self.simulate_profile(py, &path);
        }
        let duration = args::optional_real("duration", duration)?.unwrap_or(1200.0);
        let seed = match seed {
            Some(s) if !s.is_none() => args::count("seed", s, 0, u64::MAX)?,
            _ => 1,
        };
        let runs = match runs {
            Some(r) if !r.is_none() => args::count("runs", r, 1, 1 << 20)? as usize,
            _ => 1,
        };
        let v = &self.scenario.vehicle;
        let ex = self.excitation()?;
        let opts = ridehold_response::SimulationOptions {
            duration,
            seed,
            interrupt: Some(signals::interrupt()),
            ..ridehold_response::SimulationOptions::default()
        };
        let summary = py
            .allow_threads(|| {
                if runs > 1 {
                    ridehold_response::simulate_runs(v, &ex, &opts, runs)
                } else {
                    ridehold_response::simulate(v, &ex, &opts).map(|s| s.summary())
                }
            })
            .map_err(|e| match e {
                e @ (ResponseError::BadDuration { .. }
                | ResponseError::DurationTooShort { .. }
                | ResponseError::SimulationTooLong { .. }) => {
                    let message = e.to_string();
                    let reason = message.strip_prefix("duration ").unwrap_or(&message);
                    value_error(format!("duration: {reason}"))
                }
                e => response_error(&self.source, v, &e),
            })?;
        to_python(
            py,
            &report::simulation_json(&self.scenario, &summary, duration, seed),
        )
    }

    fn __repr__(&self) -> String {
        format!(
            "Vehicle({} from {}, {} m/s)",
            self.model(),
            self.source.display(),
            report::short(self.scenario.speed)
        )
    }
}

/// The compiled part of the `ridehold` package.
#[pymodule]
fn _ridehold(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyVehicle>()?;
    m.add_class::<PyEvaluator>()?;
    m.add_function(wrap_pyfunction!(road_profile, m)?)?;
    m.add_function(wrap_pyfunction!(road::road_fit, m)?)?;
    m.add("Error", m.py().get_type::<Error>())?;
    m.add("NumericalError", m.py().get_type::<NumericalError>())?;
    m.add("MODELS", ridehold_vehicle::MODELS.to_vec())?;
    Ok(())
}

/// A `UserWarning` for each implausible value of `vehicle` (a spring sag over 0.5 m, a corner
/// damping ratio outside 0.05-2: the likely unit typo), as the command line warns on stderr.
fn warn_implausible(py: Python<'_>, source: &std::path::Path, vehicle: &Vehicle) -> PyResult<()> {
    if let Ok(statics) = ridehold_vehicle::statics::statics(vehicle) {
        let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
        for w in ridehold_vehicle::statics::implausible(&statics) {
            let message = std::ffi::CString::new(format!("{}: {w}", source.display()))
                .map_err(|e| ridehold_error(format!("cannot warn: {e}")))?;
            PyErr::warn(py, &category, &message, 1)?;
        }
    }
    Ok(())
}
