//! Phases from enthalpy: solid particles are held, mushy particles are damped by
//! the Carman–Kozeny drag K = C (1 − f_l)²/(f_l³ + 1e-3) (implicit: v ← v/(1 + Δt K)),
//! liquid particles move freely.

use std::sync::Arc;

use sph_core::geometry::{Shape, ShapeOp};
use sph_core::kernel::{Dimension, WendlandC2};
use sph_core::nalgebra::Vector3;
use sph_core::validation::ConstantMaterial;
use sph_core::{BlockSpec, Domain, MaterialSlot, Phase, Solver, SolverConfig, TaitEos};

fn block(temperature_k: f64, drag: f64) -> Solver<WendlandC2> {
    let dx = 1e-4;
    let l = 20.0 * dx;
    let mut domain = Domain::new(Dimension::Two, Vector3::zeros(), Vector3::new(l, l, 0.0));
    domain.periodic = [true, true, false];
    let mut cfg = SolverConfig::new(domain);
    cfg.heat = false;
    cfg.mushy_drag_1_s = drag;
    let mut m = ConstantMaterial::liquid(2400.0, 1e-3);
    m.solidus_k = 900.0;
    m.liquidus_k = 1000.0;
    m.latent_heat_j_kg = 4e5;
    let slot =
        MaterialSlot { model: Arc::new(m), eos: TaitEos { sound_speed_m_s: 10.0, gamma: 7.0, reference_density_kg_m3: Some(2400.0) } };
    let mut s = Solver::new(WendlandC2, cfg, vec![slot], dx, 1.3).unwrap();
    let b = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(l, l, 0.0) };
    s.add_block(&BlockSpec {
        material: 0,
        shapes: vec![(ShapeOp::Fill, b)],
        temperature_k,
        velocity_m_s: Vector3::new(0.1, 0.0, 0.0),
        wall: false,
        fixed_temperature: false,
    })
    .unwrap();
    s
}

#[test]
fn liquid_translates_mushy_is_damped_solid_is_held() {
    // Liquid: a uniformly translating periodic block feels no force.
    let mut s = block(1100.0, 1e4);
    assert!(s.particles().phase.iter().all(|&p| p == Phase::Liquid));
    for _ in 0..50 {
        s.step().unwrap();
    }
    assert!(s.particles().velocity.iter().all(|v| (v.x - 0.1).abs() < 1e-12 && v.y.abs() < 1e-12));

    // Mushy at f_l = 1/2: K = 1e4 · 0.25 / 0.126 s⁻¹; the implicit update gives Π 1/(1 + Δt K).
    let mut s = block(950.0, 1e4);
    assert!(s.particles().phase.iter().all(|&p| p == Phase::Mushy));
    let k = 1e4 * 0.25 / (0.125 + 1e-3);
    let mut expected = 0.1;
    for _ in 0..50 {
        let info = s.step().unwrap();
        expected /= 1.0 + info.dt_s * k;
    }
    let t = s.time_s();
    for v in &s.particles().velocity {
        assert!((v.x - expected).abs() <= 1e-12 * 0.1, "mushy velocity {} vs {expected}", v.x);
    }
    // ... which is the exponential decay e^(−K t) to first order in Δt K.
    let dt_k = k * t / 50.0;
    assert!(((expected / 0.1) - (-k * t).exp()).abs() <= 0.5 * dt_k * k * t * (-k * t).exp() * 1.1 + 1e-12);

    // Solid: held in place.
    let mut s = block(800.0, 1e4);
    let x0 = s.particles().position.clone();
    s.step().unwrap();
    assert!(s.particles().phase.iter().all(|&p| p == Phase::Solid));
    assert_eq!(s.particles().position, x0);
    assert!(s.particles().velocity.iter().all(|v| v.norm() == 0.0));
}
