//! Criterion benchmarks of the truth trajectories: one full sample (kinematics, gravity, W) of
//! each kind, and a 1000-sample batch with quaternion and Euler output.

use core::hint::black_box;
use criterion::{criterion_group, criterion_main, Criterion};
use strapdown_core::earth::{EarthRotation, Ellipsoid, GravityField, GravityModel, LaunchSite};
use strapdown_core::truth::{
    sample_batch, Coning, Environment, Launch, Manoeuvre, ManoeuvreParameters, StaticPose,
    Trajectory, TruthBatch, Waypoints,
};
use strapdown_core::Vec3;

fn environment() -> Environment {
    let ellipsoid = Ellipsoid::krasovsky_triaxial();
    Environment {
        site: LaunchSite::new(0.872_664_6, 0.632_718_4, &ellipsoid).expect("valid site"),
        rotation: EarthRotation::ON,
        gravity: GravityField::new(GravityModel::MacCullagh, 0.0).unwrap(),
    }
}

fn single_samples(c: &mut Criterion) {
    let env = environment();
    let knot_t: Vec<f64> = (0..100).map(|i| i as f64).collect();
    let knot_r: Vec<[f64; 3]> = knot_t
        .iter()
        .map(|&t| [100.0 * t, t.sin(), 0.5 * t * t])
        .collect();
    let knot_e: Vec<[f64; 3]> = knot_t
        .iter()
        .map(|&t| [0.01 * t, 0.1 * t.cos(), 0.0])
        .collect();
    let kinds = [
        (
            "static",
            Trajectory::Static(StaticPose::new(Vec3::zeros(), [0.0; 3]).expect("valid pose")),
        ),
        (
            "coning",
            Trajectory::Coning(Coning::new(0.01, 1.0).expect("valid coning")),
        ),
        (
            "launch",
            Trajectory::Launch(Launch::new(0.3).expect("valid launch")),
        ),
        (
            "manoeuvre",
            Trajectory::Manoeuvre(
                Manoeuvre::new(&ManoeuvreParameters::default()).expect("valid manoeuvre"),
            ),
        ),
        (
            "waypoints_100_knots",
            Trajectory::Waypoints(Waypoints::new(&knot_t, &knot_r, &knot_e).expect("valid knots")),
        ),
    ];
    let mut group = c.benchmark_group("truth_sample");
    for (name, trajectory) in &kinds {
        group.bench_function(*name, |b| {
            b.iter(|| trajectory.sample(&env, black_box(61.3)))
        });
    }
    group.finish();
}

fn batch(c: &mut Criterion) {
    let env = environment();
    let trajectory = Trajectory::Manoeuvre(
        Manoeuvre::new(&ManoeuvreParameters::default()).expect("valid manoeuvre"),
    );
    let n = 1000;
    let times: Vec<f64> = (0..n).map(|i| 0.001 * i as f64).collect();
    let mut q = vec![[0.0; 4]; n];
    let mut rows: [Vec<[f64; 3]>; 7] = core::array::from_fn(|_| vec![[0.0; 3]; n]);
    let mut flags = vec![0u32; n];
    c.bench_function("truth_batch_manoeuvre_1000", |b| {
        b.iter(|| {
            let out = TruthBatch::from_rows(
                &mut q,
                rows.each_mut().map(|row| row.as_mut_slice()),
                &mut flags,
            );
            sample_batch(&trajectory, &env, black_box(&times), out)
        })
    });
}

criterion_group!(benches, single_samples, batch);
criterion_main!(benches);
