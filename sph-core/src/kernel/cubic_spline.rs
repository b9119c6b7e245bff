//! The M4 cubic B-spline kernel (Monaghan & Lattanzio 1985).

use std::f64::consts::PI;

use super::{Dimension, Kernel};

/// Cubic spline, support 2h:
/// f(q) = 1 − 3/2 q² + 3/4 q³ for q < 1, ¼(2 − q)³ for 1 ≤ q < 2, 0 beyond;
/// σ₁ = 2/3, σ₂ = 10/(7π), σ₃ = 1/π.
///
/// ```
/// use sph_core::kernel::{check, CubicSpline, Dimension};
/// assert!(check(&CubicSpline, Dimension::Two).is_ok());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CubicSpline;

impl Kernel for CubicSpline {
    fn name(&self) -> &str {
        "cubic-spline"
    }
    #[inline]
    fn support_factor(&self) -> f64 {
        2.0
    }
    #[inline]
    fn shape(&self, q: f64) -> f64 {
        if q < 1.0 {
            1.0 - 1.5 * q * q + 0.75 * q * q * q
        } else if q < 2.0 {
            let t = 2.0 - q;
            0.25 * t * t * t
        } else {
            0.0
        }
    }
    #[inline]
    fn shape_derivative(&self, q: f64) -> f64 {
        if q < 1.0 {
            -3.0 * q + 2.25 * q * q
        } else if q < 2.0 {
            let t = 2.0 - q;
            -0.75 * t * t
        } else {
            0.0
        }
    }
    #[inline]
    fn normalisation(&self, dim: Dimension) -> f64 {
        match dim {
            Dimension::One => 2.0 / 3.0,
            Dimension::Two => 10.0 / (7.0 * PI),
            Dimension::Three => 1.0 / PI,
        }
    }
}
