//! The parry3d-f64 backend of [`RayCaster`]: parry's `TriMesh` BVH ray cast
//! for the distance (the fastest way measured to use parry; the normal comes
//! from our own per-triangle normals). parry 0.31 is glam-based: points are
//! converted at this boundary and nalgebra stays in our API.

use nalgebra::{Point3, Vector3};
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::TriMesh;

use crate::caster::{Hit, RayCaster};

/// Closest-hit queries through parry3d-f64.
pub struct ParryCaster {
    mesh: TriMesh,
    /// parry triangle index → our triangle index.
    ids: Vec<u32>,
}

impl std::fmt::Debug for ParryCaster {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParryCaster").field("triangles", &self.ids.len()).finish()
    }
}

impl ParryCaster {
    /// Builds parry's mesh over the triangles listed in `active`; `None` when
    /// parry rejects the mesh (e.g. no triangles).
    pub fn build(vertices: &[Point3<f64>], triangles: &[[u32; 3]], active: &[u32]) -> Option<ParryCaster> {
        let verts: Vec<PVec> = vertices.iter().map(|p| PVec::new(p.x, p.y, p.z)).collect();
        let idx: Vec<[u32; 3]> = active.iter().map(|&t| triangles[t as usize]).collect();
        let mesh = TriMesh::new(verts, idx).ok()?;
        Some(ParryCaster { mesh, ids: active.to_vec() })
    }
}

impl RayCaster for ParryCaster {
    fn closest_hit(&self, origin: &Point3<f64>, dir: &Vector3<f64>, t_max: f64) -> Option<Hit> {
        let ray = Ray::new(PVec::new(origin.x, origin.y, origin.z), PVec::new(dir.x, dir.y, dir.z));
        let (leaf, t) =
            self.mesh.bvh().cast_ray(&ray, t_max, |i, best| self.mesh.triangle(i).cast_local_ray(&ray, best, true).filter(|&t| t > 0.0))?;
        Some(Hit { triangle: self.ids[leaf as usize], distance_m: t })
    }
}
