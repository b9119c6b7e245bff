//! Phase functions of volume scattering: the angular distribution of the new
//! direction after a scattering event in the vapour.
//!
//! A phase function p(θ) is a density over solid angle normalised over the
//! sphere, ∫ p dΩ = 2π ∫₋₁¹ p(μ) dμ = 1 with μ = cos θ. The new direction is
//! built from the scattering angle θ_v and a random unit vector **n** ⊥ **r**:
//! **r**_v = cos θ_v **r** + sin θ_v **n**, which is the paper's eq. (4)
//! (**r** + **n** tan θ_v)/‖·‖ for θ_v < 90° and, unlike it, also gives
//! backward scattering (tan θ_v < 0 in eq. (4) would fold θ_v onto 180° − θ_v).
//!
//! Built-ins: [`HenyeyGreenstein`] (exact inverse CDF), [`Isotropic`],
//! [`TabulatedPhase`] (piecewise-linear table of (θ, p(θ)) rows, e.g. a Mie
//! phase function computed elsewhere).

mod henyey_greenstein;
mod tabulated;

pub use henyey_greenstein::HenyeyGreenstein;
pub use tabulated::{PhaseTableError, TabulatedPhase};

use std::f64::consts::{FRAC_1_PI, TAU};
use std::fmt::Debug;

use nalgebra::{Unit, Vector3};
use rand::Rng;

use crate::rng::{direction_about, uniform01};

/// A phase function (object safe; `Arc<dyn PhaseFunction>`).
///
/// # Contract
/// * [`pdf`](Self::pdf) is p(μ) per steradian for μ = cos θ ∈ [−1, 1], finite,
///   ≥ 0, with 2π ∫₋₁¹ p(μ) dμ = 1.
/// * [`sample_cos_theta`](Self::sample_cos_theta) returns μ ∈ [−1, 1]
///   distributed with density 2π p(μ) and uses only `rng` (reproducibility).
/// * [`mean_cosine`](Self::mean_cosine) is g = 2π ∫ μ p(μ) dμ (the default
///   integrates `pdf` numerically; override it with the exact value).
///
/// Check an implementation with [`crate::check::phase_function`].
pub trait PhaseFunction: Send + Sync + Debug {
    /// Density per steradian at μ = cos θ.
    fn pdf(&self, cos_theta: f64) -> f64;
    /// Samples μ = cos θ.
    fn sample_cos_theta(&self, rng: &mut dyn Rng) -> f64;
    /// Mean cosine g of the scattering angle.
    fn mean_cosine(&self) -> f64 {
        // Composite Simpson on μ ∈ [−1, 1] with 20 000 intervals.
        let n = 20_000usize;
        let h = 2.0 / n as f64;
        let mut s = 0.0;
        for i in 0..=n {
            let mu = -1.0 + h * i as f64;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            s += w * mu * self.pdf(mu);
        }
        TAU * s * h / 3.0
    }
}

/// Isotropic scattering, p = 1/(4π).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Isotropic;

impl PhaseFunction for Isotropic {
    fn pdf(&self, _cos_theta: f64) -> f64 {
        0.25 * FRAC_1_PI
    }
    fn sample_cos_theta(&self, rng: &mut dyn Rng) -> f64 {
        1.0 - 2.0 * uniform01(rng)
    }
    fn mean_cosine(&self) -> f64 {
        0.0
    }
}

/// The direction after scattering `incident` by a polar angle drawn from
/// `phase` and a uniform azimuth: **r**_v = cos θ **r** + sin θ **n**.
///
/// ```
/// use optics::nalgebra::Vector3;
/// let mut rng = optics::rng::ray_rng(1, 0);
/// let g = optics::phase::HenyeyGreenstein::new(0.5).unwrap();
/// let d = optics::phase::scatter_direction(&g, &-Vector3::z_axis(), &mut rng);
/// assert!((d.norm() - 1.0).abs() < 1e-12);
/// ```
#[inline]
pub fn scatter_direction(phase: &dyn PhaseFunction, incident: &Unit<Vector3<f64>>, rng: &mut dyn Rng) -> Unit<Vector3<f64>> {
    let mu = phase.sample_cos_theta(rng);
    direction_about(incident, mu, TAU * uniform01(rng))
}
