//! `ridehold.Evaluator`: J1, J2 (and the ISO 2631-1 total) of many designs at once, on rayon
//! threads with the GIL released.

use std::path::PathBuf;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;
use ridehold_response::{Engine, ResponseError};
use ridehold_vehicle::Vehicle;

use crate::{is_numerical, response_error, Error, NumericalError};

/// J1 and J2 (and the ISO 2631-1 total) over chosen design parameters, for many designs at once.
#[pyclass(module = "ridehold", name = "Evaluator")]
pub(crate) struct PyEvaluator {
    pub(crate) evaluator: Engine<Vehicle>,
    /// Whether a third column holds the ISO 2631-1 weighted total.
    pub(crate) weighted: bool,
    pub(crate) vehicle: Vehicle,
    pub(crate) parameters: Vec<String>,
    pub(crate) threads: Option<usize>,
    pub(crate) source: PathBuf,
}

#[pymethods]
impl PyEvaluator {
    /// The free parameters, in the order of the columns of `evaluate`'s input.
    #[getter]
    fn parameters(&self) -> Vec<String> {
        self.parameters.clone()
    }

    /// J1 [m/s^2] and J2 [N] of every row of `values` (N x len(parameters), SI): an (N, 2)
    /// array, (N, 3) with the ISO 2631-1 weighted total [m/s^2] for a weighted evaluator.
    /// Releases the GIL and runs the rows in parallel.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        values: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let view = values.as_array();
        let (rows, cols) = view.dim();
        if cols != self.parameters.len() {
            return Err(PyValueError::new_err(format!(
                "values: {cols} columns for the {} parameters {}",
                self.parameters.len(),
                self.parameters.join(", ")
            )));
        }
        let data: Vec<f64> = view.iter().copied().collect();
        let prototype = &self.evaluator;
        let weighted = self.weighted;
        let width = if weighted { 3 } else { 2 };
        let run = || -> Vec<Result<[f64; 3], (usize, ResponseError)>> {
            data.par_chunks(cols.max(1))
                .enumerate()
                .map_init(
                    || prototype.clone(),
                    |ev, (i, row)| {
                        if weighted {
                            ev.response(row).map(|r| {
                                [r.j1, r.j2, r.iso2631.as_ref().map_or(f64::NAN, |w| w.total)]
                            })
                        } else {
                            ev.evaluate(row).map(|r| [r.j1, r.j2, 0.0])
                        }
                        .map_err(|e| (i, e))
                    },
                )
                .collect()
        };
        let results = py.allow_threads(|| -> PyResult<_> {
            Ok(match self.threads {
                Some(n) => rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| Error::new_err(format!("cannot start {n} threads: {e}")))?
                    .install(run),
                None => run(),
            })
        })?;
        let mut out = Vec::with_capacity(width * rows);
        for r in results {
            match r {
                Ok(v) => out.extend(&v[..width]),
                Err((i, e)) => {
                    let err = response_error(&self.source, &self.vehicle, &e);
                    let message = format!("row {i}: {}", err.value(py));
                    return Err(if is_numerical(&e) {
                        NumericalError::new_err(message)
                    } else {
                        PyValueError::new_err(message)
                    });
                }
            }
        }
        let array = Array2::from_shape_vec((rows, width), out)
            .map_err(|e| Error::new_err(format!("cannot shape the result: {e}")))?;
        Ok(array.into_pyarray(py))
    }
}
