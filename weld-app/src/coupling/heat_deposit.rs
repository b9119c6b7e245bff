//! Heat-source particles: the power absorbed on each capillary triangle is
//! placed at the triangle centre and spread into the SPH particles within the
//! kernel support,
//!
//! P_j = Σ_s P_s · W(|x_j − c_s|, h) V_j / Σ_k W(|x_k − c_s|, h) V_k,
//!
//! so that Σ_j P_j = Σ_s P_s (to rounding). A source with no particle inside the
//! support (a triangle floating away from the metal) gives its power to the
//! nearest particle, so nothing is lost. Both passes are parallel (rayon) and
//! deterministic: pass 1 computes each source's normalisation, pass 2 gathers,
//! for each particle, the sources around it in a fixed order.

use nalgebra::Point3;
use rayon::prelude::*;

use super::cell_grid::CellGrid;

/// One heat-source particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerSource {
    /// Position (triangle centre) in m.
    pub position_m: Point3<f64>,
    /// Power in W (≥ 0).
    pub power_w: f64,
}

/// Reusable buffers: no allocation after the first call of a given size.
#[derive(Clone, Debug, Default)]
pub struct DepositWorkspace {
    particle_grid: CellGrid,
    source_grid: CellGrid,
    source_positions: Vec<Point3<f64>>,
    /// Σ_k W V_k per source (0 → nearest-particle fallback).
    norm: Vec<f64>,
    /// Fallback target per source (usize::MAX when the kernel sum is used).
    nearest: Vec<usize>,
}

/// What went wrong with the inputs of a deposit.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DepositError {
    /// Sources but no particles to receive their power.
    #[error("{0} W of absorbed power but no SPH particles to receive it")]
    NoParticles(f64),
    /// `volumes_m3` does not match `positions_m`.
    #[error("{volumes} particle volumes for {positions} particle positions")]
    LengthMismatch {
        /// Positions.
        positions: usize,
        /// Volumes.
        volumes: usize,
    },
    /// A negative, NaN or infinite source power.
    #[error("heat source {index} has invalid power {power_w} W")]
    BadPower {
        /// Source index.
        index: usize,
        /// The value.
        power_w: f64,
    },
}

/// Spreads `sources` over the particles: writes the power received by each
/// particle (W) into `power_w` (resized to the particle count).
///
/// `weight(r)` is the kernel W(r, h) (any positive function vanishing beyond
/// `support_radius_m`); `volumes_m3` are the particle volumes m/ρ.
///
/// ```
/// use nalgebra::Point3;
/// use weld_app::coupling::heat_deposit::{deposit_power, DepositWorkspace, PowerSource};
/// let particles = vec![Point3::new(0.0, 0.0, 0.0), Point3::new(1e-5, 0.0, 0.0)];
/// let mut out = Vec::new();
/// let src = [PowerSource { position_m: Point3::new(2e-6, 0.0, 0.0), power_w: 3.0 }];
/// deposit_power(&src, &particles, &[1e-15, 1e-15], 2e-5, |r| (1.0 - r / 2e-5).max(0.0), &mut out, &mut DepositWorkspace::default()).unwrap();
/// assert!((out.iter().sum::<f64>() - 3.0).abs() < 1e-15);
/// assert!(out[0] > out[1]);
/// ```
pub fn deposit_power(
    sources: &[PowerSource],
    positions_m: &[Point3<f64>],
    volumes_m3: &[f64],
    support_radius_m: f64,
    weight: impl Fn(f64) -> f64 + Sync,
    power_w: &mut Vec<f64>,
    ws: &mut DepositWorkspace,
) -> Result<(), DepositError> {
    if volumes_m3.len() != positions_m.len() {
        return Err(DepositError::LengthMismatch { positions: positions_m.len(), volumes: volumes_m3.len() });
    }
    if let Some((index, s)) = sources.iter().enumerate().find(|(_, s)| !(s.power_w.is_finite() && s.power_w >= 0.0)) {
        return Err(DepositError::BadPower { index, power_w: s.power_w });
    }
    power_w.clear();
    power_w.resize(positions_m.len(), 0.0);
    if sources.is_empty() {
        return Ok(());
    }
    if positions_m.is_empty() {
        return Err(DepositError::NoParticles(sources.iter().map(|s| s.power_w).sum()));
    }
    let r2 = support_radius_m * support_radius_m;
    ws.particle_grid.build(positions_m, support_radius_m);
    ws.source_positions.clear();
    ws.source_positions.extend(sources.iter().map(|s| s.position_m));
    ws.source_grid.build(&ws.source_positions, support_radius_m);

    // Pass 1: normalisation of every source (parallel over sources).
    let grid = &ws.particle_grid;
    ws.norm.clear();
    ws.norm.resize(sources.len(), 0.0);
    ws.nearest.clear();
    ws.nearest.resize(sources.len(), usize::MAX);
    ws.norm.par_iter_mut().zip(ws.nearest.par_iter_mut()).zip(sources.par_iter()).for_each(|((norm, nearest), s)| {
        let mut sum = 0.0;
        grid.for_each_candidate(&s.position_m, support_radius_m, |j| {
            let d2 = (positions_m[j] - s.position_m).norm_squared();
            if d2 < r2 {
                sum += weight(d2.sqrt()) * volumes_m3[j];
            }
        });
        *norm = sum;
        if sum <= 0.0 {
            // nearest particle, ties to the lower index
            let mut best = (f64::INFINITY, usize::MAX);
            for (j, p) in positions_m.iter().enumerate() {
                let d2 = (p - s.position_m).norm_squared();
                if d2 < best.0 {
                    best = (d2, j);
                }
            }
            *nearest = best.1;
        }
    });

    // Pass 2: gather per particle (parallel over particles, fixed source order).
    let (sgrid, norm) = (&ws.source_grid, &ws.norm);
    power_w.par_iter_mut().enumerate().for_each(|(j, pj)| {
        let mut acc = 0.0;
        sgrid.for_each_candidate(&positions_m[j], support_radius_m, |s| {
            if norm[s] > 0.0 {
                let d2 = (positions_m[j] - sources[s].position_m).norm_squared();
                if d2 < r2 {
                    acc += sources[s].power_w * weight(d2.sqrt()) * volumes_m3[j] / norm[s];
                }
            }
        });
        *pj = acc;
    });
    for (s, &j) in ws.nearest.iter().enumerate() {
        if j != usize::MAX {
            power_w[j] += sources[s].power_w;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice(n: usize, dx: f64) -> Vec<Point3<f64>> {
        let mut v = Vec::new();
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    v.push(Point3::new(i as f64 * dx, j as f64 * dx, -(k as f64) * dx));
                }
            }
        }
        v
    }

    fn wendland(r: f64, h: f64) -> f64 {
        let q = r / h;
        if q >= 2.0 { 0.0 } else { (1.0 - 0.5 * q).powi(4) * (2.0 * q + 1.0) * 21.0 / (16.0 * std::f64::consts::PI * h * h * h) }
    }

    #[test]
    fn total_power_is_conserved_to_rounding_and_is_thread_count_independent() {
        let dx = 2e-5;
        let h = 1.2 * dx;
        let pts = lattice(12, dx);
        let vol = vec![dx * dx * dx; pts.len()];
        // sources on the top face, one far away (fallback to nearest)
        let mut sources: Vec<PowerSource> = (0..40)
            .map(|i| PowerSource { position_m: Point3::new(1e-5 + 5.3e-6 * i as f64, 1.1e-4, 0.3e-5), power_w: 0.5 + 0.01 * i as f64 })
            .collect();
        sources.push(PowerSource { position_m: Point3::new(0.0, 0.0, 1.0), power_w: 7.0 });
        let total: f64 = sources.iter().map(|s| s.power_w).sum();
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut out = Vec::new();
                deposit_power(&sources, &pts, &vol, 2.0 * h, |r| wendland(r, h), &mut out, &mut DepositWorkspace::default()).unwrap();
                out
            })
        };
        let one = run(1);
        let two = run(2);
        assert_eq!(one.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), two.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
        let deposited: f64 = one.iter().sum();
        assert!((deposited - total).abs() <= 1e-12 * total, "{deposited} vs {total}");
        // the far source went to the nearest particle: the lattice corner (0, 0, 0)
        assert!(one[0] >= 7.0);
        // nothing deposited deeper than the support below the top surface
        for (p, q) in pts.iter().zip(&one) {
            if p.z < -2.0 * h - dx {
                assert_eq!(*q, 0.0);
            }
        }
    }

    #[test]
    fn bad_inputs_are_rejected() {
        let pts = lattice(2, 1e-5);
        let mut out = Vec::new();
        let mut ws = DepositWorkspace::default();
        let bad = [PowerSource { position_m: Point3::origin(), power_w: -1.0 }];
        assert!(matches!(
            deposit_power(&bad, &pts, &[1.0; 8], 1e-5, |_| 1.0, &mut out, &mut ws),
            Err(DepositError::BadPower { index: 0, .. })
        ));
        let ok = [PowerSource { position_m: Point3::origin(), power_w: 1.0 }];
        assert!(matches!(deposit_power(&ok, &[], &[], 1e-5, |_| 1.0, &mut out, &mut ws), Err(DepositError::NoParticles(_))));
        assert!(matches!(deposit_power(&ok, &pts, &[1.0; 3], 1e-5, |_| 1.0, &mut out, &mut ws), Err(DepositError::LengthMismatch { .. })));
    }
}
