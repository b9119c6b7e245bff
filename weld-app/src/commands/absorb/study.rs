//! `weld-app absorb --study section41`: the paper's Section 4.1 comparison on
//! a synthetic capillary. Aluminium and Ti-6Al-4V (liquid optical constants)
//! × N (specular), S (n_diff = 1) and V (λ_v = 3.5 mm⁻¹, g = 0); 1 kW
//! Gaussian, 0.1 mm focal diameter, focused on the top; the beam axis sits half
//! a focal diameter behind the capillary front at the mouth
//! (x = r_mouth − d/2), as in the paper. Geometry, rays and seed come from the
//! other settings (defaults: paraboloid 1 mm deep, 0.15 mm mouth, 100 000 rays).
//! Writes `section41.md` (table), `section41.json`, and per case a PNG
//! cross-section and a VTP mesh into the output folder.
//!
//! `weld-app absorb --study scattering [--scattering LIST]`: the scattering
//! variants (default the paper's ten) on the capillary, material and beam as
//! set — typically the `absorb.toml` a weld writes beside its capillary meshes
//! ([`crate::weld::capillary_export`]), so that N / S / V are compared on a
//! capillary the weld produced. Writes `scattering.md`, `scattering.json` and
//! per variant a PNG and a VTP.

use std::path::Path;

use serde::Serialize;

use super::{AbsorbSettings, ReflectionArg, run_absorb, write_outputs};
use crate::error::AppError;
use crate::weld::config::ScatteringVariant;

/// One line of the Section 4.1 table.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct StudyRow {
    /// Material.
    pub material: String,
    /// N, S or V.
    pub variant: String,
    /// Absorbed on the walls (W).
    pub power_absorbed_w: f64,
    /// Absorbed in the vapour (W).
    pub power_vapour_w: f64,
    /// P_abs / P_in.
    pub absorptance: f64,
    /// Share of P_abs in the lowest 10 % of the depth.
    pub tip_share: f64,
    /// Mean wall hits per ray.
    pub mean_reflections: f64,
    /// Energy balance residual.
    pub balance_residual: f64,
}

/// The settings of one case of the study.
pub fn case_settings(base: &AbsorbSettings, material: &str, variant: &str) -> AbsorbSettings {
    let mut s = base.clone();
    s.mesh = None;
    s.material = material.into();
    s.power_w = 1000.0;
    s.diameter_mm = 0.1;
    s.beam_x_mm = 0.5 * s.mouth_diameter_mm - 0.5 * s.diameter_mm;
    s.absorptance = None;
    s.reflection = ReflectionArg::Specular;
    s.n_diff = None;
    s.lambda_per_mm = 0.0;
    match variant {
        "S" => {
            s.reflection = ReflectionArg::Mixed;
            s.n_diff = Some(1.0);
        }
        "V" => {
            s.lambda_per_mm = 3.5;
            s.g = 0.0;
            s.albedo = 1.0;
            s.phase_file = None;
        }
        _ => {}
    }
    s
}

/// Runs the six cases, writes the files into `dir`, returns the table rows.
pub fn section41(dir: &Path, base: &AbsorbSettings) -> Result<Vec<StudyRow>, AppError> {
    let mut rows = Vec::new();
    for (material, tag) in [("Al", "al"), ("Ti6Al4V", "ti")] {
        for variant in ["N", "S", "V"] {
            let mut s = case_settings(base, material, variant);
            s.json = None;
            s.vtp = Some(dir.join(format!("{tag}_{variant}.vtp")));
            s.png = Some(dir.join(format!("{tag}_{variant}.png")));
            let o = run_absorb(&s)?;
            // Only once a variant has run (its settings are valid): a refused study
            // leaves no folder behind.
            std::fs::create_dir_all(dir).map_err(|e| AppError::io(dir, e))?;
            let title = format!("{material} {variant}: P_abs = {:.1} %", 100.0 * o.report.absorptance);
            write_outputs(&o, &s, &title)?;
            rows.push(StudyRow {
                material: material.into(),
                variant: variant.into(),
                power_absorbed_w: o.report.power_absorbed_w,
                power_vapour_w: o.report.power_vapour_w,
                absorptance: o.report.absorptance,
                tip_share: o.report.tip_share,
                mean_reflections: o.report.mean_reflections,
                balance_residual: o.report.balance_residual,
            });
        }
    }
    let md = table(&rows);
    let p = dir.join("section41.md");
    crate::output::write_atomic(&p, |w| w.write_all(md.as_bytes())).map_err(|e| AppError::io(&p, e))?;
    let json = serde_json::to_string_pretty(&rows).map_err(|e| AppError::Other(Box::new(e)))? + "\n";
    let p = dir.join("section41.json");
    crate::output::write_atomic(&p, |w| w.write_all(json.as_bytes())).map_err(|e| AppError::io(&p, e))?;
    Ok(rows)
}

/// The table as Markdown.
pub fn table(rows: &[StudyRow]) -> String {
    let mut s = String::from(
        "| material | variant | P_abs / W | A = P_abs/P | tip share (lowest 10 %) | mean reflections | P_vapour / W |\n|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {:.1} | {:.3} | {:.1} % | {:.2} | {:.1} |\n",
            r.material,
            r.variant,
            r.power_absorbed_w,
            r.absorptance,
            100.0 * r.tip_share,
            r.mean_reflections,
            r.power_vapour_w
        );
    }
    s
}

/// One line of the `--study scattering` table.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ScatteringRow {
    /// The variant as written (`N`, `S:0.5`, `V:3.5:0`).
    pub variant: String,
    /// Absorbed on the walls (W).
    pub power_absorbed_w: f64,
    /// Absorbed in the vapour (W).
    pub power_vapour_w: f64,
    /// Escaped (W).
    pub power_escaped_w: f64,
    /// P_abs / P_in.
    pub absorptance: f64,
    /// Share of P_abs in the lowest 10 % of the depth.
    pub tip_share: f64,
    /// Mean wall hits per ray.
    pub mean_reflections: f64,
    /// Energy balance residual.
    pub balance_residual: f64,
}

/// The settings of one scattering variant: `base` with its reflection and
/// volume scattering replaced as the weld's `ScatteringVariant` does (N:
/// specular, no volume; S: mixed with n_diff; V: specular walls + HG volume).
pub fn variant_settings(base: &AbsorbSettings, variant: &ScatteringVariant) -> AbsorbSettings {
    let mut s = base.clone();
    s.n_diff = None;
    s.lambda_per_mm = 0.0;
    s.reflection = ReflectionArg::Specular;
    match *variant {
        ScatteringVariant::None => {}
        ScatteringVariant::Surface { n_diff } => {
            s.reflection = ReflectionArg::Mixed;
            s.n_diff = Some(n_diff);
        }
        ScatteringVariant::Volume { lambda_per_mm, g } => {
            s.lambda_per_mm = lambda_per_mm;
            s.g = g;
            s.phase_file = None;
        }
    }
    s
}

/// Runs the variants in `list` (comma-separated, as `weld-app sweep
/// --scattering`) on the capillary of `base`, writes `scattering.md`,
/// `scattering.json` and per variant a PNG cross-section and a VTP mesh into
/// `dir`, and returns the rows.
pub fn scattering(dir: &Path, base: &AbsorbSettings, list: &str) -> Result<Vec<ScatteringRow>, AppError> {
    let variants = ScatteringVariant::parse_list(list).map_err(|e| AppError::Usage(format!("--scattering: {e}")))?;
    let mut rows = Vec::new();
    for (name, v) in &variants {
        let mut s = variant_settings(base, v);
        let tag: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '.' { c } else { '_' }).collect();
        s.json = None;
        s.vtp = Some(dir.join(format!("{tag}.vtp")));
        s.png = Some(dir.join(format!("{tag}.png")));
        s.ray_paths_vtp = None;
        let o = run_absorb(&s)?;
        // Only once a variant has run (its settings are valid): a refused study
        // leaves no folder behind.
        std::fs::create_dir_all(dir).map_err(|e| AppError::io(dir, e))?;
        let title = format!("{} {name}: P_abs = {:.1} %", o.report.material, 100.0 * o.report.absorptance);
        write_outputs(&o, &s, &title)?;
        let r = &o.report;
        rows.push(ScatteringRow {
            variant: name.clone(),
            power_absorbed_w: r.power_absorbed_w,
            power_vapour_w: r.power_vapour_w,
            power_escaped_w: r.power_escaped_w,
            absorptance: r.absorptance,
            tip_share: r.tip_share,
            mean_reflections: r.mean_reflections,
            balance_residual: r.balance_residual,
        });
    }
    let md = scattering_table(&rows);
    let p = dir.join("scattering.md");
    crate::output::write_atomic(&p, |w| w.write_all(md.as_bytes())).map_err(|e| AppError::io(&p, e))?;
    let json = serde_json::to_string_pretty(&rows).map_err(|e| AppError::Other(Box::new(e)))? + "\n";
    let p = dir.join("scattering.json");
    crate::output::write_atomic(&p, |w| w.write_all(json.as_bytes())).map_err(|e| AppError::io(&p, e))?;
    Ok(rows)
}

/// The `--study scattering` table as Markdown.
pub fn scattering_table(rows: &[ScatteringRow]) -> String {
    let mut s = String::from(
        "| variant | P_abs / W | A = P_abs/P | P_vapour / W | escaped / W | tip share (lowest 10 %) | mean reflections |\n|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {:.1} | {:.3} | {:.1} | {:.1} | {:.1} % | {:.2} |\n",
            r.variant,
            r.power_absorbed_w,
            r.absorptance,
            r.power_vapour_w,
            r.power_escaped_w,
            100.0 * r.tip_share,
            r.mean_reflections
        );
    }
    s
}
