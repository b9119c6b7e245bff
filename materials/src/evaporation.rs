//! Saturation pressure and evaporation fluxes.
//!
//! * Clausius–Clapeyron: p_sat(T) = p_ref exp[(M L_v / R)(1/T_b − 1/T)], p_ref = 101 325 Pa.
//! * Hertz–Knudsen–Langmuir with back-flux: j = (1 − β_r) p_sat(T) √(M / (2π R T)).
//!
//! Anchors (`shared/reference/materials.md`): Al at T_b: 0.54 p_sat = 0.547 bar,
//! j ≈ 36 kg/(m² s), q = j L_v ≈ 0.39 GW/m².

use crate::model::{ATMOSPHERIC_PRESSURE_PA, GAS_CONSTANT_J_MOL_K};

/// Clausius–Clapeyron saturation pressure in Pa, anchored at 1 atm at `boiling_k`.
///
/// ```
/// let p = materials::evaporation::clausius_clapeyron_pa(2792.0, 2792.0, 0.02698, 1.09e7);
/// assert!((p - 101_325.0).abs() < 1e-9);
/// ```
pub fn clausius_clapeyron_pa(t_k: f64, boiling_k: f64, molar_mass_kg_mol: f64, latent_heat_evaporation_j_kg: f64) -> f64 {
    let theta = molar_mass_kg_mol * latent_heat_evaporation_j_kg / GAS_CONSTANT_J_MOL_K;
    ATMOSPHERIC_PRESSURE_PA * (theta * (1.0 / boiling_k - 1.0 / t_k)).exp()
}

/// Hertz–Knudsen–Langmuir net mass flux in kg/(m² s).
///
/// `flux_factor` is (1 − β_r), the share of the one-way flux that does not
/// return to the surface (0.82 by default in the built-in models).
pub fn hertz_knudsen_langmuir_kg_m2_s(saturation_pressure_pa: f64, t_k: f64, molar_mass_kg_mol: f64, flux_factor: f64) -> f64 {
    flux_factor * saturation_pressure_pa * (molar_mass_kg_mol / (2.0 * std::f64::consts::PI * GAS_CONSTANT_J_MOL_K * t_k)).sqrt()
}
