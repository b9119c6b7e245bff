//! Recoil pressure and evaporation on a flat liquid surface held at a fixed
//! temperature (pure Al from the built-ins at 3000 K, above T_b):
//! * total recoil force = p_r(T) × area within 2 % at three resolutions, also with
//!   disordered particles and for the force as the solver sees it;
//! * evaporated-mass rate Σ j δ V = j(T) × area and heat loss = j L_v × area within 5 %;
//! * removal of fully evaporated particles with mass and energy booked.

mod free_surface_common;

use free_surface_common::{Lcg, context, neighbours};
use materials::MaterialRegistry;
use sph_core::free_surface::{
    EvaporationHeatLoss, EvaporationLedger, FieldNeeds, InterfaceConfig, InterfaceField, RecoilPressure, evaporation_rates,
    full_evaporation_enthalpy_j_kg, recoil_total_force_n, remove_evaporated,
};
use sph_core::geometry::{Shape, ShapeOp};
use sph_core::kernel::{Dimension, WendlandC2};
use sph_core::nalgebra::Vector3;
use sph_core::{BlockSpec, Domain, Force, MaterialSlot, Solver, SolverConfig, TaitEos};

const SIDE_M: f64 = 1e-3;
const DEPTH_M: f64 = 0.5e-3;
const T_K: f64 = 3000.0;

/// A liquid slab of SIDE × SIDE × DEPTH on three wall layers, periodic in x and y,
/// free top surface at z = DEPTH (area SIDE²).
fn slab(cells: usize, jitter: f64) -> Solver<WendlandC2> {
    let dx = SIDE_M / cells as f64;
    let mut domain = Domain::new(Dimension::Three, Vector3::new(0.0, 0.0, -3.0 * dx), Vector3::new(SIDE_M, SIDE_M, DEPTH_M + 10.0 * dx));
    domain.periodic = [true, true, false];
    let mut cfg = SolverConfig::new(domain);
    cfg.fluid = false;
    let al = MaterialRegistry::with_builtins().get("Al").unwrap();
    let slot = MaterialSlot { model: al, eos: TaitEos::default() };
    let mut s = Solver::new(WendlandC2, cfg, vec![slot], dx, 1.3).unwrap();
    let block = |min: Vector3<f64>, max: Vector3<f64>, wall: bool| BlockSpec {
        material: 0,
        shapes: vec![(ShapeOp::Fill, Shape::Box { min_m: min, max_m: max })],
        temperature_k: T_K,
        velocity_m_s: Vector3::zeros(),
        wall,
        fixed_temperature: false,
    };
    s.add_block(&block(Vector3::zeros(), Vector3::new(SIDE_M, SIDE_M, DEPTH_M), false)).unwrap();
    s.add_block(&block(Vector3::new(0.0, 0.0, -3.0 * dx), Vector3::new(SIDE_M, SIDE_M, 0.0), true)).unwrap();
    if jitter > 0.0 {
        let mut rng = Lcg(7);
        let domain = s.config().domain.clone();
        let p = s.particles_mut();
        for i in 0..p.len() {
            if !p.is_wall(i) {
                let d = Vector3::new(rng.next(), rng.next(), rng.next()) * (jitter * dx);
                p.position[i] = domain.wrap(p.position[i] + d);
            }
        }
    }
    s
}

fn field_of(s: &Solver<WendlandC2>) -> (InterfaceField, Vector3<f64>, sph_core::free_surface::EvaporationRates) {
    let nb = neighbours(s);
    let domain = s.config().domain.clone();
    let ctx = context(s, &nb, &domain);
    let mut field = InterfaceField::default();
    field.compute_into(&ctx, &InterfaceConfig::default(), FieldNeeds::default());
    let f = recoil_total_force_n(&ctx, &field);
    let r = evaporation_rates(&ctx, &field);
    (field, f, r)
}

#[test]
fn recoil_total_force_equals_pr_times_area_at_three_resolutions() {
    let al = MaterialRegistry::with_builtins().get("Al").unwrap();
    let expected = al.recoil_pressure_pa(T_K) * SIDE_M * SIDE_M;
    for cells in [8, 12, 16] {
        for jitter in [0.0, 0.15] {
            let s = slab(cells, jitter);
            let (_, f, _) = field_of(&s);
            let err = (-f.z - expected).abs() / expected;
            let tangential = f.xy().norm() / expected;
            println!(
                "dx = SIDE/{cells}, jitter {jitter} dx: F_z = {:.6e} N, p_r A = {expected:.6e} N, error {err:.2e}, |F_t|/p_rA {tangential:.1e}",
                f.z
            );
            assert!(err < 0.02, "recoil force error {err} ≥ 2 % at dx = SIDE/{cells}, jitter {jitter}");
            assert!(tangential < 0.02, "tangential recoil {tangential}");
        }
    }
}

#[test]
fn recoil_force_term_adds_the_same_total_acceleration() {
    let s = slab(10, 0.1);
    let nb = neighbours(&s);
    let domain = s.config().domain.clone();
    let ctx = context(&s, &nb, &domain);
    let mut acc = vec![Vector3::zeros(); s.particles().len()];
    let mut term = RecoilPressure::default();
    Force::<WendlandC2>::accumulate(&mut term, &ctx, &mut acc);
    let p = s.particles();
    let total: Vector3<f64> = (0..p.len()).map(|i| acc[i] * p.mass[i]).sum();
    let direct = recoil_total_force_n(&ctx, term.field());
    assert!((total - direct).norm() <= 1e-12 * direct.norm(), "Σ m a = {total:?} vs {direct:?}");
    // Walls get nothing; the force points into the liquid.
    assert!((0..p.len()).filter(|&i| p.is_wall(i)).all(|i| acc[i] == Vector3::zeros()));
    assert!(total.z < 0.0);
}

#[test]
fn evaporated_mass_rate_equals_hkl_flux_times_area() {
    let al = MaterialRegistry::with_builtins().get("Al").unwrap();
    let j = al.evaporation_mass_flux_kg_m2_s(T_K);
    let area = SIDE_M * SIDE_M;
    for cells in [8, 12, 16] {
        let (_, _, r) = field_of(&slab(cells, 0.0));
        let err_m = (r.mass_rate_kg_s - j * area).abs() / (j * area);
        let err_a = (r.area_m2 - area).abs() / area;
        let err_q = (r.heat_loss_w - j * al.latent_heat_evaporation_j_kg() * area).abs() / (j * al.latent_heat_evaporation_j_kg() * area);
        println!(
            "dx = SIDE/{cells}: mdot = {:.6e} kg/s vs j A = {:.6e}, error {err_m:.2e}; area error {err_a:.2e}",
            r.mass_rate_kg_s,
            j * area
        );
        assert!(err_m < 0.05 && err_q < 0.05, "evaporation rate error {err_m} / heat {err_q} ≥ 5 %");
    }
}

#[test]
fn evaporation_heat_source_removes_q_times_area_in_the_solver() {
    let mut s = slab(10, 0.0);
    let loss = EvaporationHeatLoss::default();
    let probe = loss.probe();
    s.add_heat_source(Box::new(loss));
    let h0: f64 =
        (0..s.particles().len()).filter(|&i| !s.particles().is_wall(i)).map(|i| s.particles().mass[i] * s.particles().enthalpy[i]).sum();
    let info = s.step().unwrap();
    let al = MaterialRegistry::with_builtins().get("Al").unwrap();
    let q_a = al.evaporation_heat_flux_w_m2(T_K) * SIDE_M * SIDE_M;
    let err = (-info.heat_power_w - q_a).abs() / q_a;
    println!("heat power {:.6e} W vs −q_r A = {:.6e} W (error {err:.2e})", info.heat_power_w, -q_a);
    assert!(err < 0.05, "heat loss error {err}");
    let r = probe.last();
    let j_a = al.evaporation_mass_flux_kg_m2_s(T_K) * SIDE_M * SIDE_M;
    assert!((r.mass_rate_kg_s - j_a).abs() / j_a < 0.05, "probe mass rate {} vs {j_a}", r.mass_rate_kg_s);
    // The enthalpy balance: Σ m Δh = P Δt (the walls are adiabatic and conduction conserves energy).
    let h1: f64 =
        (0..s.particles().len()).filter(|&i| !s.particles().is_wall(i)).map(|i| s.particles().mass[i] * s.particles().enthalpy[i]).sum();
    let de = h1 - h0;
    assert!((de - info.heat_power_w * info.dt_s).abs() <= 1e-6 * de.abs(), "ΔE = {de} vs P Δt = {}", info.heat_power_w * info.dt_s);
}

#[test]
fn fully_evaporated_particles_are_removed_and_booked() {
    let mut s = slab(8, 0.0);
    let threshold = full_evaporation_enthalpy_j_kg(&*s.materials()[0].model);
    let m0 = s.particles().total_mass_kg();
    let n0 = s.particles().len();
    // Push the three top-most non-wall particles past the threshold.
    let mut top: Vec<usize> = (0..n0).filter(|&i| !s.particles().is_wall(i)).collect();
    top.sort_by(|&a, &b| s.particles().position[b].z.total_cmp(&s.particles().position[a].z).then(a.cmp(&b)));
    let chosen: Vec<usize> = top[..3].to_vec();
    let mut expected_energy = 0.0;
    let mut expected_mass = 0.0;
    {
        let p = s.particles_mut();
        for &i in &chosen {
            p.enthalpy[i] = threshold * 1.01;
            p.velocity[i] = Vector3::new(1.0, 0.0, 0.0);
            expected_mass += p.mass[i];
            expected_energy += p.mass[i] * (threshold * 1.01 + 0.5);
        }
        // A wall particle above the threshold is never removed.
        let w = (0..p.len()).find(|&i| p.is_wall(i)).unwrap();
        p.enthalpy[w] = threshold * 2.0;
    }
    let mut ledger = EvaporationLedger::default();
    assert_eq!(remove_evaporated(&mut s, &mut ledger), 3);
    assert_eq!(ledger.particles, 3);
    assert_eq!(s.particles().len(), n0 - 3);
    assert!((ledger.mass_kg - expected_mass).abs() <= 1e-15 * expected_mass);
    assert!((ledger.energy_j - expected_energy).abs() <= 1e-12 * expected_energy);
    assert!((s.particles().total_mass_kg() + ledger.mass_kg - m0).abs() <= 1e-12 * m0, "mass balance");
    assert_eq!(remove_evaporated(&mut s, &mut ledger), 0, "nothing left above the threshold");
    s.step().unwrap();
}
