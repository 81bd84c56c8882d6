//! Best-of-N timing of the navigation benchmarks' runs (the same functions criterion times in
//! `navigation` and `compensation`), for a host whose load comes in bursts: criterion's estimate
//! is a mean, which a burst pulls up, while the fastest of many runs is what the code costs when
//! it has the core to itself. Prints, per case (the compensation at each level, the
//! mechanization, the chain), the fastest and the median run in ns per sample; then how 8
//! independent mechanization runs scale from one thread to two, beside the same for a plain
//! arithmetic loop, the most any work can scale on the host (far below 2 for throughput-bound
//! work where the two vCPUs share a physical core, or while the host keeps one of them busy).
//!
//! `cargo bench -p strapdown-core --bench best_of [-- RUNS]` (default 300 runs of 10^4 samples).

mod chain;

use chain::{ChainData, SAMPLES};
use std::hint::black_box;
use std::time::Instant;
use strapdown_core::compensation::Level;

fn per_sample_ns(runs: usize, mut run: impl FnMut()) -> (f64, f64) {
    run(); // warm-up
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            run();
            start.elapsed().as_secs_f64() * 1e9 / SAMPLES as f64
        })
        .collect();
    times.sort_by(f64::total_cmp);
    (times[0], times[runs / 2])
}

/// The fastest of `runs` timings (s) of `work` on `threads` threads, each doing 8/threads runs.
fn fastest_on_threads(runs: usize, threads: usize, work: &(dyn Fn() + Sync)) -> f64 {
    (0..runs)
        .map(|_| {
            let start = Instant::now();
            std::thread::scope(|scope| {
                for _ in 0..threads {
                    scope.spawn(|| (0..8 / threads).for_each(|_| work()));
                }
            });
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Sixteen independent multiply-add chains, ~2 ms: arithmetic that keeps a core's ports busy
/// and touches no memory.
fn arithmetic_loop() {
    let mut lanes = [1.0_f64; 16];
    for step in 0..200_000_u32 {
        let increment = f64::from(step) * 1e-12;
        for lane in &mut lanes {
            *lane = *lane * 0.999_999_9 + increment;
        }
    }
    black_box(lanes);
}

fn main() {
    // cargo bench passes `--bench`; a number among the arguments sets the runs.
    let runs = std::env::args()
        .skip(1)
        .find_map(|argument| argument.parse::<usize>().ok())
        .filter(|&runs| runs > 0)
        .unwrap_or(300);
    let data = ChainData::new();
    println!("best of {runs} runs of {SAMPLES} samples at 1 kHz, ns per sample (fastest, median):");
    let cases: [(&str, &dyn Fn()); 6] = [
        ("compensation, paper, streaming", &|| {
            data.compensation();
        }),
        ("compensation, full, streaming", &|| {
            data.compensation_at(Level::Full);
        }),
        ("compensation, naive, streaming", &|| {
            data.compensation_at(Level::Naive);
        }),
        ("mechanization step", &|| {
            data.mechanization();
        }),
        ("mechanization step, increments", &|| {
            data.increments();
        }),
        ("full chain with coordinates", &|| {
            data.chain_with_coordinates();
        }),
    ];
    for (name, run) in cases {
        let (fastest, median) = per_sample_ns(runs, run);
        println!("  {name:<32} {fastest:7.1} {median:7.1}");
    }
    let scaling_runs = (runs / 10).max(1);
    println!("8 independent runs, 2 threads against 1 (fastest of {scaling_runs} each):");
    let scaling: [(&str, &(dyn Fn() + Sync)); 2] = [
        ("mechanization runs", &|| {
            data.mechanization();
        }),
        ("arithmetic loop (host ceiling)", &arithmetic_loop),
    ];
    for (name, work) in scaling {
        let one = fastest_on_threads(scaling_runs, 1, work);
        let two = fastest_on_threads(scaling_runs, 2, work);
        println!("  {name:<32} {:5.2}x", one / two);
    }
}
