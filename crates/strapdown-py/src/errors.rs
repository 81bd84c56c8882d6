//! The exception types of `strapdown.errors`, and running core code with the GIL released and
//! panics caught.

use pyo3::prelude::*;

pyo3::import_exception!(strapdown.errors, InvalidInputError);
pyo3::import_exception!(strapdown.errors, NumericalError);
pyo3::import_exception!(strapdown.errors, InternalError);

/// A bad-input error (`strapdown.errors.InvalidInputError`, a `ValueError`).
pub fn invalid(message: impl Into<String>) -> PyErr {
    InvalidInputError::new_err(message.into())
}

/// Runs `work` with the GIL released. A panic inside it becomes `InternalError` with the panic's
/// message instead of reaching Python as a `PanicException`.
pub fn detached<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)))
        .map_err(|payload| {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            InternalError::new_err(format!(
                "internal error in strapdown's core (please report it): {message}"
            ))
        })
}
