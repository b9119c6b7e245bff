//! Conservation: the Cleary–Monaghan conduction sum is antisymmetric, so with
//! adiabatic boundaries the enthalpy gained equals the heat-source energy to
//! round-off; phase change (latent heat) included.

use sph_core::geometry::{Shape, ShapeOp};
use sph_core::heat_source::GaussianVolumeSource;
use sph_core::kernel::{Dimension, WendlandC4};
use sph_core::nalgebra::Vector3;
use sph_core::{BlockSpec, Domain, MaterialSlot, Solver, SolverConfig, TaitEos};

#[test]
fn enthalpy_gain_equals_deposited_energy_through_melting() {
    let al = materials::MaterialRegistry::with_builtins().get("Al").unwrap();
    let dx = 2e-5;
    let l = 40.0 * dx;
    let mut cfg = SolverConfig::new(Domain::new(Dimension::Two, Vector3::zeros(), Vector3::new(l, l, 0.0)));
    cfg.fluid = false;
    let mut s = Solver::new(WendlandC4, cfg, vec![MaterialSlot { model: al, eos: TaitEos::default() }], dx, 1.5).unwrap();
    let block = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(l, l, 0.0) };
    s.add_block(&BlockSpec {
        material: 0,
        shapes: vec![(ShapeOp::Fill, block)],
        temperature_k: 900.0,
        velocity_m_s: Vector3::zeros(),
        wall: false,
        fixed_temperature: false,
    })
    .unwrap();
    s.add_heat_source(Box::new(GaussianVolumeSource::new(5e4, 4.0 * dx, Vector3::new(0.5 * l, 0.5 * l, 0.0), Vector3::new(0.2, 0.0, 0.0))));
    let e0 = s.diagnostics().enthalpy_j;
    for _ in 0..300 {
        s.step().unwrap();
    }
    let d = s.diagnostics();
    assert!(d.melt_volume_m3 > 0.0, "the source must melt some of the block (latent heat path)");
    let gained = d.enthalpy_j - e0;
    assert!((gained - d.heat_input_j).abs() <= 1e-9 * d.heat_input_j, "gained {gained} J/m vs deposited {} J/m", d.heat_input_j);
}
