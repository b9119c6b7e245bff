//! Free-surface physics of the melt: CSF surface tension with σ(T), the
//! Marangoni force, recoil pressure, evaporation (heat loss, mass diagnostic,
//! particle removal) and the capillary time-step limit. Every term is a
//! [`Force`] or [`HeatSource`](crate::HeatSource) that plugs into [`crate::Solver`] unchanged.
//!
//! ## Model (SI units; paper Section 2.1, interface conditions of
//! `shared/reference/materials.md` §2)
//! Interface conditions −p + τ_nn = −(p_amb + p_r) + σκ and τ_nt = (dσ/dT)∇_sT,
//! in CSF form f = (−p_r n̂ − σ κ n̂ + ∇_s σ) δ_s with κ = ∇·n̂ (n̂ outward).
//! * Interface field ([`InterfaceField`]): colour gradient ∇c_i = Σ_j V_j ∇_iW_ij
//!   (all particles colour 1, walls and solid included), one-sided area density
//!   δ_i = 2|∇c_i|/P̄ (P̄ the kernel's lattice moment, 1 in the continuum) with Σ V_i δ_i = area exactly on a flat surface, n̂ = −∇c/|∇c|,
//!   κ from the corrected divergence of n̂, ∇T with the first-order kernel correction.
//! * Surface tension ([`CsfSurfaceTension`]): a_i = w_i σ(T_i) κ_i s_i / ρ_i, s_i = −n̂δ_i = 2∇c_i/P̄.
//! * Marangoni ([`MarangoniForce`]): a_i = w_i (dσ/dT)(I − n̂n̂ᵀ)∇T_i δ_i / ρ_i.
//! * Recoil ([`RecoilPressure`]): a_i = p_r(T_i) s_i / ρ_i, total p_r × area.
//! * Evaporation ([`EvaporationHeatLoss`]): dh_i/dt −= j(T_i) L_v δ_i / ρ_i;
//!   [`remove_evaporated`] deletes particles past h(T_b) + L_v into an
//!   [`EvaporationLedger`]; [`evaporation_rates`] gives ṁ = Σ j δ V.
//! * Capillary limit ([`capillary_time_step_s`]): Δt ≤ C √(ρh³/(2πσ)).
//! * Traction-free viscosity ([`TractionFreeViscosity`]): a_i = Σ_j m_j
//!   (S_i/ρ_i² + S_j/ρ_j²)∇_iW_ij with S = μ∇vᵀ, the half of ∇·(2μe) that the
//!   solver's Morris Laplacian lacks; it makes the free surface traction-free
//!   (without it a drop's capillary oscillation is damped at half the Lamb rate).
//!
//! w_i is the phase weight: 1 for liquid (and vapour), f_l for mushy, 0 for
//! solid and walls. The elastic solid (Gray, Monaghan & Swift 2001) is a solver
//! option, [`crate::gray2001_elastic_solid`] (`SolverConfig::elastic`); without it
//! the solver holds solid particles in place.
//!
//! ## Entry points
//! [`FreeSurfaceConfig`] (serde, every term switchable) and its
//! [`install`](FreeSurfaceConfig::install); or the single terms, or
//! [`FreeSurfaceForces`] (all force terms sharing one interface field).
//!
//! ```
//! use sph_core::free_surface::FreeSurfaceConfig;
//! // e.g. a case-file table `[free_surface]` with `recoil_pressure = false`:
//! let cfg = FreeSurfaceConfig { recoil_pressure: false, ..FreeSurfaceConfig::all() };
//! assert!(cfg.surface_tension && !cfg.recoil_pressure && cfg.marangoni);
//! assert!(!FreeSurfaceConfig::default().surface_tension); // absent table: all off
//! ```

mod capillary_time_step;
mod csf_surface_tension;
mod evaporation;
mod interface_field;
mod marangoni;
mod recoil_pressure;
mod shared_field;
mod traction_free_viscosity;

pub use capillary_time_step::{DEFAULT_CAPILLARY_COEFFICIENT, capillary_time_step_s};
pub use csf_surface_tension::CsfSurfaceTension;
pub use evaporation::{
    EvaporationHeatLoss, EvaporationLedger, EvaporationProbe, EvaporationRates, evaporation_rates, full_evaporation_enthalpy_j_kg,
    remove_evaporated,
};
pub use interface_field::{FieldNeeds, InterfaceConfig, InterfaceField};
pub use marangoni::MarangoniForce;
pub use recoil_pressure::{RecoilPressure, recoil_total_force_n};
pub use shared_field::{SharedFieldGuard, SharedInterfaceField};
pub use traction_free_viscosity::TractionFreeViscosity;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::kernel::Kernel;
use crate::particles::{ParticleFlags, Particles, Phase};
use crate::solver::Solver;
use crate::source::{Force, StepContext};

/// Phase weight of the surface-tension and Marangoni terms: 1 liquid/vapour,
/// f_l mushy, 0 solid or wall.
#[inline]
pub fn phase_weight(p: &Particles, i: usize) -> f64 {
    if p.flags[i].has(ParticleFlags::WALL) {
        return 0.0;
    }
    match p.phase[i] {
        Phase::Solid => 0.0,
        Phase::Mushy => p.liquid_fraction[i].clamp(0.0, 1.0),
        Phase::Liquid | Phase::Vapour => 1.0,
    }
}

/// Switches and parameters of the free-surface terms (a case-file table).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FreeSurfaceConfig {
    /// CSF surface tension with σ(T) (and its capillary time-step limit).
    pub surface_tension: bool,
    /// Marangoni force (dσ/dT)∇_sT.
    pub marangoni: bool,
    /// Recoil pressure p_r(T).
    pub recoil_pressure: bool,
    /// HKL evaporation heat loss.
    pub evaporation: bool,
    /// The ∇·(μ∇vᵀ) viscous term ([`TractionFreeViscosity`]) that makes the free
    /// surface traction-free (off by default and in [`FreeSurfaceConfig::all`]).
    pub traction_free_viscosity: bool,
    /// Interface-field parameters.
    pub interface: InterfaceConfig,
    /// C of the capillary limit Δt ≤ C √(ρh³/(2πσ)).
    pub capillary_coefficient: f64,
}

/// Everything off (an absent case-file table switches nothing on).
impl Default for FreeSurfaceConfig {
    fn default() -> Self {
        FreeSurfaceConfig {
            surface_tension: false,
            marangoni: false,
            recoil_pressure: false,
            evaporation: false,
            traction_free_viscosity: false,
            interface: InterfaceConfig::default(),
            capillary_coefficient: DEFAULT_CAPILLARY_COEFFICIENT,
        }
    }
}

impl FreeSurfaceConfig {
    /// Every term on (the melt of a weld).
    pub fn all() -> Self {
        FreeSurfaceConfig { surface_tension: true, marangoni: true, recoil_pressure: true, evaporation: true, ..Default::default() }
    }

    /// Adds the switched-on terms to `solver`: one [`FreeSurfaceForces`] for the
    /// force terms and an [`EvaporationHeatLoss`] whose probe is returned.
    /// (Do not also enable the case file's `[physics] surface_losses`, which would count
    /// the evaporation loss twice.)
    /// The forces and the evaporation loss share one interface field per step
    /// ([`SharedInterfaceField`]).
    pub fn install<K: Kernel + 'static>(&self, solver: &mut Solver<K>) -> Option<EvaporationProbe> {
        let shared = SharedInterfaceField::default();
        if self.surface_tension || self.marangoni || self.recoil_pressure {
            solver.add_force(Box::new(FreeSurfaceForces::with_field(*self, shared.clone())));
        }
        if self.traction_free_viscosity {
            solver.add_force(Box::new(TractionFreeViscosity::new()));
        }
        if self.evaporation {
            let loss = EvaporationHeatLoss::with_field(self.interface, shared);
            let probe = loss.probe();
            solver.add_heat_source(Box::new(loss));
            return Some(probe);
        }
        None
    }
}

/// Surface tension, Marangoni and recoil as one [`Force`] that computes the
/// interface field once per step (each switchable by its config flag).
///
/// ```
/// use sph_core::free_surface::{FreeSurfaceConfig, FreeSurfaceForces};
/// let f = FreeSurfaceForces::new(FreeSurfaceConfig::all());
/// assert!(f.config().recoil_pressure);
/// ```
#[derive(Clone, Debug)]
pub struct FreeSurfaceForces {
    config: FreeSurfaceConfig,
    field: SharedInterfaceField,
}

impl FreeSurfaceForces {
    /// The terms switched on in `config` (its `evaporation` flag is ignored here).
    pub fn new(config: FreeSurfaceConfig) -> Self {
        FreeSurfaceForces { config, field: SharedInterfaceField::default() }
    }
    /// The same, computing its field into `field` (shared with other terms, e.g.
    /// an [`EvaporationHeatLoss::with_field`] of the same solver).
    pub fn with_field(config: FreeSurfaceConfig, field: SharedInterfaceField) -> Self {
        FreeSurfaceForces { config, field }
    }
    /// The switches.
    pub fn config(&self) -> &FreeSurfaceConfig {
        &self.config
    }
    /// The shared field of the last call (diagnostics).
    pub fn field(&self) -> &SharedInterfaceField {
        &self.field
    }
}

impl<K: Kernel> Force<K> for FreeSurfaceForces {
    fn name(&self) -> &str {
        "free-surface"
    }
    fn uses_colour_gradient(&self) -> bool {
        true // the interface field's first pass
    }
    fn accumulate(&mut self, ctx: &StepContext<'_, K>, acc: &mut [Vector3<f64>]) {
        let c = &self.config;
        if !(c.surface_tension || c.marangoni || c.recoil_pressure) {
            return;
        }
        let needs = FieldNeeds { curvature: c.surface_tension, temperature_gradient: c.marangoni };
        let field = self.field.lock_for(ctx, &c.interface, needs);
        if c.surface_tension {
            csf_surface_tension::add_surface_tension(ctx, &field, acc);
        }
        if c.marangoni {
            marangoni::add_marangoni(ctx, &field, acc);
        }
        if c.recoil_pressure {
            recoil_pressure::add_recoil(ctx, &field, acc);
        }
    }
    fn max_time_step_s(&self, ctx: &StepContext<'_, K>) -> Option<f64> {
        if self.config.surface_tension { capillary_time_step_s(ctx, self.config.capillary_coefficient) } else { None }
    }
}
