//! Fuzz target: the streaming compensation (blocks 1–2) of the paper's block at each level, fed
//! arbitrary deflection angles at 1 kHz. It must never panic, and every sample it gives out
//! either holds finite ω, ω̇ and W or carries a flag.
#![no_main]

use libfuzzer_sys::fuzz_target;
use strapdown_core::compensation::{Level, StreamingCompensator};
use strapdown_core::sensors::SensorBlock;
use strapdown_core::Vec3;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let Some((&selector, rest)) = data.split_first() else {
        return;
    };
    let level = [Level::Naive, Level::Paper, Level::Full][usize::from(selector % 3)];
    let values = common::floats(rest);
    let mut compensator = StreamingCompensator::new(&SensorBlock::paper(), level, 1e-3).unwrap();
    let check = |sample: strapdown_core::compensation::CompensatedSample| {
        let finite = [
            sample.omega_b_rad_s,
            sample.omega_dot_b_rad_s2,
            sample.w_b_m_s2,
        ]
        .iter()
        .all(|v| v.iter().all(|x| x.is_finite()));
        assert!(
            finite || sample.flags != 0,
            "a non-finite sample without a flag"
        );
    };
    for (k, v) in values.chunks_exact(6).enumerate() {
        let beta = Vec3::new(v[0], v[1], v[2]);
        let phi = Vec3::new(v[3], v[4], v[5]);
        if let Some(sample) = compensator.push(k as f64 * 1e-3, &beta, &phi) {
            check(sample);
        }
    }
    while let Some(sample) = compensator.finish() {
        check(sample);
    }
});
