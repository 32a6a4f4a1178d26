//! Values between Python and the library: a result's JSON as Python objects, a Python dict as
//! the TOML of a vehicle file.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::{ridehold_error, value_error};

/// JSON text to Python objects (dicts, lists, floats, strings), with the standard library.
pub(crate) fn to_python(py: Python<'_>, value: &serde_json::Value) -> PyResult<PyObject> {
    let text = serde_json::to_string(value)
        .map_err(|e| ridehold_error(format!("cannot format the result: {e}")))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// A Python dict as a TOML table: numbers, strings, nested dicts (the `[front]`, `[road]`
/// sections) and lists of dicts (the `[[case]]` tables, a case's `masses`).
pub(crate) fn to_toml(d: &Bound<'_, PyDict>, path: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| value_error(format!("{path}: keys must be strings")))?;
        let name = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        let value = if v.is_instance_of::<PyBool>() {
            return Err(value_error(format!(
                "{name}: expected a number or a string, found a bool"
            )));
        } else if v.is_instance_of::<PyInt>() || v.is_instance_of::<PyFloat>() {
            toml::Value::Float(v.extract::<f64>()?)
        } else if v.is_instance_of::<PyString>() {
            toml::Value::String(v.extract::<String>()?)
        } else if let Ok(inner) = v.downcast::<PyDict>() {
            toml::Value::Table(to_toml(inner, &name)?)
        } else if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
            let items = v
                .try_iter()?
                .enumerate()
                .map(|(i, item)| {
                    let item = item?;
                    let d = item
                        .downcast::<PyDict>()
                        .map_err(|_| value_error(format!("{name}[{i}]: expected a dict")))?;
                    Ok(toml::Value::Table(to_toml(d, &format!("{name}[{i}]"))?))
                })
                .collect::<PyResult<Vec<_>>>()?;
            toml::Value::Array(items)
        } else {
            // numpy scalars and other numbers
            match v.extract::<f64>() {
                Ok(x) => toml::Value::Float(x),
                Err(_) => {
                    return Err(value_error(format!(
                        "{name}: expected a number, a string, a dict or a list of dicts"
                    )))
                }
            }
        };
        t.insert(key, value);
    }
    Ok(t)
}
