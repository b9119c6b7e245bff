//! Export of the capillary meshes a weld produces, so that the fixed-capillary
//! study (`weld-app absorb`, paper Section 4.1) can run on a capillary the weld
//! itself made — the closest we have to the paper's capillary reconstructed from
//! X-ray images.
//!
//! With `[coupling] write_meshes = true` (the default) every ray-tracing call k
//! writes, next to `capillary_k.vtp` (ParaView, with the absorbed irradiance):
//!
//! * `capillary_k.ply` — the same mesh as binary little-endian PLY, vertices in
//!   m, normals out of the metal (what `weld-app absorb --mesh` and other tools
//!   read);
//! * a row of `capillaries.csv`: `call, time_s, mesh, beam_x_m, beam_y_m,
//!   triangles, liquid_triangles, absorbed_power_w, liquid_absorbed_power_w`
//!   (the beam axis at the call and the power the weld's trace absorbed on
//!   that mesh, in all and on its liquid triangles);
//! * `absorb.toml` (rewritten at every call) — a `weld-app absorb --case` study
//!   file for the latest call: the case's material, beam (power, profile,
//!   diameter, caustic, polarisation, position at the call), rays, the call's
//!   seed, reflection and scattering, termination, workpiece top. Its `mesh`
//!   is relative to the study file. Run any other call with
//!   `--mesh capillary_j.ply --beam-x-mm X --beam-y-mm Y` from `capillaries.csv`,
//!   and the scattering variants with `--study scattering`.
//!
//! The weld gives every triangle the liquid or the solid optical constants from
//! its particles' liquid fraction; the PLY carries that as the face property
//! `liquid` (uchar 1/0) and the study file sets `state = "mesh"`, which reads it,
//! so the study retraces the call exactly as the weld did (same mesh, states,
//! beam, rays and seed; tested to 1e-9 of the weld's absorbed power).
//! `liquid_triangles` and `liquid_absorbed_power_w` in the index say how mixed a
//! call was (quick aluminium weld at 0.3 ms: 154 of 479 triangles liquid —
//! the capillary — holding most of the absorbed power; an all-solid retrace of
//! that mesh gives 65.9 W against the weld's 115.7 W, so the states matter).

use std::path::Path;

use materials::MaterialSpec;

use super::config::{DiameterChoice, PolarisationChoice, ProfileChoice, RayTracingSection, ReflectionChoice};
use super::driver::WeldSections;
use crate::commands::absorb::{AbsorbSettings, DiameterArg, PolarizationArg, ProfileArg, ReflectionArg, StateArg};
use crate::error::AppError;
use crate::output::write_atomic;

/// One exported capillary (a row of `capillaries.csv`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExportedCapillary {
    /// Ray-tracing call number.
    pub call: u64,
    /// Simulated time of the call in s.
    pub time_s: f64,
    /// PLY file name (in the output folder).
    pub mesh: String,
    /// Beam axis (x, y) on the workpiece top at the call, m.
    pub beam_xy_m: [f64; 2],
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Of which traced with the liquid optical constants.
    pub liquid_triangles: usize,
    /// Power the weld's trace absorbed on the walls, W.
    pub absorbed_power_w: f64,
    /// Of which on the liquid triangles, W.
    #[serde(default)]
    pub liquid_absorbed_power_w: f64,
    /// Holes closed after ball pivoting (`[coupling] fill_holes_max_edges`).
    #[serde(default)]
    pub holes_filled: usize,
    /// Triangles those fills added (included in `triangles`).
    #[serde(default)]
    pub fill_triangles: usize,
}

/// The material as `weld-app absorb --material` takes it: a registered name, or
/// the material file's absolute path (case-file paths are relative to the case).
pub fn absorb_material(spec: &MaterialSpec, case_dir: &Path) -> String {
    match spec {
        MaterialSpec::Name(n) => n.clone(),
        MaterialSpec::File { file } => {
            let p = if file.is_absolute() { file.clone() } else { case_dir.join(file) };
            std::path::absolute(&p).unwrap_or(p).display().to_string()
        }
    }
}

/// The `weld-app absorb` settings that retrace `capillary` as the weld did
/// (lengths converted to the study file's mm).
pub fn absorb_settings(sections: &WeldSections, material: &str, seed: u64, capillary: &ExportedCapillary) -> AbsorbSettings {
    let l = &sections.laser;
    let rt: &RayTracingSection = &sections.raytracing;
    let mm = |m: f64| m * 1e3;
    let mut s = AbsorbSettings {
        mesh: Some(capillary.mesh.clone().into()),
        repair_orientation: true,
        material: material.to_string(),
        state: StateArg::Mesh,
        wavelength_nm: l.wavelength_nm,
        power_w: l.power_w,
        profile: match l.profile {
            ProfileChoice::Gaussian => ProfileArg::Gaussian,
            ProfileChoice::TopHat => ProfileArg::TopHat,
        },
        diameter_mm: mm(l.focal_diameter.0),
        diameter_definition: match l.diameter_definition {
            DiameterChoice::OneOverESquared => DiameterArg::E2,
            DiameterChoice::D86 => DiameterArg::D86,
        },
        beam_x_mm: mm(capillary.beam_xy_m[0]),
        beam_y_mm: mm(capillary.beam_xy_m[1]),
        focal_height_mm: mm(l.focal_height.0),
        top_z_mm: mm(l.top_z.0),
        m2: l.m2,
        rayleigh_mm: l.rayleigh_length.map(|z| mm(z.0)),
        rays: rt.rays,
        seed,
        reflection: match rt.reflection {
            ReflectionChoice::Specular => ReflectionArg::Specular,
            ReflectionChoice::Uniform => ReflectionArg::Uniform,
            ReflectionChoice::Lambertian => ReflectionArg::Lambertian,
            ReflectionChoice::Mixed => ReflectionArg::Mixed,
        },
        n_diff: (rt.reflection == ReflectionChoice::Mixed).then_some(rt.n_diff),
        lambda_per_mm: rt.lambda_per_mm,
        g: rt.g,
        albedo: rt.albedo,
        max_reflections: rt.max_reflections,
        min_power_fraction: rt.min_power_fraction,
        ..AbsorbSettings::default()
    };
    match l.polarisation {
        PolarisationChoice::Unpolarised => s.polarization = PolarizationArg::Unpolarized,
        PolarisationChoice::Circular => s.polarization = PolarizationArg::Circular,
        PolarisationChoice::Linear { linear_deg } => {
            s.polarization = PolarizationArg::Linear;
            s.polarization_angle_deg = linear_deg;
        }
    }
    s
}

/// Writes `capillaries.csv` (all rows) and `absorb.toml` (the last row) into `dir`, atomically.
pub fn write_index(
    dir: &Path,
    rows: &[ExportedCapillary],
    sections: &WeldSections,
    material: &str,
    seeds: impl Fn(u64) -> u64,
) -> Result<(), AppError> {
    let csv = dir.join("capillaries.csv");
    write_atomic(&csv, |w| {
        writeln!(w, "call,time_s,mesh,beam_x_m,beam_y_m,triangles,liquid_triangles,absorbed_power_w,liquid_absorbed_power_w,holes_filled,fill_triangles")?;
        for r in rows {
            writeln!(
                w,
                "{},{:e},{},{:e},{:e},{},{},{:e},{:e},{},{}",
                r.call,
                r.time_s,
                r.mesh,
                r.beam_xy_m[0],
                r.beam_xy_m[1],
                r.triangles,
                r.liquid_triangles,
                r.absorbed_power_w,
                r.liquid_absorbed_power_w,
                r.holes_filled,
                r.fill_triangles
            )?;
        }
        Ok(())
    })
    .map_err(|e| AppError::io(&csv, e))?;
    let Some(last) = rows.last() else { return Ok(()) };
    let s = absorb_settings(sections, material, seeds(last.call), last);
    let body = toml::to_string(&s).map_err(|e| AppError::Other(Box::new(e)))?;
    let text = format!(
        "# weld-app absorb study file for ray-tracing call {} (t = {:e} s) of this weld: `weld-app absorb --case {}`.\n\
         # Written by weld-app run; mesh is relative to this file. Other calls: --mesh capillary_K.ply\n\
         # --beam-x-mm/--beam-y-mm from capillaries.csv. The weld traced {} of {} triangles as liquid\n\
         # ({:.4} of {:.4} W absorbed there); state = \"mesh\" reads them from the PLY's `liquid` face\n\
         # property, state = \"liquid\" / \"solid\" forces one state on the whole mesh.\n{body}",
        last.call,
        last.time_s,
        dir.join("absorb.toml").display(),
        last.liquid_triangles,
        last.triangles,
        last.liquid_absorbed_power_w,
        last.absorbed_power_w
    );
    let p = dir.join("absorb.toml");
    write_atomic(&p, |w| w.write_all(text.as_bytes())).map_err(|e| AppError::io(&p, e))
}
