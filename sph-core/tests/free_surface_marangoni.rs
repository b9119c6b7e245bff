//! Marangoni force discretisation: on a flat liquid surface with an imposed
//! T(x) = T₀ + ΔT sin(kx) and linear σ(T), the force per unit surface area
//! carried by each particle column must equal the surface stress
//! τ(x) = (dσ/dT) ∂T/∂x = (dσ/dT) ΔT k cos(kx) (the tangential interface
//! condition τ_nt = (dσ/dT)∇_sT). 2D, periodic in x, wall floor, three
//! resolutions; relative L2 error over the columns within 2 %, converging at
//! second order (measured 0.93 %, 0.23 %, 0.06 %).
//! (The thermocapillary *flow* validation is in `free_surface_thermocapillary.rs`.)

mod free_surface_common;

use free_surface_common::{context, neighbours, test_liquid};
use sph_core::free_surface::MarangoniForce;
use sph_core::geometry::{Shape, ShapeOp};
use sph_core::kernel::{Dimension, WendlandC2};
use sph_core::nalgebra::Vector3;
use sph_core::{BlockSpec, Domain, Force, MaterialSlot, Solver, SolverConfig, TaitEos};

const L_M: f64 = 1e-3;
const DEPTH_M: f64 = 0.4e-3;
const DSIGMA_DT: f64 = -2e-4;
const DELTA_T_K: f64 = 50.0;

fn column_stress_error(cells: usize) -> f64 {
    let dx = L_M / cells as f64;
    let w = 3.0 * dx;
    let mut domain = Domain::new(Dimension::Two, Vector3::new(0.0, -w, 0.0), Vector3::new(L_M, DEPTH_M + 10.0 * dx, 0.0));
    domain.periodic = [true, false, false];
    let mut cfg = SolverConfig::new(domain);
    cfg.heat = false;
    let model = test_liquid(1000.0, 1e-3, 0.1, DSIGMA_DT);
    let slot = MaterialSlot { model: model.clone(), eos: TaitEos::default() };
    let mut s = Solver::new(WendlandC2, cfg, vec![slot], dx, 1.3).unwrap();
    let bx = |y0: f64, y1: f64| vec![(ShapeOp::Fill, Shape::Box { min_m: Vector3::new(0.0, y0, 0.0), max_m: Vector3::new(L_M, y1, 0.0) })];
    let spec = |shapes, wall| BlockSpec {
        material: 0,
        shapes,
        temperature_k: 400.0,
        velocity_m_s: Vector3::zeros(),
        wall,
        fixed_temperature: false,
    };
    s.add_block(&spec(bx(0.0, DEPTH_M), false)).unwrap();
    s.add_block(&spec(bx(-w, 0.0), true)).unwrap();
    let k = 2.0 * std::f64::consts::PI / L_M;
    {
        let p = s.particles_mut();
        for i in 0..p.len() {
            p.enthalpy[i] = model.specific_enthalpy_j_kg(400.0 + DELTA_T_K * (k * p.position[i].x).sin());
        }
    }
    s.update_thermodynamics();
    let nb = neighbours(&s);
    let domain = s.config().domain.clone();
    let ctx = context(&s, &nb, &domain);
    let mut acc = vec![Vector3::zeros(); s.particles().len()];
    let mut term = MarangoniForce::default();
    Force::<WendlandC2>::accumulate(&mut term, &ctx, &mut acc);
    let p = s.particles();
    let mut columns = vec![(0.0, 0.0); cells];
    for (i, a) in acc.iter().enumerate() {
        let c = ((p.position[i].x / dx).floor() as usize).min(cells - 1);
        columns[c].0 += p.mass[i] * a.x;
        columns[c].1 += p.mass[i] * a.y;
    }
    let (mut num, mut den, mut normal) = (0.0, 0.0, 0.0f64);
    for (c, (fx, fy)) in columns.iter().enumerate() {
        let x = (c as f64 + 0.5) * dx;
        let tau = DSIGMA_DT * DELTA_T_K * k * (k * x).cos();
        num += (fx / dx - tau).powi(2);
        den += tau * tau;
        normal = normal.max((fy / dx).abs());
    }
    let err = (num / den).sqrt();
    let tau_max = DSIGMA_DT.abs() * DELTA_T_K * k;
    println!("L = {cells} dx: column surface stress L2 error {err:.3e}; max normal component {:.2e} of τ_max", normal / tau_max);
    assert!(normal < 1e-6 * tau_max, "the Marangoni force must be tangential on a flat surface");
    err
}

#[test]
fn marangoni_force_equals_surface_stress_at_three_resolutions() {
    // 32, 64, 128 particles per wavelength (k h = 0.26, 0.13, 0.06).
    let errs: Vec<f64> = [32, 64, 128].iter().map(|&c| column_stress_error(c)).collect();
    for e in &errs {
        assert!(*e < 0.02, "Marangoni surface stress error {e} ≥ 2 %");
    }
    let order = (errs[0] / errs[2]).log2() / 2.0;
    println!("observed order {order:.2}");
    assert!(order > 1.5, "second-order convergence expected (corrected gradient), got {order}: {errs:?}");
}
