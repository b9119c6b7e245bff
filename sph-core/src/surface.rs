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
