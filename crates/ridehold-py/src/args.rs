//! Python arguments as numbers and counts, with the keyword in every refusal.
//!
//! pyo3's own conversions raise `OverflowError` for `10**400` or a negative count, accept
//! `True` as 1.0 and name Rust types in their messages. These take any Python or numpy number
//! but a bool, and raise a `ValueError` naming the keyword for a value out of range and a
//! `TypeError` naming it for a value of another type.

use pyo3::exceptions::PyOverflowError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyString};

use crate::{type_error, value_error};

/// The longest piece of a value echoed in a message [characters].
const ECHO: usize = 40;

/// `text` cut to [`ECHO`] characters, for a message.
pub(crate) fn cut(text: &str) -> String {
    if text.chars().count() <= ECHO {
        text.to_string()
    } else {
        let head: String = text.chars().take(ECHO).collect();
        format!("{head}...")
    }
}

/// `value`'s `repr`, [`cut`].
fn echo(value: &Bound<'_, PyAny>) -> String {
    cut(&value
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into()))
}

/// Whether `value` is a Python or numpy bool.
fn is_bool(value: &Bound<'_, PyAny>) -> bool {
    value.is_instance_of::<PyBool>()
        || value
            .get_type()
            .name()
            .is_ok_and(|n| n.to_string().starts_with("bool"))
}

/// A real number: an int or a float (Python's or numpy's), not a bool.
///
/// # Errors
/// `TypeError` for another type, `ValueError` for an int beyond double precision.
pub(crate) fn real(field: &str, value: &Bound<'_, PyAny>) -> PyResult<f64> {
    if is_bool(value) {
        return Err(type_error(format!(
            "{field}: expected a number, got a bool"
        )));
    }
    value.extract::<f64>().map_err(|e| {
        if e.is_instance_of::<PyOverflowError>(value.py()) {
            value_error(format!(
                "{field}: {} is beyond double precision (about 1.8e308)",
                echo(value)
            ))
        } else {
            type_error(format!("{field}: expected a number, got {}", echo(value)))
        }
    })
}

/// [`real`] of an argument that may be `None`.
///
/// # Errors
/// Those of [`real`].
pub(crate) fn optional_real(
    field: &str,
    value: Option<&Bound<'_, PyAny>>,
) -> PyResult<Option<f64>> {
    match value {
        Some(v) if !v.is_none() => real(field, v).map(Some),
        _ => Ok(None),
    }
}

/// A whole number in `min..=max`: an int (Python's or numpy's), not a bool or a float.
///
/// # Errors
/// `TypeError` for another type, `ValueError` outside the range.
pub(crate) fn count(field: &str, value: &Bound<'_, PyAny>, min: u64, max: u64) -> PyResult<u64> {
    let out_of_range = || {
        value_error(format!(
            "{field}: must be a whole number from {min} to {max}, got {}",
            echo(value)
        ))
    };
    if is_bool(value) || value.is_instance_of::<PyFloat>() {
        return Err(type_error(format!(
            "{field}: expected a whole number, got {}",
            echo(value)
        )));
    }
    match value.extract::<u64>() {
        Ok(n) if (min..=max).contains(&n) => Ok(n),
        Ok(_) => Err(out_of_range()),
        Err(e) if e.is_instance_of::<PyOverflowError>(value.py()) => Err(out_of_range()),
        Err(_) => Err(type_error(format!(
            "{field}: expected a whole number, got {}",
            echo(value)
        ))),
    }
}

/// A sequence of real numbers (a list, a tuple, a numpy array), each as [`real`] names it:
/// `field[i]`. At most `max` of them.
///
/// # Errors
/// `TypeError` for a string or a value that is not a sequence, those of [`real`], and
/// `ValueError` for more than `max` values.
pub(crate) fn reals(field: &str, value: &Bound<'_, PyAny>, max: usize) -> PyResult<Vec<f64>> {
    if value.is_instance_of::<PyString>() || value.is_instance_of::<PyDict>() {
        return Err(type_error(format!(
            "{field}: expected a sequence of numbers, got {}",
            echo(value)
        )));
    }
    let items = value.try_iter().map_err(|_| {
        type_error(format!(
            "{field}: expected a sequence of numbers, got {}",
            echo(value)
        ))
    })?;
    let mut out = Vec::new();
    for (i, item) in items.enumerate() {
        if i == max {
            return Err(value_error(format!("{field}: give at most {max} values")));
        }
        out.push(real(&format!("{field}[{i}]"), &item?)?);
    }
    Ok(out)
}
