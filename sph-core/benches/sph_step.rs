//! Step throughput at ~100k particles (3D): a dam break (fluid only) and a heated
//! liquid-aluminium block (fluid + heat conduction + heat source), serial and on
//! 2 threads, plus the cost of one neighbour-list rebuild.
//!
//! `cargo bench -p sph-core --bench sph_step -- --warm-up-time 1 --measurement-time 3`
//! Figures: particle-steps/s = particles / (time per step); recorded in README.md.

use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use sph_core::geometry::{Shape, ShapeOp};
use sph_core::heat_source::GaussianVolumeSource;
use sph_core::kernel::{Dimension, WendlandC2};
use sph_core::nalgebra::Vector3;
use sph_core::validation::ConstantMaterial;
use sph_core::{BlockSpec, Domain, MaterialSlot, Solver, SolverConfig, TaitEos};

/// 3D dam break: a 36 × 36 × 72 water column (93 312 particles) in a tank with three wall layers.
fn dam_break() -> Solver<WendlandC2> {
    let dx = 0.01;
    let (w, h, l) = (0.36, 0.72, 1.0);
    let t = 3.0 * dx;
    let domain = Domain::new(Dimension::Three, Vector3::repeat(-t - dx), Vector3::new(l + t + dx, w + t + dx, 2.0));
    let mut cfg = SolverConfig::new(domain);
    cfg.heat = false;
    cfg.gravity_m_s2 = Vector3::new(0.0, 0.0, -9.81);
    let eos = TaitEos { sound_speed_m_s: 40.0, gamma: 7.0, reference_density_kg_m3: Some(1000.0) };
    let slot = MaterialSlot { model: Arc::new(ConstantMaterial::liquid(1000.0, 1e-3)), eos };
    let mut s = Solver::new(WendlandC2, cfg, vec![slot], dx, 1.3).unwrap();
    let column = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(w, w, h) };
    let tank = Shape::Box { min_m: Vector3::repeat(-t), max_m: Vector3::new(l + t, w + t, 1.0) };
    let inner = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(l, w, 1.0) };
    s.add_block(&BlockSpec {
        material: 0,
        shapes: vec![(ShapeOp::Fill, column)],
        temperature_k: 293.0,
        velocity_m_s: Vector3::zeros(),
        wall: false,
        fixed_temperature: false,
    })
    .unwrap();
    s.add_block(&BlockSpec {
        material: 0,
        shapes: vec![(ShapeOp::Fill, tank), (ShapeOp::Subtract, inner)],
        temperature_k: 293.0,
        velocity_m_s: Vector3::zeros(),
        wall: true,
        fixed_temperature: false,
    })
    .unwrap();
    s
}

/// Heated block: 46³ = 97 336 particles of liquid aluminium (built-in `Al` at 1000 K),
/// periodic in x and y, on a wall floor, gravity, a 200 W Gaussian volume source.
fn heated_block() -> Solver<WendlandC2> {
    let dx = 2e-5;
    let n = 46.0;
    let l = n * dx;
    let t = 3.0 * dx;
    let mut domain = Domain::new(Dimension::Three, Vector3::new(0.0, 0.0, -t - dx), Vector3::new(l, l, 2.0 * l));
    domain.periodic = [true, true, false];
    let mut cfg = SolverConfig::new(domain);
    cfg.gravity_m_s2 = Vector3::new(0.0, 0.0, -9.81);
    let al = materials::MaterialRegistry::with_builtins().get("Al").unwrap();
    let slot = MaterialSlot { model: al, eos: TaitEos { sound_speed_m_s: 10.0, gamma: 7.0, reference_density_kg_m3: None } };
    let mut s = Solver::new(WendlandC2, cfg, vec![slot], dx, 1.3).unwrap();
    let block = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(l, l, l) };
    let floor = Shape::Box { min_m: Vector3::new(0.0, 0.0, -t), max_m: Vector3::new(l, l, 0.0) };
    s.add_block(&BlockSpec {
        material: 0,
        shapes: vec![(ShapeOp::Fill, block)],
        temperature_k: 1000.0,
        velocity_m_s: Vector3::zeros(),
        wall: false,
        fixed_temperature: false,
    })
    .unwrap();
    s.add_block(&BlockSpec {
        material: 0,
        shapes: vec![(ShapeOp::Fill, floor)],
        temperature_k: 1000.0,
        velocity_m_s: Vector3::zeros(),
        wall: true,
        fixed_temperature: false,
    })
    .unwrap();
    s.add_heat_source(Box::new(GaussianVolumeSource::new(200.0, 5.0 * dx, Vector3::new(0.5 * l, 0.5 * l, 0.8 * l), Vector3::zeros())));
    s
}

fn bench_case(c: &mut Criterion, name: &str, make: fn() -> Solver<WendlandC2>) {
    let mut group = c.benchmark_group(name);
    group.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut s = make();
        // Warm up the lists and report the rebuild rate and particle count once.
        let before = s.neighbours().rebuild_count();
        pool.install(|| {
            for _ in 0..20 {
                s.step().unwrap();
            }
        });
        eprintln!(
            "{name}: {} particles ({} non-wall), {} neighbour rebuilds in 20 steps",
            s.particles().len(),
            (0..s.particles().len()).filter(|&i| !s.particles().is_wall(i)).count(),
            s.neighbours().rebuild_count() - before
        );
        group.bench_function(format!("step_{threads}_threads"), |b| b.iter(|| pool.install(|| s.step().unwrap())));
        if threads == 1 {
            let mut ns = sph_core::NeighbourSearch::new(s.config().neighbour_skin * s.smoothing_length_m());
            let x = s.particles().position.clone();
            let domain = s.config().domain.clone();
            let cutoff = 2.0 * s.smoothing_length_m();
            group.bench_function("neighbour_rebuild_1_thread", |b| b.iter(|| pool.install(|| ns.rebuild(&domain, &x, cutoff))));
        }
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_case(c, "dam_break_3d_93k", dam_break);
    bench_case(c, "heated_block_3d_97k", heated_block);
}

criterion_group!(sph, benches);
criterion_main!(sph);
