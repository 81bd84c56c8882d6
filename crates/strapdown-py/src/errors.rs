//! Errors across the boundary: one conversion per core error enum, each variant mapped to its
//! exception class of `strapdown.errors` (the way polars' `crates/polars-python/src/error.rs`
//! does), and running core code with the GIL released and panics caught.
//!
//! The matches are exhaustive on purpose: a new core variant does not compile until it is given
//! a class. Bad input is `InvalidInputError`, a computation that cannot go on `NumericalError`,
//! a broken internal contract `InternalError`.

use pyo3::exceptions::PyBaseException;
use pyo3::prelude::*;
use strapdown_core::compensation::CompensationError;
use strapdown_core::computer::ChainError;
use strapdown_core::earth::EarthError;
use strapdown_core::evaluation::EvaluationError;
use strapdown_core::navigation::NavigationError;
use strapdown_core::sensors::SensorError;
use strapdown_core::truth::TruthError;

pyo3::import_exception!(strapdown.errors, InvalidInputError);
pyo3::import_exception!(strapdown.errors, NumericalError);
pyo3::import_exception!(strapdown.errors, InternalError);
pyo3::import_exception!(strapdown.errors, RunStoppedError);

/// A bad-input error (`strapdown.errors.InvalidInputError`, a `ValueError`) raised by the binding
/// itself (shapes, names of options), not by the core.
pub fn invalid(message: impl Into<String>) -> PyErr {
    InvalidInputError::new_err(message.into())
}

/// The exception classes a core error can become.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Class {
    Invalid,
    Numerical,
    Internal,
}

impl Class {
    fn raise(self, message: String) -> PyErr {
        match self {
            Class::Invalid => InvalidInputError::new_err(message),
            Class::Numerical => NumericalError::new_err(message),
            Class::Internal => InternalError::new_err(format!(
                "internal error in strapdown's core (please report it): {message}"
            )),
        }
    }
}

fn sensor_class(error: &SensorError) -> Class {
    match error {
        SensorError::BadParameter { .. }
        | SensorError::BadArgument { .. }
        | SensorError::NotIncreasing { .. }
        | SensorError::LengthMismatch { .. } => Class::Invalid,
        SensorError::NonFiniteAngle { .. } => Class::Numerical,
    }
}

fn earth_class(error: &EarthError) -> Class {
    match error {
        EarthError::NonFinite { .. }
        | EarthError::BadAxis { .. }
        | EarthError::BadFlattening { .. }
        | EarthError::AtCentre { .. }
        | EarthError::NotBiaxial { .. }
        | EarthError::BadLatitude { .. }
        | EarthError::BelowCentre { .. }
        | EarthError::NeedsCoefficients { .. } => Class::Invalid,
    }
}

fn compensation_class(error: &CompensationError) -> Class {
    match error {
        CompensationError::Sensor(e) => sensor_class(e),
        CompensationError::BadSampleInterval { .. }
        | CompensationError::NonFiniteTime { .. }
        | CompensationError::NotIncreasing { .. }
        | CompensationError::UnevenTime { .. }
        | CompensationError::LengthMismatch { .. } => Class::Invalid,
        CompensationError::BadPart { .. } => Class::Internal,
    }
}

fn navigation_class(error: &NavigationError) -> Class {
    match error {
        NavigationError::Earth(e) => earth_class(e),
        NavigationError::NonFinite { .. }
        | NavigationError::TimeNotIncreasing { .. }
        | NavigationError::InitialPositionInsideEarth { .. }
        | NavigationError::BadRadiusLimit { .. }
        | NavigationError::LocalLevelUndefined { .. }
        | NavigationError::Conflicting { .. }
        | NavigationError::BadTimeConstant { .. }
        | NavigationError::AidingOff => Class::Invalid,
        NavigationError::Unrecoverable { .. }
        | NavigationError::Diverged { .. }
        | NavigationError::NonFiniteOutput { .. } => Class::Numerical,
    }
}

fn evaluation_class(error: &EvaluationError) -> Class {
    match error {
        EvaluationError::BadPickoff { .. }
        | EvaluationError::LengthMismatch { .. }
        | EvaluationError::OutOfStep { .. } => Class::Invalid,
    }
}

fn truth_class(error: &TruthError) -> Class {
    match error {
        TruthError::Earth(e) => earth_class(e),
        TruthError::NonFinite { .. }
        | TruthError::OutOfRange { .. }
        | TruthError::TimeOutsideSpan { .. }
        | TruthError::TooFewWaypoints { .. }
        | TruthError::LengthMismatch { .. }
        | TruthError::NotIncreasing { .. } => Class::Invalid,
    }
}

/// Any error of the core, converted into its Python exception by `From<CoreError> for PyErr`, so
/// that `?` on a core result raises the right class.
#[derive(Debug)]
pub enum CoreError {
    Sensor(SensorError),
    Earth(EarthError),
    Compensation(CompensationError),
    Navigation(NavigationError),
    Truth(TruthError),
    Evaluation(EvaluationError),
    /// An error with its context, e.g. the row it happened at: `"{context}: {error}"`.
    At(String, Box<CoreError>),
}

impl CoreError {
    /// The same error with `context` (e.g. `row 3`) in front of its message.
    pub fn at(context: impl Into<String>, error: impl Into<CoreError>) -> Self {
        CoreError::At(context.into(), Box::new(error.into()))
    }

    fn class_and_message(&self) -> (Class, String) {
        match self {
            CoreError::Sensor(e) => (sensor_class(e), e.to_string()),
            CoreError::Earth(e) => (earth_class(e), e.to_string()),
            CoreError::Compensation(e) => (compensation_class(e), e.to_string()),
            CoreError::Navigation(e) => (navigation_class(e), e.to_string()),
            CoreError::Truth(e) => (truth_class(e), e.to_string()),
            CoreError::Evaluation(e) => (evaluation_class(e), e.to_string()),
            CoreError::At(context, inner) => {
                let (class, message) = inner.class_and_message();
                (class, format!("{context}: {message}"))
            }
        }
    }
}

macro_rules! from_core {
    ($($variant:ident($error:ty)),*) => {
        $(impl From<$error> for CoreError {
            fn from(error: $error) -> Self {
                CoreError::$variant(error)
            }
        })*
    };
}

from_core!(
    Sensor(SensorError),
    Earth(EarthError),
    Compensation(CompensationError),
    Navigation(NavigationError),
    Truth(TruthError),
    Evaluation(EvaluationError)
);

impl From<ChainError> for CoreError {
    fn from(error: ChainError) -> Self {
        match error {
            ChainError::Compensation(e) => CoreError::Compensation(e),
            ChainError::Navigation(e) => CoreError::Navigation(e),
        }
    }
}

impl From<CoreError> for PyErr {
    fn from(error: CoreError) -> Self {
        let (class, message) = error.class_and_message();
        class.raise(message)
    }
}

/// The reason a navigation run stopped, as a `kind` name for `RunStoppedError.kind`, and the
/// time of the sample (s) where the error knows it.
fn stop_reason(error: &NavigationError) -> (&'static str, f64) {
    match *error {
        NavigationError::Earth(_) => ("earth", f64::NAN),
        NavigationError::NonFinite { .. } => ("non-finite", f64::NAN),
        NavigationError::TimeNotIncreasing { t_s, .. } => ("time-not-increasing", t_s),
        NavigationError::InitialPositionInsideEarth { .. } => {
            ("initial-position-inside-earth", f64::NAN)
        }
        NavigationError::BadRadiusLimit { .. } => ("bad-radius-limit", f64::NAN),
        NavigationError::LocalLevelUndefined { .. } => ("local-level-undefined", f64::NAN),
        NavigationError::Conflicting { .. } => ("conflicting", f64::NAN),
        NavigationError::BadTimeConstant { .. } => ("bad-time-constant", f64::NAN),
        NavigationError::AidingOff => ("aiding-off", f64::NAN),
        NavigationError::Unrecoverable { t_s, .. } => ("unrecoverable", t_s),
        NavigationError::Diverged { t_s, .. } => ("diverged", t_s),
        NavigationError::NonFiniteOutput { t_s, .. } => ("non-finite-output", t_s),
    }
}

/// The exception of a run that stopped at input sample `sample` (of time stamp `time_s` when the
/// caller has it, else the time the error names): a `RunStoppedError` carrying `kind`, `sample`
/// and `time_s` (the caller attaches `partial`) when the computation could not go on, otherwise
/// the error's own class (bad input met mid-run).
pub fn run_stopped(
    py: Python<'_>,
    error: &NavigationError,
    sample: usize,
    time_s: Option<f64>,
) -> Py<PyBaseException> {
    let message = format!("sample {sample}: {error}");
    let (kind, error_time_s) = stop_reason(error);
    let time_s = time_s.unwrap_or(error_time_s);
    let err = match navigation_class(error) {
        Class::Numerical => RunStoppedError::new_err((message, py.None(), kind, sample, time_s)),
        class => class.raise(message),
    };
    err.into_value(py)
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
            Class::Internal.raise(message)
        })
}
