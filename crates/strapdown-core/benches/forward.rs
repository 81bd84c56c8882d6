//! Criterion benchmark of the instruments' `full` forward model (issue 14) beside the
//! navigation chain it feeds, in one run: 10^4 samples at 1 kHz of the navigation benchmarks'
//! tumbling motion, given as samples (the cubic interpolation the Python layer uses).
//!
//! - `forward/full_physics`: the six instruments' angles by the `full` forward model;
//! - `forward/chain_full`: those angles → `full` compensation → attitude → navigation → gravity
//!   → planetocentric coordinates of every sample (the chain of `navigation` at `full`).
//!
//! The goal: `full_physics` at most 5× `chain_full` per sample.
//! `cargo bench -p strapdown-core --bench forward`.
//!
//! Both are timed in the thread's CPU time where Linux gives it (`/proc/thread-self/schedstat`,
//! ns), else in wall time: on a host shared with other jobs the thread's own time is what the
//! ratio means, the wall time also counts the time the thread waited for a core.

mod chain;

use chain::{ChainData, RATE_HZ, SAMPLES};
use core::hint::black_box;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::time::{Duration, Instant};
use strapdown_core::compensation::Level;
use strapdown_core::computer::AnglesComputer;
use strapdown_core::sensors::SampledMotion;
use strapdown_core::Vec3;

/// The motion's samples: ω, ω̇, W rows at the chain's times.
struct Samples {
    omega: Vec<[f64; 3]>,
    omega_dot: Vec<[f64; 3]>,
    w: Vec<[f64; 3]>,
}

impl Samples {
    fn new(t_s: &[f64]) -> Self {
        let at = |t: f64| chain::motion(t);
        Self {
            omega: t_s.iter().map(|&t| at(t).omega_b_rad_s.into()).collect(),
            omega_dot: t_s
                .iter()
                .map(|&t| at(t).omega_dot_b_rad_s2.into())
                .collect(),
            w: t_s.iter().map(|&t| at(t).w_b_m_s2.into()).collect(),
        }
    }
}

/// The `full` forward model's angles (β, φ) of `data.block` on the sampled motion.
fn forward(data: &ChainData, samples: &Samples) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let motion = SampledMotion::new(&data.t_s, &samples.omega, &samples.omega_dot, &samples.w)
        .expect("valid samples");
    let (beta, phi, _) =
        chain::common::forward_angles(&data.block, Level::Full, &|t| motion.at(t), &data.t_s);
    (beta, phi)
}

/// The chain at `full` on the angles; returns the sum of heights and latitudes.
fn chain_full(data: &ChainData, beta: &[[f64; 3]], phi: &[[f64; 3]]) -> f64 {
    let mut chain = AnglesComputer::new(&data.config, &data.block, Level::Full, 1.0 / RATE_HZ)
        .expect("valid chain");
    let mut height_sum_m = 0.0;
    for ((&t, b), p) in data.t_s.iter().zip(beta).zip(phi) {
        let stepped = chain
            .step_angles(t, &Vec3::from(*b), &Vec3::from(*p))
            .expect("a valid sample");
        if stepped.is_some() {
            let coordinates = chain.computer().planetocentric().expect("above ground");
            height_sum_m += coordinates.height_m + coordinates.latitude_rad;
        }
    }
    height_sum_m
}

/// This thread's CPU time (ns) so far, if the system gives it.
fn thread_cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// The time of `iterations` calls of `work`: thread CPU time, else wall time.
fn timed<T>(iterations: u64, work: impl Fn() -> T) -> Duration {
    let (cpu_start, wall_start) = (thread_cpu_ns(), Instant::now());
    for _ in 0..iterations {
        black_box(work());
    }
    match (cpu_start, thread_cpu_ns()) {
        (Some(start), Some(end)) => Duration::from_nanos(end.saturating_sub(start)),
        _ => wall_start.elapsed(),
    }
}

fn forward_beside_chain(c: &mut Criterion) {
    let data = ChainData::new();
    let samples = Samples::new(&data.t_s);
    let (beta, phi) = forward(&data, &samples);
    let mut group = c.benchmark_group("forward");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    group.bench_function("full_physics", |b| {
        b.iter_custom(|iterations| timed(iterations, || forward(&data, &samples)))
    });
    group.bench_function("chain_full", |b| {
        b.iter_custom(|iterations| timed(iterations, || chain_full(&data, &beta, &phi)))
    });
    group.finish();
}

criterion_group!(benches, forward_beside_chain);
criterion_main!(benches);
