//! What `weld-app run` adds around the plain SPH loop when a case has a
//! `[free_surface]` section (surface tension, Marangoni, recoil, evaporation)
//! and/or the weld sections `[laser]` + `[raytracing]` + `[coupling]`.

use std::path::Path;

use nalgebra::Point3;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use sph_core::ejected_particles::{EjectionLedger, remove_ejected};
use sph_core::free_surface::{EvaporationLedger, EvaporationProbe, remove_evaporated};
use sph_core::kernel::Kernel;
use sph_core::refinement::Refiner;
use sph_core::solver::Solver;

use super::driver::{WeldDriver, WeldSections, WeldState, validate_sections};
use super::report;
use crate::case::Case;
use crate::error::AppError;
use crate::output::cross_section::{CrossSection, plot_cross_section};

/// Serialisable state of the hooks (saved in `checkpoint.json`).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct HookState {
    /// The weld driver's state.
    pub weld: Option<WeldState>,
    /// Particles removed by evaporation.
    pub evaporation: EvaporationLedger,
    /// Particles removed at the domain boundary (`[physics] remove_ejected_particles`).
    #[serde(default)]
    pub ejected: EjectionLedger,
    /// Cross-section PNGs written (their times in s).
    pub cross_sections_done: Vec<f64>,
}

/// The hooks of one run.
#[derive(Debug, Default)]
pub struct RunHooks {
    /// The weld driver (weld cases only).
    pub weld: Option<WeldDriver>,
    evaporation_probe: Option<EvaporationProbe>,
    evaporation_on: bool,
    /// Evaporated particles.
    pub evaporation: EvaporationLedger,
    ejection_on: bool,
    /// Particles removed at the domain boundary (spatter).
    pub ejected: EjectionLedger,
    cross_sections_done: Vec<f64>,
    /// Multilevel refinement (`[refinement]`).
    pub refiner: Option<Refiner>,
}

fn usage(e: impl std::fmt::Display) -> AppError {
    AppError::Usage(e.to_string())
}

/// Installs the case's free-surface terms and weld driver on `solver`.
pub fn install<K: Kernel + 'static>(case: &Case, solver: &mut Solver<K>) -> Result<RunHooks, AppError> {
    let f = &case.file;
    let path = case.path.display();
    let mut hooks = RunHooks { ejection_on: f.physics.remove_ejected_particles, ..RunHooks::default() };
    if let Some(rc) = &f.refinement {
        rc.validate().map_err(|e| usage(format!("{path}: [refinement] {e}")))?;
        let dx = solver.particle_spacing_m();
        if (rc.finest_spacing_m - dx).abs() > 1e-9 * dx {
            return Err(usage(format!(
                "{path}: [refinement] finest_spacing_m = {} m must equal [simulation] particle_spacing = {dx} m",
                rc.finest_spacing_m
            )));
        }
        let mut refiner = Refiner::for_solver(rc, solver).map_err(|e| usage(format!("{path}: [refinement] {e}")))?;
        // The blocks were filled at the finest spacing: coarsen them outside the zones.
        let domain = solver.config().domain.clone();
        let t = solver.time_s();
        refiner.refine_particles(solver.particles_mut(), &domain, t, true);
        solver.update_thermodynamics();
        hooks.refiner = Some(refiner);
    }
    if let Some(fs) = &f.free_surface {
        if f.physics.surface_losses && fs.evaporation {
            return Err(usage(format!(
                "{path}: [physics] surface_losses and [free_surface] evaporation both remove the evaporation heat: switch one off"
            )));
        }
        hooks.evaporation_probe = fs.install(solver);
        hooks.evaporation_on = fs.evaporation;
    }
    match (&f.laser, &f.raytracing, &f.coupling) {
        (None, None, None) => {}
        (Some(laser), Some(raytracing), Some(coupling)) => {
            let sections = WeldSections { laser: laser.clone(), raytracing: raytracing.clone(), coupling: coupling.clone() };
            let p = solver.particles();
            let dx = solver.particle_spacing_m();
            let metal: Vec<usize> = (0..p.len()).filter(|&i| !p.is_wall(i)).collect();
            let first =
                *metal.first().ok_or_else(|| usage(format!("{path}: a weld case needs a material block (no non-wall particles)")))?;
            let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
            for &i in &metal {
                for k in 0..3 {
                    lo[k] = lo[k].min(p.position[i][k] - 0.5 * dx);
                    hi[k] = hi[k].max(p.position[i][k] + 0.5 * dx);
                }
            }
            validate_sections(&sections, dx, lo, hi).map_err(|e| usage(format!("{path}: {e}")))?;
            if let Some(rc) = &f.refinement {
                check_zone_contains_beam(rc, &sections).map_err(|e| usage(format!("{path}: {e}")))?;
            }
            let slot = p.material[first] as usize;
            let material = solver.materials()[slot].model.clone();
            let mut driver = WeldDriver::new(sections, solver, material.as_ref(), lo[2])?;
            if let Some(spec) = f.materials.get(slot).and_then(|m| m.material.as_ref()) {
                let dir = case.path.parent().unwrap_or(std::path::Path::new("."));
                driver.set_absorb_material(crate::weld::capillary_export::absorb_material(spec, dir));
            }
            hooks.weld = Some(driver);
        }
        _ => {
            return Err(usage(format!(
                "{path}: a weld case needs all three sections [laser], [raytracing] and [coupling] (or none of them)"
            )));
        }
    }
    Ok(hooks)
}

/// The finest refinement zone must contain the beam axis on the top surface
/// and move with the feed; otherwise the capillary would form in coarse particles.
fn check_zone_contains_beam(rc: &sph_core::refinement::RefinementConfig, s: &WeldSections) -> Result<(), String> {
    use sph_core::refinement::ZoneShape;
    let l = &s.laser;
    let v = rc.velocity_m_s;
    if (v.x - l.feed_velocity_m_s[0]).abs() > 1e-12 || (v.y - l.feed_velocity_m_s[1]).abs() > 1e-12 {
        return Err(format!(
            "[refinement] velocity_m_s = [{}, {}, {}] must equal the laser feed [{}, {}, 0] so that the zones follow the beam",
            v.x, v.y, v.z, l.feed_velocity_m_s[0], l.feed_velocity_m_s[1]
        ));
    }
    let [bx, by] = l.axis_xy_m(0.0);
    let d = nalgebra::Vector3::new(bx, by, l.top_z.0) - rc.reference_point_m;
    let inside = match rc.zones.first() {
        Some(ZoneShape::Box { min_offset_m, max_offset_m }) => (0..3).all(|k| d[k] >= min_offset_m[k] && d[k] <= max_offset_m[k]),
        Some(ZoneShape::BeamCylinder { radius_m, depth_m, height_m }) => {
            (d.x * d.x + d.y * d.y).sqrt() <= *radius_m && d.z >= -depth_m && d.z <= *height_m
        }
        None => true,
    };
    if !inside {
        return Err(format!(
            "[refinement] the finest zone does not contain the beam axis ({bx}, {by}) m on the top surface: move reference_point_m onto the laser start or enlarge zones[0]"
        ));
    }
    Ok(())
}

impl RunHooks {
    /// Time of the next event the solver must land on (a ray-tracing call).
    pub fn next_event_s(&self) -> f64 {
        self.weld.as_ref().map_or(f64::INFINITY, |w| w.state.next_call_s)
    }

    /// Before a step (ray tracing when due).
    pub fn before_step<K: Kernel>(&mut self, solver: &Solver<K>, dir: &Path) -> Result<(), AppError> {
        if let Some(w) = &mut self.weld {
            w.before_step(solver, dir)?;
        }
        Ok(())
    }

    /// After a step of `dt_s`: ledgers, evaporated particles, cross-sections.
    pub fn after_step<K: Kernel>(&mut self, solver: &mut Solver<K>, dt_s: f64, dir: &Path) -> Result<(), AppError> {
        if let Some(probe) = &self.evaporation_probe {
            self.evaporation.book_flux(&probe.last(), dt_s);
        }
        if self.evaporation_on {
            remove_evaporated(solver, &mut self.evaporation);
        }
        if self.ejection_on {
            let margin_m = solver.kernel().support_radius(solver.smoothing_length_m());
            remove_ejected(solver, margin_m, &mut self.ejected);
        }
        if let Some(r) = &mut self.refiner {
            r.after_step(solver);
        }
        let Some(w) = &mut self.weld else { return Ok(()) };
        w.after_step(dt_s);
        let t = solver.time_s();
        let due: Vec<f64> = w
            .sections
            .coupling
            .cross_section_times
            .iter()
            .map(|d| d.0)
            .filter(|&ts| reached(t, ts) && !self.cross_sections_done.contains(&ts))
            .collect();
        for ts in due {
            self.cross_sections_done.push(ts);
            let p = solver.particles();
            let idx: Vec<usize> = (0..p.len()).filter(|&i| !p.is_wall(i)).collect();
            let pos: Vec<Point3<f64>> = idx.iter().map(|&i| Point3::from(p.position[i])).collect();
            let temp: Vec<f64> = idx.iter().map(|&i| p.temperature[i]).collect();
            let fl: Vec<f64> = idx.iter().map(|&i| p.liquid_fraction[i]).collect();
            let model = &solver.materials()[p.material[idx[0]] as usize].model;
            let (verts, tris) = w.last_outcome().map_or((&[][..], &[][..]), |o| (&o.vertices[..], &o.triangles[..]));
            let axis = w.sections.laser.axis_xy_m(t);
            // the slab through the beam axis, snapped onto the particle lattice rows
            let y_row = pos.iter().map(|q| q.y).min_by(|a, b| (a - axis[1]).abs().total_cmp(&(b - axis[1]).abs())).unwrap_or(axis[1]);
            let title = format!("t = {:.3} ms, {}", t * 1e3, w.sections.raytracing.variant_label());
            let name = format!("cross_section_{:.3}ms.png", ts * 1e3);
            plot_cross_section(
                &dir.join(&name),
                &CrossSection {
                    positions_m: &pos,
                    temperature_k: &temp,
                    liquid_fraction: &fl,
                    y_m: y_row,
                    spacing_m: solver.particle_spacing_m(),
                    t_min_k: model.solidus_k(),
                    t_max_k: temp.iter().copied().fold(model.liquidus_k() + 1.0, f64::max),
                    mesh_vertices: verts,
                    mesh_triangles: tris,
                    title: &title,
                },
            )
            .map_err(|e| AppError::Other(Box::new(e)))?;
        }
        Ok(())
    }

    /// State for a checkpoint.
    pub fn state(&self) -> HookState {
        HookState {
            weld: self.weld.as_ref().map(|w| w.state.clone()),
            evaporation: self.evaporation,
            ejected: self.ejected,
            cross_sections_done: self.cross_sections_done.clone(),
        }
    }

    /// Restores a checkpointed state.
    pub fn restore(&mut self, s: HookState) {
        if let (Some(w), Some(ws)) = (&mut self.weld, s.weld) {
            w.restore(ws);
        }
        self.evaporation = s.evaporation;
        self.ejected = s.ejected;
        self.cross_sections_done = s.cross_sections_done;
    }

    /// Whether `timeseries.csv` holds the weld rows (weld cases).
    pub fn owns_timeseries(&self) -> bool {
        self.weld.is_some()
    }

    /// Writes the weld outputs (timeseries.csv, depth_power.png) and returns
    /// the extra `summary.json` entries.
    pub fn write_outputs<K: Kernel>(&self, solver: &Solver<K>, dir: &Path, wall_time_s: f64) -> Result<Value, AppError> {
        let mut extra = serde_json::Map::new();
        if self.evaporation_on || self.evaporation_probe.is_some() {
            extra.insert("evaporation".into(), serde_json::to_value(self.evaporation).unwrap_or(Value::Null));
        }
        if self.ejection_on {
            extra.insert("ejected".into(), serde_json::to_value(self.ejected).unwrap_or(Value::Null));
        }
        if let Some(r) = &self.refiner {
            let t = r.totals();
            extra.insert(
                "refinement".into(),
                serde_json::json!({"splits": t.splits, "merges": t.merges, "refused_molten": t.refused_molten,
                    "refused_outside": t.refused_outside, "particles": t.particles, "max_conservation_residual": t.max_residual}),
            );
        }
        if let Some(w) = &self.weld {
            report::write_timeseries(&dir.join("timeseries.csv"), &w.state.rows)?;
            let label = w.sections.raytracing.variant_label();
            report::plot_depth_and_power(
                &dir.join("depth_power.png"),
                &w.state.rows,
                &format!("capillary depth and absorbed power ({label})"),
            )?;
            extra.insert(
                "weld".into(),
                report::summary(
                    &w.state,
                    solver,
                    w.sections.laser.top_z.0,
                    w.sections.coupling.quasi_steady_start.0,
                    &label,
                    wall_time_s,
                    self.ejected.energy_j,
                ),
            );
        }
        Ok(Value::Object(extra))
    }
}

/// Whether the clock `t_s` has reached the event time `event_s`, with the run
/// loop's tolerance: a step that lands on an event (or on the end time) by summed
/// Δt can fall short of it by round-off (observed: 2.9999999999999584e-3 s for a
/// 3 ms end time after 35 000 steps).
fn reached(t_s: f64, event_s: f64) -> bool {
    t_s >= event_s * (1.0 - 1e-12)
}

#[cfg(test)]
mod tests {
    use super::reached;

    #[test]
    fn an_event_at_the_end_time_is_reached_despite_round_off() {
        assert!(reached(2.9999999999999584e-3, 3.0e-3));
        assert!(reached(3.0e-3, 3.0e-3));
        assert!(!reached(2.99e-3, 3.0e-3));
    }
}
