//! Fast versions of the validation benchmarks (full sizes: `weld-app validate --all`).
//! Each asserts the tolerance on the measured error.

use sph_core::kernel::WendlandC2;
use sph_core::validation::{ConductionErf1d, GaussianPulse3d, HydrostaticColumn, PoiseuilleStartup, StefanOnePhase, ValidationResult};

fn report(r: &ValidationResult) {
    println!("{}: error {:.4e} (tolerance {:.1e}, {}) {:?}", r.name, r.error, r.tolerance, r.norm, r.details);
    assert!(r.passed, "{} failed: error {} > tolerance {}", r.name, r.error, r.tolerance);
}

#[test]
fn conduction_erf_1d_within_1_percent_and_converges() {
    let r = ConductionErf1d::fast().run(&WendlandC2).unwrap();
    report(&r);
    let order = r.details.iter().find(|(k, _)| k == "convergence_order").unwrap().1;
    assert!(order > 0.8, "observed order {order} should be at least first order");
}

#[test]
fn gaussian_pulse_3d_within_1_percent_and_converges() {
    let r = GaussianPulse3d::fast().run(&WendlandC2).unwrap();
    report(&r);
    let order = r.details.iter().find(|(k, _)| k == "convergence_order").unwrap().1;
    assert!(order > 1.0, "observed order {order}");
}

#[test]
fn stefan_front_within_3_percent() {
    report(&StefanOnePhase::fast().run(&WendlandC2).unwrap());
}

#[test]
fn hydrostatic_pressure_within_2_percent() {
    report(&HydrostaticColumn::fast().run(&WendlandC2).unwrap());
}

#[test]
fn poiseuille_startup_within_2_percent() {
    report(&PoiseuilleStartup::fast().run(&WendlandC2).unwrap());
}
