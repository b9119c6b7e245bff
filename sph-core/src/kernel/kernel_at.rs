//! The kernel at one smoothing length with its h-dependent factors hoisted.

use super::{Dimension, Kernel};

/// The kernel at one smoothing length h, with its h-dependent factors computed
/// once: the support radius, 1/h, σ_d/h^d of W and σ_d/h^(d+2) of F = (dW/dr)/r =
/// σ_d/h^(d+2) · f'(q)/q ([`Kernel::shape_derivative_over_q`]: no division per
/// pair for the Wendland kernels). With one h for all particles it is a loop
/// constant (the `__powidf2` of h^(d+2) leaves the pair loop). Used by the solver's
/// pair passes and the free-surface interface field (both through this type, so
/// that they agree bit for bit).
#[derive(Clone, Copy, Debug)]
pub(crate) struct KernelAt {
    /// h in m.
    pub(crate) h_m: f64,
    /// Support radius in m.
    pub(crate) support_m: f64,
    /// Its square in m².
    pub(crate) support2_m2: f64,
    inv_h: f64,
    w_prefactor: f64,
    grad_prefactor: f64,
}

impl KernelAt {
    #[inline]
    pub(crate) fn new<K: Kernel>(kernel: &K, h_m: f64, dim: Dimension) -> Self {
        let rc = kernel.support_radius(h_m);
        let (sigma, d) = (kernel.normalisation(dim), dim.as_usize() as i32);
        KernelAt {
            h_m,
            support_m: rc,
            support2_m2: rc * rc,
            inv_h: 1.0 / h_m,
            w_prefactor: sigma / h_m.powi(d),
            grad_prefactor: sigma / h_m.powi(d + 2),
        }
    }

    /// W(r) (as the default [`Kernel::w`]: σ_d/h^d · f(r/h)).
    #[inline]
    pub(crate) fn w<K: Kernel>(&self, kernel: &K, r_m: f64) -> f64 {
        self.w_prefactor * kernel.shape(r_m * self.inv_h)
    }

    /// F(r) = (dW/dr)/r for r > 0.
    #[inline]
    pub(crate) fn gradient_factor<K: Kernel>(&self, kernel: &K, r_m: f64) -> f64 {
        self.grad_prefactor * kernel.shape_derivative_over_q(r_m * self.inv_h)
    }
}
