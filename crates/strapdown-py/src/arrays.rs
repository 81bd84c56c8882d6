//! Shape- and finiteness-checked views of numpy arrays, and numpy arrays from computed rows.

use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

use crate::errors::invalid;

/// The rows of a C-contiguous float64 array of shape (N, 3), every value finite.
pub fn rows3<'a>(array: &'a PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<&'a [[f64; 3]]> {
    let rows = rows3_allowing_nan(array, name)?;
    check_finite(rows.as_flattened(), name, 3)?;
    Ok(rows)
}

/// The rows of a C-contiguous float64 array of shape (N, 3) whose values may be NaN or infinite
/// (for callers that flag such samples instead of refusing them).
pub fn rows3_allowing_nan<'a>(
    array: &'a PyReadonlyArray2<'_, f64>,
    name: &str,
) -> PyResult<&'a [[f64; 3]]> {
    let shape = array.shape();
    if shape[1] != 3 {
        return Err(invalid(format!(
            "{name} must have shape (N, 3), got ({}, {})",
            shape[0], shape[1]
        )));
    }
    let flat = array
        .as_slice()
        .map_err(|_| invalid(format!("{name} must be a C-contiguous float64 array")))?;
    Ok(flat.as_chunks::<3>().0)
}

/// A C-contiguous float64 array of shape (N,), every value finite.
pub fn column<'a>(array: &'a PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    let flat = array
        .as_slice()
        .map_err(|_| invalid(format!("{name} must be a C-contiguous float64 array")))?;
    check_finite(flat, name, 1)?;
    Ok(flat)
}

/// Fails unless `columns` all have the length of the first one.
pub fn same_length(columns: &[(&str, usize)]) -> PyResult<usize> {
    let (first_name, n) = columns[0];
    for &(name, len) in &columns[1..] {
        if len != n {
            return Err(invalid(format!(
                "{name} has {len} samples but {first_name} has {n}; they must have the same length"
            )));
        }
    }
    Ok(n)
}

fn check_finite(flat: &[f64], name: &str, width: usize) -> PyResult<()> {
    match flat.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) if width == 1 => Err(invalid(format!(
            "{name}[{index}] is {}; every value must be finite",
            flat[index]
        ))),
        Some(index) => Err(invalid(format!(
            "{name}[{}, {}] is {}; every value must be finite",
            index / width,
            index % width,
            flat[index]
        ))),
    }
}

/// An (N, 3) numpy array holding `rows`.
pub fn rows3_to_numpy(py: Python<'_>, rows: Vec<[f64; 3]>) -> Bound<'_, PyArray2<f64>> {
    let n = rows.len();
    Array2::from_shape_vec((n, 3), rows.into_flattened())
        .expect("n rows of 3 fill an (n, 3) array")
        .into_pyarray(py)
}

/// An (N,) numpy array holding `values`.
pub fn column_to_numpy(py: Python<'_>, values: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    values.into_pyarray(py)
}
