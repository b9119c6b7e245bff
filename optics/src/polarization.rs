//! Polarisation of a ray: unpolarised, or a pure state tracked as a complex
//! Jones (field) vector **E** ∈ ℂ³ ⊥ **d** through every specular reflection.
//!
//! At a reflection with unit normal **n**, incident direction **d** and
//! reflected direction **d**′: **s** = (**d** × **n**)/‖·‖ (any unit vector ⊥ **d**
//! at normal incidence), **p** = **s** × **d**, **p**′ = **s** × **d**′, and
//! **E**′ = r_s (**s**·**E**) **s** + r_p (**p**·**E**) **p**′. The reflectance is
//! R = ‖**E**′‖² / ‖**E**‖², the absorptance 1 − R, and **E**′ is renormalised.
//! Circular light therefore turns elliptical after one metal reflection and
//! the next bounce sees the right mixture of s and p. Unpolarised rays use
//! A = 1 − (R_s + R_p)/2 at every bounce (the paper's model). Diffuse surface
//! reflections and volume scattering depolarise (the ray becomes unpolarised).

use nalgebra::{Complex, Unit, Vector3};
use serde::{Deserialize, Serialize};

use crate::fresnel;
use crate::rng::orthonormal_basis;

/// Polarisation of the laser beam at the source.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum BeamPolarization {
    /// Unpolarised (mean of s and p at every bounce).
    #[default]
    Unpolarized,
    /// Linear, E field at `angle_deg` from e₁ towards e₂ of the beam's
    /// transverse frame (for a beam along −z: from +x towards +y).
    Linear {
        /// Angle of the E field from +x, degrees.
        angle_deg: f64,
    },
    /// Circular (right- or left-handed).
    Circular {
        /// `true`: E = (e₁ + i e₂)/√2, `false`: (e₁ − i e₂)/√2.
        right_handed: bool,
    },
}

/// A complex field vector.
pub type Jones = Vector3<Complex<f64>>;

/// The polarisation state a ray carries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RayPolarization {
    /// No polarisation.
    Unpolarized,
    /// A pure state with unit field vector ⊥ the ray direction.
    Pure(Jones),
}

impl BeamPolarization {
    /// The state of a source ray travelling along `dir`, for the beam's
    /// transverse frame (e₁, e₂) ([`crate::beam::transverse_frame`]).
    pub fn ray_state(&self, e1: &Vector3<f64>, e2: &Vector3<f64>, dir: &Unit<Vector3<f64>>) -> RayPolarization {
        let c1 = e1.map(|x| Complex::new(x, 0.0));
        let c2 = e2.map(|x| Complex::new(x, 0.0));
        let e = match *self {
            BeamPolarization::Unpolarized => return RayPolarization::Unpolarized,
            BeamPolarization::Linear { angle_deg } => {
                let (s, c) = angle_deg.to_radians().sin_cos();
                c1 * Complex::new(c, 0.0) + c2 * Complex::new(s, 0.0)
            }
            BeamPolarization::Circular { right_handed } => {
                let h = std::f64::consts::FRAC_1_SQRT_2;
                let im = if right_handed { h } else { -h };
                c1 * Complex::new(h, 0.0) + c2 * Complex::new(0.0, im)
            }
        };
        RayPolarization::Pure(project_transverse(&e, dir))
    }
}

/// Removes the component of `e` along `dir` and renormalises (keeps a field transverse).
pub fn project_transverse(e: &Jones, dir: &Unit<Vector3<f64>>) -> Jones {
    let d = dir.map(|x| Complex::new(x, 0.0));
    let along = e.dot(&d);
    let t = e - d * along;
    let norm = t.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
    if norm > 1e-12 {
        t / Complex::new(norm, 0.0)
    } else {
        let (a, _) = orthonormal_basis(dir);
        a.map(|x| Complex::new(x, 0.0))
    }
}

/// Fresnel reflection of a pure state. `cos_theta = −d·n > 0`; returns the
/// reflectance R and the renormalised reflected field for direction `reflected`.
#[inline]
pub fn reflect_jones(
    e: &Jones,
    incident: &Unit<Vector3<f64>>,
    normal: &Unit<Vector3<f64>>,
    reflected: &Unit<Vector3<f64>>,
    rs: Complex<f64>,
    rp: Complex<f64>,
) -> (f64, Jones) {
    let mut s = incident.cross(normal);
    let sn = s.norm();
    if sn < 1e-12 {
        // Normal incidence: any transverse unit vector is an s direction.
        s = orthonormal_basis(incident).0;
    } else {
        s /= sn;
    }
    let p_in = s.cross(incident);
    let p_out = s.cross(reflected);
    let c = |v: Vector3<f64>| v.map(|x| Complex::new(x, 0.0));
    let (sc, pic, poc) = (c(s), c(p_in), c(p_out));
    let es = sc.dot(e);
    let ep = pic.dot(e);
    let out = sc * (rs * es) + poc * (rp * ep);
    let r = out.iter().map(|z| z.norm_sqr()).sum::<f64>();
    let norm_in = e.iter().map(|z| z.norm_sqr()).sum::<f64>();
    let refl = if norm_in > 0.0 { r / norm_in } else { 0.0 };
    let e_out = if r > 1e-300 { out / Complex::new(r.sqrt(), 0.0) } else { out };
    (refl, e_out)
}

/// Absorptance at one bounce for the ray state, with ñ and `cos_theta`.
/// Returns (A, new state) where the new state is for `reflected` and is only
/// meaningful for a specular reflection.
#[inline]
pub fn fresnel_bounce(
    state: &RayPolarization,
    n_complex: Complex<f64>,
    incident: &Unit<Vector3<f64>>,
    normal: &Unit<Vector3<f64>>,
    reflected: &Unit<Vector3<f64>>,
    cos_theta: f64,
) -> (f64, RayPolarization) {
    match state {
        RayPolarization::Unpolarized => (fresnel::absorptance_unpolarized(cos_theta, n_complex), RayPolarization::Unpolarized),
        RayPolarization::Pure(e) => {
            let (rs, rp) = fresnel::amplitude_coefficients(cos_theta, n_complex);
            let (r, e2) = reflect_jones(e, incident, normal, reflected, rs, rp);
            ((1.0 - r).clamp(0.0, 1.0), RayPolarization::Pure(e2))
        }
    }
}
