//! The absorbed laser power as an SPH heat source.
//!
//! After each ray-tracing call the coupling loop stores, per particle id, the
//! power P_j (W) that [`super::heat_deposit::deposit_power`] assigned to it;
//! until the next call the solver adds dh_j/dt = P_j / m_j every step. Powers
//! are keyed by stable particle id, so particles removed (evaporation) or added
//! (refinement) in between do not shift them onto the wrong particle: a removed
//! particle's power is lost from the metal and shows up in the ledger as the
//! difference between the traced and the deposited power.

use std::sync::{Arc, Mutex, PoisonError};

use sph_core::kernel::Kernel;
use sph_core::source::{HeatSource, StepContext};

/// Per-particle laser power, shared between the coupling loop (writer) and the
/// solver's heat source (reader).
#[derive(Debug, Default)]
pub struct LaserPower {
    /// Particle ids at deposit time, ascending.
    ids: Vec<u64>,
    /// Power in W for each id in `ids`.
    power_w: Vec<f64>,
    /// Whether `ids` equals the solver's current id order (fast path).
    aligned_len: usize,
}

impl LaserPower {
    /// Replaces the powers: `ids[i]` receives `power_w[i]` W. `ids` must be the
    /// particle ids in the solver's current order.
    pub fn set(&mut self, ids: &[u64], power_w: &[f64]) {
        debug_assert_eq!(ids.len(), power_w.len());
        self.ids.clear();
        self.power_w.clear();
        let sorted = ids.windows(2).all(|w| w[0] < w[1]);
        if sorted {
            self.ids.extend_from_slice(ids);
            self.power_w.extend_from_slice(power_w);
        } else {
            let mut pairs: Vec<(u64, f64)> = ids.iter().copied().zip(power_w.iter().copied()).collect();
            pairs.sort_unstable_by_key(|p| p.0);
            self.ids.extend(pairs.iter().map(|p| p.0));
            self.power_w.extend(pairs.iter().map(|p| p.1));
        }
        self.aligned_len = if sorted { ids.len() } else { usize::MAX };
    }

    /// Removes all power (laser off).
    pub fn clear(&mut self) {
        self.ids.clear();
        self.power_w.clear();
        self.aligned_len = 0;
    }

    /// The stored (ids ascending, powers) pairs, e.g. for a checkpoint.
    pub fn entries(&self) -> (&[u64], &[f64]) {
        (&self.ids, &self.power_w)
    }

    /// Total power stored in W.
    pub fn total_w(&self) -> f64 {
        self.power_w.iter().sum()
    }

    /// Power of particle `id` in W (0 if it received none).
    pub fn power_of(&self, id: u64) -> f64 {
        self.ids.binary_search(&id).map(|k| self.power_w[k]).unwrap_or(0.0)
    }
}

/// The [`HeatSource`] reading a shared [`LaserPower`].
#[derive(Clone, Debug, Default)]
pub struct LaserHeatSource {
    /// The shared powers.
    pub power: Arc<Mutex<LaserPower>>,
}

impl LaserHeatSource {
    /// A source and the handle the coupling loop writes to.
    pub fn new() -> (Self, Arc<Mutex<LaserPower>>) {
        let power = Arc::new(Mutex::new(LaserPower::default()));
        (LaserHeatSource { power: power.clone() }, power)
    }
}

impl<K: Kernel> HeatSource<K> for LaserHeatSource {
    fn name(&self) -> &str {
        "laser (ray-traced absorbed power)"
    }

    fn accumulate(&mut self, ctx: &StepContext<'_, K>, dh_dt: &mut [f64]) -> f64 {
        let lp = self.power.lock().unwrap_or_else(PoisonError::into_inner);
        let p = ctx.particles;
        let mut total = 0.0;
        let aligned = lp.aligned_len == p.len() && lp.ids.as_slice() == p.id.as_slice();
        for (i, d) in dh_dt.iter_mut().enumerate().take(p.len()) {
            let q = if aligned { lp.power_w[i] } else { lp.power_of(p.id[i]) };
            if q != 0.0 {
                *d += q / p.mass[i];
                total += q;
            }
        }
        total
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn powers_follow_ids_not_indices() {
        let mut lp = LaserPower::default();
        lp.set(&[3, 5, 9], &[1.0, 2.0, 4.0]);
        assert_eq!(lp.power_of(5), 2.0);
        assert_eq!(lp.power_of(4), 0.0);
        assert_eq!(lp.total_w(), 7.0);
        lp.set(&[9, 3], &[4.0, 1.0]);
        assert_eq!(lp.power_of(9), 4.0);
        assert_eq!(lp.power_of(3), 1.0);
    }
}
