//! Enthalpy method: h(T) ↔ T(h) round trip, continuity, monotonicity, liquid
//! fraction, and dh/dT = c_p outside the mushy zone, for every built-in.

use materials::{MaterialModel, builtin};

fn builtins() -> Vec<materials::Material> {
    vec![builtin::aluminium(), builtin::almg3(), builtin::ti6al4v()]
}

/// T(h(T)) = T within 1e-9 relative over 300 K … T_boil + 1500 K.
#[test]
fn round_trip_within_1e_9_relative() {
    for m in builtins() {
        let t_max = m.boiling_k() + 1500.0;
        let n = 200_000;
        for i in 0..=n {
            let t = 300.0 + (t_max - 300.0) * i as f64 / n as f64;
            let back = m.temperature_k(m.specific_enthalpy_j_kg(t));
            assert!(((back - t) / t).abs() <= 1e-9, "{}: T = {t} K -> {back} K", m.name());
        }
        // and the other way round, h(T(h)) = h
        let (h0, h1) = (m.specific_enthalpy_j_kg(300.0), m.specific_enthalpy_j_kg(t_max));
        for i in 0..=10_000 {
            let h = h0 + (h1 - h0) * i as f64 / 10_000.0;
            let back = m.specific_enthalpy_j_kg(m.temperature_k(h));
            assert!((back - h).abs() <= 1e-9 * h1.abs(), "{}: h = {h} -> {back}", m.name());
        }
    }
}

/// h is continuous: across every breakpoint the jump over ±ε is bounded by
/// max(dh/dT)·2ε (1 % slack for rounding), and strictly increasing.
#[test]
fn enthalpy_continuous_and_strictly_increasing() {
    for m in builtins() {
        let t_max = m.boiling_k() + 1500.0;
        let mushy_slope = m.latent_heat_fusion_j_kg() / (m.liquidus_k() - m.solidus_k());
        let max_slope = 2000.0 + mushy_slope;
        let mut breakpoints = vec![m.solidus_k(), m.liquidus_k()];
        breakpoints.extend([293.0, 298.0, 300.0, 800.0, 1268.0, 1269.0, 1924.0, m.boiling_k()]);
        for t in breakpoints {
            let eps = 1e-6;
            let jump = m.specific_enthalpy_j_kg(t + eps) - m.specific_enthalpy_j_kg(t - eps);
            assert!(jump > 0.0 && jump <= 1.01 * max_slope * 2.0 * eps, "{}: jump {jump} J/kg at {t} K", m.name());
        }
        let mut prev = f64::NEG_INFINITY;
        for i in 0..=100_000 {
            let t = 300.0 + (t_max - 300.0) * i as f64 / 100_000.0;
            let h = m.specific_enthalpy_j_kg(t);
            assert!(h > prev, "{}: h not increasing at {t} K", m.name());
            prev = h;
        }
    }
}

/// f_l is 0 up to the solidus, 1 from the liquidus, linear in T in between,
/// and the latent heat released over the mushy zone equals L_f.
#[test]
fn liquid_fraction_over_the_mushy_zone() {
    for m in builtins() {
        let (ts, tl) = (m.solidus_k(), m.liquidus_k());
        assert_eq!(m.liquid_fraction(m.specific_enthalpy_j_kg(ts - 1.0)), 0.0);
        assert!(m.liquid_fraction(m.specific_enthalpy_j_kg(ts)).abs() < 1e-9);
        assert!((m.liquid_fraction(m.specific_enthalpy_j_kg(tl)) - 1.0).abs() < 1e-9);
        assert_eq!(m.liquid_fraction(m.specific_enthalpy_j_kg(tl + 1.0)), 1.0);
        for s in [0.1, 0.25, 0.5, 0.9] {
            let t = ts + s * (tl - ts);
            let fl = m.liquid_fraction(m.specific_enthalpy_j_kg(t));
            assert!((fl - s).abs() < 1e-9, "{}: f_l({t} K) = {fl}, expected {s}", m.name());
        }
        // Δh over [Ts, Tl] = ∫c_p dT + L_f; c_p is linear per segment so the
        // midpoint-free trapezoid on a fine grid is exact to rounding.
        let n = 10_000;
        let sensible: f64 = (0..n)
            .map(|i| {
                let (a, b) = (ts + (tl - ts) * i as f64 / n as f64, ts + (tl - ts) * (i + 1) as f64 / n as f64);
                0.5 * (m.specific_heat_j_kg_k(a) + m.specific_heat_j_kg_k(b)) * (b - a)
            })
            .sum();
        let dh = m.specific_enthalpy_j_kg(tl) - m.specific_enthalpy_j_kg(ts);
        let rel = (dh - sensible - m.latent_heat_fusion_j_kg()).abs() / m.latent_heat_fusion_j_kg();
        assert!(rel < 1e-3, "{}: latent heat over the mushy zone off by {rel}", m.name());
    }
}

/// Outside the mushy zone dh/dT equals c_p (central difference, 1e-6 relative).
#[test]
fn enthalpy_slope_is_specific_heat() {
    for m in builtins() {
        for t in [350.0, 600.0, 1000.0, 1500.0, 2500.0, 3000.0, 4000.0] {
            if t > m.solidus_k() - 2.0 && t < m.liquidus_k() + 2.0 {
                continue;
            }
            let d = 1e-3;
            let slope = (m.specific_enthalpy_j_kg(t + d) - m.specific_enthalpy_j_kg(t - d)) / (2.0 * d);
            let cp = m.specific_heat_j_kg_k(t);
            assert!((slope - cp).abs() / cp < 1e-6, "{}: dh/dT = {slope}, c_p = {cp} at {t} K", m.name());
        }
    }
}

/// h(298.15 K) = 0 for the built-ins.
#[test]
fn enthalpy_zero_at_reference_temperature() {
    for m in builtins() {
        assert!(m.specific_enthalpy_j_kg(materials::ENTHALPY_ZERO_K).abs() < 1e-9);
    }
}
