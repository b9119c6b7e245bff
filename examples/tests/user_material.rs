//! The user-defined Sahoo material: analytic dσ/dT against finite differences,
//! reduction to the linear law without solute, and the registry/report path.

use std::sync::Arc;

use keyhole_examples::sahoo_surface_tension::{SahooMaterial, SahooParameters};
use materials::MaterialRegistry;

#[test]
fn analytic_gradient_matches_finite_differences_to_1e_6() {
    let p = SahooParameters::iron_sulphur(0.02);
    for t in [1800.0, 2000.0, 2400.0, 3000.0] {
        let d = 1e-2;
        let fd = (p.sigma_n_m(t + d) - p.sigma_n_m(t - d)) / (2.0 * d);
        assert!((fd - p.dsigma_dt_n_m_k(t)).abs() <= 1e-6 * fd.abs().max(1e-4), "{t} K: {fd} vs {}", p.dsigma_dt_n_m_k(t));
    }
}

#[test]
fn without_solute_the_linear_law_is_recovered() {
    let p = SahooParameters::iron_sulphur(0.0);
    for t in [1809.0, 2200.0] {
        assert!((p.sigma_n_m(t) - (1.943 - 4.3e-4 * (t - 1809.0))).abs() < 1e-12);
        assert!((p.dsigma_dt_n_m_k(t) + 4.3e-4).abs() < 1e-15);
    }
}

/// Sahoo et al.'s central result: with 0.02 wt % S dσ/dT is positive just above
/// melting and negative at high temperature (Marangoni reversal).
#[test]
fn surface_active_solute_reverses_the_gradient() {
    let p = SahooParameters::iron_sulphur(0.02);
    assert!(p.dsigma_dt_n_m_k(1850.0) > 0.0);
    assert!(p.dsigma_dt_n_m_k(3000.0) < 0.0);
}

#[test]
fn registered_model_is_shown_like_a_builtin() {
    let mut reg = MaterialRegistry::with_builtins();
    let base = reg.get("Ti6Al4V").unwrap();
    reg.register(Arc::new(SahooMaterial::new("Ti6Al4V-S", base.clone(), SahooParameters::iron_sulphur(0.02)))).unwrap();
    let m = reg.get("ti6al4v-s").unwrap();
    let temps = [2000.0, 2500.0];
    let report = weld_app::commands::materials::show(m.as_ref(), &temps, 1070e-9).unwrap();
    assert_eq!(report["name"], "Ti6Al4V-S");
    let sigma = report["properties"].as_array().unwrap().iter().find(|p| p["name"] == "surface_tension").unwrap();
    for (i, t) in temps.iter().enumerate() {
        assert_eq!(sigma["values"][i].as_f64().unwrap(), m.surface_tension_n_m(*t));
    }
    // delegated properties are the base's
    assert_eq!(m.density_kg_m3(2500.0), base.density_kg_m3(2500.0));
    assert_eq!(m.temperature_k(1.5e6), base.temperature_k(1.5e6));
}
