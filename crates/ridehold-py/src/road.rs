//! `ridehold.road_profile`: a synthesised road, as `ridehold road`.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A synthesised ISO 8608 road profile, as `ridehold road`: the heights [m] of `length` [m]
/// of road at spacing `dx` [m] (a numpy array, `x_j = j dx`), for an ISO 8608 class or
/// `gd_n0` [m^3], over the band `(n_min, n_max)` [cycle/m] (default: ISO 8608's fitted band,
/// up to the grid's Nyquist frequency), from `seed`, on a spectrum of `waviness` and `cutoff`
/// [cycle/m] (default 2 and 0: the classes' white road velocity).
#[pyfunction]
#[pyo3(signature = (length, dx, road=None, gd_n0=None, band=None, seed=1, waviness=2.0, cutoff=0.0))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn road_profile<'py>(
    py: Python<'py>,
    length: f64,
    dx: f64,
    road: Option<String>,
    gd_n0: Option<f64>,
    band: Option<(f64, f64)>,
    seed: u64,
    waviness: f64,
    cutoff: f64,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let shape = ridehold_road::RoadShape::new(waviness, cutoff)
        .map_err(|e| PyValueError::new_err(format!("road: {e}")))?;
    let surface = match (road, gd_n0) {
        (Some(c), None) => ridehold_road::Road::from_class(
            c.parse::<ridehold_road::Iso8608Class>()
                .map_err(|e| PyValueError::new_err(format!("road: {e}")))?,
        ),
        (None, Some(g)) => ridehold_road::Road::from_gd_n0(g)
            .map_err(|e| PyValueError::new_err(format!("gd_n0: {e}")))?,
        _ => {
            return Err(PyValueError::new_err(
                "give road (an ISO 8608 class) or gd_n0",
            ))
        }
    };
    if !(dx.is_finite() && dx > 0.0 && length.is_finite() && dx < length) {
        return Err(PyValueError::new_err(format!(
            "dx: must be positive and below the length, got dx = {dx}, length = {length}"
        )));
    }
    let band = band.unwrap_or((
        ridehold_road::ISO_BAND.0,
        ridehold_road::ISO_BAND.1.min(0.5 / dx),
    ));
    let profile = py
        .allow_threads(|| ridehold_road::synthesize_shaped(&surface, shape, length, dx, band, seed))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let count = ((length / dx + 1e-9).floor() as usize + 1).min(profile.heights.len());
    Ok(numpy::PyArray1::from_slice(py, &profile.heights[..count]))
}
