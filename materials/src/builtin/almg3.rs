//! AlMg3 (EN AW-5754), the alloy of the aluminium weld's experiments
//! (Wagner et al. 2021 used AA1050A, AA5754 and AA6016).

use crate::{Curve, Material, MaterialData};

/// The data of AlMg3 (AA5754). Provisional: the handbook values below are [R].
///
/// | quantity | value | source |
/// |---|---|---|
/// | composition | Mg 2.6–3.6 wt % (x_Mg = 0.033) | [R] EN 573 / [D] |
/// | ρ | 2670 kg/m³ at 293 K, solid at T_s by α_lin = 23.1e-6 /K; liquid as pure Al scaled by 2670/2700 | [R] handbooks / [D] |
/// | T_s, T_l | 878 K, 915 K (mid of 873–883 and 913–918 K) | [R] handbooks |
/// | λ | 132 W/(m K) at 293 K (range 125–147), liquid 91 as pure Al | [R] / [R] Mills 2002 (pure Al) |
/// | c_p | 900 J/(kg K), liquid 1177 as pure Al | [R] / [R] JANAF |
/// | T_b | 2139 K: ideal-solution p_total = 1 atm temperature for γ_Mg = 0.5 (1955 K for γ_Mg = 1, 2289 K for 0.3) | [D] materials.md |
/// | L_v, M | pure Al's 1.09e7 J/kg and 26.98 g/mol: a single-species Clausius–Clapeyron anchored at the alloy's 1-atm temperature (Mg-rich vapour is not modelled) | [D] |
/// | L_f | 3.97e5 J/kg (pure Al) | [V] |
/// | μ, σ | pure Al's liquid values (Mg lowers σ; Garcia-Cordovilla 1986 give 0.865 N/m oxidised) | [R] |
/// | E, ν | 70 GPa, 0.33 | [R] ASM Handbook Vol. 2 (5754-O) |
/// | optics | pure Al's n + ik (no alloy data found) | [R] Rakić 1995 / [D] Drude |
pub fn almg3_data() -> MaterialData {
    let al = super::aluminium_data();
    let (ts, tl, tb) = (878.0, 915.0, 2139.0);
    let scale = 2670.0 / 2700.0;
    let rho_l = |t: f64| scale * (2377.23 - 0.311 * (t - super::aluminium::MELTING_K));
    MaterialData {
        name: "AlMg3".into(),
        source: "AA5754; see materials::builtin::almg3_data for the sources".into(),
        solidus_k: ts,
        liquidus_k: tl,
        boiling_k: tb,
        density_kg_m3: Curve::table(vec![
            [293.0, 2670.0],
            [ts, 2670.0 / (1.0 + 3.0 * 23.1e-6 * (ts - 293.0))],
            [tl, rho_l(tl)],
            [tb, rho_l(tb)],
        ]),
        thermal_conductivity_w_m_k: Curve::table(vec![[293.0, 132.0], [ts, 132.0], [tl, 91.0]]),
        specific_heat_j_kg_k: Curve::table(vec![[293.0, 900.0], [ts, 900.0], [tl, 1177.0]]),
        surface_tension_n_m: Curve::table(vec![[tl, 1.05 - 0.25e-3 * (tl - 933.47)], [tb, 1.05 - 0.25e-3 * (tb - 933.47)]]),
        youngs_modulus_pa: Curve::Constant(70e9),
        ..al
    }
}

/// AlMg3 as a validated [`Material`].
pub fn almg3() -> Material {
    Material::new(almg3_data(), "built-in AlMg3").expect("built-in AlMg3 data is valid")
}
