//! # optics — Monte-Carlo laser ray tracing in welding capillaries
//!
//! Geometrical optics of a laser beam in a vapour capillary (paper Sections
//! 2.2 and 3): rays drawn from the beam profile are traced through a
//! triangle mesh of the capillary, lose the Fresnel absorptance at every wall
//! hit, reflect specularly or diffusely, and may scatter in the vapour.
//!
//! ## Model (SI units: m, W, W/m², 1/m)
//! * **Source** ([`LaserBeam`]): power P, wavelength λ, axis position,
//!   Gaussian (1/e² = D86), top-hat, ring or tabulated profile in the focal
//!   plane, caustic w(z)² = w₀²(1 + (z − z_f)²/z_R²) with z_R given or
//!   z_R = π w₀²/(M² λ); N rays of P/N each, cross-section stratified by an
//!   R2 low-discrepancy sequence ([`beam`]).
//! * **Fresnel** ([`fresnel`]): r_s = (cos θ − w)/(cos θ + w),
//!   r_p = (ñ² cos θ − w)/(ñ² cos θ + w), w = √(ñ² − sin² θ), ñ = n + ik from
//!   [`materials::MaterialModel::refractive_index`] per triangle state
//!   (solid/liquid), or the material's fixed absorptance. Polarisation
//!   unpolarised (A = 1 − (R_s + R_p)/2) or pure linear/circular tracked as a
//!   Jones vector through every specular reflection ([`polarization`]).
//! * **Reflection** ([`ReflectionModel`]): specular, uniform diffuse (the
//!   paper's), Lambertian, mixture with diffuse fraction n_diff.
//! * **Volume scattering** ([`VolumeScattering`]): free path from
//!   μ_v = 1 − exp(−λ_v d) (eq. 6); direction r_v = cos θ r + sin θ n
//!   (eq. 4 extended to θ > 90°) with θ from a [`PhaseFunction`]
//!   (Henyey–Greenstein eq. 5, isotropic, tabulated); single-scattering
//!   albedo ω books (1 − ω)P as absorbed in the vapour.
//! * **Result** ([`TraceResult`]): absorbed W and W/m² per triangle; totals
//!   P_in = P_abs + P_vap + P_esc + P_trunc (to rounding); reflection
//!   histogram; optional ray paths.
//!
//! Conventions: the beam travels in −z, the workpiece top is z = 0 unless
//! set ([`SceneOptions::top_z_m`]), triangle normals point out of the metal.
//!
//! ## Entry points
//! [`Scene::new`] (validates the mesh, builds the BVH), [`trace_into`] (call
//! it every step with a reused [`TraceResult`]), [`synthetic::Capillary`]
//! (test capillaries), [`check`] (plugin checks for your own models).
//!
//! ```
//! use std::sync::Arc;
//! use optics::{LaserBeam, Scene, SceneOptions, SurfaceOptics, TraceConfig, TraceResult, VolumeScattering};
//! let ti = materials::MaterialRegistry::with_builtins().get("Ti6Al4V").unwrap();
//! let mesh = optics::synthetic::Capillary::default().mesh();
//! let optics_ = SurfaceOptics::from_material(ti.as_ref(), 1070e-9).unwrap();
//! let scene = Scene::new(mesh.vertices, mesh.triangles, optics_, SceneOptions::default()).unwrap();
//! let beam = LaserBeam::gaussian(84.0, 1070e-9, 100e-6);
//! let mut config = TraceConfig::specular(5_000);
//! config.volume = Some(VolumeScattering {
//!     coefficient_per_m: 3500.0,
//!     phase: Arc::new(optics::phase::HenyeyGreenstein::new(0.0).unwrap()),
//!     albedo: 1.0,
//! });
//! let mut result = TraceResult::new();
//! optics::trace_into(&scene, &beam, &config, 42, &mut result).unwrap();
//! assert!(result.balance_residual() < 1e-9);
//! ```

#![warn(missing_docs)]

pub mod beam;
pub mod bvh;
pub mod caster;
pub mod check;
pub mod fresnel;
pub mod parry_caster;
pub mod phase;
pub mod polarization;
pub mod reflection;
pub mod rng;
pub mod scene;
pub mod synthetic;
pub mod trace;

pub use beam::{BeamProfile, Caustic, DiameterDefinition, LaserBeam};
pub use caster::{Hit, RayCaster};
pub use phase::PhaseFunction;
pub use polarization::BeamPolarization;
pub use reflection::ReflectionModel;
pub use scene::{Backend, Orientation, Scene, SceneError, SceneOptions, SurfaceOptics, SurfaceResponse};
pub use trace::{Termination, TraceConfig, TraceError, TraceResult, VolumeScattering, trace, trace_into};

pub use materials;
pub use nalgebra;
/// The `rand` crate whose `Rng` the plugin traits take (`&mut dyn optics::rand::Rng`).
pub use rand;
