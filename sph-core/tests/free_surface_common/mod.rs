//! Helpers shared by the free-surface tests.
#![allow(dead_code)]

use std::sync::Arc;

use materials::MaterialModel;
use sph_core::kernel::{Kernel, WendlandC2};
use sph_core::nalgebra::Vector3;
use sph_core::{Domain, NeighbourSearch, Solver, StepContext};

/// The library's synthetic test liquid ([`sph_core::validation::free_surface_liquid`]):
/// constant ρ, μ and σ(T) = σ₀ + σ_T (T − 300 K), liquid at room temperature.
pub fn test_liquid(density_kg_m3: f64, viscosity_pa_s: f64, sigma_n_m: f64, dsigma_dt_n_m_k: f64) -> Arc<dyn MaterialModel> {
    sph_core::validation::free_surface_liquid(density_kg_m3, viscosity_pa_s, sigma_n_m, dsigma_dt_n_m_k).expect("valid test liquid")
}

/// Fresh neighbour lists for the solver's current particles (cutoff = support radius).
pub fn neighbours<K: Kernel>(s: &Solver<K>) -> NeighbourSearch {
    let mut nb = NeighbourSearch::new(0.0);
    let h = s.particles().smoothing_length.iter().fold(0.0f64, |a, &b| a.max(b));
    nb.update(&s.config().domain, &s.particles().position, s.kernel().support_radius(h));
    nb
}

/// A step context over the solver's current state and the given neighbour lists.
pub fn context<'a, K: Kernel>(s: &'a Solver<K>, nb: &'a NeighbourSearch, domain: &'a Domain) -> StepContext<'a, K> {
    StepContext {
        particles: s.particles(),
        neighbours: nb,
        kernel: s.kernel(),
        domain,
        materials: s.materials(),
        time_s: s.time_s(),
        particle_spacing_m: s.particle_spacing_m(),
        pair_gradient_factors: None,
        colour_gradient: None,
    }
}

/// Deterministic pseudo-random numbers in [−1, 1) (64-bit LCG).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

pub fn zero() -> Vector3<f64> {
    Vector3::zeros()
}

/// A 3D drop at rest: a lattice-filled sphere of radius `radius_m` (spacing
/// R/`cells_per_radius`, h/dx = 1.3, Wendland C2) centred in a 4R box, heat off,
/// Tait EOS with ρ₀ = the liquid's ρ(T).
pub struct Droplet {
    /// The solver holding the drop.
    pub solver: Solver<WendlandC2>,
    /// Number of particles.
    pub particles: usize,
    /// Centre in m.
    pub centre_m: Vector3<f64>,
    /// Lattice spacing dx in m.
    pub spacing_m: f64,
    /// Radius of the sphere with the particles' volume, (3N/4π)^(1/3) dx, in m.
    pub effective_radius_m: f64,
}

/// Builds a [`Droplet`].
pub fn droplet(radius_m: f64, cells_per_radius: f64, liquid: Arc<dyn MaterialModel>, sound_speed_m_s: f64) -> Droplet {
    let dx = radius_m / cells_per_radius;
    let c = Vector3::repeat(2.0 * radius_m);
    // `DROP_HR` (diagnostic knob): h/Δx, default 1.3.
    let hr = std::env::var("DROP_HR").ok().and_then(|s| s.parse().ok()).unwrap_or(1.3);
    let (s, n) = sph_core::validation::lattice_drop(&WendlandC2, liquid, radius_m, dx, sound_speed_m_s, hr).unwrap();
    let effective_radius_m = (3.0 * n as f64 / (4.0 * std::f64::consts::PI)).cbrt() * dx;
    Droplet { solver: s, particles: n, centre_m: c, spacing_m: dx, effective_radius_m }
}
