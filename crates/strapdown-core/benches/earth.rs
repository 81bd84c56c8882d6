//! Criterion benchmarks of the Earth model: gravity evaluation and coordinate conversions.

use core::hint::black_box;
use criterion::{criterion_group, criterion_main, Criterion};
use strapdown_core::earth::{Ellipsoid, GravityField, GravityModel, LaunchSite, Planetocentric};
use strapdown_core::Vec3;

fn gravity(c: &mut Criterion) {
    let ellipsoid = Ellipsoid::krasovsky_triaxial();
    let r_p_m = Vec3::new(3_300_000.0, 2_400_000.0, 4_900_000.0);
    let mut group = c.benchmark_group("gravity");
    for model in [
        GravityModel::MacCullagh,
        GravityModel::J2,
        GravityModel::Central,
    ] {
        let field = GravityField::new(model, ellipsoid.a_axis_longitude_rad()).unwrap();
        group.bench_function(model.name(), |b| {
            b.iter(|| field.gravitation_p_unchecked(black_box(&r_p_m)))
        });
    }
    group.finish();
}

fn coordinates(c: &mut Criterion) {
    let triaxial = Ellipsoid::krasovsky_triaxial();
    let wgs84 = Ellipsoid::wgs84();
    let r_p_m = Vec3::new(3_300_000.0, 2_400_000.0, 4_900_000.0);
    let site = LaunchSite::new(0.872_664_6, 0.632_718_4, &triaxial).expect("valid site");
    let r_l_m = Vec3::new(1200.0, 3400.0, -560.0);
    let coordinates = Planetocentric {
        latitude_rad: 0.87,
        longitude_rad: 0.63,
        height_m: 1500.0,
    };
    let mut group = c.benchmark_group("coordinates");
    group.bench_function("planetocentric", |b| {
        b.iter(|| triaxial.planetocentric(black_box(&r_p_m)))
    });
    group.bench_function("from_planetocentric", |b| {
        b.iter(|| triaxial.from_planetocentric(black_box(&coordinates)))
    });
    group.bench_function("geodetic_wgs84", |b| {
        b.iter(|| wgs84.geodetic(black_box(&r_p_m)))
    });
    group.bench_function("launch_to_planetocentric", |b| {
        b.iter(|| site.launch_to_planetocentric(black_box(&r_l_m)))
    });
    group.finish();
}

criterion_group!(benches, gravity, coordinates);
criterion_main!(benches);
