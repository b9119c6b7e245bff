//! The laser source: power, wavelength, position, intensity profile, caustic
//! and polarisation; and how rays are drawn from it.
//!
//! **Profiles** are defined in the focal plane ([`BeamProfile`]): Gaussian
//! I ∝ exp(−2r²/w²) with w = d/2 the 1/e² radius — for a Gaussian the 1/e²
//! diameter and D86 (the diameter enclosing 1 − e⁻² = 86.47 % of the power)
//! are the same number, so both definitions are accepted and agree; top-hat
//! (D86 = √0.8647 × edge diameter); ring (uniform annulus); tabulated radial
//! profile I(r) read from a file.
//!
//! **Caustic**: each ray gets a focal-plane position **x**₀ from the profile and
//! an independent angular deviation **u** (per transverse axis normal with
//! σ = θ/2, θ = w₀/z_R the 1/e² far-field half angle), so the second-moment
//! radius follows w(z)² = w₀² (1 + (z − z_f)²/z_R²) — exactly the Gaussian
//! beam caustic for the Gaussian profile. w₀ is the second-moment (D4σ/2)
//! radius of the profile, the Rayleigh length is given directly or from
//! M²: z_R = π w₀² / (M² λ). [`Caustic::Collimated`] sends all rays parallel.
//!
//! **Sampling**: ray i takes its focal-plane position from the 2-D R2
//! low-discrepancy sequence (Roberts 2018) with a seed-dependent
//! Cranley–Patterson shift (radius by the inverse radial CDF from the first
//! coordinate, azimuth 2π × the second), i.e. the beam cross-section is
//! stratified; the angular deviation comes from the ray's own random stream.
//! Every ray carries P/N.

use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};

use nalgebra::{Point3, Unit, Vector3};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::polarization::BeamPolarization;
use crate::polarization::RayPolarization;
use crate::rng::{orthonormal_basis, splitmix64, standard_normal};

/// 1 − e⁻²: the power fraction inside the 1/e² radius of a Gaussian.
pub const D86_FRACTION: f64 = 0.864_664_716_763_387_3;

/// How a focal diameter is defined.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DiameterDefinition {
    /// 1/e² intensity diameter (Gaussian) or edge diameter (top-hat).
    #[default]
    OneOverESquared,
    /// Diameter enclosing 86.47 % of the power.
    D86,
}

/// A tabulated radial intensity profile I(r) (piecewise linear in r).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RadialTable {
    /// Radii in m, strictly increasing, starting at 0.
    pub radius_m: Vec<f64>,
    /// Intensity (any unit) at the radii, ≥ 0; zero beyond the last radius.
    pub intensity: Vec<f64>,
}

/// Intensity profile in the focal plane.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum BeamProfile {
    /// Gaussian TEM00.
    Gaussian {
        /// Focal diameter in m.
        diameter_m: f64,
        /// Its definition (1/e² and D86 coincide for a Gaussian).
        #[serde(default)]
        definition: DiameterDefinition,
    },
    /// Uniform disc.
    TopHat {
        /// Diameter in m.
        diameter_m: f64,
        /// Edge diameter or D86.
        #[serde(default)]
        definition: DiameterDefinition,
    },
    /// Uniform annulus.
    Ring {
        /// Outer diameter in m.
        outer_diameter_m: f64,
        /// Inner diameter in m.
        inner_diameter_m: f64,
    },
    /// Tabulated I(r).
    Tabulated(RadialTable),
}

/// Beam caustic.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Caustic {
    /// All rays parallel to the axis.
    #[default]
    Collimated,
    /// Rayleigh length given.
    RayleighLength {
        /// z_R in m.
        rayleigh_length_m: f64,
    },
    /// Beam quality given: z_R = π w₀² / (M² λ).
    BeamQuality {
        /// M² ≥ 1.
        m2: f64,
    },
}

/// The laser beam.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaserBeam {
    /// Power in W.
    pub power_w: f64,
    /// Wavelength in m.
    pub wavelength_m: f64,
    /// (x, y) in m where the beam axis crosses the workpiece top plane.
    pub center_m: [f64; 2],
    /// Propagation direction of the axis (need not be normalised; z < 0).
    pub axis: [f64; 3],
    /// Height of the focal plane above the workpiece top in m (0: focused on the top, < 0: inside).
    pub focal_height_m: f64,
    /// Profile in the focal plane.
    pub profile: BeamProfile,
    /// Caustic.
    pub caustic: Caustic,
    /// Polarisation.
    #[serde(default)]
    pub polarization: BeamPolarization,
}

/// Why a beam is invalid.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BeamError {
    /// A field is out of range.
    #[error("beam.{field}: {message}")]
    Invalid {
        /// Field name.
        field: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A profile table file is wrong.
    #[error("{path}: {message}")]
    Table {
        /// File.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl LaserBeam {
    /// A Gaussian beam along −z, focused on the top surface, collimated, unpolarised.
    ///
    /// ```
    /// let b = optics::LaserBeam::gaussian(1000.0, 1070e-9, 100e-6);
    /// assert!(b.validate().is_ok());
    /// ```
    pub fn gaussian(power_w: f64, wavelength_m: f64, diameter_m: f64) -> LaserBeam {
        LaserBeam {
            power_w,
            wavelength_m,
            center_m: [0.0, 0.0],
            axis: [0.0, 0.0, -1.0],
            focal_height_m: 0.0,
            profile: BeamProfile::Gaussian { diameter_m, definition: DiameterDefinition::OneOverESquared },
            caustic: Caustic::Collimated,
            polarization: BeamPolarization::Unpolarized,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), BeamError> {
        let bad = |field, message: String| Err(BeamError::Invalid { field, message });
        if !(self.power_w.is_finite() && self.power_w >= 0.0) {
            return bad("power_w", format!("must be finite and ≥ 0, got {}", self.power_w));
        }
        if !(self.wavelength_m.is_finite() && self.wavelength_m > 0.0) {
            return bad("wavelength_m", format!("must be positive, got {}", self.wavelength_m));
        }
        if !(self.center_m.iter().all(|v| v.is_finite()) && self.focal_height_m.is_finite()) {
            return bad("center_m", "position and focal height must be finite".into());
        }
        let a = Vector3::from(self.axis);
        if !(a.iter().all(|v| v.is_finite()) && a.norm() > 0.0 && a.z < 0.0) {
            return bad("axis", format!("must point downwards (z < 0), got {:?}", self.axis));
        }
        match &self.profile {
            BeamProfile::Gaussian { diameter_m, .. } | BeamProfile::TopHat { diameter_m, .. } => {
                if !(diameter_m.is_finite() && *diameter_m > 0.0) {
                    return bad("profile.diameter_m", format!("must be positive, got {diameter_m}"));
                }
            }
            BeamProfile::Ring { outer_diameter_m, inner_diameter_m } => {
                if !(inner_diameter_m.is_finite() && *inner_diameter_m >= 0.0 && outer_diameter_m > inner_diameter_m) {
                    return bad(
                        "profile",
                        format!("ring needs 0 ≤ inner_diameter_m < outer_diameter_m, got {inner_diameter_m}, {outer_diameter_m}"),
                    );
                }
            }
            BeamProfile::Tabulated(t) => t.validate().map_err(|m| BeamError::Invalid { field: "profile", message: m })?,
        }
        match self.caustic {
            Caustic::Collimated => {}
            Caustic::RayleighLength { rayleigh_length_m } => {
                if !(rayleigh_length_m.is_finite() && rayleigh_length_m > 0.0) {
                    return bad("caustic.rayleigh_length_m", format!("must be positive, got {rayleigh_length_m}"));
                }
            }
            Caustic::BeamQuality { m2 } => {
                if !(m2.is_finite() && m2 >= 1.0) {
                    return bad("caustic.m2", format!("must be ≥ 1, got {m2}"));
                }
            }
        }
        Ok(())
    }

    /// Second-moment (D4σ/2) radius w₀ of the focal-plane profile in m.
    pub fn second_moment_radius_m(&self) -> f64 {
        match &self.profile {
            BeamProfile::Gaussian { diameter_m, .. } => 0.5 * diameter_m,
            BeamProfile::TopHat { .. } | BeamProfile::Ring { .. } => {
                let (ri, ro) = self.annulus_radii();
                // <r²> of a uniform annulus = (ri² + ro²)/2; w = √(2 <r²>).
                (ri * ri + ro * ro).sqrt()
            }
            BeamProfile::Tabulated(t) => (2.0 * t.mean_r2()).sqrt(),
        }
    }

    fn annulus_radii(&self) -> (f64, f64) {
        match &self.profile {
            BeamProfile::TopHat { diameter_m, definition } => {
                let d = match definition {
                    DiameterDefinition::OneOverESquared => *diameter_m,
                    DiameterDefinition::D86 => diameter_m / D86_FRACTION.sqrt(),
                };
                (0.0, 0.5 * d)
            }
            BeamProfile::Ring { outer_diameter_m, inner_diameter_m } => (0.5 * inner_diameter_m, 0.5 * outer_diameter_m),
            _ => (0.0, 0.0),
        }
    }

    /// Rayleigh length in m (∞ when collimated).
    pub fn rayleigh_length_m(&self) -> f64 {
        match self.caustic {
            Caustic::Collimated => f64::INFINITY,
            Caustic::RayleighLength { rayleigh_length_m } => rayleigh_length_m,
            Caustic::BeamQuality { m2 } => {
                let w0 = self.second_moment_radius_m();
                PI * w0 * w0 / (m2 * self.wavelength_m)
            }
        }
    }

    /// Focal-plane radius for the radial CDF value `u` ∈ [0, 1) (`cum`: see [`BeamSampler`]).
    fn radius_for(&self, u: f64, cum: &[f64]) -> f64 {
        match &self.profile {
            BeamProfile::Gaussian { diameter_m, .. } => {
                let w = 0.5 * diameter_m;
                w * (-(1.0 - u).max(f64::MIN_POSITIVE).ln() * 0.5).sqrt()
            }
            BeamProfile::TopHat { .. } | BeamProfile::Ring { .. } => {
                let (ri, ro) = self.annulus_radii();
                (ri * ri + u * (ro * ro - ri * ri)).sqrt()
            }
            BeamProfile::Tabulated(t) => t.radius_for(u, cum),
        }
    }

    /// Prepares per-trace constants for [`BeamSampler::ray`].
    pub fn sampler(&self, seed: u64, start_z_m: f64, top_z_m: f64) -> BeamSampler<'_> {
        let axis = Unit::new_normalize(Vector3::from(self.axis));
        let (e1, e2) = transverse_frame(&axis);
        let top_center = Point3::new(self.center_m[0], self.center_m[1], top_z_m);
        let focus = top_center + axis.into_inner() * (self.focal_height_m / axis.z);
        let zr = self.rayleigh_length_m();
        let theta = if zr.is_finite() { self.second_moment_radius_m() / zr } else { 0.0 };
        let s1 = splitmix64(seed ^ 0xA076_1D64_78BD_642F);
        let s2 = splitmix64(s1);
        let shift = [(s1 >> 11) as f64 / (1u64 << 53) as f64, (s2 >> 11) as f64 / (1u64 << 53) as f64];
        let cum = match &self.profile {
            BeamProfile::Tabulated(t) => t.cumulative(),
            _ => Vec::new(),
        };
        BeamSampler { beam: self, axis, e1, e2, focus, sigma_slope: 0.5 * theta, shift, start_z_m, cum }
    }
}

/// Per-trace constants of a beam (see [`LaserBeam::sampler`]).
#[derive(Clone, Debug)]
pub struct BeamSampler<'a> {
    beam: &'a LaserBeam,
    axis: Unit<Vector3<f64>>,
    e1: Vector3<f64>,
    e2: Vector3<f64>,
    focus: Point3<f64>,
    sigma_slope: f64,
    shift: [f64; 2],
    start_z_m: f64,
    cum: Vec<f64>,
}

/// The beam's transverse frame: e₁ = x̂ projected ⊥ to the axis, e₂ = e₁ × axis
/// (for the axis −z: e₁ = x̂, e₂ = ŷ). Polarisation angles refer to it.
pub fn transverse_frame(axis: &Unit<Vector3<f64>>) -> (Vector3<f64>, Vector3<f64>) {
    let x = Vector3::x();
    let p = x - axis.into_inner() * axis.dot(&x);
    let e1 = if p.norm() > 1e-9 { p.normalize() } else { orthonormal_basis(axis).0 };
    let e2 = e1.cross(axis);
    (e1, e2)
}

/// R2 sequence constants 1/φ₂ and 1/φ₂², φ₂ the plastic number.
const R2: [f64; 2] = [0.754_877_666_246_692_8, 0.569_840_290_998_053_2];

impl BeamSampler<'_> {
    /// Origin (on the start plane) and unit direction of ray `index`.
    #[inline]
    pub fn ray(&self, index: u64, rng: &mut dyn Rng) -> (Point3<f64>, Unit<Vector3<f64>>) {
        let i = index as f64;
        let u1 = (self.shift[0] + i * R2[0]).fract();
        let u2 = (self.shift[1] + i * R2[1]).fract();
        let r = self.beam.radius_for(u1, &self.cum);
        let (s, c) = (TAU * u2).sin_cos();
        let p0 = self.focus + self.e1 * (r * c) + self.e2 * (r * s);
        let dir = if self.sigma_slope > 0.0 {
            let ux = self.sigma_slope * standard_normal(rng);
            let uy = self.sigma_slope * standard_normal(rng);
            Unit::new_normalize(self.axis.into_inner() + self.e1 * ux + self.e2 * uy)
        } else {
            self.axis
        };
        let t = (self.start_z_m - p0.z) / dir.z;
        (p0 + dir.into_inner() * t, dir)
    }
    /// The polarisation state of a source ray with direction `dir`.
    pub fn polarization(&self, dir: &Unit<Vector3<f64>>) -> RayPolarization {
        self.beam.polarization.ray_state(&self.e1, &self.e2, dir)
    }
    /// The beam.
    pub fn beam(&self) -> &LaserBeam {
        self.beam
    }
    /// Focal-plane radius for the radial CDF value `u` ∈ [0, 1) (inverse radial CDF of the profile).
    pub fn radius_for(&self, u: f64) -> f64 {
        self.beam.radius_for(u, &self.cum)
    }
}

impl RadialTable {
    fn validate(&self) -> Result<(), String> {
        let (r, i) = (&self.radius_m, &self.intensity);
        if r.len() < 2 || r.len() != i.len() {
            return Err(format!("tabulated profile needs ≥ 2 rows of equal length, got {} radii and {} intensities", r.len(), i.len()));
        }
        if r[0] != 0.0 {
            return Err(format!("tabulated profile must start at r = 0, got {}", r[0]));
        }
        for k in 0..r.len() {
            if !(r[k].is_finite() && i[k].is_finite() && i[k] >= 0.0) {
                return Err(format!("row {}: need finite r and I ≥ 0", k + 1));
            }
            if k > 0 && r[k] <= r[k - 1] {
                return Err(format!("row {}: radius not increasing", k + 1));
            }
        }
        if self.segment_powers().iter().sum::<f64>() <= 0.0 {
            return Err("tabulated profile carries no power".into());
        }
        Ok(())
    }

    /// ∫ I(r) 2π r dr over each segment (I linear in r), exact.
    fn segment_powers(&self) -> Vec<f64> {
        (1..self.radius_m.len()).map(|k| self.partial_power(k - 1, self.radius_m[k] - self.radius_m[k - 1]).max(0.0)).collect()
    }

    /// 2π ∫₀ˣ (i0 + a s)(r0 + s) ds on segment `k` (a = slope of I).
    #[inline]
    fn partial_power(&self, k: usize, x: f64) -> f64 {
        let (r0, r1, i0, i1) = (self.radius_m[k], self.radius_m[k + 1], self.intensity[k], self.intensity[k + 1]);
        let a = (i1 - i0) / (r1 - r0);
        TAU * (i0 * r0 * x + (i0 + a * r0) * x * x / 2.0 + a * x * x * x / 3.0)
    }

    /// Cumulative segment powers (for [`radius_for`](Self::radius_for)).
    fn cumulative(&self) -> Vec<f64> {
        let mut acc = 0.0;
        let mut out = vec![0.0];
        for p in self.segment_powers() {
            acc += p;
            out.push(acc);
        }
        out
    }

    fn mean_r2(&self) -> f64 {
        // Simple fine quadrature of ∫ I r³ dr / ∫ I r dr.
        let rmax = *self.radius_m.last().unwrap_or(&0.0);
        let n = 4000;
        let (mut num, mut den) = (0.0, 0.0);
        for k in 0..n {
            let r = rmax * (k as f64 + 0.5) / n as f64;
            let w = self.intensity_at(r) * r;
            num += w * r * r;
            den += w;
        }
        if den > 0.0 { num / den } else { 0.0 }
    }

    /// I(r), linear between rows, 0 beyond the last.
    pub fn intensity_at(&self, r: f64) -> f64 {
        let rs = &self.radius_m;
        if r > *rs.last().unwrap_or(&0.0) || rs.len() < 2 {
            return 0.0;
        }
        let k = rs.partition_point(|&x| x <= r).clamp(1, rs.len() - 1);
        let t = (r - rs[k - 1]) / (rs[k] - rs[k - 1]);
        self.intensity[k - 1] + t * (self.intensity[k] - self.intensity[k - 1])
    }

    /// Radius for the CDF value `u`; `cum` from [`cumulative`](Self::cumulative). Allocation-free.
    fn radius_for(&self, u: f64, cum: &[f64]) -> f64 {
        let total = *cum.last().unwrap_or(&0.0);
        let target = u * total;
        let k = cum.partition_point(|&c| c <= target).clamp(1, cum.len().max(2) - 1) - 1;
        let need = target - cum[k];
        let (mut lo, mut hi) = (0.0, self.radius_m[k + 1] - self.radius_m[k]);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.partial_power(k, mid) < need { lo = mid } else { hi = mid }
        }
        self.radius_m[k] + 0.5 * (lo + hi)
    }

    /// Reads a two-column text file `r_mm I` (whitespace or comma separated,
    /// `#` comments, optional header line); radii in mm are converted to m.
    pub fn read_file(path: impl AsRef<Path>) -> Result<RadialTable, BeamError> {
        let path = path.as_ref();
        let err = |message: String| BeamError::Table { path: path.to_path_buf(), message };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        let (mut r, mut i) = (Vec::new(), Vec::new());
        let mut first = true;
        for (n, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let v: Option<Vec<f64>> =
                line.split(|c: char| c == ',' || c.is_whitespace()).filter(|s| !s.is_empty()).map(|s| s.parse().ok()).collect();
            match v {
                Some(v) if v.len() >= 2 => {
                    r.push(v[0] * 1e-3);
                    i.push(v[1]);
                }
                None if first => {}
                _ => return Err(err(format!("line {}: expected `r_mm intensity`, got `{line}`", n + 1))),
            }
            first = false;
        }
        let t = RadialTable { radius_m: r, intensity: i };
        t.validate().map_err(err)?;
        Ok(t)
    }
}
