//! The co-simulation driver: called by `weld-app run` around every SPH step of
//! a case that has `[laser]`, `[raytracing]` and `[coupling]` sections.
//!
//! Before a step it calls the ray tracer when a call is due (and limits the step
//! so that calls land on their times); after a step it books the energy ledger.
//! Its whole state is serialisable, so a checkpoint taken between calls
//! restarts bit for bit.

use std::path::Path;
use std::sync::{Arc, Mutex, PoisonError};

use serde::{Deserialize, Serialize};
use sph_core::kernel::Kernel;
use sph_core::solver::Solver;

use super::capillary_export::{ExportedCapillary, write_index};
use super::capillary_trace::{CallOutcome, CapillaryTracer, RemoteTraceConfig, StageTimes, TracerBackend};
use super::config::{CouplingSection, LaserSection, RayTracingSection};
use crate::coupling::capillary_depth::{DepthProbe, capillary_depth_m};
use crate::coupling::laser_heat::{LaserHeatSource, LaserPower};
use crate::error::AppError;
use crate::output::vtk::{Field, PvdSeries, write_vtp};

/// The three weld sections of a case file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WeldSections {
    /// `[laser]`.
    pub laser: LaserSection,
    /// `[raytracing]`.
    pub raytracing: RayTracingSection,
    /// `[coupling]`.
    pub coupling: CouplingSection,
}

/// One row of the weld time series (one per ray-tracing call).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WeldRow {
    /// Time in s.
    pub time_s: f64,
    /// Capillary depth in m (see [`crate::coupling::capillary_depth`]).
    pub capillary_depth_m: f64,
    /// Laser power in, W.
    pub power_in_w: f64,
    /// Absorbed on the walls, W.
    pub absorbed_power_w: f64,
    /// Absorbed in the vapour, W.
    pub vapour_power_w: f64,
    /// Escaped, W.
    pub escaped_power_w: f64,
    /// Truncated, W.
    pub truncated_power_w: f64,
    /// Mean reflections per ray.
    pub mean_reflections: f64,
    /// Largest temperature, K.
    pub max_temperature_k: f64,
    /// Melt volume, m³.
    pub melt_volume_m3: f64,
    /// Particles.
    pub particles: usize,
    /// Capillary triangles.
    pub triangles: usize,
}

impl WeldRow {
    /// CSV header (the column names are the field names).
    pub const HEADER: &'static str = "time_s,capillary_depth_m,absorbed_power_w,escaped_power_w,max_temperature_k,melt_volume_m3,particles,power_in_w,vapour_power_w,truncated_power_w,mean_reflections,triangles";

    /// CSV line.
    pub fn csv(&self) -> String {
        format!(
            "{:e},{:e},{:e},{:e},{:e},{:e},{},{:e},{:e},{:e},{:e},{}",
            self.time_s,
            self.capillary_depth_m,
            self.absorbed_power_w,
            self.escaped_power_w,
            self.max_temperature_k,
            self.melt_volume_m3,
            self.particles,
            self.power_in_w,
            self.vapour_power_w,
            self.truncated_power_w,
            self.mean_reflections,
            self.triangles
        )
    }
}

/// Energy ledger in J, integrated step by step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyLedger {
    /// ∫ P_in dt.
    pub laser_in_j: f64,
    /// ∫ P_abs dt (traced).
    pub absorbed_j: f64,
    /// ∫ P_vap dt.
    pub vapour_j: f64,
    /// ∫ P_esc dt.
    pub escaped_j: f64,
    /// ∫ P_trunc dt.
    pub truncated_j: f64,
    /// ∫ (power held by the SPH particles) dt.
    pub deposited_j: f64,
    /// Σ m h + ½ m v² at the start.
    pub initial_energy_j: f64,
}

/// Serialisable state of the driver (saved in checkpoints).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct WeldState {
    /// Calls done.
    pub calls: u64,
    /// Time of the next call in s.
    pub next_call_s: f64,
    /// Rows so far.
    pub rows: Vec<WeldRow>,
    /// Accumulated stage times.
    pub times: StageTimes,
    /// Energy ledger.
    pub ledger: EnergyLedger,
    /// Current per-call powers [in, absorbed, vapour, escaped, truncated].
    pub current_w: [f64; 5],
    /// Laser power per particle id at the last call.
    pub laser_ids: Vec<u64>,
    /// Power in W for each id.
    pub laser_power_w: Vec<f64>,
    /// Mesh files written, with their times.
    pub meshes: Vec<(f64, String)>,
    /// The capillaries exported as PLY (`capillaries.csv`).
    #[serde(default)]
    pub capillaries: Vec<ExportedCapillary>,
    /// Whether the ledger's initial energy was taken.
    pub started: bool,
}

/// The driver.
#[derive(Debug)]
pub struct WeldDriver {
    /// The case's weld sections.
    pub sections: WeldSections,
    /// State.
    pub state: WeldState,
    tracer: CapillaryTracer,
    laser: Arc<Mutex<LaserPower>>,
    optics: optics::SurfaceOptics,
    bottom_z_m: f64,
    spacing_m: f64,
    last_outcome: Option<CallOutcome>,
    /// The workpiece material as `weld-app absorb --material` takes it (for `absorb.toml`).
    absorb_material: String,
}

/// Checks the weld sections against the workpiece before anything runs.
pub fn validate_sections(s: &WeldSections, spacing_m: f64, workpiece_min_m: [f64; 3], workpiece_max_m: [f64; 3]) -> Result<(), String> {
    let l = &s.laser;
    if !(l.power_w.is_finite() && l.power_w > 0.0) {
        return Err(format!("laser.power_w: {} W — the laser power must be positive", l.power_w));
    }
    if l.focal_diameter.0 < spacing_m {
        return Err(format!(
            "laser.focal_diameter: {} m is below the particle spacing {} m — refine the particles or widen the beam",
            l.focal_diameter.0, spacing_m
        ));
    }
    let [x, y] = l.axis_xy_m(0.0);
    if x < workpiece_min_m[0] || x > workpiece_max_m[0] || y < workpiece_min_m[1] || y > workpiece_max_m[1] {
        return Err(format!(
            "laser.start: the beam axis ({x}, {y}) m is outside the workpiece [{}, {}] × [{}, {}] m — move the beam onto the workpiece",
            workpiece_min_m[0], workpiece_max_m[0], workpiece_min_m[1], workpiece_max_m[1]
        ));
    }
    if (l.top_z.0 - workpiece_max_m[2]).abs() > 2.0 * spacing_m {
        return Err(format!(
            "laser.top_z: {} m, but the workpiece top is at {} m — set top_z to the top surface",
            l.top_z.0, workpiece_max_m[2]
        ));
    }
    if s.raytracing.interval.0.is_nan() || s.raytracing.interval.0 <= 0.0 {
        return Err("raytracing.interval: must be positive".into());
    }
    s.raytracing.trace_config()?;
    if s.coupling.capillary_radius.0 < l.focal_diameter.0 {
        return Err(format!(
            "coupling.capillary_radius: {} m is smaller than the focal diameter {} m — the meshed region must contain the capillary mouth",
            s.coupling.capillary_radius.0, l.focal_diameter.0
        ));
    }
    Ok(())
}

impl WeldDriver {
    /// Sets up the driver and registers the laser heat source on `solver`.
    /// `material` is the workpiece material (its optical constants are used).
    pub fn new<K: Kernel + 'static>(
        sections: WeldSections,
        solver: &mut Solver<K>,
        material: &dyn materials::MaterialModel,
        bottom_z_m: f64,
    ) -> Result<Self, AppError> {
        let optics = optics::SurfaceOptics::from_material(material, sections.laser.wavelength_nm * 1e-9)
            .map_err(|e| AppError::Usage(format!("laser.wavelength_nm: {e}")))?;
        let backend = TracerBackend::connect(&sections.raytracing.tracer, sections.raytracing.timeout_s).map_err(AppError::Usage)?;
        let spacing_m = solver.particle_spacing_m();
        let tracer = CapillaryTracer::new(&sections.coupling, spacing_m, backend).map_err(AppError::Usage)?;
        let (source, laser) = LaserHeatSource::new();
        solver.add_heat_source(Box::new(source));
        Ok(WeldDriver {
            sections,
            state: WeldState::default(),
            tracer,
            laser,
            optics,
            bottom_z_m,
            spacing_m,
            last_outcome: None,
            absorb_material: material.name().to_string(),
        })
    }

    /// How the exported `absorb.toml` names the material (default: the
    /// material's own name; set the case's registry name or file path here).
    pub fn set_absorb_material(&mut self, material: String) {
        self.absorb_material = material;
    }

    /// Restores a checkpointed state (call after [`WeldDriver::new`]).
    pub fn restore(&mut self, state: WeldState) {
        self.laser.lock().unwrap_or_else(PoisonError::into_inner).set(&state.laser_ids, &state.laser_power_w);
        self.state = state;
    }

    /// Largest step that still lands on the next call.
    pub fn max_step_s(&self, time_s: f64) -> f64 {
        (self.state.next_call_s - time_s).max(0.0)
    }

    fn depth_probe(&self, time_s: f64) -> DepthProbe {
        let l = &self.sections.laser;
        DepthProbe {
            axis_xy_m: l.axis_xy_m(time_s),
            radius_m: self.sections.coupling.depth_probe_radius.map(|r| r.0).unwrap_or(0.5 * l.focal_diameter.0),
            top_z_m: l.top_z.0,
            bottom_z_m: self.bottom_z_m,
            column_m: self.spacing_m,
        }
    }

    /// Capillary depth now, in m.
    pub fn capillary_depth_m<K: Kernel>(&self, solver: &Solver<K>) -> f64 {
        let p = solver.particles();
        capillary_depth_m(&p.position, |i| !p.is_wall(i), &self.depth_probe(solver.time_s()))
    }

    /// Before a step: runs the ray tracer if a call is due. Writes the mesh as
    /// `.vtp` into `out_dir` when enabled. Returns whether a call happened.
    pub fn before_step<K: Kernel>(&mut self, solver: &Solver<K>, out_dir: &Path) -> Result<bool, AppError> {
        let t = solver.time_s();
        if !self.state.started {
            let d = solver.diagnostics();
            self.state.ledger.initial_energy_j = d.enthalpy_j + d.kinetic_energy_j;
            self.state.started = true;
        }
        if t + 1e-15 < self.state.next_call_s {
            return Ok(false);
        }
        let cfg = RemoteTraceConfig {
            beam: self.sections.laser.beam_at(t),
            raytracing: self.sections.raytracing.clone(),
            optics: self.optics,
            top_z_m: self.sections.laser.top_z.0,
        };
        let axis = self.sections.laser.axis_xy_m(t);
        let seed = self.sections.raytracing.seed.wrapping_add(self.state.calls);
        let outcome = self
            .tracer
            .call(solver, &cfg, axis, self.bottom_z_m, seed, &self.laser)
            .map_err(|e| AppError::Usage(format!("ray-tracing call {} at t = {t:e} s: {e}", self.state.calls)))?;
        let d = solver.diagnostics();
        let row = WeldRow {
            time_s: t,
            capillary_depth_m: self.capillary_depth_m(solver),
            power_in_w: outcome.power_in_w,
            absorbed_power_w: outcome.power_absorbed_w,
            vapour_power_w: outcome.power_vapour_w,
            escaped_power_w: outcome.power_escaped_w,
            truncated_power_w: outcome.power_truncated_w,
            mean_reflections: outcome.mean_reflections,
            max_temperature_k: d.max_temperature_k,
            melt_volume_m3: d.melt_volume_m3,
            particles: d.particles,
            triangles: outcome.triangles.len(),
        };
        self.state.rows.push(row);
        self.state.times += outcome.times;
        self.state.current_w =
            [outcome.power_in_w, outcome.power_absorbed_w, outcome.power_vapour_w, outcome.power_escaped_w, outcome.power_truncated_w];
        {
            let lp = self.laser.lock().unwrap_or_else(PoisonError::into_inner);
            let (ids, w) = lp.entries();
            self.state.laser_ids.clear();
            self.state.laser_ids.extend_from_slice(ids);
            self.state.laser_power_w.clear();
            self.state.laser_power_w.extend_from_slice(w);
        }
        if self.sections.coupling.write_meshes {
            let name = format!("capillary_{:06}.vtp", self.state.calls);
            let area: Vec<f64> = outcome
                .triangles
                .iter()
                .map(|tr| {
                    let [a, b, c] = tr.map(|v| outcome.vertices[v as usize]);
                    0.5 * (b - a).cross(&(c - a)).norm()
                })
                .collect();
            let irr: Vec<f64> = outcome.absorbed_w.iter().zip(&area).map(|(w, a)| if *a > 0.0 { w / a } else { 0.0 }).collect();
            write_vtp(
                &out_dir.join(&name),
                &outcome.vertices,
                &outcome.triangles,
                &[],
                &[Field::Scalar("absorbed_w", &outcome.absorbed_w), Field::Scalar("irradiance_w_m2", &irr)],
            )
            .map_err(|e| AppError::io(out_dir.join(&name), e))?;
            self.state.meshes.push((t, name));
            let mut pvd = PvdSeries::new();
            for (time, f) in &self.state.meshes {
                pvd.push(*time, f.clone());
            }
            pvd.write(&out_dir.join("capillary.pvd")).map_err(|e| AppError::io(out_dir.join("capillary.pvd"), e))?;
            let ply = format!("capillary_{:06}.ply", self.state.calls);
            let mesh = surface_recon::IndexedMesh { vertices: outcome.vertices.clone(), triangles: outcome.triangles.clone() };
            let format = surface_recon::io::PlyFormat::BinaryLittleEndian;
            surface_recon::io::write_ply_with_face_property(out_dir.join(&ply), &mesh, None, format, "liquid", &outcome.liquid)
                .map_err(|e| AppError::Other(Box::new(e)))?;
            self.state.capillaries.push(ExportedCapillary {
                call: self.state.calls,
                time_s: t,
                mesh: ply,
                beam_xy_m: axis,
                triangles: outcome.triangles.len(),
                liquid_triangles: outcome.liquid.iter().filter(|&&l| l != 0).count(),
                absorbed_power_w: outcome.power_absorbed_w,
                liquid_absorbed_power_w: outcome.liquid_absorbed_w,
                holes_filled: outcome.holes.filled,
                fill_triangles: outcome.holes.triangles_added,
            });
            let base_seed = self.sections.raytracing.seed;
            write_index(out_dir, &self.state.capillaries, &self.sections, &self.absorb_material, |call| base_seed.wrapping_add(call))?;
        }
        self.last_outcome = Some(outcome);
        self.state.calls += 1;
        self.state.next_call_s = t + self.sections.raytracing.interval.0;
        Ok(true)
    }

    /// After a step of `dt_s`: books the ledger.
    pub fn after_step(&mut self, dt_s: f64) {
        let [pin, pabs, pvap, pesc, ptr] = self.state.current_w;
        let l = &mut self.state.ledger;
        l.laser_in_j += pin * dt_s;
        l.absorbed_j += pabs * dt_s;
        l.vapour_j += pvap * dt_s;
        l.escaped_j += pesc * dt_s;
        l.truncated_j += ptr * dt_s;
        l.deposited_j += self.laser.lock().unwrap_or_else(PoisonError::into_inner).total_w() * dt_s;
    }

    /// The last call's outcome (mesh, powers), if any.
    pub fn last_outcome(&self) -> Option<&CallOutcome> {
        self.last_outcome.as_ref()
    }
}
