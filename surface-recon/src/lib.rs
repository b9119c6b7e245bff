//! # surface-recon — capillary surface reconstruction for Keyhole
//!
//! Mesh and point-cloud I/O ([`io`]), shared by the whole workspace (the ray tracer reads
//! capillary meshes with [`read_mesh`]), and ball-pivoting reconstruction
//! ([`ball_pivoting`]) of a triangle mesh from surface points with outward normals.
//!
//! Entry points: [`read_mesh`], [`io::read_ply_points`], [`io::write_ply`], [`io::write_stl`],
//! [`io::write_obj`]; [`reconstruct`] / [`reconstruct_into`] with [`BallPivotParams`] and a
//! reusable [`BallPivotWorkspace`]; [`diagnose`] for [`MeshDiagnostics`].

#![warn(missing_docs)]

pub use nalgebra;

pub mod ball_pivoting;
pub mod detection;
pub mod diagnostics;
mod geometry;
mod grid;
mod hash;
pub mod io;
mod mesh;
mod spacing;

pub use ball_pivoting::{BallPivotError, BallPivotParams, BallPivotWorkspace, ReconstructionStats, reconstruct, reconstruct_into};
pub use detection::{DetectionError, DivergenceOfPosition, Marrone2010, SurfaceDetector, SurfaceParticles, detect_surface};
pub use diagnostics::{MeshDiagnostics, diagnose};
pub use io::{MeshIoError, read_mesh};
pub use mesh::{IndexedMesh, PointCloud};
pub use spacing::estimate_spacing;
