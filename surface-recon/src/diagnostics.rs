//! Topological diagnostics of a triangle mesh: the numbers that decide whether a capillary
//! mesh can be ray traced (no holes, no non-manifold edges or vertices, consistent orientation).

use serde::Serialize;

use crate::IndexedMesh;

/// Counts describing a mesh's topology. An undirected edge used by one triangle is a boundary
/// edge; by more than two, non-manifold; by two in the same direction, an orientation conflict.
/// A vertex whose incident triangles form more than one edge-connected fan is non-manifold.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct MeshDiagnostics {
    /// Vertices (points) of the mesh.
    pub points: usize,
    /// Triangles.
    pub triangles: usize,
    /// Distinct undirected edges.
    pub edges: usize,
    /// Edges with exactly one triangle.
    pub boundary_edges: usize,
    /// Closed loops (connected components) formed by the boundary edges.
    pub boundary_loops: usize,
    /// Edges with more than two triangles.
    pub non_manifold_edges: usize,
    /// Two-triangle edges whose triangles traverse them in the same direction (flipped orientation).
    pub inconsistent_edges: usize,
    /// Vertices whose triangle fan is not edge-connected (e.g. two cones touching at a tip).
    pub non_manifold_vertices: usize,
    /// Vertices used by no triangle.
    pub unused_points: usize,
    /// Triangles with a repeated vertex index or zero area.
    pub degenerate_triangles: usize,
    /// Edge-connected components of triangles.
    pub components: usize,
    /// Euler characteristic V − E + F over the used vertices (2 for a closed sphere, 1 for a disc).
    pub euler_characteristic: i64,
}

impl MeshDiagnostics {
    /// True if there are no boundary, non-manifold or inconsistent edges and no non-manifold vertices.
    pub fn is_closed_manifold(&self) -> bool {
        self.boundary_edges == 0 && self.non_manifold_edges == 0 && self.inconsistent_edges == 0 && self.non_manifold_vertices == 0
    }
}

/// Union-find root of `x` with path halving (shared with the hole filling).
pub(crate) fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[parent[x as usize] as usize];
        parent[x as usize] = p;
        x = p;
    }
    x
}

/// Joins the sets of `a` and `b` under the smaller root; false if they were one already.
pub(crate) fn union(parent: &mut [u32], a: u32, b: u32) -> bool {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra == rb {
        return false;
    }
    let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
    parent[hi as usize] = lo;
    true
}

/// Computes the [`MeshDiagnostics`] of `mesh`. Triangles with out-of-range indices count as degenerate and are ignored.
///
/// ```
/// use surface_recon::{IndexedMesh, diagnose};
/// use surface_recon::nalgebra::Point3;
/// // A tetrahedron: closed, Euler characteristic 2.
/// let mesh = IndexedMesh {
///     vertices: vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0), Point3::new(0.0, 0.0, 1.0)],
///     triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
/// };
/// let d = diagnose(&mesh);
/// assert!(d.is_closed_manifold());
/// assert_eq!((d.euler_characteristic, d.boundary_loops, d.components), (2, 0, 1));
/// ```
pub fn diagnose(mesh: &IndexedMesh) -> MeshDiagnostics {
    let nv = mesh.vertices.len();
    let mut d = MeshDiagnostics { points: nv, triangles: mesh.triangles.len(), ..Default::default() };
    let mut valid: Vec<usize> = Vec::with_capacity(mesh.triangles.len());
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = *tri;
        let in_range = tri.iter().all(|&v| (v as usize) < nv);
        if !in_range || a == b || b == c || a == c {
            d.degenerate_triangles += 1;
            continue;
        }
        let [pa, pb, pc] = mesh.corners(t);
        if (pb - pa).cross(&(pc - pa)).norm_squared() == 0.0 {
            d.degenerate_triangles += 1;
        }
        valid.push(t);
    }
    // (min, max, forward?, triangle) for every edge; sorted, equal (min, max) runs are one edge.
    let mut half: Vec<(u32, u32, bool, u32)> = Vec::with_capacity(3 * valid.len());
    let mut used = vec![false; nv];
    for &t in &valid {
        let tri = mesh.triangles[t];
        for e in 0..3 {
            let (a, b) = (tri[e], tri[(e + 1) % 3]);
            used[a as usize] = true;
            half.push((a.min(b), a.max(b), a < b, t as u32));
        }
    }
    half.sort_unstable();
    let mut tri_parent: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
    let mut vert_parent: Vec<u32> = (0..nv as u32).collect();
    let mut boundary_vertices = Vec::new();
    let mut s = 0;
    while s < half.len() {
        let mut e = s + 1;
        while e < half.len() && half[e].0 == half[s].0 && half[e].1 == half[s].1 {
            e += 1;
        }
        d.edges += 1;
        match e - s {
            1 => {
                d.boundary_edges += 1;
                union(&mut vert_parent, half[s].0, half[s].1);
                boundary_vertices.push(half[s].0);
            }
            2 => {
                if half[s].2 == half[s + 1].2 {
                    d.inconsistent_edges += 1;
                }
            }
            _ => d.non_manifold_edges += 1,
        }
        for k in s + 1..e {
            union(&mut tri_parent, half[s].3, half[k].3);
        }
        s = e;
    }
    boundary_vertices.sort_unstable();
    boundary_vertices.dedup();
    let mut roots: Vec<u32> = boundary_vertices.iter().map(|&v| find(&mut vert_parent, v)).collect();
    roots.sort_unstable();
    roots.dedup();
    d.boundary_loops = roots.len();
    let mut comps: Vec<u32> = valid.iter().map(|&t| find(&mut tri_parent, t as u32)).collect();
    comps.sort_unstable();
    comps.dedup();
    d.components = comps.len();
    d.unused_points = used.iter().filter(|&&u| !u).count();
    let used_count = nv - d.unused_points;
    d.euler_characteristic = used_count as i64 - d.edges as i64 + valid.len() as i64;
    // Non-manifold vertices: per vertex, the link edges (b, c) of its triangles must form one connected fan.
    let mut link: Vec<(u32, u32, u32)> = Vec::with_capacity(3 * valid.len());
    for &t in &valid {
        let tri = mesh.triangles[t];
        for e in 0..3 {
            link.push((tri[e], tri[(e + 1) % 3], tri[(e + 2) % 3]));
        }
    }
    link.sort_unstable();
    let mut local: Vec<u32> = Vec::new();
    let mut parent: Vec<u32> = Vec::new();
    let mut s = 0;
    while s < link.len() {
        let mut e = s + 1;
        while e < link.len() && link[e].0 == link[s].0 {
            e += 1;
        }
        local.clear();
        for &(_, b, c) in &link[s..e] {
            local.push(b);
            local.push(c);
        }
        local.sort_unstable();
        local.dedup();
        parent.clear();
        parent.extend(0..local.len() as u32);
        let mut comps = local.len();
        for &(_, b, c) in &link[s..e] {
            let (ib, ic) = (local.binary_search(&b).unwrap_or(0) as u32, local.binary_search(&c).unwrap_or(0) as u32);
            if union(&mut parent, ib, ic) {
                comps -= 1;
            }
        }
        if comps > 1 {
            d.non_manifold_vertices += 1;
        }
        s = e;
    }
    d
}
