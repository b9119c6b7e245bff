//! Free-surface particle detection from the colour-function gradient.
//!
//! g_i = Σ_j V_j ∇_i W_ij (sum over all neighbours, walls included) vanishes in
//! the bulk and points into the material at a free surface. A particle is
//! flagged [`ParticleFlags::SURFACE`] when |g_i| h_i > threshold, and gets the
//! outward normal n_i = −g_i/|g_i|. On a flat lattice surface |g| h ≈ 0.5–0.7
//! for the first layer and < 0.1 in the bulk; the default threshold 0.35 flags
//! one layer (checked in the tests).

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::domain::Domain;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourSearch;
use crate::particles::{ParticleFlags, Particles};

/// Sets the SURFACE flag and the outward normal of every non-wall particle.
pub fn detect_surface<K: Kernel>(kernel: &K, particles: &mut Particles, neighbours: &NeighbourSearch, domain: &Domain, threshold: f64) {
    let dim = domain.dim;
    let Particles { position, mass, density, smoothing_length, flags, normal, .. } = particles;
    let (position, mass, density, smoothing_length) = (&*position, &*mass, &*density, &*smoothing_length);
    flags.par_iter_mut().zip(normal.par_iter_mut()).enumerate().for_each(|(i, (flag, n))| {
        if flag.has(ParticleFlags::WALL) {
            flag.set(ParticleFlags::SURFACE, false);
            *n = Vector3::zeros();
            return;
        }
        let hi = smoothing_length[i];
        let mut g = Vector3::zeros();
        for &j in neighbours.of(i) {
            let j = j as usize;
            let r = domain.min_image(position[i] - position[j]);
            let h = 0.5 * (hi + smoothing_length[j]);
            let rn = r.norm();
            if rn < kernel.support_radius(h) {
                g += r * (kernel.gradient_factor(rn, h, dim) * mass[j] / density[j]);
            }
        }
        let gn = g.norm();
        let on = gn * hi > threshold;
        flag.set(ParticleFlags::SURFACE, on);
        *n = if on { -g / gn } else { Vector3::zeros() };
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Shape, ShapeOp};
    use crate::kernel::{Dimension, WendlandC2};
    use crate::solver::{BlockSpec, MaterialSlot, Solver};
    use crate::validation::ConstantMaterial;
    use crate::{SolverConfig, TaitEos};

    #[test]
    fn flat_block_flags_one_layer_with_outward_normals() {
        let dx = 0.1;
        let mut domain = Domain::new(Dimension::Three, Vector3::new(0.0, 0.0, -0.1), Vector3::new(2.0, 2.0, 1.2));
        domain.periodic = [true, true, false];
        let mut cfg = SolverConfig::new(domain.clone());
        cfg.fluid = false;
        let slot = MaterialSlot { model: std::sync::Arc::new(ConstantMaterial::solid(1000.0, 1.0, 1000.0)), eos: TaitEos::default() };
        let mut s = Solver::new(WendlandC2, cfg, vec![slot], dx, 1.3).unwrap();
        let block = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(2.0, 2.0, 1.0) };
        s.add_block(&BlockSpec {
            material: 0,
            shapes: vec![(ShapeOp::Fill, block)],
            temperature_k: 300.0,
            velocity_m_s: Vector3::zeros(),
            wall: false,
            fixed_temperature: false,
        })
        .unwrap();
        let cutoff = 2.0 * s.smoothing_length_m();
        let mut ns = NeighbourSearch::new(0.0);
        ns.update(&domain, &s.particles().position, cutoff);
        let mut p = s.particles().clone();
        detect_surface(&WendlandC2, &mut p, &ns, &domain, 0.35);
        for i in 0..p.len() {
            let z = p.position[i].z;
            let flagged = p.flags[i].has(ParticleFlags::SURFACE);
            // Top (z = 0.95) and bottom (z = 0.05) layers are free surfaces; the rest is bulk.
            let expect = !(0.1..=0.9).contains(&z);
            assert_eq!(flagged, expect, "particle at z = {z}");
            if z > 0.9 {
                assert!((p.normal[i] - Vector3::z()).norm() < 1e-9, "top normal {:?}", p.normal[i]);
            }
        }
    }
}
