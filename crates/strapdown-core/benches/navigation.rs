//! Criterion benchmarks of the navigation computer: the mechanization step alone (rates in), the
//! full chain (angles → `paper` compensation → attitude → navigation → gravity → coordinates)
//! with the planetocentric coordinates of every sample, with every output column of every sample
//! written out and with all of them written at 100 Hz, and independent runs on one and two
//! threads.

#[path = "../tests/common/mod.rs"]
mod common;

use core::hint::black_box;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use strapdown_core::compensation::{Level, StreamingCompensator};
use strapdown_core::computer::{
    AnglesComputer, Decimator, NavigationComputer, NavigationConfig, OUTPUT_WIDTH,
};
use strapdown_core::sensors::{Motion, SensorBlock};
use strapdown_core::Vec3;

const SAMPLES: usize = 10_000;
const RATE_HZ: f64 = 1000.0;

fn motion(t: f64) -> Motion {
    Motion {
        omega_b_rad_s: Vec3::new(
            0.1 * (0.8 * t).sin(),
            0.07 * t.cos(),
            0.13 * (0.2 * t).sin(),
        ),
        omega_dot_b_rad_s2: Vec3::new(
            0.08 * (0.8 * t).cos(),
            -0.07 * t.sin(),
            0.026 * (0.2 * t).cos(),
        ),
        w_b_m_s2: Vec3::new(
            0.5 * (0.6 * t).sin(),
            9.8 + 0.2 * t.cos(),
            0.3 * (1.1 * t).sin(),
        ),
    }
}

fn rates() -> (Vec<f64>, Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let t: Vec<f64> = (0..SAMPLES).map(|k| k as f64 / RATE_HZ).collect();
    let omega = t.iter().map(|&t| motion(t).omega_b_rad_s.into()).collect();
    let w = t.iter().map(|&t| motion(t).w_b_m_s2.into()).collect();
    (t, omega, w)
}

fn mechanization(c: &mut Criterion) {
    let (t, omega, w) = rates();
    let config = NavigationConfig::default();
    let mut group = c.benchmark_group("navigation");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    group.bench_function("mechanization_step", |b| {
        b.iter(|| {
            let mut computer = NavigationComputer::new(&config).expect("valid config");
            for ((&t, omega), w) in t.iter().zip(&omega).zip(&w) {
                computer
                    .step_rates(t, &Vec3::from(*omega), &Vec3::from(*w))
                    .expect("finite samples");
            }
            black_box(computer.state().r_i_m)
        })
    });
    group.bench_function("rates_with_outputs", |b| {
        let mut rows = vec![[0.0; OUTPUT_WIDTH]; SAMPLES];
        let mut flags = vec![0; SAMPLES];
        b.iter(|| {
            let mut computer = NavigationComputer::new(&config).expect("valid config");
            let mut decimator = Decimator::new(1);
            computer
                .run_rates(&mut decimator, &t, &omega, &w, &mut rows, &mut flags)
                .expect("a valid run")
        })
    });
    group.finish();
}

fn full_chain(c: &mut Criterion) {
    let block = SensorBlock::paper();
    let t: Vec<f64> = (0..SAMPLES).map(|k| k as f64 / RATE_HZ).collect();
    let (beta, phi, _) = common::forward_angles(&block, Level::Paper, &motion, &t);
    let config = NavigationConfig::default();
    let mut rows = vec![[0.0; OUTPUT_WIDTH]; SAMPLES];
    let mut flags = vec![0; SAMPLES];
    let mut group = c.benchmark_group("navigation");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    // The compensation alone, to show how the chain's time divides.
    group.bench_function("compensation_paper_only", |b| {
        b.iter(|| {
            let mut compensator =
                StreamingCompensator::new(&block, Level::Paper, 1.0 / RATE_HZ).expect("valid");
            let mut last = None;
            for ((&t, beta), phi) in t.iter().zip(&beta).zip(&phi) {
                last = compensator
                    .push(t, &Vec3::from(*beta), &Vec3::from(*phi))
                    .or(last);
            }
            black_box(last)
        })
    });
    // The chain: every sample through every block, its coordinates included.
    group.bench_function("full_chain_paper_coordinates", |b| {
        b.iter(|| {
            let mut chain = AnglesComputer::new(&config, &block, Level::Paper, 1.0 / RATE_HZ)
                .expect("valid chain");
            let mut height_sum_m = 0.0;
            for ((&t, beta), phi) in t.iter().zip(&beta).zip(&phi) {
                let stepped = chain
                    .step_angles(t, &Vec3::from(*beta), &Vec3::from(*phi))
                    .expect("a valid sample");
                if stepped.is_some() {
                    let coordinates = chain.computer().planetocentric().expect("above ground");
                    height_sum_m += coordinates.height_m + coordinates.latitude_rad;
                }
            }
            black_box(height_sum_m)
        })
    });
    // All 31 output columns (Euler angles, a_I, v_rel, geodetic, …), every sample or at 100 Hz.
    for (name, decimation) in [
        ("full_chain_paper", 1),
        ("full_chain_paper_outputs_100hz", 10),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut chain = AnglesComputer::new(&config, &block, Level::Paper, 1.0 / RATE_HZ)
                    .expect("valid chain");
                let mut decimator = Decimator::new(decimation);
                let written = chain
                    .run_angles(&mut decimator, &t, &beta, &phi, &mut rows, &mut flags)
                    .expect("a valid run");
                written
                    + chain
                        .finish(&mut decimator, &mut rows[written..], &mut flags[written..])
                        .expect("a valid tail")
            })
        });
    }
    group.finish();
}

fn threads(c: &mut Criterion) {
    // The same total work, 8 independent mechanization runs, on one thread and on two.
    let (t, omega, w) = rates();
    let config = NavigationConfig::default();
    let run = || {
        let mut computer = NavigationComputer::new(&config).expect("valid config");
        for ((&t, omega), w) in t.iter().zip(&omega).zip(&w) {
            computer
                .step_rates(t, &Vec3::from(*omega), &Vec3::from(*w))
                .expect("finite samples");
        }
        black_box(computer.state().r_i_m);
    };
    let mut group = c.benchmark_group("batch_8_runs");
    group.throughput(Throughput::Elements(8 * SAMPLES as u64));
    for thread_count in [1, 2] {
        group.bench_function(format!("{thread_count}_threads"), |b| {
            b.iter(|| {
                std::thread::scope(|scope| {
                    for _ in 0..thread_count {
                        scope.spawn(|| {
                            for _ in 0..8 / thread_count {
                                run();
                            }
                        });
                    }
                })
            })
        });
    }
    group.finish();
}

criterion_group!(benches, mechanization, full_chain, threads);
criterion_main!(benches);
