//! A user-defined material: any base material with the surface tension of a
//! melt containing a surface-active solute (Sahoo, DebRoy & McNallan 1988,
//! Metall. Trans. B 19:483):
//!
//! σ(T) = σ_m − A (T − T_m) − R T Γ_s ln(1 + K a_s),  K = k₁ exp(−ΔH⁰ / (R T)),
//!
//! dσ/dT = −A − R Γ_s ln(1 + K a_s) − Γ_s ΔH⁰ K a_s / (T (1 + K a_s)).
//!
//! Because ΔH⁰ < 0 the last term is positive: with enough solute dσ/dT changes
//! sign near the melting point, which reverses the Marangoni flow — the reason a
//! user would bring this model. Everything else is delegated to the base model.

use std::sync::Arc;

use materials::{Complex, GAS_CONSTANT_J_MOL_K, MaterialModel, OpticalState};

/// Parameters of the Sahoo et al. (1988) surface tension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SahooParameters {
    /// σ_m, surface tension of the pure melt at `melting_k`, N/m.
    pub sigma_m_n_m: f64,
    /// T_m, K.
    pub melting_k: f64,
    /// A = −dσ/dT of the pure melt, N/(m K).
    pub a_n_m_k: f64,
    /// Γ_s, surface excess at saturation, mol/m².
    pub gamma_s_mol_m2: f64,
    /// k₁, entropy factor of segregation (dimensionless).
    pub k1: f64,
    /// ΔH⁰, standard heat of adsorption, J/mol (negative).
    pub delta_h0_j_mol: f64,
    /// a_s, activity of the solute (≈ wt %).
    pub activity: f64,
}

impl SahooParameters {
    /// The Fe–S values of Sahoo et al. (1988): σ_m = 1.943 N/m at 1809 K,
    /// A = 4.3e-4 N/(m K), Γ_s = 1.3e-5 mol/m² (published as 1.3e-8 kmol/m²), k₁ = 3.18e-3,
    /// ΔH⁰ = −1.66e5 J/mol, with the given sulphur activity.
    pub fn iron_sulphur(activity: f64) -> Self {
        SahooParameters {
            sigma_m_n_m: 1.943,
            melting_k: 1809.0,
            a_n_m_k: 4.3e-4,
            gamma_s_mol_m2: 1.3e-5,
            k1: 3.18e-3,
            delta_h0_j_mol: -1.66e5,
            activity,
        }
    }

    /// σ(T) in N/m.
    pub fn sigma_n_m(&self, t_k: f64) -> f64 {
        let k = self.k1 * (-self.delta_h0_j_mol / (GAS_CONSTANT_J_MOL_K * t_k)).exp();
        self.sigma_m_n_m
            - self.a_n_m_k * (t_k - self.melting_k)
            - GAS_CONSTANT_J_MOL_K * t_k * self.gamma_s_mol_m2 * (1.0 + k * self.activity).ln()
    }

    /// dσ/dT in N/(m K), analytic.
    pub fn dsigma_dt_n_m_k(&self, t_k: f64) -> f64 {
        let k = self.k1 * (-self.delta_h0_j_mol / (GAS_CONSTANT_J_MOL_K * t_k)).exp();
        let ka = k * self.activity;
        -self.a_n_m_k
            - GAS_CONSTANT_J_MOL_K * self.gamma_s_mol_m2 * (1.0 + ka).ln()
            - self.gamma_s_mol_m2 * self.delta_h0_j_mol * ka / (t_k * (1.0 + ka))
    }
}

/// `base` with the Sahoo surface tension; registered under `name`.
///
/// ```
/// use std::sync::Arc;
/// use keyhole_examples::sahoo_surface_tension::{SahooMaterial, SahooParameters};
/// use materials::{MaterialModel, MaterialRegistry};
/// let base = MaterialRegistry::with_builtins().get("Ti6Al4V").unwrap();
/// let m = SahooMaterial::new("Ti6Al4V-S", base, SahooParameters::iron_sulphur(0.02));
/// let mut reg = MaterialRegistry::with_builtins();
/// reg.register(Arc::new(m)).unwrap();
/// assert!(reg.get("Ti6Al4V-S").unwrap().surface_tension_n_m(2000.0) > 0.0);
/// ```
#[derive(Debug)]
pub struct SahooMaterial {
    name: String,
    base: Arc<dyn MaterialModel>,
    params: SahooParameters,
}

impl SahooMaterial {
    /// Wraps `base`.
    pub fn new(name: &str, base: Arc<dyn MaterialModel>, params: SahooParameters) -> Self {
        SahooMaterial { name: name.to_string(), base, params }
    }
}

impl MaterialModel for SahooMaterial {
    fn name(&self) -> &str {
        &self.name
    }
    fn surface_tension_n_m(&self, t_k: f64) -> f64 {
        self.params.sigma_n_m(t_k)
    }
    fn surface_tension_gradient_n_m_k(&self, t_k: f64) -> f64 {
        self.params.dsigma_dt_n_m_k(t_k)
    }
    // Everything else: the base material.
    fn molar_mass_kg_mol(&self) -> f64 {
        self.base.molar_mass_kg_mol()
    }
    fn solidus_k(&self) -> f64 {
        self.base.solidus_k()
    }
    fn liquidus_k(&self) -> f64 {
        self.base.liquidus_k()
    }
    fn boiling_k(&self) -> f64 {
        self.base.boiling_k()
    }
    fn latent_heat_fusion_j_kg(&self) -> f64 {
        self.base.latent_heat_fusion_j_kg()
    }
    fn latent_heat_evaporation_j_kg(&self) -> f64 {
        self.base.latent_heat_evaporation_j_kg()
    }
    fn density_kg_m3(&self, t_k: f64) -> f64 {
        self.base.density_kg_m3(t_k)
    }
    fn thermal_conductivity_w_m_k(&self, t_k: f64) -> f64 {
        self.base.thermal_conductivity_w_m_k(t_k)
    }
    fn specific_heat_j_kg_k(&self, t_k: f64) -> f64 {
        self.base.specific_heat_j_kg_k(t_k)
    }
    fn dynamic_viscosity_pa_s(&self, t_k: f64) -> f64 {
        self.base.dynamic_viscosity_pa_s(t_k)
    }
    fn youngs_modulus_pa(&self, t_k: f64) -> f64 {
        self.base.youngs_modulus_pa(t_k)
    }
    fn poisson_ratio(&self) -> f64 {
        self.base.poisson_ratio()
    }
    fn specific_enthalpy_j_kg(&self, t_k: f64) -> f64 {
        self.base.specific_enthalpy_j_kg(t_k)
    }
    fn temperature_k(&self, h_j_kg: f64) -> f64 {
        self.base.temperature_k(h_j_kg)
    }
    fn liquid_fraction(&self, h_j_kg: f64) -> f64 {
        self.base.liquid_fraction(h_j_kg)
    }
    fn recoil_coefficient(&self) -> f64 {
        self.base.recoil_coefficient()
    }
    fn evaporation_flux_factor(&self) -> f64 {
        self.base.evaporation_flux_factor()
    }
    fn refractive_index(&self, wavelength_m: f64, state: OpticalState) -> Option<Complex<f64>> {
        self.base.refractive_index(wavelength_m, state)
    }
    fn fixed_absorptance(&self) -> Option<f64> {
        self.base.fixed_absorptance()
    }
}
