//! Whole-trace benchmark: 100 000 rays (20 000 for the 200k-triangle mesh)
//! with up to 50 reflections into a synthetic paraboloid keyhole (1 mm deep,
//! 0.15 mm mouth), aluminium (liquid n + ik at 1070 nm), 1 kW Gaussian,
//! 0.1 mm focal diameter; specular, diffuse (n_diff = 1) and volume
//! scattering (λ_v = 3.5 mm⁻¹, g = 0); both backends; plus the scene build.
//!
//! `cargo bench -p optics --bench trace -- --warm-up-time 1 --measurement-time 3`
//! Each case prints its ray-segment count, so segments per second = segments / time.

use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use optics::phase::HenyeyGreenstein;
use optics::reflection::Mixed;
use optics::synthetic::Capillary;
use optics::{Backend, LaserBeam, Scene, SceneOptions, SurfaceOptics, TraceConfig, TraceResult, VolumeScattering};

fn configs(rays: usize) -> Vec<(&'static str, TraceConfig)> {
    let mut spec = TraceConfig::specular(rays);
    spec.termination.max_reflections = 50;
    let mut diff = spec.clone();
    diff.reflection = Arc::new(Mixed::new(1.0).unwrap());
    let mut vol = spec.clone();
    vol.volume = Some(VolumeScattering { coefficient_per_m: 3500.0, phase: Arc::new(HenyeyGreenstein::new(0.0).unwrap()), albedo: 1.0 });
    vec![("specular", spec), ("diffuse", diff), ("volume", vol)]
}

fn bench(c: &mut Criterion) {
    let al = materials::MaterialRegistry::with_builtins().get("Al").unwrap();
    let surface = SurfaceOptics::from_material(al.as_ref(), 1070e-9).unwrap();
    let beam = LaserBeam::gaussian(1000.0, 1070e-9, 100e-6);
    let mut group = c.benchmark_group("trace");
    group.sample_size(10);
    for (tris, rays) in [(20_000usize, 100_000usize), (200_000, 20_000)] {
        let mesh = Capillary::default().with_triangle_count(tris).mesh();
        for backend in [Backend::Bvh, Backend::Parry] {
            let opts = SceneOptions { backend, ..Default::default() };
            group.bench_function(format!("build/{}k/{backend:?}", mesh.triangles.len() / 1000), |b| {
                b.iter(|| Scene::new(mesh.vertices.clone(), mesh.triangles.clone(), surface, opts).unwrap())
            });
            let scene = Scene::new(mesh.vertices.clone(), mesh.triangles.clone(), surface, opts).unwrap();
            for (name, cfg) in configs(rays) {
                let mut result = TraceResult::new();
                optics::trace_into(&scene, &beam, &cfg, 1, &mut result).unwrap();
                eprintln!(
                    "case {}k/{backend:?}/{name}: triangles {}, rays {rays}, segments {}, mean reflections {:.2}, absorbed {:.1} W",
                    mesh.triangles.len() / 1000,
                    mesh.triangles.len(),
                    result.segments,
                    result.mean_reflections(),
                    result.power_absorbed_w
                );
                group.bench_function(format!("{}k/{backend:?}/{name}/{rays}rays", mesh.triangles.len() / 1000), |b| {
                    b.iter(|| optics::trace_into(&scene, &beam, &cfg, 1, &mut result).unwrap())
                });
            }
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
