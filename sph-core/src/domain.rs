//! The simulation box: bounds, periodic axes and the minimum-image convention.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::kernel::Dimension;

/// Axis-aligned simulation box in m. Particles that leave a non-periodic axis
/// stop the run ([`crate::StepError::ParticleLeftDomain`]); periodic axes wrap.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Domain {
    /// Spatial dimension.
    pub dim: Dimension,
    /// Lower corner in m.
    pub min_m: Vector3<f64>,
    /// Upper corner in m.
    pub max_m: Vector3<f64>,
    /// Which axes are periodic.
    pub periodic: [bool; 3],
}

impl Domain {
    /// A non-periodic box.
    pub fn new(dim: Dimension, min_m: Vector3<f64>, max_m: Vector3<f64>) -> Self {
        Domain { dim, min_m, max_m, periodic: [false; 3] }
    }

    /// Box length along each axis in m.
    pub fn extent_m(&self) -> Vector3<f64> {
        self.max_m - self.min_m
    }

    /// Whether any axis is periodic.
    #[inline]
    pub fn any_periodic(&self) -> bool {
        self.periodic.iter().any(|&p| p)
    }

    /// Minimum-image separation for a difference vector `d = x_i − x_j`.
    #[inline]
    pub fn min_image(&self, mut d: Vector3<f64>) -> Vector3<f64> {
        for a in 0..3 {
            if self.periodic[a] {
                let l = self.max_m[a] - self.min_m[a];
                if d[a] > 0.5 * l {
                    d[a] -= l;
                } else if d[a] < -0.5 * l {
                    d[a] += l;
                }
            }
        }
        d
    }

    /// Whether the separations of a particle at `x` from its listed neighbours may
    /// need [`min_image`](Self::min_image): `x` lies within `margin_m` of a periodic
    /// face. Farther in, every neighbour closer than `margin_m` is reached without
    /// wrapping, so `min_image` would return the plain difference unchanged (bit for
    /// bit). Use [`NeighbourSearch::wrap_margin_m`](crate::NeighbourSearch::wrap_margin_m)
    /// as the margin for listed pairs.
    ///
    /// ```
    /// use sph_core::Domain;
    /// use sph_core::kernel::Dimension;
    /// use sph_core::nalgebra::Vector3;
    /// let mut d = Domain::new(Dimension::Two, Vector3::zeros(), Vector3::new(1.0, 1.0, 0.0));
    /// assert!(!d.near_periodic_face(&Vector3::new(0.05, 0.5, 0.0), 0.1));
    /// d.periodic = [true, false, false];
    /// assert!(d.near_periodic_face(&Vector3::new(0.05, 0.5, 0.0), 0.1));
    /// assert!(!d.near_periodic_face(&Vector3::new(0.5, 0.05, 0.0), 0.1));
    /// ```
    #[inline]
    pub fn near_periodic_face(&self, x: &Vector3<f64>, margin_m: f64) -> bool {
        self.near_axes(x, margin_m).iter().any(|&n| n)
    }

    /// Per axis: periodic, and `x` within `margin_m` of one of its faces.
    #[inline]
    fn near_axes(&self, x: &Vector3<f64>, margin_m: f64) -> [bool; 3] {
        [0, 1, 2].map(|a| self.periodic[a] && (x[a] - self.min_m[a] <= margin_m || self.max_m[a] - x[a] <= margin_m))
    }

    /// The minimum image for the separations `x − x_j` of a particle at `x` from its
    /// listed neighbours, restricted to the periodic axes near whose faces `x` lies
    /// (within `margin_m`); `None` where there is none, i.e. where
    /// [`near_periodic_face`](Self::near_periodic_face) is false and the plain
    /// difference is already the minimum image. Along an axis farther than
    /// `margin_m` from both faces, every neighbour closer than `margin_m` is reached
    /// without wrapping, so [`NearImage::apply`] gives [`min_image`](Self::min_image)'s
    /// result bit for bit, with the box lengths computed once instead of per pair.
    ///
    /// ```
    /// use sph_core::Domain;
    /// use sph_core::kernel::Dimension;
    /// use sph_core::nalgebra::Vector3;
    /// let mut d = Domain::new(Dimension::Three, Vector3::zeros(), Vector3::repeat(1.0));
    /// assert!(d.near_image(&Vector3::repeat(0.05), 0.1).is_none());
    /// d.periodic = [true, true, false];
    /// let x = Vector3::new(0.05, 0.5, 0.5);
    /// let w = d.near_image(&x, 0.1).unwrap();
    /// let xj = Vector3::new(0.97, 0.48, 0.5);
    /// assert_eq!(w.apply(x - xj), d.min_image(x - xj));
    /// assert!((w.apply(x - xj).x - 0.08).abs() < 1e-12);
    /// ```
    #[inline]
    pub fn near_image(&self, x: &Vector3<f64>, margin_m: f64) -> Option<NearImage> {
        let near = self.near_axes(x, margin_m);
        if !near.iter().any(|&n| n) {
            return None;
        }
        let length_m = [0, 1, 2].map(|a| self.max_m[a] - self.min_m[a]);
        Some(NearImage { length_m, half_m: length_m.map(|l| 0.5 * l), near })
    }

    /// Wraps a position into the box along periodic axes.
    #[inline]
    pub fn wrap(&self, mut x: Vector3<f64>) -> Vector3<f64> {
        for a in 0..3 {
            if self.periodic[a] {
                let l = self.max_m[a] - self.min_m[a];
                while x[a] < self.min_m[a] {
                    x[a] += l;
                }
                while x[a] >= self.max_m[a] {
                    x[a] -= l;
                }
            }
        }
        x
    }

    /// Whether `x` lies inside the box along the simulated, non-periodic axes.
    #[inline]
    pub fn contains(&self, x: &Vector3<f64>) -> bool {
        (0..self.dim.as_usize()).all(|a| self.periodic[a] || (x[a] >= self.min_m[a] && x[a] <= self.max_m[a]))
    }
}

/// [`Domain::min_image`] for the separations of one particle near a periodic face
/// from its listed neighbours, along the axes near whose faces it lies (built by
/// [`Domain::near_image`]; the same comparisons and sums, so the same bits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NearImage {
    length_m: [f64; 3],
    half_m: [f64; 3],
    near: [bool; 3],
}

impl NearImage {
    /// The minimum image of `d = x − x_j`.
    #[inline(always)]
    pub fn apply(&self, mut d: Vector3<f64>) -> Vector3<f64> {
        for a in 0..3 {
            if self.near[a] {
                if d[a] > self.half_m[a] {
                    d[a] -= self.length_m[a];
                } else if d[a] < -self.half_m[a] {
                    d[a] += self.length_m[a];
                }
            }
        }
        d
    }
}

/// How a pair loop turns `d = x_i − x_j` into the separation: the plain
/// difference ([`PlainDifference`], for particles away from periodic faces) or a
/// [`NearImage`]. Pair loops are instantiated for both, so the common case pays
/// nothing per pair.
pub(crate) trait Separation: Copy {
    /// The separation for `d`.
    fn apply(&self, d: Vector3<f64>) -> Vector3<f64>;
}

/// The plain difference (no periodic face within reach).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PlainDifference;

impl Separation for PlainDifference {
    #[inline(always)]
    fn apply(&self, d: Vector3<f64>) -> Vector3<f64> {
        d
    }
}

impl Separation for NearImage {
    #[inline(always)]
    fn apply(&self, d: Vector3<f64>) -> Vector3<f64> {
        NearImage::apply(self, d)
    }
}

/// The plain difference where there is no image (loops not instantiated per case).
impl Separation for Option<NearImage> {
    #[inline(always)]
    fn apply(&self, d: Vector3<f64>) -> Vector3<f64> {
        match self {
            Some(w) => w.apply(d),
            None => d,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic sequence in [0, 1) (no RNG dependency in this crate).
    fn unit(k: u64) -> f64 {
        let x = k.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 53) as f64
    }

    /// For every pair closer than the margin, `near_image(x_i).apply(x_i − x_j)`
    /// is `min_image(x_i − x_j)` bit for bit, and `None` only where the plain
    /// difference is already the minimum image.
    #[test]
    fn near_image_matches_min_image_bit_for_bit() {
        let margin = 0.09;
        for periodic in [[true, false, false], [true, true, false], [true, true, true], [false, true, true]] {
            let mut d = Domain::new(Dimension::Three, Vector3::new(-0.3, 0.1, 2.0), Vector3::new(0.7, 0.55, 2.8));
            d.periodic = periodic;
            let ext = d.extent_m();
            let mut k = 0u64;
            let mut near_pairs = 0;
            for _ in 0..20_000 {
                let mut next = || {
                    k += 1;
                    unit(k)
                };
                let xi = d.min_m + Vector3::new(next() * ext.x, next() * ext.y, next() * ext.z);
                // A partner within the margin, wrapped back into the box.
                let dir = Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5);
                let xj = d.wrap(xi + dir.normalize() * (next() * margin));
                if !d.contains(&xj) {
                    continue;
                }
                let r = xi - xj;
                let exact = d.min_image(r);
                match d.near_image(&xi, margin) {
                    Some(w) => {
                        near_pairs += 1;
                        let got = w.apply(r);
                        assert!((0..3).all(|a| got[a].to_bits() == exact[a].to_bits()), "{xi:?} {xj:?}: {got:?} vs {exact:?}");
                    }
                    None => assert!((0..3).all(|a| r[a].to_bits() == exact[a].to_bits()), "{xi:?} {xj:?} needs the image"),
                }
            }
            assert!(near_pairs > 1000, "{periodic:?}: only {near_pairs} pairs near a face");
        }
    }
}
