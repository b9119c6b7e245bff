//! Extension points: user/plug-in forces and heat sources, called every step
//! with a [`StepContext`] (neighbour lists, kernel, particles, time).

use nalgebra::Vector3;

use crate::domain::Domain;
use crate::kernel::{Dimension, Kernel};
use crate::neighbours::NeighbourSearch;
use crate::particles::Particles;
use crate::solver::MaterialSlot;

/// Read-only view of the solver state passed to [`Force`] and [`HeatSource`].
pub struct StepContext<'a, K: Kernel> {
    /// The particles (thermodynamic state T, f_l, phase, pressure and surface
    /// flags/normals are up to date).
    pub particles: &'a Particles,
    /// Neighbour lists (a superset of the kernel support; check r < κh).
    pub neighbours: &'a NeighbourSearch,
    /// The kernel.
    pub kernel: &'a K,
    /// The box.
    pub domain: &'a Domain,
    /// The material table.
    pub materials: &'a [MaterialSlot],
    /// Time at the start of the step in s.
    pub time_s: f64,
    /// Lattice spacing of the particles in m.
    pub particle_spacing_m: f64,
    /// The kernel-gradient factors F_ij (∇_iW_ij = r_ij F_ij, r_ij = x_i − x_j by the
    /// minimum image, kernel at the pair's mean smoothing length) of the current
    /// positions, one per entry of [`neighbours`](Self::neighbours) and indexed like
    /// it ([`NeighbourSearch::offset`]); `NaN` where r_ij = 0 or r_ij ≥ the support.
    /// The solver passes the factors its own pair pass has just computed, so that
    /// terms need not evaluate the kernel again; entries of wall particles' lists
    /// are unspecified. `None`: not available (a context built outside the solver),
    /// terms evaluate the kernel themselves.
    pub pair_gradient_factors: Option<&'a [f64]>,
    /// The colour gradient ∇c_i = Σ_j V_j ∇_iW_ij (V_j = m_j/ρ_j, over every
    /// neighbour in the support, walls included, in list order; zero for wall
    /// particles) per particle, at the current positions. The solver computes it
    /// inside its own pair pass when an installed term asks for it
    /// ([`Force::uses_colour_gradient`], [`HeatSource::uses_colour_gradient`]).
    /// `None`: not available, terms compute it themselves.
    pub colour_gradient: Option<&'a [Vector3<f64>]>,
}

impl<K: Kernel> StepContext<'_, K> {
    /// The dimension.
    pub fn dim(&self) -> Dimension {
        self.domain.dim
    }
}

/// An additional acceleration term (surface tension, recoil, ...).
///
/// # Contract
/// `accumulate` adds its acceleration in m/s² to `acc[i]` for each particle
/// (never overwrites), is deterministic, and does not allocate per call after
/// warm-up. Solid, frozen and wall particles are held by the solver whatever is
/// added for them.
pub trait Force<K: Kernel>: Send + Sync {
    /// Name for reports.
    fn name(&self) -> &str;
    /// Adds accelerations.
    fn accumulate(&mut self, ctx: &StepContext<'_, K>, acc: &mut [Vector3<f64>]);
    /// Optional time-step limit of this term in s.
    fn max_time_step_s(&self, _ctx: &StepContext<'_, K>) -> Option<f64> {
        None
    }
    /// Whether this term reads [`StepContext::colour_gradient`] (default false):
    /// the solver then sums it in its own pair pass, for a few per cent of that
    /// pass instead of a separate pass over every neighbour list.
    fn uses_colour_gradient(&self) -> bool {
        false
    }
}

/// An additional heating term (laser, volumetric source, losses).
///
/// # Contract
/// `accumulate` adds dh/dt in W/kg to `dh_dt[i]` and returns the total power it
/// deposited, Σ m_i Δ(dh/dt)_i in W (negative for losses), used in the energy
/// ledger. Deterministic; no per-call allocation after warm-up.
pub trait HeatSource<K: Kernel>: Send + Sync {
    /// Name for reports.
    fn name(&self) -> &str;
    /// Adds heating and returns the deposited power in W.
    fn accumulate(&mut self, ctx: &StepContext<'_, K>, dh_dt: &mut [f64]) -> f64;
    /// As [`Force::uses_colour_gradient`] (default false).
    fn uses_colour_gradient(&self) -> bool {
        false
    }
}
