//! Laplace pressure of a 3D droplet at rest: Δp = 2σ/R within 5 % (validation.md),
//! with the parasitic currents reported (max |v| and the capillary number μ|v|/σ).
//! Test liquid ρ = 1000 kg/m³, μ = 0.1 Pa s, σ = 0.1 N/m (Oh ≈ 0.3, so the drop
//! settles within a few ms) instead of a metal, whose σ/ρ and μ would make the
//! capillary and acoustic time steps needlessly small at this size.

mod free_surface_common;

use free_surface_common::{context, neighbours, test_liquid};
use sph_core::free_surface::{CsfSurfaceTension, FieldNeeds, InterfaceConfig, InterfaceField};
use sph_core::geometry::{Shape, ShapeOp};
use sph_core::kernel::{Dimension, WendlandC2};
use sph_core::nalgebra::Vector3;
use sph_core::{BlockSpec, Domain, MaterialSlot, Solver, SolverConfig, TaitEos};

const RHO: f64 = 1000.0;
const MU: f64 = 0.1;
const SIGMA: f64 = 0.1;
const R_M: f64 = 1e-3;

fn droplet(cells_per_radius: f64, sound_speed_m_s: f64) -> (Solver<WendlandC2>, f64) {
    let dx = R_M / cells_per_radius;
    let c = Vector3::repeat(2.0 * R_M);
    let domain = Domain::new(Dimension::Three, Vector3::zeros(), Vector3::repeat(4.0 * R_M));
    let mut cfg = SolverConfig::new(domain);
    cfg.heat = false;
    let slot = MaterialSlot {
        model: test_liquid(RHO, MU, SIGMA, 0.0),
        eos: TaitEos { sound_speed_m_s, gamma: 7.0, reference_density_kg_m3: None },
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
    // Radius of the sphere with the particles' volume.
    let r_eff = (3.0 * n as f64 / (4.0 * std::f64::consts::PI)).cbrt() * dx;
    (s, r_eff)
}

/// Runs the drop to rest and returns (Δp error, Δp measured, Δp exact, max |v|).
fn laplace(cells_per_radius: f64, end_s: f64) -> (f64, f64, f64, f64) {
    let (mut s, r_eff) = droplet(cells_per_radius, 5.0);
    s.add_force(Box::new(CsfSurfaceTension::default()));
    let c = Vector3::repeat(2.0 * R_M);
    let mut limits = std::collections::BTreeMap::new();
    let mut next_report = 0.0;
    // Δp = mean pressure inside r < R/2, averaged over the last 40 % of the run
    // (the residual oscillation of the settling drop is ±1.5 %).
    let (mut dp_sum, mut dp_n) = (0.0, 0u64);
    while s.time_s() < end_s {
        let info = s.step().unwrap();
        *limits.entry(info.limit.to_string()).or_insert(0u64) += 1;
        if s.time_s() > 0.6 * end_s {
            let p = s.particles();
            let (mut sum, mut n) = (0.0, 0usize);
            for i in 0..p.len() {
                if (p.position[i] - c).norm() < 0.5 * r_eff {
                    sum += p.pressure[i];
                    n += 1;
                }
            }
            dp_sum += sum / n as f64;
            dp_n += 1;
        }
        if std::env::var("LAPLACE_TRACE").is_ok() && s.time_s() >= next_report {
            next_report += 1e-3;
            let p = s.particles();
            let inner: Vec<f64> = (0..p.len()).filter(|&i| (p.position[i] - c).norm() < 0.5 * r_eff).map(|i| p.pressure[i]).collect();
            let vmax = p.velocity.iter().map(|v| v.norm()).fold(0.0, f64::max);
            println!(
                "t = {:.2e} s: Δp/(2σ/R) = {:.4}, max|v| = {vmax:.2e}",
                s.time_s(),
                inner.iter().sum::<f64>() / inner.len() as f64 / (2.0 * SIGMA / r_eff)
            );
        }
    }
    let p = s.particles();
    let mut vmax = 0.0f64;
    for i in 0..p.len() {
        vmax = vmax.max(p.velocity[i].norm());
    }
    let dp = dp_sum / dp_n as f64;
    let exact = 2.0 * SIGMA / r_eff;
    let err = (dp - exact).abs() / exact;
    println!(
        "R = {cells_per_radius} dx, {} particles, t = {:.2e} s, steps by limit {limits:?}: Δp = {dp:.4} Pa vs 2σ/R = {exact:.4} Pa (error {err:.3e}); parasitic currents max|v| = {vmax:.3e} m/s, Ca = μ|v|/σ = {:.2e}",
        p.len(),
        s.time_s(),
        MU * vmax / SIGMA
    );
    (err, dp, exact, vmax)
}

#[test]
fn laplace_pressure_of_droplet_within_5_percent() {
    let (err, _, _, vmax) = laplace(8.0, 10e-3);
    assert!(err < 0.05, "Laplace pressure error {err} ≥ 5 %");
    assert!(MU * vmax / SIGMA < 1e-2, "parasitic currents too strong: Ca = {}", MU * vmax / SIGMA);
}

/// Full size (R = 12 dx, ~7.2k particles): `cargo test -p sph-core --release --test free_surface_laplace full_size -- --ignored`.
#[test]
#[ignore]
fn laplace_pressure_of_droplet_full_size() {
    let (err, _, _, _) = laplace(12.0, 10e-3);
    assert!(err < 0.05, "Laplace pressure error {err} ≥ 5 %");
}

#[test]
#[ignore]
fn debug_curvature_profile() {
    let cells: f64 = std::env::var("DBG_CELLS").ok().and_then(|v| v.parse().ok()).unwrap_or(8.0);
    let t_end: f64 = std::env::var("DBG_T").ok().and_then(|v| v.parse().ok()).unwrap_or(5e-3);
    let (mut s, r_eff) = droplet(cells, 5.0);
    s.add_force(Box::new(CsfSurfaceTension::default()));
    while s.time_s() < t_end {
        s.step().unwrap();
    }
    {
        let nb = neighbours(&s);
        let domain = s.config().domain.clone();
        let ctx = context(&s, &nb, &domain);
        let mut field = InterfaceField::default();
        field.compute_into(&ctx, &InterfaceConfig::default(), FieldNeeds { curvature: true, temperature_gradient: false });
        let mut k: Vec<(f64, f64)> = (0..s.particles().len())
            .filter(|&i| field.curvature[i] != 0.0)
            .map(|i| (field.curvature[i] * r_eff, field.area_density[i] * s.particles().smoothing_length[i]))
            .collect();
        k.sort_by(|a, b| a.0.total_cmp(&b.0));
        let n = k.len();
        println!(
            "kappa*R percentiles: min {:.2} 1% {:.2} 10% {:.2} 50% {:.2} 90% {:.2} 99% {:.2} max {:.2}",
            k[0].0,
            k[n / 100].0,
            k[n / 10].0,
            k[n / 2].0,
            k[9 * n / 10].0,
            k[99 * n / 100].0,
            k[n - 1].0
        );
        println!("extremes (kappa R, delta h): {:?} {:?}", &k[..3], &k[n - 3..]);
        let vmax = s.particles().velocity.iter().map(|v| v.norm()).fold(0.0, f64::max);
        println!("vmax {vmax:.3e}");
    }
    let nb = neighbours(&s);
    let domain = s.config().domain.clone();
    let ctx = context(&s, &nb, &domain);
    let mut field = InterfaceField::default();
    field.compute_into(&ctx, &InterfaceConfig::default(), FieldNeeds { curvature: true, temperature_gradient: false });
    let p = s.particles();
    let c = Vector3::repeat(2.0 * R_M);
    let dx = s.particle_spacing_m();
    let mut bins = vec![(0.0, 0.0, 0.0, 0usize); 8];
    for i in 0..p.len() {
        let r = (p.position[i] - c).norm();
        let b = ((r_eff - r) / dx).floor() as i64;
        if (0..8).contains(&b) {
            let e = &mut bins[b as usize];
            e.0 += field.curvature[i];
            e.1 += field.area_density[i] * p.smoothing_length[i];
            e.2 += 2.0 / r;
            e.3 += 1;
        }
    }
    for (b, e) in bins.iter().enumerate() {
        let n = e.3 as f64;
        println!("depth bin {b}: n {} kappa*R {:.3} delta*h {:.3} 2R/r {:.3}", e.3, e.0 / n * r_eff, e.1 / n, e.2 / n * r_eff);
    }
}
