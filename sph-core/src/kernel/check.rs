//! The kernel check every built-in and user kernel can be run through.

use std::f64::consts::PI;

use super::{Dimension, Kernel};

/// Tolerance of the normalisation check: |∫W dV − 1| ≤ 1e-6.
pub const NORMALISATION_TOLERANCE: f64 = 1e-6;
/// Tolerance of the gradient check: |f'(q) − FD(q)| ≤ 1e-5 · max|f'|.
pub const GRADIENT_TOLERANCE: f64 = 1e-5;

/// What [`check`] measured on a kernel that passed.
#[derive(Clone, Debug, PartialEq)]
pub struct KernelReport {
    /// Kernel name.
    pub name: String,
    /// Dimension checked.
    pub dim: Dimension,
    /// ∫ W dV with h = 1 (composite Simpson, 20 000 intervals).
    pub integral: f64,
    /// Largest |f'(q) − central difference of f| over the samples, relative to max |f'|.
    pub max_gradient_error: f64,
    /// κ, the support factor.
    pub support_factor: f64,
}

/// Why a kernel failed [`check`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum KernelCheckError {
    /// f or f' returned a NaN or infinity.
    #[error("kernel `{name}`: f or f' is not finite at q = {q}")]
    NotFinite {
        /// Kernel name.
        name: String,
        /// Where.
        q: f64,
    },
    /// The support factor is not a positive finite number.
    #[error("kernel `{name}`: support factor κ = {kappa} is not positive and finite")]
    BadSupport {
        /// Kernel name.
        name: String,
        /// The value.
        kappa: f64,
    },
    /// ∫ W dV differs from 1.
    #[error("kernel `{name}` in {dim}D: ∫W dV = {integral}, expected 1 within {tolerance}")]
    Normalisation {
        /// Kernel name.
        name: String,
        /// Dimension.
        dim: usize,
        /// Measured integral.
        integral: f64,
        /// Allowed deviation.
        tolerance: f64,
    },
    /// An overridden `w`, `dw_dr` or `gradient_factor` disagrees with the value
    /// built from `normalisation`, `shape` and `shape_derivative` (the solver's hot
    /// loops use the latter; see the [`Kernel`] contract).
    #[error("kernel `{name}`: `{method}` at q = {q} gives {value} but σ_d h^-d f(q) (or its derivative) gives {expected}")]
    InconsistentOverride {
        /// Kernel name.
        name: String,
        /// The overridden method.
        method: &'static str,
        /// Where (q = r/h, at h = 1).
        q: f64,
        /// What the method returned.
        value: f64,
        /// What the shape functions give.
        expected: f64,
    },
    /// f'(q) disagrees with a finite difference of f(q).
    #[error("kernel `{name}`: f'({q}) = {analytic} but the finite difference of f gives {numeric}")]
    Gradient {
        /// Kernel name.
        name: String,
        /// Where.
        q: f64,
        /// shape_derivative(q).
        analytic: f64,
        /// Central difference.
        numeric: f64,
    },
    /// f or f' is non-zero at or beyond the support radius.
    #[error("kernel `{name}`: not compactly supported, f({q}) = {value} at q ≥ κ")]
    NotCompact {
        /// Kernel name.
        name: String,
        /// Where.
        q: f64,
        /// Value found.
        value: f64,
    },
    /// f is negative inside the support.
    #[error("kernel `{name}`: negative, f({q}) = {value}")]
    Negative {
        /// Kernel name.
        name: String,
        /// Where.
        q: f64,
        /// Value found.
        value: f64,
    },
}

/// Checks a kernel in `dim` dimensions:
/// * ∫ W dV = 1 within [`NORMALISATION_TOLERANCE`] (radial Simpson integral
///   ∫₀^κ σ_d f(q) S_d q^(d−1) dq with S₁ = 2, S₂ = 2π, S₃ = 4π);
/// * f'(q) equal to a central difference of f within [`GRADIENT_TOLERANCE`] · max|f'|
///   at 400 points of (0, κ) (points closer than 1e-4 to a possible piecewise
///   break at integer or half-integer q are skipped);
/// * compact support: f(q) = f'(q) = 0 for q ∈ [κ, 2κ], and f(κ − ε) → 0;
/// * positivity: f(q) ≥ 0 on [0, κ).
///
/// ```
/// use sph_core::kernel::{check, CubicSpline, WendlandC2, WendlandC4, Dimension};
/// for d in [Dimension::One, Dimension::Two, Dimension::Three] {
///     check(&CubicSpline, d).unwrap();
///     check(&WendlandC2, d).unwrap();
///     check(&WendlandC4, d).unwrap();
/// }
/// ```
pub fn check<K: Kernel + ?Sized>(kernel: &K, dim: Dimension) -> Result<KernelReport, KernelCheckError> {
    let name = kernel.name().to_string();
    let kappa = kernel.support_factor();
    if !(kappa.is_finite() && kappa > 0.0) {
        return Err(KernelCheckError::BadSupport { name, kappa });
    }
    // Finiteness and positivity on a fine grid.
    let n_samples = 4000;
    for i in 0..=n_samples {
        let q = kappa * i as f64 / n_samples as f64 * (1.0 - 1e-12);
        let (f, df) = (kernel.shape(q), kernel.shape_derivative(q));
        if !f.is_finite() || !df.is_finite() {
            return Err(KernelCheckError::NotFinite { name, q });
        }
        if f < 0.0 {
            return Err(KernelCheckError::Negative { name, q, value: f });
        }
    }
    // Compact support.
    for i in 0..=100 {
        let q = kappa * (1.0 + i as f64 / 100.0);
        for value in [kernel.shape(q), kernel.shape_derivative(q)] {
            if value != 0.0 {
                return Err(KernelCheckError::NotCompact { name, q, value });
            }
        }
    }
    let f0 = kernel.shape(0.0);
    let edge = kernel.shape(kappa * (1.0 - 1e-9));
    if edge.abs() > 1e-6 * f0.abs().max(1e-300) {
        return Err(KernelCheckError::NotCompact { name, q: kappa * (1.0 - 1e-9), value: edge });
    }
    // Normalisation, composite Simpson on [0, κ].
    let d = dim.as_usize();
    let surface = match dim {
        Dimension::One => 2.0,
        Dimension::Two => 2.0 * PI,
        Dimension::Three => 4.0 * PI,
    };
    let n = 20_000usize;
    let dq = kappa / n as f64;
    let mut s = 0.0;
    for i in 0..=n {
        let q = i as f64 * dq;
        let weight = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        s += weight * kernel.shape(q) * q.powi(d as i32 - 1);
    }
    let integral = kernel.normalisation(dim) * surface * s * dq / 3.0;
    if !integral.is_finite() || (integral - 1.0).abs() > NORMALISATION_TOLERANCE {
        return Err(KernelCheckError::Normalisation { name, dim: d, integral, tolerance: NORMALISATION_TOLERANCE });
    }
    // Gradient consistency.
    let mut max_df: f64 = 0.0;
    for i in 0..=n_samples {
        let q = kappa * i as f64 / n_samples as f64;
        max_df = max_df.max(kernel.shape_derivative(q).abs());
    }
    let eps = 1e-6 * kappa;
    let mut max_err: f64 = 0.0;
    for i in 1..400 {
        let q = kappa * i as f64 / 400.0;
        let near_break = ((2.0 * q).round() - 2.0 * q).abs() < 2e-4;
        if near_break {
            continue;
        }
        let numeric = (kernel.shape(q + eps) - kernel.shape(q - eps)) / (2.0 * eps);
        let analytic = kernel.shape_derivative(q);
        let err = (numeric - analytic).abs() / max_df.max(1e-300);
        if err > GRADIENT_TOLERANCE {
            return Err(KernelCheckError::Gradient { name, q, analytic, numeric });
        }
        max_err = max_err.max(err);
    }
    // Overrides of the provided methods must agree with the shape functions.
    let sigma = kernel.normalisation(dim);
    for i in 1..200 {
        let q = kappa * i as f64 / 200.0;
        let h = 1.0;
        let checks = [
            ("w", kernel.w(q, h, dim), sigma * kernel.shape(q)),
            ("dw_dr", kernel.dw_dr(q, h, dim), sigma * kernel.shape_derivative(q)),
            ("gradient_factor", kernel.gradient_factor(q, h, dim), sigma * kernel.shape_derivative(q) / q),
            ("shape_derivative_over_q", sigma * kernel.shape_derivative_over_q(q), sigma * kernel.shape_derivative(q) / q),
        ];
        for (method, value, expected) in checks {
            let agrees = (value - expected).abs() <= 1e-12 * expected.abs().max(sigma * f0.abs() * 1e-3);
            if !agrees {
                return Err(KernelCheckError::InconsistentOverride { name, method, q, value, expected });
            }
        }
    }
    Ok(KernelReport { name, dim, integral, max_gradient_error: max_err, support_factor: kappa })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{CubicSpline, WendlandC2, WendlandC4};

    /// A kernel whose `w` override disagrees with its shape is rejected.
    #[test]
    fn inconsistent_override_is_rejected() {
        struct Bad;
        impl Kernel for Bad {
            fn name(&self) -> &str {
                "bad"
            }
            fn support_factor(&self) -> f64 {
                WendlandC2.support_factor()
            }
            fn shape(&self, q: f64) -> f64 {
                WendlandC2.shape(q)
            }
            fn shape_derivative(&self, q: f64) -> f64 {
                WendlandC2.shape_derivative(q)
            }
            fn normalisation(&self, dim: Dimension) -> f64 {
                WendlandC2.normalisation(dim)
            }
            fn w(&self, r_m: f64, h_m: f64, dim: Dimension) -> f64 {
                1.01 * WendlandC2.w(r_m, h_m, dim)
            }
        }
        let e = check(&Bad, Dimension::Three).unwrap_err();
        assert!(matches!(e, KernelCheckError::InconsistentOverride { method: "w", .. }), "{e}");
    }

    #[test]
    fn builtins_pass_in_all_dimensions() {
        for d in [Dimension::One, Dimension::Two, Dimension::Three] {
            for r in [check(&CubicSpline, d), check(&WendlandC2, d), check(&WendlandC4, d)] {
                let r = r.unwrap();
                assert!((r.integral - 1.0).abs() <= NORMALISATION_TOLERANCE, "{r:?}");
                assert!(r.max_gradient_error <= GRADIENT_TOLERANCE, "{r:?}");
            }
        }
    }

    struct Broken {
        scale: f64,
        wrong_gradient: bool,
        negative: bool,
    }
    impl Kernel for Broken {
        fn name(&self) -> &str {
            "broken"
        }
        fn support_factor(&self) -> f64 {
            2.0
        }
        fn shape(&self, q: f64) -> f64 {
            let f = CubicSpline.shape(q);
            if self.negative && q > 1.5 && q < 2.0 { -0.01 } else { f }
        }
        fn shape_derivative(&self, q: f64) -> f64 {
            let g = CubicSpline.shape_derivative(q);
            if self.wrong_gradient { 1.1 * g } else { g }
        }
        fn normalisation(&self, dim: Dimension) -> f64 {
            self.scale * CubicSpline.normalisation(dim)
        }
    }

    #[test]
    fn broken_kernels_are_rejected_with_the_reason() {
        let bad_norm = Broken { scale: 1.01, wrong_gradient: false, negative: false };
        assert!(matches!(check(&bad_norm, Dimension::Two), Err(KernelCheckError::Normalisation { .. })));
        let bad_grad = Broken { scale: 1.0, wrong_gradient: true, negative: false };
        assert!(matches!(check(&bad_grad, Dimension::Two), Err(KernelCheckError::Gradient { .. })));
        let neg = Broken { scale: 1.0, wrong_gradient: false, negative: true };
        assert!(matches!(check(&neg, Dimension::Two), Err(KernelCheckError::Negative { .. })));
    }
}
