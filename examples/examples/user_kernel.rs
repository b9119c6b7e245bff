//! A user-defined SPH kernel written outside `sph-core`: the quintic spline
//! (Morris 1996, support 3h), passed through `sph_core::kernel::check` in 1, 2
//! and 3 dimensions and then used to run a validation case (the 3D Gaussian
//! heat pulse), whose error is compared with the built-in Wendland C2.
//!
//! `cargo run --release -p keyhole-examples --example user_kernel`

use std::f64::consts::PI;

use sph_core::kernel::{Dimension, Kernel, WendlandC2, check};
use sph_core::validation::GaussianPulse3d;

/// Quintic spline: f(q) = (3 − q)⁵ − 6(2 − q)⁵ + 15(1 − q)⁵ (terms present
/// only while their bracket is positive), κ = 3; σ₁ = 1/120, σ₂ = 7/(478π), σ₃ = 1/(120π) (the often-quoted 3/(359π) fails the check by 0.28 %).
#[derive(Clone, Copy, Debug)]
struct QuinticSpline;

impl Kernel for QuinticSpline {
    fn name(&self) -> &str {
        "quintic-spline"
    }
    fn support_factor(&self) -> f64 {
        3.0
    }
    fn shape(&self, q: f64) -> f64 {
        let p = |a: f64| if a > 0.0 { a.powi(5) } else { 0.0 };
        if q >= 3.0 { 0.0 } else { p(3.0 - q) - 6.0 * p(2.0 - q) + 15.0 * p(1.0 - q) }
    }
    fn shape_derivative(&self, q: f64) -> f64 {
        let p = |a: f64| if a > 0.0 { a.powi(4) } else { 0.0 };
        if q >= 3.0 { 0.0 } else { -5.0 * (p(3.0 - q) - 6.0 * p(2.0 - q) + 15.0 * p(1.0 - q)) }
    }
    fn normalisation(&self, dim: Dimension) -> f64 {
        match dim {
            Dimension::One => 1.0 / 120.0,
            Dimension::Two => 7.0 / (478.0 * PI),
            Dimension::Three => 1.0 / (120.0 * PI),
        }
    }
}

fn main() {
    for d in [Dimension::One, Dimension::Two, Dimension::Three] {
        match check(&QuinticSpline, d) {
            Ok(r) => println!("kernel check {}D: ∫W dV = {:.9}, max gradient error {:.2e}", d.as_usize(), r.integral, r.max_gradient_error),
            Err(e) => {
                eprintln!("kernel check failed: {e}");
                std::process::exit(1);
            }
        }
    }
    // h/dx = 1.0 with κ = 3 gives the same support radius as h/dx = 1.5 with κ = 2.
    let case = GaussianPulse3d { smoothing_ratio: 1.0, ..GaussianPulse3d::fast() };
    let user = match case.run(&QuinticSpline) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("validation run failed: {e}");
            std::process::exit(1);
        }
    };
    let builtin = GaussianPulse3d::fast().run(&WendlandC2).expect("built-in kernel run");
    println!(
        "{} with the quintic spline: error {:.3e} (tolerance {:.0e}), passed: {}; details {:?}",
        user.name, user.error, user.tolerance, user.passed, user.details
    );
    println!("{} with Wendland C2:        error {:.3e}", builtin.name, builtin.error);
}
