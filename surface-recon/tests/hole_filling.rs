//! Hole filling (Liepa 2003 minimum-area triangulation): flat holes are restored exactly,
//! closed surfaces become closed manifolds again, rims and large loops stay open.

use std::collections::HashMap;

use surface_recon::nalgebra::{Point3, Vector3};
use surface_recon::{HoleFillParams, HoleFillWorkspace, IndexedMesh, diagnose, fill_holes, fill_holes_into};

/// An n × n grid of squares of side `dx` in the plane z = 0, each split along its (i, j)–(i+1, j+1)
/// diagonal into two counter-clockwise (+z-facing) triangles. Triangle 2(j n + i) is the lower
/// right one of square (i, j), 2(j n + i) + 1 the upper left one.
fn grid(n: usize, dx: f64) -> IndexedMesh {
    let v = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut mesh = IndexedMesh::new();
    for j in 0..=n {
        for i in 0..=n {
            mesh.vertices.push(Point3::new(i as f64 * dx, j as f64 * dx, 0.0));
        }
    }
    for j in 0..n {
        for i in 0..n {
            mesh.triangles.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
            mesh.triangles.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
        }
    }
    mesh
}

fn remove(mesh: &mut IndexedMesh, drop: &[usize]) {
    let keep: Vec<[u32; 3]> = mesh.triangles.iter().enumerate().filter(|(t, _)| !drop.contains(t)).map(|(_, t)| *t).collect();
    mesh.triangles = keep;
}

/// Icosahedron subdivided `levels` times, projected on the sphere of radius `r` about the origin.
fn icosphere(levels: usize, r: f64) -> IndexedMesh {
    let p = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<Vector3<f64>> = [
        [-1.0, p, 0.0],
        [1.0, p, 0.0],
        [-1.0, -p, 0.0],
        [1.0, -p, 0.0],
        [0.0, -1.0, p],
        [0.0, 1.0, p],
        [0.0, -1.0, -p],
        [0.0, 1.0, -p],
        [p, 0.0, -1.0],
        [p, 0.0, 1.0],
        [-p, 0.0, -1.0],
        [-p, 0.0, 1.0],
    ]
    .iter()
    .map(|c| Vector3::new(c[0], c[1], c[2]).normalize())
    .collect();
    let mut t: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut m = |a: u32, b: u32, v: &mut Vec<Vector3<f64>>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(((v[a as usize] + v[b as usize]) * 0.5).normalize());
                (v.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(4 * t.len());
        for &[a, b, c] in &t {
            let (ab, bc, ca) = (m(a, b, &mut v), m(b, c, &mut v), m(c, a, &mut v));
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        t = next;
    }
    IndexedMesh { vertices: v.iter().map(|d| Point3::from(d * r)).collect(), triangles: t }
}

#[test]
fn flat_holes_are_restored_exactly_and_the_rim_stays_open() {
    let (n, dx) = (20, 2e-5);
    let full = grid(n, dx);
    let mut mesh = full.clone();
    let sq = |i: usize, j: usize| 2 * (j * n + i);
    let mut drop = Vec::new();
    // (a) the six triangles around vertex (10, 14): a 6-edge hole;
    drop.extend_from_slice(&[sq(9, 13), sq(9, 13) + 1, sq(10, 13) + 1, sq(10, 14), sq(9, 14), sq(10, 14) + 1]);
    drop.retain(|&t| {
        let [a, b, c] = full.triangles[t];
        [a, b, c].contains(&((14 * (n + 1) + 10) as u32))
    });
    assert_eq!(drop.len(), 6, "the star of an interior grid vertex has six triangles");
    // (b) a 3 × 2 block of squares: a 10-edge hole;
    for j in 3..5 {
        for i in 3..6 {
            drop.extend_from_slice(&[sq(i, j), sq(i, j) + 1]);
        }
    }
    // (c) two triangles that touch at one vertex only, (15, 6): a pinched hole, two 3-edge loops.
    drop.extend_from_slice(&[sq(14, 5), sq(15, 6)]);
    remove(&mut mesh, &drop);
    let before = diagnose(&mesh);
    assert_eq!(before.boundary_edges, 4 * n + 6 + 10 + 6);
    let stats = fill_holes(&mut mesh, &HoleFillParams::default());
    assert_eq!((stats.loops, stats.rims, stats.filled, stats.too_large, stats.unfillable), (5, 1, 4, 0, 0), "{stats:?}");
    assert_eq!(stats.triangles_added, 4 + 8 + 1 + 1);
    let d = diagnose(&mesh);
    assert_eq!((d.boundary_edges, d.boundary_loops), (4 * n, 1), "only the outer rim is left: {d:?}");
    assert_eq!((d.non_manifold_edges, d.inconsistent_edges, d.non_manifold_vertices, d.degenerate_triangles), (0, 0, 0, 0));
    // A flat hole's minimum-area triangulation covers exactly the removed area (round-off only),
    // and every fill triangle faces +z like the grid.
    let rel = (mesh.area() - full.area()).abs() / full.area();
    assert!(rel < 1e-12, "area error {rel:e}");
    for t in full.triangles.len() - drop.len()..mesh.triangles.len() {
        let nz = mesh.triangle_normal(t).expect("fill triangles are not degenerate").z;
        assert!((nz - 1.0).abs() < 1e-12, "fill triangle {t} normal z {nz}");
    }
}

#[test]
fn holes_in_a_closed_sphere_close_it_again() {
    let r = 1e-4;
    let full = icosphere(3, r);
    assert!(diagnose(&full).is_closed_manifold());
    let mut mesh = full.clone();
    // Remove the stars of three vertices far apart (5- and 6-edge holes) and one single triangle.
    let stars = [0u32, 3, 200];
    let drop: Vec<usize> = (0..full.triangles.len()).filter(|&t| full.triangles[t].iter().any(|v| stars.contains(v)) || t == 700).collect();
    remove(&mut mesh, &drop);
    assert_eq!(diagnose(&mesh).boundary_loops, 4);
    // With the rim rule every component keeps its longest loop open …
    let mut kept = mesh.clone();
    let s = fill_holes(&mut kept, &HoleFillParams::default());
    assert_eq!((s.rims, s.filled), (1, 3));
    assert_eq!(diagnose(&kept).boundary_loops, 1);
    // … without it the sphere is closed again.
    let s = fill_holes(&mut mesh, &HoleFillParams { keep_rim: false, ..Default::default() });
    assert_eq!((s.filled, s.unfillable, s.too_large), (4, 0, 0), "{s:?}");
    let d = diagnose(&mesh);
    assert!(d.is_closed_manifold(), "{d:?}");
    assert_eq!((d.euler_characteristic, d.components), (2, 1));
    // Fill triangles face outward, and the volume lost is the three stars flattened into their
    // loops (the lone triangle's hole is refilled by the same triangle): a star of edge length
    // a ≈ 1.05 R / 8 = 0.13 R is a pyramid of base ≈ 2.6 a² and height ≈ a² / (2R), i.e.
    // ≈ 0.43 a⁴ / R ≈ 3e-5 of the sphere's volume, so three lose ≈ 1e-4 (bound: 2e-4).
    for t in full.triangles.len() - drop.len()..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(t);
        let centre = (a.coords + b.coords + c.coords) / 3.0;
        assert!(mesh.triangle_normal(t).unwrap().dot(&centre) > 0.0, "fill triangle {t} faces inward");
    }
    let rel = (mesh.signed_volume() - full.signed_volume()) / full.signed_volume();
    assert!(rel < 0.0 && rel > -2e-4, "volume change {rel:e}");
}

#[test]
fn loops_longer_than_the_limit_are_left_open() {
    let (n, dx) = (20, 1.0);
    let mut mesh = grid(n, dx);
    // A 6 × 6 block of squares: a 24-edge hole.
    let drop: Vec<usize> =
        (0..mesh.triangles.len()).filter(|&t| (7..13).contains(&((t / 2) % n)) && (7..13).contains(&((t / 2) / n))).collect();
    remove(&mut mesh, &drop);
    let open = mesh.clone();
    let s = fill_holes(&mut mesh, &HoleFillParams { max_loop_edges: 23, keep_rim: true });
    assert_eq!((s.too_large, s.filled, s.triangles_added), (1, 0, 0));
    assert_eq!(mesh, open, "nothing changes when no loop qualifies");
    // At the limit it is filled, with the workspace reused: same result as the one-shot call.
    let mut ws = HoleFillWorkspace::default();
    let mut again = open.clone();
    let p = HoleFillParams { max_loop_edges: 24, keep_rim: true };
    for _ in 0..2 {
        again = open.clone();
        let s = fill_holes_into(&again.vertices, &mut again.triangles, &p, &mut ws);
        assert_eq!((s.filled, s.triangles_added), (1, 22));
    }
    fill_holes(&mut mesh, &p);
    assert_eq!(mesh, again);
    assert!((mesh.area() - (n * n) as f64).abs() < 1e-9);
    // max_loop_edges below 3 switches the filling off.
    let mut off = open.clone();
    assert_eq!(fill_holes(&mut off, &HoleFillParams { max_loop_edges: 0, keep_rim: true }), Default::default());
}
