//! Lattice particle generation from boxes, cylinders and spheres with fill/subtract.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::kernel::Dimension;
use crate::particles::MAX_PARTICLES;

/// A solid shape (lengths in m). Boxes are half-open [min, max) so that
/// adjacent boxes on the lattice never share a particle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Shape {
    /// Axis-aligned box.
    Box {
        /// Lower corner in m.
        min_m: Vector3<f64>,
        /// Upper corner in m.
        max_m: Vector3<f64>,
    },
    /// Ball.
    Sphere {
        /// Centre in m.
        centre_m: Vector3<f64>,
        /// Radius in m.
        radius_m: f64,
    },
    /// Finite circular cylinder from `base_m` along `axis_m` (its length is the
    /// cylinder's height).
    Cylinder {
        /// Centre of the base disc in m.
        base_m: Vector3<f64>,
        /// Axis vector in m (direction and height).
        axis_m: Vector3<f64>,
        /// Radius in m.
        radius_m: f64,
    },
}

impl Shape {
    /// Whether `x` is inside (only the first `dim` components are compared).
    pub fn contains(&self, x: &Vector3<f64>, dim: Dimension) -> bool {
        let d = dim.as_usize();
        match self {
            Shape::Box { min_m, max_m } => (0..d).all(|a| x[a] >= min_m[a] && x[a] < max_m[a]),
            Shape::Sphere { centre_m, radius_m } => (0..d).map(|a| (x[a] - centre_m[a]).powi(2)).sum::<f64>() < radius_m * radius_m,
            Shape::Cylinder { base_m, axis_m, radius_m } => {
                let mut r = x - base_m;
                let mut ax = *axis_m;
                for a in d..3 {
                    r[a] = 0.0;
                    ax[a] = 0.0;
                }
                let l2 = ax.norm_squared();
                if l2 == 0.0 {
                    return false;
                }
                let t = r.dot(&ax) / l2;
                (0.0..1.0).contains(&t) && (r - ax * t).norm_squared() < radius_m * radius_m
            }
        }
    }

    /// Axis-aligned bounding box (min, max) in m.
    pub fn bounds(&self) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            Shape::Box { min_m, max_m } => (*min_m, *max_m),
            Shape::Sphere { centre_m, radius_m } => (centre_m.add_scalar(-radius_m), centre_m.add_scalar(*radius_m)),
            Shape::Cylinder { base_m, axis_m, radius_m } => {
                let top = base_m + axis_m;
                (base_m.inf(&top).add_scalar(-radius_m), base_m.sup(&top).add_scalar(*radius_m))
            }
        }
    }

    /// Checks the shape's numbers; the message names the problem.
    pub fn validate(&self) -> Result<(), String> {
        let finite = |v: &Vector3<f64>| v.iter().all(|c| c.is_finite());
        match self {
            Shape::Box { min_m, max_m } => {
                if !finite(min_m) || !finite(max_m) {
                    return Err("box corners must be finite".into());
                }
            }
            Shape::Sphere { centre_m, radius_m } => {
                if !(finite(centre_m) && radius_m.is_finite() && *radius_m > 0.0) {
                    return Err(format!("sphere needs a finite centre and a positive radius (got {radius_m} m)"));
                }
            }
            Shape::Cylinder { base_m, axis_m, radius_m } => {
                if !(finite(base_m) && finite(axis_m) && axis_m.norm() > 0.0 && radius_m.is_finite() && *radius_m > 0.0) {
                    return Err("cylinder needs a finite base, a non-zero axis and a positive radius".into());
                }
            }
        }
        Ok(())
    }
}

/// Whether a shape adds or removes lattice points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeOp {
    /// Add the points inside.
    #[default]
    Fill,
    /// Remove the points inside.
    Subtract,
}

/// The lattice index range [k_lo, k_hi] per axis that [`lattice_points`] scans
/// (the `Fill` shapes' bounding box plus one site); None when there is nothing to
/// scan (no fill shape, dx not positive, or unbounded shapes).
fn lattice_range(dim: Dimension, dx_m: f64, ops: &[(ShapeOp, Shape)]) -> Option<([i64; 3], [i64; 3])> {
    let d = dim.as_usize();
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for (op, s) in ops {
        if *op == ShapeOp::Fill {
            let (a, b) = s.bounds();
            lo = lo.inf(&a);
            hi = hi.sup(&b);
        }
    }
    if dx_m.is_nan() || dx_m <= 0.0 || !lo.iter().take(d).chain(hi.iter().take(d)).all(|v| v.is_finite()) {
        return None;
    }
    let mut k_lo = [0i64; 3];
    let mut k_hi = [0i64; 3];
    for a in 0..d {
        k_lo[a] = (lo[a] / dx_m).floor() as i64 - 1;
        k_hi[a] = (hi[a] / dx_m).ceil() as i64 + 1;
    }
    Some((k_lo, k_hi))
}

/// The number of lattice sites [`lattice_points`] tests for these shapes (an upper
/// bound on the points it returns; the scan's cost is proportional to it), as f64
/// so that a mistyped spacing cannot overflow it.
///
/// ```
/// use sph_core::geometry::{lattice_sites_scanned, Shape, ShapeOp};
/// use sph_core::kernel::Dimension;
/// use sph_core::nalgebra::Vector3;
/// let b = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(1.0, 1.0, 1.0) };
/// // k = −1 … 11 per axis: the box's 10 sites (k = 0 … 9) and the scan's margins
/// // floor(0/dx) − 1 and ceil(1/dx) + 1: 13³.
/// assert_eq!(lattice_sites_scanned(Dimension::Three, 0.1, &[(ShapeOp::Fill, b.clone())]), 2197.0);
/// // A spacing of 1 nm over the same metre cube: ~1e27 sites.
/// assert!(lattice_sites_scanned(Dimension::Three, 1e-9, &[(ShapeOp::Fill, b)]) > 1e26);
/// ```
pub fn lattice_sites_scanned(dim: Dimension, dx_m: f64, ops: &[(ShapeOp, Shape)]) -> f64 {
    lattice_range(dim, dx_m, ops).map_or(0.0, |(lo, hi)| (0..3).map(|a| (hi[a] - lo[a] + 1) as f64).product())
}

/// Refuses a lattice scan that could not be stored: the solver indexes particles
/// by `u32` ([`MAX_PARTICLES`]), and a mistyped spacing would otherwise scan for
/// hours or exhaust the memory before failing. `existing` particles are already
/// held. The error text names the site count and the spacing.
///
/// ```
/// use sph_core::geometry::{check_lattice_size, Shape, ShapeOp};
/// use sph_core::kernel::Dimension;
/// use sph_core::nalgebra::Vector3;
/// let b = [(ShapeOp::Fill, Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(8e-4, 4e-4, 5e-4) })];
/// assert!(check_lattice_size(Dimension::Three, 20e-6, &b, 0).is_ok());
/// // 0.1 µm instead of 10 µm: ~1.6e11 sites.
/// let e = check_lattice_size(Dimension::Three, 0.1e-6, &b, 0).unwrap_err();
/// assert!(e.contains("lattice sites") && e.contains("1e-7 m"), "{e}");
/// ```
pub fn check_lattice_size(dim: Dimension, dx_m: f64, ops: &[(ShapeOp, Shape)], existing: usize) -> Result<(), String> {
    let sites = lattice_sites_scanned(dim, dx_m, ops);
    let room = MAX_PARTICLES.saturating_sub(existing) as f64;
    if sites > room {
        return Err(format!(
            "the shapes' bounding box holds {sites:.3e} lattice sites at dx = {dx_m:e} m, more than the {room:.3e} particles \
             the solver can still index (at most {MAX_PARTICLES} in all); check the particle spacing and the shape sizes"
        ));
    }
    Ok(())
}

/// Lattice points x = (k + ½) dx (k integer, per simulated axis) inside the
/// union of the `Fill` shapes minus the `Subtract` shapes, applied in order
/// (a later fill can add back what an earlier subtract removed).
///
/// ```
/// use sph_core::geometry::{lattice_points, Shape, ShapeOp};
/// use sph_core::kernel::Dimension;
/// use sph_core::nalgebra::Vector3;
/// let outer = Shape::Box { min_m: Vector3::new(-0.3, -0.3, 0.0), max_m: Vector3::new(1.3, 1.3, 0.0) };
/// let inner = Shape::Box { min_m: Vector3::new(0.0, 0.0, 0.0), max_m: Vector3::new(1.0, 1.0, 0.0) };
/// let shell = lattice_points(Dimension::Two, 0.1, &[(ShapeOp::Fill, outer), (ShapeOp::Subtract, inner)]);
/// assert_eq!(shell.len(), 16 * 16 - 10 * 10);
/// ```
pub fn lattice_points(dim: Dimension, dx_m: f64, ops: &[(ShapeOp, Shape)]) -> Vec<Vector3<f64>> {
    let Some((k_lo, k_hi)) = lattice_range(dim, dx_m, ops) else {
        return Vec::new();
    };
    let d = dim.as_usize();
    let mut out = Vec::new();
    for kz in k_lo[2]..=k_hi[2] {
        for ky in k_lo[1]..=k_hi[1] {
            for kx in k_lo[0]..=k_hi[0] {
                let k = [kx, ky, kz];
                let mut x = Vector3::zeros();
                for a in 0..d {
                    x[a] = (k[a] as f64 + 0.5) * dx_m;
                }
                let mut inside = false;
                for (op, s) in ops {
                    if s.contains(&x, dim) {
                        inside = *op == ShapeOp::Fill;
                    }
                }
                if inside {
                    out.push(x);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn sphere_and_cylinder_volumes_converge() {
        // Lattice counting error is a surface effect O(dx/R): 1.3 % at R/dx = 15, so use R/dx = 30.
        let dx = 0.01;
        let s = Shape::Sphere { centre_m: Vector3::new(0.5, 0.5, 0.5), radius_m: 0.3 };
        let n = lattice_points(Dimension::Three, dx, &[(ShapeOp::Fill, s)]).len() as f64;
        let v_exact = 4.0 / 3.0 * PI * 0.027;
        assert!((n * dx.powi(3) - v_exact).abs() / v_exact < 0.01, "sphere volume within 1 %: {} vs {v_exact}", n * dx.powi(3));
        let c = Shape::Cylinder { base_m: Vector3::new(0.5, 0.5, 0.1), axis_m: Vector3::new(0.0, 0.0, 0.6), radius_m: 0.25 };
        let n = lattice_points(Dimension::Three, dx, &[(ShapeOp::Fill, c)]).len() as f64;
        let v_exact = PI * 0.0625 * 0.6;
        assert!((n * dx.powi(3) - v_exact).abs() / v_exact < 0.01, "cylinder volume within 1 %");
    }
}
