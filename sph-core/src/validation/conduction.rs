//! Heat-conduction benchmarks: 1D erf solution and a 3D Gaussian pulse, each
//! at two resolutions with the observed convergence order.

use std::sync::Arc;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::{ConstantMaterial, ValidationError, ValidationResult, check_positive, erf, rel_l2};
use crate::config::SolverConfig;
use crate::domain::Domain;
use crate::geometry::{Shape, ShapeOp};
use crate::kernel::{Dimension, Kernel};
use crate::solver::{BlockSpec, MaterialSlot, Solver};
use crate::tait_eos::TaitEos;

fn aluminium_like() -> ConstantMaterial {
    ConstantMaterial::solid(2700.0, 200.0, 900.0)
}

pub(crate) fn conduction_solver<K: Kernel + Clone>(
    kernel: &K,
    domain: Domain,
    material: &ConstantMaterial,
    dx: f64,
    smoothing_ratio: f64,
) -> Result<Solver<K>, ValidationError> {
    let mut cfg = SolverConfig::new(domain);
    cfg.fluid = false;
    let slot = MaterialSlot { model: Arc::new(material.clone()), eos: TaitEos::default() };
    Ok(Solver::new(kernel.clone(), cfg, vec![slot], dx, smoothing_ratio)?)
}

pub(crate) fn advance_to<K: Kernel>(s: &mut Solver<K>, t_end: f64) -> Result<(), ValidationError> {
    let user_max = s.config().time_step.max_dt_s;
    while s.time_s() < t_end * (1.0 - 1e-12) {
        let remaining = t_end - s.time_s();
        s.config_mut().time_step.max_dt_s = Some(user_max.map_or(remaining, |m| m.min(remaining)));
        let r = s.step();
        s.config_mut().time_step.max_dt_s = user_max;
        r?;
    }
    Ok(())
}

/// Semi-infinite solid x > 0 at T_i whose surface is held at T_s from t = 0:
/// T = T_s + (T_i − T_s) erf(x / 2√(αt)). The surface is three layers of
/// fixed-temperature particles at x < 0. Error: relative L2 of T − T_exact over
/// the temperature rise, √(Σ(T − T_ex)² / Σ(T_ex − T_i)²), at `end_time_s`, on
/// the finest resolution; the order is log(e_coarse/e_fine)/log(N_fine/N_coarse).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConductionErf1d {
    /// Length of the bar in m (must exceed ~5 √(α t_end)).
    pub length_m: f64,
    /// Particle counts along the bar, coarse then fine.
    pub resolutions: [usize; 2],
    /// End time in s.
    pub end_time_s: f64,
    /// Initial temperature T_i in K.
    pub initial_k: f64,
    /// Surface temperature T_s in K.
    pub surface_k: f64,
    /// h/dx.
    pub smoothing_ratio: f64,
    /// Constant material.
    pub material: ConstantMaterial,
    /// Tolerance on the relative L2 error.
    pub tolerance: f64,
}

impl ConductionErf1d {
    /// The shipped case: 20 and 40 particles. Above ~40 particles the error
    /// reaches the lattice floor of the SPH Laplacian at fixed h/dx (≈ 0.13 %
    /// here; see the crate README), so the observed order drops to ≈ 0 there.
    pub fn full() -> Self {
        ConductionErf1d {
            length_m: 0.01,
            resolutions: [20, 40],
            end_time_s: 0.05,
            initial_k: 300.0,
            surface_k: 400.0,
            smoothing_ratio: 2.0,
            material: aluminium_like(),
            tolerance: 0.01,
        }
    }
    /// Fast version for the test suite (the same: it takes 0.2 s).
    pub fn fast() -> Self {
        Self::full()
    }

    fn error_at<K: Kernel + Clone>(&self, kernel: &K, n: usize) -> Result<f64, ValidationError> {
        let dx = self.length_m / n as f64;
        let d = Dimension::One;
        let domain = Domain::new(d, Vector3::new(-6.0 * dx, 0.0, 0.0), Vector3::new(self.length_m + dx, 0.0, 0.0));
        let mut s = conduction_solver(kernel, domain, &self.material, dx, self.smoothing_ratio)?;
        let bar = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(self.length_m, 0.0, 0.0) };
        let wall = Shape::Box { min_m: Vector3::new(-4.0 * dx, 0.0, 0.0), max_m: Vector3::zeros() };
        s.add_block(&BlockSpec {
            material: 0,
            shapes: vec![(ShapeOp::Fill, bar)],
            temperature_k: self.initial_k,
            velocity_m_s: Vector3::zeros(),
            wall: false,
            fixed_temperature: false,
        })?;
        s.add_block(&BlockSpec {
            material: 0,
            shapes: vec![(ShapeOp::Fill, wall)],
            temperature_k: self.surface_k,
            velocity_m_s: Vector3::zeros(),
            wall: true,
            fixed_temperature: true,
        })?;
        advance_to(&mut s, self.end_time_s)?;
        let m = &self.material;
        let alpha = m.conductivity_w_m_k / (m.density_kg_m3 * m.specific_heat_j_kg_k);
        let root = 2.0 * (alpha * self.end_time_s).sqrt();
        let p = s.particles();
        Ok(rel_l2((0..p.len()).filter(|&i| !p.is_wall(i)).map(|i| {
            let exact = self.surface_k + (self.initial_k - self.surface_k) * erf(p.position[i].x / root);
            (p.temperature[i] - self.initial_k, exact - self.initial_k)
        })))
    }

    /// Runs both resolutions.
    pub fn run<K: Kernel + Clone>(&self, kernel: &K) -> Result<ValidationResult, ValidationError> {
        check_positive("length_m", self.length_m)?;
        check_positive("end_time_s", self.end_time_s)?;
        check_resolutions(&self.resolutions)?;
        let e0 = self.error_at(kernel, self.resolutions[0])?;
        let e1 = self.error_at(kernel, self.resolutions[1])?;
        let order = (e0 / e1).ln() / (self.resolutions[1] as f64 / self.resolutions[0] as f64).ln();
        Ok(ValidationResult::new(
            "conduction-erf-1d",
            e1,
            self.tolerance,
            "relative L2 of the temperature rise at t_end (fine resolution)",
            vec![("error_coarse".into(), e0), ("error_fine".into(), e1), ("convergence_order".into(), order)],
        ))
    }
}

pub(crate) fn check_resolutions(r: &[usize; 2]) -> Result<(), ValidationError> {
    if r[0] < 4 || r[1] <= r[0] {
        return Err(ValidationError::Parameter {
            field: "resolutions",
            problem: format!("need [coarse, fine] with 4 ≤ coarse < fine, got {r:?}"),
        });
    }
    Ok(())
}

/// Gaussian pulse T = T₀ + ΔT e^(−r²/2s₀²) in a periodic cube of edge L. Exact:
/// T = T₀ + ΔT (s₀²/s²)^(3/2) Σ_images e^(−|x − c − kL|²/2s²), s² = s₀² + 2αt.
/// Error: relative L2 of T − T₀ over the exact rise at `end_time_s`, finest
/// resolution; the order from the two resolutions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaussianPulse3d {
    /// Cube edge L in m.
    pub box_m: f64,
    /// Initial width s₀ in m.
    pub sigma_m: f64,
    /// Particles per edge, coarse then fine.
    pub resolutions: [usize; 2],
    /// End time in s.
    pub end_time_s: f64,
    /// Background T₀ in K.
    pub background_k: f64,
    /// Amplitude ΔT in K.
    pub amplitude_k: f64,
    /// h/dx.
    pub smoothing_ratio: f64,
    /// Constant material.
    pub material: ConstantMaterial,
    /// Tolerance on the relative L2 error.
    pub tolerance: f64,
}

impl GaussianPulse3d {
    /// Full size: 40³ and 60³ particles.
    pub fn full() -> Self {
        GaussianPulse3d {
            box_m: 1e-3,
            sigma_m: 1e-4,
            resolutions: [40, 60],
            end_time_s: 6e-5,
            background_k: 300.0,
            amplitude_k: 500.0,
            smoothing_ratio: 1.5,
            material: aluminium_like(),
            tolerance: 0.01,
        }
    }
    /// Fast version: 20³ and 30³.
    pub fn fast() -> Self {
        GaussianPulse3d { resolutions: [20, 30], ..Self::full() }
    }

    fn error_at<K: Kernel + Clone>(&self, kernel: &K, n: usize) -> Result<f64, ValidationError> {
        let l = self.box_m;
        let dx = l / n as f64;
        let mut domain = Domain::new(Dimension::Three, Vector3::zeros(), Vector3::repeat(l));
        domain.periodic = [true; 3];
        let mut s = conduction_solver(kernel, domain, &self.material, dx, self.smoothing_ratio)?;
        s.add_block(&BlockSpec {
            material: 0,
            shapes: vec![(ShapeOp::Fill, Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::repeat(l) })],
            temperature_k: self.background_k,
            velocity_m_s: Vector3::zeros(),
            wall: false,
            fixed_temperature: false,
        })?;
        let c = Vector3::repeat(0.5 * l);
        let profile = |x: &Vector3<f64>, s2: f64| -> f64 {
            let mut sum = 0.0;
            for kx in -1..=1 {
                for ky in -1..=1 {
                    for kz in -1..=1 {
                        let d = x - c - Vector3::new(kx as f64, ky as f64, kz as f64) * l;
                        sum += (-d.norm_squared() / (2.0 * s2)).exp();
                    }
                }
            }
            sum
        };
        let s02 = self.sigma_m * self.sigma_m;
        let m = self.material.clone();
        {
            let p = s.particles_mut();
            for i in 0..p.len() {
                let t = self.background_k + self.amplitude_k * profile(&p.position[i], s02);
                p.enthalpy[i] = materials::MaterialModel::specific_enthalpy_j_kg(&m, t);
            }
        }
        s.update_thermodynamics();
        advance_to(&mut s, self.end_time_s)?;
        let alpha = m.conductivity_w_m_k / (m.density_kg_m3 * m.specific_heat_j_kg_k);
        let s2 = s02 + 2.0 * alpha * self.end_time_s;
        let amp = self.amplitude_k * (s02 / s2).powf(1.5);
        let p = s.particles();
        Ok(rel_l2((0..p.len()).map(|i| (p.temperature[i] - self.background_k, amp * profile(&p.position[i], s2)))))
    }

    /// Runs both resolutions.
    pub fn run<K: Kernel + Clone>(&self, kernel: &K) -> Result<ValidationResult, ValidationError> {
        check_positive("box_m", self.box_m)?;
        check_positive("sigma_m", self.sigma_m)?;
        check_positive("end_time_s", self.end_time_s)?;
        check_resolutions(&self.resolutions)?;
        let e0 = self.error_at(kernel, self.resolutions[0])?;
        let e1 = self.error_at(kernel, self.resolutions[1])?;
        let order = (e0 / e1).ln() / (self.resolutions[1] as f64 / self.resolutions[0] as f64).ln();
        Ok(ValidationResult::new(
            "gaussian-pulse-3d",
            e1,
            self.tolerance,
            "relative L2 of the temperature rise at t_end (fine resolution)",
            vec![("error_coarse".into(), e0), ("error_fine".into(), e1), ("convergence_order".into(), order)],
        ))
    }
}
