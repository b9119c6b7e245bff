//! Surface detection on lattice particle sets with analytic surfaces: a lattice-filled sphere
//! and the cavity plate. The analytic outer layer is the set of particles with an empty
//! 6-neighbour (depth 1); depth k + 1 particles are 6-neighbours of depth-k ones.

mod common;

use std::collections::HashMap;

use common::CavityPlate;
use surface_recon::detection::{DetectionError, DivergenceOfPosition, Marrone2010, SurfaceDetector, detect_surface};
use surface_recon::nalgebra::{Point3, Vector3};

/// Lattice depth of every particle (1 = outer layer) by breadth-first search from the outer layer.
type Key = (i64, i64, i64);

fn key(p: &Point3<f64>, dx: f64) -> Key {
    ((p.x / dx).floor() as i64, (p.y / dx).floor() as i64, (p.z / dx).floor() as i64)
}

fn depths(pts: &[Point3<f64>], outer: &[bool], dx: f64) -> (Vec<u32>, HashMap<Key, usize>) {
    let key = |p: &Point3<f64>| key(p, dx);
    let index: HashMap<_, usize> = pts.iter().enumerate().map(|(i, p)| (key(p), i)).collect();
    let mut depth = vec![u32::MAX; pts.len()];
    let mut frontier: Vec<usize> = (0..pts.len()).filter(|&i| outer[i]).collect();
    for &i in &frontier {
        depth[i] = 1;
    }
    let mut d = 1;
    while !frontier.is_empty() {
        d += 1;
        let mut next = Vec::new();
        for &i in &frontier {
            let (x, y, z) = key(&pts[i]);
            for (a, b, c) in [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)] {
                if let Some(&j) = index.get(&(x + a, y + b, z + c))
                    && depth[j] == u32::MAX
                {
                    depth[j] = d;
                    next.push(j);
                }
            }
        }
        frontier = next;
    }
    (depth, index)
}

const SIX: [Key; 6] = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)];

struct Report {
    outer: usize,
    detected: usize,
    outer_missed: usize,
    /// Missed outer particles none of whose 6-neighbours is detected.
    outer_missed_uncovered: usize,
    second_layer: usize,
    /// Detected second-layer particles without an empty lattice site within √2 dx.
    second_layer_buried: usize,
    deeper: usize,
    max_angle_deg: f64,
    p99_angle_deg: f64,
}

fn evaluate(
    det: &dyn SurfaceDetector,
    pts: &[Point3<f64>],
    outer: &[bool],
    dx: f64,
    normal: impl Fn(&Point3<f64>) -> Vector3<f64>,
    skip_normal: impl Fn(&Point3<f64>) -> bool,
) -> Report {
    let s = detect_surface(pts, det).unwrap();
    let (depth, index) = depths(pts, outer, dx);
    let at = |k: Key, d: Key| index.get(&(k.0 + d.0, k.1 + d.1, k.2 + d.2)).copied();
    let mut angles: Vec<f64> = Vec::new();
    let mut r = Report {
        outer: 0,
        detected: 0,
        outer_missed: 0,
        outer_missed_uncovered: 0,
        second_layer: 0,
        second_layer_buried: 0,
        deeper: 0,
        max_angle_deg: 0.0,
        p99_angle_deg: 0.0,
    };
    for i in 0..pts.len() {
        r.outer += outer[i] as usize;
        let k = key(&pts[i], dx);
        if outer[i] && !s.is_surface[i] {
            r.outer_missed += 1;
            if !SIX.iter().any(|&d| at(k, d).is_some_and(|j| s.is_surface[j])) {
                r.outer_missed_uncovered += 1;
            }
        }
        if s.is_surface[i] {
            r.detected += 1;
            match depth[i] {
                1 => {}
                2 => {
                    r.second_layer += 1;
                    let mut empty18 = false;
                    for a in -1i64..=1 {
                        for b in -1i64..=1 {
                            for c in -1i64..=1 {
                                if a * a + b * b + c * c <= 2 && at(k, (a, b, c)).is_none() {
                                    empty18 = true;
                                }
                            }
                        }
                    }
                    if !empty18 {
                        r.second_layer_buried += 1;
                    }
                }
                _ => r.deeper += 1,
            }
            if !skip_normal(&pts[i]) {
                let c = s.normals[i].dot(&normal(&pts[i])).clamp(-1.0, 1.0);
                angles.push(c.acos().to_degrees());
            }
        }
    }
    angles.sort_by(f64::total_cmp);
    r.max_angle_deg = angles.last().copied().unwrap_or(0.0);
    r.p99_angle_deg = angles.get(angles.len() * 99 / 100).copied().unwrap_or(0.0);
    println!(
        "{}: outer {} detected {} missed {} (uncovered {}) second {} (buried {}) deeper {} angle max {:.2}° p99 {:.2}°",
        det.name(),
        r.outer,
        r.detected,
        r.outer_missed,
        r.outer_missed_uncovered,
        r.second_layer,
        r.second_layer_buried,
        r.deeper,
        r.max_angle_deg,
        r.p99_angle_deg
    );
    r
}

fn lattice_sphere(radius_dx: f64, dx: f64) -> (Vec<Point3<f64>>, Vec<bool>, Point3<f64>) {
    let n = (radius_dx.ceil() as i64) + 1;
    let c = Point3::new(0.25, -0.5, 0.125) * dx;
    let inside = |i: i64, j: i64, k: i64| {
        let p = Point3::new(i as f64, j as f64, k as f64) * dx;
        (p - c).norm() < radius_dx * dx
    };
    let mut pts = Vec::new();
    let mut outer = Vec::new();
    for k in -n..=n {
        for j in -n..=n {
            for i in -n..=n {
                if inside(i, j, k) {
                    pts.push(Point3::new(i as f64, j as f64, k as f64) * dx);
                    outer.push(
                        [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
                            .iter()
                            .any(|&(a, b, cc)| !inside(i + a, j + b, k + cc)),
                    );
                }
            }
        }
    }
    (pts, outer, c)
}

/// "Equals the analytic outer layer within one layer": no detected particle beyond the second
/// layer, every detected second-layer particle has an empty lattice site within √2 dx (a
/// staircase edge, where the outer layer has √2 gaps), every missed outer particle has a
/// detected 6-neighbour; normals within 10° of the analytic ones.
fn check(r: &Report) {
    assert_eq!(r.deeper, 0, "detected particles deeper than one layer");
    assert_eq!(r.second_layer_buried, 0, "second-layer particles flagged away from any empty site");
    assert_eq!(r.outer_missed_uncovered, 0, "outer particles missed without a detected neighbour");
    assert!(r.max_angle_deg < 10.0, "normal error {}°", r.max_angle_deg);
}

#[test]
fn lattice_sphere_marrone_and_divergence() {
    let dx = 1e-5;
    let (pts, outer, c) = lattice_sphere(20.0, dx);
    for det in [&Marrone2010::new(dx) as &dyn SurfaceDetector, &DivergenceOfPosition::new(dx)] {
        let r = evaluate(det, &pts, &outer, dx, |p| (p - c).normalize(), |_| false);
        check(&r);
    }
}

#[test]
fn cavity_plate_marrone_and_divergence() {
    // Cavity radius 15 dx, depth 25 dx: radius of curvature at the bottom R²/(2 depth) = 4.5 dx (the
    // full-size capillary: 6.25 dx).
    let plate = CavityPlate { n: [48, 48, 34], dx: 1e-5, radius: 15e-5, depth: 25e-5, open: false };
    let (pts, outer) = plate.particles();
    // Normals are compared on the cavity and the top, away from the plate's box edges and the rim (where the
    // analytic normal jumps).
    // Creases (rim, plate edges) and the cavity bottom, where the analytic normal turns by more
    // than 10° within the normal kernel's support (2 × 2.5 dx), are excluded from the normal check.
    let (ax, ay) = (24e-5, 24e-5);
    let near_crease = |p: &Point3<f64>| {
        let r = ((p.x - ax).powi(2) + (p.y - ay).powi(2)).sqrt();
        let e = 5.0 * plate.dx;
        let (lx, ly) = (48e-5, 48e-5);
        let bottom = plate.top() - plate.depth;
        (r - plate.radius).abs() < e || p.x < e || p.y < e || p.z < e || p.x > lx - e || p.y > ly - e || (r < e && p.z < bottom + e)
    };
    for det in [&Marrone2010::new(plate.dx) as &dyn SurfaceDetector, &DivergenceOfPosition::new(plate.dx)] {
        let r = evaluate(det, &pts, &outer, plate.dx, |p| plate.analytic_normal(p), near_crease);
        check(&r);
    }
}

#[test]
fn detection_bad_input() {
    let dx = 1.0;
    assert_eq!(detect_surface(&[], &Marrone2010::new(dx)).unwrap_err(), DetectionError::EmptyCloud);
    let pts = vec![Point3::origin(), Point3::new(f64::NAN, 0.0, 0.0)];
    assert!(matches!(detect_surface(&pts, &Marrone2010::new(dx)), Err(DetectionError::NonFinitePosition { index: 1, .. })));
    assert!(matches!(detect_surface(&pts[..1], &Marrone2010::new(-1.0)), Err(DetectionError::InvalidParameter { name: "spacing", .. })));
    let mut d = DivergenceOfPosition::new(dx);
    d.threshold = f64::NAN;
    assert!(matches!(detect_surface(&pts[..1], &d), Err(DetectionError::InvalidParameter { name: "threshold", .. })));
    // A lone particle (λ = 0) has no defined normal: it is not reported as surface, and never gets a NaN normal.
    let s = detect_surface(&pts[..1], &Marrone2010::new(dx)).unwrap();
    assert!(!s.is_surface[0] && s.normals[0].iter().all(|x| x.is_finite()));
}

/// Detection feeds meshing: the detected layer of a lattice sphere meshes into one closed manifold.
#[test]
fn detected_lattice_sphere_meshes_closed() {
    let dx = 1e-5;
    let (pts, _, _) = lattice_sphere(20.0, dx);
    for det in [&Marrone2010::new(dx) as &dyn SurfaceDetector, &DivergenceOfPosition::new(dx)] {
        let s = detect_surface(&pts, det).unwrap();
        let (sp, sn) = s.extract(&pts);
        let (mesh, stats) = surface_recon::reconstruct(&sp, &sn, &surface_recon::BallPivotParams::from_spacing(dx)).unwrap();
        let d = surface_recon::diagnose(&mesh);
        println!("{}: {stats:?}\n{d:?}", det.name());
        assert!(d.is_closed_manifold(), "{d:?}");
        assert_eq!((d.euler_characteristic, d.components), (2, 1));
    }
}
