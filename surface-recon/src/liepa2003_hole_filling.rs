//! Filling the small holes ball pivoting leaves, by the minimum-area triangulation of each
//! hole's boundary loop (Liepa, "Filling holes in meshes", SGP 2003, Section 3, with the
//! triangle area as the weight).
//!
//! # Why
//! Ball pivoting on SPH surface particles leaves holes wherever the particles are disordered
//! (a hot, fast-moving capillary tip, a re-solidified rough seam): loops of 3 to a few tens of
//! boundary edges that no ball radius closes. A ray tracer sees straight through them. On the
//! medium aluminium weld (`cases/aluminium-medium.toml`) 3–35 % of the 1 kW beam left the
//! capillary meshes *below* the workpiece top through such holes — power that in the metal
//! would have hit the capillary wall — more than the 10–26 % the walls absorbed.
//!
//! # Model
//! For a boundary loop p₀ … p_{n−1} (walked against the direction its triangles traverse it,
//! so that the new triangles face the same way as the mesh), the fill is the triangulation of
//! the polygon that minimises the total area, by the dynamic programme
//!
//! W(i, k) = min_{i<m<k} W(i, m) + W(m, k) + |p_i p_m p_k|,  W(i, i+1) = 0,
//!
//! in O(n³) time. A diagonal p_i p_k that is already an edge of the mesh is not used (the mesh
//! stays manifold), and a boundary walk that comes back to a vertex (a pinched hole at a
//! non-manifold vertex) is split there into simple loops.
//! No vertex is added, so every vertex stays the particle it came from.
//!
//! Which loops: in every edge-connected component, the loop with the longest perimeter is that
//! component's outer rim and is never filled (the edge of the meshed region, the rim of a patch);
//! the other loops with at most [`HoleFillParams::max_loop_edges`] edges are filled.
//!
//! Entry points: [`fill_holes`] on an [`IndexedMesh`], [`fill_holes_into`] with a reusable
//! [`HoleFillWorkspace`] for per-step calls.
//!
//! ```
//! use surface_recon::{HoleFillParams, IndexedMesh, diagnose, fill_holes};
//! use surface_recon::nalgebra::Point3;
//! // An octahedron with one face removed: a three-edge hole.
//! let v = vec![
//!     Point3::new(1.0, 0.0, 0.0), Point3::new(-1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0),
//!     Point3::new(0.0, -1.0, 0.0), Point3::new(0.0, 0.0, 1.0), Point3::new(0.0, 0.0, -1.0),
//! ];
//! let t = vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
//! let mut mesh = IndexedMesh { vertices: v, triangles: t[..7].to_vec() };
//! // A closed surface has no rim: with one loop only, that loop is the rim, so nothing is filled …
//! assert_eq!(fill_holes(&mut mesh, &HoleFillParams::default()).filled, 0);
//! // … unless the rim rule is switched off.
//! let stats = fill_holes(&mut mesh, &HoleFillParams { keep_rim: false, ..Default::default() });
//! assert_eq!((stats.filled, stats.triangles_added), (1, 1));
//! assert!(diagnose(&mesh).is_closed_manifold());
//! ```

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use crate::IndexedMesh;
use crate::diagnostics::{find, union};

/// Which holes [`fill_holes`] closes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HoleFillParams {
    /// Largest hole filled, in boundary edges (0 fills nothing). The cost is O(n³) per loop.
    pub max_loop_edges: usize,
    /// Never fill the longest loop (by perimeter) of each connected component: its outer rim.
    pub keep_rim: bool,
}

impl Default for HoleFillParams {
    fn default() -> Self {
        Self { max_loop_edges: 48, keep_rim: true }
    }
}

/// What one [`fill_holes`] call did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct HoleFillStats {
    /// Boundary loops found.
    pub loops: usize,
    /// Loops left open as a component's outer rim.
    pub rims: usize,
    /// Loops closed.
    pub filled: usize,
    /// Loops with more than `max_loop_edges` edges (left open).
    pub too_large: usize,
    /// Loops that cannot be walked (inconsistently oriented neighbours) or have no triangulation
    /// without reusing a mesh edge or a zero-area triangle (left open).
    pub unfillable: usize,
    /// Loops the caller's veto kept open ([`fill_holes_where`]).
    pub vetoed: usize,
    /// Triangles added.
    pub triangles_added: usize,
}

/// Reusable buffers for [`fill_holes_into`] (no allocation once they have grown).
#[derive(Debug, Clone, Default)]
pub struct HoleFillWorkspace {
    edges: Vec<(u32, u32, u32)>,
    undirected: Vec<(u32, u32)>,
    reverse: Vec<(u32, u32, u32)>,
    used: Vec<bool>,
    parent: Vec<u32>,
    loop_start: Vec<usize>,
    loop_vertices: Vec<u32>,
    loop_info: Vec<(u32, f64)>,
    pos: Vec<u32>,
    walk: Vec<(u32, u32)>,
    rims: Vec<(u32, f64, usize)>,
    weight: Vec<f64>,
    split: Vec<u32>,
    stack: Vec<(usize, usize)>,
}

/// Fills the small holes of `mesh` in place (see the module docs).
pub fn fill_holes(mesh: &mut IndexedMesh, params: &HoleFillParams) -> HoleFillStats {
    let mut ws = HoleFillWorkspace::default();
    fill_holes_into(&mesh.vertices, &mut mesh.triangles, params, &mut ws)
}

fn area(a: &Point3<f64>, b: &Point3<f64>, c: &Point3<f64>) -> f64 {
    0.5 * (b - a).cross(&(c - a)).norm()
}

/// Fills the small holes of the mesh (`vertices`, `triangles`): appends the fill triangles to
/// `triangles`, facing the same way as their neighbours. Triangles with out-of-range or repeated
/// indices are ignored for the topology (and kept).
pub fn fill_holes_into(
    vertices: &[Point3<f64>],
    triangles: &mut Vec<[u32; 3]>,
    params: &HoleFillParams,
    ws: &mut HoleFillWorkspace,
) -> HoleFillStats {
    fill_holes_where(vertices, triangles, params, ws, |_| true)
}

/// [`fill_holes_into`] with a veto: a loop that qualifies is filled only if `may_fill(loop)`
/// returns true for its vertex indices (in loop order). Vetoed loops count as
/// [`HoleFillStats::vetoed`]. The weld uses it to keep a capillary's exit at the workpiece
/// bottom (full penetration) open.
///
/// ```
/// use surface_recon::{HoleFillParams, HoleFillWorkspace, fill_holes_where};
/// use surface_recon::nalgebra::Point3;
/// // A square ring of 8 triangles around a square hole, in z = 0.
/// let v: Vec<Point3<f64>> = [(0., 0.), (3., 0.), (3., 3.), (0., 3.), (1., 1.), (2., 1.), (2., 2.), (1., 2.)]
///     .iter().map(|&(x, y)| Point3::new(x, y, 0.0)).collect();
/// let ring = vec![[0, 1, 5], [0, 5, 4], [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]];
/// let mut ws = HoleFillWorkspace::default();
/// let mut t = ring.clone();
/// let s = fill_holes_where(&v, &mut t, &HoleFillParams::default(), &mut ws, |l| l.iter().all(|&i| v[i as usize].x > 0.5));
/// assert_eq!((s.filled, s.vetoed, t.len()), (1, 0, 10));
/// let mut t = ring.clone();
/// let s = fill_holes_where(&v, &mut t, &HoleFillParams::default(), &mut ws, |l| l.iter().all(|&i| v[i as usize].x > 1.5));
/// assert_eq!((s.filled, s.vetoed, t.len()), (0, 1, 8));
/// ```
pub fn fill_holes_where(
    vertices: &[Point3<f64>],
    triangles: &mut Vec<[u32; 3]>,
    params: &HoleFillParams,
    ws: &mut HoleFillWorkspace,
    may_fill: impl Fn(&[u32]) -> bool,
) -> HoleFillStats {
    let mut stats = HoleFillStats::default();
    if params.max_loop_edges < 3 {
        return stats;
    }
    let nv = vertices.len() as u32;
    let nt = triangles.len();
    // Directed edges (min, max, triangle) sorted by the undirected key; a key used once is a boundary edge.
    ws.edges.clear();
    for (t, tri) in triangles.iter().enumerate() {
        let [a, b, c] = *tri;
        if a >= nv || b >= nv || c >= nv || a == b || b == c || a == c {
            continue;
        }
        for (p, q) in [(a, b), (b, c), (c, a)] {
            ws.edges.push((p.min(q), p.max(q), t as u32));
        }
    }
    ws.edges.sort_unstable();
    ws.parent.clear();
    ws.parent.extend(0..nt as u32);
    ws.undirected.clear();
    ws.reverse.clear();
    let mut s = 0;
    while s < ws.edges.len() {
        let (lo, hi, t0) = ws.edges[s];
        let mut e = s + 1;
        while e < ws.edges.len() && ws.edges[e].0 == lo && ws.edges[e].1 == hi {
            union(&mut ws.parent, t0, ws.edges[e].2);
            e += 1;
        }
        ws.undirected.push((lo, hi));
        if e - s == 1 {
            // The triangle traverses the boundary edge a → b; the hole polygon walks b → a.
            let tri = triangles[t0 as usize];
            let (a, b) = (0..3).map(|k| (tri[k], tri[(k + 1) % 3])).find(|&(p, q)| p.min(q) == lo && p.max(q) == hi).unwrap_or((lo, hi));
            ws.reverse.push((b, a, t0));
        }
        s = e;
    }
    ws.reverse.sort_unstable();
    ws.used.clear();
    ws.used.resize(ws.reverse.len(), false);
    // Walk the loops. A walk that comes back to a vertex it has visited closes a simple loop
    // there (a pinched hole at a non-manifold vertex becomes two loops).
    ws.loop_start.clear();
    ws.loop_vertices.clear();
    ws.loop_info.clear();
    ws.pos.clear();
    ws.pos.resize(nv as usize, u32::MAX);
    let mut broken = 0;
    for start in 0..ws.reverse.len() {
        if ws.used[start] {
            continue;
        }
        ws.used[start] = true;
        ws.walk.clear();
        let (v0, mut cur, tri) = ws.reverse[start];
        ws.pos[v0 as usize] = 0;
        ws.walk.push((v0, tri));
        loop {
            let i = ws.pos[cur as usize];
            if i != u32::MAX {
                let i = i as usize;
                let first = ws.loop_vertices.len();
                let mut perimeter = 0.0;
                for (k, &(u, _)) in ws.walk[i..].iter().enumerate() {
                    ws.loop_vertices.push(u);
                    ws.pos[u as usize] = u32::MAX;
                    let next = ws.walk.get(i + k + 1).map_or(cur, |w| w.0);
                    perimeter += (vertices[next as usize] - vertices[u as usize]).norm();
                }
                let comp = find(&mut ws.parent, ws.walk[i].1);
                ws.loop_start.push(first);
                ws.loop_info.push((comp, perimeter));
                ws.walk.truncate(i);
                if i == 0 {
                    break;
                }
            }
            let from = ws.reverse.partition_point(|e| e.0 < cur);
            let next = (from..ws.reverse.len()).take_while(|&k| ws.reverse[k].0 == cur).find(|&k| !ws.used[k]);
            let Some(k) = next else {
                // Cannot be walked (inconsistently oriented neighbours): left open.
                broken += 1;
                for &(u, _) in &ws.walk {
                    ws.pos[u as usize] = u32::MAX;
                }
                break;
            };
            ws.used[k] = true;
            ws.pos[cur as usize] = ws.walk.len() as u32;
            ws.walk.push((cur, ws.reverse[k].2));
            cur = ws.reverse[k].1;
        }
    }
    ws.loop_start.push(ws.loop_vertices.len());
    stats.loops = ws.loop_info.len() + broken;
    stats.unfillable = broken;
    // The rim of each component: its longest loop.
    if params.keep_rim {
        ws.rims.clear();
        ws.rims.extend(ws.loop_info.iter().enumerate().map(|(l, &(c, p))| (c, p, l)));
        ws.rims.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)).then(a.2.cmp(&b.2)));
        let mut last = u32::MAX;
        for &(c, _, l) in &ws.rims {
            if c != last {
                ws.loop_info[l].1 = f64::NAN; // marks the rim
                last = c;
            }
        }
    }
    for l in 0..ws.loop_info.len() {
        let p = ws.loop_info[l].1;
        let (a, b) = (ws.loop_start[l], ws.loop_start[l + 1]);
        let n = b - a;
        if p.is_nan() {
            stats.rims += 1;
            continue;
        }
        if n > params.max_loop_edges {
            stats.too_large += 1;
            continue;
        }
        if n < 3 {
            stats.unfillable += 1;
            continue;
        }
        if !may_fill(&ws.loop_vertices[a..b]) {
            stats.vetoed += 1;
            continue;
        }
        if triangulate(vertices, a, n, ws, triangles) {
            stats.filled += 1;
            stats.triangles_added += n - 2;
        } else {
            stats.unfillable += 1;
        }
    }
    stats
}

/// Minimum-area triangulation of the loop `ws.loop_vertices[a..a + n]`; appends n − 2 triangles
/// and returns true, or appends nothing and returns false.
fn triangulate(vertices: &[Point3<f64>], a: usize, n: usize, ws: &mut HoleFillWorkspace, out: &mut Vec<[u32; 3]>) -> bool {
    let HoleFillWorkspace { undirected, loop_vertices, weight, split, stack, .. } = ws;
    let poly = &loop_vertices[a..a + n];
    let is_edge = |i: usize, k: usize| {
        let (p, q) = (poly[i], poly[k]);
        undirected.binary_search(&(p.min(q), p.max(q))).is_ok()
    };
    weight.clear();
    weight.resize(n * n, f64::INFINITY);
    split.clear();
    split.resize(n * n, u32::MAX);
    for i in 0..n - 1 {
        weight[i * n + i + 1] = 0.0;
    }
    for len in 2..n {
        for i in 0..n - len {
            let k = i + len;
            // The closing side (0, n − 1) is a polygon edge; every other (i, k) is a new diagonal.
            if !(i == 0 && k == n - 1) && is_edge(i, k) {
                continue;
            }
            let mut best = f64::INFINITY;
            let mut arg = u32::MAX;
            for m in i + 1..k {
                let w = weight[i * n + m] + weight[m * n + k];
                if !w.is_finite() {
                    continue;
                }
                let t = area(&vertices[poly[i] as usize], &vertices[poly[m] as usize], &vertices[poly[k] as usize]);
                if t > 0.0 && w + t < best {
                    best = w + t;
                    arg = m as u32;
                }
            }
            weight[i * n + k] = best;
            split[i * n + k] = arg;
        }
    }
    if !weight[n - 1].is_finite() {
        return false;
    }
    stack.clear();
    stack.push((0, n - 1));
    while let Some((i, k)) = stack.pop() {
        if k < i + 2 {
            continue;
        }
        let m = split[i * n + k] as usize;
        out.push([poly[i], poly[m], poly[k]]);
        stack.push((i, m));
        stack.push((m, k));
    }
    true
}
