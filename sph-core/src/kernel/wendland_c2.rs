//! Wendland C2 kernel (Wendland 1995; Dehnen & Aly 2012 normalisations).

use std::f64::consts::PI;

use super::{Dimension, Kernel};

/// Wendland C2, support 2h: f(q) = (1 − q/2)⁴ (2q + 1) with σ₁ = 3/4,
/// σ₂ = 7/(4π), σ₃ = 21/(16π) (the 3D function is positive definite in 1D and
/// 2D as well).
///
/// ```
/// use sph_core::kernel::{check, WendlandC2, Dimension};
/// let report = check(&WendlandC2, Dimension::Three).unwrap();
/// assert!((report.integral - 1.0).abs() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WendlandC2;

impl Kernel for WendlandC2 {
    fn name(&self) -> &str {
        "wendland-c2"
    }
    #[inline]
    fn support_factor(&self) -> f64 {
        2.0
    }
    #[inline]
    fn shape(&self, q: f64) -> f64 {
        if q < 2.0 {
            let t = 1.0 - 0.5 * q;
            let t2 = t * t;
            t2 * t2 * (2.0 * q + 1.0)
        } else {
            0.0
        }
    }
    #[inline]
    fn shape_derivative(&self, q: f64) -> f64 {
        if q < 2.0 {
            // d/dq[(1 − q/2)^4 (2q + 1)] = −5 q (1 − q/2)^3
            let t = 1.0 - 0.5 * q;
            -5.0 * q * t * t * t
        } else {
            0.0
        }
    }
    #[inline]
    fn shape_derivative_over_q(&self, q: f64) -> f64 {
        if q < 2.0 {
            let t = 1.0 - 0.5 * q;
            -5.0 * t * t * t
        } else {
            0.0
        }
    }
    #[inline]
    fn normalisation(&self, dim: Dimension) -> f64 {
        match dim {
            // The 2D/3D function is also positive definite in 1D; its 1D
            // normalisation is 1/∫_{-2}^{2} f = 3/4.
            Dimension::One => 0.75,
            Dimension::Two => 7.0 / (4.0 * PI),
            Dimension::Three => 21.0 / (16.0 * PI),
        }
    }
}
