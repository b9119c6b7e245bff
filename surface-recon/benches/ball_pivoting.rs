//! Ball pivoting and surface detection on the clouds: Fibonacci sphere 100k and the
//! lattice cavity plate at dx = 0.005 mm (158,040 surface particles), on 1 and 2 threads.
//!
//! `cargo bench -p surface-recon --bench ball_pivoting -- --warm-up-time 1 --measurement-time 3`

#[path = "../tests/common/mod.rs"]
mod common;

use common::{CavityPlate, fibonacci_spacing, fibonacci_sphere};
use criterion::{Criterion, criterion_group, criterion_main};
use surface_recon::detection::{DetectionWorkspace, Marrone2010, SurfaceDetector, SurfaceParticles};
use surface_recon::nalgebra::Point3;
use surface_recon::{BallPivotParams, BallPivotWorkspace, reconstruct_into};

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool")
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("ball_pivoting");
    g.sample_size(10);
    let (sp, sn) = fibonacci_sphere(100_000, 1.0, Point3::origin());
    let sphere_params = BallPivotParams::from_spacing(fibonacci_spacing(100_000, 1.0));
    let plate = CavityPlate { n: [400, 320, 210], dx: 0.005e-3, radius: 0.25e-3, depth: 1.0e-3, open: true };
    let (pp, pn) = plate.surface();
    let plate_params = BallPivotParams::from_spacing(plate.dx);
    for threads in [1, 2] {
        let p = pool(threads);
        let mut ws = BallPivotWorkspace::new();
        g.bench_function(format!("sphere_100k/{threads}t"), |b| {
            b.iter(|| p.install(|| reconstruct_into(&sp, &sn, &sphere_params, &mut ws).expect("valid input").triangles))
        });
        g.bench_function(format!("cavity_plate_158k/{threads}t"), |b| {
            b.iter(|| p.install(|| reconstruct_into(&pp, &pn, &plate_params, &mut ws).expect("valid input").triangles))
        });
    }
    g.finish();

    // Detection on all particles of a smaller plate (top 40 layers of a 200 × 160 plate, dx 0.01 mm).
    let mut g = c.benchmark_group("detection");
    g.sample_size(10);
    let small = CavityPlate { n: [200, 160, 40], dx: 0.01e-3, radius: 0.25e-3, depth: 0.3e-3, open: false };
    let (all, _) = small.particles();
    let det = Marrone2010::new(small.dx);
    for threads in [1, 2] {
        let p = pool(threads);
        let mut ws = DetectionWorkspace::default();
        let mut out = SurfaceParticles::default();
        g.bench_function(format!("marrone2010_{}k/{threads}t", all.len() / 1000), |b| {
            b.iter(|| p.install(|| det.detect_into(&all, &mut ws, &mut out).expect("valid input")))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
