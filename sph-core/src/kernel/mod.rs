//! Smoothing kernels: the [`Kernel`] trait, the built-ins and a public
//! [`check`] that any user kernel can be run through.
//!
//! A kernel is written as W(r, h) = σ_d / h^d · f(q), q = r/h, with compact
//! support q < κ. Its gradient is ∇_i W(r_ij, h) = (σ_d / h^(d+1)) f'(q) r_ij / r
//! = (σ_d / h^(d+2)) (f'(q)/q) r_ij, the form the pair loops evaluate
//! ([`Kernel::shape_derivative_over_q`]: no division for the Wendland kernels).

mod check;
mod cubic_spline;
mod kernel_at;
mod wendland_c2;
mod wendland_c4;

pub use check::{KernelCheckError, KernelReport, check};
pub use cubic_spline::CubicSpline;
pub use wendland_c2::WendlandC2;
pub use wendland_c4::WendlandC4;

pub(crate) use kernel_at::KernelAt;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Spatial dimension of a simulation (1, 2 or 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "u8", into = "u8")]
pub enum Dimension {
    /// 1D: positions use the x component only.
    One,
    /// 2D: positions use x and y.
    Two,
    /// 3D.
    Three,
}

impl Dimension {
    /// The dimension as a number d ∈ {1, 2, 3}.
    pub fn as_usize(self) -> usize {
        match self {
            Dimension::One => 1,
            Dimension::Two => 2,
            Dimension::Three => 3,
        }
    }

    /// The dimension for d ∈ {1, 2, 3}, `None` otherwise.
    pub fn from_usize(d: usize) -> Option<Self> {
        match d {
            1 => Some(Dimension::One),
            2 => Some(Dimension::Two),
            3 => Some(Dimension::Three),
            _ => None,
        }
    }
}

impl TryFrom<u8> for Dimension {
    type Error = String;
    fn try_from(v: u8) -> Result<Self, String> {
        Dimension::from_usize(v as usize).ok_or_else(|| format!("dimension must be 1, 2 or 3, got {v}"))
    }
}

impl From<Dimension> for u8 {
    fn from(d: Dimension) -> u8 {
        d.as_usize() as u8
    }
}

/// A radially symmetric SPH smoothing kernel W(r, h) = σ_d h^(−d) f(r/h).
///
/// # Contract
/// * [`shape`](Kernel::shape) f(q) is finite, non-negative for q ∈ [0, κ) and
///   exactly zero for q ≥ κ, κ = [`support_factor`](Kernel::support_factor);
///   f is continuous with f(κ) = 0 and non-increasing.
/// * [`shape_derivative`](Kernel::shape_derivative) is df/dq (≤ 0), zero for q ≥ κ.
/// * [`normalisation`](Kernel::normalisation) σ_d makes ∫ W dV = 1 in d dimensions.
/// * The methods are pure and cheap; solvers call them in their hot loops through
///   generics (static dispatch), so implement them `#[inline]`.
///
/// Run any implementation through [`check`] before using it.
///
/// ```
/// use sph_core::kernel::{Kernel, WendlandC2, Dimension};
/// let k = WendlandC2;
/// let h = 1e-3;
/// assert_eq!(k.support_radius(h), 2e-3);
/// assert!(k.w(0.5e-3, h, Dimension::Three) > 0.0);
/// assert_eq!(k.w(2.5e-3, h, Dimension::Three), 0.0);
/// ```
///
/// # Contract
/// Implement the five required methods. The provided `w`, `dw_dr`,
/// `gradient_factor` and `shape_derivative_over_q` may be overridden (e.g. for
/// speed) but must return the same values as σ_d h⁻ᵈ f(r/h), its derivative and
/// f'(q)/q: the solver's hot loops hoist σ_d/hᵈ and σ_d/hᵈ⁺² out of the pair loops
/// and evaluate `shape` / `shape_derivative_over_q` directly (F = σ_d/hᵈ⁺² ·
/// f'(q)/q). `sph_core::kernel::check` verifies this along with normalisation,
/// gradient consistency, compact support and positivity.
pub trait Kernel: Send + Sync {
    /// Short name (used in reports and case files).
    fn name(&self) -> &str;
    /// κ: the support radius in units of h.
    fn support_factor(&self) -> f64;
    /// Dimensionless shape f(q), q = r/h ≥ 0.
    fn shape(&self, q: f64) -> f64;
    /// df/dq.
    fn shape_derivative(&self, q: f64) -> f64;
    /// σ_d, the normalisation constant in `dim` dimensions.
    fn normalisation(&self, dim: Dimension) -> f64;

    /// f'(q)/q for q > 0, the kernel-gradient factor in shape units: F(r) =
    /// (dW/dr)/r = σ_d/hᵈ⁺² · f'(q)/q. The default divides; a kernel whose f'
    /// carries a factor q (the Wendland functions) overrides it with the quotient
    /// written out, which saves a division per pair in the solver's pair loops.
    ///
    /// ```
    /// use sph_core::kernel::{Kernel, WendlandC2};
    /// let q = 0.7;
    /// let k = WendlandC2;
    /// assert!((k.shape_derivative_over_q(q) - k.shape_derivative(q) / q).abs() < 1e-15);
    /// ```
    #[inline]
    fn shape_derivative_over_q(&self, q: f64) -> f64 {
        self.shape_derivative(q) / q
    }

    /// Support radius κh in m.
    #[inline]
    fn support_radius(&self, h_m: f64) -> f64 {
        self.support_factor() * h_m
    }

    /// W(r, h) in m^(−d).
    #[inline]
    fn w(&self, r_m: f64, h_m: f64, dim: Dimension) -> f64 {
        self.normalisation(dim) / h_m.powi(dim.as_usize() as i32) * self.shape(r_m / h_m)
    }

    /// dW/dr in m^(−d−1).
    #[inline]
    fn dw_dr(&self, r_m: f64, h_m: f64, dim: Dimension) -> f64 {
        self.normalisation(dim) / h_m.powi(dim.as_usize() as i32 + 1) * self.shape_derivative(r_m / h_m)
    }

    /// F(r) = (dW/dr)/r so that ∇_i W_ij = F r_ij; finite at r → 0 for the built-ins
    /// (returns 0 at r = 0).
    #[inline]
    fn gradient_factor(&self, r_m: f64, h_m: f64, dim: Dimension) -> f64 {
        if r_m <= 0.0 { 0.0 } else { self.dw_dr(r_m, h_m, dim) / r_m }
    }

    /// ∇_i W(r_ij, h) for r_ij = x_i − x_j.
    #[inline]
    fn grad_w(&self, r_ij: &Vector3<f64>, h_m: f64, dim: Dimension) -> Vector3<f64> {
        r_ij * self.gradient_factor(r_ij.norm(), h_m, dim)
    }
}

/// The built-in kernels, selectable by name in case files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KernelChoice {
    /// [`CubicSpline`] (Monaghan & Lattanzio 1985), κ = 2.
    CubicSpline,
    /// [`WendlandC2`] (Wendland 1995), κ = 2.
    WendlandC2,
    /// [`WendlandC4`] (Wendland 1995), κ = 2.
    WendlandC4,
}
