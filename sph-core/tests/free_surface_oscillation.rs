//! Mode-2 oscillation of a 3D drop (Rayleigh/Lamb, validation.md):
//! ω² = 8σ/(ρR³), amplitude damping time τ = R²/(5ν). The drop starts round with
//! the potential flow of mode 2, v = A (−x, −y, 2z) (relative to the centre),
//! and the z semi-extent (second moment) is tracked. Test liquid ρ = 1000 kg/m³,
//! σ = 0.1 N/m, μ = 0.01 Pa s, R = 1 mm: period 7.03 ms, τ = 20 ms.
//! Period from the zero crossings of D = ⟨z²⟩ − ½(⟨x²⟩ + ⟨y²⟩) within 5 %, damping
//! time from the half-cycle peaks of |D| within 20 %.

mod free_surface_common;

use free_surface_common::test_liquid;
use sph_core::free_surface::CsfSurfaceTension;
use sph_core::geometry::{Shape, ShapeOp};
use sph_core::kernel::{Dimension, WendlandC2};
use sph_core::nalgebra::Vector3;
use sph_core::{BlockSpec, Domain, MaterialSlot, Solver, SolverConfig, TaitEos};

const RHO: f64 = 1000.0;
const MU: f64 = 0.01;
const SIGMA: f64 = 0.1;
const R_M: f64 = 1e-3;

/// Returns (period error, damping error).
fn oscillation(cells_per_radius: f64, periods: f64) -> (f64, f64) {
    let dx = R_M / cells_per_radius;
    let c = Vector3::repeat(2.0 * R_M);
    let domain = Domain::new(Dimension::Three, Vector3::zeros(), Vector3::repeat(4.0 * R_M));
    let mut cfg = SolverConfig::new(domain);
    cfg.heat = false;
    let slot = MaterialSlot {
        model: test_liquid(RHO, MU, SIGMA, 0.0),
        eos: TaitEos { sound_speed_m_s: 5.0, gamma: 7.0, reference_density_kg_m3: None },
    };
    let mut s = Solver::new(WendlandC2, cfg, vec![slot], dx, 1.3).unwrap();
    let n = s
        .add_block(&BlockSpec {
            material: 0,
            shapes: vec![(ShapeOp::Fill, Shape::Sphere { centre_m: c, radius_m: R_M })],
            temperature_k: 300.0,
            velocity_m_s: Vector3::zeros(),
            wall: false,
            fixed_temperature: false,
        })
        .unwrap();
    let r_eff = (3.0 * n as f64 / (4.0 * std::f64::consts::PI)).cbrt() * dx;
    let omega = (8.0 * SIGMA / (RHO * r_eff.powi(3))).sqrt();
    let tau = r_eff * r_eff * RHO / (5.0 * MU);
    // Deformation amplitude ε = 0.15 (r = R(1 + ε sin ωt P₂)): pole velocity 2AR = εωR.
    let a = 0.15 * omega / 2.0;
    {
        let p = s.particles_mut();
        for i in 0..p.len() {
            let d = p.position[i] - c;
            p.velocity[i] = Vector3::new(-d.x, -d.y, 2.0 * d.z) * a;
        }
    }
    s.add_force(Box::new(CsfSurfaceTension::default()));
    let period = 2.0 * std::f64::consts::PI / omega;
    let end = periods * period;
    // Deformation signal D(t) = ⟨z²⟩ − ½(⟨x²⟩ + ⟨y²⟩).
    let mut samples: Vec<(f64, f64)> = Vec::new();
    while s.time_s() < end {
        s.step().unwrap();
        let p = s.particles();
        let (mut zz, mut xy) = (0.0, 0.0);
        for x in &p.position {
            let d = x - c;
            zz += d.z * d.z;
            xy += 0.5 * (d.x * d.x + d.y * d.y);
        }
        samples.push((s.time_s(), (zz - xy) / p.len() as f64));
    }
    // Zero crossings (linear interpolation) and extrema.
    let mut crossings = Vec::new();
    for w in samples.windows(2) {
        let (t0, d0) = w[0];
        let (t1, d1) = w[1];
        if d0 * d1 < 0.0 {
            crossings.push(t0 + (t1 - t0) * (-d0) / (d1 - d0));
        }
    }
    // One peak per half cycle: the largest |D| between successive crossings.
    let mut peaks: Vec<(f64, f64)> = Vec::new();
    let mut bounds = vec![0.0];
    bounds.extend(crossings.iter().copied());
    for w in bounds.windows(2) {
        let best = samples
            .iter()
            .filter(|(t, _)| *t > w[0] && *t < w[1])
            .fold((0.0, 0.0), |b, &(t, d)| if d.abs() > b.1 { (t, d.abs()) } else { b });
        if best.1 > 0.0 {
            peaks.push(best);
        }
    }
    let measured_period =
        if crossings.len() >= 3 { 2.0 * (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64 } else { f64::NAN };
    // Amplitude decays as e^(−t/τ); ⟨z²⟩ deformation is linear in the amplitude.
    let (first, last) = (peaks.first().copied(), peaks.last().copied());
    let measured_tau = match (first, last) {
        (Some(a0), Some(a1)) if a1.0 > a0.0 => (a1.0 - a0.0) / (a0.1 / a1.1).ln(),
        _ => f64::NAN,
    };
    let e_period = (measured_period - period).abs() / period;
    let e_tau = (measured_tau - tau).abs() / tau;
    println!(
        "R = {cells_per_radius} dx ({n} particles): period {measured_period:.4e} s vs {period:.4e} (error {e_period:.3e}); damping time {measured_tau:.4e} s vs R²/5ν = {tau:.4e} (error {e_tau:.3e}); {} crossings, {} peaks",
        crossings.len(),
        peaks.len()
    );
    (e_period, e_tau)
}

/// NOT within tolerance yet (kept `#[ignore]`, tolerances unchanged). Measured
/// (R = 8 Δx, 2 176 particles, ε = 0.15, 3 periods): period 9.13 ms vs 7.08 ms
/// (+29 %), damping time 37 ms vs R²/5ν = 20 ms (+85 %); with ε = 0.05 over
/// 2 periods: +23 % and +233 %. The static Laplace pressure is right (0.3 %), so
/// the restoring response to a *non-uniform* curvature is too weak; suspects: the
/// δ-weighted curvature filter and the constant-depth interface mapping.
/// `cargo test -p sph-core --release --test free_surface_oscillation -- --ignored --nocapture`
#[test]
#[ignore]
fn mode_2_oscillation_period_and_damping() {
    let (ep, et) = oscillation(8.0, 3.0);
    assert!(ep < 0.05, "period error {ep} ≥ 5 %");
    assert!(et < 0.2, "damping error {et} ≥ 20 %");
}
