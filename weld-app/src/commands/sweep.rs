//! `weld-app sweep CASE --scattering N,S:0.5,V:3.5:0 [--out DIR] [--branch-from RUN_DIR]`:
//! runs a weld case once per scattering variant (in sequence; each run uses both
//! cores), then writes `comparison.csv`, `comparison.md` and `depth_error_bars.png`
//! (mean ± std of the capillary depth per variant, the paper's Figs. 7 and 10).
//! With `--branch-from`, every variant restarts from the last checkpoint of an
//! earlier run of the case (e.g. N to 1 ms) instead of from t = 0, so the shared
//! spin-up is simulated once; only `[raytracing]` (and `--end-time`) differ.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use sph_core::kernel::{CubicSpline, KernelChoice, WendlandC2, WendlandC4};

use crate::case::load_case;
use crate::commands::run::{RunArgs, run_with};
use crate::error::AppError;
use crate::output::charts::plot_error_bars;
use crate::output::write_atomic;
use crate::weld::config::ScatteringVariant;

/// The paper's variants: N; S with n_diff 0.2, 0.5, 1; V with λ_v 1, 3.5, 10 /mm × g 0, 0.5.
pub const PAPER_VARIANTS: &str = "N,S:0.2,S:0.5,S:1,V:1:0,V:3.5:0,V:10:0,V:1:0.5,V:3.5:0.5,V:10:0.5";

/// Arguments of `weld-app sweep`.
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// A weld case file (with [laser], [raytracing], [coupling]).
    pub case: PathBuf,
    /// Comma-separated variants: N, S:n_diff, V:lambda_per_mm:g (default: the paper's ten).
    #[arg(long, default_value = PAPER_VARIANTS)]
    pub scattering: String,
    /// Output folder (one subfolder per variant; default results/<case>-sweep).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override the case's end time (e.g. "2 ms"), for shorter sweeps.
    #[arg(long)]
    pub end_time: Option<String>,
    /// Start every variant from the last checkpoint in this output folder of an
    /// earlier run of the same case (its `[raytracing]` may differ). Put the
    /// case's `quasi_steady_start` after the checkpoint's time, or the shared rows
    /// before it enter every variant's statistics.
    #[arg(long)]
    pub branch_from: Option<PathBuf>,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
}

/// Hard-links (or copies, where links fail) the trunk run's snapshot and
/// capillary files into a variant's folder, so that its `particles.pvd` and
/// `capillary.pvd`, which list the snapshots before the branch point too, open
/// completely in ParaView.
fn link_trunk_outputs(trunk: &std::path::Path, sub: &std::path::Path) -> Result<(), AppError> {
    std::fs::create_dir_all(sub).map_err(|e| AppError::io(sub, e))?;
    let entries = std::fs::read_dir(trunk).map_err(|e| AppError::io(trunk, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| AppError::io(trunk, e))?;
        let name = entry.file_name();
        let Some(n) = name.to_str() else { continue };
        if !(n.starts_with("particles_") || n.starts_with("capillary_")) {
            continue;
        }
        let to = sub.join(n);
        if to.exists() {
            continue;
        }
        if std::fs::hard_link(entry.path(), &to).is_err() {
            std::fs::copy(entry.path(), &to).map_err(|e| AppError::io(&to, e))?;
        }
    }
    Ok(())
}

fn folder_name(v: &str) -> String {
    v.chars().map(|c| if c.is_ascii_alphanumeric() || c == '.' { c } else { '_' }).collect()
}

/// One variant's line of `comparison.csv` (from its `summary.json`; NaN where
/// the run wrote no statistics).
struct SweepRow {
    variant: String,
    depth_mean_m: f64,
    depth_std_m: f64,
    depth_standard_error_m: f64,
    absorbed_mean_w: f64,
    absorbed_std_w: f64,
    depth_absorbed_correlation: f64,
    status: String,
}

/// Runs the sweep.
pub fn run(args: SweepArgs, out: &mut dyn Write) -> Result<(), AppError> {
    let variants = ScatteringVariant::parse_list(&args.scattering).map_err(|e| AppError::Usage(format!("--scattering: {e}")))?;
    let base = load_case(&args.case).map_err(|e| AppError::Other(Box::new(e)))?;
    if base.file.raytracing.is_none() {
        return Err(AppError::Usage(format!("{}: not a weld case (no [raytracing] section) — sweep needs one", args.case.display())));
    }
    let stem = args.case.file_stem().and_then(|s| s.to_str()).unwrap_or("case").to_string();
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("results").join(format!("{stem}-sweep")));
    let end = match &args.end_time {
        Some(s) => Some(crate::case::Duration::parse(s).map_err(|e| AppError::Usage(format!("--end-time: {e}")))?),
        None => None,
    };
    // (The folder appears with the first variant's run, which validates the case
    // before it writes anything: a refused sweep leaves nothing on disk.)
    let mut rows = Vec::new();
    for (label, v) in &variants {
        let mut case = base.clone();
        if let Some(rt) = case.file.raytracing.as_mut() {
            v.apply(rt);
        }
        if let Some(e) = end {
            case.file.simulation.end_time = e;
        }
        let sub = dir.join(folder_name(label));
        writeln!(out, "== variant {label} -> {}", sub.display()).map_err(|e| AppError::io("<stdout>", e))?;
        if let Some(trunk) = &args.branch_from {
            link_trunk_outputs(trunk, &sub)?;
        }
        let run_args = RunArgs {
            case: args.case.clone(),
            out: Some(sub.clone()),
            restart: args.branch_from.clone(),
            quiet: args.quiet,
            stop_after_steps: None,
        };
        let result = match case.kernel {
            KernelChoice::CubicSpline => run_with(&case, CubicSpline, &run_args, out),
            KernelChoice::WendlandC2 => run_with(&case, WendlandC2, &run_args, out),
            KernelChoice::WendlandC4 => run_with(&case, WendlandC4, &run_args, out),
        };
        let summary_path = sub.join("summary.json");
        let summary: serde_json::Value = std::fs::read(&summary_path)
            .ok()
            .and_then(|b| serde_json::from_slice(&b).ok())
            .ok_or_else(|| AppError::Usage(format!("{}: no summary written ({:?})", summary_path.display(), result.as_ref().err())))?;
        let w = &summary["weld"];
        let f = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
        rows.push(SweepRow {
            variant: label.clone(),
            depth_mean_m: f(&w["capillary_depth_m"]["mean"]),
            depth_std_m: f(&w["capillary_depth_m"]["std"]),
            depth_standard_error_m: f(&w["capillary_depth_m"]["standard_error"]),
            absorbed_mean_w: f(&w["absorbed_power_w"]["mean"]),
            absorbed_std_w: f(&w["absorbed_power_w"]["std"]),
            depth_absorbed_correlation: f(&w["depth_absorbed_correlation"]),
            status: summary["status"].as_str().unwrap_or("?").to_string(),
        });
    }
    std::fs::create_dir_all(&dir).map_err(|e| AppError::io(&dir, e))?;
    let csv_path = dir.join("comparison.csv");
    write_atomic(&csv_path, |w| {
        writeln!(
            w,
            "variant,depth_mean_m,depth_std_m,depth_standard_error_m,absorbed_mean_w,absorbed_std_w,depth_absorbed_correlation,status"
        )?;
        for r in &rows {
            writeln!(
                w,
                "{},{:e},{:e},{:e},{:e},{:e},{:e},{}",
                r.variant,
                r.depth_mean_m,
                r.depth_std_m,
                r.depth_standard_error_m,
                r.absorbed_mean_w,
                r.absorbed_std_w,
                r.depth_absorbed_correlation,
                r.status
            )?;
        }
        Ok(())
    })
    .map_err(|e| AppError::io(&csv_path, e))?;
    let mut md = String::from(
        "| variant | depth mean (mm) | depth std (mm) | depth SE of the mean (mm) | absorbed mean (W) | absorbed std (W) | corr(depth, P_abs) | status |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in &rows {
        md += &format!(
            "| {} | {:.4} | {:.4} | {:.4} | {:.1} | {:.1} | {:.2} | {} |\n",
            r.variant,
            r.depth_mean_m * 1e3,
            r.depth_std_m * 1e3,
            r.depth_standard_error_m * 1e3,
            r.absorbed_mean_w,
            r.absorbed_std_w,
            r.depth_absorbed_correlation,
            r.status
        );
    }
    let md_path = dir.join("comparison.md");
    write_atomic(&md_path, |w| w.write_all(md.as_bytes())).map_err(|e| AppError::io(&md_path, e))?;
    let labels: Vec<String> = rows.iter().map(|r| r.variant.clone()).collect();
    let finite_or_zero = |v: f64| if v.is_finite() { v } else { 0.0 };
    let means: Vec<f64> = rows.iter().map(|r| finite_or_zero(r.depth_mean_m)).collect();
    let stds: Vec<f64> = rows.iter().map(|r| finite_or_zero(r.depth_std_m)).collect();
    plot_error_bars(
        &dir.join("depth_error_bars.png"),
        &format!("{stem}: capillary depth (quasi-steady)"),
        "capillary depth (mm)",
        &labels,
        &means,
        &stds,
        1e3,
    )
    .map_err(|e| AppError::Other(Box::new(e)))?;
    write!(out, "{md}").map_err(|e| AppError::io("<stdout>", e))?;
    writeln!(out, "comparison written to {}", dir.display()).map_err(|e| AppError::io("<stdout>", e))?;
    Ok(())
}
