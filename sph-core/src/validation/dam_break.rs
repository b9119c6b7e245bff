//! 2D dam break against the surge-front measurements of Martin & Moyce (1952).

use std::sync::Arc;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::conduction::advance_to;
use super::{ConstantMaterial, ValidationError, ValidationResult, check_positive};
use crate::config::{DensityDiffusion, SolverConfig};
use crate::domain::Domain;
use crate::geometry::{Shape, ShapeOp};
use crate::kernel::{Dimension, Kernel};
use crate::solver::{BlockSpec, MaterialSlot, Solver};
use crate::tait_eos::TaitEos;

/// Martin & Moyce (1952), n² = 2, a = 2.25 in, their Fig. 3: (T = t√(2g/a), Z = x_front/a),
/// the points with T ≤ 2.6 (as digitised in PySPH's `db_exp_data.py`).
pub const MARTIN_MOYCE_N2_2: [[f64; 2]; 4] = [[0.832, 1.217], [1.219, 1.474], [1.997, 2.292], [2.547, 2.995]];

/// Water column of width a and height 2a at the left wall of a tank of length
/// `tank_length_factor`·a (walls: three particle layers). The front is the
/// largest x of the fluid particles plus dx/2 (the particle's extent).
/// Error: the largest |Z − Z_exp|/Z_exp over the measurement points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamBreak {
    /// Column width a in m.
    pub column_width_m: f64,
    /// Particles across a.
    pub particles_across: usize,
    /// Tank length in units of a.
    pub tank_length_factor: f64,
    /// g in m/s².
    pub gravity_m_s2: f64,
    /// c₀ in m/s.
    pub sound_speed_m_s: f64,
    /// Water viscosity in Pa s.
    pub viscosity_pa_s: f64,
    /// Measurement points [T, Z].
    pub measurements: Vec<[f64; 2]>,
    /// h/dx.
    pub smoothing_ratio: f64,
    /// Tolerance on the relative front error.
    pub tolerance: f64,
}

impl DamBreak {
    /// Full size: 40 particles across a = 0.1 m.
    pub fn full() -> Self {
        DamBreak {
            column_width_m: 0.1,
            particles_across: 40,
            tank_length_factor: 4.0,
            gravity_m_s2: 9.81,
            sound_speed_m_s: 20.0,
            viscosity_pa_s: 1e-3,
            measurements: MARTIN_MOYCE_N2_2.to_vec(),
            smoothing_ratio: 1.3,
            tolerance: 0.05,
        }
    }
    /// Fast version: 20 particles across.
    pub fn fast() -> Self {
        DamBreak { particles_across: 20, ..Self::full() }
    }

    /// Runs the case.
    pub fn run<K: Kernel + Clone>(&self, kernel: &K) -> Result<ValidationResult, ValidationError> {
        check_positive("column_width_m", self.column_width_m)?;
        check_positive("gravity_m_s2", self.gravity_m_s2)?;
        check_positive("sound_speed_m_s", self.sound_speed_m_s)?;
        if self.tank_length_factor < 2.0 || self.particles_across < 8 {
            return Err(ValidationError::Parameter {
                field: "tank_length_factor",
                problem: "need a tank ≥ 2a and ≥ 8 particles across".into(),
            });
        }
        let a = self.column_width_m;
        let dx = a / self.particles_across as f64;
        let len = self.tank_length_factor * a;
        let wall = 3.0 * dx;
        let domain = Domain::new(Dimension::Two, Vector3::new(-wall - dx, -wall - dx, 0.0), Vector3::new(len + wall + dx, 10.0 * a, 0.0));
        let mut cfg = SolverConfig::new(domain);
        cfg.heat = false;
        cfg.gravity_m_s2 = Vector3::new(0.0, -self.gravity_m_s2, 0.0);
        cfg.density_diffusion = DensityDiffusion::Fourtakas { delta: 0.1 };
        let eos = TaitEos { sound_speed_m_s: self.sound_speed_m_s, gamma: 7.0, reference_density_kg_m3: Some(1000.0) };
        let slot = MaterialSlot { model: Arc::new(ConstantMaterial::liquid(1000.0, self.viscosity_pa_s)), eos };
        let mut s = Solver::new(kernel.clone(), cfg, vec![slot], dx, self.smoothing_ratio)?;
        let column = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(a, 2.0 * a, 0.0) };
        let tank = Shape::Box { min_m: Vector3::new(-wall, -wall, 0.0), max_m: Vector3::new(len + wall, 3.0 * a, 0.0) };
        let inside = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(len, 3.0 * a, 0.0) };
        s.add_block(&BlockSpec {
            material: 0,
            shapes: vec![(ShapeOp::Fill, column)],
            temperature_k: 293.15,
            velocity_m_s: Vector3::zeros(),
            wall: false,
            fixed_temperature: false,
        })?;
        s.add_block(&BlockSpec {
            material: 0,
            shapes: vec![(ShapeOp::Fill, tank), (ShapeOp::Subtract, inside)],
            temperature_k: 293.15,
            velocity_m_s: Vector3::zeros(),
            wall: true,
            fixed_temperature: false,
        })?;
        // Hydrostatic start (the column is held by a gate until t = 0).
        {
            let p = s.particles_mut();
            for i in 0..p.len() {
                let depth = (2.0 * a - p.position[i].y).max(0.0);
                let rho = eos.density_kg_m3(1000.0 * self.gravity_m_s2 * depth, 1000.0);
                p.density[i] = rho;
                p.mass[i] = rho * dx * dx;
            }
        }
        s.update_thermodynamics();
        let scale = (2.0 * self.gravity_m_s2 / a).sqrt();
        let mut pts = self.measurements.clone();
        pts.sort_by(|x, y| x[0].total_cmp(&y[0]));
        let mut worst: f64 = 0.0;
        let mut details = Vec::new();
        for [t_star, z_exp] in pts {
            if !(t_star > 0.0 && z_exp > 0.0) {
                return Err(ValidationError::Parameter { field: "measurements", problem: format!("[{t_star}, {z_exp}] must be positive") });
            }
            advance_to(&mut s, t_star / scale)?;
            let p = s.particles();
            let front = (0..p.len()).filter(|&i| !p.is_wall(i)).map(|i| p.position[i].x).fold(f64::NEG_INFINITY, f64::max) + 0.5 * dx;
            let z = front / a;
            details.push((format!("z_at_T_{t_star}"), z));
            worst = worst.max((z - z_exp).abs() / z_exp);
        }
        Ok(ValidationResult::new(
            "dam-break",
            worst,
            self.tolerance,
            "max relative surge-front error vs Martin & Moyce (1952), T ≤ 2.6",
            details,
        ))
    }
}
