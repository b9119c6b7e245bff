//! Saturation and recoil pressure, HKL fluxes against the anchor values of
//! shared/reference/materials.md.

use materials::{MaterialModel, builtin};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn saturation_pressure_is_one_atmosphere_at_boiling() {
    for m in [builtin::aluminium(), builtin::almg3(), builtin::ti6al4v()] {
        assert!(rel(m.saturation_pressure_pa(m.boiling_k()), 101_325.0) < 1e-12, "{}", m.name());
    }
}

/// Anchors within 1 %: 0.54 p_sat(Al, T_b) = 0.547 bar; Al at T_b + 300 K
/// 1.87 bar. The Ti64 anchor at T_b + 300 K is given to two digits only
/// (2.1 bar; the same formula with M L_v / R = 54 207 K gives 2.125 bar), so it
/// is checked to its stated precision, ±0.05 bar.
#[test]
fn recoil_pressure_anchors() {
    let al = builtin::aluminium();
    let ti = builtin::ti6al4v();
    assert!(rel(al.recoil_pressure_pa(al.boiling_k()), 0.547e5) < 0.01);
    assert!(rel(al.recoil_pressure_pa(al.boiling_k() + 300.0), 1.87e5) < 0.01);
    assert!((ti.recoil_pressure_pa(ti.boiling_k() + 300.0) - 2.1e5).abs() <= 0.05e5);
}

/// M L_v / R = 35 372 K (Al) and 54 207 K (Ti64) within 0.1 %: checked through
/// the slope of ln p_sat against 1/T.
#[test]
fn clausius_clapeyron_slope() {
    for (m, theta) in [(builtin::aluminium(), 35_372.0), (builtin::ti6al4v(), 54_207.0)] {
        let (t1, t2) = (2000.0, 3000.0);
        let slope = (m.saturation_pressure_pa(t1).ln() - m.saturation_pressure_pa(t2).ln()) / (1.0 / t2 - 1.0 / t1);
        assert!(rel(slope, theta) < 1e-3, "{}: {slope}", m.name());
    }
}

/// Al at T_b: j ≈ 36 kg/(m² s) and q = j L_v ≈ 0.39 GW/m² (anchors given to two
/// digits, so within 1.5 %).
#[test]
fn hertz_knudsen_langmuir_anchors() {
    let al = builtin::aluminium();
    let tb = al.boiling_k();
    assert!(rel(al.evaporation_mass_flux_kg_m2_s(tb), 36.0) < 0.015);
    assert!(rel(al.evaporation_heat_flux_w_m2(tb), 0.39e9) < 0.015);
    // q = j L_v exactly
    assert!(rel(al.evaporation_heat_flux_w_m2(3000.0), al.evaporation_mass_flux_kg_m2_s(3000.0) * 1.09e7) < 1e-12);
}
