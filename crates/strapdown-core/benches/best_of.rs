//! Best-of-N timing of the navigation benchmarks' runs (the same functions criterion times in
//! `navigation`), for a host whose load comes in bursts: criterion's estimate is a mean, which a
//! burst pulls up, while the fastest of many runs is what the code costs when it has the core to
//! itself. Prints, per case, the fastest and the median run in ns per sample.
//!
//! `cargo bench -p strapdown-core --bench best_of [-- RUNS]` (default 300 runs of 10^4 samples).

mod chain;

use chain::{ChainData, SAMPLES};
use std::time::Instant;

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

fn main() {
    // cargo bench passes `--bench`; a number among the arguments sets the runs.
    let runs = std::env::args()
        .skip(1)
        .find_map(|argument| argument.parse::<usize>().ok())
        .filter(|&runs| runs > 0)
        .unwrap_or(300);
    let data = ChainData::new();
    println!("best of {runs} runs of {SAMPLES} samples at 1 kHz, ns per sample (fastest, median):");
    let cases: [(&str, &dyn Fn()); 3] = [
        ("compensation, paper, streaming", &|| {
            data.compensation();
        }),
        ("mechanization step", &|| {
            data.mechanization();
        }),
        ("full chain with coordinates", &|| {
            data.chain_with_coordinates();
        }),
    ];
    for (name, run) in cases {
        let (fastest, median) = per_sample_ns(runs, run);
        println!("  {name:<32} {fastest:7.1} {median:7.1}");
    }
}
