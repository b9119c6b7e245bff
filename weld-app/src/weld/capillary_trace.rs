//! One ray-tracing call of the co-simulation loop (paper Section 2.2):
//! surface particles → ball-pivoting capillary mesh → Monte-Carlo trace →
//! absorbed power per triangle → heat-source particles spread into the SPH
//! particles with the kernel. Every stage is timed.
//!
//! The trace itself ([`trace_mesh`]) is shared by the in-process path and by
//! `weld-app raytrace-server`, so both give bit-identical results for a seed.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration as StdDuration, Instant};

use nalgebra::{Point3, Vector3};
use optics::{LaserBeam, Orientation, Scene, SceneOptions, SurfaceOptics, TraceResult};
use serde::{Deserialize, Serialize};
use sph_core::kernel::{Dimension, Kernel};
use sph_core::particles::Particles;
use sph_core::solver::Solver;
use surface_recon::detection::DetectionWorkspace;
use surface_recon::{
    BallPivotParams, BallPivotWorkspace, DivergenceOfPosition, HoleFillParams, HoleFillStats, HoleFillWorkspace, Marrone2010,
    SurfaceDetector, SurfaceParticles, fill_holes_where,
};

use super::config::{CouplingSection, DetectorChoice, RayTracingSection};
use crate::coupling::heat_deposit::{DepositWorkspace, PowerSource, deposit_power};
use crate::coupling::laser_heat::LaserPower;
use crate::raytrace_tcp::client::RemoteTracer;
use crate::raytrace_tcp::{TraceReply, TraceRequest};

/// What the remote tracer needs besides the mesh (sent as JSON).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RemoteTraceConfig {
    /// The beam at the time of the call.
    pub beam: LaserBeam,
    /// Rays, reflection and scattering.
    pub raytracing: RayTracingSection,
    /// Solid and liquid optical response.
    pub optics: SurfaceOptics,
    /// Workpiece top z in m.
    pub top_z_m: f64,
}

/// Traces a mesh with per-triangle liquid flags. Shared by the in-process
/// tracer and the TCP server. `result` is reused between calls.
pub fn trace_mesh(
    vertices: &[Point3<f64>],
    triangles: &[[u32; 3]],
    liquid: &[u8],
    cfg: &RemoteTraceConfig,
    seed: u64,
    result: &mut TraceResult,
) -> Result<Scene, String> {
    let options = SceneOptions { top_z_m: cfg.top_z_m, orientation: Orientation::Repair, ..SceneOptions::default() };
    let mut scene = Scene::new(vertices.to_vec(), triangles.to_vec(), cfg.optics, options).map_err(|e| format!("capillary mesh: {e}"))?;
    let states: Vec<materials::OpticalState> =
        liquid.iter().map(|&l| if l != 0 { materials::OpticalState::Liquid } else { materials::OpticalState::Solid }).collect();
    scene.set_states(&states).map_err(|e| format!("capillary mesh: {e}"))?;
    let config = cfg.raytracing.trace_config()?;
    optics::trace_into(&scene, &cfg.beam, &config, seed, result).map_err(|e| e.to_string())?;
    Ok(scene)
}

/// The TCP server's service: decodes the JSON config and calls [`trace_mesh`].
pub fn serve_request(req: &TraceRequest) -> Result<TraceReply, String> {
    let cfg: RemoteTraceConfig = serde_json::from_str(&req.config_json).map_err(|e| format!("trace config JSON: {e}"))?;
    let vertices: Vec<Point3<f64>> = req.vertices.iter().map(|v| Point3::new(v[0], v[1], v[2])).collect();
    let mut result = TraceResult::new();
    trace_mesh(&vertices, &req.triangles, &req.liquid, &cfg, req.seed, &mut result)?;
    Ok(TraceReply {
        absorbed_w: result.absorbed_w.clone(),
        power_in_w: result.power_in_w,
        power_absorbed_w: result.power_absorbed_w,
        power_vapour_w: result.power_vapour_w,
        power_escaped_w: result.power_escaped_w,
        power_truncated_w: result.power_truncated_w,
        mean_reflections: result.mean_reflections(),
    })
}

/// Where the trace runs.
#[derive(Debug)]
pub enum TracerBackend {
    /// In this process.
    InProcess,
    /// A `weld-app raytrace-server` over TCP.
    Remote(RemoteTracer),
}

impl TracerBackend {
    /// From `raytracing.tracer` (`"in-process"` or `"tcp://HOST:PORT"`).
    pub fn connect(spec: &str, timeout_s: f64) -> Result<Self, String> {
        if spec == "in-process" {
            return Ok(TracerBackend::InProcess);
        }
        let t = StdDuration::from_secs_f64(timeout_s.max(0.001));
        RemoteTracer::connect(spec, t).map(TracerBackend::Remote).map_err(|e| format!("raytracing.tracer: {e}"))
    }
}

/// Wall time of each stage of one call, in s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StageTimes {
    /// Surface-particle detection.
    pub detect_s: f64,
    /// Ball pivoting.
    pub mesh_s: f64,
    /// Ray tracing (including the TCP round trip for a remote tracer).
    pub trace_s: f64,
    /// Heat-source particles → SPH particles.
    pub deposit_s: f64,
}

impl std::ops::AddAssign for StageTimes {
    fn add_assign(&mut self, o: Self) {
        self.detect_s += o.detect_s;
        self.mesh_s += o.mesh_s;
        self.trace_s += o.trace_s;
        self.deposit_s += o.deposit_s;
    }
}

/// The outcome of one call.
#[derive(Clone, Debug, Default)]
pub struct CallOutcome {
    /// Laser power sent in, W.
    pub power_in_w: f64,
    /// Absorbed on the capillary walls, W.
    pub power_absorbed_w: f64,
    /// Absorbed in the vapour, W.
    pub power_vapour_w: f64,
    /// Escaped, W.
    pub power_escaped_w: f64,
    /// Truncated, W.
    pub power_truncated_w: f64,
    /// Mean reflections per ray.
    pub mean_reflections: f64,
    /// Power deposited into SPH particles, W (= absorbed to rounding).
    pub power_deposited_w: f64,
    /// Surface particles meshed.
    pub surface_points: usize,
    /// The capillary mesh (vertices are the surface particles).
    pub vertices: Vec<Point3<f64>>,
    /// Its triangles.
    pub triangles: Vec<[u32; 3]>,
    /// Absorbed W per triangle.
    pub absorbed_w: Vec<f64>,
    /// Per triangle, 1 where it was traced with the liquid optical constants
    /// (mean liquid fraction of its three particles ≥ ½), else 0 (solid).
    pub liquid: Vec<u8>,
    /// Of the absorbed power, the part absorbed on the liquid triangles, W.
    pub liquid_absorbed_w: f64,
    /// What the hole filling after ball pivoting did.
    pub holes: HoleFillStats,
    /// Stage timings.
    pub times: StageTimes,
}

/// Why a call failed.
#[derive(Debug, thiserror::Error)]
pub enum CallError {
    /// The surface detector rejected the particles.
    #[error("surface detection: {0}")]
    Detection(String),
    /// No surface particles near the beam.
    #[error("no free-surface particles within the capillary radius of the beam axis at ({x}, {y}) m: the beam is outside the workpiece")]
    NoSurface {
        /// Axis x in m.
        x: f64,
        /// Axis y in m.
        y: f64,
    },
    /// Ball pivoting failed.
    #[error("capillary meshing: {0}")]
    Mesh(String),
    /// The trace failed (locally or remotely).
    #[error("ray tracing: {0}")]
    Trace(String),
    /// The power could not be deposited.
    #[error("heat deposition: {0}")]
    Deposit(String),
}

/// Reusable state of the ray-tracing calls (nothing is reallocated once warm,
/// except the scene's BVH, which is rebuilt for every new mesh).
pub struct CapillaryTracer {
    detector: Box<dyn SurfaceDetector>,
    det_ws: DetectionWorkspace,
    surface: SurfaceParticles,
    bpa: BallPivotParams,
    bpa_ws: BallPivotWorkspace,
    holes: HoleFillParams,
    hole_ws: HoleFillWorkspace,
    region_points: Vec<Point3<f64>>,
    region_particle: Vec<usize>,
    mesh_points: Vec<Point3<f64>>,
    mesh_normals: Vec<Vector3<f64>>,
    mesh_particle: Vec<usize>,
    metal_points: Vec<Point3<f64>>,
    metal_volumes: Vec<f64>,
    metal_ids: Vec<u64>,
    sources: Vec<PowerSource>,
    power: Vec<f64>,
    deposit_ws: DepositWorkspace,
    result: TraceResult,
    backend: TracerBackend,
    capillary_radius_m: f64,
}

impl std::fmt::Debug for CapillaryTracer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CapillaryTracer").field("detector", &self.detector.name()).field("backend", &self.backend).finish()
    }
}

impl CapillaryTracer {
    /// Set up for particles of spacing `spacing_m`.
    pub fn new(coupling: &CouplingSection, spacing_m: f64, backend: TracerBackend) -> Result<Self, String> {
        let detector: Box<dyn SurfaceDetector> = match coupling.detector {
            DetectorChoice::Marrone => Box::new(Marrone2010::new(spacing_m)),
            DetectorChoice::Divergence => Box::new(DivergenceOfPosition::new(spacing_m)),
        };
        let bpa = BallPivotParams::with_radii(coupling.radii_dx.iter().map(|r| r * spacing_m).collect());
        bpa.validate().map_err(|e| format!("coupling.radii_dx: {e}"))?;
        Ok(CapillaryTracer {
            detector,
            det_ws: DetectionWorkspace::default(),
            surface: SurfaceParticles::default(),
            bpa,
            bpa_ws: BallPivotWorkspace::new(),
            holes: HoleFillParams { max_loop_edges: coupling.fill_holes_max_edges, keep_rim: true },
            hole_ws: HoleFillWorkspace::default(),
            region_points: Vec::new(),
            region_particle: Vec::new(),
            mesh_points: Vec::new(),
            mesh_normals: Vec::new(),
            mesh_particle: Vec::new(),
            metal_points: Vec::new(),
            metal_volumes: Vec::new(),
            metal_ids: Vec::new(),
            sources: Vec::new(),
            power: Vec::new(),
            deposit_ws: DepositWorkspace::default(),
            result: TraceResult::new(),
            backend,
            capillary_radius_m: coupling.capillary_radius.0,
        })
    }

    /// One call: mesh the capillary around `axis_xy_m`, trace, and store the
    /// per-particle powers in `laser`. `bottom_z_m` is the workpiece bottom
    /// (surface particles within 1.5 spacings of it are not meshed).
    #[allow(clippy::too_many_arguments)]
    pub fn call<K: Kernel>(
        &mut self,
        solver: &Solver<K>,
        cfg: &RemoteTraceConfig,
        axis_xy_m: [f64; 2],
        bottom_z_m: f64,
        seed: u64,
        laser: &Arc<Mutex<LaserPower>>,
    ) -> Result<CallOutcome, CallError> {
        let p: &Particles = solver.particles();
        let dx = solver.particle_spacing_m();
        let h = solver.smoothing_length_m();
        let kernel = solver.kernel();
        let mut times = StageTimes::default();
        let radial = |x: &Vector3<f64>| ((x.x - axis_xy_m[0]).powi(2) + (x.y - axis_xy_m[1]).powi(2)).sqrt();

        // 1. Surface detection on the region around the axis (with a margin so the
        //    region's artificial cut is not flagged inside the meshed radius).
        let t0 = Instant::now();
        let margin = 2.0 * kernel.support_radius(h) + 2.0 * dx;
        self.region_points.clear();
        self.region_particle.clear();
        for i in 0..p.len() {
            if !p.is_wall(i) && radial(&p.position[i]) < self.capillary_radius_m + margin {
                let x = p.position[i];
                self.region_points.push(Point3::new(x.x, x.y, x.z));
                self.region_particle.push(i);
            }
        }
        if self.region_points.is_empty() {
            return Err(CallError::NoSurface { x: axis_xy_m[0], y: axis_xy_m[1] });
        }
        self.detector
            .detect_into(&self.region_points, &mut self.det_ws, &mut self.surface)
            .map_err(|e| CallError::Detection(e.to_string()))?;
        self.mesh_points.clear();
        self.mesh_normals.clear();
        self.mesh_particle.clear();
        for (k, &i) in self.region_particle.iter().enumerate() {
            let x = &p.position[i];
            if self.surface.is_surface[k] && radial(x) < self.capillary_radius_m && x.z > bottom_z_m + 1.5 * dx {
                self.mesh_points.push(self.region_points[k]);
                self.mesh_normals.push(self.surface.normals[k]);
                self.mesh_particle.push(i);
            }
        }
        times.detect_s = t0.elapsed().as_secs_f64();
        if self.mesh_points.len() < 3 {
            return Err(CallError::NoSurface { x: axis_xy_m[0], y: axis_xy_m[1] });
        }

        // 2. Ball pivoting.
        let t1 = Instant::now();
        surface_recon::reconstruct_into(&self.mesh_points, &self.mesh_normals, &self.bpa, &mut self.bpa_ws)
            .map_err(|e| CallError::Mesh(e.to_string()))?;
        let mut triangles = self.bpa_ws.triangles().to_vec();
        // A loop reaching down to the lowest meshed layer is the capillary's exit through the
        // workpiece bottom (full penetration): it stays open.
        let exit_z = bottom_z_m + 3.0 * dx;
        let pts = &self.mesh_points;
        let holes =
            fill_holes_where(pts, &mut triangles, &self.holes, &mut self.hole_ws, |l| l.iter().all(|&v| pts[v as usize].z > exit_z));
        times.mesh_s = t1.elapsed().as_secs_f64();
        if triangles.is_empty() {
            return Err(CallError::Mesh(format!("no triangles from {} surface points", self.mesh_points.len())));
        }
        let liquid: Vec<u8> = triangles
            .iter()
            .map(|t| {
                let fl: f64 = t.iter().map(|&v| p.liquid_fraction[self.mesh_particle[v as usize]]).sum::<f64>() / 3.0;
                u8::from(fl >= 0.5)
            })
            .collect();

        // 3. Trace.
        let t2 = Instant::now();
        let (absorbed_w, totals) = match &mut self.backend {
            TracerBackend::InProcess => {
                trace_mesh(&self.mesh_points, &triangles, &liquid, cfg, seed, &mut self.result).map_err(CallError::Trace)?;
                let r = &self.result;
                (
                    r.absorbed_w.clone(),
                    [r.power_in_w, r.power_absorbed_w, r.power_vapour_w, r.power_escaped_w, r.power_truncated_w, r.mean_reflections()],
                )
            }
            TracerBackend::Remote(client) => {
                let req = TraceRequest {
                    seed,
                    config_json: serde_json::to_string(cfg).map_err(|e| CallError::Trace(e.to_string()))?,
                    vertices: self.mesh_points.iter().map(|q| [q.x, q.y, q.z]).collect(),
                    triangles: triangles.clone(),
                    liquid: liquid.clone(),
                };
                let r = client.trace(&req).map_err(|e| CallError::Trace(e.to_string()))?;
                (
                    r.absorbed_w,
                    [r.power_in_w, r.power_absorbed_w, r.power_vapour_w, r.power_escaped_w, r.power_truncated_w, r.mean_reflections],
                )
            }
        };
        // The same centroid formula for both backends (bit-identical deposits).
        let centroids: Vec<Point3<f64>> = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| self.mesh_points[v as usize]);
                Point3::from((a.coords + b.coords + c.coords) / 3.0)
            })
            .collect();
        times.trace_s = t2.elapsed().as_secs_f64();

        // 4. Heat-source particles at the triangle centres → SPH particles.
        let t3 = Instant::now();
        self.sources.clear();
        self.sources
            .extend(centroids.iter().zip(&absorbed_w).filter(|(_, w)| **w > 0.0).map(|(c, w)| PowerSource { position_m: *c, power_w: *w }));
        self.metal_points.clear();
        self.metal_volumes.clear();
        self.metal_ids.clear();
        for i in 0..p.len() {
            if !p.is_wall(i) {
                let x = p.position[i];
                self.metal_points.push(Point3::new(x.x, x.y, x.z));
                self.metal_volumes.push(p.mass[i] / p.density[i]);
                self.metal_ids.push(p.id[i]);
            }
        }
        let dim = Dimension::Three;
        deposit_power(
            &self.sources,
            &self.metal_points,
            &self.metal_volumes,
            kernel.support_radius(h),
            |r| kernel.w(r, h, dim),
            &mut self.power,
            &mut self.deposit_ws,
        )
        .map_err(|e| CallError::Deposit(e.to_string()))?;
        let deposited: f64 = self.power.iter().sum();
        laser.lock().unwrap_or_else(PoisonError::into_inner).set(&self.metal_ids, &self.power);
        times.deposit_s = t3.elapsed().as_secs_f64();

        Ok(CallOutcome {
            power_in_w: totals[0],
            power_absorbed_w: totals[1],
            power_vapour_w: totals[2],
            power_escaped_w: totals[3],
            power_truncated_w: totals[4],
            mean_reflections: totals[5],
            power_deposited_w: deposited,
            surface_points: self.mesh_points.len(),
            vertices: self.mesh_points.clone(),
            liquid_absorbed_w: absorbed_w.iter().zip(&liquid).filter(|(_, l)| **l != 0).map(|(w, _)| w).sum(),
            liquid,
            triangles,
            absorbed_w,
            holes,
            times,
        })
    }
}
