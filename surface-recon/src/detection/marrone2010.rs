//! Marrone et al. (2010) two-step free-surface detection.

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use super::{
    DetectionError, DetectionWorkspace, SurfaceDetector, SurfaceParticles, candidate_normals, check_params, classify_into, kernel_sums,
    umbrella_is_free,
};

/// Marrone, Colagrossi, Le Touzé & Graziani, "Fast free-surface detection and level-set
/// function definition in SPH solvers", Comput. Phys. Commun. 181 (2010) 1050–1058.
/// Step 1 on λ_min(L), step 2 the umbrella test (see the [module docs](super)).
///
/// ```
/// use surface_recon::detection::Marrone2010;
/// let d = Marrone2010::new(0.02e-3);
/// assert_eq!((d.lambda_surface, d.lambda_interior, d.h_over_dx), (0.2, 0.75, 1.3));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Marrone2010 {
    /// Particle spacing dx (m); particle volume dx³.
    pub spacing: f64,
    /// Smoothing length over spacing (kernel support 2h).
    pub h_over_dx: f64,
    /// λ at or below which a particle is surface without the umbrella test.
    pub lambda_surface: f64,
    /// λ above which a particle is interior without the umbrella test.
    pub lambda_interior: f64,
    /// Smoothing length over spacing of the candidates' normals (see the [module docs](super)).
    pub normal_h_over_dx: f64,
}

impl Marrone2010 {
    /// The published thresholds (0.2, 0.75) with h = 1.3 dx.
    pub fn new(spacing: f64) -> Self {
        Self { spacing, h_over_dx: 1.3, lambda_surface: 0.2, lambda_interior: 0.75, normal_h_over_dx: 3.0 }
    }
}

impl SurfaceDetector for Marrone2010 {
    fn name(&self) -> &str {
        "marrone2010"
    }

    fn detect_into(
        &self,
        positions: &[Point3<f64>],
        ws: &mut DetectionWorkspace,
        out: &mut SurfaceParticles,
    ) -> Result<(), DetectionError> {
        check_params(self.spacing, self.h_over_dx, self.normal_h_over_dx)?;
        if !(self.lambda_surface >= 0.0 && self.lambda_surface <= self.lambda_interior && self.lambda_interior.is_finite()) {
            return Err(DetectionError::InvalidParameter {
                name: "lambda_surface",
                value: self.lambda_surface,
                message: "need 0 <= lambda_surface <= lambda_interior (finite)",
            });
        }
        let h = self.h_over_dx * self.spacing;
        kernel_sums(positions, self.spacing, h, ws)?;
        candidate_normals(ws, self.spacing, self.normal_h_over_dx * self.spacing, |k| k.lambda_min <= self.lambda_interior);
        let ws = &*ws;
        classify_into(ws, out, |i, k| {
            if k.lambda_min <= self.lambda_surface {
                true
            } else if k.lambda_min > self.lambda_interior {
                false
            } else {
                umbrella_is_free(ws, i, &k.normal, h)
            }
        });
        Ok(())
    }
}
