//! Henyey & Greenstein (1941) phase function, the paper's eq. (5):
//! p(θ) = (1 − g²) / [4π (1 + g² − 2g cos θ)^{3/2}], sampled with the exact
//! inverse CDF μ = [1 + g² − ((1 − g²)/(1 − g + 2gξ))²] / (2g) (μ = 1 − 2ξ
//! for |g| < 1e-6, where the formula loses precision).

use std::f64::consts::FRAC_1_PI;

use rand::Rng;

use super::PhaseFunction;
use crate::rng::uniform01;

/// Henyey–Greenstein with anisotropy g ∈ (−1, 1) (mean cosine g).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HenyeyGreenstein {
    g: f64,
}

impl HenyeyGreenstein {
    /// The phase function with anisotropy `g`; `None` unless −1 < g < 1.
    ///
    /// ```
    /// use optics::phase::{HenyeyGreenstein, PhaseFunction};
    /// let hg = HenyeyGreenstein::new(0.0).unwrap();
    /// assert!((hg.pdf(0.3) - 1.0 / (4.0 * std::f64::consts::PI)).abs() < 1e-15);
    /// assert!(HenyeyGreenstein::new(1.0).is_none());
    /// ```
    pub fn new(g: f64) -> Option<Self> {
        (g.is_finite() && g > -1.0 && g < 1.0).then_some(Self { g })
    }
    /// The anisotropy g.
    pub fn g(&self) -> f64 {
        self.g
    }
}

impl PhaseFunction for HenyeyGreenstein {
    fn pdf(&self, cos_theta: f64) -> f64 {
        let g = self.g;
        let d = 1.0 + g * g - 2.0 * g * cos_theta;
        (1.0 - g * g) * 0.25 * FRAC_1_PI / (d * d.sqrt())
    }
    fn sample_cos_theta(&self, rng: &mut dyn Rng) -> f64 {
        let xi = uniform01(rng);
        let g = self.g;
        if g.abs() < 1e-6 {
            return 1.0 - 2.0 * xi;
        }
        let q = (1.0 - g * g) / (1.0 - g + 2.0 * g * xi);
        ((1.0 + g * g - q * q) / (2.0 * g)).clamp(-1.0, 1.0)
    }
    fn mean_cosine(&self) -> f64 {
        self.g
    }
}
