//! Tait equation of state (Monaghan 1994; Batchelor) with a temperature-dependent
//! reference density.

use serde::{Deserialize, Serialize};

/// p = B [(ρ/ρ₀(T))^γ − 1], B = ρ₀(T) c₀²/γ.
///
/// ρ₀(T) is the material's density at the particle temperature (thermal
/// expansion, as in the paper), or a fixed `reference_density_kg_m3`.
///
/// ```
/// use sph_core::TaitEos;
/// let eos = TaitEos { sound_speed_m_s: 20.0, gamma: 7.0, reference_density_kg_m3: None };
/// let p = eos.pressure_pa(1010.0, 1000.0);
/// assert!((eos.density_kg_m3(p, 1000.0) - 1010.0).abs() < 1e-9);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaitEos {
    /// Numerical speed of sound c₀ in m/s (≥ 10 × the largest expected flow speed).
    pub sound_speed_m_s: f64,
    /// Exponent γ (7 for water-like liquids, 1 gives a linear EOS).
    pub gamma: f64,
    /// Fixed reference density; `None` uses the material's ρ(T).
    #[serde(default)]
    pub reference_density_kg_m3: Option<f64>,
}

impl Default for TaitEos {
    fn default() -> Self {
        TaitEos { sound_speed_m_s: 50.0, gamma: 7.0, reference_density_kg_m3: None }
    }
}

impl TaitEos {
    /// Pressure in Pa at density `rho` for reference density `rho0`.
    #[inline]
    pub fn pressure_pa(&self, rho: f64, rho0: f64) -> f64 {
        let b = rho0 * self.sound_speed_m_s * self.sound_speed_m_s / self.gamma;
        b * (self.ratio_power(rho / rho0) - 1.0)
    }
    /// x^γ: by four multiplications for the usual γ = 7 (within 2 ulp of `powf`,
    /// several times cheaper; it runs for every particle of every step), x for
    /// γ = 1, `powf` otherwise.
    ///
    /// ```
    /// use sph_core::TaitEos;
    /// let eos = TaitEos { sound_speed_m_s: 20.0, gamma: 7.0, reference_density_kg_m3: None };
    /// for x in [0.97, 1.0, 1.0123, 1.3] {
    ///     assert!((eos.ratio_power(x) - x.powf(7.0)).abs() <= 4.0 * f64::EPSILON * x.powf(7.0));
    /// }
    /// ```
    #[inline]
    pub fn ratio_power(&self, x: f64) -> f64 {
        if self.gamma == 7.0 {
            let x3 = x * x * x;
            x3 * x3 * x
        } else if self.gamma == 1.0 {
            x
        } else {
            x.powf(self.gamma)
        }
    }
    /// Inverse: density in kg/m³ at pressure `p` (p > −B).
    #[inline]
    pub fn density_kg_m3(&self, p: f64, rho0: f64) -> f64 {
        let b = rho0 * self.sound_speed_m_s * self.sound_speed_m_s / self.gamma;
        rho0 * (1.0 + p / b).max(1e-12).powf(1.0 / self.gamma)
    }
    /// Bulk modulus B = ρ₀ c₀²/γ in Pa.
    #[inline]
    pub fn bulk_modulus_pa(&self, rho0: f64) -> f64 {
        rho0 * self.sound_speed_m_s * self.sound_speed_m_s / self.gamma
    }
}
