//! `weld-app mesh`: ball-pivoting reconstruction of a PLY point cloud, optionally after
//! free-surface detection, with topology diagnostics and wall time.
//!
//! ```text
//! weld-app mesh --points cloud.ply [--radii R1,R2,... | --radii-dx 1.0,1.5,3.0 [--dx SPACING]]
//!               --out mesh.ply [--json stats.json] [--detect [--detector marrone2010|divergence]]
//! ```
//! Radii and `--dx` are in the cloud's own length unit. Without `--dx` the spacing is the
//! median nearest-neighbour distance of the cloud (printed). The output format follows the
//! extension of `--out`: `.ply` (binary, with the point normals), `.stl` (binary), `.obj`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, ValueEnum};
use serde::Serialize;
use surface_recon::detection::{DivergenceOfPosition, Marrone2010, SurfaceDetector, detect_surface};
use surface_recon::io::{PlyFormat, read_ply_points, write_ply};
use surface_recon::{
    BallPivotParams, HoleFillParams, HoleFillStats, IndexedMesh, MeshDiagnostics, diagnose, estimate_spacing, fill_holes, reconstruct,
};

use crate::error::AppError;

/// Which free-surface criterion `--detect` uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DetectorKind {
    /// Marrone et al. 2010: eigenvalue of the renormalisation matrix + umbrella test.
    Marrone2010,
    /// Divergence of position (< 2.4) trimmed to one layer by the umbrella test.
    Divergence,
}

/// `weld-app mesh` arguments.
#[derive(Debug, Clone, Args)]
pub struct MeshArgs {
    /// PLY point cloud (ASCII or binary, float32/float64) with normals nx ny nz (not needed with --detect).
    #[arg(long)]
    pub points: PathBuf,
    /// Ball radii in the cloud's length unit, strictly increasing, comma-separated.
    #[arg(long, value_delimiter = ',', conflicts_with = "radii_dx")]
    pub radii: Option<Vec<f64>>,
    /// Ball radii in units of the particle spacing (default 1.0,1.5,3.0).
    #[arg(long, value_delimiter = ',')]
    pub radii_dx: Option<Vec<f64>>,
    /// Particle spacing in the cloud's length unit (default: median nearest-neighbour distance).
    #[arg(long)]
    pub dx: Option<f64>,
    /// Output mesh (.ply, .stl or .obj).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the statistics as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Treat the cloud as all particles: detect the free surface (and its normals) first.
    #[arg(long)]
    pub detect: bool,
    /// Surface criterion for --detect.
    #[arg(long, value_enum, default_value_t = DetectorKind::Marrone2010, requires = "detect")]
    pub detector: DetectorKind,
    /// After pivoting, close the holes with at most N boundary edges by their minimum-area
    /// triangulation (Liepa 2003); each component's outer rim stays open. 0 (default): off.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub fill_holes: usize,
}

/// What `weld-app mesh` reports (printed, and written with `--json`).
#[derive(Debug, Clone, Serialize)]
pub struct MeshReport {
    /// The input file.
    pub input: String,
    /// The output mesh file.
    pub output: String,
    /// Particles read from the file.
    pub particles: usize,
    /// Points meshed (the detected surface particles with --detect, else all).
    pub points: usize,
    /// Spacing used for the radii and detection.
    pub spacing: f64,
    /// Whether the spacing was estimated (median nearest-neighbour distance).
    pub spacing_estimated: bool,
    /// Ball radii used.
    pub radii: Vec<f64>,
    /// Surface detector, if any.
    pub detector: Option<String>,
    /// Triangles.
    pub triangles: usize,
    /// Boundary edges.
    pub boundary_edges: usize,
    /// Boundary loops (holes plus outer rims).
    pub boundary_loops: usize,
    /// Non-manifold edges.
    pub non_manifold_edges: usize,
    /// Non-manifold vertices.
    pub non_manifold_vertices: usize,
    /// Edges whose two triangles disagree in orientation.
    pub inconsistent_edges: usize,
    /// Meshed points used by no triangle (duplicates included).
    pub unused_points: usize,
    /// Points dropped as duplicates.
    pub duplicate_points: usize,
    /// Euler characteristic V − E + F of the used vertices.
    pub euler_characteristic: i64,
    /// Edge-connected components.
    pub components: usize,
    /// Three-edge holes closed after the last radius.
    pub filled_holes: usize,
    /// Holes closed by `--fill-holes` (and the triangles that added).
    pub hole_fill: HoleFillStats,
    /// Wall time of surface detection (s).
    pub detect_seconds: f64,
    /// Wall time of ball pivoting (s).
    pub mesh_seconds: f64,
    /// Wall time of detection + meshing (s), file I/O excluded.
    pub seconds: f64,
}

fn other(msg: String) -> AppError {
    AppError::Other(msg.into())
}

fn check_values(flag: &str, v: &[f64]) -> Result<(), AppError> {
    if v.is_empty() {
        return Err(AppError::Usage(format!("{flag}: give at least one value")));
    }
    if let Some(x) = v.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
        return Err(AppError::Usage(format!("{flag}: {x} is not a positive radius")));
    }
    if let Some(w) = v.windows(2).find(|w| w[1] <= w[0]) {
        return Err(AppError::Usage(format!("{flag}: radii must be strictly increasing ({} then {})", w[0], w[1])));
    }
    Ok(())
}

/// Reads, (detects,) meshes and writes; returns the report. The library entry point of the command.
pub fn mesh(args: &MeshArgs) -> Result<MeshReport, AppError> {
    let input = args.points.display().to_string();
    if let Some(dx) = args.dx
        && !(dx.is_finite() && dx > 0.0)
    {
        return Err(AppError::Usage(format!("--dx: {dx} is not a positive spacing")));
    }
    if let Some(r) = &args.radii {
        check_values("--radii", r)?;
    }
    if let Some(r) = &args.radii_dx {
        check_values("--radii-dx", r)?;
    }
    let ext = args.out.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    if !matches!(ext.as_str(), "ply" | "stl" | "obj") {
        return Err(AppError::Usage(format!("--out {}: the mesh file must end in .ply, .stl or .obj", args.out.display())));
    }
    let cloud = read_ply_points(&args.points).map_err(|e| AppError::Other(Box::new(e)))?;
    if cloud.is_empty() {
        return Err(other(format!("{input}: the point cloud is empty")));
    }
    let (spacing, spacing_estimated) = match args.dx {
        Some(dx) => (dx, false),
        None => match estimate_spacing(&cloud.points) {
            Some(dx) => (dx, true),
            None => return Err(other(format!("{input}: cannot estimate the spacing (fewer than two distinct points); pass --dx"))),
        },
    };
    let radii = match (&args.radii, &args.radii_dx) {
        (Some(r), _) => r.clone(),
        (None, Some(rdx)) => rdx.iter().map(|r| r * spacing).collect(),
        (None, None) => BallPivotParams::from_spacing(spacing).radii,
    };
    let t0 = Instant::now();
    let (points, normals, detector) = if args.detect {
        let det: Box<dyn SurfaceDetector> = match args.detector {
            DetectorKind::Marrone2010 => Box::new(Marrone2010::new(spacing)),
            DetectorKind::Divergence => Box::new(DivergenceOfPosition::new(spacing)),
        };
        let s = detect_surface(&cloud.points, det.as_ref()).map_err(|e| other(format!("{input}: surface detection: {e}")))?;
        let (p, n) = s.extract(&cloud.points);
        if p.is_empty() {
            return Err(other(format!("{input}: surface detection found no surface particles (is --dx right? spacing {spacing})")));
        }
        (p, n, Some(det.name().to_string()))
    } else {
        let Some(n) = cloud.normals.clone() else {
            return Err(other(format!(
                "{input}: the cloud has no normals (nx ny nz); pass --detect to detect the surface and its normals"
            )));
        };
        (cloud.points.clone(), n, None)
    };
    let detect_seconds = if args.detect { t0.elapsed().as_secs_f64() } else { 0.0 };
    let params = BallPivotParams { radii: radii.clone(), ..BallPivotParams::default() };
    let t1 = Instant::now();
    let (mut mesh, stats) = reconstruct(&points, &normals, &params).map_err(|e| other(format!("{input}: {e}")))?;
    let hole_fill = fill_holes(&mut mesh, &HoleFillParams { max_loop_edges: args.fill_holes, keep_rim: true });
    let mesh_seconds = t1.elapsed().as_secs_f64();
    let d: MeshDiagnostics = diagnose(&mesh);
    write_mesh(&args.out, &mesh, &normals)?;
    let report = MeshReport {
        input,
        output: args.out.display().to_string(),
        particles: cloud.len(),
        points: points.len(),
        spacing,
        spacing_estimated,
        radii,
        detector,
        triangles: d.triangles,
        boundary_edges: d.boundary_edges,
        boundary_loops: d.boundary_loops,
        non_manifold_edges: d.non_manifold_edges,
        non_manifold_vertices: d.non_manifold_vertices,
        inconsistent_edges: d.inconsistent_edges,
        unused_points: d.unused_points,
        duplicate_points: stats.duplicate_points,
        euler_characteristic: d.euler_characteristic,
        components: d.components,
        filled_holes: stats.filled_holes,
        hole_fill,
        detect_seconds,
        mesh_seconds,
        seconds: detect_seconds + mesh_seconds,
    };
    if let Some(j) = &args.json {
        let text = serde_json::to_string_pretty(&report).map_err(|e| AppError::Other(Box::new(e)))? + "\n";
        crate::output::write_atomic(j, |w| w.write_all(text.as_bytes())).map_err(|e| AppError::io(j, e))?;
    }
    Ok(report)
}

fn write_mesh(path: &Path, mesh: &IndexedMesh, normals: &[surface_recon::nalgebra::Vector3<f64>]) -> Result<(), AppError> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let r = match ext.as_str() {
        "ply" => write_ply(path, mesh, Some(normals), PlyFormat::BinaryLittleEndian),
        _ => surface_recon::io::write_mesh(path, mesh),
    };
    r.map_err(|e| AppError::Other(Box::new(e)))
}

/// Human-readable report.
pub fn format_report(r: &MeshReport) -> String {
    let mut s = String::new();
    s += &format!("points file      {} ({} particles)\n", r.input, r.particles);
    if let Some(d) = &r.detector {
        s += &format!("surface          {} surface particles ({d})\n", r.points);
    }
    s += &format!(
        "spacing          {:.6e}{}\n",
        r.spacing,
        if r.spacing_estimated { " (estimated: median nearest-neighbour distance)" } else { "" }
    );
    s += &format!("radii            {}\n", r.radii.iter().map(|x| format!("{x:.6e}")).collect::<Vec<_>>().join(", "));
    s += &format!("triangles        {}\n", r.triangles);
    if r.hole_fill.loops > 0 {
        let h = &r.hole_fill;
        s += &format!(
            "holes filled     {} ({} triangles; left open: {} rim(s), {} too large, {} unfillable)\n",
            h.filled, h.triangles_added, h.rims, h.too_large, h.unfillable
        );
    }
    s += &format!("boundary edges   {} in {} loop(s)\n", r.boundary_edges, r.boundary_loops);
    s += &format!("non-manifold     {} edges, {} vertices\n", r.non_manifold_edges, r.non_manifold_vertices);
    s += &format!("flipped edges    {}\n", r.inconsistent_edges);
    s += &format!("unused points    {} ({} duplicates)\n", r.unused_points, r.duplicate_points);
    s += &format!("Euler char.      {} ({} component(s))\n", r.euler_characteristic, r.components);
    s += &format!("wall time        {:.4} s (detection {:.4} s, meshing {:.4} s)\n", r.seconds, r.detect_seconds, r.mesh_seconds);
    s += &format!("wrote            {}\n", r.output);
    s
}

/// Runs `weld-app mesh`.
pub fn run(args: MeshArgs, out: &mut dyn Write) -> Result<(), AppError> {
    let report = mesh(&args)?;
    out.write_all(format_report(&report).as_bytes()).map_err(|e| AppError::io("<stdout>", e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use surface_recon::PointCloud;
    use surface_recon::io::write_ply_points;
    use surface_recon::nalgebra::{Point3, Vector3};

    fn dir() -> PathBuf {
        let d = std::env::temp_dir().join(format!("weld_app_mesh_{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn args(points: PathBuf, out: PathBuf) -> MeshArgs {
        MeshArgs {
            points,
            radii: None,
            radii_dx: None,
            dx: None,
            out,
            json: None,
            detect: false,
            detector: DetectorKind::Marrone2010,
            fill_holes: 0,
        }
    }

    /// Fibonacci sphere of 2000 points, radius 2 mm, written as float64 binary PLY with normals.
    fn sphere_cloud(path: &Path) {
        let n = 2000;
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let (mut pts, mut nrm) = (Vec::new(), Vec::new());
        for k in 0..n {
            let z = 1.0 - (2 * k + 1) as f64 / n as f64;
            let s = (1.0 - z * z).sqrt();
            let v = Vector3::new(s * (golden * k as f64).cos(), s * (golden * k as f64).sin(), z);
            pts.push(Point3::from(v * 2e-3));
            nrm.push(v);
        }
        write_ply_points(path, &PointCloud { points: pts, normals: Some(nrm) }, PlyFormat::BinaryLittleEndian).unwrap();
    }

    #[test]
    fn meshes_a_sphere_cloud_with_estimated_spacing_and_writes_json() {
        let d = dir();
        let (cloud, out, json) = (d.join("sphere.ply"), d.join("sphere_mesh.ply"), d.join("stats.json"));
        sphere_cloud(&cloud);
        let mut a = args(cloud, out.clone());
        a.json = Some(json.clone());
        let r = mesh(&a).unwrap();
        // Closed sphere: 2n − 4 triangles, χ = 2, nothing left over.
        assert_eq!((r.triangles, r.boundary_edges, r.boundary_loops, r.non_manifold_edges, r.non_manifold_vertices), (3996, 0, 0, 0, 0));
        assert_eq!((r.unused_points, r.euler_characteristic), (0, 2));
        // Estimated spacing = brute-force median nearest-neighbour distance (all 2000 points sampled; local coordinates round).
        let c = read_ply_points(&a.points).unwrap();
        let mut nn: Vec<f64> = (0..c.len())
            .map(|i| (0..c.len()).filter(|&j| j != i).map(|j| (c.points[i] - c.points[j]).norm()).fold(f64::INFINITY, f64::min))
            .collect();
        nn.sort_by(f64::total_cmp);
        assert!(r.spacing_estimated && (r.spacing / nn[nn.len() / 2] - 1.0).abs() < 1e-12, "{} vs {}", r.spacing, nn[nn.len() / 2]);
        let m = surface_recon::read_mesh(&out).unwrap();
        assert_eq!(m.triangles.len(), 3996);
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        for k in [
            "points",
            "triangles",
            "boundary_edges",
            "boundary_loops",
            "non_manifold_edges",
            "non_manifold_vertices",
            "unused_points",
            "seconds",
        ] {
            assert!(v.get(k).is_some(), "JSON lacks {k}");
        }
        assert_eq!(v["triangles"], 3996);
        assert!(format_report(&r).contains("Euler char.      2"));
    }

    #[test]
    fn detect_then_mesh_a_particle_block() {
        // 12 × 12 × 12 block at 0.1 mm: the outer layer meshes into one closed surface.
        let d = dir();
        let dx = 1e-4;
        let pts: Vec<Point3<f64>> =
            (0..1728).map(|i| Point3::new((i % 12) as f64, ((i / 12) % 12) as f64, (i / 144) as f64) * dx).collect();
        let cloud = d.join("block.ply");
        write_ply_points(&cloud, &PointCloud { points: pts, normals: None }, PlyFormat::Ascii).unwrap();
        let mut a = args(cloud, d.join("block.stl"));
        a.detect = true;
        a.radii_dx = Some(vec![1.0, 1.5]);
        let r = mesh(&a).unwrap();
        assert_eq!(r.points, 1728 - 1000, "outer layer of a 12³ block");
        assert_eq!((r.boundary_edges, r.non_manifold_edges, r.non_manifold_vertices, r.euler_characteristic), (0, 0, 0, 2));
        assert_eq!(r.unused_points, 0);
        assert!((r.radii[1] - 1.5 * r.spacing).abs() < 1e-15 && (r.spacing - dx).abs() < 1e-12);
    }

    #[test]
    fn errors_name_the_problem() {
        let d = dir();
        let cloud = d.join("nonormals.ply");
        write_ply_points(
            &cloud,
            &PointCloud { points: vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0)], normals: None },
            PlyFormat::Ascii,
        )
        .unwrap();
        let e = mesh(&args(cloud.clone(), d.join("x.ply"))).unwrap_err().to_string();
        assert!(e.contains("nonormals.ply") && e.contains("--detect"), "{e}");
        let e = mesh(&args(d.join("missing.ply"), d.join("x.ply"))).unwrap_err().to_string();
        assert!(e.contains("missing.ply"), "{e}");
        let mut a = args(cloud.clone(), d.join("x.ply"));
        a.radii = Some(vec![2.0, 1.0]);
        assert!(mesh(&a).unwrap_err().to_string().contains("--radii: radii must be strictly increasing"));
        let mut a = args(cloud.clone(), d.join("x.ply"));
        a.radii_dx = Some(vec![-1.0]);
        assert!(mesh(&a).unwrap_err().to_string().contains("--radii-dx"));
        let mut a = args(cloud.clone(), d.join("x.ply"));
        a.dx = Some(0.0);
        assert!(mesh(&a).unwrap_err().to_string().contains("--dx"));
        let e = mesh(&args(cloud.clone(), d.join("x.vtk"))).unwrap_err().to_string();
        assert!(e.contains(".ply, .stl or .obj"), "{e}");
        // A normal of zero length is named with its index.
        let zero = d.join("zero_normal.ply");
        let pts = vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0)];
        write_ply_points(
            &zero,
            &PointCloud { points: pts, normals: Some(vec![Vector3::z(), Vector3::zeros(), Vector3::z()]) },
            PlyFormat::Ascii,
        )
        .unwrap();
        let e = mesh(&args(zero, d.join("x.ply"))).unwrap_err().to_string();
        assert!(e.contains("zero_normal.ply") && e.contains("normal 1"), "{e}");
    }
}
