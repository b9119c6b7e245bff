//! Surface reflection models: where a reflected ray goes (the power it keeps
//! is decided by Fresnel in [`crate::trace`]).
//!
//! Built-ins: [`Specular`] (ideal mirror), [`UniformDiffuse`] (the paper's
//! "randomly chosen in any spatial direction": uniform over the outgoing
//! hemisphere, pdf 1/(2π)), [`Lambertian`] (cosine-weighted, pdf cos θ/π) and
//! [`Mixed`] (the paper's surface scattering model: a fraction n_diff of the
//! reflections diffuse, the rest specular).

use std::f64::consts::{FRAC_1_PI, TAU};
use std::fmt::Debug;

use nalgebra::{Unit, Vector3};
use rand::Rng;

use crate::rng::{direction_about, uniform01};

/// Whether a reflection kept the coherent, mirror geometry (so a polarisation
/// state can be carried through it) or scattered the light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReflectionKind {
    /// Mirror reflection: the Jones vector is transformed with r_s, r_p.
    Specular,
    /// Scattered: the outgoing ray is treated as unpolarised.
    Diffuse,
}

/// The outgoing direction of one reflection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reflected {
    /// Unit outgoing direction, with `direction · normal > 0`.
    pub direction: Unit<Vector3<f64>>,
    /// Specular or diffuse (decides the polarisation bookkeeping).
    pub kind: ReflectionKind,
}

/// A surface reflection model (object safe; `Arc<dyn ReflectionModel>`).
///
/// # Contract
/// * `incident` is the unit propagation direction of the arriving ray and
///   `normal` the unit surface normal on the side the ray comes from, so
///   `incident · normal < 0`.
/// * The returned direction is a unit vector with `direction · normal > 0`
///   (never penetrates the surface) and depends only on the arguments and the
///   numbers drawn from `rng` (reproducibility).
/// * [`pdf`](Self::pdf) is the density of the continuous part of the outgoing
///   directions over solid angle (1/sr), or `None` for a pure delta (mirror)
///   model. Its integral over the hemisphere plus the probability of the delta
///   part must be 1: reflection models redistribute, they never create power.
/// * [`delta_fraction`](Self::delta_fraction) is the probability of a mirror
///   reflection (1 for [`Specular`], 0 for diffuse models).
///
/// [`crate::check::reflection_model`] verifies all of this for any implementation.
pub trait ReflectionModel: Send + Sync + Debug {
    /// Samples the outgoing direction.
    fn reflect(&self, incident: &Unit<Vector3<f64>>, normal: &Unit<Vector3<f64>>, rng: &mut dyn Rng) -> Reflected;
    /// Density over solid angle of the diffuse part at `outgoing`, or `None` when the model is a pure mirror.
    fn pdf(&self, incident: &Unit<Vector3<f64>>, normal: &Unit<Vector3<f64>>, outgoing: &Unit<Vector3<f64>>) -> Option<f64>;
    /// Probability of a mirror reflection.
    fn delta_fraction(&self) -> f64;
}

/// The mirror direction d − 2 (d·n) n.
///
/// ```
/// use optics::nalgebra::{Unit, Vector3};
/// let d = Unit::new_normalize(Vector3::new(1.0, 0.0, -1.0));
/// let r = optics::reflection::mirror(&d, &Vector3::z_axis());
/// assert!((r.z - d.z.abs()).abs() < 1e-15 && (r.x - d.x).abs() < 1e-15);
/// ```
#[inline]
pub fn mirror(incident: &Unit<Vector3<f64>>, normal: &Unit<Vector3<f64>>) -> Unit<Vector3<f64>> {
    let d = incident.into_inner();
    let n = normal.into_inner();
    Unit::new_normalize(d - n * (2.0 * d.dot(&n)))
}

/// Ideal specular reflection (θ_r = θ_i).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Specular;

impl ReflectionModel for Specular {
    fn reflect(&self, incident: &Unit<Vector3<f64>>, normal: &Unit<Vector3<f64>>, _rng: &mut dyn Rng) -> Reflected {
        let mut direction = mirror(incident, normal);
        if direction.dot(normal) <= 0.0 {
            // Grazing incidence rounded below the surface: lift it just above.
            direction = Unit::new_normalize(direction.into_inner() + normal.into_inner() * 1e-12);
        }
        Reflected { direction, kind: ReflectionKind::Specular }
    }
    fn pdf(&self, _: &Unit<Vector3<f64>>, _: &Unit<Vector3<f64>>, _: &Unit<Vector3<f64>>) -> Option<f64> {
        None
    }
    fn delta_fraction(&self) -> f64 {
        1.0
    }
}

/// Samples the outgoing hemisphere uniformly (cos θ uniform in (0, 1]).
#[inline]
fn uniform_hemisphere(normal: &Unit<Vector3<f64>>, rng: &mut dyn Rng) -> Unit<Vector3<f64>> {
    let c = 1.0 - uniform01(rng); // (0, 1]
    direction_about(normal, c, TAU * uniform01(rng))
}

/// Samples the outgoing hemisphere cosine-weighted (cos²θ uniform).
#[inline]
fn cosine_hemisphere(normal: &Unit<Vector3<f64>>, rng: &mut dyn Rng) -> Unit<Vector3<f64>> {
    let c = (1.0 - uniform01(rng)).sqrt(); // (0, 1]
    direction_about(normal, c, TAU * uniform01(rng))
}

/// Diffuse reflection uniform over the outgoing hemisphere, pdf = 1/(2π) —
/// the paper's "randomly chosen in any spatial direction" that must not
/// penetrate the triangle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UniformDiffuse;

impl ReflectionModel for UniformDiffuse {
    fn reflect(&self, _incident: &Unit<Vector3<f64>>, normal: &Unit<Vector3<f64>>, rng: &mut dyn Rng) -> Reflected {
        Reflected { direction: uniform_hemisphere(normal, rng), kind: ReflectionKind::Diffuse }
    }
    fn pdf(&self, _: &Unit<Vector3<f64>>, normal: &Unit<Vector3<f64>>, outgoing: &Unit<Vector3<f64>>) -> Option<f64> {
        Some(if outgoing.dot(normal) > 0.0 { 0.5 * FRAC_1_PI } else { 0.0 })
    }
    fn delta_fraction(&self) -> f64 {
        0.0
    }
}

/// Lambertian (cosine-weighted) diffuse reflection, pdf = cos θ / π.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Lambertian;

impl ReflectionModel for Lambertian {
    fn reflect(&self, _incident: &Unit<Vector3<f64>>, normal: &Unit<Vector3<f64>>, rng: &mut dyn Rng) -> Reflected {
        Reflected { direction: cosine_hemisphere(normal, rng), kind: ReflectionKind::Diffuse }
    }
    fn pdf(&self, _: &Unit<Vector3<f64>>, normal: &Unit<Vector3<f64>>, outgoing: &Unit<Vector3<f64>>) -> Option<f64> {
        Some(outgoing.dot(normal).max(0.0) * FRAC_1_PI)
    }
    fn delta_fraction(&self) -> f64 {
        0.0
    }
}

/// The paper's surface scattering: with probability `n_diff` a diffuse
/// reflection uniform over the hemisphere ([`UniformDiffuse`]), otherwise
/// specular. `n_diff = 0` is [`Specular`], `n_diff = 1` is [`UniformDiffuse`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mixed {
    n_diff: f64,
}

impl Mixed {
    /// A mixture with diffuse fraction `n_diff` ∈ [0, 1]; `None` outside.
    ///
    /// ```
    /// assert!(optics::reflection::Mixed::new(0.5).is_some());
    /// assert!(optics::reflection::Mixed::new(1.5).is_none());
    /// ```
    pub fn new(n_diff: f64) -> Option<Self> {
        (0.0..=1.0).contains(&n_diff).then_some(Self { n_diff })
    }
    /// The diffuse fraction.
    pub fn n_diff(&self) -> f64 {
        self.n_diff
    }
}

impl ReflectionModel for Mixed {
    fn reflect(&self, incident: &Unit<Vector3<f64>>, normal: &Unit<Vector3<f64>>, rng: &mut dyn Rng) -> Reflected {
        if uniform01(rng) < self.n_diff { UniformDiffuse.reflect(incident, normal, rng) } else { Specular.reflect(incident, normal, rng) }
    }
    fn pdf(&self, i: &Unit<Vector3<f64>>, normal: &Unit<Vector3<f64>>, o: &Unit<Vector3<f64>>) -> Option<f64> {
        UniformDiffuse.pdf(i, normal, o).map(|p| p * self.n_diff)
    }
    fn delta_fraction(&self) -> f64 {
        1.0 - self.n_diff
    }
}
