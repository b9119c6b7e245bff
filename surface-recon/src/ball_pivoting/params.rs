//! Configuration of the ball-pivoting reconstruction.

use serde::{Deserialize, Serialize};

use super::BallPivotError;

/// Parameters of [`reconstruct`](super::reconstruct) / [`reconstruct_into`](super::reconstruct_into).
///
/// ```
/// use surface_recon::BallPivotParams;
/// let p = BallPivotParams::from_spacing(0.02e-3); // 0.02 mm particle spacing
/// assert_eq!(p.radii.len(), 3);
/// assert!((p.radii[2] - 3.0 * 0.02e-3).abs() < 1e-18);
/// p.validate().unwrap();
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BallPivotParams {
    /// Ball radii, strictly increasing, in the unit of the points (m inside Keyhole).
    /// Every radius first re-pivots the boundary edges left by the smaller ones, then seeds.
    pub radii: Vec<f64>,
    /// How many nearest neighbours of an orphan point are combined into seed triangles
    /// (pairs among the nearest `seed_neighbours`, in order of distance).
    pub seed_neighbours: usize,
    /// Points closer than `duplicate_tolerance × radii[0]` to a lower-indexed point are
    /// treated as duplicates of it (left out of the mesh, counted in the statistics).
    pub duplicate_tolerance: f64,
    /// After the last radius, close holes bounded by exactly three boundary edges (slivers whose
    /// circumsphere holds another point for every radius, e.g. at a sharp rim) with one triangle
    /// when its normal agrees with the point normals.
    pub fill_triangular_holes: bool,
    /// Slab mode: number of slabs along the longest axis (each at least 8 largest radii wide;
    /// fewer if the cloud is too short). 1 = the classic sequential algorithm. With more, the
    /// slabs are meshed in parallel (rayon) and stitched serially; the result depends on this
    /// number only, never on the thread count.
    pub slabs: usize,
}

impl Default for BallPivotParams {
    fn default() -> Self {
        Self { radii: Vec::new(), seed_neighbours: 24, duplicate_tolerance: 1e-6, fill_triangular_holes: true, slabs: 1 }
    }
}

/// The default radius schedule in units of the particle spacing: `[1.0, 1.5, 3.0]`.
pub const DEFAULT_RADII_DX: [f64; 3] = [1.0, 1.5, 3.0];

impl BallPivotParams {
    /// Radii `DEFAULT_RADII_DX × spacing`.
    pub fn from_spacing(spacing: f64) -> Self {
        Self { radii: DEFAULT_RADII_DX.iter().map(|r| r * spacing).collect(), ..Self::default() }
    }

    /// Radii given explicitly.
    pub fn with_radii(radii: Vec<f64>) -> Self {
        Self { radii, ..Self::default() }
    }

    /// Checks that there is at least one radius, all are finite and positive and strictly
    /// increasing, and the other fields are usable.
    pub fn validate(&self) -> Result<(), BallPivotError> {
        if self.radii.is_empty() {
            return Err(BallPivotError::NoRadii);
        }
        for (index, &value) in self.radii.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(BallPivotError::NonPositiveRadius { index, value });
            }
            if index > 0 && value <= self.radii[index - 1] {
                return Err(BallPivotError::UnsortedRadii { index, value, previous: self.radii[index - 1] });
            }
        }
        if self.slabs == 0 {
            return Err(BallPivotError::InvalidParameter { name: "slabs", message: "must be at least 1".into() });
        }
        if self.seed_neighbours < 2 {
            return Err(BallPivotError::InvalidParameter { name: "seed_neighbours", message: "must be at least 2".into() });
        }
        if !(self.duplicate_tolerance.is_finite() && self.duplicate_tolerance >= 0.0 && self.duplicate_tolerance < 0.5) {
            return Err(BallPivotError::InvalidParameter { name: "duplicate_tolerance", message: "must be in [0, 0.5)".into() });
        }
        Ok(())
    }
}
