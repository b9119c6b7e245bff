//! Ball-pivoting validation: closed sphere, flat lattice, lattice cavity plate (also far from
//! the origin), determinism, bad input.

mod common;

use common::{CavityPlate, fibonacci_spacing, fibonacci_sphere, flat_lattice};
use surface_recon::nalgebra::{Point3, Vector3};
use surface_recon::{BallPivotError, BallPivotParams, BallPivotWorkspace, IndexedMesh, diagnose, reconstruct, reconstruct_into};

fn outward_fraction(mesh: &IndexedMesh, normals: &[Vector3<f64>]) -> f64 {
    let ok = (0..mesh.triangles.len())
        .filter(|&t| {
            let n = mesh.triangle_normal(t).unwrap_or_else(Vector3::zeros);
            let s: Vector3<f64> = mesh.triangles[t].iter().map(|&v| normals[v as usize]).sum();
            n.dot(&s) > 0.0
        })
        .count();
    ok as f64 / mesh.triangles.len() as f64
}

#[test]
fn fibonacci_sphere_10k_is_closed_outward_and_uses_every_point() {
    let n = 10_000;
    let r = 1.0;
    let c = Point3::new(0.3, -0.2, 0.1);
    let (pts, nrm) = fibonacci_sphere(n, r, c);
    let dx = fibonacci_spacing(n, r);
    let (mesh, stats) = reconstruct(&pts, &nrm, &BallPivotParams::from_spacing(dx)).unwrap();
    let d = diagnose(&mesh);
    println!("{stats:?}\n{d:?}");
    assert!(d.is_closed_manifold(), "{d:?}");
    assert_eq!(d.euler_characteristic, 2);
    assert_eq!(d.unused_points, 0);
    assert_eq!(d.components, 1);
    // Every triangle faces away from the centre.
    for t in 0..mesh.triangles.len() {
        let [a, b, cc] = mesh.corners(t);
        let centroid = Point3::from((a.coords + b.coords + cc.coords) / 3.0);
        assert!(mesh.triangle_normal(t).unwrap().dot(&(centroid - c)) > 0.0, "triangle {t} faces inward");
    }
    // Closed mesh with 2n − 4 triangles (Euler), area within 2 % of 4πr² (inscribed polyhedron: slightly less).
    assert_eq!(mesh.triangles.len(), 2 * n - 4);
    let area = 4.0 * std::f64::consts::PI * r * r;
    assert!((mesh.area() - area).abs() / area < 0.02, "area {} vs {area}", mesh.area());
    assert!((mesh.signed_volume() - area * r / 3.0).abs() / (area * r / 3.0) < 0.02);
}

fn check_flat(origin: Vector3<f64>) {
    let (nx, ny, dx) = (40, 30, 0.01);
    let (pts, nrm) = flat_lattice(nx, ny, dx, origin);
    let (mesh, stats) = reconstruct(&pts, &nrm, &BallPivotParams::from_spacing(dx)).unwrap();
    let d = diagnose(&mesh);
    println!("{stats:?}\n{d:?}");
    assert_eq!(d.triangles, 2 * (nx - 1) * (ny - 1), "{d:?}");
    assert_eq!((d.boundary_loops, d.non_manifold_edges, d.non_manifold_vertices, d.inconsistent_edges), (1, 0, 0, 0), "{d:?}");
    assert_eq!(d.boundary_edges, 2 * (nx - 1) + 2 * (ny - 1));
    assert_eq!((d.unused_points, d.euler_characteristic), (0, 1));
    assert!(outward_fraction(&mesh, &nrm) == 1.0);
    let area = ((nx - 1) * (ny - 1)) as f64 * dx * dx;
    assert!((mesh.area() - area).abs() < 1e-9 * area);
}

#[test]
fn flat_square_lattice_is_one_sheet() {
    check_flat(Vector3::zeros());
}

#[test]
fn flat_square_lattice_far_from_origin() {
    check_flat(Vector3::new(1000.0, -1000.0, 1000.0));
}

fn small_plate(open: bool) -> CavityPlate {
    // 40 × 32 × 30 cells, cavity radius 6 dx, depth 22 dx.
    CavityPlate { n: [40, 32, 30], dx: 1.0, radius: 6.0, depth: 22.0, open }
}

fn check_plate(plate: CavityPlate, offset: Vector3<f64>, scale: f64) -> (IndexedMesh, surface_recon::MeshDiagnostics) {
    let (pts, nrm) = plate.surface();
    let pts: Vec<Point3<f64>> = pts.iter().map(|p| Point3::from(p.coords * scale) + offset).collect();
    let (mesh, stats) = reconstruct(&pts, &nrm, &BallPivotParams::from_spacing(plate.dx * scale)).unwrap();
    let d = diagnose(&mesh);
    println!("{} points: {stats:?}\n{d:?}", pts.len());
    assert_eq!(d.non_manifold_edges, 0, "{d:?}");
    assert_eq!(d.non_manifold_vertices, 0, "{d:?}");
    assert_eq!(d.inconsistent_edges, 0, "{d:?}");
    assert_eq!(d.boundary_loops, if plate.open { 1 } else { 0 }, "{d:?}");
    assert_eq!(d.unused_points, 0, "{d:?}");
    assert_eq!(d.components, 1);
    assert_eq!(outward_fraction(&mesh, &nrm), 1.0);
    (mesh, d)
}

#[test]
fn lattice_cavity_plate_open_has_only_the_outer_rim() {
    let (_, d) = check_plate(small_plate(true), Vector3::zeros(), 1e-5);
    assert_eq!(d.euler_characteristic, 1);
}

#[test]
fn lattice_cavity_plate_translated_by_1000_units() {
    let plate = small_plate(true);
    let a = check_plate(plate, Vector3::zeros(), 1.0).0;
    let b = check_plate(plate, Vector3::new(1000.0, 1000.0, -1000.0), 1.0).0;
    assert_eq!(a.triangles, b.triangles, "same triangles far from the origin");
}

#[test]
fn lattice_cavity_plate_closed() {
    let (_, d) = check_plate(small_plate(false), Vector3::zeros(), 1.0);
    assert_eq!(d.euler_characteristic, 2);
}

#[test]
fn workspace_reuse_gives_identical_output() {
    let (pts, nrm) = small_plate(true).surface();
    let params = BallPivotParams::from_spacing(1.0);
    let mut ws = BallPivotWorkspace::new();
    let s1 = reconstruct_into(&pts, &nrm, &params, &mut ws).unwrap();
    let t1 = ws.triangles().to_vec();
    // A different cloud in between must not leak state.
    let (sp, sn) = fibonacci_sphere(500, 1.0, Point3::origin());
    reconstruct_into(&sp, &sn, &BallPivotParams::from_spacing(fibonacci_spacing(500, 1.0)), &mut ws).unwrap();
    let s2 = reconstruct_into(&pts, &nrm, &params, &mut ws).unwrap();
    assert_eq!(s1, s2);
    assert_eq!(t1, ws.triangles());
}

#[test]
fn duplicate_points_are_dropped() {
    let (mut pts, mut nrm) = flat_lattice(10, 10, 1.0, Vector3::zeros());
    pts.push(pts[37]);
    nrm.push(nrm[37]);
    pts.push(pts[5] + Vector3::new(1e-9, 0.0, 0.0));
    nrm.push(nrm[5]);
    let (mesh, stats) = reconstruct(&pts, &nrm, &BallPivotParams::from_spacing(1.0)).unwrap();
    let d = diagnose(&mesh);
    assert_eq!(stats.duplicate_points, 2);
    assert_eq!(d.triangles, 2 * 81);
    assert_eq!((d.non_manifold_edges, d.non_manifold_vertices, d.boundary_loops), (0, 0, 1));
    assert_eq!(d.unused_points, 2, "only the two duplicates are unused");
}

#[test]
fn bad_input_is_rejected_with_specific_errors() {
    let (pts, nrm) = flat_lattice(3, 3, 1.0, Vector3::zeros());
    let p = BallPivotParams::from_spacing(1.0);
    assert_eq!(reconstruct(&[], &[], &p).unwrap_err(), BallPivotError::EmptyCloud);
    assert!(matches!(reconstruct(&pts, &nrm[..4], &p), Err(BallPivotError::LengthMismatch { points: 9, normals: 4 })));
    let mut bad = pts.clone();
    bad[4].y = f64::NAN;
    assert!(matches!(reconstruct(&bad, &nrm, &p), Err(BallPivotError::NonFinitePoint { index: 4, .. })));
    let mut badn = nrm.clone();
    badn[7] = Vector3::zeros();
    let e = reconstruct(&pts, &badn, &p).unwrap_err();
    assert!(matches!(e, BallPivotError::BadNormal { index: 7, .. }) && e.to_string().contains("normal 7"));
    assert_eq!(reconstruct(&pts, &nrm, &BallPivotParams::with_radii(vec![])).unwrap_err(), BallPivotError::NoRadii);
    assert!(matches!(
        reconstruct(&pts, &nrm, &BallPivotParams::with_radii(vec![1.0, -2.0])),
        Err(BallPivotError::NonPositiveRadius { index: 1, .. })
    ));
    assert!(matches!(
        reconstruct(&pts, &nrm, &BallPivotParams::with_radii(vec![0.0])),
        Err(BallPivotError::NonPositiveRadius { index: 0, .. })
    ));
    let e = reconstruct(&pts, &nrm, &BallPivotParams::with_radii(vec![1.0, 3.0, 2.0])).unwrap_err();
    assert!(matches!(e, BallPivotError::UnsortedRadii { index: 2, .. }) && e.to_string().contains("increasing"), "{e}");
}

/// The full-size cloud of the issue: 2 × 1.6 mm plate, dx = 0.005 mm, 1 mm deep paraboloid of
/// radius 0.25 mm (≈ 160k surface particles).
pub fn full_plate() -> CavityPlate {
    CavityPlate { n: [400, 320, 210], dx: 0.005e-3, radius: 0.25e-3, depth: 1.0e-3, open: true }
}

#[test]
#[ignore = "full size (≈160k points), run with --ignored in release"]
fn full_size_lattice_cavity_plate() {
    let plate = full_plate();
    let (_, d) = check_plate(plate, Vector3::zeros(), 1.0);
    assert_eq!(d.euler_characteristic, 1);
}

#[test]
#[ignore = "parameter sweep over cavity shapes, run with --ignored"]
fn cavity_shape_sweep() {
    for (r, depth) in [(3.0, 5.0), (8.0, 4.0), (10.0, 10.0), (12.5, 20.0), (5.5, 25.0), (15.0, 3.0), (9.7, 13.3)] {
        for open in [true, false] {
            let plate = CavityPlate { n: [44, 40, 30], dx: 1.0, radius: r, depth, open };
            println!("R = {r}, depth = {depth}, open = {open}");
            let (_, d) = check_plate(plate, Vector3::zeros(), 1.0);
            assert_eq!(d.euler_characteristic, if open { 1 } else { 2 });
        }
    }
}

/// The raw lattice staircase (not the mesher) adds area: measured +0.6 % on the small plate and
/// +2.4 % at full size. Checked to stay a small excess (0 to 3 %) of the smooth analytic area.
#[test]
#[ignore = "full size, run with --ignored in release"]
fn lattice_area_excess_is_the_staircase() {
    for plate in [small_plate(true), full_plate()] {
        let (pts, nrm) = plate.surface();
        let (mesh, _) = reconstruct(&pts, &nrm, &BallPivotParams::from_spacing(plate.dx)).unwrap();
        let ratio = mesh.area() / plate.open_area();
        println!("mesh area {:.6e}, analytic {:.6e}, ratio {ratio:.4}", mesh.area(), plate.open_area());
        assert!((1.0..1.03).contains(&ratio), "staircase area ratio {ratio}");
    }
}

fn projected_plate_area(plate: CavityPlate) -> (f64, f64) {
    let (pts, _) = plate.surface();
    let (proj, nrm): (Vec<_>, Vec<_>) = pts.iter().map(|p| plate.project(p)).unzip();
    let (mesh, stats) = reconstruct(&proj, &nrm, &BallPivotParams::from_spacing(plate.dx)).unwrap();
    let d = diagnose(&mesh);
    println!("{stats:?}\n{d:?}");
    assert_eq!((d.non_manifold_edges, d.non_manifold_vertices, d.inconsistent_edges, d.boundary_loops), (0, 0, 0, 1), "{d:?}");
    (mesh.area(), plate.open_area_inner())
}

/// Lattice surface particles moved onto the smooth surface (top plane and paraboloid): the
/// mesh area must match the analytic area within 2 %. (On the raw lattice the staircase adds
/// about 2.4 % on the full-size plate — see `lattice_area_excess_is_the_staircase`.)
#[test]
fn cavity_area_within_two_percent() {
    let (area, analytic) = projected_plate_area(small_plate(true));
    println!("area {area} analytic {analytic}");
    assert!((area - analytic).abs() / analytic < 0.02, "area {area} vs {analytic}");
}

#[test]
#[ignore = "full size, run with --ignored in release"]
fn cavity_area_within_two_percent_full_size() {
    let (area, analytic) = projected_plate_area(full_plate());
    println!("area {area} analytic {analytic}");
    assert!((area - analytic).abs() / analytic < 0.02, "area {area} vs {analytic}");
}

/// Deterministic pseudo-random numbers in [−1, 1).
fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// Jittered positions (±5 % of dx) and normals tilted by up to ~25°: still one clean sheet.
#[test]
fn jittered_plate_with_noisy_normals() {
    let plate = small_plate(true);
    let (pts, nrm) = plate.surface();
    let mut r = lcg(7);
    let pts: Vec<Point3<f64>> = pts.iter().map(|p| p + Vector3::new(r(), r(), r()) * 0.05 * plate.dx).collect();
    let nrm: Vec<Vector3<f64>> = nrm.iter().map(|n| (n + Vector3::new(r(), r(), r()) * 0.25).normalize()).collect();
    let (mesh, stats) = reconstruct(&pts, &nrm, &BallPivotParams::from_spacing(plate.dx)).unwrap();
    let d = diagnose(&mesh);
    println!("{stats:?}\n{d:?}");
    assert_eq!((d.non_manifold_edges, d.non_manifold_vertices, d.inconsistent_edges, d.boundary_loops), (0, 0, 0, 1), "{d:?}");
    assert_eq!((d.unused_points, d.components, d.euler_characteristic), (0, 1, 1));
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(f)
}

/// Slab mode: clean topology like the sequential mode, and bit-identical output on 1 and 2 threads.
#[test]
fn slab_mode_is_clean_and_thread_count_independent() {
    let plate = CavityPlate { n: [80, 32, 30], dx: 1.0, radius: 6.0, depth: 22.0, open: true };
    let (pp, pn) = plate.surface();
    let (sp, sn) = fibonacci_sphere(10_000, 1.0, Point3::origin());
    let sphere_dx = fibonacci_spacing(10_000, 1.0);
    for (name, pts, nrm, dx, closed) in [("plate", &pp, &pn, 1.0, false), ("sphere", &sp, &sn, sphere_dx, true)] {
        for slabs in [2, 3] {
            let params = BallPivotParams { slabs, ..BallPivotParams::from_spacing(dx) };
            let (m1, s1) = in_pool(1, || reconstruct(pts, nrm, &params).unwrap());
            let (m2, s2) = in_pool(2, || reconstruct(pts, nrm, &params).unwrap());
            assert_eq!(m1.triangles, m2.triangles, "{name}, {slabs} slabs: thread count changed the mesh");
            assert_eq!(s1, s2);
            let d = diagnose(&m1);
            println!("{name} {slabs} slabs: {s1:?}\n{d:?}");
            assert_eq!((d.non_manifold_edges, d.non_manifold_vertices, d.inconsistent_edges, d.unused_points), (0, 0, 0, 0), "{d:?}");
            assert_eq!(d.boundary_loops, if closed { 0 } else { 1 }, "{d:?}");
            assert_eq!(d.euler_characteristic, if closed { 2 } else { 1 });
            assert_eq!(outward_fraction(&m1, nrm), 1.0);
        }
    }
}

#[test]
#[ignore = "full size (≈160k points) in slab mode, run with --ignored in release"]
fn full_size_lattice_cavity_plate_slabs() {
    let plate = full_plate();
    let (pts, nrm) = plate.surface();
    for slabs in [2, 4] {
        let params = BallPivotParams { slabs, ..BallPivotParams::from_spacing(plate.dx) };
        let (m1, _) = in_pool(1, || reconstruct(&pts, &nrm, &params).unwrap());
        let (m2, s2) = in_pool(2, || reconstruct(&pts, &nrm, &params).unwrap());
        assert_eq!(m1.triangles, m2.triangles);
        let d = diagnose(&m2);
        println!("{slabs} slabs: {s2:?}\n{d:?}");
        assert_eq!((d.non_manifold_edges, d.non_manifold_vertices, d.inconsistent_edges, d.unused_points), (0, 0, 0, 0), "{d:?}");
        assert_eq!((d.boundary_loops, d.euler_characteristic), (1, 1), "{d:?}");
    }
}
