//! Particles flying out of the domain (spatter): removed and booked instead of stopping the run.
//!
//! In a keyhole weld the recoil pressure throws melt droplets off the capillary rim at metres per
//! second. A droplet that reaches the domain boundary has left the process; without this the run
//! stops with [`crate::StepError::ParticleLeftDomain`]. [`remove_ejected`] removes every non-wall
//! particle closer than `margin_m` to a non-periodic domain face (call it between steps, with a
//! margin larger than one step's travel) and books its mass m, energy m (h + ½|v|²) (h relative to
//! the material's enthalpy zero) and speed in an [`EjectionLedger`], so that the energy balance
//! can name what left.
//!
//! What it does not hide: a particle faster than its material's sound speed c₀ (the weakly
//! compressible model is invalid there, |v| ≪ c₀ is its premise) is never removed, so a run that
//! goes unstable still stops with the diagnostic at the boundary.
//!
//! ```
//! use sph_core::{Domain, MaterialSlot, ParticleFlags, ParticleInit, Solver, SolverConfig, TaitEos};
//! use sph_core::ejected_particles::{EjectionLedger, remove_ejected};
//! use sph_core::kernel::{Dimension, WendlandC2};
//! use sph_core::nalgebra::Vector3;
//! let al = materials::MaterialRegistry::with_builtins().get("Al").unwrap();
//! let cfg = SolverConfig::new(Domain::new(Dimension::Three, Vector3::zeros(), Vector3::repeat(1e-3)));
//! let eos = TaitEos { sound_speed_m_s: 100.0, gamma: 7.0, reference_density_kg_m3: None };
//! let mut s = Solver::new(WendlandC2, cfg, vec![MaterialSlot { model: al, eos }], 2e-5, 1.3).unwrap();
//! // one particle in the middle; a droplet 10 um below the top face moving up at 2 m/s; one too fast
//! for (z, w) in [(5e-4, 0.0), (9.9e-4, 2.0), (9.9e-4, 150.0)] {
//!     s.particles_mut().push(ParticleInit { position: Vector3::new(5e-4, 5e-4, z), velocity: Vector3::new(0.0, 0.0, w),
//!         mass_kg: 2e-11, density_kg_m3: 2500.0, enthalpy_j_kg: 1.2e6, material: 0, smoothing_length_m: 2.6e-5,
//!         flags: ParticleFlags::default() });
//! }
//! let mut ledger = EjectionLedger::default();
//! assert_eq!(remove_ejected(&mut s, 5.2e-5, &mut ledger), 1);
//! assert_eq!((ledger.particles, s.particles().len()), (1, 2)); // the 150 m/s one stays (> c0)
//! assert_eq!(ledger.max_speed_m_s, 2.0);
//! assert!((ledger.energy_j - 2e-11 * (1.2e6 + 2.0)).abs() < 1e-18);
//! //! ```

use serde::{Deserialize, Serialize};

use crate::kernel::Kernel;
use crate::particles::ParticleFlags;
use crate::solver::Solver;

/// What [`remove_ejected`] has taken out of the simulation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EjectionLedger {
    /// Removed particles.
    pub particles: u64,
    /// Their mass in kg (kg/m in 2D).
    pub mass_kg: f64,
    /// Their energy Σ m (h + ½|v|²) in J, h relative to the material's enthalpy zero.
    pub energy_j: f64,
    /// Fastest removed particle in m/s.
    pub max_speed_m_s: f64,
}

/// Removes the non-wall particles closer than `margin_m` to a non-periodic face of the solver's
/// domain that move slower than their material's sound speed, books them in `ledger` and returns
/// how many were removed (see the module docs).
pub fn remove_ejected<K: Kernel>(solver: &mut Solver<K>, margin_m: f64, ledger: &mut EjectionLedger) -> usize {
    let domain = solver.config().domain.clone();
    let c0: Vec<f64> = solver.materials().iter().map(|m| m.eos.sound_speed_m_s).collect();
    let dims = domain.dim.as_usize();
    let near_face = |x: &nalgebra::Vector3<f64>| {
        (0..dims).any(|a| !domain.periodic[a] && (x[a] < domain.min_m[a] + margin_m || x[a] > domain.max_m[a] - margin_m))
    };
    let doomed = |p: &crate::Particles, i: usize| {
        !p.flags[i].has(ParticleFlags::WALL) && near_face(&p.position[i]) && p.velocity[i].norm() < c0[p.material[i] as usize]
    };
    let p = solver.particles();
    if !(0..p.len()).any(|i| doomed(p, i)) {
        return 0;
    }
    let before = p.len();
    let mut booked = *ledger;
    solver.particles_mut().retain(|i, p| {
        let gone = doomed(p, i);
        if gone {
            let v = p.velocity[i].norm();
            booked.particles += 1;
            booked.mass_kg += p.mass[i];
            booked.energy_j += p.mass[i] * (p.enthalpy[i] + 0.5 * v * v);
            booked.max_speed_m_s = booked.max_speed_m_s.max(v);
        }
        !gone
    });
    *ledger = booked;
    before - solver.particles().len()
}
