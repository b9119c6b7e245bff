//! The closest-hit query the tracer needs, behind a small trait so that the
//! acceleration structure can be swapped ([`crate::bvh::Bvh`], the default,
//! or [`crate::parry_caster::ParryCaster`]).

use nalgebra::{Point3, Vector3};

/// The closest triangle a ray meets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Index of the triangle in the mesh's triangle list.
    pub triangle: u32,
    /// Distance along the (unit) direction, in m.
    pub distance_m: f64,
}

/// A closest-hit ray caster over a fixed triangle mesh.
///
/// # Contract
/// `closest_hit(origin, dir, t_max)` with a unit `dir` returns the triangle
/// with the smallest distance t ∈ (0, t_max) at which the ray
/// `origin + t dir` meets it (both faces count), or `None`. The answer must
/// depend only on the arguments (the tracer calls it from many threads).
pub trait RayCaster: Send + Sync {
    /// The closest hit in (0, t_max).
    fn closest_hit(&self, origin: &Point3<f64>, dir: &Vector3<f64>, t_max: f64) -> Option<Hit>;
}
