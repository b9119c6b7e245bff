//! Free-surface particle detection for SPH particle sets: which particles form the outer layer
//! and their outward unit normals. Two built-in criteria behind one trait:
//!
//! * [`Marrone2010`] — Marrone et al., Comput. Phys. Commun. 181 (2010): λ = smallest eigenvalue
//!   of the renormalisation matrix L = −Σⱼ xᵢⱼ ⊗ ∇ᵢWᵢⱼ Vⱼ (≈ 1 in the bulk, ≈ ½ at a flat
//!   surface, → 0 for isolated particles). λ ≤ `lambda_surface` (0.2) is surface, λ >
//!   `lambda_interior` (0.75) is interior; in between the umbrella (scan-region) test decides.
//! * [`DivergenceOfPosition`] — ∇·r = −Σⱼ Vⱼ xᵢⱼ·∇ᵢWᵢⱼ (= trace L, ≈ 3 in the bulk); candidates
//!   below `threshold` (2.4, ≈ 0.8·d; Lee et al. 2008) are surface, optionally trimmed to one
//!   layer by the same umbrella test.
//!
//! **Umbrella test** (Marrone 2010, step 2): with the normal n and T = xᵢ + h n, particle i is
//! *interior* if any neighbour j has |xⱼ − T| < h where |xᵢⱼ| ≥ √2 h, or lies inside the cone
//! of half-angle π/4 about n where |xᵢⱼ| < √2 h. It keeps one layer: a second-layer particle
//! always sees first-layer particles in its scan region.
//!
//! **Normals**: n = −B g/|B g| with g = Σⱼ ∇ᵢWᵢⱼ Vⱼ (the colour gradient) and B = L⁻¹ (the
//! renormalised gradient; plain g where L is singular). For the surface candidates g and L are
//! re-evaluated with a wider smoothing length `normal_h_over_dx` × spacing (default 3.0, support
//! 6 dx) before the umbrella test: on lattices the detection kernel alone sees staircase steps
//! as flat faces (normal errors up to 26° on a lattice sphere of radius 12 dx; with 3.0 under
//! 7.5° on a radius-20 dx sphere, see `tests/detection.rs`).
//!
//! Kernel: 3-D Wendland C2 with support 2h, h = `h_over_dx` × spacing (default 1.3), particle
//! volume V = spacing³. SI units (m, m³). Parallel over particles with rayon; the result does
//! not depend on the thread count.
//!
//! ```
//! use surface_recon::detection::{Marrone2010, SurfaceDetector, detect_surface};
//! use surface_recon::nalgebra::Point3;
//! // A 10 × 10 × 10 block of particles at spacing 1 mm.
//! let dx = 1e-3;
//! let pts: Vec<_> = (0..1000).map(|i| Point3::new((i % 10) as f64, ((i / 10) % 10) as f64, (i / 100) as f64) * dx).collect();
//! let s = detect_surface(&pts, &Marrone2010::new(dx)).unwrap();
//! // The outer layer of a 10³ block has 10³ − 8³ = 488 particles.
//! assert_eq!(s.count(), 488);
//! let top = 999; // a corner: normal along (1, 1, 1)/√3
//! assert!((s.normals[top].x - 1.0 / 3f64.sqrt()).abs() < 0.05);
//! ```

mod divergence_of_position;
mod marrone2010;
pub(crate) mod wendland_c2;

pub use divergence_of_position::DivergenceOfPosition;
pub use marrone2010::Marrone2010;

use nalgebra::{Matrix3, Point3, Vector3};
use rayon::prelude::*;

use crate::grid::Grid;

/// Bad input to a surface detector.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DetectionError {
    /// No particles.
    #[error("no particles to detect the surface of")]
    EmptyCloud,
    /// A coordinate is NaN or infinite.
    #[error("particle {index} has a non-finite coordinate {value:?}")]
    NonFinitePosition {
        /// Index of the particle.
        index: usize,
        /// Its coordinates.
        value: [f64; 3],
    },
    /// A detector parameter is out of range.
    #[error("{name} = {value}: {message}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is required.
        message: &'static str,
    },
}

/// The outcome of a detection: per particle, whether it is on the free surface and (for
/// surface particles) its outward unit normal; interior particles get a zero normal. Isolated
/// particles (no neighbour within the kernel support, so no defined normal) are not reported
/// as surface.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SurfaceParticles {
    /// `true` for free-surface particles.
    pub is_surface: Vec<bool>,
    /// Outward unit normals of the surface particles (zero vector for interior ones).
    pub normals: Vec<Vector3<f64>>,
}

impl SurfaceParticles {
    /// Number of surface particles.
    pub fn count(&self) -> usize {
        self.is_surface.iter().filter(|&&s| s).count()
    }

    /// Indices of the surface particles, ascending.
    pub fn indices(&self) -> Vec<u32> {
        (0..self.is_surface.len() as u32).filter(|&i| self.is_surface[i as usize]).collect()
    }

    /// The surface particles' positions and normals, ready for
    /// [`reconstruct`](crate::reconstruct) (in ascending particle order).
    pub fn extract(&self, positions: &[Point3<f64>]) -> (Vec<Point3<f64>>, Vec<Vector3<f64>>) {
        self.indices().iter().map(|&i| (positions[i as usize], self.normals[i as usize])).unzip()
    }
}

/// A free-surface criterion. Implement it to plug your own criterion into the meshing
/// pipeline (`weld-app` and the weld loop take a `&dyn SurfaceDetector`).
///
/// Contract: `detect_into` fills `out` with one entry per position (resizing it), flags the
/// free-surface particles, gives each a finite outward unit normal and every other particle a
/// zero normal, returns an error (never panics) on bad input, and gives the same result for any
/// thread count.
pub trait SurfaceDetector: Send + Sync {
    /// A short name for reports.
    fn name(&self) -> &str;
    /// Detects the surface of `positions`, reusing `ws` between calls.
    fn detect_into(&self, positions: &[Point3<f64>], ws: &mut DetectionWorkspace, out: &mut SurfaceParticles)
    -> Result<(), DetectionError>;
}

/// Convenience: [`SurfaceDetector::detect_into`] with fresh buffers.
pub fn detect_surface(positions: &[Point3<f64>], detector: &dyn SurfaceDetector) -> Result<SurfaceParticles, DetectionError> {
    let mut ws = DetectionWorkspace::default();
    let mut out = SurfaceParticles::default();
    detector.detect_into(positions, &mut ws, &mut out)?;
    Ok(out)
}

/// Reusable buffers of the built-in detectors (neighbour grid and per-particle sums).
#[derive(Debug, Default)]
pub struct DetectionWorkspace {
    pub(crate) pos: Vec<[f64; 3]>,
    pub(crate) grid: Grid,
    pub(crate) sums: Vec<KernelSums>,
    grid_n: Grid,
}

/// Per-particle kernel sums shared by the built-in criteria.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct KernelSums {
    /// Smallest eigenvalue of L.
    pub lambda_min: f64,
    /// trace L = ∇·r.
    pub divergence: f64,
    /// Renormalised outward normal (unit, or zero if undefined).
    pub normal: Vector3<f64>,
}

pub(crate) fn check_params(spacing: f64, h_over_dx: f64, normal_h_over_dx: f64) -> Result<(), DetectionError> {
    if !(normal_h_over_dx.is_finite() && (0.5..=4.0).contains(&normal_h_over_dx)) {
        return Err(DetectionError::InvalidParameter { name: "normal_h_over_dx", value: normal_h_over_dx, message: "must be in [0.5, 4]" });
    }
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(DetectionError::InvalidParameter { name: "spacing", value: spacing, message: "must be finite and > 0" });
    }
    if !(h_over_dx.is_finite() && (0.5..=4.0).contains(&h_over_dx)) {
        return Err(DetectionError::InvalidParameter { name: "h_over_dx", value: h_over_dx, message: "must be in [0.5, 4]" });
    }
    Ok(())
}

/// Validates the positions, builds the grid (cells 2h, local coordinates) and computes L, ∇·r
/// and the normals of every particle.
pub(crate) fn kernel_sums(positions: &[Point3<f64>], spacing: f64, h: f64, ws: &mut DetectionWorkspace) -> Result<(), DetectionError> {
    if positions.is_empty() {
        return Err(DetectionError::EmptyCloud);
    }
    if let Some(index) = positions.iter().position(|p| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite())) {
        let p = positions[index];
        return Err(DetectionError::NonFinitePosition { index, value: [p.x, p.y, p.z] });
    }
    let o = positions[0];
    ws.pos.clear();
    ws.pos.extend(positions.iter().map(|p| [p.x - o.x, p.y - o.y, p.z - o.z]));
    ws.grid.build(&ws.pos, None, 2.0 * h);
    let vol = spacing * spacing * spacing;
    let support2 = 4.0 * h * h;
    let (grid, pos) = (&ws.grid, &ws.pos);
    ws.sums.clear();
    ws.sums.resize(positions.len(), KernelSums::default());
    ws.sums.par_iter_mut().enumerate().with_min_len(256).for_each(|(i, s)| {
        let pi = pos[i];
        let mut l = Matrix3::<f64>::zeros();
        let mut g = Vector3::<f64>::zeros();
        grid.for_each_near(&pi, |slot| {
            let pj = grid.pos[slot];
            let x = Vector3::new(pi[0] - pj[0], pi[1] - pj[1], pi[2] - pj[2]);
            let r2 = x.norm_squared();
            if r2 >= support2 || r2 == 0.0 {
                return;
            }
            let f = wendland_c2::dw_over_r(r2.sqrt(), h) * vol;
            // ∇ᵢWᵢⱼ Vⱼ = f xᵢⱼ;  L −= xᵢⱼ ⊗ ∇ᵢWᵢⱼ Vⱼ.
            g += x * f;
            l -= x * x.transpose() * f;
        });
        let eig = nalgebra::SymmetricEigen::new(l);
        s.lambda_min = eig.eigenvalues.min();
        s.divergence = l.trace();
        let bg = if s.lambda_min > 1e-6 { l.try_inverse().map(|b| b * g).unwrap_or(g) } else { g };
        s.normal = (-bg).try_normalize(1e-300).unwrap_or_else(Vector3::zeros);
    });
    Ok(())
}

/// Marrone's umbrella test: true if no neighbour lies in the scan region of particle `i`.
pub(crate) fn umbrella_is_free(ws: &DetectionWorkspace, i: usize, n: &Vector3<f64>, h: f64) -> bool {
    let pi = ws.pos[i];
    let t = [pi[0] + h * n.x, pi[1] + h * n.y, pi[2] + h * n.z];
    let (h2, two_h2) = (h * h, 2.0 * h * h);
    let cos2 = 0.5; // cos²(π/4)
    let mut free = true;
    ws.grid.for_each_near(&pi, |slot| {
        if !free {
            return;
        }
        let pj = ws.grid.pos[slot];
        let d = Vector3::new(pj[0] - pi[0], pj[1] - pi[1], pj[2] - pi[2]);
        let r2 = d.norm_squared();
        if r2 == 0.0 || r2 >= 4.0 * h2 {
            return;
        }
        if r2 >= two_h2 {
            let dt = (pj[0] - t[0]).powi(2) + (pj[1] - t[1]).powi(2) + (pj[2] - t[2]).powi(2);
            if dt < h2 {
                free = false;
            }
        } else {
            let c = d.dot(n);
            if c > 0.0 && c * c > cos2 * r2 {
                free = false;
            }
        }
    });
    free
}

/// Recomputes the normal of every candidate (`is_candidate`) as the renormalised colour
/// gradient with the wider smoothing length `h_normal`. On lattices the 2.6·dx support of the
/// detection kernel sees a staircase step as a flat face (normal errors up to ~25° on a
/// lattice sphere); a 6·dx support averages over the steps.
pub(crate) fn candidate_normals(
    ws: &mut DetectionWorkspace,
    spacing: f64,
    h_normal: f64,
    is_candidate: impl Fn(&KernelSums) -> bool + Sync,
) {
    ws.grid_n.build(&ws.pos, None, 2.0 * h_normal);
    let vol = spacing * spacing * spacing;
    let support2 = 4.0 * h_normal * h_normal;
    let (grid, pos) = (&ws.grid_n, &ws.pos);
    ws.sums.par_iter_mut().enumerate().with_min_len(64).for_each(|(i, s)| {
        if s.normal == Vector3::zeros() || !is_candidate(s) {
            return;
        }
        let pi = pos[i];
        let mut l = Matrix3::<f64>::zeros();
        let mut g = Vector3::<f64>::zeros();
        grid.for_each_near(&pi, |slot| {
            let pj = grid.pos[slot];
            let x = Vector3::new(pi[0] - pj[0], pi[1] - pj[1], pi[2] - pj[2]);
            let r2 = x.norm_squared();
            if r2 >= support2 || r2 == 0.0 {
                return;
            }
            let f = wendland_c2::dw_over_r(r2.sqrt(), h_normal) * vol;
            g += x * f;
            l -= x * x.transpose() * f;
        });
        let bg = l.try_inverse().map(|b| b * g).unwrap_or(g);
        if let Some(n) = (-bg).try_normalize(1e-300) {
            s.normal = n;
        }
    });
}

/// Classifies every particle with `classify(i, sums) -> is_surface` in parallel and writes the result.
pub(crate) fn classify_into(ws: &DetectionWorkspace, out: &mut SurfaceParticles, classify: impl Fn(usize, &KernelSums) -> bool + Sync) {
    let n = ws.sums.len();
    out.is_surface.clear();
    out.is_surface.resize(n, false);
    out.normals.clear();
    out.normals.resize(n, Vector3::zeros());
    out.is_surface.par_iter_mut().zip(out.normals.par_iter_mut()).enumerate().with_min_len(256).for_each(|(i, (s, nrm))| {
        let k = &ws.sums[i];
        let on = k.normal != Vector3::zeros() && classify(i, k);
        *s = on;
        *nrm = if on { k.normal } else { Vector3::zeros() };
    });
}
