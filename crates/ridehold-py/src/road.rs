//! `ridehold.road_profile`: a synthesised road, as `ridehold road`; `ridehold.road_fit`: a
//! measured profile classified, as `ridehold road-fit`.

use pyo3::prelude::*;
use ridehold_scenario::report::short;

use crate::{args, value_error};

/// A synthesised ISO 8608 road profile, as `ridehold road`: the heights [m] of `length` [m]
/// of road at spacing `dx` [m] (a numpy array, `x_j = j dx`), for an ISO 8608 class or
/// `gd_n0` [m^3], over the band `(n_min, n_max)` [cycle/m] (default: ISO 8608's fitted band,
/// up to the grid's Nyquist frequency), from `seed`, on a spectrum of `waviness` and `cutoff`
/// [cycle/m] (default 2 and 0: the classes' white road velocity).
#[pyfunction]
#[pyo3(signature = (length, dx, road=None, gd_n0=None, band=None, seed=None, waviness=None, cutoff=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn road_profile<'py>(
    py: Python<'py>,
    length: &Bound<'py, PyAny>,
    dx: &Bound<'py, PyAny>,
    road: Option<String>,
    gd_n0: Option<&Bound<'py, PyAny>>,
    band: Option<(Bound<'py, PyAny>, Bound<'py, PyAny>)>,
    seed: Option<&Bound<'py, PyAny>>,
    waviness: Option<&Bound<'py, PyAny>>,
    cutoff: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let length = args::real("length", length)?;
    let dx = args::real("dx", dx)?;
    let gd_n0 = args::optional_real("gd_n0", gd_n0)?;
    let band = match band {
        Some((lo, hi)) => Some((args::real("band[0]", &lo)?, args::real("band[1]", &hi)?)),
        None => None,
    };
    let seed = match seed {
        Some(s) if !s.is_none() => args::count("seed", s, 0, u64::MAX)?,
        _ => 1,
    };
    let waviness = args::optional_real("waviness", waviness)?.unwrap_or(2.0);
    let cutoff = args::optional_real("cutoff", cutoff)?.unwrap_or(0.0);
    let shape = ridehold_road::RoadShape::new(waviness, cutoff).map_err(crate::shape_error)?;
    let surface = match (road, gd_n0) {
        (Some(c), None) => ridehold_road::Road::from_class(
            c.parse::<ridehold_road::Iso8608Class>()
                .map_err(|e| value_error(format!("road: {e}")))?,
        ),
        (None, Some(g)) => {
            ridehold_road::Road::from_gd_n0(g).map_err(|e| value_error(format!("gd_n0: {e}")))?
        }
        (Some(_), Some(_)) => {
            return Err(value_error(
                "road: give either road (an ISO 8608 class) or gd_n0, not both",
            ))
        }
        (None, None) => return Err(value_error("road: give road (an ISO 8608 class) or gd_n0")),
    };
    if !(dx.is_finite() && dx > 0.0 && length.is_finite() && dx < length) {
        return Err(value_error(format!(
            "dx: must be positive and below the length, got dx = {}, length = {}",
            short(dx),
            short(length)
        )));
    }
    let band = band.unwrap_or((
        ridehold_road::ISO_BAND.0,
        ridehold_road::ISO_BAND.1.min(0.5 / dx),
    ));
    let profile = py
        .allow_threads(|| ridehold_road::synthesize_shaped(&surface, shape, length, dx, band, seed))
        .map_err(|e| value_error(e.to_string()))?;
    let count = ((length / dx + 1e-9).floor() as usize + 1).min(profile.heights.len());
    Ok(numpy::PyArray1::from_slice(py, &profile.heights[..count]))
}

/// A measured profile's ISO 8608 class and fitted waviness with their 95 % intervals, and the
/// coherence of two tracks: the dict of `ridehold road-fit --json` for the CSV at `path`
/// (`x,z` or `x,z_left,z_right` in metres, evenly spaced); with `cutoff`, the fit with a
/// low-frequency cut-off too (`road-fit --cutoff`).
#[pyfunction]
#[pyo3(signature = (path, cutoff=false))]
pub(crate) fn road_fit(
    py: Python<'_>,
    path: std::path::PathBuf,
    cutoff: bool,
) -> PyResult<PyObject> {
    let source = path.display().to_string();
    let profile = ridehold_scenario::profile_file::read_profile(&path).map_err(value_error)?;
    let (fits, coherence) =
        ridehold_scenario::road_fit_report::fit_tracks(&source, &profile, None, cutoff)
            .map_err(value_error)?;
    let report =
        ridehold_scenario::road_fit_report::road_fit_json(&source, &fits, coherence.as_deref());
    crate::convert::to_python(py, &report)
}
