//! The exceptions of the package and the mapping of the library's errors onto them: a
//! `ValueError` for bad input, a `TypeError` for a value of another type, [`NumericalError`]
//! for a numerical refusal, [`Error`] for an optimiser that cannot answer, and the signal
//! handler's own exception for Ctrl-C. Every message has its long numbers written short.

use std::path::Path;

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyTypeError, PyValueError};
use pyo3::prelude::*;
use ridehold_optim::OptimError;
use ridehold_response::{ErrorKind, ResponseError};
use ridehold_scenario::report;
use ridehold_scenario::vehicle_file;
use ridehold_vehicle::Vehicle;

use crate::signals;

create_exception!(
    _ridehold,
    Error,
    PyException,
    "Base class of ridehold's own errors: a computation that cannot give an answer (an \
     infeasible constraint, an optimiser that failed). Bad input raises ValueError."
);
create_exception!(
    _ridehold,
    NumericalError,
    Error,
    "A numerical refusal: a result whose accuracy cannot be certified, an unstable system, \
     a value beyond double precision, an output without a stationary variance."
);

/// A `ValueError` with `message`, its long numbers written short ([`report::short_numbers`]).
pub(crate) fn value_error(message: impl AsRef<str>) -> PyErr {
    PyValueError::new_err(report::short_numbers(message.as_ref()))
}

/// A `TypeError` with `message`, its long numbers written short.
pub(crate) fn type_error(message: impl AsRef<str>) -> PyErr {
    PyTypeError::new_err(report::short_numbers(message.as_ref()))
}

/// A [`NumericalError`] with `message`, its long numbers written short.
pub(crate) fn numerical_error(message: impl AsRef<str>) -> PyErr {
    NumericalError::new_err(report::short_numbers(message.as_ref()))
}

/// An [`Error`] with `message`, its long numbers written short.
pub(crate) fn ridehold_error(message: impl AsRef<str>) -> PyErr {
    Error::new_err(report::short_numbers(message.as_ref()))
}

/// A road shape's error, naming the keyword (`waviness`, `cutoff`).
pub(crate) fn shape_error(e: ridehold_road::RoadError) -> PyErr {
    match e {
        ridehold_road::RoadError::OutOfRange {
            field,
            range,
            value,
        } => value_error(format!("{field}: must be {range}, got {value}")),
        e => value_error(format!("road: {e}")),
    }
}

/// Whether a response error is Python's `NumericalError`: a numerical refusal, or a quantity
/// that does not exist for a valid input (an unstable system, an output without a stationary
/// variance); anything else is bad input.
pub(crate) fn is_numerical(e: &ResponseError) -> bool {
    matches!(e.kind(), ErrorKind::Refusal | ErrorKind::NoSuchQuantity)
}

/// A response error as the exception the command line's message would be.
pub(crate) fn response_error(source: &Path, vehicle: &Vehicle, e: &ResponseError) -> PyErr {
    if matches!(e, ResponseError::Interrupted) {
        return signals::interrupted();
    }
    let message = vehicle_file::response_message(source, vehicle, e);
    if is_numerical(e) {
        numerical_error(message)
    } else {
        value_error(message)
    }
}

/// The command line's message for an optimiser error, naming Python's keyword arguments
/// (`vary`, `bounds`, `constraints`) where the command line names its flags.
pub(crate) fn python_message(e: OptimError) -> String {
    report::optim_message_in(e, &report::KEYWORDS)
}

/// An optimiser error, with the command line's one-line message.
pub(crate) fn optim_error(vehicle: &Vehicle, e: OptimError) -> PyErr {
    match &e {
        OptimError::Response(ResponseError::Interrupted) => signals::interrupted(),
        OptimError::Response(r) if is_numerical(r) => {
            let hint = vehicle_file::numerical_hint(vehicle, r);
            numerical_error(format!("{}{hint}", python_message(e)))
        }
        OptimError::Infeasible { .. } | OptimError::Stalled { .. } | OptimError::Solver(_) => {
            ridehold_error(python_message(e))
        }
        _ => value_error(python_message(e)),
    }
}
