//! What writing an output row costs per sample, best of N runs: the rates-in computer over 10^4
//! samples with every row written (decimation 1) against one row (decimation 10^9, the
//! mechanization alone), on the paper's triaxial ellipsoid and on WGS-84 (where the geodetic and
//! local-level columns are computed). It uses only the API that existed before issue 13, so the
//! same file times the commit before it in the same sitting (docs/benchmarks.md, "Output
//! columns of issue 13").
//!
//! `cargo run --release -p strapdown-core --example output_cost [-- RUNS]` (default 200).

use std::hint::black_box;
use std::time::Instant;
use strapdown_core::computer::{Decimator, NavigationComputer, NavigationConfig, OUTPUT_WIDTH};
use strapdown_core::earth::{EarthRotation, Ellipsoid};

const SAMPLES: usize = 10_000;

fn best_ns_per_sample(runs: usize, config: &NavigationConfig, decimation: usize) -> f64 {
    let t_s: Vec<f64> = (0..SAMPLES).map(|k| k as f64 * 1e-3).collect();
    let omega: Vec<[f64; 3]> = (0..SAMPLES)
        .map(|k| [0.01 * (k as f64 * 1e-3).sin(), 0.02, -0.005])
        .collect();
    let w = vec![[0.3, 9.81, -0.2]; SAMPLES];
    let mut rows = vec![[0.0; OUTPUT_WIDTH]; SAMPLES];
    let mut flags = vec![0; SAMPLES];
    let mut best = f64::INFINITY;
    for _ in 0..=runs {
        let start = Instant::now();
        let mut computer = NavigationComputer::new(config).expect("valid config");
        let written = computer
            .run_rates(
                &mut Decimator::new(decimation),
                &t_s,
                &omega,
                &w,
                &mut rows,
                &mut flags,
            )
            .expect("a valid run");
        black_box((written, &rows));
        best = best.min(start.elapsed().as_secs_f64() * 1e9 / SAMPLES as f64);
    }
    best
}

fn main() {
    let runs = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200);
    let paper = NavigationConfig::default();
    let wgs84 = NavigationConfig {
        ellipsoid: Ellipsoid::wgs84(),
        earth_rotation: EarthRotation::ON,
        ..NavigationConfig::default()
    };
    for (name, config) in [("paper (triaxial)", paper), ("wgs84", wgs84)] {
        let step = best_ns_per_sample(runs, &config, 1_000_000_000);
        let every = best_ns_per_sample(runs, &config, 1);
        println!(
            "{name}: mechanization {step:.1} ns/sample, every row written {every:.1} ns/sample, \
             a row costs {:.1} ns ({OUTPUT_WIDTH} columns)",
            every - step
        );
    }
}
