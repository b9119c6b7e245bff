//! The shared mesh and point-cloud types.

use nalgebra::{Point3, Vector3};

/// An indexed triangle mesh: vertex positions and counter-clockwise (outward-facing)
/// vertex-index triples. Units are whatever the positions are in (SI metres inside Keyhole).
///
/// ```
/// use surface_recon::IndexedMesh;
/// use surface_recon::nalgebra::Point3;
/// let mesh = IndexedMesh {
///     vertices: vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0)],
///     triangles: vec![[0, 1, 2]],
/// };
/// assert!((mesh.area() - 0.5).abs() < 1e-15);
/// assert_eq!(mesh.triangle_normal(0).unwrap().z, 1.0);
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct IndexedMesh {
    /// Vertex positions.
    pub vertices: Vec<Point3<f64>>,
    /// Triangles as indices into `vertices`, counter-clockwise seen from the side the normal points to.
    pub triangles: Vec<[u32; 3]>,
}

impl IndexedMesh {
    /// An empty mesh.
    pub fn new() -> Self {
        Self::default()
    }

    /// The three corner positions of triangle `t` (panics if `t` or its indices are out of range).
    pub fn corners(&self, t: usize) -> [Point3<f64>; 3] {
        let [a, b, c] = self.triangles[t];
        [self.vertices[a as usize], self.vertices[b as usize], self.vertices[c as usize]]
    }

    /// The unit normal of triangle `t` by the right-hand rule, `None` if it is degenerate.
    pub fn triangle_normal(&self, t: usize) -> Option<Vector3<f64>> {
        let [a, b, c] = self.corners(t);
        (b - a).cross(&(c - a)).try_normalize(0.0)
    }

    /// Total surface area (sum of the triangle areas), in the square of the position unit.
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.corners(t);
                0.5 * (b - a).cross(&(c - a)).norm()
            })
            .sum()
    }

    /// Signed enclosed volume (divergence theorem); positive for a closed mesh with outward normals.
    pub fn signed_volume(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.corners(t);
                a.coords.dot(&b.coords.cross(&c.coords)) / 6.0
            })
            .sum()
    }

    /// Area-weighted vertex normals (zero for vertices used by no triangle).
    pub fn vertex_normals(&self) -> Vec<Vector3<f64>> {
        let mut n = vec![Vector3::zeros(); self.vertices.len()];
        for t in 0..self.triangles.len() {
            let [a, b, c] = self.corners(t);
            let w = (b - a).cross(&(c - a));
            for &i in &self.triangles[t] {
                n[i as usize] += w;
            }
        }
        for v in &mut n {
            *v = v.try_normalize(0.0).unwrap_or_else(Vector3::zeros);
        }
        n
    }
}

/// A point cloud with optional per-point unit normals (as read from a PLY file).
///
/// ```
/// use surface_recon::PointCloud;
/// use surface_recon::nalgebra::Point3;
/// let cloud = PointCloud { points: vec![Point3::new(1.0, 2.0, 3.0)], normals: None };
/// assert_eq!(cloud.len(), 1);
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointCloud {
    /// Point positions.
    pub points: Vec<Point3<f64>>,
    /// Per-point normals, if the file had `nx ny nz`.
    pub normals: Option<Vec<Vector3<f64>>>,
}

impl PointCloud {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True if there are no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}
