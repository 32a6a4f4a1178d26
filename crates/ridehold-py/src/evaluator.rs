//! `ridehold.Evaluator`: J1, J2 (and the ISO 2631-1 total) of many designs at once, on rayon
//! threads with the GIL released.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;
use rayon::prelude::*;
use ridehold_response::{Engine, ResponseError};
use ridehold_vehicle::Vehicle;

use crate::args::cut;
use crate::{is_numerical, numerical_error, response_error, ridehold_error, value_error};

/// The time a block of rows may take before the next is not made larger: Python's signals are
/// checked between blocks, so Ctrl-C stops an evaluation within about twice this.
const BLOCK_TIME: Duration = Duration::from_millis(100);

/// The most rows in one block: the rayon overhead of a block is then negligible.
const MAX_BLOCK_ROWS: usize = 4096;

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
        values: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let values = rows_of(py, values, self.parameters.len())?;
        let view = values.as_array();
        let (rows, cols) = view.dim();
        if cols != self.parameters.len() {
            return Err(value_error(format!(
                "values: {cols} columns for the {} parameters {}",
                self.parameters.len(),
                self.parameters.join(", ")
            )));
        }
        let data: Vec<f64> = view.iter().copied().collect();
        let prototype = &self.evaluator;
        let weighted = self.weighted;
        let width = if weighted { 3 } else { 2 };
        let run = |block: &[f64]| -> Vec<Result<[f64; 3], ResponseError>> {
            block
                .par_chunks(cols)
                .map_init(
                    || prototype.clone(),
                    |ev, row| {
                        if weighted {
                            ev.response(row).map(|r| {
                                [r.j1, r.j2, r.iso2631.as_ref().map_or(f64::NAN, |w| w.total)]
                            })
                        } else {
                            ev.evaluate(row).map(|r| [r.j1, r.j2, 0.0])
                        }
                    },
                )
                .collect()
        };
        let pool = match self.threads {
            Some(n) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| ridehold_error(format!("cannot start {n} threads: {e}")))?,
            ),
            None => None,
        };
        let mut out = Vec::with_capacity(width * rows);
        // a block at a time, Python's signals checked between blocks (Ctrl-C): one row per
        // thread first, doubled while a block takes less than BLOCK_TIME
        let threads = pool
            .as_ref()
            .map_or_else(rayon::current_num_threads, |p| p.current_num_threads());
        let mut size = threads.max(1);
        let mut first = 0;
        while first < rows {
            let n = size.min(rows - first);
            let block = &data[first * cols..(first + n) * cols];
            let started = Instant::now();
            let results = py.allow_threads(|| match &pool {
                Some(p) => p.install(|| run(block)),
                None => run(block),
            });
            for (k, r) in results.into_iter().enumerate() {
                match r {
                    Ok(v) => out.extend(&v[..width]),
                    Err(e) => {
                        let err = response_error(&self.source, &self.vehicle, &e);
                        let message = format!("row {}: {}", first + k, err.value(py));
                        return Err(if is_numerical(&e) {
                            numerical_error(message)
                        } else {
                            value_error(message)
                        });
                    }
                }
            }
            py.check_signals()?;
            first += n;
            if started.elapsed() < BLOCK_TIME {
                size = (2 * size).min(MAX_BLOCK_ROWS);
            }
        }
        let array = Array2::from_shape_vec((rows, width), out)
            .map_err(|e| ridehold_error(format!("cannot shape the result: {e}")))?;
        Ok(array.into_pyarray(py))
    }
}

/// `values` as a readonly 2-D float64 array, converted by `numpy.asarray` (a list of rows, an
/// int array, a float32 array all become one).
///
/// # Errors
/// `ValueError` naming `values` and the shape expected for what does not convert or is not 2-D.
fn rows_of<'py>(
    py: Python<'py>,
    values: &Bound<'py, PyAny>,
    columns: usize,
) -> PyResult<PyReadonlyArray2<'py, f64>> {
    let expected = format!("values: expected a 2-D float64 array of shape (N, {columns})");
    let numpy = py.import("numpy")?;
    let float64 = numpy.getattr("float64")?;
    let array = numpy
        .call_method1("asarray", (values, float64))
        .map_err(|e| value_error(format!("{expected}: {}", cut(&e.value(py).to_string()))))?;
    let ndim: usize = array.getattr("ndim")?.extract()?;
    if ndim != 2 {
        let shape = array.getattr("shape")?.repr()?.to_string();
        return Err(value_error(format!("{expected}, got shape {shape}")));
    }
    let array = array
        .downcast_into::<PyArray2<f64>>()
        .map_err(|_| value_error(expected.clone()))?;
    array
        .try_readonly()
        .map_err(|_| value_error(format!("{expected} that is not being written")))
}
