//! Criterion benchmarks of the navigation computer: the mechanization step alone (rates in), the
//! full chain (angles → `paper` compensation → attitude → navigation → gravity → coordinates)
//! with the planetocentric coordinates of every sample, with every output column of every sample
//! written out and with all of them written at 100 Hz, and independent runs on one and two
//! threads.

mod chain;

use chain::{ChainData, SAMPLES};
use core::hint::black_box;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use strapdown_core::compensation::Level;
use strapdown_core::computer::{AnglesComputer, Decimator, NavigationComputer, OUTPUT_WIDTH};

fn mechanization(c: &mut Criterion) {
    let data = ChainData::new();
    let mut group = c.benchmark_group("navigation");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    group.bench_function("mechanization_step", |b| b.iter(|| data.mechanization()));
    group.bench_function("rates_with_outputs", |b| {
        let mut rows = vec![[0.0; OUTPUT_WIDTH]; SAMPLES];
        let mut flags = vec![0; SAMPLES];
        b.iter(|| {
            let mut computer = NavigationComputer::new(&data.config).expect("valid config");
            let mut decimator = Decimator::new(1);
            computer
                .run_rates(
                    &mut decimator,
                    &data.t_s,
                    &data.omega_b_rad_s,
                    &data.w_b_m_s2,
                    &mut rows,
                    &mut flags,
                )
                .expect("a valid run")
        })
    });
    group.finish();
}

fn full_chain(c: &mut Criterion) {
    let data = ChainData::new();
    let mut rows = vec![[0.0; OUTPUT_WIDTH]; SAMPLES];
    let mut flags = vec![0; SAMPLES];
    let mut group = c.benchmark_group("navigation");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    // The compensation alone, to show how the chain's time divides.
    group.bench_function("compensation_paper_only", |b| {
        b.iter(|| data.compensation())
    });
    // The chain: every sample through every block, its coordinates included.
    group.bench_function("full_chain_paper_coordinates", |b| {
        b.iter(|| data.chain_with_coordinates())
    });
    // All 31 output columns (Euler angles, a_I, v_rel, geodetic, …), every sample or at 100 Hz.
    for (name, decimation) in [
        ("full_chain_paper", 1),
        ("full_chain_paper_outputs_100hz", 10),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut chain = AnglesComputer::new(
                    &data.config,
                    &data.block,
                    Level::Paper,
                    1.0 / chain::RATE_HZ,
                )
                .expect("valid chain");
                let mut decimator = Decimator::new(decimation);
                let written = chain
                    .run_angles(
                        &mut decimator,
                        &data.t_s,
                        &data.beta_rad,
                        &data.phi_rad,
                        &mut rows,
                        &mut flags,
                    )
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
    let data = ChainData::new();
    let run = || {
        black_box(data.mechanization());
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
