//! Weld outputs: `timeseries.csv` (one row per ray-tracing call), the weld part
//! of `summary.json` (statistics after the quasi-steady start, melt-pool size,
//! energy ledger, wall time per stage), and the PNG of capillary depth and
//! absorbed power against time (the paper's Fig. 5).

use std::path::Path;

use serde_json::{Value, json};
use sph_core::kernel::Kernel;
use sph_core::solver::Solver;

use super::driver::{WeldRow, WeldState};
use crate::error::AppError;
use crate::output::charts::{Series, plot_two_axes};
use crate::output::write_atomic;

/// Mean and (population) standard deviation; (NaN, NaN) for no values.
///
/// ```
/// let (m, s) = weld_app::weld::report::mean_std(&[1.0, 3.0]);
/// assert_eq!((m, s), (2.0, 1.0));
/// ```
pub fn mean_std(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n;
    (m, var.sqrt())
}

/// Standard error of the mean of a correlated series and its integrated
/// autocorrelation time τ in samples: τ = 1 + 2 Σ_k ρ_k, summed from lag 1 up to
/// the first lag with ρ_k ≤ 0 (or n/4), ρ_k = ⟨(x_i − m)(x_{i+k} − m)⟩/σ² with
/// the population variance σ²; SE = σ √(τ/n). Consecutive ray-tracing calls are
/// correlated (the capillary moves on a time scale of several calls), so SE is
/// larger than σ/√n; compare variants by their means ± SE, not ± σ.
/// (NaN, NaN) for fewer than 2 values; (0, 1) for a constant series.
///
/// ```
/// use weld_app::weld::report::standard_error;
/// // Uncorrelated (alternating): τ = 1, SE = σ/√n.
/// assert_eq!(standard_error(&[1.0, -1.0, 1.0, -1.0]), (0.5, 1.0));
/// // A slow drift: τ > 1, SE > σ/√n.
/// let drift: Vec<f64> = (0..40).map(|k| (k as f64 * 0.1).sin()).collect();
/// let (se, tau) = standard_error(&drift);
/// assert!(tau > 5.0 && se > 0.7 / (40f64).sqrt());
/// ```
pub fn standard_error(v: &[f64]) -> (f64, f64) {
    let n = v.len();
    if n < 2 {
        return (f64::NAN, f64::NAN);
    }
    let (m, sd) = mean_std(v);
    let var = sd * sd;
    if var == 0.0 {
        return (0.0, 1.0);
    }
    let mut tau = 1.0;
    for k in 1..=(n / 4).max(1) {
        let c = (0..n - k).map(|i| (v[i] - m) * (v[i + k] - m)).sum::<f64>() / ((n - k) as f64 * var);
        if c <= 0.0 {
            break;
        }
        tau += 2.0 * c;
    }
    ((var * tau / n as f64).sqrt(), tau)
}

/// Pearson correlation of two equally long series (NaN if undefined).
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let (ma, sa) = mean_std(a);
    let (mb, sb) = mean_std(b);
    if a.len() != b.len() || a.len() < 2 || sa == 0.0 || sb == 0.0 {
        return f64::NAN;
    }
    a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum::<f64>() / (a.len() as f64 * sa * sb)
}

/// Melt-pool size from the particles with liquid fraction ≥ 0.5: length (x),
/// width (y), and depth below `top_z_m`, each including one particle spacing
/// (a particle stands for a cube of side dx). Zero when nothing is molten.
pub fn melt_pool_size_m<K: Kernel>(solver: &Solver<K>, top_z_m: f64) -> [f64; 3] {
    let p = solver.particles();
    let dx = solver.particle_spacing_m();
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    let mut any = false;
    for i in 0..p.len() {
        if p.is_wall(i) || p.liquid_fraction[i] < 0.5 {
            continue;
        }
        any = true;
        for k in 0..3 {
            lo[k] = lo[k].min(p.position[i][k]);
            hi[k] = hi[k].max(p.position[i][k]);
        }
    }
    if !any {
        return [0.0; 3];
    }
    [hi[0] - lo[0] + dx, hi[1] - lo[1] + dx, (top_z_m - (lo[2] - 0.5 * dx)).max(0.0)]
}

/// Writes `timeseries.csv` with one row per ray-tracing call.
pub fn write_timeseries(path: &Path, rows: &[WeldRow]) -> Result<(), AppError> {
    write_atomic(path, |w| {
        writeln!(w, "{}", WeldRow::HEADER)?;
        for r in rows {
            writeln!(w, "{}", r.csv())?;
        }
        Ok(())
    })
    .map_err(|e| AppError::io(path, e))
}

/// The weld part of `summary.json`.
pub fn summary<K: Kernel>(
    state: &WeldState,
    solver: &Solver<K>,
    top_z_m: f64,
    quasi_steady_start_s: f64,
    variant: &str,
    wall_time_s: f64,
    ejected_energy_j: f64,
) -> Value {
    let steady: Vec<&WeldRow> = state.rows.iter().filter(|r| r.time_s >= quasi_steady_start_s).collect();
    let depth: Vec<f64> = steady.iter().map(|r| r.capillary_depth_m).collect();
    let absorbed: Vec<f64> = steady.iter().map(|r| r.absorbed_power_w).collect();
    let (dm, ds) = mean_std(&depth);
    let (am, asd) = mean_std(&absorbed);
    let (dse, dtau) = standard_error(&depth);
    let (ase, atau) = standard_error(&absorbed);
    let [len, wid, dep] = melt_pool_size_m(solver, top_z_m);
    let d = solver.diagnostics();
    let l = &state.ledger;
    let internal_gain = d.enthalpy_j + d.kinetic_energy_j - l.initial_energy_j;
    let other_sources_j = solver.heat_input_j() - l.deposited_j;
    let t = &state.times;
    let stage_total = t.detect_s + t.mesh_s + t.trace_s + t.deposit_s;
    let nan_to_null = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    json!({
        "scattering_variant": variant,
        "ray_tracing_calls": state.calls,
        "quasi_steady_start_s": quasi_steady_start_s,
        "quasi_steady_samples": steady.len(),
        "capillary_depth_m": {
            "mean": nan_to_null(dm),
            "std": nan_to_null(ds),
            "standard_error": nan_to_null(dse),
            "autocorrelation_samples": nan_to_null(dtau),
        },
        "absorbed_power_w": {
            "mean": nan_to_null(am),
            "std": nan_to_null(asd),
            "standard_error": nan_to_null(ase),
            "autocorrelation_samples": nan_to_null(atau),
        },
        "depth_absorbed_correlation": nan_to_null(correlation(&depth, &absorbed)),
        "melt_pool_m": {"length": len, "width": wid, "depth": dep},
        "energy_ledger_j": {
            "laser_in": l.laser_in_j,
            "absorbed_walls": l.absorbed_j,
            "absorbed_vapour": l.vapour_j,
            "escaped": l.escaped_j,
            "truncated": l.truncated_j,
            "optics_residual": l.laser_in_j - l.absorbed_j - l.vapour_j - l.escaped_j - l.truncated_j,
            "deposited_into_sph": l.deposited_j,
            "other_heat_sources_and_losses": other_sources_j,
            "internal_energy_gain": internal_gain,
            "ejected": ejected_energy_j,
            "metal_residual": l.deposited_j + other_sources_j - ejected_energy_j - internal_gain,
            "note": "laser_in = absorbed_walls + absorbed_vapour + escaped + truncated (optics_residual); deposited + other sources/losses (evaporation, surface losses) - ejected (spatter removed at the domain boundary) = gain of Σ m h + ½ m v² (metal_residual; evaporated particles' energy and fixed-temperature boundaries appear here)"
        },
        "wall_time_s": {
            "total": wall_time_s,
            "surface_detection": t.detect_s,
            "meshing": t.mesh_s,
            "ray_tracing": t.trace_s,
            "heat_deposition": t.deposit_s,
            "sph": (wall_time_s - stage_total).max(0.0),
            "ray_tracing_and_meshing_share": if wall_time_s > 0.0 { (t.detect_s + t.mesh_s + t.trace_s) / wall_time_s } else { 0.0 },
        },
    })
}

/// Writes `depth_power.png` (capillary depth and absorbed power against time).
pub fn plot_depth_and_power(path: &Path, rows: &[WeldRow], title: &str) -> Result<(), AppError> {
    if rows.len() < 2 {
        return Ok(());
    }
    let t: Vec<f64> = rows.iter().map(|r| r.time_s).collect();
    let d: Vec<f64> = rows.iter().map(|r| r.capillary_depth_m).collect();
    let p: Vec<f64> = rows.iter().map(|r| r.absorbed_power_w).collect();
    plot_two_axes(
        path,
        title,
        &t,
        Series { label: "capillary depth (mm)", values: &d, scale: 1e3 },
        Series { label: "absorbed power (W)", values: &p, scale: 1.0 },
    )
    .map_err(|e| AppError::Other(Box::new(e)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn correlation_of_linear_series_is_one() {
        let a = [1.0, 2.0, 3.0, 5.0];
        let b: Vec<f64> = a.iter().map(|x| 3.0 * x - 1.0).collect();
        assert!((correlation(&a, &b) - 1.0).abs() < 1e-12);
        let c: Vec<f64> = a.iter().map(|x| -x).collect();
        assert!((correlation(&a, &c) + 1.0).abs() < 1e-12);
        assert!(correlation(&a, &[1.0; 4]).is_nan());
    }
}
