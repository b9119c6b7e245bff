//! A hand-written bounding volume hierarchy: binned SAH build (16 bins on
//! all three axes, Wald 2007), depth-first flattened nodes, ordered
//! near-child-first traversal, and the two-sided Möller–Trumbore (1997)
//! ray–triangle test in f64.

#![allow(clippy::needless_range_loop)] // fixed 3-component loops read clearer with an index

use nalgebra::{Point3, Vector3};

use crate::caster::{Hit, RayCaster};

const BINS: usize = 16;
const MAX_LEAF: usize = 4;
const STACK: usize = 64;
/// Deeper nodes become leaves, so the traversal stack (one entry per level) never overflows.
const MAX_DEPTH: usize = 60;

#[derive(Clone, Copy, Debug)]
struct Node {
    min: [f64; 3],
    max: [f64; 3],
    /// Interior: index of the right child (left is the next node). Leaf: first triangle.
    offset: u32,
    /// 0 for an interior node, else the number of triangles.
    count: u32,
}

#[derive(Clone, Copy, Debug)]
struct Tri {
    v0: [f64; 3],
    e1: [f64; 3],
    e2: [f64; 3],
    id: u32,
}

#[derive(Clone, Copy)]
struct Aabb {
    min: [f64; 3],
    max: [f64; 3],
}

impl Aabb {
    const EMPTY: Aabb = Aabb { min: [f64::INFINITY; 3], max: [f64::NEG_INFINITY; 3] };
    #[inline]
    fn grow_point(&mut self, p: &[f64; 3]) {
        for k in 0..3 {
            self.min[k] = self.min[k].min(p[k]);
            self.max[k] = self.max[k].max(p[k]);
        }
    }
    #[inline]
    fn grow(&mut self, b: &Aabb) {
        for k in 0..3 {
            self.min[k] = self.min[k].min(b.min[k]);
            self.max[k] = self.max[k].max(b.max[k]);
        }
    }
    #[inline]
    fn half_area(&self) -> f64 {
        let d = [self.max[0] - self.min[0], self.max[1] - self.min[1], self.max[2] - self.min[2]];
        if d[0] < 0.0 {
            return 0.0;
        }
        d[0] * d[1] + d[1] * d[2] + d[2] * d[0]
    }
}

/// A BVH over a triangle mesh (see the module docs).
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    tris: Vec<Tri>,
}

impl Bvh {
    /// Builds the hierarchy over the triangles listed in `active` (indices into
    /// `triangles`; degenerate triangles can be left out). Indices must be valid.
    ///
    /// ```
    /// use optics::caster::RayCaster;
    /// use optics::nalgebra::{Point3, Vector3};
    /// let v = [Point3::new(-1.0, -1.0, 0.0), Point3::new(1.0, -1.0, 0.0), Point3::new(0.0, 1.0, 0.0)];
    /// let bvh = optics::bvh::Bvh::build(&v, &[[0, 1, 2]], &[0]);
    /// let hit = bvh.closest_hit(&Point3::new(0.0, 0.0, 1.0), &-Vector3::z(), 10.0).unwrap();
    /// assert_eq!(hit.triangle, 0);
    /// assert!((hit.distance_m - 1.0).abs() < 1e-15);
    /// ```
    pub fn build(vertices: &[Point3<f64>], triangles: &[[u32; 3]], active: &[u32]) -> Bvh {
        let n = active.len();
        let mut boxes = Vec::with_capacity(n);
        let mut centroids = Vec::with_capacity(n);
        for &t in active {
            let [a, b, c] = triangles[t as usize].map(|i| vertices[i as usize]);
            let mut bb = Aabb::EMPTY;
            for p in [a, b, c] {
                bb.grow_point(&[p.x, p.y, p.z]);
            }
            boxes.push(bb);
            centroids.push([(a.x + b.x + c.x) / 3.0, (a.y + b.y + c.y) / 3.0, (a.z + b.z + c.z) / 3.0]);
        }
        let mut order: Vec<u32> = (0..n as u32).collect();
        let nodes = if n > 0 { build_subtree(&mut order, 0, &boxes, &centroids, 0) } else { Vec::new() };
        let tris = order
            .iter()
            .map(|&k| {
                let id = active[k as usize];
                let [a, b, c] = triangles[id as usize].map(|i| vertices[i as usize]);
                let e1 = b - a;
                let e2 = c - a;
                Tri { v0: [a.x, a.y, a.z], e1: [e1.x, e1.y, e1.z], e2: [e2.x, e2.y, e2.z], id }
            })
            .collect();
        Bvh { nodes, tris }
    }

    /// Number of nodes (for diagnostics).
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }
}

fn bounds_of(order: &[u32], boxes: &[Aabb]) -> Aabb {
    let mut b = Aabb::EMPTY;
    for &k in order {
        b.grow(&boxes[k as usize]);
    }
    b
}

/// Chooses the binned-SAH split of `order` (bounds `bb`) and partitions it;
/// returns the size of the left part, or `None` to make a leaf.
fn choose_split(order: &mut [u32], bb: &Aabb, boxes: &[Aabb], centroids: &[[f64; 3]], depth: usize) -> Option<usize> {
    let count = order.len();
    if count <= MAX_LEAF || depth >= MAX_DEPTH {
        return None;
    }
    let mut cb = Aabb::EMPTY;
    for &k in &order[..] {
        cb.grow_point(&centroids[k as usize]);
    }
    // Binned SAH over the three axes.
    let mut best = (f64::INFINITY, 0usize, 0usize); // cost, axis, split bin
    for axis in 0..3 {
        let lo = cb.min[axis];
        let extent = cb.max[axis] - lo;
        if extent <= 0.0 {
            continue;
        }
        let scale = BINS as f64 / extent;
        let mut bin_box = [Aabb::EMPTY; BINS];
        let mut bin_count = [0usize; BINS];
        for &k in &order[..] {
            let b = (((centroids[k as usize][axis] - lo) * scale) as usize).min(BINS - 1);
            bin_count[b] += 1;
            bin_box[b].grow(&boxes[k as usize]);
        }
        let mut right_area = [0.0; BINS];
        let mut right_count = [0usize; BINS];
        let mut acc = Aabb::EMPTY;
        let mut c = 0;
        for b in (1..BINS).rev() {
            acc.grow(&bin_box[b]);
            c += bin_count[b];
            right_area[b] = acc.half_area();
            right_count[b] = c;
        }
        let mut acc = Aabb::EMPTY;
        let mut c = 0;
        for b in 0..BINS - 1 {
            acc.grow(&bin_box[b]);
            c += bin_count[b];
            if c == 0 || right_count[b + 1] == 0 {
                continue;
            }
            let cost = acc.half_area() * c as f64 + right_area[b + 1] * right_count[b + 1] as f64;
            if cost < best.0 {
                best = (cost, axis, b + 1);
            }
        }
    }
    let leaf_cost = bb.half_area() * count as f64;
    let mid = if best.0.is_finite() {
        if best.0 >= leaf_cost && count <= 4 * MAX_LEAF {
            return None; // splitting does not pay: keep the leaf
        }
        let (axis, split) = (best.1, best.2);
        let lo = cb.min[axis];
        let scale = BINS as f64 / (cb.max[axis] - lo);
        let slice = &mut order[..];
        let mut i = 0;
        let mut j = slice.len();
        while i < j {
            let b = (((centroids[slice[i] as usize][axis] - lo) * scale) as usize).min(BINS - 1);
            if b < split {
                i += 1;
            } else {
                j -= 1;
                slice.swap(i, j);
            }
        }
        i
    } else {
        // All centroids coincide: split the list in half.
        count / 2
    };
    Some(mid)
}

/// Subtrees with more triangles than this are built in parallel (rayon::join);
/// the tree does not depend on the thread count.
const PARALLEL_BUILD: usize = 4096;

/// Builds the subtree over `order` (whose first triangle has index `base` in
/// the final order) into a fresh vector with subtree-local node indices.
fn build_subtree(order: &mut [u32], base: usize, boxes: &[Aabb], centroids: &[[f64; 3]], depth: usize) -> Vec<Node> {
    if order.len() <= PARALLEL_BUILD {
        let mut nodes = Vec::with_capacity(order.len());
        build_recursive(&mut nodes, order, base, boxes, centroids, depth);
        return nodes;
    }
    let bb = bounds_of(order, boxes);
    let me = Node { min: bb.min, max: bb.max, offset: base as u32, count: order.len() as u32 };
    let Some(mid) = choose_split(order, &bb, boxes, centroids, depth) else {
        return vec![me];
    };
    let (lo, hi) = order.split_at_mut(mid);
    let (left, right) =
        rayon::join(|| build_subtree(lo, base, boxes, centroids, depth + 1), || build_subtree(hi, base + mid, boxes, centroids, depth + 1));
    let mut nodes = Vec::with_capacity(1 + left.len() + right.len());
    nodes.push(Node { offset: (1 + left.len()) as u32, count: 0, ..me });
    let shift = |n: &Node, by: usize| if n.count == 0 { Node { offset: n.offset + by as u32, ..*n } } else { *n };
    nodes.extend(left.iter().map(|n| shift(n, 1)));
    nodes.extend(right.iter().map(|n| shift(n, 1 + left.len())));
    nodes
}

/// Sequential build of the subtree over `order` (first triangle index `base`),
/// appending to `nodes` (whose indices are local to the vector).
fn build_recursive(nodes: &mut Vec<Node>, order: &mut [u32], base: usize, boxes: &[Aabb], centroids: &[[f64; 3]], depth: usize) {
    let me = nodes.len();
    let bb = bounds_of(order, boxes);
    nodes.push(Node { min: bb.min, max: bb.max, offset: base as u32, count: order.len() as u32 });
    let Some(mid) = choose_split(order, &bb, boxes, centroids, depth) else {
        return;
    };
    nodes[me].count = 0;
    let (lo, hi) = order.split_at_mut(mid);
    build_recursive(nodes, lo, base, boxes, centroids, depth + 1);
    nodes[me].offset = nodes.len() as u32;
    build_recursive(nodes, hi, base + mid, boxes, centroids, depth + 1);
}

/// Entry distance of the ray into the node's box, or ∞ when it misses it or
/// enters beyond `t_max`. `inv` is finite (direction components are clamped
/// away from 0), so no 0 · ∞ = NaN arises and min/max are branch-free.
#[inline(always)]
fn slab(node: &Node, o: &[f64; 3], inv: &[f64; 3], t_max: f64) -> f64 {
    let ax = (node.min[0] - o[0]) * inv[0];
    let bx = (node.max[0] - o[0]) * inv[0];
    let ay = (node.min[1] - o[1]) * inv[1];
    let by = (node.max[1] - o[1]) * inv[1];
    let az = (node.min[2] - o[2]) * inv[2];
    let bz = (node.max[2] - o[2]) * inv[2];
    let t0 = fmax(fmax(fmin(ax, bx), fmin(ay, by)), fmax(fmin(az, bz), 0.0));
    let t1 = fmin(fmin(fmax(ax, bx), fmax(ay, by)), fmin(fmax(az, bz), t_max));
    if t0 <= t1 { t0 } else { f64::INFINITY }
}

/// min without NaN handling (compiles to one `minsd`).
#[inline(always)]
fn fmin(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}
/// max without NaN handling.
#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

#[inline(always)]
fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline(always)]
fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
#[inline(always)]
fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Two-sided Möller–Trumbore: distance t ∈ (0, t_max) or `None`.
#[inline(always)]
fn intersect(tri: &Tri, o: &[f64; 3], d: &[f64; 3], t_max: f64) -> Option<f64> {
    let p = cross(d, &tri.e2);
    let det = dot(&tri.e1, &p);
    if det == 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let tv = sub(o, &tri.v0);
    let u = dot(&tv, &p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = cross(&tv, &tri.e1);
    let v = dot(d, &q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = dot(&tri.e2, &q) * inv;
    (t > 0.0 && t < t_max).then_some(t)
}

impl RayCaster for Bvh {
    fn closest_hit(&self, origin: &Point3<f64>, dir: &Vector3<f64>, t_max: f64) -> Option<Hit> {
        if self.nodes.is_empty() {
            return None;
        }
        let o = [origin.x, origin.y, origin.z];
        let d = [dir.x, dir.y, dir.z];
        // Tiny components are clamped to ±1e-30 so that no 0 · ∞ = NaN can arise below.
        let safe = |x: f64| if x.abs() < 1e-30 { 1e-30f64.copysign(x) } else { x };
        let inv = [1.0 / safe(d[0]), 1.0 / safe(d[1]), 1.0 / safe(d[2])];
        let mut best_t = t_max;
        let mut best = u32::MAX;
        if slab(&self.nodes[0], &o, &inv, best_t).is_infinite() {
            return None;
        }
        let mut stack = [(0u32, 0.0f64); STACK];
        let mut sp = 0usize;
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if n.count > 0 {
                let first = n.offset as usize;
                for tri in &self.tris[first..first + n.count as usize] {
                    if let Some(t) = intersect(tri, &o, &d, best_t) {
                        best_t = t;
                        best = tri.id;
                    }
                }
            } else {
                let l = node + 1;
                let r = n.offset as usize;
                let tl = slab(&self.nodes[l], &o, &inv, best_t);
                let tr = slab(&self.nodes[r], &o, &inv, best_t);
                match (tl.is_finite(), tr.is_finite()) {
                    (true, true) => {
                        let (near, far, t_far) = if tl <= tr { (l, r, tr) } else { (r, l, tl) };
                        // sp < MAX_DEPTH < STACK: one entry per tree level at most.
                        stack[sp] = (far as u32, t_far);
                        sp += 1;
                        node = near;
                        continue;
                    }
                    (true, false) => {
                        node = l;
                        continue;
                    }
                    (false, true) => {
                        node = r;
                        continue;
                    }
                    (false, false) => {}
                }
            }
            // Pop the next node whose box is still closer than the best hit.
            loop {
                if sp == 0 {
                    return (best != u32::MAX).then_some(Hit { triangle: best, distance_m: best_t });
                }
                sp -= 1;
                let (cand, t_entry) = stack[sp];
                if t_entry < best_t {
                    node = cand as usize;
                    break;
                }
            }
        }
    }
}
