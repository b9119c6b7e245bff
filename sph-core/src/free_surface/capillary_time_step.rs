//! Capillary-wave time-step limit (Brackbill et al. 1992; Morris 2000):
//!
//! Δt ≤ C √(ρ h³ / (2π σ)),
//!
//! the period of the shortest capillary wave the particles resolve (wavelength
//! ∼ h), with C ≈ 0.25. Evaluated over the particles that feel surface tension
//! (liquid and mushy, non-wall) with their own ρ, h and σ(T).

use rayon::prelude::*;

use crate::kernel::Kernel;
use crate::particles::{ParticleFlags, Phase};
use crate::source::StepContext;

/// Default coefficient C of the capillary limit.
pub const DEFAULT_CAPILLARY_COEFFICIENT: f64 = 0.25;

/// The capillary limit min_i C √(ρ_i h_i³ / (2π σ(T_i))) in s over liquid and
/// mushy non-wall particles; `None` when there are none (or σ ≤ 0 everywhere).
///
/// ```
/// // ρ = 1000 kg/m³, h = 1e-4 m, σ = 0.07 N/m: √(1000·1e-12/(2π·0.07)) ≈ 4.8e-5 s.
/// let dt = 0.25 * (1000.0_f64 * 1e-12 / (2.0 * std::f64::consts::PI * 0.07)).sqrt();
/// assert!((dt - 1.19e-5).abs() < 1e-7);
/// ```
pub fn capillary_time_step_s<K: Kernel>(ctx: &StepContext<'_, K>, coefficient: f64) -> Option<f64> {
    let p = ctx.particles;
    // A minimum is exact in any order: parallel, and the same for any thread count.
    let best = (0..p.len())
        .into_par_iter()
        .map(|i| {
            if p.flags[i].has(ParticleFlags::WALL) || p.phase[i] == Phase::Solid {
                return f64::INFINITY;
            }
            let sigma = ctx.materials[p.material[i] as usize].model.surface_tension_n_m(p.temperature[i]);
            if sigma > 0.0 {
                let h = p.smoothing_length[i];
                coefficient * (p.density[i] * h * h * h / (2.0 * std::f64::consts::PI * sigma)).sqrt()
            } else {
                f64::INFINITY
            }
        })
        .reduce(|| f64::INFINITY, f64::min);
    best.is_finite().then_some(best)
}
