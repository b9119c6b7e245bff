//! Synthetic capillaries and test cavities as triangle meshes (normals out of
//! the metal, into the vapour).
//!
//! A [`Capillary`] is a surface of revolution about a vertical axis — cone,
//! paraboloid r(z) = r_m √(1 + z/D), or cylinder with a hemispherical tip —
//! from its mouth (diameter 2r_m at the workpiece top z = 0) to its tip at
//! z = −D, optionally sheared so that its axis leans backwards (towards −x)
//! by the front inclination angle α: the cross-section at depth z is centred at
//! x = z tan α. A flat annular top plate from the mouth out to `plate_radius_m`
//! catches the rays that miss the mouth. The wall is resampled uniformly in
//! arc length, so the tip is as finely resolved as the mouth.

use std::f64::consts::TAU;

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// A plain indexed triangle mesh.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TriangleMesh {
    /// Vertex positions in m.
    pub vertices: Vec<Point3<f64>>,
    /// Triangles (counter-clockwise seen from the vapour side).
    pub triangles: Vec<[u32; 3]>,
}

/// The wall profile of a capillary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CapillaryShape {
    /// Straight cone.
    Cone,
    /// Paraboloid r = r_m √(1 + z/D).
    #[default]
    Paraboloid,
    /// Cylinder of radius r_m ending in a hemisphere.
    RoundedCylinder,
}

/// A synthetic capillary (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Capillary {
    /// Wall profile.
    pub shape: CapillaryShape,
    /// Depth D in m.
    pub depth_m: f64,
    /// Mouth diameter 2 r_m in m.
    pub mouth_diameter_m: f64,
    /// Axis lean α in degrees (tip behind the mouth, towards −x).
    pub front_inclination_deg: f64,
    /// Outer radius of the top plate in m (≤ mouth radius: 3 × mouth radius).
    pub plate_radius_m: f64,
    /// Segments around the axis.
    pub segments_around: usize,
    /// Segments along the wall from mouth to tip.
    pub segments_along: usize,
    /// Rings of the top plate.
    pub plate_rings: usize,
}

impl Default for Capillary {
    fn default() -> Self {
        Capillary {
            shape: CapillaryShape::Paraboloid,
            depth_m: 1e-3,
            mouth_diameter_m: 0.15e-3,
            front_inclination_deg: 0.0,
            plate_radius_m: 0.0,
            segments_around: 64,
            segments_along: 64,
            plate_rings: 8,
        }
    }
}

impl Capillary {
    /// Chooses `segments_around` and `segments_along` (ratio about 1:1.5) for about `triangles` triangles.
    pub fn with_triangle_count(mut self, triangles: usize) -> Self {
        // 2 · around · (along + plate_rings) ≈ triangles.
        let t = triangles.max(64) as f64;
        let around = ((t / 3.0).sqrt()).round().max(8.0) as usize;
        self.segments_around = around;
        self.segments_along = ((t / (2.0 * around as f64)) as usize).saturating_sub(self.plate_rings).max(4);
        self
    }

    /// Mouth radius in m.
    pub fn mouth_radius_m(&self) -> f64 {
        0.5 * self.mouth_diameter_m
    }

    /// The (r, z) wall profile, mouth first, tip (r = 0) last.
    fn wall_profile(&self) -> Vec<(f64, f64)> {
        let rm = self.mouth_radius_m();
        let d = self.depth_m;
        // Dense polyline, then uniform arc-length resampling.
        let dense = 4096;
        let curve = |s: f64| -> (f64, f64) {
            match self.shape {
                CapillaryShape::Cone => (rm * (1.0 - s), -d * s),
                // Parameterise by r: z = −D (1 − (r/r_m)²); s ∈ [0,1] → r = r_m (1 − s).
                CapillaryShape::Paraboloid => {
                    let r = rm * (1.0 - s);
                    (r, -d * (1.0 - (r / rm) * (r / rm)))
                }
                CapillaryShape::RoundedCylinder => {
                    let straight = (d - rm).max(0.0);
                    let cap = d - straight; // = rm unless D < r_m
                    let l_total = straight + 0.5 * std::f64::consts::PI * cap;
                    let l = s * l_total;
                    if l <= straight {
                        (rm, -l)
                    } else {
                        let phi = (l - straight) / cap; // 0 … π/2
                        (rm * phi.cos(), -straight - cap * phi.sin())
                    }
                }
            }
        };
        let pts: Vec<(f64, f64)> = (0..=dense).map(|i| curve(i as f64 / dense as f64)).collect();
        let mut cum = vec![0.0];
        for w in pts.windows(2) {
            let l = ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt();
            cum.push(cum[cum.len() - 1] + l);
        }
        let total = cum[cum.len() - 1];
        let m = self.segments_along.max(1);
        let mut out = Vec::with_capacity(m + 1);
        let mut j = 0;
        for i in 0..=m {
            let target = total * i as f64 / m as f64;
            while j + 1 < cum.len() - 1 && cum[j + 1] < target {
                j += 1;
            }
            let span = cum[j + 1] - cum[j];
            let t = if span > 0.0 { ((target - cum[j]) / span).clamp(0.0, 1.0) } else { 0.0 };
            out.push((pts[j].0 + t * (pts[j + 1].0 - pts[j].0), pts[j].1 + t * (pts[j + 1].1 - pts[j].1)));
        }
        out[0] = (rm, 0.0);
        let last = out.len() - 1;
        out[last] = (0.0, -d);
        out
    }

    /// The mesh: top plate, wall and tip (normals into the vapour).
    ///
    /// ```
    /// let m = optics::synthetic::Capillary::default().mesh();
    /// assert_eq!(m.triangles.len(), 2 * 64 * (64 + 8) - 64);
    /// ```
    pub fn mesh(&self) -> TriangleMesh {
        let rm = self.mouth_radius_m();
        let plate = if self.plate_radius_m > rm { self.plate_radius_m } else { 3.0 * rm };
        let rings = self.plate_rings.max(1);
        let mut profile: Vec<(f64, f64)> = (0..rings).map(|i| (plate - (plate - rm) * i as f64 / rings as f64, 0.0)).collect();
        profile.extend(self.wall_profile());
        revolve(&profile, self.segments_around.max(3), self.front_inclination_deg.to_radians().tan())
    }
}

/// Revolves an (r, z) profile (outer edge first; a final r = 0 point becomes
/// an apex) about the z axis, shearing x by `shear · z`.
fn revolve(profile: &[(f64, f64)], around: usize, shear: f64) -> TriangleMesh {
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let mut ring_start = Vec::new();
    for &(r, z) in profile {
        ring_start.push(vertices.len() as u32);
        if r > 0.0 {
            for k in 0..around {
                let (s, c) = (TAU * k as f64 / around as f64).sin_cos();
                vertices.push(Point3::new(shear * z + r * c, r * s, z));
            }
        } else {
            vertices.push(Point3::new(shear * z, 0.0, z));
        }
    }
    let a = around as u32;
    for j in 0..profile.len() - 1 {
        let (ra, rb) = (ring_start[j], ring_start[j + 1]);
        let apex = profile[j + 1].0 <= 0.0;
        for k in 0..a {
            let k1 = (k + 1) % a;
            if apex {
                triangles.push([ra + k, ra + k1, rb]);
            } else {
                triangles.push([ra + k, ra + k1, rb + k]);
                triangles.push([ra + k1, rb + k1, rb + k]);
            }
        }
    }
    TriangleMesh { vertices, triangles }
}

/// A spherical cavity of radius `radius_m` centred at (0, 0, −radius) with a
/// circular port around the top pole of half-angle `port_half_angle_rad`
/// (port area fraction f = (1 − cos α)/2 of the full sphere), normals
/// pointing inwards, `around × along` quads.
///
/// ```
/// let m = optics::synthetic::sphere_with_port(1e-3, 0.3, 32, 32);
/// assert_eq!(m.triangles.len(), 2 * 32 * 31 + 32);
/// ```
pub fn sphere_with_port(radius_m: f64, port_half_angle_rad: f64, around: usize, along: usize) -> TriangleMesh {
    let along = along.max(2);
    let alpha = port_half_angle_rad.clamp(1e-6, std::f64::consts::PI - 1e-6);
    // Polar angle from the top pole runs from α (port rim) to π (bottom pole).
    let profile: Vec<(f64, f64)> = (0..=along)
        .map(|i| {
            let th = alpha + (std::f64::consts::PI - alpha) * i as f64 / along as f64;
            let r = if i == along { 0.0 } else { radius_m * th.sin() };
            (r, -radius_m + radius_m * th.cos())
        })
        .collect();
    // Going from the rim downwards with the plate convention gives inward normals.
    revolve(&profile, around.max(3), 0.0)
}

/// A flat square plate at height `z_m`, side `side_m`, centred on the z axis, normal +z (2 triangles).
pub fn flat_plate(side_m: f64, z_m: f64) -> TriangleMesh {
    let h = 0.5 * side_m;
    TriangleMesh {
        vertices: vec![Point3::new(-h, -h, z_m), Point3::new(h, -h, z_m), Point3::new(h, h, z_m), Point3::new(-h, h, z_m)],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}
