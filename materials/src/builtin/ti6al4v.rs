//! Ti-6Al-4V: the "Mills 2002" set used by LPBF codes.

use super::linspace;
use crate::{Curve, Material, MaterialData, OpticalData};

/// β-transus of Ti-6Al-4V, 1268 K [V: Mills set]. The c_p and λ fits change
/// there; the tables step over 1 K (1268 → 1269 K).
pub const BETA_TRANSUS_K: f64 = 1268.0;

/// The data of Ti-6Al-4V.
///
/// | quantity | value | source |
/// |---|---|---|
/// | M | 45.85 g/mol (90/6/4 wt %) | [D] |
/// | T_s, T_l | 1877 K, 1923 K | [V] Mills 2002 via zomorodiyan/microgravity_keyhole |
/// | T_b | 3315 K (common in models; reproduces the 2.1 bar anchor at T_b + 300 K) | [R] |
/// | L_f, L_v | 2.86e5 J/kg, 9.83e6 J/kg | [V] Mills 2002 |
/// | c_p | 483.04 + 0.215 T (T < 1268 K); 412.7 + 0.1801 T (1268–1923 K); 831 liquid | [V] / [R] Mills 2002 |
/// | λ | 1.2595 + 0.0157 T (< 1268 K); 3.5127 + 0.0127 T (to T_l); −12.752 + 0.024 T liquid | [R] Mills 2002 fits |
/// | ρ | 4420 kg/m³ at 298 K, solid by α_lin = 8.6e-6 /K; liquid 4616.5 − 0.254 T (4128 at T_l) — chosen over Mills' 3920 at T_l, which disagrees by 5 % | [V] / [V] levitation-based set (repo above) |
/// | μ_l | ln(μ/mPa s) = −1.6 + 5346/T (3.25 mPa s at T_l), sampled every 100 K | [V] Mills 2002 |
/// | σ | 1.389 − 9.017e-4 (T − 1933.15 K) N/m — chosen over Wunderlich 2008 (1.52 at T_l) | [V] Schneider, Egry et al. 2002, IJT |
/// | E, ν | 113.8 GPa, 0.342 (annealed), held constant | [R] ASM Handbook / MatWeb |
/// | n + ik | pure Ti as proxy: 3.42 + 3.99i (1030 nm), 3.47 + 4.01i (1070 nm), also for the liquid (Brillo 2019 give a liquid-Ti emissivity of 0.37, close to A₀ = 0.386 here) | [R] Johnson & Christy 1974 |
pub fn ti6al4v_data() -> MaterialData {
    let (ts, tl, tb) = (1877.0, 1923.0, 3315.0);
    let bt = BETA_TRANSUS_K;
    let cp1 = |t: f64| 483.04 + 0.215 * t;
    let cp2 = |t: f64| 412.7 + 0.1801 * t;
    let k1 = |t: f64| 1.2595 + 0.0157 * t;
    let k2 = |t: f64| 3.5127 + 0.0127 * t;
    let k3 = |t: f64| -12.752 + 0.024 * t;
    let rho_l = |t: f64| 4616.5 - 0.254 * t;
    let sigma = |t: f64| 1.389 - 9.017e-4 * (t - 1933.15);
    let mut mu_t = vec![tl];
    mu_t.extend(linspace(2000.0, 3300.0, 14));
    let nk = vec![[1030e-9, 3.42, 3.99], [1070e-9, 3.47, 4.01]];
    MaterialData {
        name: "Ti6Al4V".into(),
        source: "Ti-6Al-4V (Mills 2002 set); see materials::builtin::ti6al4v_data for the sources".into(),
        molar_mass_kg_mol: 45.85e-3,
        solidus_k: ts,
        liquidus_k: tl,
        boiling_k: tb,
        latent_heat_fusion_j_kg: 2.86e5,
        latent_heat_evaporation_j_kg: 9.83e6,
        density_kg_m3: Curve::table(vec![
            [298.0, 4420.0],
            [ts, 4420.0 / (1.0 + 3.0 * 8.6e-6 * (ts - 298.0))],
            [tl, rho_l(tl)],
            [tb, rho_l(tb)],
        ]),
        thermal_conductivity_w_m_k: Curve::table(vec![
            [300.0, k1(300.0)],
            [bt, k1(bt)],
            [bt + 1.0, k2(bt + 1.0)],
            [tl, k2(tl)],
            [tl + 1.0, k3(tl + 1.0)],
            [tb, k3(tb)],
        ]),
        specific_heat_j_kg_k: Curve::table(vec![
            [300.0, cp1(300.0)],
            [bt, cp1(bt)],
            [bt + 1.0, cp2(bt + 1.0)],
            [tl, cp2(tl)],
            [tl + 1.0, 831.0],
        ]),
        dynamic_viscosity_pa_s: Curve::sampled(&mu_t, |t| 1e-3 * (-1.6 + 5346.0 / t).exp()),
        surface_tension_n_m: Curve::table(vec![[tl, sigma(tl)], [tb, sigma(tb)]]),
        surface_tension_gradient_n_m_k: None,
        youngs_modulus_pa: Curve::Constant(113.8e9),
        poisson_ratio: 0.342,
        recoil_coefficient: crate::DEFAULT_RECOIL_COEFFICIENT,
        evaporation_flux_factor: crate::DEFAULT_EVAPORATION_FLUX_FACTOR,
        optics: OpticalData { solid_nk: nk.clone(), liquid_nk: nk, fixed_absorptance: None },
    }
}

/// Ti-6Al-4V as a validated [`Material`].
pub fn ti6al4v() -> Material {
    Material::new(ti6al4v_data(), "built-in Ti6Al4V").expect("built-in Ti6Al4V data is valid")
}
