//! The text of the CSV result files (`strapdown.outputs`, `trajectory.csv` and `errors.csv`):
//! rows of float64 numbers, each written as the shortest decimal that reads back as the same
//! float64 (Rust's `{:?}` of `f64`: `0.003`, not `0.0030000000000000001`; `1e-7`, `-0.0`,
//! `NaN`, `inf`), comma-separated, optionally followed by an unsigned integer flags column.
//! The CSV therefore holds exactly the float64 numbers of the MAT and NetCDF files.

use std::fmt::Write as _;

use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::errors::{detached, invalid};

/// The lines of `numbers` (N, K), C-contiguous float64, each followed by `,flags[i]` when
/// `flags` (N,) uint32 is given; every line ends with a newline. ASCII bytes.
#[pyfunction]
#[pyo3(signature = (numbers, flags=None))]
fn csv_rows<'py>(
    py: Python<'py>,
    numbers: PyReadonlyArray2<'py, f64>,
    flags: Option<PyReadonlyArray1<'py, u32>>,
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
            if values.len() != rows {
                return Err(invalid(format!(
                    "flags has {} samples but numbers has {rows} rows; they must have the same \
                     length",
                    values.len()
                )));
            }
            Some(values)
        }
        None => None,
    };
    if width == 0 && flag_values.is_none() {
        return Err(invalid(
            "numbers has no columns and no flags are given: rows would be empty",
        ));
    }
    let text = detached(py, || format_rows(flat, width.max(1), flag_values))?;
    Ok(PyBytes::new(py, text.as_bytes()))
}

fn format_rows(flat: &[f64], width: usize, flags: Option<&[u32]>) -> String {
    // About 20 characters a number; the exact size is not known before formatting.
    let mut text = String::with_capacity(flat.len() * 20 + flags.map_or(0, |f| f.len() * 4));
    let rows = flags.map_or(flat.len() / width, <[u32]>::len);
    for row in 0..rows {
        let values = flat.get(row * width..(row + 1) * width).unwrap_or(&[]);
        for (column, value) in values.iter().enumerate() {
            if column > 0 {
                text.push(',');
            }
            // Writing into a String cannot fail.
            let _ = write!(text, "{value:?}");
        }
        if let Some(flags) = flags {
            if !values.is_empty() {
                text.push(',');
            }
            let _ = write!(text, "{}", flags[row]);
        }
        text.push('\n');
    }
    text
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(csv_rows, m)?)?;
    Ok(())
}
