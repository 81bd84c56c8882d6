//! Real-time figures of the C ABI (issue 16): the time of every `strapdown_step_angles` /
//! `strapdown_step_rates` call over 10^7 samples of the paper's Table 2 angles at 1 kHz (runs of
//! 60 s, the paper's duration, each after a reset), as
//! p50, p99.9 and max, so that a real-time budget can be set from the worst case rather than
//! the median. `cargo bench -p strapdown-ffi --bench realtime [-- SAMPLES]`; the results of the
//! project's machine are in docs/benchmarks.md ("C library and FMUs").

use std::hint::black_box;
use std::time::Instant;

use strapdown::{
    strapdown_create, strapdown_destroy, strapdown_latency_samples, strapdown_params_default,
    strapdown_params_set, strapdown_reset, strapdown_step_angles, strapdown_step_rates,
    StrapdownComputer, StrapdownParams, StrapdownState, STRAPDOWN_OK,
};

/// Samples of one 60 s run at 1 kHz.
const RUN_SAMPLES: usize = 60_000;

fn table2(t_s: f64) -> ([f64; 3], [f64; 3]) {
    (
        [
            0.1 * (0.8 * t_s).sin(),
            0.07 * t_s.sin(),
            0.13 * (0.2 * t_s).sin(),
        ],
        [
            0.05 * (2.0 * t_s).sin(),
            0.1 * (1.1 * t_s).sin(),
            (0.6 * t_s).sin(),
        ],
    )
}

fn percentile(sorted_ns: &[u32], fraction: f64) -> u32 {
    sorted_ns[((sorted_ns.len() - 1) as f64 * fraction).round() as usize]
}

fn run(label: &str, settings: &[(&str, f64)], samples: usize) {
    let mut params = std::mem::MaybeUninit::<StrapdownParams>::uninit();
    let mut computer: *mut StrapdownComputer = std::ptr::null_mut();
    // SAFETY: valid pointers; the names are NUL-terminated.
    unsafe {
        assert_eq!(strapdown_params_default(params.as_mut_ptr()), STRAPDOWN_OK);
        for (name, value) in settings {
            let name = std::ffi::CString::new(*name).unwrap();
            assert_eq!(
                strapdown_params_set(params.as_mut_ptr(), name.as_ptr(), *value),
                STRAPDOWN_OK
            );
        }
        assert_eq!(
            strapdown_create(params.as_ptr(), &mut computer),
            STRAPDOWN_OK
        );
    }
    let rates_in = settings
        .iter()
        .any(|(name, value)| *name == "input" && *value == 1.0);
    let mut times_ns = vec![0_u32; samples];
    let mut state = std::mem::MaybeUninit::<StrapdownState>::uninit();
    let mut ready = 0_i32;
    for (i, slot) in times_ns.iter_mut().enumerate() {
        // Table 2's motion is a 60 s scenario (longer, the vehicle falls back to the Earth):
        // the samples are runs of 60 s, each after a reset (not timed).
        let k = i % RUN_SAMPLES;
        if k == 0 && i > 0 {
            // SAFETY: a live computer.
            assert_eq!(unsafe { strapdown_reset(computer) }, STRAPDOWN_OK);
        }
        let t_s = k as f64 * 1e-3;
        let (first, second) = if rates_in {
            // A coning-like motion: ω and W of the size the paper's angles give.
            (
                [0.2 * (0.8 * t_s).sin(), 0.3 * t_s.cos(), 0.1],
                [0.5 * (2.0 * t_s).sin(), 9.8, 0.3 * (0.6 * t_s).cos()],
            )
        } else {
            table2(t_s)
        };
        let start = Instant::now();
        // SAFETY: a live computer and valid pointers.
        let status = unsafe {
            if rates_in {
                strapdown_step_rates(
                    computer,
                    t_s,
                    first.as_ptr(),
                    second.as_ptr(),
                    state.as_mut_ptr(),
                )
            } else {
                strapdown_step_angles(
                    computer,
                    t_s,
                    first.as_ptr(),
                    second.as_ptr(),
                    state.as_mut_ptr(),
                    &mut ready,
                )
            }
        };
        *slot = start.elapsed().as_nanos().min(u128::from(u32::MAX)) as u32;
        assert_eq!(black_box(status), STRAPDOWN_OK, "sample {i}");
    }
    // SAFETY: made by strapdown_create.
    let latency = unsafe { strapdown_latency_samples(computer) };
    unsafe { strapdown_destroy(computer) };
    times_ns.sort_unstable();
    let mean = times_ns.iter().map(|&t| f64::from(t)).sum::<f64>() / samples as f64;
    println!(
        "| {label} | {samples} | {latency} | {} | {} | {} | {} | {mean:.0} |",
        percentile(&times_ns, 0.5),
        percentile(&times_ns, 0.999),
        percentile(&times_ns, 0.999_99),
        times_ns[samples - 1],
    );
}

fn main() {
    let samples = std::env::args()
        .skip(1)
        .find_map(|a| a.parse::<usize>().ok())
        .unwrap_or(10_000_000);
    println!("| chain | samples | latency (samples) | p50 (ns) | p99.9 (ns) | p99.999 (ns) | max (ns) | mean (ns) |");
    println!("|---|---|---|---|---|---|---|---|");
    run("angles in, level paper", &[("level", 1.0)], samples);
    run("angles in, level full", &[("level", 2.0)], samples);
    run("rates in", &[("input", 1.0)], samples);
}
