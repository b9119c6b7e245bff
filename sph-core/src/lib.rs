//! # sph-core — weakly-compressible SPH with heat conduction and phase change
//!
//! The melt-pool solver of Keyhole (paper Section 2.1, equations (1)–(3)).
//! SI units throughout (m, s, kg, K, W, Pa, J/kg).
//!
//! ## Equations (particle i, neighbours j, r_ij = x_i − x_j, ∇_iW_ij = F(r) r_ij,
//! V_j = m_j/ρ_j, h_ij = (h_i + h_j)/2, η² = `eta_squared_factor` · h², default 10⁻⁴)
//! * Continuity with δ-SPH (Molteni & Colagrossi 2009, or Fourtakas et al. 2019
//!   without the hydrostatic part):
//!   dρ_i/dt = ρ_i Σ V_j v_ij·∇_iW_ij + δ h c₀ Σ 2(ρ_j − ρ_i − ρ^H_ji) (−F) V_j.
//! * Tait EOS: p = B[(ρ/ρ₀(T))^γ − 1], B = ρ₀ c₀²/γ, ρ₀(T) the material density
//!   (thermal expansion) — [`TaitEos`]. Held (solid, frozen) particles are rigid:
//!   their thermal expansion changes their volume, ρ ← ρ ρ₀(Tⁿ⁺¹)/ρ₀(Tⁿ), not
//!   their pressure.
//! * Momentum: dv_i/dt = −Σ m_j (p_i/ρ_i² + p_j/ρ_j²) ∇_iW_ij
//!   + Σ m_j (μ_i + μ_j) F r² / (ρ_i ρ_j (r² + η²)) v_ij (Morris et al. 1997, μ(T))
//!   + g + extension forces ([`Force`]).
//! * Energy in specific enthalpy (Cleary & Monaghan 1999, harmonic mean of λ):
//!   dh_i/dt = (1/ρ_i) Σ V_j 4λ_iλ_j/(λ_i+λ_j) (T_i − T_j) F r²/(r² + η²)
//!   + q̇_V/ρ_i + [`HeatSource`]s; T = T(h), f_l = f_l(h)
//!     from the [`materials::MaterialModel`].
//! * Phases from f_l: solid (held in place, or an elastic solid with
//!   [`SolverConfig::elastic`], see [`gray2001_elastic_solid`]), mushy (Carman–Kozeny drag
//!   −C (1 − f_l)²/(f_l³ + 10⁻³) v, implicit), liquid, vapour (T ≥ T_b).
//! * Walls: fixed particles with Adami et al. (2012) pressure
//!   p_w = (Σ_f p_f W_wf + g·Σ_f ρ_f r_wf W_wf)/Σ_f W_wf and no-slip ghost velocity
//!   2v_w − ṽ_f; thermally adiabatic, or fixed-temperature with
//!   [`ParticleFlags::FIXED_TEMPERATURE`].
//! * Time integration: symplectic Euler; Δt = min(C_cfl h/(c₀+|v|), C_ν h²/ν,
//!   C_α h²/α, C_f √(h/|a|), extension limits, max) with the active
//!   [`TimeStepLimit`] reported in [`StepInfo`].
//!
//! ## Entry points
//! * [`kernel`]: [`Kernel`] trait, [`kernel::CubicSpline`], [`kernel::WendlandC2`],
//!   [`kernel::WendlandC4`], and [`kernel::check`] for user kernels.
//! * [`Particles`] (struct-of-arrays, stable ids), [`NeighbourSearch`] (cell lists).
//! * [`Solver`] with [`SolverConfig`], [`MaterialSlot`], [`BlockSpec`] and
//!   [`geometry`] shapes; extension traits [`Force`] and [`HeatSource`] with
//!   built-ins in [`heat_source`].
//! * [`checkpoint`]: bit-exact save/restore. [`validation`]: the benchmark cases.
//!   [`bench_cases`]: the throughput set-ups of `cargo bench --bench sph_step` and `weld-app bench`.
//!
//! ```
//! use sph_core::{Solver, SolverConfig, MaterialSlot, TaitEos, BlockSpec, Domain};
//! use sph_core::kernel::{WendlandC2, Dimension};
//! use sph_core::geometry::{Shape, ShapeOp};
//! use sph_core::nalgebra::Vector3;
//! let al = materials::MaterialRegistry::with_builtins().get("Al").unwrap();
//! let domain = Domain::new(Dimension::Two, Vector3::zeros(), Vector3::new(1e-3, 1e-3, 0.0));
//! let mut cfg = SolverConfig::new(domain);
//! cfg.fluid = false; // conduction only
//! let slot = MaterialSlot { model: al, eos: TaitEos::default() };
//! let mut s = Solver::new(WendlandC2, cfg, vec![slot], 1e-4, 1.3).unwrap();
//! let shape = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(1e-3, 1e-3, 0.0) };
//! s.add_block(&BlockSpec { material: 0, shapes: vec![(ShapeOp::Fill, shape)], temperature_k: 300.0,
//!     velocity_m_s: Vector3::zeros(), wall: false, fixed_temperature: false }).unwrap();
//! let info = s.step().unwrap();
//! assert_eq!(info.limit, sph_core::TimeStepLimit::Conduction);
//! ```

#![warn(missing_docs)]

pub use nalgebra;

pub mod bench_cases;
pub mod checkpoint;
pub mod config;
pub mod domain;
pub mod ejected_particles;
pub mod free_surface;
pub mod geometry;
pub mod gray2001_elastic_solid;
pub mod heat_source;
pub mod kernel;
pub mod lind2012_particle_shifting;
pub mod neighbours;
pub mod particles;
pub mod refinement;
pub mod solver;
pub mod source;
pub mod symmetric_tensor;
pub mod tait_eos;
pub mod validation;

pub use config::{DensityDiffusion, PressureGradient, SolverConfig, TimeStepConfig};
pub use domain::{Domain, NearImage};
pub use kernel::Kernel;
pub use neighbours::NeighbourSearch;
pub use particles::{ParticleFlags, ParticleInit, Particles, Phase};
pub use solver::{BlockSpec, Diagnostics, MaterialSlot, SetupError, Solver, StepError, StepInfo, TimeStepLimit};
pub use source::{Force, HeatSource, StepContext};
pub use symmetric_tensor::SymmetricTensor3;
pub use tait_eos::TaitEos;
