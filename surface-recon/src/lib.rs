//! # surface-recon — capillary surface reconstruction for Keyhole
//!
//! Every co-simulation step turns the SPH surface particles into the triangle mesh the ray
//! tracer needs (paper Section 2.2):
//!
//! 1. **Surface detection** ([`detection`]): which particles are on the free surface and
//!    their outward normals. [`Marrone2010`]: λ = min eig L with L = −Σⱼ xᵢⱼ ⊗ ∇ᵢWᵢⱼ Vⱼ
//!    (≤ 0.2 surface, > 0.75 interior, else the umbrella test); [`DivergenceOfPosition`]:
//!    ∇·r = trace L < 2.4. Normals n = −L⁻¹ Σⱼ ∇ᵢWᵢⱼ Vⱼ, normalised. Wendland C2, h = 1.3 dx.
//! 2. **Ball pivoting** ([`ball_pivoting`], Bernardini et al. 1999): radii ρ₁ < ρ₂ < …
//!    (default [1, 1.5, 3]·dx), seeds with an empty ρ-ball on the outward side, a front of
//!    directed edges with join/glue, boundary re-pivoting with each larger radius; relative
//!    tolerances and index tie-breaks make exact lattices deterministic. Output: an
//!    [`IndexedMesh`] whose triangles face outward (into the vapour).
//! 3. **Hole filling** ([`fill_holes`], Liepa 2003): the small boundary loops pivoting leaves
//!    (disordered particles at a hot capillary tip) closed by their minimum-area triangulation,
//!    the outer rim of each component left open, no vertex added.
//! 4. **Diagnostics** ([`diagnose`]): boundary edges and loops, non-manifold edges and
//!    vertices, flipped edges, unused points, Euler characteristic.
//!
//! Mesh and point-cloud I/O ([`io`]) is shared by the whole workspace: the ray tracer reads
//! capillary meshes with [`read_mesh`]. Lengths are in the unit of the input (m inside Keyhole).
//!
//! Entry points: [`read_mesh`], [`io::read_ply_points`], [`io::write_ply`], [`io::write_stl`],
//! [`io::write_obj`]; [`detect_surface`] / [`SurfaceDetector::detect_into`];
//! [`reconstruct`] / [`reconstruct_into`] with [`BallPivotParams`] and a reusable
//! [`BallPivotWorkspace`] (no allocation after the first call); [`diagnose`].
//!
//! ```
//! use surface_recon::{BallPivotParams, Marrone2010, detect_surface, diagnose, reconstruct};
//! use surface_recon::nalgebra::Point3;
//! // All particles of an 8 × 8 × 8 block (spacing 0.1 mm) → surface → closed mesh.
//! let dx = 1e-4;
//! let particles: Vec<_> = (0..512).map(|i| Point3::new((i % 8) as f64, ((i / 8) % 8) as f64, (i / 64) as f64) * dx).collect();
//! let surface = detect_surface(&particles, &Marrone2010::new(dx)).unwrap();
//! let (points, normals) = surface.extract(&particles);
//! let (mesh, _) = reconstruct(&points, &normals, &BallPivotParams::from_spacing(dx)).unwrap();
//! let d = diagnose(&mesh);
//! assert!(d.is_closed_manifold() && d.euler_characteristic == 2);
//! ```

#![warn(missing_docs)]

pub use nalgebra;

pub mod ball_pivoting;
pub mod detection;
pub mod diagnostics;
mod geometry;
mod grid;
mod hash;
pub mod io;
pub mod liepa2003_hole_filling;
mod mesh;
mod spacing;

pub use ball_pivoting::{BallPivotError, BallPivotParams, BallPivotWorkspace, ReconstructionStats, reconstruct, reconstruct_into};
pub use detection::{DetectionError, DivergenceOfPosition, Marrone2010, SurfaceDetector, SurfaceParticles, detect_surface};
pub use diagnostics::{MeshDiagnostics, diagnose};
pub use io::{MeshIoError, read_mesh};
pub use liepa2003_hole_filling::{HoleFillParams, HoleFillStats, HoleFillWorkspace, fill_holes, fill_holes_into, fill_holes_where};
pub use mesh::{IndexedMesh, PointCloud};
pub use spacing::estimate_spacing;
