//! Wall and CPU time of the reconstruction on the clouds, for the README when the
//! machine is shared (criterion measures wall time only, which other processes inflate).
//!
//! `cargo run --release -p surface-recon --example bpa_timing [-- --write-ply DIR]`
//! (`--write-ply` also writes the two clouds, with normals, as binary PLY files into DIR for
//! `weld-app mesh`).

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use common::{CavityPlate, fibonacci_spacing, fibonacci_sphere};
use surface_recon::detection::{DetectionWorkspace, Marrone2010, SurfaceDetector, SurfaceParticles};
use surface_recon::nalgebra::{Point3, Vector3};
use surface_recon::{BallPivotParams, BallPivotWorkspace, diagnose, reconstruct, reconstruct_into};

/// Process CPU time (user + system) in seconds, from /proc/self/stat (Linux; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else { return 0.0 };
    let Some(rest) = s.rsplit(')').next() else { return 0.0 };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

fn time(name: &str, pts: &[Point3<f64>], nrm: &[Vector3<f64>], params: &BallPivotParams, threads: usize) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
    let mut ws = BallPivotWorkspace::new();
    pool.install(|| reconstruct_into(pts, nrm, params, &mut ws)).expect("valid input");
    let reps = 5;
    let (w0, c0) = (Instant::now(), cpu_seconds());
    for _ in 0..reps {
        pool.install(|| reconstruct_into(pts, nrm, params, &mut ws)).expect("valid input");
    }
    let wall = w0.elapsed().as_secs_f64() / reps as f64;
    let cpu = (cpu_seconds() - c0) / reps as f64;
    let (mesh, _) = pool.install(|| reconstruct(pts, nrm, params)).expect("valid input");
    let d = diagnose(&mesh);
    println!(
        "{name:<22} {} slab(s) {threads} thread(s): wall {wall:.3} s, CPU {cpu:.3} s ({:.2} µs CPU/point); {} triangles, {} boundary loops, {} non-manifold edges, {} non-manifold vertices",
        params.slabs,
        1e6 * cpu / pts.len() as f64,
        d.triangles,
        d.boundary_loops,
        d.non_manifold_edges,
        d.non_manifold_vertices
    );
}

fn main() {
    let (sp, sn) = fibonacci_sphere(100_000, 1.0, Point3::origin());
    let sphere = BallPivotParams::from_spacing(fibonacci_spacing(100_000, 1.0));
    let plate = CavityPlate { n: [400, 320, 210], dx: 0.005e-3, radius: 0.25e-3, depth: 1.0e-3, open: true };
    let (pp, pn) = plate.surface();
    let plate_params = BallPivotParams::from_spacing(plate.dx);
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--write-ply") {
        let dir = std::path::PathBuf::from(args.get(i + 1).map(String::as_str).unwrap_or("."));
        for (name, p, n) in [("sphere_100k.ply", &sp, &sn), ("cavity_plate_158k.ply", &pp, &pn)] {
            let cloud = surface_recon::PointCloud { points: p.clone(), normals: Some(n.clone()) };
            let path = dir.join(name);
            match surface_recon::io::write_ply_points(&path, &cloud, surface_recon::io::PlyFormat::BinaryLittleEndian) {
                Ok(()) => println!("wrote {}", path.display()),
                Err(e) => eprintln!("error: {e}"),
            }
        }
    }
    // Detection on all particles of a 100 × 80 × 30 plate with a cavity (dx 0.02 mm).
    let small = CavityPlate { n: [100, 80, 30], dx: 0.02e-3, radius: 0.25e-3, depth: 0.4e-3, open: false };
    let (all, _) = small.particles();
    let det = Marrone2010::new(small.dx);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        let (mut ws, mut out) = (DetectionWorkspace::default(), SurfaceParticles::default());
        pool.install(|| det.detect_into(&all, &mut ws, &mut out)).expect("valid input");
        let (w0, c0) = (Instant::now(), cpu_seconds());
        for _ in 0..3 {
            pool.install(|| det.detect_into(&all, &mut ws, &mut out)).expect("valid input");
        }
        let (wall, cpu) = (w0.elapsed().as_secs_f64() / 3.0, (cpu_seconds() - c0) / 3.0);
        println!("marrone2010 {} particles {threads} thread(s): wall {wall:.3} s, CPU {cpu:.3} s; {} surface", all.len(), out.count());
    }
    for (slabs, threads) in [(1, 1), (2, 1), (2, 2)] {
        time("sphere 100k", &sp, &sn, &BallPivotParams { slabs, ..sphere.clone() }, threads);
        time("cavity plate 158k", &pp, &pn, &BallPivotParams { slabs, ..plate_params.clone() }, threads);
    }
}
