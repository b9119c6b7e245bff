//! # surface-recon — capillary surface reconstruction for Keyhole
//!
//! Mesh and point-cloud I/O ([`io`]), shared by the whole workspace (the ray tracer reads
//! capillary meshes with [`read_mesh`]).
//!
//! Entry points: [`read_mesh`], [`io::read_ply_points`], [`io::write_ply`], [`io::write_stl`],
//! [`io::write_obj`]; the types [`IndexedMesh`] and [`PointCloud`].

#![warn(missing_docs)]

pub use nalgebra;

pub mod io;
mod mesh;

pub use io::{MeshIoError, read_mesh};
pub use mesh::{IndexedMesh, PointCloud};
