//! Divergence-of-position free-surface detection.

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use super::{
    DetectionError, DetectionWorkspace, SurfaceDetector, SurfaceParticles, candidate_normals, check_params, classify_into, kernel_sums,
    umbrella_is_free,
};

/// ∇·r = −Σⱼ Vⱼ xᵢⱼ·∇ᵢWᵢⱼ below `threshold` (≈ 3 in the bulk of a 3-D particle set; Lee et al.,
/// J. Comput. Phys. 227 (2008); default 2.4). Cheaper than [`Marrone2010`](super::Marrone2010)
/// when `one_layer` is off; with `one_layer` the candidates are trimmed to the outer layer by
/// the umbrella test.
///
/// ```
/// use surface_recon::detection::DivergenceOfPosition;
/// let d = DivergenceOfPosition::new(1e-5);
/// assert!(d.one_layer && d.threshold == 2.4);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DivergenceOfPosition {
    /// Particle spacing dx (m); particle volume dx³.
    pub spacing: f64,
    /// Smoothing length over spacing (kernel support 2h).
    pub h_over_dx: f64,
    /// ∇·r below which a particle is a surface candidate.
    pub threshold: f64,
    /// Keep only candidates whose umbrella scan region is empty (one layer).
    pub one_layer: bool,
    /// Smoothing length over spacing of the candidates' normals (see the [module docs](super)).
    pub normal_h_over_dx: f64,
}

impl DivergenceOfPosition {
    /// Threshold 2.4, h = 1.3 dx, one layer.
    pub fn new(spacing: f64) -> Self {
        Self { spacing, h_over_dx: 1.3, threshold: 2.4, one_layer: true, normal_h_over_dx: 3.0 }
    }
}

impl SurfaceDetector for DivergenceOfPosition {
    fn name(&self) -> &str {
        "divergence_of_position"
    }

    fn detect_into(
        &self,
        positions: &[Point3<f64>],
        ws: &mut DetectionWorkspace,
        out: &mut SurfaceParticles,
    ) -> Result<(), DetectionError> {
        check_params(self.spacing, self.h_over_dx, self.normal_h_over_dx)?;
        if !(self.threshold.is_finite() && self.threshold > 0.0) {
            return Err(DetectionError::InvalidParameter { name: "threshold", value: self.threshold, message: "must be finite and > 0" });
        }
        let h = self.h_over_dx * self.spacing;
        kernel_sums(positions, self.spacing, h, ws)?;
        candidate_normals(ws, self.spacing, self.normal_h_over_dx * self.spacing, |k| k.divergence < self.threshold);
        let ws = &*ws;
        classify_into(ws, out, |i, k| k.divergence < self.threshold && (!self.one_layer || umbrella_is_free(ws, i, &k.normal, h)));
        Ok(())
    }
}
