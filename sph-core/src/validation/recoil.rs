//! Recoil pressure on a flat liquid surface: the total normal force of the CSF
//! recoil term equals p_r(T) × area (issue 6: within 2 % at three resolutions),
//! on a lattice and on a jittered (disordered) particle set.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::{ValidationError, ValidationResult, check_positive};
use crate::domain::Domain;
use crate::free_surface::{FieldNeeds, InterfaceConfig, InterfaceField, recoil_total_force_n};
use crate::geometry::{Shape, ShapeOp};
use crate::kernel::{Dimension, Kernel};
use crate::neighbours::NeighbourSearch;
use crate::solver::{BlockSpec, MaterialSlot, Solver};
use crate::source::StepContext;
use crate::tait_eos::TaitEos;

/// A liquid slab `side_m` × `side_m` × `depth_m` of a built-in material at a
/// uniform temperature, on three wall layers, periodic in x and y, free top
/// surface at z = depth (area side²); fluid off (nothing moves). Non-wall
/// particles are displaced by a deterministic uniform jitter in
/// [−`jitter` Δx, `jitter` Δx) per axis (64-bit LCG, seed 7).
pub(crate) fn flat_slab<K: Kernel + Clone>(
    kernel: &K,
    c: &RecoilFlatSurface,
    cells: usize,
    jitter: f64,
) -> Result<Solver<K>, ValidationError> {
    let (side_m, depth_m, temperature_k) = (c.side_m, c.depth_m, c.temperature_k);
    let dx = side_m / cells as f64;
    let mut domain = Domain::new(Dimension::Three, Vector3::new(0.0, 0.0, -3.0 * dx), Vector3::new(side_m, side_m, depth_m + 10.0 * dx));
    domain.periodic = [true, true, false];
    let mut cfg = crate::config::SolverConfig::new(domain);
    cfg.fluid = false;
    let model = materials::MaterialRegistry::with_builtins()
        .get(&c.material)
        .map_err(|e| ValidationError::Parameter { field: "material", problem: e.to_string() })?;
    let slot = MaterialSlot { model, eos: TaitEos::default() };
    let mut s = Solver::new(kernel.clone(), cfg, vec![slot], dx, c.smoothing_ratio)?;
    let block = |min: Vector3<f64>, max: Vector3<f64>, wall: bool| BlockSpec {
        material: 0,
        shapes: vec![(ShapeOp::Fill, Shape::Box { min_m: min, max_m: max })],
        temperature_k,
        velocity_m_s: Vector3::zeros(),
        wall,
        fixed_temperature: false,
    };
    s.add_block(&block(Vector3::zeros(), Vector3::new(side_m, side_m, depth_m), false))?;
    s.add_block(&block(Vector3::new(0.0, 0.0, -3.0 * dx), Vector3::new(side_m, side_m, 0.0), true))?;
    if jitter > 0.0 {
        let mut state = 7u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let domain = s.config().domain.clone();
        let p = s.particles_mut();
        for i in 0..p.len() {
            if !p.is_wall(i) {
                let d = Vector3::new(next(), next(), next()) * (jitter * dx);
                p.position[i] = domain.wrap(p.position[i] + d);
            }
        }
    }
    Ok(s)
}

/// Calls `f` with a step context over the solver's current particles (fresh
/// neighbour lists) and the interface field computed on them with `needs`.
pub(crate) fn with_interface_field<K: Kernel, R>(
    s: &Solver<K>,
    needs: FieldNeeds,
    f: impl FnOnce(&StepContext<'_, K>, &InterfaceField) -> R,
) -> R {
    let mut nb = NeighbourSearch::new(0.0);
    let h = s.particles().smoothing_length.iter().fold(0.0f64, |a, &b| a.max(b));
    nb.update(&s.config().domain, &s.particles().position, s.kernel().support_radius(h));
    let ctx = StepContext {
        particles: s.particles(),
        neighbours: &nb,
        kernel: s.kernel(),
        domain: &s.config().domain,
        materials: s.materials(),
        time_s: s.time_s(),
        particle_spacing_m: s.particle_spacing_m(),
        pair_gradient_factors: None,
        colour_gradient: None,
    };
    let mut field = InterfaceField::default();
    field.compute_into(&ctx, &InterfaceConfig::default(), needs);
    f(&ctx, &field)
}

/// Total recoil force on a flat slab (see [`flat_slab`](self)): error = the
/// largest |F_z − p_r(T) A| / (p_r A) over the resolutions and jitters; the
/// tangential part |F_t| / (p_r A) is reported.
///
/// ```
/// use sph_core::validation::RecoilFlatSurface;
/// use sph_core::kernel::WendlandC2;
/// let case = RecoilFlatSurface { cells_per_side: vec![8], jitters: vec![0.0], ..RecoilFlatSurface::fast() };
/// let r = case.run(&WendlandC2).unwrap();
/// assert!(r.passed && r.error < 1e-12, "{r:?}"); // exact on a lattice
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecoilFlatSurface {
    /// Built-in material name (`materials::MaterialRegistry::with_builtins`).
    pub material: String,
    /// Temperature of the slab in K.
    pub temperature_k: f64,
    /// Periodic side L in m (the surface area is L²).
    pub side_m: f64,
    /// Depth of the liquid in m.
    pub depth_m: f64,
    /// Resolutions: particles along the side.
    pub cells_per_side: Vec<usize>,
    /// Particle jitters as fractions of Δx (0 = lattice).
    pub jitters: Vec<f64>,
    /// h/Δx.
    pub smoothing_ratio: f64,
    /// Tolerance on the relative force error.
    pub tolerance: f64,
}

impl RecoilFlatSurface {
    /// Full size: Al at 3000 K, Δx = L/12, L/16, L/24, lattice and ±0.15 Δx jitter.
    pub fn full() -> Self {
        RecoilFlatSurface {
            material: "Al".into(),
            temperature_k: 3000.0,
            side_m: 1e-3,
            depth_m: 0.5e-3,
            cells_per_side: vec![12, 16, 24],
            jitters: vec![0.0, 0.15],
            smoothing_ratio: 1.3,
            tolerance: 0.02,
        }
    }
    /// Fast version: Δx = L/8, L/12, L/16 (the test of issue 6).
    pub fn fast() -> Self {
        RecoilFlatSurface { cells_per_side: vec![8, 12, 16], ..Self::full() }
    }

    pub(crate) fn check(&self) -> Result<(), ValidationError> {
        for (f, v) in [
            ("temperature_k", self.temperature_k),
            ("side_m", self.side_m),
            ("depth_m", self.depth_m),
            ("smoothing_ratio", self.smoothing_ratio),
        ] {
            check_positive(f, v)?;
        }
        if self.cells_per_side.is_empty() || self.cells_per_side.iter().any(|&c| c < 4) {
            return Err(ValidationError::Parameter { field: "cells_per_side", problem: "need at least one resolution, each ≥ 4".into() });
        }
        if self.depth_m < 3.0 * self.side_m / *self.cells_per_side.iter().min().unwrap_or(&4) as f64 {
            return Err(ValidationError::Parameter { field: "depth_m", problem: "need at least 3 particle layers".into() });
        }
        if self.jitters.is_empty() || self.jitters.iter().any(|j| !(j.is_finite() && (0.0..0.5).contains(j))) {
            return Err(ValidationError::Parameter { field: "jitters", problem: "need at least one jitter, each in [0, 0.5)".into() });
        }
        Ok(())
    }

    /// The slab at Δx = side/`cells` with a jitter of `jitter` Δx (fluid off).
    pub fn slab<K: Kernel + Clone>(&self, kernel: &K, cells: usize, jitter: f64) -> Result<Solver<K>, ValidationError> {
        self.check()?;
        flat_slab(kernel, self, cells, jitter)
    }

    /// Runs the case (static: one field evaluation per resolution and jitter).
    pub fn run<K: Kernel + Clone>(&self, kernel: &K) -> Result<ValidationResult, ValidationError> {
        self.check()?;
        let mut worst: f64 = 0.0;
        let mut tangential: f64 = 0.0;
        let mut details = Vec::new();
        for &cells in &self.cells_per_side {
            for &jitter in &self.jitters {
                let s = flat_slab(kernel, self, cells, jitter)?;
                let expected = s.materials()[0].model.recoil_pressure_pa(self.temperature_k) * self.side_m * self.side_m;
                check_positive("temperature_k (recoil pressure)", expected)?;
                let f = with_interface_field(&s, FieldNeeds::default(), |ctx, field| recoil_total_force_n(ctx, field));
                let err = (-f.z - expected).abs() / expected;
                details.push((format!("error_side_over_{cells}_jitter_{jitter}"), err));
                worst = worst.max(err);
                tangential = tangential.max(f.xy().norm() / expected);
            }
        }
        details.push(("max_tangential_over_pr_area".into(), tangential));
        Ok(ValidationResult::new(
            "recoil-flat-surface",
            worst,
            self.tolerance,
            "max over resolutions and jitters of |F_z - p_r A| / (p_r A)",
            details,
        ))
    }
}
