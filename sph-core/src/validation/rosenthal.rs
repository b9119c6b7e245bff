//! Rosenthal's moving point source on a thick plate (conduction only).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::conduction::{advance_to, conduction_solver};
use super::{ConstantMaterial, ValidationError, ValidationResult, check_positive};
use crate::domain::Domain;
use crate::geometry::{Shape, ShapeOp};
use crate::heat_source::GaussianVolumeSource;
use crate::kernel::{Dimension, Kernel};
use crate::solver::BlockSpec;

/// Source of power q on the adiabatic top (z = 0) of a thick plate, moving along +x at v:
/// T = T₀ + q/(2πkR) exp[−v(ξ + R)/(2α)], ξ = x − vt, R = √(ξ² + y² + z²).
/// SPH: a block with fixed-T₀ wall layers at the sides and bottom (where the exact
/// solution is within a few K of T₀), a Gaussian volume source of σ = `source_sigma_dx`·dx
/// centred on the surface (its in-material half receives all the power). The
/// melting isotherm T_m (no latent heat: conduction only) is compared in the
/// moving frame on the particle row/plane nearest to the axis/surface (y = dx/2,
/// z = −dx/2), crossings found by linear interpolation between particles; the
/// exact isotherm is evaluated on the same line/plane. Error: the larger of the
/// relative length and width errors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RosenthalThickPlate {
    /// Particle spacing in m.
    pub particle_spacing_m: f64,
    /// Block length, half-width and depth in particle spacings.
    pub block_dx: [usize; 3],
    /// Source start x in particle spacings.
    pub start_dx: f64,
    /// Distance travelled before the comparison, in particle spacings.
    pub travel_dx: f64,
    /// Absorbed power q in W.
    pub power_w: f64,
    /// Travel speed v in m/s.
    pub speed_m_s: f64,
    /// Gaussian σ of the source in particle spacings.
    pub source_sigma_dx: f64,
    /// Initial and far-field temperature T₀ in K.
    pub ambient_k: f64,
    /// Isotherm temperature T_m in K.
    pub isotherm_k: f64,
    /// ρ in kg/m³.
    pub density_kg_m3: f64,
    /// k in W/(m K).
    pub conductivity_w_m_k: f64,
    /// c in J/(kg K).
    pub specific_heat_j_kg_k: f64,
    /// h/dx.
    pub smoothing_ratio: f64,
    /// Tolerance on the relative length/width error.
    pub tolerance: f64,
}

impl RosenthalThickPlate {
    /// Full size: dx = 40 µm.
    pub fn full() -> Self {
        RosenthalThickPlate {
            particle_spacing_m: 4e-5,
            block_dx: [90, 24, 20],
            start_dx: 8.0,
            travel_dx: 70.0,
            power_w: 226.0,
            speed_m_s: 0.1,
            source_sigma_dx: 1.0,
            ambient_k: 300.0,
            isotherm_k: 1300.0,
            density_kg_m3: 3000.0,
            conductivity_w_m_k: 30.0,
            specific_heat_j_kg_k: 1000.0,
            smoothing_ratio: 1.5,
            tolerance: 0.05,
        }
    }
    /// Fast version: dx = 75 µm (pool ≈ 18 × 10 particles).
    pub fn fast() -> Self {
        RosenthalThickPlate { particle_spacing_m: 7.5e-5, block_dx: [48, 13, 11], start_dx: 5.0, travel_dx: 37.0, ..Self::full() }
    }

    fn exact(&self, xi: f64, y: f64, z: f64) -> f64 {
        let alpha = self.conductivity_w_m_k / (self.density_kg_m3 * self.specific_heat_j_kg_k);
        let r = (xi * xi + y * y + z * z).sqrt().max(1e-12);
        self.ambient_k
            + self.power_w / (2.0 * std::f64::consts::PI * self.conductivity_w_m_k * r) * (-self.speed_m_s * (xi + r) / (2.0 * alpha)).exp()
    }

    /// Exact isotherm length and width on the line y = y0, z = z0 and in the plane z = z0.
    fn exact_size(&self, y0: f64, z0: f64) -> (f64, f64) {
        let tm = self.isotherm_k;
        let root = |f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64| {
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if (f(m) - tm) * (f(a) - tm) <= 0.0 {
                    b = m;
                } else {
                    a = m;
                }
            }
            0.5 * (a + b)
        };
        let big = 1.0;
        // Hottest point of the line is near ξ = 0; search either side.
        let front = root(&|x| self.exact(x, y0, z0), 0.0, big);
        let rear = root(&|x| self.exact(x, y0, z0), -big, 0.0);
        let mut half_width: f64 = 0.0;
        let n = 4000;
        for k in 0..=n {
            let xi = rear + (front - rear) * k as f64 / n as f64;
            if self.exact(xi, 0.0, z0) > tm {
                half_width = half_width.max(root(&|y| self.exact(xi, y, z0), 0.0, big));
            }
        }
        (front - rear, 2.0 * half_width)
    }

    /// Runs the case.
    pub fn run<K: Kernel + Clone>(&self, kernel: &K) -> Result<ValidationResult, ValidationError> {
        for (f, v) in [
            ("particle_spacing_m", self.particle_spacing_m),
            ("power_w", self.power_w),
            ("speed_m_s", self.speed_m_s),
            ("density_kg_m3", self.density_kg_m3),
            ("conductivity_w_m_k", self.conductivity_w_m_k),
            ("specific_heat_j_kg_k", self.specific_heat_j_kg_k),
            ("source_sigma_dx", self.source_sigma_dx),
        ] {
            check_positive(f, v)?;
        }
        if self.isotherm_k <= self.ambient_k {
            return Err(ValidationError::Parameter { field: "isotherm_k", problem: "must exceed ambient_k".into() });
        }
        let dx = self.particle_spacing_m;
        let [nx, ny, nz] = self.block_dx.map(|n| n as f64);
        if self.start_dx + self.travel_dx >= nx {
            return Err(ValidationError::Parameter {
                field: "travel_dx",
                problem: "start_dx + travel_dx must stay inside the block length".into(),
            });
        }
        let (lx, hy, dz) = (nx * dx, ny * dx, nz * dx);
        let wall = 3.0 * dx;
        let domain =
            Domain::new(Dimension::Three, Vector3::new(-dx, -hy - wall - dx, -dz - wall - dx), Vector3::new(lx + dx, hy + wall + dx, dx));
        let m = ConstantMaterial::solid(self.density_kg_m3, self.conductivity_w_m_k, self.specific_heat_j_kg_k);
        let mut s = conduction_solver(kernel, domain, &m, dx, self.smoothing_ratio)?;
        let plate = Shape::Box { min_m: Vector3::new(0.0, -hy, -dz), max_m: Vector3::new(lx, hy, 0.0) };
        let outer = Shape::Box { min_m: Vector3::new(0.0, -hy - wall, -dz - wall), max_m: Vector3::new(lx, hy + wall, 0.0) };
        s.add_block(&BlockSpec {
            material: 0,
            shapes: vec![(ShapeOp::Fill, plate.clone())],
            temperature_k: self.ambient_k,
            velocity_m_s: Vector3::zeros(),
            wall: false,
            fixed_temperature: false,
        })?;
        s.add_block(&BlockSpec {
            material: 0,
            shapes: vec![(ShapeOp::Fill, outer), (ShapeOp::Subtract, plate)],
            temperature_k: self.ambient_k,
            velocity_m_s: Vector3::zeros(),
            wall: true,
            fixed_temperature: true,
        })?;
        let x0 = self.start_dx * dx;
        let v = self.speed_m_s;
        s.add_heat_source(Box::new(GaussianVolumeSource::new(
            self.power_w,
            self.source_sigma_dx * dx,
            Vector3::new(x0, 0.0, 0.0),
            Vector3::new(v, 0.0, 0.0),
        )));
        let t_end = self.travel_dx * dx / v;
        advance_to(&mut s, t_end)?;
        let xs = x0 + v * t_end;
        let p = s.particles();
        let tm = self.isotherm_k;
        // Top layer (z = −dx/2), rows y = (j + ½) dx, j ≥ 0; columns by x index.
        let ncol = self.block_dx[0];
        let nrow = self.block_dx[1];
        let mut grid = vec![f64::NAN; ncol * nrow];
        for i in 0..p.len() {
            let x = p.position[i];
            if p.is_wall(i) || (x.z + 0.5 * dx).abs() > 0.25 * dx || x.y < 0.0 {
                continue;
            }
            let (ci, rj) = ((x.x / dx).floor() as usize, (x.y / dx).floor() as usize);
            if ci < ncol && rj < nrow {
                grid[rj * ncol + ci] = p.temperature[i];
            }
        }
        let cross = |a: f64, b: f64, ta: f64, tb: f64| a + (tm - ta) / (tb - ta) * (b - a);
        let xc = |ci: usize| (ci as f64 + 0.5) * dx;
        // Length along row 0.
        let row = &grid[..ncol];
        let hot: Vec<usize> = (0..ncol).filter(|&c| row[c] > tm).collect();
        let (Some(&first), Some(&last)) = (hot.first(), hot.last()) else {
            return Ok(ValidationResult::new("rosenthal-thick-plate", f64::INFINITY, self.tolerance, "no melting isotherm found", vec![]));
        };
        if first == 0 || last + 1 >= ncol {
            return Err(ValidationError::Parameter {
                field: "block_dx",
                problem: "the isotherm reaches the block end; lengthen the block".into(),
            });
        }
        let rear = cross(xc(first - 1), xc(first), row[first - 1], row[first]);
        let front = cross(xc(last), xc(last + 1), row[last], row[last + 1]);
        let length = front - rear;
        // Half-width: for each column, the crossing between rows.
        let mut half: f64 = 0.0;
        for c in first..=last {
            let mut j = 0;
            while j + 1 < nrow && grid[(j + 1) * ncol + c] > tm {
                j += 1;
            }
            if j + 1 >= nrow {
                return Err(ValidationError::Parameter {
                    field: "block_dx",
                    problem: "the isotherm reaches the side walls; widen the block".into(),
                });
            }
            let (y0, y1) = ((j as f64 + 0.5) * dx, (j as f64 + 1.5) * dx);
            half = half.max(cross(y0, y1, grid[j * ncol + c], grid[(j + 1) * ncol + c]));
        }
        let width = 2.0 * half;
        let (len_ex, wid_ex) = self.exact_size(0.5 * dx, -0.5 * dx);
        let e_len = (length - len_ex).abs() / len_ex;
        let e_wid = (width - wid_ex).abs() / wid_ex;
        Ok(ValidationResult::new(
            "rosenthal-thick-plate",
            e_len.max(e_wid),
            self.tolerance,
            "max of the relative length and width errors of the T_m isotherm in the moving frame",
            vec![
                ("length_m".into(), length),
                ("length_exact_m".into(), len_ex),
                ("width_m".into(), width),
                ("width_exact_m".into(), wid_ex),
                ("front_from_source_m".into(), front - xs),
                ("source_x_m".into(), xs),
            ],
        ))
    }
}
