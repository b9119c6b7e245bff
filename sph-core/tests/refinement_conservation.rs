//! Refinement rules: exact conservation per split/merge, unique ids, daughters
//! inside the domain, every particle at its required level, and the density
//! error of the two-level lattice at a level boundary.

use std::collections::HashSet;

use sph_core::geometry::{Shape, ShapeOp};
use sph_core::kernel::{Dimension, Kernel, WendlandC2};
use sph_core::nalgebra::Vector3;
use sph_core::refinement::{RefinementConfig, Refiner, ZoneShape, cubic_split_density_error};
use sph_core::{Domain, ParticleFlags, ParticleInit, Particles};

fn config(dx0: f64, levels: usize, zones: Vec<ZoneShape>, reference: Vector3<f64>, v: Vector3<f64>) -> RefinementConfig {
    RefinementConfig {
        enabled: true,
        finest_spacing_m: dx0,
        levels,
        zones,
        reference_point_m: reference,
        velocity_m_s: v,
        interval_steps: 1,
        merge_hysteresis: 0.5,
        grading_width: 3.0,
        allow_molten: false,
    }
}

fn boxed(half: Vector3<f64>) -> ZoneShape {
    ZoneShape::Box { min_offset_m: -half, max_offset_m: half }
}

fn totals(p: &Particles) -> (f64, Vector3<f64>, f64) {
    let mut m = 0.0;
    let mut mv = Vector3::zeros();
    let mut e = 0.0;
    for i in 0..p.len() {
        m += p.mass[i];
        mv += p.velocity[i] * p.mass[i];
        e += p.mass[i] * (p.enthalpy[i] + 0.5 * p.velocity[i].norm_squared());
    }
    (m, mv, e)
}

fn check_invariants(p: &Particles, domain: &Domain, refiner: &Refiner, time_s: f64) {
    let ids: HashSet<u64> = p.id.iter().copied().collect();
    assert_eq!(ids.len(), p.len(), "ids unique");
    let z = refiner.zones();
    for i in 0..p.len() {
        assert!(domain.contains(&p.position[i]), "particle {} inside the domain", p.id[i]);
        let level = z.level_of_volume(p.mass[i] / p.density[i]).expect("volume on the hierarchy");
        assert!(!z.must_split(&p.position[i], level, time_s), "particle {} at level {level} is refined enough", p.id[i]);
    }
}

/// Three levels, a zone moving through a block, random enthalpies and
/// velocities (allow_molten so that moving particles take part): every call
/// conserves mass, momentum and energy to 1e-10 relative (the issue's
/// tolerance; measured ≈ 1e-16), and every split/merge to 1e-12.
#[test]
fn moving_zone_conserves_mass_momentum_energy_exactly() {
    let dx0 = 1e-5;
    let l = Vector3::new(64.0 * dx0, 32.0 * dx0, 32.0 * dx0);
    let domain = Domain::new(Dimension::Three, Vector3::zeros(), l);
    let zones = vec![boxed(Vector3::repeat(4.0 * dx0)), boxed(Vector3::repeat(4.0 * dx0 + 2.5 * 2.0 * dx0 + 1e-12))];
    let mut cfg = config(dx0, 3, zones, Vector3::new(8.0 * dx0, 16.0 * dx0, 16.0 * dx0), Vector3::new(1.0, 0.0, 0.0));
    cfg.allow_molten = true;
    let mut refiner = Refiner::new(&cfg, 1.3, Dimension::Three).unwrap();
    let mut p = Particles::default();
    let dxc = 4.0 * dx0;
    let pts =
        sph_core::geometry::lattice_points(Dimension::Three, dxc, &[(ShapeOp::Fill, Shape::Box { min_m: Vector3::zeros(), max_m: l })]);
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for x in pts {
        p.push(ParticleInit {
            position: x,
            velocity: Vector3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5),
            mass_kg: 2700.0 * dxc.powi(3),
            density_kg_m3: 2700.0,
            enthalpy_j_kg: 1e6 * rnd(),
            material: 0,
            smoothing_length_m: 1.3 * dxc,
            flags: ParticleFlags::default(),
        });
    }
    let n_coarse = p.len();
    let (mut splits, mut merges) = (0, 0);
    let (mut worst_call, mut worst_op): (f64, f64) = (0.0, 0.0);
    for k in 0..=40 {
        let t = k as f64 * 1e-6; // the zone moves 1 µm = 0.1 dx0 per call, 40 µm in all
        let before = totals(&p);
        let s = refiner.refine_particles(&mut p, &domain, t, false);
        let after = totals(&p);
        assert!(((after.0 - before.0) / before.0).abs() <= 1e-10, "mass: {before:?} -> {after:?}");
        assert!((after.1 - before.1).norm() / p.mass.iter().sum::<f64>() <= 1e-10, "momentum");
        assert!(((after.2 - before.2) / before.2).abs() <= 1e-10, "energy");
        assert!(s.max_residual <= 1e-12, "per-operation residual {}", s.max_residual);
        worst_call = worst_call.max(((after.0 - before.0) / before.0).abs()).max(((after.2 - before.2) / before.2).abs());
        worst_op = worst_op.max(s.max_residual);
        check_invariants(&p, &domain, &refiner, t);
        splits += s.splits;
        merges += s.merges;
    }
    eprintln!(
        "coarse {n_coarse} -> {} particles, {splits} splits, {merges} merges; worst per call {worst_call:e}, per operation {worst_op:e}",
        p.len()
    );
    assert!(splits > 100 && merges > 20, "the moving zone both splits and merges: {splits} splits, {merges} merges");
}

/// With the zone moved away and back, merging restores the original coarse
/// lattice: positions to round-off and the masses/enthalpies of the cells.
#[test]
fn split_then_merge_restores_the_coarse_lattice() {
    let dx0 = 1e-5;
    let l = Vector3::new(32.0 * dx0, 16.0 * dx0, 16.0 * dx0);
    let domain = Domain::new(Dimension::Three, Vector3::zeros(), l);
    let cfg = config(dx0, 2, vec![boxed(Vector3::repeat(3.0 * dx0))], Vector3::new(8.0 * dx0, 8.0 * dx0, 8.0 * dx0), Vector3::zeros());
    let mut refiner = Refiner::new(&cfg, 1.3, Dimension::Three).unwrap();
    let mut p = Particles::default();
    for x in sph_core::geometry::lattice_points(
        Dimension::Three,
        2.0 * dx0,
        &[(ShapeOp::Fill, Shape::Box { min_m: Vector3::zeros(), max_m: l })],
    ) {
        p.push(ParticleInit {
            position: x,
            velocity: Vector3::zeros(),
            mass_kg: 2700.0 * (2.0 * dx0).powi(3),
            density_kg_m3: 2700.0,
            enthalpy_j_kg: 1e5 + x.x * 1e9,
            material: 0,
            smoothing_length_m: 2.6e-5,
            flags: ParticleFlags::default(),
        });
    }
    let before: Vec<(Vector3<f64>, f64)> = (0..p.len()).map(|i| (p.position[i], p.enthalpy[i])).collect();
    let s = refiner.refine_particles(&mut p, &domain, 0.0, false);
    // The box [5, 11] dx0 meets 4 coarse cells (edge 2 dx0) per axis.
    assert_eq!(s.splits, 64, "{s:?}");
    assert_eq!(p.len(), before.len() + 64 * 7);
    // Move the zone out of the block: everything merges back.
    let mut far = cfg.clone();
    far.reference_point_m = Vector3::repeat(1.0);
    let mut r2 = Refiner::new(&far, 1.3, Dimension::Three).unwrap();
    let s = r2.refine_particles(&mut p, &domain, 0.0, false);
    assert_eq!(s.merges, 64);
    assert_eq!(p.len(), before.len());
    let mut got: Vec<(Vector3<f64>, f64)> = (0..p.len()).map(|i| (p.position[i], p.enthalpy[i])).collect();
    let key = |a: &(Vector3<f64>, f64)| ((a.0.z / dx0).round() as i64, (a.0.y / dx0).round() as i64, (a.0.x / dx0).round() as i64);
    got.sort_by_key(key);
    let mut want = before.clone();
    want.sort_by_key(key);
    for (g, w) in got.iter().zip(&want) {
        assert!((g.0 - w.0).norm() <= 1e-15, "position restored: {:?} vs {:?}", g.0, w.0);
        assert!((g.1 - w.1).abs() <= 1e-9 * w.1.abs(), "enthalpy restored");
    }
    assert!(p.smoothing_length.iter().all(|&h| (h - 2.6e-5).abs() < 1e-18), "h_M = 2 h from the volume relation");
}

/// Kernel-summed density ρ_i = Σ_j m_j W(r_ij, h̄_ij) on a two-level lattice
/// (left half fine, right half coarse) versus the uniform lattice's value.
#[test]
fn two_level_lattice_density_error_at_the_interface() {
    let k = WendlandC2;
    let dim = Dimension::Three;
    let dxc = 1.0;
    let dxf = 0.5;
    let rho0 = 1.0;
    let ratio = 1.3;
    // fine for x < 0, coarse for x ≥ 0, 8 coarse cells each way; periodic in y, z by copying.
    let mut pts: Vec<(Vector3<f64>, f64, f64)> = Vec::new();
    for iz in -6..6 {
        for iy in -6..6 {
            for ix in -16..0 {
                pts.push((
                    Vector3::new((ix as f64 + 0.5) * dxf, (iy as f64 + 0.5) * dxf, (iz as f64 + 0.5) * dxf),
                    rho0 * dxf.powi(3),
                    ratio * dxf,
                ));
            }
        }
    }
    for iz in -3..3 {
        for iy in -3..3 {
            for ix in 0..8 {
                pts.push((
                    Vector3::new((ix as f64 + 0.5) * dxc, (iy as f64 + 0.5) * dxc, (iz as f64 + 0.5) * dxc),
                    rho0 * dxc.powi(3),
                    ratio * dxc,
                ));
            }
        }
    }
    let density = |x: &Vector3<f64>, h: f64| -> f64 {
        let mut s = 0.0;
        for (y, m, hj) in &pts {
            let hm = 0.5 * (h + hj);
            s += m * k.w((x - y).norm(), hm, dim);
        }
        s
    };
    let uniform = density(&Vector3::new(-4.25, 0.25, 0.25), ratio * dxf); // deep in the fine region
    let coarse_uniform = density(&Vector3::new(3.5, 0.5, 0.5), ratio * dxc);
    let mut worst: f64 = 0.0;
    for (x, _, h) in &pts {
        if x.y.abs() < 1.0 && x.z.abs() < 1.0 && x.x.abs() < 3.0 {
            let e = density(x, *h) / uniform - 1.0;
            worst = worst.max(e.abs());
        }
    }
    eprintln!("kernel-sum density: uniform {uniform}, worst at the interface {worst:+.4}");
    // Inside each level the refined lattice is the uniform lattice (ε = α = ½).
    assert!((coarse_uniform / uniform - 1.0).abs() < 1e-12, "coarse interior = uniform lattice");
    // At the interface the mean-h kernel sum deviates by 6.5 % (measured); the
    // solver integrates the continuity equation, so this is not a density jump
    // (that is checked in refinement_flow.rs), but bound it as a regression check.
    assert!(worst < 0.07, "interface kernel-sum density deviation {worst}");
    // Feldman–Bonet error of one isolated split: minimal near α ≈ 0.9, much
    // larger at α = ½. The isolated-split optimum does not apply to refining
    // whole lattice regions (module docs of `refinement::split`).
    let errs: Vec<f64> = [0.5, 0.7, 0.8, 0.9, 1.0].iter().map(|&a| cubic_split_density_error(&k, ratio, a, dim)).collect();
    eprintln!("Feldman-Bonet isolated-split error at alpha 0.5/0.7/0.8/0.9/1.0: {errs:?}");
    let best = errs.iter().cloned().fold(f64::INFINITY, f64::min);
    assert_eq!(best, errs[3], "isolated-split optimum near α = 0.9");
    assert!(errs[0] > 100.0 * errs[3]);
}
