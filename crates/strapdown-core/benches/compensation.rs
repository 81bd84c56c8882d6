//! Criterion benchmarks of the sensor block: the streaming compensation per sample at each level
//! (the targets on one core: `paper` under 150 ns, `full` under 250 ns) and the forward
//! model per output sample.

#[path = "../tests/common/mod.rs"]
mod common;

use core::hint::black_box;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use strapdown_core::compensation::{Level, StreamingCompensator};
use strapdown_core::sensors::{Motion, SensorBlock};
use strapdown_core::Vec3;

const SAMPLES: usize = 10_000;
const RATE_HZ: f64 = 1000.0;

/// Table 2 of the paper: the sensor-angle laws (rad) at t (s), by body axis.
fn table2(t: f64) -> (Vec3, Vec3) {
    (
        Vec3::new(
            0.1 * (0.8 * t).sin(),
            0.07 * t.sin(),
            0.13 * (0.2 * t).sin(),
        ),
        Vec3::new(
            0.05 * (2.0 * t).sin(),
            0.1 * (1.1 * t).sin(),
            (0.6 * t).sin(),
        ),
    )
}

fn compensation(c: &mut Criterion) {
    let block = SensorBlock::paper();
    let samples: Vec<(f64, Vec3, Vec3)> = (0..SAMPLES)
        .map(|i| {
            let t = i as f64 / RATE_HZ;
            let (beta, phi) = table2(t);
            (t, beta, phi)
        })
        .collect();
    let mut group = c.benchmark_group("compensation_per_sample");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    for level in Level::ALL {
        group.bench_function(level.name(), |b| {
            let mut compensator =
                StreamingCompensator::new(&block, level, 1.0 / RATE_HZ).expect("valid block");
            b.iter(|| {
                let mut sum = 0.0;
                for (t, beta, phi) in &samples {
                    if let Some(out) = compensator.push(*t, black_box(beta), black_box(phi)) {
                        sum += out.omega_b_rad_s.x + out.w_b_m_s2.x;
                    }
                }
                while let Some(out) = compensator.finish() {
                    sum += out.omega_b_rad_s.x;
                }
                black_box(sum)
            })
        });
    }
    group.finish();
}

fn forward(c: &mut Criterion) {
    let block = SensorBlock::paper();
    let n = 1000;
    let t_s: Vec<f64> = (0..n).map(|i| i as f64 / RATE_HZ).collect();
    let motion = |t: f64| Motion {
        omega_b_rad_s: Vec3::new(0.3 * (0.8 * t).sin(), 0.2 * (1.1 * t).cos(), 0.1),
        omega_dot_b_rad_s2: Vec3::new(0.24 * (0.8 * t).cos(), -0.22 * (1.1 * t).sin(), 0.0),
        w_b_m_s2: Vec3::new(9.8, 0.5 * t.cos(), -1.0),
    };
    let mut group = c.benchmark_group("forward_per_output_sample_1khz");
    group.throughput(Throughput::Elements(n as u64));
    for level in Level::ALL {
        group.bench_function(level.name(), |b| {
            b.iter(|| black_box(common::forward_angles(&block, level, &motion, &t_s).0[n - 1][0]))
        });
    }
    group.finish();
}

criterion_group!(benches, compensation, forward);
criterion_main!(benches);
