//! Wendland C4 kernel (Wendland 1995; Dehnen & Aly 2012 normalisations).

use std::f64::consts::PI;

use super::{Dimension, Kernel};

/// Wendland C4, support 2h: f(q) = (1 − q/2)⁶ (35/12 q² + 3q + 1) for q < 2;
/// σ₁ = 27/32, σ₂ = 9/(4π), σ₃ = 495/(256π).
///
/// ```
/// use sph_core::kernel::{check, WendlandC4, Dimension};
/// assert!(check(&WendlandC4, Dimension::Three).is_ok());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WendlandC4;

impl Kernel for WendlandC4 {
    fn name(&self) -> &str {
        "wendland-c4"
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
            t2 * t2 * t2 * (35.0 / 12.0 * q * q + 3.0 * q + 1.0)
        } else {
            0.0
        }
    }
    #[inline]
    fn shape_derivative(&self, q: f64) -> f64 {
        if q < 2.0 {
            // f = t⁶ P(q), t = 1 − q/2: f' = −3 t⁵ P + t⁶ P'.
            let t = 1.0 - 0.5 * q;
            let t5 = t * t * t * t * t;
            -3.0 * t5 * (35.0 / 12.0 * q * q + 3.0 * q + 1.0) + t5 * t * (35.0 / 6.0 * q + 3.0)
        } else {
            0.0
        }
    }
    #[inline]
    fn shape_derivative_over_q(&self, q: f64) -> f64 {
        if q < 2.0 {
            // −3P + tP' = −(14/3) q (1 + 5q/2).
            let t = 1.0 - 0.5 * q;
            let t5 = t * t * t * t * t;
            -14.0 / 3.0 * t5 * (1.0 + 2.5 * q)
        } else {
            0.0
        }
    }
    #[inline]
    fn normalisation(&self, dim: Dimension) -> f64 {
        match dim {
            // ∫_{-2}^{2} f dq = 32/27 (Beta integrals), so σ₁ = 27/32.
            Dimension::One => 27.0 / 32.0,
            Dimension::Two => 9.0 / (4.0 * PI),
            Dimension::Three => 495.0 / (256.0 * PI),
        }
    }
}
