//! # Multilevel particle refinement that follows the laser
//!
//! Levels k = 0 … L − 1 with spacing dx_k = 2^k dx₀ and smoothing length
//! h_k = (h/dx) dx_k (the ratio of the solver); level-k lattice sites are
//! (i + ½) dx_k on every axis, so a level-k cell holds exactly 2^d level-(k−1)
//! cells. Nested zones ([`ZoneShape`]: boxes or distances from the beam axis)
//! move with the laser at the feed velocity: zone k is where the spacing may
//! be at most dx_k.
//!
//! Between solver steps a [`Refiner`] (reusable workspace, parallel
//! classification) splits particles whose cell meets a finer zone
//! ([`split_cubic`]: 1 → 2^d daughters at ±dx/4, m/2^d, h/2, same v and h) and
//! merges 2^d siblings whose parent cell has left the zone with a hysteresis
//! margin ([`merge_into`]: m_M = Σ m, mass-weighted x and v, total energy
//! Σ m (h + ½|v|²) conserved, ρ_M = m_M / Σ m/ρ, h_M = (h/dx)(Σ m/ρ)^(1/d)).
//! The solver's pair terms use the mean smoothing length h_ij = (h_i + h_j)/2,
//! which keeps the momentum and conduction sums antisymmetric across levels,
//! so momentum and energy are conserved by the interaction too.
//!
//! Only solid particles split or merge by default (see [`Refiner`] for the
//! rules and why). Levels are identified by the particle volume m/ρ; h may be
//! graded smoothly across level boundaries ([`RefinementConfig::grading_width`],
//! off by default). Validation cases: [`validation`].
//!
//! Entry points: [`RefinementConfig`] (the case file's `[refinement]` table),
//! [`Refiner::for_solver`], [`Refiner::add_refined_block`],
//! [`Refiner::after_step`] / [`Refiner::refine`].
//!
//! ```
//! use sph_core::{Solver, SolverConfig, MaterialSlot, TaitEos, BlockSpec, Domain};
//! use sph_core::kernel::{WendlandC2, Dimension};
//! use sph_core::geometry::{Shape, ShapeOp};
//! use sph_core::refinement::{RefinementConfig, Refiner, ZoneShape};
//! use sph_core::nalgebra::Vector3;
//! let al = materials::MaterialRegistry::with_builtins().get("Al").unwrap();
//! let l = 3.2e-4;
//! let domain = Domain::new(Dimension::Three, Vector3::zeros(), Vector3::repeat(l));
//! let mut cfg = SolverConfig::new(domain);
//! cfg.fluid = false;
//! let mut s = Solver::new(WendlandC2, cfg, vec![MaterialSlot { model: al, eos: TaitEos::default() }], 2e-5, 1.3).unwrap();
//! let refinement = RefinementConfig {
//!     enabled: true, finest_spacing_m: 2e-5, levels: 2,
//!     zones: vec![ZoneShape::Box { min_offset_m: Vector3::repeat(-6e-5), max_offset_m: Vector3::repeat(6e-5) }],
//!     reference_point_m: Vector3::new(8e-5, 1.6e-4, 1.6e-4), velocity_m_s: Vector3::new(0.5, 0.0, 0.0),
//!     interval_steps: 1, merge_hysteresis: 0.5, grading_width: 0.0, allow_molten: false,
//! };
//! let mut refiner = Refiner::for_solver(&refinement, &s).unwrap();
//! let block = BlockSpec { material: 0, shapes: vec![(ShapeOp::Fill, Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::repeat(l) })],
//!     temperature_k: 300.0, velocity_m_s: Vector3::zeros(), wall: false, fixed_temperature: false };
//! let n = refiner.add_refined_block(&mut s, &block).unwrap();
//! assert!(n < 16 * 16 * 16);
//! let m0 = s.diagnostics().mass_kg;
//! for _ in 0..3 {
//!     s.step().unwrap();
//!     refiner.after_step(&mut s);
//! }
//! assert!((s.diagnostics().mass_kg - m0).abs() <= 1e-12 * m0);
//! ```

mod config;
mod merge;
mod refine_step;
mod split;
pub mod validation;
mod zones;

pub use config::{RefinementConfig, RefinementConfigError, ZoneShape};
pub use merge::{MergeResidual, merge_into};
pub use refine_step::{RefineError, RefineStats, Refiner};
pub use split::{
    SPLIT_SMOOTHING_RATIO, SPLIT_SPACING_RATIO, SplitRefusal, cubic_split_density_error, daughter_count, daughter_offset, split_cubic,
};
pub use zones::RefinementZones;
