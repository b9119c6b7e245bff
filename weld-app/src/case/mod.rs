//! The TOML case format of `weld-app run` (documented with a complete example
//! in `cases/README.md`). Serde structs with unknown keys rejected; lengths and
//! times accept unit suffixes ([`Length`], [`Duration`]); [`load_case`] checks
//! everything before a run starts and names the file, line or field at fault.

// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod units;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use materials::{MaterialModel, MaterialRegistry, MaterialSpec};
use serde::{Deserialize, Serialize};
use sph_core::geometry::{Shape, ShapeOp};
use sph_core::heat_source::{GaussianSurfaceFlux, GaussianVolumeSource, VolumetricHeatSource};
use sph_core::kernel::{Dimension, Kernel, KernelChoice};
use sph_core::nalgebra::Vector3;
use sph_core::validation::ConstantMaterial;
use sph_core::{BlockSpec, DensityDiffusion, Domain, MaterialSlot, ParticleFlags, Solver, SolverConfig, TaitEos, TimeStepConfig};

pub use units::{Duration, Length};

/// A case file that cannot be run.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// OS error.
        source: std::io::Error,
    },
    /// TOML syntax, an unknown key, or a wrong type (the message has line and column).
    #[error("{}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// Parser message.
        message: String,
    },
    /// A value is out of range or inconsistent.
    #[error("{}: `{field}`: {problem}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Dotted field path, e.g. `blocks[1].temperature_k`.
        field: String,
        /// What is wrong and what to change.
        problem: String,
    },
}

/// `[simulation]`: dimension, lattice, kernel, box, end time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    /// 1, 2 or 3.
    pub dimension: u8,
    /// Lattice spacing dx.
    pub particle_spacing: Length,
    /// h/dx (default 1.3).
    #[serde(default = "default_ratio")]
    pub smoothing_ratio: f64,
    /// `cubic-spline`, `wendland-c2` (default) or `wendland-c4`.
    #[serde(default = "default_kernel")]
    pub kernel: KernelChoice,
    /// Simulated end time.
    pub end_time: Duration,
    /// Lower corner of the box (2 or 3 components).
    pub domain_min: Vec<Length>,
    /// Upper corner of the box.
    pub domain_max: Vec<Length>,
    /// Periodic axes (default none).
    #[serde(default)]
    pub periodic: [bool; 3],
}

fn default_ratio() -> f64 {
    1.3
}
fn default_kernel() -> KernelChoice {
    KernelChoice::WendlandC2
}
fn yes() -> bool {
    true
}

/// `[physics]`: switches and parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicsSection {
    /// Continuity + momentum (default true).
    #[serde(default = "yes")]
    pub fluid: bool,
    /// Energy equation (default true).
    #[serde(default = "yes")]
    pub heat: bool,
    /// Morris viscosity (default true).
    #[serde(default = "yes")]
    pub viscosity: bool,
    /// Gravity / body force per unit mass in m/s² (default 0).
    #[serde(default)]
    pub gravity_m_s2: [f64; 3],
    /// δ-SPH term, e.g. `{ model = "fourtakas", delta = 0.1 }` (default) or `{ model = "none" }`.
    #[serde(default = "default_diffusion")]
    pub density_diffusion: DensityDiffusion,
    /// Carman–Kozeny mushy drag constant in 1/s (default 1e6).
    #[serde(default = "default_drag")]
    pub mushy_drag_1_s: f64,
    /// HKL evaporation heat loss j(T) L_v on the free surface (default false):
    /// the area-exact `sph_core::free_surface::EvaporationHeatLoss`, without the
    /// particle removal and mass booking of `[free_surface] evaporation`.
    #[serde(default)]
    pub surface_losses: bool,
    /// Remove particles (spatter) that come within one kernel support of a non-periodic domain
    /// face, slower than the sound speed, and book their mass and energy in `summary.json`
    /// (`ejected`) instead of stopping the run (default false: a particle leaving the domain
    /// stops the run). See `sph_core::ejected_particles`.
    #[serde(default)]
    pub remove_ejected_particles: bool,
}

impl Default for PhysicsSection {
    fn default() -> Self {
        PhysicsSection {
            fluid: true,
            heat: true,
            viscosity: true,
            gravity_m_s2: [0.0; 3],
            density_diffusion: default_diffusion(),
            mushy_drag_1_s: default_drag(),
            surface_losses: false,
            remove_ejected_particles: false,
        }
    }
}

fn default_diffusion() -> DensityDiffusion {
    DensityDiffusion::Fourtakas { delta: 0.1 }
}
fn default_drag() -> f64 {
    1e6
}

/// `[time_step]`: the numbers of the Δt limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeStepSection {
    /// CFL number (0.25).
    #[serde(default = "d_cfl")]
    pub cfl: f64,
    /// Viscous number (0.125).
    #[serde(default = "d_visc")]
    pub viscous: f64,
    /// Conduction number (0.1).
    #[serde(default = "d_cond")]
    pub conduction: f64,
    /// Body-force number (0.25).
    #[serde(default = "d_cfl")]
    pub body_force: f64,
    /// Upper bound on Δt.
    #[serde(default)]
    pub max_dt: Option<Duration>,
}

fn d_cfl() -> f64 {
    0.25
}
fn d_visc() -> f64 {
    0.125
}
fn d_cond() -> f64 {
    0.1
}

impl Default for TimeStepSection {
    fn default() -> Self {
        TimeStepSection { cfl: 0.25, viscous: 0.125, conduction: 0.1, body_force: 0.25, max_dt: None }
    }
}

/// `[[materials]]`: a named material for the blocks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSection {
    /// Name the blocks refer to.
    pub name: String,
    /// A registered material (`"Al"`, `"AlMg3"`, `"Ti6Al4V"`) or `{ file = "my.toml" }`.
    #[serde(default)]
    pub material: Option<MaterialSpec>,
    /// Or constant properties (see `sph_core::validation::ConstantMaterial`).
    #[serde(default)]
    pub constant: Option<ConstantMaterial>,
    /// Tait c₀ in m/s.
    pub sound_speed_m_s: f64,
    /// Tait γ (default 7).
    #[serde(default = "d_gamma")]
    pub gamma: f64,
    /// Fixed reference density; default ρ(T) of the material.
    #[serde(default)]
    pub reference_density_kg_m3: Option<f64>,
}

fn d_gamma() -> f64 {
    7.0
}

/// Particle kind of a block.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BlockKind {
    /// Material that flows, melts, conducts.
    #[default]
    Material,
    /// Fixed wall particles (Adami et al. 2012).
    Wall,
    /// Fixed wall particles that model a flat, non-deforming free surface above
    /// the liquid (a free-slip lid on the vapour side of the interface, so the
    /// liquid under it carries the CSF surface band;
    /// `sph_core::ParticleFlags::FLAT_SURFACE`): the flat surface that thin-layer
    /// solutions such as the thermocapillary return flow assume.
    FlatSurface,
}

/// Thermal behaviour of a block.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ThermalKind {
    /// Conducts (material) / adiabatic (wall).
    #[default]
    Free,
    /// Temperature held at `temperature_k`.
    FixedTemperature,
}

/// A shape of a block, lengths with units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ShapeSection {
    /// Axis-aligned box [min, max).
    Box {
        /// Lower corner.
        min: Vec<Length>,
        /// Upper corner.
        max: Vec<Length>,
        /// `fill` (default) or `subtract`.
        #[serde(default)]
        op: ShapeOp,
    },
    /// Ball.
    Sphere {
        /// Centre.
        centre: Vec<Length>,
        /// Radius.
        radius: Length,
        /// `fill` or `subtract`.
        #[serde(default)]
        op: ShapeOp,
    },
    /// Cylinder from `base` along `axis` (its length is the height).
    Cylinder {
        /// Base centre.
        base: Vec<Length>,
        /// Axis vector.
        axis: Vec<Length>,
        /// Radius.
        radius: Length,
        /// `fill` or `subtract`.
        #[serde(default)]
        op: ShapeOp,
    },
}

/// `[[blocks]]`: particles on the lattice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockSection {
    /// Material name from `[[materials]]`.
    pub material: String,
    /// `material` (default), `wall` or `flat-surface`.
    #[serde(default)]
    pub kind: BlockKind,
    /// `free` (default) or `fixed-temperature`.
    #[serde(default)]
    pub thermal: ThermalKind,
    /// Initial temperature in K.
    pub temperature_k: f64,
    /// Initial velocity in m/s (default 0).
    #[serde(default)]
    pub velocity_m_s: [f64; 3],
    /// Shapes, applied in order.
    pub shapes: Vec<ShapeSection>,
}

/// `[[heat_sources]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum HeatSourceSection {
    /// Uniform q̇_V in a (moving) shape.
    Volumetric {
        /// q̇_V in W/m³.
        power_density_w_m3: f64,
        /// The region at t = 0 (its `op` is ignored).
        region: ShapeSection,
        /// Feed velocity in m/s.
        #[serde(default)]
        velocity_m_s: [f64; 3],
    },
    /// Gaussian volume source of total power P (exactly deposited).
    GaussianVolume {
        /// P in W.
        power_w: f64,
        /// Standard deviation.
        sigma: Length,
        /// Centre at t = 0.
        centre: Vec<Length>,
        /// Feed velocity in m/s.
        #[serde(default)]
        velocity_m_s: [f64; 3],
    },
    /// Gaussian surface flux on surface particles facing the beam.
    GaussianSurface {
        /// Beam power P in W.
        power_w: f64,
        /// Absorbed fraction (default 1).
        #[serde(default = "d_one")]
        absorptance: f64,
        /// 1/e² radius.
        radius: Length,
        /// A point on the beam axis at t = 0.
        axis_point: Vec<Length>,
        /// Propagation direction (default −z).
        #[serde(default = "d_down")]
        direction: [f64; 3],
        /// Feed velocity in m/s.
        #[serde(default)]
        velocity_m_s: [f64; 3],
    },
}

fn d_one() -> f64 {
    1.0
}
fn d_down() -> [f64; 3] {
    [0.0, 0.0, -1.0]
}

/// A quantity a probe records.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ProbeQuantity {
    /// T in K.
    Temperature,
    /// p in Pa.
    Pressure,
    /// |v| in m/s.
    Speed,
    /// f_l.
    LiquidFraction,
}

/// `[[probes]]`: the nearest non-wall particle's value at a point, in `timeseries.csv`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSection {
    /// Column name prefix.
    pub name: String,
    /// Point.
    pub position: Vec<Length>,
    /// What to record.
    pub quantity: ProbeQuantity,
}

/// `[output]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Interval of `.vtu` snapshots.
    pub snapshot_interval: Duration,
    /// Interval of `timeseries.csv` rows (default: the snapshot interval / 10).
    #[serde(default)]
    pub timeseries_interval: Option<Duration>,
    /// Interval of checkpoints (default: the snapshot interval).
    #[serde(default)]
    pub checkpoint_interval: Option<Duration>,
}

/// A whole case file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile {
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// `[simulation]`.
    pub simulation: SimulationSection,
    /// `[physics]`.
    #[serde(default)]
    pub physics: PhysicsSection,
    /// `[time_step]`.
    #[serde(default)]
    pub time_step: TimeStepSection,
    /// `[[materials]]`.
    pub materials: Vec<MaterialSection>,
    /// `[[blocks]]`.
    pub blocks: Vec<BlockSection>,
    /// `[[heat_sources]]`.
    #[serde(default)]
    pub heat_sources: Vec<HeatSourceSection>,
    /// `[[probes]]`.
    #[serde(default)]
    pub probes: Vec<ProbeSection>,
    /// `[output]`.
    pub output: OutputSection,
    /// `[free_surface]`: surface tension, Marangoni, recoil pressure, evaporation
    /// (see `sph_core::free_surface::FreeSurfaceConfig`; absent: none of them).
    #[serde(default)]
    pub free_surface: Option<sph_core::free_surface::FreeSurfaceConfig>,
    /// `[elastic]`: the elastic solid of Gray, Monaghan & Swift (2001) (see
    /// `sph_core::gray2001_elastic_solid::ElasticSolidConfig`; absent: solid
    /// particles are held in place).
    #[serde(default)]
    pub elastic: Option<sph_core::gray2001_elastic_solid::ElasticSolidConfig>,
    /// `[refinement]`: multilevel particle refinement that follows the laser
    /// (see `sph_core::refinement::RefinementConfig`; absent: uniform spacing).
    /// `particle_spacing` must then equal its `finest_spacing_m`.
    #[serde(default)]
    pub refinement: Option<sph_core::refinement::RefinementConfig>,
    /// `[laser]` of a weld case (with `[raytracing]` and `[coupling]`).
    #[serde(default)]
    pub laser: Option<crate::weld::config::LaserSection>,
    /// `[raytracing]` of a weld case.
    #[serde(default)]
    pub raytracing: Option<crate::weld::config::RayTracingSection>,
    /// `[coupling]` of a weld case.
    #[serde(default)]
    pub coupling: Option<crate::weld::config::CouplingSection>,
}

/// A checked case, ready to build.
#[derive(Clone, Debug)]
pub struct Case {
    /// The file it came from.
    pub path: PathBuf,
    /// Its content.
    pub file: CaseFile,
    /// Resolved materials, in `[[materials]]` order.
    pub materials: Vec<MaterialSlot>,
    /// The kernel.
    pub kernel: KernelChoice,
}

/// A probe with its point in m.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    /// Column name.
    pub name: String,
    /// Point in m.
    pub position_m: Vector3<f64>,
    /// Quantity.
    pub quantity: ProbeQuantity,
}

fn vec3(path: &Path, field: &str, v: &[Length], dim: usize) -> Result<Vector3<f64>, CaseError> {
    if v.len() != 3 && v.len() != dim {
        return Err(CaseError::Invalid {
            path: path.into(),
            field: field.into(),
            problem: format!("needs {dim} or 3 components, got {}", v.len()),
        });
    }
    let mut out = Vector3::zeros();
    for (k, c) in v.iter().enumerate().take(dim) {
        out[k] = c.0;
    }
    Ok(out)
}

fn shape(path: &Path, field: &str, s: &ShapeSection, dim: usize) -> Result<(ShapeOp, Shape), CaseError> {
    let r = match s {
        ShapeSection::Box { min, max, op } => (
            *op,
            Shape::Box { min_m: vec3(path, &format!("{field}.min"), min, dim)?, max_m: vec3(path, &format!("{field}.max"), max, dim)? },
        ),
        ShapeSection::Sphere { centre, radius, op } => {
            (*op, Shape::Sphere { centre_m: vec3(path, &format!("{field}.centre"), centre, dim)?, radius_m: radius.0 })
        }
        ShapeSection::Cylinder { base, axis, radius, op } => (
            *op,
            Shape::Cylinder {
                base_m: vec3(path, &format!("{field}.base"), base, dim)?,
                axis_m: vec3(path, &format!("{field}.axis"), axis, dim)?,
                radius_m: radius.0,
            },
        ),
    };
    r.1.validate().map_err(|problem| CaseError::Invalid { path: path.into(), field: field.into(), problem })?;
    if let Shape::Box { min_m, max_m } = &r.1
        && (0..dim).any(|a| max_m[a] <= min_m[a])
    {
        return Err(CaseError::Invalid { path: path.into(), field: field.into(), problem: "box max must exceed min on every axis".into() });
    }
    Ok(r)
}

/// Parses a case from TOML text (`path` is used in messages and for relative material files).
pub fn parse_case(text: &str, path: &Path) -> Result<Case, CaseError> {
    let file: CaseFile = toml::from_str(text).map_err(|e| CaseError::Parse { path: path.into(), message: e.to_string() })?;
    let inv = |field: &str, problem: String| CaseError::Invalid { path: path.into(), field: field.into(), problem };
    let sim = &file.simulation;
    let dim = Dimension::from_usize(sim.dimension as usize)
        .ok_or_else(|| inv("simulation.dimension", format!("must be 1, 2 or 3, got {}", sim.dimension)))?;
    let d = dim.as_usize();
    if !(sim.particle_spacing.0 > 0.0) {
        return Err(inv("simulation.particle_spacing", "must be positive".into()));
    }
    if !(0.8..=3.0).contains(&sim.smoothing_ratio) {
        return Err(inv("simulation.smoothing_ratio", format!("h/dx must be in [0.8, 3], got {}", sim.smoothing_ratio)));
    }
    if !(sim.end_time.0 > 0.0) {
        return Err(inv("simulation.end_time", "must be positive".into()));
    }
    let lo = vec3(path, "simulation.domain_min", &sim.domain_min, d)?;
    let hi = vec3(path, "simulation.domain_max", &sim.domain_max, d)?;
    for a in 0..d {
        if hi[a] <= lo[a] {
            return Err(inv("simulation.domain_max", format!("must exceed domain_min on axis {a}")));
        }
    }
    if !(file.output.snapshot_interval.0 > 0.0) {
        return Err(inv("output.snapshot_interval", "must be positive".into()));
    }
    for (k, v) in
        [("output.timeseries_interval", file.output.timeseries_interval), ("output.checkpoint_interval", file.output.checkpoint_interval)]
    {
        if let Some(v) = v
            && !(v.0 > 0.0)
        {
            return Err(inv(k, "must be positive".into()));
        }
    }
    let ts = &file.time_step;
    for (k, v) in [
        ("time_step.cfl", ts.cfl),
        ("time_step.viscous", ts.viscous),
        ("time_step.conduction", ts.conduction),
        ("time_step.body_force", ts.body_force),
    ] {
        if !(v > 0.0 && v <= 1.0) {
            return Err(inv(k, format!("must be in (0, 1], got {v}")));
        }
    }
    // Materials.
    if file.materials.is_empty() {
        return Err(inv("materials", "define at least one [[materials]] entry".into()));
    }
    let registry = MaterialRegistry::with_builtins();
    let base = path.parent().unwrap_or(Path::new("."));
    let mut slots = Vec::new();
    for (k, m) in file.materials.iter().enumerate() {
        let f = |s: &str| format!("materials[{k}].{s}");
        if file.materials[..k].iter().any(|o| o.name == m.name) {
            return Err(inv(&f("name"), format!("duplicate material name `{}`", m.name)));
        }
        let model: Arc<dyn MaterialModel> = match (&m.material, &m.constant) {
            (Some(spec), None) => registry.resolve(spec, base).map_err(|e| inv(&f("material"), e.to_string()))?,
            (None, Some(c)) => {
                if !(c.density_kg_m3 > 0.0
                    && c.conductivity_w_m_k > 0.0
                    && c.specific_heat_j_kg_k > 0.0
                    && c.viscosity_pa_s >= 0.0
                    && c.liquidus_k > c.solidus_k)
                {
                    return Err(inv(
                        &f("constant"),
                        "needs positive density, conductivity, specific heat, viscosity ≥ 0 and liquidus > solidus".into(),
                    ));
                }
                Arc::new(c.clone())
            }
            _ => return Err(inv(&f("material"), "give exactly one of `material` (a name or { file = ... }) and `constant`".into())),
        };
        if !(m.sound_speed_m_s > 0.0) || m.gamma < 1.0 {
            return Err(inv(&f("sound_speed_m_s"), "sound speed must be positive and gamma ≥ 1".into()));
        }
        slots.push(MaterialSlot {
            model,
            eos: TaitEos { sound_speed_m_s: m.sound_speed_m_s, gamma: m.gamma, reference_density_kg_m3: m.reference_density_kg_m3 },
        });
    }
    if file.blocks.is_empty() {
        return Err(inv("blocks", "define at least one [[blocks]] entry".into()));
    }
    for (k, b) in file.blocks.iter().enumerate() {
        if !file.materials.iter().any(|m| m.name == b.material) {
            let names: Vec<_> = file.materials.iter().map(|m| m.name.as_str()).collect();
            return Err(inv(
                &format!("blocks[{k}].material"),
                format!("no material named `{}` (defined: {})", b.material, names.join(", ")),
            ));
        }
        if !(b.temperature_k > 0.0 && b.temperature_k.is_finite()) {
            return Err(inv(&format!("blocks[{k}].temperature_k"), "must be a positive temperature in K".into()));
        }
        if b.shapes.is_empty() {
            return Err(inv(&format!("blocks[{k}].shapes"), "needs at least one shape".into()));
        }
        for (j, s) in b.shapes.iter().enumerate() {
            shape(path, &format!("blocks[{k}].shapes[{j}]"), s, d)?;
        }
    }
    for (k, h) in file.heat_sources.iter().enumerate() {
        let f = format!("heat_sources[{k}]");
        match h {
            HeatSourceSection::Volumetric { power_density_w_m3, region, .. } => {
                if !power_density_w_m3.is_finite() {
                    return Err(inv(&format!("{f}.power_density_w_m3"), "must be finite".into()));
                }
                shape(path, &format!("{f}.region"), region, d)?;
            }
            HeatSourceSection::GaussianVolume { power_w, sigma, centre, .. } => {
                if !(power_w.is_finite() && *power_w >= 0.0 && sigma.0 > 0.0) {
                    return Err(inv(&f, "needs power_w ≥ 0 and a positive sigma".into()));
                }
                vec3(path, &format!("{f}.centre"), centre, d)?;
            }
            HeatSourceSection::GaussianSurface { power_w, absorptance, radius, axis_point, direction, .. } => {
                if !(power_w.is_finite() && *power_w >= 0.0 && radius.0 > 0.0 && *absorptance > 0.0 && *absorptance <= 1.0) {
                    return Err(inv(&f, "needs power_w ≥ 0, a positive radius and 0 < absorptance ≤ 1".into()));
                }
                if radius.0 < sim.particle_spacing.0 {
                    return Err(inv(
                        &format!("{f}.radius"),
                        format!(
                            "beam radius {} m is below the particle spacing {} m; refine the lattice",
                            radius.0, sim.particle_spacing.0
                        ),
                    ));
                }
                if Vector3::from(*direction).norm() == 0.0 {
                    return Err(inv(&format!("{f}.direction"), "must be non-zero".into()));
                }
                vec3(path, &format!("{f}.axis_point"), axis_point, d)?;
            }
        }
    }
    for (k, p) in file.probes.iter().enumerate() {
        vec3(path, &format!("probes[{k}].position"), &p.position, d)?;
        if p.name.is_empty() || p.name.contains([',', '"', '\n']) {
            return Err(inv(&format!("probes[{k}].name"), "must be non-empty without commas or quotes".into()));
        }
    }
    Ok(Case { path: path.into(), kernel: sim.kernel, materials: slots, file })
}

/// Reads and checks a case file.
pub fn load_case(path: &Path) -> Result<Case, CaseError> {
    let text = std::fs::read_to_string(path).map_err(|source| CaseError::Io { path: path.into(), source })?;
    parse_case(&text, path)
}

impl Case {
    /// Spatial dimension.
    pub fn dimension(&self) -> Dimension {
        Dimension::from_usize(self.file.simulation.dimension as usize).unwrap_or(Dimension::Three)
    }

    /// The solver configuration.
    pub fn solver_config(&self) -> SolverConfig {
        let sim = &self.file.simulation;
        let d = self.dimension().as_usize();
        let mut lo = Vector3::zeros();
        let mut hi = Vector3::zeros();
        for a in 0..d {
            lo[a] = sim.domain_min[a].0;
            hi[a] = sim.domain_max[a].0;
        }
        let mut domain = Domain::new(self.dimension(), lo, hi);
        domain.periodic = sim.periodic;
        let ph = &self.file.physics;
        let mut cfg = SolverConfig::new(domain);
        cfg.fluid = ph.fluid;
        cfg.heat = ph.heat;
        cfg.viscosity = ph.viscosity;
        cfg.gravity_m_s2 = Vector3::from(ph.gravity_m_s2);
        cfg.density_diffusion = ph.density_diffusion;
        cfg.mushy_drag_1_s = ph.mushy_drag_1_s;
        if let Some(e) = self.file.elastic {
            cfg.elastic = e;
        }
        let ts = &self.file.time_step;
        cfg.time_step = TimeStepConfig {
            cfl: ts.cfl,
            viscous: ts.viscous,
            conduction: ts.conduction,
            body_force: ts.body_force,
            max_dt_s: ts.max_dt.map(|d| d.0),
        };
        cfg
    }

    /// Probes with points in m.
    pub fn probes(&self) -> Vec<Probe> {
        let d = self.dimension().as_usize();
        self.file
            .probes
            .iter()
            .map(|p| Probe {
                name: p.name.clone(),
                position_m: vec3(&self.path, "", &p.position, d).unwrap_or_default(),
                quantity: p.quantity,
            })
            .collect()
    }

    /// Builds the solver with its blocks and heat sources.
    pub fn build<K: Kernel>(&self, kernel: K) -> Result<Solver<K>, CaseError> {
        let sim = &self.file.simulation;
        let d = self.dimension().as_usize();
        let inv = |field: String, problem: String| CaseError::Invalid { path: self.path.clone(), field, problem };
        let mut s = Solver::new(kernel, self.solver_config(), self.materials.clone(), sim.particle_spacing.0, sim.smoothing_ratio)
            .map_err(|e| inv("simulation".into(), e.to_string()))?;
        for (k, b) in self.file.blocks.iter().enumerate() {
            let material = self.file.materials.iter().position(|m| m.name == b.material).unwrap_or(0) as u16;
            let shapes = b
                .shapes
                .iter()
                .enumerate()
                .map(|(j, sh)| shape(&self.path, &format!("blocks[{k}].shapes[{j}]"), sh, d))
                .collect::<Result<Vec<_>, _>>()?;
            let n = s
                .add_block(&BlockSpec {
                    material,
                    shapes,
                    temperature_k: b.temperature_k,
                    velocity_m_s: Vector3::from(b.velocity_m_s),
                    wall: b.kind != BlockKind::Material,
                    fixed_temperature: b.thermal == ThermalKind::FixedTemperature,
                })
                .map_err(|e| inv(format!("blocks[{k}]"), e.to_string()))?;
            if b.kind == BlockKind::FlatSurface {
                s.particles_mut().set_flags_of_last(n, ParticleFlags::FLAT_SURFACE);
            }
            if n == 0 {
                return Err(inv(
                    format!("blocks[{k}].shapes"),
                    "the shapes contain no lattice point; enlarge them or refine particle_spacing".into(),
                ));
            }
        }
        for (k, h) in self.file.heat_sources.iter().enumerate() {
            let f = format!("heat_sources[{k}]");
            match h {
                HeatSourceSection::Volumetric { power_density_w_m3, region, velocity_m_s } => {
                    let (_, region) = shape(&self.path, &format!("{f}.region"), region, d)?;
                    s.add_heat_source(Box::new(VolumetricHeatSource {
                        region,
                        power_density_w_m3: *power_density_w_m3,
                        velocity_m_s: Vector3::from(*velocity_m_s),
                    }));
                }
                HeatSourceSection::GaussianVolume { power_w, sigma, centre, velocity_m_s } => {
                    let c = vec3(&self.path, &f, centre, d)?;
                    s.add_heat_source(Box::new(GaussianVolumeSource::new(*power_w, sigma.0, c, Vector3::from(*velocity_m_s))));
                }
                HeatSourceSection::GaussianSurface { power_w, absorptance, radius, axis_point, direction, velocity_m_s } => {
                    let a = vec3(&self.path, &f, axis_point, d)?;
                    s.add_heat_source(Box::new(GaussianSurfaceFlux::new(
                        *power_w,
                        *absorptance,
                        radius.0,
                        a,
                        Vector3::from(*direction),
                        Vector3::from(*velocity_m_s),
                    )));
                }
            }
        }
        if self.file.physics.surface_losses {
            s.add_heat_source(Box::new(sph_core::free_surface::EvaporationHeatLoss::default()));
        }
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[simulation]
dimension = 2
particle_spacing = "5 mm"
end_time = "10 ms"
domain_min = ["-20 mm", "-20 mm"]
domain_max = ["200 mm", "200 mm"]

[[materials]]
name = "water"
constant = { density_kg_m3 = 1000.0, conductivity_w_m_k = 0.6, specific_heat_j_kg_k = 4180.0, viscosity_pa_s = 1e-3, solidus_k = 1.0, liquidus_k = 2.0 }
sound_speed_m_s = 20.0

[[blocks]]
material = "water"
temperature_k = 300.0
shapes = [{ type = "box", min = [0, 0], max = ["50 mm", "100 mm"] }]

[output]
snapshot_interval = "5 ms"
"#;

    #[test]
    fn good_case_parses_and_builds() {
        let c = parse_case(GOOD, Path::new("good.toml")).unwrap();
        let s = c.build(sph_core::kernel::WendlandC2).unwrap();
        assert_eq!(s.particles().len(), 10 * 20);
        assert_eq!(c.file.simulation.particle_spacing.0, 5e-3);
    }

    #[test]
    fn flat_surface_blocks_are_free_slip_walls() {
        let lid = r#"
[[blocks]]
material = "water"
kind = "flat-surface"
temperature_k = 300.0
shapes = [{ type = "box", min = [0, "100 mm"], max = ["50 mm", "115 mm"] }]

[output]"#;
        let c = parse_case(&GOOD.replace("\n[output]", lid), Path::new("lid.toml")).unwrap();
        let s = c.build(sph_core::kernel::WendlandC2).unwrap();
        let p = s.particles();
        assert_eq!(p.len(), 10 * 20 + 10 * 3);
        for i in 0..p.len() {
            let lid = p.position[i].y > 0.1;
            assert_eq!(p.flags[i].has(ParticleFlags::WALL), lid, "particle {i}");
            assert_eq!(p.flags[i].has(ParticleFlags::FLAT_SURFACE), lid, "particle {i}");
        }
    }

    #[test]
    fn errors_name_the_file_and_field() {
        let bad = GOOD.replace("material = \"water\"\ntemperature_k", "material = \"oil\"\ntemperature_k");
        let e = parse_case(&bad, Path::new("case.toml")).unwrap_err().to_string();
        assert!(e.contains("case.toml") && e.contains("blocks[0].material") && e.contains("oil"), "{e}");
        let unknown = GOOD.replace("end_time = \"10 ms\"", "end_time = \"10 ms\"\nend_tme = 3");
        let e = parse_case(&unknown, Path::new("case.toml")).unwrap_err().to_string();
        assert!(e.contains("end_tme") && e.contains("line"), "{e}");
        let unit = GOOD.replace("\"5 mm\"", "\"5 furlong\"");
        let e = parse_case(&unit, Path::new("case.toml")).unwrap_err().to_string();
        assert!(e.contains("furlong"), "{e}");
        let dim = GOOD.replace("dimension = 2", "dimension = 4");
        assert!(parse_case(&dim, Path::new("c.toml")).unwrap_err().to_string().contains("simulation.dimension"));
    }
}
