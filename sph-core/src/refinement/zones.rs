//! Nested refinement zones that move with the laser, and the level hierarchy
//! (spacing and smoothing length 2^k times those of level 0).

use nalgebra::Vector3;

use super::config::{RefinementConfig, RefinementConfigError, ZoneShape};
use crate::kernel::Dimension;

/// The level hierarchy and the moving zones of a validated [`RefinementConfig`].
///
/// A lattice cell of level k with centre c is the cube c ± dx_k/2 (dx_k = 2^k dx₀).
/// A level-k particle (k ≥ 1) **splits** when its cell intersects zone k − 1;
/// 2^d level-k siblings **merge** when their parent cell (level k + 1) stays
/// clear of zone k enlarged by `merge_hysteresis · dx_{k+1}`. The lattices of
/// all levels share the origin 0: level-k sites are (i + ½) dx_k, so the 2^d
/// daughters of a site are sites of level k − 1.
///
/// ```
/// use sph_core::refinement::{RefinementConfig, RefinementZones, ZoneShape};
/// use sph_core::kernel::Dimension;
/// use sph_core::nalgebra::Vector3;
/// let cfg = RefinementConfig {
///     enabled: true, finest_spacing_m: 1e-5, levels: 2,
///     zones: vec![ZoneShape::Box { min_offset_m: Vector3::repeat(-1e-4), max_offset_m: Vector3::repeat(1e-4) }],
///     reference_point_m: Vector3::zeros(), velocity_m_s: Vector3::new(1.0, 0.0, 0.0),
///     interval_steps: 1, merge_hysteresis: 0.5, grading_width: 0.0, allow_molten: false,
/// };
/// let z = RefinementZones::new(&cfg, 1.3, Dimension::Three).unwrap();
/// // At t = 1 ms the zone is centred at x = 1 mm.
/// assert_eq!(z.required_level(&Vector3::new(1e-3, 0.0, 0.0), 1, 1e-3), 0);
/// assert_eq!(z.required_level(&Vector3::zeros(), 1, 1e-3), 1);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct RefinementZones {
    config: RefinementConfig,
    smoothing_ratio: f64,
    dim: Dimension,
}

impl RefinementZones {
    /// Validates `config`; `smoothing_ratio` is h/dx (the same on every level).
    pub fn new(config: &RefinementConfig, smoothing_ratio: f64, dim: Dimension) -> Result<Self, RefinementConfigError> {
        config.validate()?;
        if !(smoothing_ratio.is_finite() && smoothing_ratio > 0.0) {
            return Err(RefinementConfigError::Invalid {
                field: "smoothing_ratio".into(),
                problem: format!("h/dx must be positive, got {smoothing_ratio}"),
            });
        }
        Ok(RefinementZones { config: config.clone(), smoothing_ratio, dim })
    }

    /// The configuration.
    pub fn config(&self) -> &RefinementConfig {
        &self.config
    }
    /// Number of levels.
    pub fn levels(&self) -> usize {
        self.config.levels
    }
    /// Spatial dimension.
    pub fn dim(&self) -> Dimension {
        self.dim
    }
    /// Lattice spacing of `level` in m.
    #[inline]
    pub fn spacing_m(&self, level: usize) -> f64 {
        self.config.spacing_m(level)
    }
    /// Smoothing length of `level` in m.
    #[inline]
    pub fn smoothing_length_m(&self, level: usize) -> f64 {
        self.smoothing_ratio * self.spacing_m(level)
    }

    /// The level whose ungraded smoothing length is `h_m` (relative tolerance
    /// 1 %), or `None` if `h_m` is not on the hierarchy. The refiner itself uses
    /// [`level_of_volume`](Self::level_of_volume).
    #[inline]
    pub fn level_of(&self, h_m: f64) -> Option<usize> {
        let r = h_m / self.smoothing_length_m(0);
        if !(r.is_finite() && r > 0.5) {
            return None;
        }
        let k = r.log2().round();
        if !(0.0..self.config.levels as f64).contains(&k) {
            return None;
        }
        let k = k as usize;
        ((r / (1u64 << k) as f64 - 1.0).abs() < 1e-2).then_some(k)
    }

    /// The level of a particle of volume `volume_m3` = m/ρ (its lattice cell
    /// dx_k^d; accepted within a factor 2^(±d/4), so thermal expansion and
    /// compression never change the level), or `None` if off the hierarchy.
    /// Levels are identified by volume, not by h, because h is graded near
    /// level boundaries ([`RefinementConfig::grading_width`]).
    #[inline]
    pub fn level_of_volume(&self, volume_m3: f64) -> Option<usize> {
        let d = self.dim.as_usize() as f64;
        let r = volume_m3.powf(1.0 / d) / self.spacing_m(0);
        if !(r.is_finite() && r > 0.0) {
            return None;
        }
        let l = r.log2();
        let k = l.round();
        ((l - k).abs() < 0.25 && (0.0..self.config.levels as f64).contains(&k)).then_some(k as usize)
    }

    /// Whether the cube `centre ± half_m` meets zone `k` enlarged by `margin_m`
    /// at time `time_s` (only the simulated axes are compared).
    pub fn cell_meets_zone(&self, k: usize, centre: &Vector3<f64>, half_m: f64, margin_m: f64, time_s: f64) -> bool {
        let rp = self.config.reference_at(time_s);
        let d = self.dim.as_usize();
        let grow = half_m + margin_m;
        match &self.config.zones[k] {
            ZoneShape::Box { min_offset_m, max_offset_m } => {
                (0..d).all(|a| centre[a] + grow >= rp[a] + min_offset_m[a] && centre[a] - grow <= rp[a] + max_offset_m[a])
            }
            ZoneShape::BeamCylinder { radius_m, depth_m, height_m } => {
                // Horizontal distance from the axis to the nearest point of the cell's footprint.
                let horizontal = d.min(2);
                let mut dist2 = 0.0;
                for a in 0..horizontal {
                    let gap = ((centre[a] - rp[a]).abs() - half_m).max(0.0);
                    dist2 += gap * gap;
                }
                let r = radius_m + margin_m;
                let vertical = if d == 3 { centre.z + grow >= rp.z - depth_m && centre.z - grow <= rp.z + height_m } else { true };
                dist2 <= r * r && vertical
            }
        }
    }

    /// The coarsest level allowed for a cell of level `level` centred at `x`
    /// at `time_s`: the smallest k whose zone the cell meets (`levels − 1` if none).
    pub fn required_level(&self, x: &Vector3<f64>, level: usize, time_s: f64) -> usize {
        let half = 0.5 * self.spacing_m(level);
        (0..self.config.levels - 1).find(|&k| self.cell_meets_zone(k, x, half, 0.0, time_s)).unwrap_or(self.config.levels - 1)
    }

    /// Whether a level-`level` particle at `x` must split at `time_s`.
    #[inline]
    pub fn must_split(&self, x: &Vector3<f64>, level: usize, time_s: f64) -> bool {
        level > 0 && self.cell_meets_zone(level - 1, x, 0.5 * self.spacing_m(level), 0.0, time_s)
    }

    /// Whether level-`level` siblings whose parent site is `parent` may merge at `time_s`.
    #[inline]
    pub fn may_merge(&self, parent: &Vector3<f64>, level: usize, time_s: f64) -> bool {
        if level + 1 >= self.config.levels {
            return false;
        }
        let coarse = self.spacing_m(level + 1);
        // The merged particle must not split again at once, at any finer zone either.
        !self.cell_meets_zone(level, parent, 0.5 * coarse, self.config.merge_hysteresis * coarse, time_s)
    }

    /// Lattice index of the level-`level` cell containing `x` (sites (i + ½) dx).
    #[inline]
    pub fn cell_index(&self, x: &Vector3<f64>, level: usize) -> [i64; 3] {
        let dx = self.spacing_m(level);
        let d = self.dim.as_usize();
        let mut c = [0i64; 3];
        for a in 0..d {
            c[a] = (x[a] / dx).floor() as i64;
        }
        c
    }

    /// Site (cell centre) of the level-`level` cell with index `c`.
    #[inline]
    pub fn site(&self, c: [i64; 3], level: usize) -> Vector3<f64> {
        let dx = self.spacing_m(level);
        let d = self.dim.as_usize();
        let mut x = Vector3::zeros();
        for a in 0..d {
            x[a] = (c[a] as f64 + 0.5) * dx;
        }
        x
    }
}
