//! Helpers shared by the free-surface tests.
#![allow(dead_code)]

use std::sync::Arc;

use materials::{Curve, Material, MaterialData, MaterialModel};
use sph_core::kernel::Kernel;
use sph_core::nalgebra::Vector3;
use sph_core::{Domain, NeighbourSearch, Solver, StepContext};

/// A test liquid with constant ρ, μ and a linear σ(T) = σ₀ + σ_T (T − 300 K) on [250, 750] K
/// (solidus 200 K, liquidus 250 K: liquid at room temperature). Used where the
/// built-in metals would make a test needlessly stiff (their σ/ρ and μ set a
/// tiny capillary time step at affordable resolutions).
pub fn test_liquid(density_kg_m3: f64, viscosity_pa_s: f64, sigma_n_m: f64, dsigma_dt_n_m_k: f64) -> Arc<dyn MaterialModel> {
    let data = MaterialData {
        name: "test-liquid".into(),
        source: "synthetic test liquid".into(),
        molar_mass_kg_mol: 0.027,
        solidus_k: 200.0,
        liquidus_k: 250.0,
        boiling_k: 5000.0,
        latent_heat_fusion_j_kg: 1e4,
        latent_heat_evaporation_j_kg: 1e7,
        density_kg_m3: Curve::Constant(density_kg_m3),
        thermal_conductivity_w_m_k: Curve::Constant(1.0),
        specific_heat_j_kg_k: Curve::Constant(1000.0),
        dynamic_viscosity_pa_s: Curve::Constant(viscosity_pa_s),
        surface_tension_n_m: Curve::table(vec![[250.0, sigma_n_m - 50.0 * dsigma_dt_n_m_k], [750.0, sigma_n_m + 450.0 * dsigma_dt_n_m_k]]),
        surface_tension_gradient_n_m_k: None,
        youngs_modulus_pa: Curve::Constant(1e9),
        poisson_ratio: 0.3,
        recoil_coefficient: 0.54,
        evaporation_flux_factor: 0.82,
        optics: Default::default(),
    };
    Arc::new(Material::new(data, "test liquid").expect("valid test liquid"))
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
