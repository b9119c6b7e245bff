//! Checkpoint/restart and thread-count reproducibility: bit-identical results.

use std::sync::Arc;

use sph_core::checkpoint::{read_checkpoint, write_checkpoint};
use sph_core::geometry::{Shape, ShapeOp};
use sph_core::heat_source::GaussianVolumeSource;
use sph_core::kernel::{Dimension, WendlandC2};
use sph_core::nalgebra::Vector3;
use sph_core::validation::ConstantMaterial;
use sph_core::{BlockSpec, Domain, MaterialSlot, Solver, SolverConfig, TaitEos};

/// A small 2D heated dam break in a tank: fluid, walls, gravity, heat source.
fn make() -> Solver<WendlandC2> {
    let dx = 0.01;
    let domain = Domain::new(Dimension::Two, Vector3::new(-0.05, -0.05, 0.0), Vector3::new(0.45, 0.45, 0.0));
    let mut cfg = SolverConfig::new(domain);
    cfg.gravity_m_s2 = Vector3::new(0.0, -9.81, 0.0);
    let mut m = ConstantMaterial::liquid(1000.0, 1e-2);
    m.conductivity_w_m_k = 50.0;
    let slot =
        MaterialSlot { model: Arc::new(m), eos: TaitEos { sound_speed_m_s: 20.0, gamma: 7.0, reference_density_kg_m3: Some(1000.0) } };
    let mut s = Solver::new(WendlandC2, cfg, vec![slot], dx, 1.3).unwrap();
    let column = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(0.1, 0.2, 0.0) };
    let tank = Shape::Box { min_m: Vector3::new(-0.03, -0.03, 0.0), max_m: Vector3::new(0.43, 0.4, 0.0) };
    let inner = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(0.4, 0.4, 0.0) };
    s.add_block(&BlockSpec {
        material: 0,
        shapes: vec![(ShapeOp::Fill, column)],
        temperature_k: 300.0,
        velocity_m_s: Vector3::zeros(),
        wall: false,
        fixed_temperature: false,
    })
    .unwrap();
    s.add_block(&BlockSpec {
        material: 0,
        shapes: vec![(ShapeOp::Fill, tank), (ShapeOp::Subtract, inner)],
        temperature_k: 300.0,
        velocity_m_s: Vector3::zeros(),
        wall: true,
        fixed_temperature: false,
    })
    .unwrap();
    s.add_heat_source(Box::new(GaussianVolumeSource::new(1e4, 0.02, Vector3::new(0.05, 0.05, 0.0), Vector3::new(0.1, 0.0, 0.0))));
    s
}

fn bits(s: &Solver<WendlandC2>) -> Vec<u64> {
    let p = s.particles();
    let mut v = vec![s.time_s().to_bits()];
    for i in 0..p.len() {
        v.extend(p.position[i].iter().chain(p.velocity[i].iter()).map(|c| c.to_bits()));
        v.push(p.density[i].to_bits());
        v.push(p.enthalpy[i].to_bits());
    }
    v
}

#[test]
fn restart_reproduces_the_uninterrupted_run_bit_for_bit() {
    let mut a = make();
    for _ in 0..120 {
        a.step().unwrap();
    }
    let mut b = make();
    for _ in 0..47 {
        b.step().unwrap();
    }
    let mut bytes = Vec::new();
    write_checkpoint(&b, &mut bytes).unwrap();
    // The lists in use were built steps ago (their cell order is that of the
    // positions then): the checkpoint must carry those positions.
    assert_ne!(b.neighbours().reference_positions(), &b.particles().position[..]);
    let lists = |s: &Solver<WendlandC2>| (0..s.particles().len()).map(|i| s.neighbours().of(i).to_vec()).collect::<Vec<_>>();
    let lists_b = lists(&b);
    drop(b);
    let mut c = make();
    read_checkpoint(&mut c, &mut bytes.as_slice()).unwrap();
    assert_eq!(c.step_count(), 47);
    assert_eq!(lists(&c), lists_b, "restored lists: same entries in the same order");
    for _ in 47..120 {
        c.step().unwrap();
    }
    assert!(a.diagnostics().kinetic_energy_j > 0.0, "the column must be moving");
    assert_eq!(bits(&a), bits(&c));
}

#[test]
fn results_are_identical_on_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut s = make();
            for _ in 0..60 {
                s.step().unwrap();
            }
            bits(&s)
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn version_2_checkpoints_are_still_read() {
    // A version-2 file is a version-3 one without the list section.
    let mut b = make();
    for _ in 0..20 {
        b.step().unwrap();
    }
    let mut bytes = Vec::new();
    write_checkpoint(&b, &mut bytes).unwrap();
    let n = b.particles().len();
    bytes.truncate(bytes.len() - 8 - 24 * n);
    bytes[..8].copy_from_slice(b"KHSPHCK2");
    let mut c = make();
    read_checkpoint(&mut c, &mut bytes.as_slice()).unwrap();
    assert_eq!(c.step_count(), 20);
    assert_eq!(bits(&b), bits(&c));
    c.step().unwrap();
}

#[test]
fn bad_checkpoint_is_rejected() {
    let mut c = make();
    assert!(read_checkpoint(&mut c, &mut &b"NOTACHECKPOINT.."[..]).is_err());
    let mut bytes = Vec::new();
    write_checkpoint(&make(), &mut bytes).unwrap();
    let full = bytes.clone();
    bytes.truncate(bytes.len() / 2);
    assert!(read_checkpoint(&mut c, &mut bytes.as_slice()).is_err(), "truncated file");
    // A list section that does not match the particle count.
    let mut bad = full[..full.len() - 8].to_vec();
    bad.extend_from_slice(&7u64.to_le_bytes());
    let err = read_checkpoint(&mut c, &mut bad.as_slice()).unwrap_err().to_string();
    assert!(err.contains("7 neighbour-list positions"), "{err}");
}
