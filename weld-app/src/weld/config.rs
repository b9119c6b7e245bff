//! The `[laser]`, `[raytracing]` and `[coupling]` sections of a weld case file.
//!
//! Lengths and times accept unit suffixes (`"0.1 mm"`, `"40 um"`, `"5 us"`,
//! `"2 ms"`) or plain SI numbers; other fields carry their unit in the key.

use std::sync::Arc;

use optics::phase::HenyeyGreenstein;
use optics::reflection::{Lambertian, Mixed, Specular, UniformDiffuse};
use optics::{
    BeamPolarization, BeamProfile, Caustic, DiameterDefinition, LaserBeam, ReflectionModel, Termination, TraceConfig, VolumeScattering,
};
use serde::{Deserialize, Serialize};

use crate::case::{Duration, Length};

/// `[laser]`: the beam. Its axis crosses the workpiece top at `start` at t = 0
/// and moves with `feed_velocity_m_s`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaserSection {
    /// Power in W (> 0).
    pub power_w: f64,
    /// Wavelength in nm (default 1070).
    #[serde(default = "default_wavelength_nm")]
    pub wavelength_nm: f64,
    /// Focal diameter (Gaussian: 1/e² unless `diameter_definition = "d86"`,
    /// which for a Gaussian is the same diameter).
    pub focal_diameter: Length,
    /// `"one-over-e-squared"` (default) or `"d86"`.
    #[serde(default)]
    pub diameter_definition: DiameterChoice,
    /// `"gaussian"` (default) or `"top-hat"`.
    #[serde(default)]
    pub profile: ProfileChoice,
    /// Height of the focal plane above the workpiece top (default 0: focused on the top).
    #[serde(default)]
    pub focal_height: Length,
    /// Rayleigh length; or give `m2`; neither: collimated.
    #[serde(default)]
    pub rayleigh_length: Option<Length>,
    /// Beam quality M² (≥ 1).
    #[serde(default)]
    pub m2: Option<f64>,
    /// Beam axis (x, y) on the workpiece top at t = 0.
    pub start: [Length; 2],
    /// Feed velocity (vx, vy) in m/s.
    pub feed_velocity_m_s: [f64; 2],
    /// Height of the workpiece top (z).
    pub top_z: Length,
    /// `"unpolarised"` (default), `"circular"` or `{ linear_deg = 0.0 }`.
    #[serde(default)]
    pub polarisation: PolarisationChoice,
}

fn default_wavelength_nm() -> f64 {
    1070.0
}

/// Focal diameter definition.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DiameterChoice {
    /// 1/e² intensity diameter.
    #[default]
    OneOverESquared,
    /// Diameter enclosing 86.5 % of the power.
    D86,
}

/// Beam profile in the focal plane.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ProfileChoice {
    /// Gaussian TEM00 (the paper's).
    #[default]
    Gaussian,
    /// Uniform disc.
    TopHat,
}

/// Polarisation of the beam.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PolarisationChoice {
    /// Unpolarised (mean of s and p at every hit).
    #[default]
    Unpolarised,
    /// Circular, tracked through every reflection.
    Circular,
    /// Linear at this angle to the x axis, tracked.
    Linear {
        /// Angle in degrees.
        linear_deg: f64,
    },
}

/// `[raytracing]`: when and how the beam is traced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RayTracingSection {
    /// Interval Δt_rt between ray-tracing calls (e.g. `"5 us"`).
    pub interval: Duration,
    /// Rays per call.
    pub rays: usize,
    /// Seed; call k uses seed + k.
    #[serde(default)]
    pub seed: u64,
    /// Wall reflection: `"specular"`, `"uniform"` (the paper's diffuse),
    /// `"lambertian"` or `"mixed"` (specular + a fraction `n_diff` uniform).
    #[serde(default)]
    pub reflection: ReflectionChoice,
    /// Diffuse fraction n_diff ∈ [0, 1] for `reflection = "mixed"`.
    #[serde(default)]
    pub n_diff: f64,
    /// Volume scattering coefficient λ_v in 1/mm (0: none).
    #[serde(default)]
    pub lambda_per_mm: f64,
    /// Henyey–Greenstein anisotropy g ∈ (−1, 1).
    #[serde(default)]
    pub g: f64,
    /// Single-scattering albedo ω ∈ [0, 1] (1: pure scattering, the paper's).
    #[serde(default = "one")]
    pub albedo: f64,
    /// Maximum wall hits per ray.
    #[serde(default = "default_max_reflections")]
    pub max_reflections: u32,
    /// A ray ends below this fraction of its start power.
    #[serde(default = "default_min_power_fraction")]
    pub min_power_fraction: f64,
    /// `"in-process"` (default) or `"tcp://HOST:PORT"` (a `weld-app raytrace-server`).
    #[serde(default = "default_tracer")]
    pub tracer: String,
    /// Time-out of a remote call in s.
    #[serde(default = "default_timeout_s")]
    pub timeout_s: f64,
}

fn one() -> f64 {
    1.0
}
fn default_max_reflections() -> u32 {
    100
}
fn default_min_power_fraction() -> f64 {
    1e-4
}
fn default_tracer() -> String {
    "in-process".into()
}
fn default_timeout_s() -> f64 {
    60.0
}

/// Wall reflection models.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReflectionChoice {
    /// Mirror reflection (no surface scattering, "N").
    #[default]
    Specular,
    /// Uniform over the outgoing hemisphere (the paper's diffuse reflection).
    Uniform,
    /// Cosine-weighted.
    Lambertian,
    /// Specular with probability 1 − n_diff, uniform with n_diff ("S").
    Mixed,
}

/// `[coupling]`: capillary reconstruction and the outputs of the weld loop.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CouplingSection {
    /// Radius around the beam axis of the surface region that is meshed and
    /// traced (should contain the capillary and its mouth; e.g. 3 focal radii).
    pub capillary_radius: Length,
    /// Ball-pivoting radii in units of the particle spacing.
    #[serde(default = "default_radii_dx")]
    pub radii_dx: Vec<f64>,
    /// Surface detector: `"marrone"` (default) or `"divergence"`.
    #[serde(default)]
    pub detector: DetectorChoice,
    /// Close the holes ball pivoting leaves in the capillary mesh that have at most this many
    /// boundary edges (minimum-area triangulation, `surface_recon::fill_holes`; the outer rim
    /// of the meshed region is never closed). Default 48; 0 switches it off — rays then pass
    /// through such holes and leave the mesh below the workpiece top.
    #[serde(default = "default_fill_holes")]
    pub fill_holes_max_edges: usize,
    /// Radius around the beam axis in which the capillary depth is measured
    /// (default: the focal radius).
    #[serde(default)]
    pub depth_probe_radius: Option<Length>,
    /// Start of the quasi-steady state for the statistics in `summary.json`.
    #[serde(default)]
    pub quasi_steady_start: Duration,
    /// Times of the cross-section PNGs.
    #[serde(default)]
    pub cross_section_times: Vec<Duration>,
    /// Write the capillary mesh of every ray-tracing call as `.vtp` and `.ply`,
    /// indexed in `capillaries.csv`, with an `absorb.toml` study file for the
    /// latest call (see [`crate::weld::capillary_export`]).
    #[serde(default = "yes")]
    pub write_meshes: bool,
}

fn default_fill_holes() -> usize {
    surface_recon::HoleFillParams::default().max_loop_edges
}
fn default_radii_dx() -> Vec<f64> {
    vec![1.0, 1.5, 3.0]
}
fn yes() -> bool {
    true
}

/// Surface detectors of `surface-recon`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DetectorChoice {
    /// Marrone et al. (2010) two-step criterion.
    #[default]
    Marrone,
    /// Divergence of position.
    Divergence,
}

impl LaserSection {
    /// The optics beam at time `time_s` (axis moved by the feed).
    pub fn beam_at(&self, time_s: f64) -> LaserBeam {
        let definition = match self.diameter_definition {
            DiameterChoice::OneOverESquared => DiameterDefinition::OneOverESquared,
            DiameterChoice::D86 => DiameterDefinition::D86,
        };
        let d = self.focal_diameter.0;
        let profile = match self.profile {
            ProfileChoice::Gaussian => BeamProfile::Gaussian { diameter_m: d, definition },
            ProfileChoice::TopHat => BeamProfile::TopHat { diameter_m: d, definition },
        };
        let caustic = match (self.rayleigh_length, self.m2) {
            (Some(z), _) => Caustic::RayleighLength { rayleigh_length_m: z.0 },
            (None, Some(m2)) => Caustic::BeamQuality { m2 },
            (None, None) => Caustic::Collimated,
        };
        let polarization = match self.polarisation {
            PolarisationChoice::Unpolarised => BeamPolarization::Unpolarized,
            PolarisationChoice::Circular => BeamPolarization::Circular { right_handed: true },
            PolarisationChoice::Linear { linear_deg } => BeamPolarization::Linear { angle_deg: linear_deg },
        };
        let c = self.axis_xy_m(time_s);
        LaserBeam {
            power_w: self.power_w,
            wavelength_m: self.wavelength_nm * 1e-9,
            center_m: c,
            axis: [0.0, 0.0, -1.0],
            focal_height_m: self.focal_height.0,
            profile,
            caustic,
            polarization,
        }
    }

    /// Beam axis (x, y) on the top plane at `time_s`.
    pub fn axis_xy_m(&self, time_s: f64) -> [f64; 2] {
        [self.start[0].0 + self.feed_velocity_m_s[0] * time_s, self.start[1].0 + self.feed_velocity_m_s[1] * time_s]
    }
}

impl RayTracingSection {
    /// The optics trace configuration.
    pub fn trace_config(&self) -> Result<TraceConfig, String> {
        let reflection: Arc<dyn ReflectionModel> = match self.reflection {
            ReflectionChoice::Specular => Arc::new(Specular),
            ReflectionChoice::Uniform => Arc::new(UniformDiffuse),
            ReflectionChoice::Lambertian => Arc::new(Lambertian),
            ReflectionChoice::Mixed => {
                Arc::new(Mixed::new(self.n_diff).ok_or_else(|| format!("raytracing.n_diff: {} is outside [0, 1]", self.n_diff))?)
            }
        };
        if !(self.lambda_per_mm.is_finite() && self.lambda_per_mm >= 0.0) {
            return Err(format!("raytracing.lambda_per_mm: {} must be >= 0", self.lambda_per_mm));
        }
        let volume = if self.lambda_per_mm > 0.0 {
            let phase = HenyeyGreenstein::new(self.g).ok_or_else(|| format!("raytracing.g: {} must be in (-1, 1)", self.g))?;
            if !(0.0..=1.0).contains(&self.albedo) {
                return Err(format!("raytracing.albedo: {} is outside [0, 1]", self.albedo));
            }
            Some(VolumeScattering { coefficient_per_m: self.lambda_per_mm * 1e3, phase: Arc::new(phase), albedo: self.albedo })
        } else {
            None
        };
        if self.rays == 0 {
            return Err("raytracing.rays: must be at least 1".into());
        }
        Ok(TraceConfig {
            rays: self.rays,
            reflection,
            volume,
            termination: Termination {
                min_power_fraction: self.min_power_fraction,
                max_reflections: self.max_reflections,
                ..Termination::default()
            },
            record_paths: 0,
        })
    }

    /// Short label of the scattering variant, as in the paper: N, S(n_diff), V(λ, g).
    pub fn variant_label(&self) -> String {
        let surface = match self.reflection {
            ReflectionChoice::Specular => None,
            ReflectionChoice::Mixed if self.n_diff == 0.0 => None,
            ReflectionChoice::Mixed => Some(format!("S n_diff={}", self.n_diff)),
            ReflectionChoice::Uniform => Some("S n_diff=1".into()),
            ReflectionChoice::Lambertian => Some("S lambertian".into()),
        };
        let volume = (self.lambda_per_mm > 0.0).then(|| format!("V λ={}/mm g={}", self.lambda_per_mm, self.g));
        match (surface, volume) {
            (None, None) => "N".into(),
            (Some(s), None) => s,
            (None, Some(v)) => v,
            (Some(s), Some(v)) => format!("{s} + {v}"),
        }
    }
}

/// A scattering variant from the command line: `N`, `S:0.5` (n_diff), or
/// `V:3.5:0` (λ_v in 1/mm and g).
///
/// ```
/// use weld_app::weld::config::ScatteringVariant;
/// assert_eq!(ScatteringVariant::parse("S:0.2").unwrap(), ScatteringVariant::Surface { n_diff: 0.2 });
/// assert!(ScatteringVariant::parse("V:x").is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ScatteringVariant {
    /// No scattering.
    None,
    /// Surface scattering with this diffuse fraction.
    Surface {
        /// n_diff.
        n_diff: f64,
    },
    /// Volume scattering.
    Volume {
        /// λ_v in 1/mm.
        lambda_per_mm: f64,
        /// HG g.
        g: f64,
    },
}

impl ScatteringVariant {
    /// Parses `N`, `S:n_diff`, `V:lambda_per_mm:g`.
    pub fn parse(s: &str) -> Result<Self, String> {
        let parts: Vec<&str> = s.split(':').collect();
        let num =
            |t: &str, what: &str| t.trim().parse::<f64>().map_err(|_| format!("scattering variant `{s}`: {what} `{t}` is not a number"));
        match parts.as_slice() {
            ["N"] | ["n"] => Ok(ScatteringVariant::None),
            ["S", n] | ["s", n] => {
                let n_diff = num(n, "n_diff")?;
                if !(0.0..=1.0).contains(&n_diff) {
                    return Err(format!("scattering variant `{s}`: n_diff must be in [0, 1]"));
                }
                Ok(ScatteringVariant::Surface { n_diff })
            }
            ["V", l, g] | ["v", l, g] => {
                let (lambda_per_mm, g) = (num(l, "lambda_per_mm")?, num(g, "g")?);
                if lambda_per_mm.is_nan() || lambda_per_mm <= 0.0 || g.is_nan() || g <= -1.0 || g >= 1.0 {
                    return Err(format!("scattering variant `{s}`: need lambda_per_mm > 0 and -1 < g < 1"));
                }
                Ok(ScatteringVariant::Volume { lambda_per_mm, g })
            }
            _ => Err(format!("scattering variant `{s}`: write N, S:n_diff (e.g. S:0.5) or V:lambda_per_mm:g (e.g. V:3.5:0)")),
        }
    }

    /// Parses a comma-separated list (`N,S:0.5,V:3.5:0`) into (as written, variant)
    /// pairs; empty entries are skipped, an empty list is an error.
    pub fn parse_list(list: &str) -> Result<Vec<(String, Self)>, String> {
        let v: Vec<(String, Self)> = list
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(|s| Self::parse(s).map(|v| (s.to_string(), v)))
            .collect::<Result<_, _>>()?;
        if v.is_empty() {
            return Err("give at least one variant".into());
        }
        Ok(v)
    }

    /// Applies the variant to a `[raytracing]` section (other fields unchanged).
    pub fn apply(&self, rt: &mut RayTracingSection) {
        match *self {
            ScatteringVariant::None => {
                rt.reflection = ReflectionChoice::Specular;
                rt.n_diff = 0.0;
                rt.lambda_per_mm = 0.0;
            }
            ScatteringVariant::Surface { n_diff } => {
                rt.reflection = ReflectionChoice::Mixed;
                rt.n_diff = n_diff;
                rt.lambda_per_mm = 0.0;
            }
            ScatteringVariant::Volume { lambda_per_mm, g } => {
                rt.reflection = ReflectionChoice::Specular;
                rt.n_diff = 0.0;
                rt.lambda_per_mm = lambda_per_mm;
                rt.g = g;
            }
        }
    }
}
