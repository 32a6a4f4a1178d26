//! `Vehicle.simulate(profile=...)`: a drive over a measured profile, as `ridehold simulate
//! --profile`.

use pyo3::prelude::*;
use ridehold_response::ResponseError;
use ridehold_scenario::report;

use crate::convert::to_python;
use crate::{response_error, signals, value_error, PyVehicle};

impl PyVehicle {
    /// [`Self::simulate`] over the measured profile at `path`.
    pub(crate) fn simulate_profile(
        &self,
        py: Python<'_>,
        path: &std::path::Path,
    ) -> PyResult<PyObject> {
        let profile = ridehold_scenario::profile_file::read_profile(path).map_err(value_error)?;
        let heights: Vec<Vec<f64>> = profile.tracks.iter().map(|(_, h)| h.clone()).collect();
        let v = &self.scenario.vehicle;
        let ex = self.excitation()?;
        let opts = ridehold_response::SimulationOptions {
            interrupt: Some(signals::interrupt()),
            ..ridehold_response::SimulationOptions::default()
        };
        let sim = py
            .allow_threads(|| {
                ridehold_response::simulate_profile(v, &ex, &heights, profile.dx, &opts)
            })
            .map_err(|e| match e {
                e @ (ResponseError::ProfileTracks { .. }
                | ResponseError::DurationTooShort { .. }) => {
                    value_error(format!("profile: {}: {e}", path.display()))
                }
                e => response_error(&self.source, v, &e),
            })?;
        let duration = sim.steps as f64 * sim.dt;
        let mut report = report::simulation_json(&self.scenario, &sim.summary(), duration, 0);
        report["profile"] = serde_json::Value::from(path.display().to_string());
        report["agrees"] = serde_json::Value::Null;
        report["seed"] = serde_json::Value::Null;
        to_python(py, &report)
    }
}
