//! The text of the CSV result files (`strapdown.outputs`, `trajectory.csv` and `errors.csv`):
//! rows of float64 numbers, each written as the shortest decimal that reads back as the same
//! float64 (Rust's `{:?}` of `f64`: `0.003`, not `0.0030000000000000001`; `1e-7`, `-0.0`,
//! `NaN`, `inf`), comma-separated, optionally followed by unsigned integer flag columns.
//! The CSV therefore holds exactly the float64 numbers of the MAT and NetCDF files.

use std::fmt::Write as _;

use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::errors::{detached, invalid};

/// The lines of `numbers` (N, K), C-contiguous float64, each followed by the row of `flags`
/// (N, J) uint32 when given (the flag columns: `flags`, and `instrument_flags` where a result
/// has them); every line ends with a newline. ASCII bytes.
#[pyfunction]
#[pyo3(signature = (numbers, flags=None))]
fn csv_rows<'py>(
    py: Python<'py>,
    numbers: PyReadonlyArray2<'py, f64>,
    flags: Option<PyReadonlyArray2<'py, u32>>,
) -> PyResult<Bound<'py, PyBytes>> {
    let shape = numbers.shape();
    let (rows, width) = (shape[0], shape[1]);
    let flat = numbers
        .as_slice()
        .map_err(|_| invalid("numbers must be a C-contiguous float64 array"))?;
    let flag_values = match &flags {
        Some(array) => {
            let values = array
                .as_slice()
                .map_err(|_| invalid("flags must be a C-contiguous uint32 array"))?;
            let (flag_rows, flag_width) = (array.shape()[0], array.shape()[1]);
            if flag_rows != rows || flag_width == 0 {
                return Err(invalid(format!(
                    "flags has shape ({flag_rows}, {flag_width}) but numbers has {rows} rows;                      give (N, J) with N = {rows} and J >= 1"
                )));
            }
            Some((values, flag_width))
        }
        None => None,
    };
    if width == 0 && flag_values.is_none() {
        return Err(invalid(
            "numbers has no columns and no flags are given: rows would be empty",
        ));
    }
    let text = detached(py, || format_rows(flat, width.max(1), flag_values, rows))?;
    Ok(PyBytes::new(py, text.as_bytes()))
}

fn format_rows(flat: &[f64], width: usize, flags: Option<(&[u32], usize)>, rows: usize) -> String {
    // About 20 characters a number; the exact size is not known before formatting.
    let mut text = String::with_capacity(flat.len() * 20 + flags.map_or(0, |f| f.0.len() * 4));
    for row in 0..rows {
        let values = flat.get(row * width..(row + 1) * width).unwrap_or(&[]);
        for (column, value) in values.iter().enumerate() {
            if column > 0 {
                text.push(',');
            }
            // Writing into a String cannot fail.
            let _ = write!(text, "{value:?}");
        }
        if let Some((flags, flag_width)) = flags {
            for (column, bits) in flags[row * flag_width..(row + 1) * flag_width]
                .iter()
                .enumerate()
            {
                if column > 0 || !values.is_empty() {
                    text.push(',');
                }
                let _ = write!(text, "{bits}");
            }
        }
        text.push('\n');
    }
    text
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(csv_rows, m)?)?;
    Ok(())
}
