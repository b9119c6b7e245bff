//! Reproducible random streams and small sampling helpers.
//!
//! Every ray `i` of a trace with seed `s` gets its own PCG stream
//! ([`ray_rng`]), seeded from a SplitMix64 hash of `(s, i)`, so the numbers a
//! ray sees do not depend on which thread traces it or in which order.

use nalgebra::{Unit, Vector3};
use rand::Rng;
use rand_pcg::Pcg64Mcg;

/// The generator type of one ray's stream.
pub type RayRng = Pcg64Mcg;

/// SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mix.
#[inline]
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random stream of ray `index` for the trace seed `seed`.
///
/// ```
/// use rand::Rng;
/// let mut a = optics::rng::ray_rng(7, 3);
/// let mut b = optics::rng::ray_rng(7, 3);
/// assert_eq!(a.next_u64(), b.next_u64());
/// ```
#[inline]
pub fn ray_rng(seed: u64, index: u64) -> RayRng {
    let hi = splitmix64(seed ^ 0x6A09_E667_F3BC_C908);
    let lo = splitmix64(hi ^ splitmix64(index));
    Pcg64Mcg::new((u128::from(hi) << 64) | u128::from(lo) | 1)
}

/// A uniform number in [0, 1) with 53 random bits.
#[inline]
pub fn uniform01(rng: &mut dyn Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A uniform number in (0, 1] (never zero: safe under `ln`).
#[inline]
pub fn uniform01_open0(rng: &mut dyn Rng) -> f64 {
    ((rng.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal deviate (Box–Muller, one of the pair).
#[inline]
pub fn standard_normal(rng: &mut dyn Rng) -> f64 {
    let u1 = uniform01_open0(rng);
    let u2 = uniform01(rng);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// An orthonormal basis (t, b) perpendicular to the unit vector `n`
/// (Duff et al. 2017, branchless).
#[inline]
pub fn orthonormal_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let t = Vector3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let bb = Vector3::new(b, sign + n.y * n.y * a, -n.y);
    (t, bb)
}

/// The direction with polar angle cosine `cos_theta` about `axis` and azimuth `phi_rad`.
#[inline]
pub fn direction_about(axis: &Unit<Vector3<f64>>, cos_theta: f64, phi_rad: f64) -> Unit<Vector3<f64>> {
    let c = cos_theta.clamp(-1.0, 1.0);
    let s = (1.0 - c * c).max(0.0).sqrt();
    let (t, b) = orthonormal_basis(axis);
    let (sp, cp) = phi_rad.sin_cos();
    Unit::new_normalize(t * (s * cp) + b * (s * sp) + axis.into_inner() * c)
}

/// A direction uniform on the unit sphere.
#[inline]
pub fn uniform_sphere(rng: &mut dyn Rng) -> Unit<Vector3<f64>> {
    let z = 1.0 - 2.0 * uniform01(rng);
    let phi = std::f64::consts::TAU * uniform01(rng);
    direction_about(&Vector3::z_axis(), z, phi)
}
