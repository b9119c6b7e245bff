//! Plain serde configuration of the multilevel refinement (the case file's
//! `[refinement]` table).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// A refinement zone in the frame that moves with the laser: the zone at time t
/// is the shape placed at `reference_point_m + velocity_m_s · t`.
///
/// ```
/// use sph_core::refinement::ZoneShape;
/// use sph_core::nalgebra::Vector3;
/// let z: ZoneShape = toml::from_str(r#"
///     type = "box"
///     min_offset_m = [-4e-4, -2e-4, -6e-4]
///     max_offset_m = [2e-4, 2e-4, 1e-4]
/// "#).unwrap();
/// assert!(matches!(z, ZoneShape::Box { .. }));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ZoneShape {
    /// Axis-aligned box [ref + min_offset, ref + max_offset] in m.
    Box {
        /// Lower corner relative to the moving reference point in m.
        min_offset_m: Vector3<f64>,
        /// Upper corner relative to the moving reference point in m.
        max_offset_m: Vector3<f64>,
    },
    /// Points within `radius_m` of the vertical (z) beam axis through the moving
    /// reference point and with z ∈ [ref.z − depth_m, ref.z + height_m].
    BeamCylinder {
        /// Distance from the beam axis in m.
        radius_m: f64,
        /// Extent below the reference point in m.
        depth_m: f64,
        /// Extent above the reference point in m.
        #[serde(default)]
        height_m: f64,
    },
}

/// Multilevel refinement: level 0 has the finest spacing `finest_spacing_m`,
/// level k the spacing 2^k · `finest_spacing_m` and smoothing length 2^k · h₀.
/// `zones[k]` (k = 0 … levels − 2) is where the spacing must be at most that of
/// level k; outside every zone particles are at the coarsest level. Zones must
/// be nested (see [`RefinementConfig::validate`]).
///
/// ```
/// use sph_core::refinement::RefinementConfig;
/// let c: RefinementConfig = toml::from_str(r#"
///     finest_spacing_m = 2e-5
///     levels = 3
///     reference_point_m = [5e-4, 8e-4, 1.44e-3]
///     velocity_m_s = [0.1, 0.0, 0.0]
///     [[zones]]
///     type = "beam-cylinder"
///     radius_m = 3e-4
///     depth_m = 8e-4
///     height_m = 1e-4
///     [[zones]]
///     type = "beam-cylinder"
///     radius_m = 5e-4
///     depth_m = 1.0e-3
///     height_m = 2e-4
/// "#).unwrap();
/// c.validate().unwrap();
/// assert_eq!(c.spacing_m(2), 8e-5);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefinementConfig {
    /// Refinement on (default true). Off: the refiner never changes particles.
    #[serde(default = "default_true")]
    pub enabled: bool,
    /// Spacing of level 0 (finest) in m.
    pub finest_spacing_m: f64,
    /// Number of levels (1 = no refinement; default 3).
    #[serde(default = "default_levels")]
    pub levels: usize,
    /// `levels − 1` nested zones, finest first.
    pub zones: Vec<ZoneShape>,
    /// Reference point (laser spot) at t = 0 in m.
    pub reference_point_m: Vector3<f64>,
    /// Feed velocity of the zones in m/s.
    #[serde(default)]
    pub velocity_m_s: Vector3<f64>,
    /// Run the refiner every this many solver steps (default 10).
    #[serde(default = "default_interval")]
    pub interval_steps: u64,
    /// Merge hysteresis: 2^d level-k particles merge only when their parent cell
    /// stays clear of zone k enlarged by this many level-(k+1) spacings (default
    /// 0.5), so that a particle never splits and merges back and forth.
    #[serde(default = "default_hysteresis")]
    pub merge_hysteresis: f64,
    /// Width of the smoothing-length ramp at level boundaries, in spacings of
    /// the coarser level (default 0: off). A level-k
    /// particle at distance r from the nearest coarser particle gets
    /// h = h_k (1 + S(1 − (r − ¾ dx_{k+1}) / (w dx_{k+1}))), S the smoothstep
    /// clamped to [0, 1]: h rises smoothly to the coarser level's h at the
    /// boundary instead of jumping by 2, which reduces the inconsistency of
    /// the mean-h pair terms there: measured on the two-level hydrostatic
    /// column, w = 3 lowers the pressure error from 7.3 % to 2.5 %; but it
    /// enlarges h over w coarse spacings, which made the Gaussian heat pulse
    /// across a level boundary worse (3.3 % → 4.7 %), hence off by default
    /// (level boundaries of a weld lie in solid, conducting material).
    #[serde(default = "default_grading")]
    pub grading_width: f64,
    /// Also split/merge mushy and liquid particles (default false: only solid
    /// particles — held on the lattice by the solver — are split or merged; see
    /// the module docs).
    #[serde(default)]
    pub allow_molten: bool,
}

fn default_true() -> bool {
    true
}
fn default_levels() -> usize {
    3
}
fn default_interval() -> u64 {
    10
}
fn default_hysteresis() -> f64 {
    0.5
}
fn default_grading() -> f64 {
    0.0
}

/// A refinement configuration that cannot be used; the message names the field.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RefinementConfigError {
    /// A field is out of range.
    #[error("refinement.{field}: {problem}")]
    Invalid {
        /// The field (e.g. `zones[1]`).
        field: String,
        /// What is wrong and what to change.
        problem: String,
    },
}

fn invalid(field: impl Into<String>, problem: impl Into<String>) -> RefinementConfigError {
    RefinementConfigError::Invalid { field: field.into(), problem: problem.into() }
}

impl RefinementConfig {
    /// Spacing of `level` in m.
    pub fn spacing_m(&self, level: usize) -> f64 {
        self.finest_spacing_m * (1u64 << level) as f64
    }

    /// Checks every field: positive finite spacing, 1 ≤ levels ≤ 16,
    /// `zones.len() == levels − 1`, finite zone numbers, the finest zone
    /// containing the reference point (the beam), and nesting: zone k+1
    /// must enclose zone k with a gap of at least two level-(k+1) spacings plus
    /// the merge hysteresis on every side, so that at least two layers of
    /// level-(k+1) particles always separate level k from level k+2 (beam
    /// cylinders: radius and depth; above the reference point — normally above
    /// the top surface — only `height_m` of zone k+1 ≥ that of zone k).
    pub fn validate(&self) -> Result<(), RefinementConfigError> {
        if !(self.finest_spacing_m.is_finite() && self.finest_spacing_m > 0.0) {
            return Err(invalid("finest_spacing_m", format!("must be positive, got {}", self.finest_spacing_m)));
        }
        if !(1..=16).contains(&self.levels) {
            return Err(invalid("levels", format!("must be in 1..=16, got {}", self.levels)));
        }
        if self.zones.len() + 1 != self.levels {
            return Err(invalid("zones", format!("{} levels need {} zones, got {}", self.levels, self.levels - 1, self.zones.len())));
        }
        if self.interval_steps < 1 {
            return Err(invalid("interval_steps", "must be at least 1"));
        }
        if !(self.grading_width.is_finite() && self.grading_width >= 0.0) {
            return Err(invalid("grading_width", format!("must be ≥ 0, got {}", self.grading_width)));
        }
        if !(self.merge_hysteresis.is_finite() && self.merge_hysteresis >= 0.0) {
            return Err(invalid("merge_hysteresis", format!("must be ≥ 0, got {}", self.merge_hysteresis)));
        }
        let finite = |v: &Vector3<f64>| v.iter().all(|c| c.is_finite());
        if !finite(&self.reference_point_m) || !finite(&self.velocity_m_s) {
            return Err(invalid("reference_point_m / velocity_m_s", "must be finite"));
        }
        for (k, z) in self.zones.iter().enumerate() {
            match z {
                ZoneShape::Box { min_offset_m, max_offset_m } => {
                    if !finite(min_offset_m) || !finite(max_offset_m) || (0..3).any(|a| max_offset_m[a] <= min_offset_m[a]) {
                        return Err(invalid(
                            format!("zones[{k}]"),
                            "box needs finite offsets with max_offset_m > min_offset_m on every axis",
                        ));
                    }
                }
                ZoneShape::BeamCylinder { radius_m, depth_m, height_m } => {
                    let ok = |v: f64| v.is_finite() && v >= 0.0;
                    if !(ok(*radius_m) && *radius_m > 0.0 && ok(*depth_m) && ok(*height_m) && depth_m + height_m > 0.0) {
                        return Err(invalid(
                            format!("zones[{k}]"),
                            "beam cylinder needs radius_m > 0 and depth_m, height_m ≥ 0 (not both 0)",
                        ));
                    }
                }
            }
        }
        if let Some(ZoneShape::Box { min_offset_m, max_offset_m }) = self.zones.first()
            && (0..3).any(|a| min_offset_m[a] > 0.0 || max_offset_m[a] < 0.0)
        {
            return Err(invalid(
                "zones[0]",
                "the finest zone must contain the reference point (the beam spot): min_offset_m ≤ 0 ≤ max_offset_m on every axis",
            ));
        }
        for k in 0..self.zones.len().saturating_sub(1) {
            let gap = (2.0 + self.merge_hysteresis) * self.spacing_m(k + 1);
            let nested = match (&self.zones[k], &self.zones[k + 1]) {
                (ZoneShape::Box { min_offset_m: a0, max_offset_m: a1 }, ZoneShape::Box { min_offset_m: b0, max_offset_m: b1 }) => {
                    (0..3).all(|a| b0[a] <= a0[a] - gap * (1.0 - 1e-9) && b1[a] >= a1[a] + gap * (1.0 - 1e-9))
                }
                (
                    ZoneShape::BeamCylinder { radius_m: r0, depth_m: d0, height_m: h0 },
                    ZoneShape::BeamCylinder { radius_m: r1, depth_m: d1, height_m: h1 },
                ) => {
                    let g = gap * (1.0 - 1e-9);
                    *r1 >= r0 + g && *d1 >= d0 + g && *h1 >= *h0
                }
                _ => {
                    return Err(invalid(format!("zones[{}]", k + 1), "all zones must have the same type (box or beam-cylinder)"));
                }
            };
            if !nested {
                return Err(invalid(
                    format!("zones[{}]", k + 1),
                    format!(
                        "must enclose zones[{k}] with a gap of at least {gap:.3e} m ((2 + merge_hysteresis) × the level-{} spacing) on every side",
                        k + 1
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The reference point at time `time_s` in m.
    pub fn reference_at(&self, time_s: f64) -> Vector3<f64> {
        self.reference_point_m + self.velocity_m_s * time_s
    }
}
