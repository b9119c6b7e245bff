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
    // Sequential algorithm (1 slab), and the slab mode with 2 slabs on 1 and 2 threads.
    for (slabs, threads) in [(1, 1), (2, 1), (2, 2)] {
        let p = pool(threads);
        let mut ws = BallPivotWorkspace::new();
        let sphere = BallPivotParams { slabs, ..sphere_params.clone() };
        let plate_p = BallPivotParams { slabs, ..plate_params.clone() };
        g.bench_function(format!("sphere_100k/{slabs}slab_{threads}t"), |b| {
            b.iter(|| p.install(|| reconstruct_into(&sp, &sn, &sphere, &mut ws).expect("valid input").triangles))
        });
        g.bench_function(format!("cavity_plate_158k/{slabs}slab_{threads}t"), |b| {
            b.iter(|| p.install(|| reconstruct_into(&pp, &pn, &plate_p, &mut ws).expect("valid input").triangles))
        });
    }
    g.finish();

    // Detection on all particles of a 100 × 80 × 30 plate with a cavity (dx 0.02 mm, 237k particles).
    let mut g = c.benchmark_group("detection");
    g.sample_size(10);
    let small = CavityPlate { n: [100, 80, 30], dx: 0.02e-3, radius: 0.25e-3, depth: 0.4e-3, open: false };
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
