//! Fuzz target: the navigation computer (blocks 3–7) fed arbitrary body rates and specific
//! forces at 1 kHz. It must never panic, and every row it writes either holds finite numbers or
//! carries a flag (a run may also stop with an error, the rows before staying valid).
#![no_main]

use libfuzzer_sys::fuzz_target;
use strapdown_core::computer::{
    Decimator, NavigationComputer, NavigationConfig, OUTPUT_FIELDS, OUTPUT_WIDTH,
};

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let values = common::floats(data);
    let samples = values.len() / 6;
    if samples == 0 {
        return;
    }
    let t_s: Vec<f64> = (0..samples).map(|k| k as f64 * 1e-3).collect();
    let omega: Vec<[f64; 3]> = values.chunks_exact(6).map(|v| [v[0], v[1], v[2]]).collect();
    let w: Vec<[f64; 3]> = values.chunks_exact(6).map(|v| [v[3], v[4], v[5]]).collect();
    let mut computer = NavigationComputer::new(&NavigationConfig::default()).unwrap();
    let mut decimator = Decimator::new(1);
    let mut rows = vec![[0.0; OUTPUT_WIDTH]; samples];
    let mut flags = vec![0u32; samples];
    let written = match computer.run_rates(&mut decimator, &t_s, &omega, &w, &mut rows, &mut flags)
    {
        Ok(written) => written,
        Err(stop) => stop.written,
    };
    // The geodetic columns are NaN by design on the default triaxial ellipsoid: not checked.
    let mut checked = [true; OUTPUT_WIDTH];
    let mut offset = 0;
    for (name, width, ..) in OUTPUT_FIELDS {
        if name.starts_with("geodetic_") {
            checked[offset..offset + width].fill(false);
        }
        offset += width;
    }
    for (row, row_flags) in rows.iter().zip(&flags).take(written) {
        let non_finite = row
            .iter()
            .zip(checked)
            .any(|(x, check)| check && !x.is_finite());
        assert!(
            !non_finite || *row_flags != 0,
            "a non-finite output without a flag: {row:?}"
        );
    }
});
