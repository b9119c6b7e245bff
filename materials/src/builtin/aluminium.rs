//! Pure aluminium (Al 99.5+).

use super::linspace;
use crate::{Curve, Material, MaterialData, OpticalData};

/// Melting point of pure Al, 933.47 K [V: EngineeringToolbox].
pub const MELTING_K: f64 = 933.47;
/// Half width of the numerical melting interval (1 K): pure Al melts
/// congruently; the enthalpy method here releases L_f linearly over
/// [T_m − 1 K, T_m + 1 K] so that h(T) stays continuous and every property table
/// single-valued. L_f itself is unchanged.
pub const MELTING_HALF_WIDTH_K: f64 = 1.0;

/// The data of pure aluminium.
///
/// | quantity | value | source |
/// |---|---|---|
/// | M | 26.98 g/mol | [V] |
/// | T_m | 933.47 K (regularised to 932.47–934.47 K) | [V] EngineeringToolbox |
/// | T_b | 2792 K (CRC, 2519 °C; some tables 2743 K) | [V] CRC Handbook |
/// | L_f | 3.97e5 J/kg | [V] |
/// | L_v | 1.09e7 J/kg | [V] |
/// | ρ_s | 2700 kg/m³ at 293 K; at T_m from α_lin = 23.1e-6 /K: 2700/(1 + 3α ΔT) = 2585 | [V] / [D] |
/// | ρ_l | 2377.23 − 0.311 (T − 933.47) | [R] Assael et al. 2006, JPCRD 35:285 (±0.7 %) |
/// | μ_l | log10(μ/mPa s) = −0.7324 + 803.49/T (1.34 mPa s at T_m), sampled every 100 K | [R] Assael 2006 |
/// | λ | 237 (300 K), 210 (solid at T_m), 91 (liquid at T_m), held above | [V] / [R] Mills 2002 |
/// | c_p | 897 (298 K), 1146 (800 K), liquid 1177 J/(kg K) (31.75 J/(mol K)) | [V] Incropera / [R] JANAF |
/// | σ | 1.05 N/m at T_m (oxide-free), dσ/dT = −0.25e-3 N/(m K) | [V] Sarou-Kanian 2003, IJT 24:277 / [R] (spread −0.15…−0.35e-3) |
/// | E, ν | 68 GPa, 0.33 (annealed 1xxx), held constant | [R] ASM Handbook Vol. 2 |
/// | n + ik, solid | 1.40 + 9.85i (1030 nm), 1.37 + 10.31i (1070 nm) | [R] Rakić 1995, AO 34:4755 |
/// | n + ik, liquid | 3.03 + 10.96i (1030 nm), 3.23 + 11.31i (1070 nm) | [D] Drude, ρ_e = 24.2 µΩ cm, not a measurement |
pub fn aluminium_data() -> MaterialData {
    let (ts, tl) = (MELTING_K - MELTING_HALF_WIDTH_K, MELTING_K + MELTING_HALF_WIDTH_K);
    let tb = 2792.0;
    let alpha_lin = 23.1e-6;
    let rho_s_tm = 2700.0 / (1.0 + 3.0 * alpha_lin * (ts - 293.0));
    let rho_l = |t: f64| 2377.23 - 0.311 * (t - MELTING_K);
    let sigma = |t: f64| 1.05 - 0.25e-3 * (t - MELTING_K);
    let mut mu_t = vec![tl];
    mu_t.extend(linspace(1000.0, 2800.0, 19));
    MaterialData {
        name: "Al".into(),
        source: "pure aluminium; see materials::builtin::aluminium_data for the sources".into(),
        molar_mass_kg_mol: 26.98e-3,
        solidus_k: ts,
        liquidus_k: tl,
        boiling_k: tb,
        latent_heat_fusion_j_kg: 3.97e5,
        latent_heat_evaporation_j_kg: 1.09e7,
        density_kg_m3: Curve::table(vec![[293.0, 2700.0], [ts, rho_s_tm], [tl, rho_l(tl)], [tb, rho_l(tb)]]),
        thermal_conductivity_w_m_k: Curve::table(vec![[300.0, 237.0], [ts, 210.0], [tl, 91.0]]),
        specific_heat_j_kg_k: Curve::table(vec![[298.0, 897.0], [800.0, 1146.0], [tl, 1177.0]]),
        dynamic_viscosity_pa_s: Curve::sampled(&mu_t, |t| 1e-3 * 10f64.powf(-0.7324 + 803.49 / t)),
        surface_tension_n_m: Curve::table(vec![[MELTING_K, sigma(MELTING_K)], [tb, sigma(tb)]]),
        surface_tension_gradient_n_m_k: None,
        youngs_modulus_pa: Curve::Constant(68e9),
        poisson_ratio: 0.33,
        recoil_coefficient: crate::DEFAULT_RECOIL_COEFFICIENT,
        evaporation_flux_factor: crate::DEFAULT_EVAPORATION_FLUX_FACTOR,
        optics: OpticalData {
            solid_nk: vec![[1030e-9, 1.40, 9.85], [1070e-9, 1.37, 10.31]],
            liquid_nk: vec![[1030e-9, 3.03, 10.96], [1070e-9, 3.23, 11.31]],
            fixed_absorptance: None,
        },
    }
}

/// Pure aluminium as a validated [`Material`].
pub fn aluminium() -> Material {
    Material::new(aluminium_data(), "built-in Al").expect("built-in Al data is valid")
}
