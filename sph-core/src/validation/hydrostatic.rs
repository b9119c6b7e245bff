//! Hydrostatic column in a tank with Adami et al. (2012) walls.

use std::sync::Arc;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::conduction::advance_to;
use super::{ConstantMaterial, ValidationError, ValidationResult, check_positive, rel_l2};
use crate::config::{DensityDiffusion, SolverConfig};
use crate::domain::Domain;
use crate::geometry::{Shape, ShapeOp};
use crate::kernel::{Dimension, Kernel};
use crate::solver::{BlockSpec, MaterialSlot, Solver};
use crate::tait_eos::TaitEos;

/// 2D column of height H, width W in a tank of three wall layers, gravity −g ŷ,
/// started from the hydrostatic Tait density (so the run measures how well the
/// scheme keeps it). Error at `end_time_s`: relative L2 of p − ρ₀ g (H − y)
/// over the fluid particles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydrostaticColumn {
    /// Column height H in m.
    pub height_m: f64,
    /// Column width W in m.
    pub width_m: f64,
    /// Particles across the height.
    pub particles_per_height: usize,
    /// g in m/s².
    pub gravity_m_s2: f64,
    /// ρ₀ in kg/m³.
    pub density_kg_m3: f64,
    /// Dynamic viscosity in Pa s.
    pub viscosity_pa_s: f64,
    /// c₀ in m/s.
    pub sound_speed_m_s: f64,
    /// γ of the Tait EOS.
    pub gamma: f64,
    /// δ of the Fourtakas density diffusion (0 switches it off).
    pub delta: f64,
    /// End time in s.
    pub end_time_s: f64,
    /// h/dx.
    pub smoothing_ratio: f64,
    /// Tolerance on the relative L2 pressure error.
    pub tolerance: f64,
}

impl HydrostaticColumn {
    /// Full size: 80 particles over 0.5 m, 2 s.
    pub fn full() -> Self {
        HydrostaticColumn {
            height_m: 0.5,
            width_m: 0.25,
            particles_per_height: 80,
            gravity_m_s2: 9.81,
            density_kg_m3: 1000.0,
            viscosity_pa_s: 1.0,
            sound_speed_m_s: 25.0,
            gamma: 7.0,
            delta: 0.1,
            end_time_s: 2.0,
            // At h/dx = 1.3 the lattice moment Σ V_j (x_j − x_i) ⊗ ∇W of Wendland C2
            // in 2D is 0.974, so the settled SPH column carries 2.6 % excess pressure;
            // at 1.5 it is 0.997 (see the crate README).
            smoothing_ratio: 1.5,
            tolerance: 0.02,
        }
    }
    /// Fast version: 30 particles over the height, 0.5 s.
    pub fn fast() -> Self {
        HydrostaticColumn { particles_per_height: 30, end_time_s: 0.5, ..Self::full() }
    }

    /// Runs the case.
    pub fn run<K: Kernel + Clone>(&self, kernel: &K) -> Result<ValidationResult, ValidationError> {
        self.run_returning_particles(kernel).map(|(r, _)| r)
    }

    /// Runs the case and also returns the final particles (for plots and diagnostics).
    pub fn run_returning_particles<K: Kernel + Clone>(&self, kernel: &K) -> Result<(ValidationResult, crate::Particles), ValidationError> {
        for (f, v) in [
            ("height_m", self.height_m),
            ("width_m", self.width_m),
            ("gravity_m_s2", self.gravity_m_s2),
            ("density_kg_m3", self.density_kg_m3),
            ("sound_speed_m_s", self.sound_speed_m_s),
            ("end_time_s", self.end_time_s),
        ] {
            check_positive(f, v)?;
        }
        let (h, w) = (self.height_m, self.width_m);
        let dx = h / self.particles_per_height.max(4) as f64;
        let wall_t = 3.0 * dx;
        let domain =
            Domain::new(Dimension::Two, Vector3::new(-wall_t - dx, -wall_t - dx, 0.0), Vector3::new(w + wall_t + dx, 2.0 * h, 0.0));
        let mut cfg = SolverConfig::new(domain);
        cfg.heat = false;
        cfg.gravity_m_s2 = Vector3::new(0.0, -self.gravity_m_s2, 0.0);
        cfg.density_diffusion = if self.delta > 0.0 { DensityDiffusion::Fourtakas { delta: self.delta } } else { DensityDiffusion::None };
        let eos = TaitEos { sound_speed_m_s: self.sound_speed_m_s, gamma: self.gamma, reference_density_kg_m3: Some(self.density_kg_m3) };
        let slot = MaterialSlot { model: Arc::new(ConstantMaterial::liquid(self.density_kg_m3, self.viscosity_pa_s)), eos };
        let mut s = Solver::new(kernel.clone(), cfg, vec![slot], dx, self.smoothing_ratio)?;
        let fluid = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(w, h, 0.0) };
        let tank = Shape::Box { min_m: Vector3::new(-wall_t, -wall_t, 0.0), max_m: Vector3::new(w + wall_t, 1.5 * h, 0.0) };
        let inside = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(w, 1.5 * h, 0.0) };
        let t0 = 300.0;
        s.add_block(&BlockSpec {
            material: 0,
            shapes: vec![(ShapeOp::Fill, fluid)],
            temperature_k: t0,
            velocity_m_s: Vector3::zeros(),
            wall: false,
            fixed_temperature: false,
        })?;
        s.add_block(&BlockSpec {
            material: 0,
            shapes: vec![(ShapeOp::Fill, tank), (ShapeOp::Subtract, inside)],
            temperature_k: t0,
            velocity_m_s: Vector3::zeros(),
            wall: true,
            fixed_temperature: false,
        })?;
        let rho0 = self.density_kg_m3;
        {
            let p = s.particles_mut();
            for i in 0..p.len() {
                let depth = (h - p.position[i].y).max(0.0);
                let rho = eos.density_kg_m3(rho0 * self.gravity_m_s2 * depth, rho0);
                p.density[i] = rho;
                p.mass[i] = rho * dx * dx;
            }
        }
        s.update_thermodynamics();
        advance_to(&mut s, self.end_time_s)?;
        let p = s.particles();
        let g = self.gravity_m_s2;
        let err = rel_l2((0..p.len()).filter(|&i| !p.is_wall(i)).map(|i| (p.pressure[i], rho0 * g * (h - p.position[i].y))));
        let v_max = (0..p.len()).filter(|&i| !p.is_wall(i)).map(|i| p.velocity[i].norm()).fold(0.0, f64::max);
        Ok((
            ValidationResult::new(
                "hydrostatic-column",
                err,
                self.tolerance,
                "relative L2 of p − ρ₀g(H − y) over the fluid at t_end",
                vec![("max_velocity_m_s".into(), v_max), ("particles".into(), p.len() as f64)],
            ),
            p.clone(),
        ))
    }
}
