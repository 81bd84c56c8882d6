//! `strapdown._core`: the thin PyO3 layer over `strapdown-core`.
//!
//! Whole arrays cross the boundary: float64 numpy arrays of shape (N, 3) or (N,), checked here
//! for shape and finiteness, computed with the GIL released. Every error is mapped to the
//! exception hierarchy of `strapdown.errors`; a panic is caught and reported as
//! `strapdown.errors.InternalError`, never as a Rust panic.

mod arrays;
mod boundary;
mod earth;
mod errors;
mod forward_stream;
mod montecarlo;
mod navigation;
mod sensors;
mod text;
mod truth;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    earth::register(m)?;
    forward_stream::register(m)?;
    montecarlo::register(m)?;
    navigation::register(m)?;
    sensors::register(m)?;
    text::register(m)?;
    truth::register(m)?;
    Ok(())
}
