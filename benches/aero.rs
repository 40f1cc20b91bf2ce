//! Cost of one blade-element step of each aerodynamic model (`section_loads` on one station),
//! over a sweep of angles so that every branch of the fits is visited.

use bladesail::physics::aero::{
    section_loads, AeroConfig, AeroModel, AeroState, Airfoil, FitOptions, SectionGeometry,
};
use bladesail::physics::linalg::Vec3;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;

fn element_steps(c: &mut Criterion) {
    let geom = SectionGeometry::quarter_chord_reference(0.5, 1.225, 340.0);
    let inputs: Vec<(Vec3, Vec3)> = (0..256)
        .map(|i| {
            // α sweeps the circle slowly (sometimes attached, sometimes stalled or reversed).
            let a = (i as f64 * 0.05).sin() * 0.6 + if i % 64 < 8 { 3.0 } else { 0.0 };
            (
                Vec3::new(1.0, 60.0 * a.cos(), -60.0 * a.sin()),
                Vec3::new(0.5, 0.0, 0.0),
            )
        })
        .collect();
    let mut group = c.benchmark_group("aero element-step");
    group
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for airfoil in [
        Airfoil::Naca0012(FitOptions::default()),
        Airfoil::Naca64a010(FitOptions::default()),
    ] {
        for kind in [
            AeroModel::QuasiSteady,
            AeroModel::Unsteady,
            AeroModel::LeishmanBeddoes,
        ] {
            for noncirculatory in [false, true] {
                if noncirculatory && kind == AeroModel::QuasiSteady {
                    continue;
                }
                let config = AeroConfig {
                    kind,
                    noncirculatory,
                    ..AeroConfig::default()
                };
                let name = format!(
                    "{}/{}{}",
                    airfoil.name(),
                    kind.name(),
                    if noncirculatory { "+nc" } else { "" }
                );
                group.bench_function(name, |b| {
                    let mut state = AeroState::default();
                    let mut i = 0usize;
                    b.iter(|| {
                        let (v, w) = inputs[i & 255];
                        i = i.wrapping_add(1);
                        black_box(section_loads(
                            &config,
                            &airfoil,
                            &geom,
                            black_box(v),
                            w,
                            &mut state,
                            1e-3,
                        ))
                    })
                });
            }
        }
    }
    group.finish();
}

criterion_group!(benches, element_steps);
criterion_main!(benches);
