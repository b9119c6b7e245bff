//! Built-in property values at reference temperatures against the cited tables
//! (shared/reference/materials.md). Table rows are reproduced exactly (1e-9);
//! formula values sampled into tables within the stated tolerance.

use materials::{MaterialModel, OpticalState, builtin};

fn close(a: f64, b: f64, rel: f64, what: &str) {
    assert!((a - b).abs() <= rel * b.abs(), "{what}: {a} vs {b} (tolerance {rel})");
}

#[test]
fn aluminium_values() {
    let al = builtin::aluminium();
    close(al.molar_mass_kg_mol(), 26.98e-3, 1e-12, "M");
    close(al.boiling_k(), 2792.0, 1e-12, "T_b");
    close(0.5 * (al.solidus_k() + al.liquidus_k()), 933.47, 1e-12, "T_m");
    close(al.latent_heat_fusion_j_kg(), 3.97e5, 1e-12, "L_f");
    close(al.latent_heat_evaporation_j_kg(), 1.09e7, 1e-12, "L_v");
    close(al.density_kg_m3(293.0), 2700.0, 1e-9, "rho_s(293)");
    // Assael 2006 liquid density, linear: exact.
    close(al.density_kg_m3(1500.0), 2377.23 - 0.311 * (1500.0 - 933.47), 1e-9, "rho_l(1500)");
    close(al.thermal_conductivity_w_m_k(300.0), 237.0, 1e-9, "k(300)");
    close(al.thermal_conductivity_w_m_k(1200.0), 91.0, 1e-9, "k_l");
    close(al.specific_heat_j_kg_k(298.0), 897.0, 1e-9, "cp(298)");
    close(al.specific_heat_j_kg_k(800.0), 1146.0, 1e-9, "cp(800)");
    close(al.specific_heat_j_kg_k(1500.0), 1177.0, 1e-9, "cp_l");
    close(al.surface_tension_n_m(933.47), 1.05, 1e-9, "sigma(T_m)");
    close(al.surface_tension_gradient_n_m_k(1500.0), -0.25e-3, 1e-9, "dsigma/dT");
    // Assael viscosity 1.34 mPa s at T_m (the formula sampled every 100 K: 1 %).
    close(al.dynamic_viscosity_pa_s(933.47), 1.34e-3, 0.01, "mu(T_m)");
    let mu_1450 = 1e-3 * 10f64.powf(-0.7324 + 803.49 / 1450.0);
    close(al.dynamic_viscosity_pa_s(1450.0), mu_1450, 0.01, "mu(1450)");
    // Rakić solid and Drude liquid at 1070 nm: A0 = 0.049 and 0.089 (given to 2 digits).
    let a0 = |n: materials::Complex<f64>| 4.0 * n.re / ((n.re + 1.0).powi(2) + n.im * n.im);
    close(a0(al.refractive_index(1070e-9, OpticalState::Solid).unwrap()), 0.049, 0.02, "A0 solid");
    close(a0(al.refractive_index(1030e-9, OpticalState::Liquid).unwrap()), 0.089, 0.02, "A0 liquid");
    assert!(al.refractive_index(10.6e-6, OpticalState::Solid).is_none(), "no data at CO2 wavelength");
}

#[test]
fn ti6al4v_values() {
    let ti = builtin::ti6al4v();
    close(ti.solidus_k(), 1877.0, 1e-12, "T_s");
    close(ti.liquidus_k(), 1923.0, 1e-12, "T_l");
    close(ti.boiling_k(), 3315.0, 1e-12, "T_b");
    close(ti.latent_heat_fusion_j_kg(), 2.86e5, 1e-12, "L_f");
    close(ti.latent_heat_evaporation_j_kg(), 9.83e6, 1e-12, "L_v");
    close(ti.density_kg_m3(298.0), 4420.0, 1e-9, "rho(298)");
    close(ti.density_kg_m3(2500.0), 4616.5 - 0.254 * 2500.0, 1e-9, "rho_l(2500)");
    close(ti.specific_heat_j_kg_k(1000.0), 483.04 + 0.215 * 1000.0, 1e-9, "cp(1000)");
    close(ti.specific_heat_j_kg_k(1500.0), 412.7 + 0.1801 * 1500.0, 1e-9, "cp(1500)");
    close(ti.specific_heat_j_kg_k(2500.0), 831.0, 1e-9, "cp_l");
    close(ti.thermal_conductivity_w_m_k(1000.0), 1.2595 + 0.0157 * 1000.0, 1e-9, "k(1000)");
    close(ti.thermal_conductivity_w_m_k(1500.0), 3.5127 + 0.0127 * 1500.0, 1e-9, "k(1500)");
    close(ti.thermal_conductivity_w_m_k(1923.0 + 1.0), 33.4, 0.01, "k_l(T_l)");
    close(ti.dynamic_viscosity_pa_s(1923.0), 3.25e-3, 0.01, "mu(T_l)");
    close(ti.surface_tension_n_m(1933.15), 1.389, 1e-9, "sigma(1660 C)");
    close(ti.surface_tension_gradient_n_m_k(2500.0), -9.017e-4, 1e-9, "dsigma/dT");
    let n = ti.refractive_index(1030e-9, OpticalState::Solid).unwrap();
    close(4.0 * n.re / ((n.re + 1.0).powi(2) + n.im * n.im), 0.386, 0.01, "A0");
}

#[test]
fn almg3_values() {
    let a = builtin::almg3();
    close(a.density_kg_m3(293.0), 2670.0, 1e-9, "rho");
    close(a.solidus_k(), 878.0, 1e-12, "T_s");
    close(a.liquidus_k(), 915.0, 1e-12, "T_l");
    close(a.boiling_k(), 2139.0, 1e-12, "T_b (ideal solution, gamma_Mg = 0.5)");
    close(a.thermal_conductivity_w_m_k(293.0), 132.0, 1e-9, "k");
    close(a.specific_heat_j_kg_k(293.0), 900.0, 1e-9, "cp");
}
