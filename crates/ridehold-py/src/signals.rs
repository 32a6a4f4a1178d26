//! Ctrl-C during long work: the library's [`Interrupt`] as a check of Python's signals.
//!
//! Long calls run with the GIL released; Python runs its signal handlers only when a thread
//! holding the GIL asks. [`interrupt`] asks, from the calling thread, at most every
//! [`CHECK_EVERY_MS`] milliseconds, and keeps the handler's exception (`KeyboardInterrupt`) to
//! be raised when the work has stopped ([`interrupted`]).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::Instant;

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use ridehold_response::Interrupt;

/// The least time between two checks of Python's signals [ms]: well within the second a
/// user waits after Ctrl-C, and rare enough that taking the GIL costs nothing measurable.
pub(crate) const CHECK_EVERY_MS: u64 = 50;

/// The exception a signal handler raised, until the interrupted call raises it.
static PENDING: Mutex<Option<PyErr>> = Mutex::new(None);

/// Milliseconds since the first check, at the last check.
static LAST_CHECK: AtomicU64 = AtomicU64::new(0);

/// Whether a signal handler raised (Ctrl-C), checked at most every [`CHECK_EVERY_MS`].
fn signalled() -> bool {
    static START: OnceLock<Instant> = OnceLock::new();
    let now = START.get_or_init(Instant::now).elapsed().as_millis() as u64;
    if now.saturating_sub(LAST_CHECK.load(Ordering::Relaxed)) < CHECK_EVERY_MS {
        return false;
    }
    LAST_CHECK.store(now, Ordering::Relaxed);
    Python::with_gil(|py| match py.check_signals() {
        Ok(()) => false,
        Err(e) => {
            if let Ok(mut pending) = PENDING.lock() {
                *pending = Some(e);
            }
            true
        }
    })
}

/// The library's interrupt for long work started from Python.
pub(crate) fn interrupt() -> Interrupt {
    Interrupt(signalled)
}

/// The exception to raise for work stopped by [`interrupt`]: the signal handler's own.
pub(crate) fn interrupted() -> PyErr {
    PENDING
        .lock()
        .ok()
        .and_then(|mut p| p.take())
        .unwrap_or_else(|| PyKeyboardInterrupt::new_err(""))
}
