//! `ridehold.Evaluator`: J1, J2 (and the ISO 2631-1 total) of many designs at once, on rayon
//! threads with the GIL released.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;
use rayon::prelude::*;
use ridehold_optim::{constraint_names, Constraint};
use ridehold_response::{Engine, ResponseError, RideResponse};
use ridehold_vehicle::Vehicle;

use crate::args::cut;
use crate::{is_numerical, numerical_error, response_error, ridehold_error, value_error};

/// The most threads an evaluator takes: far beyond any machine's cores, short of a thread
/// count that exhausts the process.
pub(crate) const MAX_THREADS: usize = 1024;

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
    /// The outputs asked for beyond J1 and J2, one column each after them, measured as a
    /// constraint would measure them.
    pub(crate) outputs: Vec<(String, Constraint)>,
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

    /// The columns of `evaluate`'s output: `j1`, `j2`, `iso2631` when weighted, then the
    /// outputs asked for.
    #[getter]
    fn columns(&self) -> Vec<String> {
        let mut c = vec!["j1".to_string(), "j2".to_string()];
        if self.weighted {
            c.push("iso2631".to_string());
        }
        c.extend(self.outputs.iter().map(|(n, _)| n.clone()));
        c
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
        let outputs = &self.outputs;
        let width = if weighted { 3 } else { 2 } + outputs.len();
        let row_of = |r: &RideResponse| {
            let mut v = vec![r.j1, r.j2];
            if weighted {
                v.push(r.iso2631.as_ref().map_or(f64::NAN, |w| w.total));
            }
            v.extend(outputs.iter().map(|(_, c)| c.value(r)));
            v
        };
        let run = |block: &[f64]| -> Vec<Result<Vec<f64>, ResponseError>> {
            block
                .par_chunks(cols)
                .map_init(
                    || prototype.clone(),
                    |ev, row| {
                        if weighted || !outputs.is_empty() {
                            ev.response(row).map(|r| row_of(&r))
                        } else {
                            ev.evaluate(row).map(|r| vec![r.j1, r.j2])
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
                    Ok(v) => out.extend(v),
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

/// The outputs named for an evaluator's extra columns: any constrainable output (`j1`, `j2`,
/// `suspension_deflection.WHEEL` [m], `tyre_load.WHEEL` [N], `tyre_load_ratio.WHEEL`), each
/// measured as a constraint on it would be.
///
/// # Errors
/// `ValueError` naming `outputs` for an unknown name or one given twice.
pub(crate) fn outputs(
    vehicle: &Vehicle,
    names: Vec<String>,
) -> PyResult<Vec<(String, Constraint)>> {
    let mut out: Vec<(String, Constraint)> = Vec::with_capacity(names.len());
    for name in names {
        if out.iter().any(|(n, _)| *n == name) {
            return Err(value_error(format!(
                "outputs: {name:?} is given more than once; name each output once"
            )));
        }
        // the limit is not used: the constraint only measures the output
        let c = Constraint::new(vehicle, &name, 1.0).map_err(|_| {
            value_error(format!(
                "outputs: unknown output {:?}; the outputs are {}",
                cut(&name),
                constraint_names(vehicle).join(", ")
            ))
        })?;
        out.push((name, c));
    }
    Ok(out)
}

/// `values` as a readonly 2-D float64 array, converted by `numpy.asarray` (a list of rows, an
/// int array, a float32 array all become one); a 1-D array is a column of designs for a
/// one-parameter evaluator, or one design.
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
    let mut array = array;
    let mut ndim: usize = array.getattr("ndim")?.extract()?;
    if ndim == 1 {
        // a 1-D array: one value per design of a one-parameter evaluator, or one design
        let length: usize = array.getattr("size")?.extract()?;
        let shape = if columns == 1 {
            (length, 1)
        } else if length == columns {
            (1, columns)
        } else {
            return Err(value_error(format!(
                "{expected} (or 1-D: one design of {columns} values), got {length} values"
            )));
        };
        array = array.call_method1("reshape", shape)?;
        ndim = 2;
    }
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
