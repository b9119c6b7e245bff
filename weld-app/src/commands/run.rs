//! `weld-app run CASE.toml [--out DIR] [--restart DIR]`: runs an SPH case with a
//! progress bar and writes `.vtu` snapshots + `particles.pvd`, `timeseries.csv`,
//! `summary.json` and checkpoints (`checkpoint.bin` + `checkpoint.json`) into DIR.
//! Ctrl-C stops cleanly after the current step with a final snapshot and
//! checkpoint; `--restart DIR` continues from DIR's checkpoint and reproduces the
//! uninterrupted run bit for bit.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use clap::Args;
use serde::{Deserialize, Serialize};
use serde_json::json;
use sph_core::checkpoint::{read_checkpoint, write_checkpoint};
use sph_core::kernel::{CubicSpline, Kernel, KernelChoice, WendlandC2, WendlandC4};
use sph_core::{ParticleFlags, Solver, TimeStepLimit};

use crate::case::{Case, ProbeQuantity, load_case};
use crate::error::AppError;
use crate::output::vtk::{Field, PvdSeries, write_vtu_points};
use crate::output::write_atomic;

/// Arguments of `weld-app run`.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// The case file (TOML; see cases/README.md).
    pub case: PathBuf,
    /// Output folder (default: `results/<case name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Resume from the checkpoint in this output folder (writes there too unless --out is given).
    #[arg(long)]
    pub restart: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Stop (as if interrupted) after this many steps of this invocation (testing).
    #[arg(long, hide = true)]
    pub stop_after_steps: Option<u64>,
}

/// Output schedule and series state saved beside `checkpoint.bin`.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct RunState {
    next_snapshot_s: f64,
    next_row_s: f64,
    next_checkpoint_s: f64,
    snapshots: Vec<(f64, String)>,
    rows: Vec<String>,
    limit_counts: BTreeMap<String, u64>,
    wall_time_s: f64,
    initial_mass_kg: f64,
    /// Free-surface and weld state (weld cases).
    #[serde(default)]
    hooks: crate::weld::hooks::HookState,
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Runs `weld-app run`.
pub fn run(args: RunArgs, out: &mut dyn Write) -> Result<(), AppError> {
    let case = load_case(&args.case).map_err(|e| AppError::Other(Box::new(e)))?;
    match case.kernel {
        KernelChoice::CubicSpline => run_with(&case, CubicSpline, &args, out),
        KernelChoice::WendlandC2 => run_with(&case, WendlandC2, &args, out),
        KernelChoice::WendlandC4 => run_with(&case, WendlandC4, &args, out),
    }
}

fn other(e: impl std::error::Error + Send + Sync + 'static) -> AppError {
    AppError::Other(Box::new(e))
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), AppError> {
    write_atomic(path, |w| w.write_all(bytes)).map_err(|e| AppError::io(path, e))
}

fn header(case: &Case) -> String {
    let mut h = String::from(
        "time_s,step,dt_s,dt_limit,kinetic_energy_j,max_temperature_k,mass_kg,enthalpy_j,melt_volume_m3,heat_input_j,particles",
    );
    for p in case.probes() {
        let unit = match p.quantity {
            ProbeQuantity::Temperature => "temperature_k",
            ProbeQuantity::Pressure => "pressure_pa",
            ProbeQuantity::Speed => "speed_m_s",
            ProbeQuantity::LiquidFraction => "liquid_fraction",
        };
        h.push_str(&format!(",{}_{unit}", p.name));
    }
    h
}

fn row<K: Kernel>(case: &Case, s: &Solver<K>, dt: f64, limit: &str) -> String {
    let d = s.diagnostics();
    let mut r = format!(
        "{:e},{},{:e},{},{:e},{:e},{:e},{:e},{:e},{:e},{}",
        d.time_s,
        s.step_count(),
        dt,
        limit,
        d.kinetic_energy_j,
        d.max_temperature_k,
        d.mass_kg,
        d.enthalpy_j,
        d.melt_volume_m3,
        d.heat_input_j,
        d.particles
    );
    let p = s.particles();
    for probe in case.probes() {
        let nearest = (0..p.len()).filter(|&i| !p.is_wall(i)).min_by(|&a, &b| {
            (p.position[a] - probe.position_m).norm_squared().total_cmp(&(p.position[b] - probe.position_m).norm_squared())
        });
        let v = nearest.map_or(f64::NAN, |i| match probe.quantity {
            ProbeQuantity::Temperature => p.temperature[i],
            ProbeQuantity::Pressure => p.pressure[i],
            ProbeQuantity::Speed => p.velocity[i].norm(),
            ProbeQuantity::LiquidFraction => p.liquid_fraction[i],
        });
        r.push_str(&format!(",{v:e}"));
    }
    r
}

fn snapshot<K: Kernel>(dir: &Path, s: &Solver<K>, state: &mut RunState) -> Result<(), AppError> {
    let p = s.particles();
    let name = format!("particles_{:05}.vtu", state.snapshots.len());
    let vel: Vec<[f64; 3]> = p.velocity.iter().map(|v| [v.x, v.y, v.z]).collect();
    let ids: Vec<i64> = p.id.iter().map(|&i| i as i64).collect();
    let phase: Vec<i64> = p.phase.iter().map(|&ph| ph as i64).collect();
    let wall: Vec<u8> = p.flags.iter().map(|f| u8::from(f.has(ParticleFlags::WALL))).collect();
    let mat: Vec<i64> = p.material.iter().map(|&m| i64::from(m)).collect();
    let path = dir.join(&name);
    // Elastic solid: the von Mises equivalent of the deviatoric stress, √(3/2 S:S) in Pa.
    let von_mises: Vec<f64> = if s.config().elastic.enabled {
        p.deviatoric_stress
            .iter()
            .map(|t| {
                let [xx, yy, zz, xy, xz, yz] = t.components();
                (1.5 * (xx * xx + yy * yy + zz * zz + 2.0 * (xy * xy + xz * xz + yz * yz))).sqrt()
            })
            .collect()
    } else {
        Vec::new()
    };
    let mut fields = vec![
        Field::Scalar("temperature_k", &p.temperature),
        Field::Scalar("pressure_pa", &p.pressure),
        Field::Scalar("density_kg_m3", &p.density),
        Field::Scalar("liquid_fraction", &p.liquid_fraction),
        Field::Scalar("enthalpy_j_kg", &p.enthalpy),
        Field::Vector("velocity_m_s", &vel),
        Field::Int("id", &ids),
        Field::Int("phase", &phase),
        Field::Int("material", &mat),
        Field::U8("wall", &wall),
    ];
    if !von_mises.is_empty() {
        fields.push(Field::Scalar("von_mises_stress_pa", &von_mises));
    }
    write_vtu_points(&path, &p.position, &fields).map_err(|e| AppError::io(&path, e))?;
    state.snapshots.push((s.time_s(), name));
    let mut pvd = PvdSeries::new();
    for (t, f) in &state.snapshots {
        pvd.push(*t, f.clone());
    }
    let pvd_path = dir.join("particles.pvd");
    pvd.write(&pvd_path).map_err(|e| AppError::io(&pvd_path, e))
}

fn write_rows(dir: &Path, case: &Case, state: &RunState) -> Result<(), AppError> {
    let mut text = header(case);
    text.push('\n');
    for r in &state.rows {
        text.push_str(r);
        text.push('\n');
    }
    // Weld cases write their per-ray-tracing-call rows to timeseries.csv.
    let name = if case.file.laser.is_some() { "sph_timeseries.csv" } else { "timeseries.csv" };
    write_file(&dir.join(name), text.as_bytes())
}

fn checkpoint<K: Kernel>(dir: &Path, s: &Solver<K>, state: &RunState) -> Result<(), AppError> {
    let mut bytes = Vec::new();
    write_checkpoint(s, &mut bytes).map_err(|e| AppError::io(dir.join("checkpoint.bin"), e))?;
    write_file(&dir.join("checkpoint.bin"), &bytes)?;
    let json = serde_json::to_vec_pretty(state).map_err(other)?;
    write_file(&dir.join("checkpoint.json"), &json)
}

/// Runs a built case (generic over the kernel) into `args`' output folder.
pub fn run_with<K: Kernel + 'static>(case: &Case, kernel: K, args: &RunArgs, out: &mut dyn Write) -> Result<(), AppError> {
    let stem = case.path.file_stem().and_then(|s| s.to_str()).unwrap_or("case").to_string();
    let dir = args.out.clone().or_else(|| args.restart.clone()).unwrap_or_else(|| PathBuf::from("results").join(&stem));
    // Set up (and so validate) everything before the output folder exists: a
    // case that is refused leaves nothing on disk.
    let mut s = case.build(kernel).map_err(other)?;
    let mut hooks = crate::weld::hooks::install(case, &mut s)?;
    std::fs::create_dir_all(&dir).map_err(|e| AppError::io(&dir, e))?;
    let o = &case.file.output;
    let snap_dt = o.snapshot_interval.0;
    let row_dt = o.timeseries_interval.map_or(snap_dt / 10.0, |d| d.0);
    let ck_dt = o.checkpoint_interval.map_or(snap_dt, |d| d.0);
    let end = case.file.simulation.end_time.0;
    let user_max_dt = s.config().time_step.max_dt_s;

    let mut state = if let Some(rdir) = &args.restart {
        let ck = rdir.join("checkpoint.bin");
        let bytes = std::fs::read(&ck).map_err(|e| AppError::io(&ck, e))?;
        read_checkpoint(&mut s, &mut bytes.as_slice()).map_err(other)?;
        let js = rdir.join("checkpoint.json");
        let text = std::fs::read(&js).map_err(|e| AppError::io(&js, e))?;
        let st: RunState = serde_json::from_slice(&text).map_err(|e| AppError::Usage(format!("{}: {e}", js.display())))?;
        hooks.restore(st.hooks.clone());
        writeln!(out, "restarting {} from t = {:.6e} s (step {})", case.path.display(), s.time_s(), s.step_count())
            .map_err(|e| AppError::io("stdout", e))?;
        st
    } else {
        let mut st = RunState {
            next_snapshot_s: 0.0,
            next_row_s: 0.0,
            next_checkpoint_s: ck_dt,
            initial_mass_kg: s.diagnostics().mass_kg,
            ..Default::default()
        };
        st.rows.push(row(case, &s, 0.0, "-"));
        st.next_row_s = row_dt;
        snapshot(&dir, &s, &mut st)?;
        st.next_snapshot_s = snap_dt;
        write_rows(&dir, case, &st)?;
        st
    };

    INTERRUPTED.store(false, Ordering::SeqCst);
    // A second registration in the same process (tests) fails; the first handler stays.
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));

    let bar = if args.quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(1_000_000) };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {percent:>3}% {msg} [{elapsed_precise} < {eta_precise}]")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let started = Instant::now();
    let wall0 = state.wall_time_s;
    let mut steps_here = 0u64;
    let mut status = "completed";
    let mut last_limit = TimeStepLimit::Maximum;
    let mut error: Option<String> = None;
    while s.time_s() < end * (1.0 - 1e-12) {
        if INTERRUPTED.load(Ordering::SeqCst) || args.stop_after_steps.is_some_and(|n| steps_here >= n) {
            status = "interrupted";
            break;
        }
        if let Err(e) = hooks.before_step(&s, &dir) {
            error = Some(e.to_string());
            status = "failed";
            break;
        }
        let next_event = end.min(state.next_snapshot_s).min(state.next_row_s).min(state.next_checkpoint_s).min(hooks.next_event_s());
        let room = (next_event - s.time_s()).max(0.0);
        s.config_mut().time_step.max_dt_s = Some(user_max_dt.map_or(room, |m| m.min(room)));
        let info = match s.step() {
            Ok(i) => i,
            Err(e) => {
                error = Some(e.to_string());
                status = "failed";
                break;
            }
        };
        s.config_mut().time_step.max_dt_s = user_max_dt;
        if let Err(e) = hooks.after_step(&mut s, info.dt_s, &dir) {
            error = Some(e.to_string());
            status = "failed";
            break;
        }
        steps_here += 1;
        last_limit = info.limit;
        *state.limit_counts.entry(info.limit.to_string()).or_insert(0) += 1;
        let t = s.time_s();
        let eps = 1e-12 * end;
        if t + eps >= state.next_row_s {
            state.rows.push(row(case, &s, info.dt_s, &info.limit.to_string()));
            state.next_row_s += row_dt;
        }
        if t + eps >= state.next_snapshot_s {
            snapshot(&dir, &s, &mut state)?;
            state.next_snapshot_s += snap_dt;
            write_rows(&dir, case, &state)?;
        }
        if t + eps >= state.next_checkpoint_s {
            state.next_checkpoint_s += ck_dt;
            state.wall_time_s = wall0 + started.elapsed().as_secs_f64();
            state.hooks = hooks.state();
            checkpoint(&dir, &s, &state)?;
        }
        bar.set_position(((t / end) * 1e6) as u64);
        bar.set_message(format!(
            "t = {t:.3e} s, step {}, {} particles, dt {:.2e} s ({})",
            s.step_count(),
            s.particles().len(),
            info.dt_s,
            info.limit
        ));
    }
    bar.finish_and_clear();
    state.wall_time_s = wall0 + started.elapsed().as_secs_f64();
    if status != "failed" {
        // Final snapshot (unless one was just written at this time) and checkpoint.
        if state.snapshots.last().is_none_or(|(t, _)| *t != s.time_s()) {
            snapshot(&dir, &s, &mut state)?;
        }
        state.hooks = hooks.state();
        checkpoint(&dir, &s, &state)?;
    }
    write_rows(&dir, case, &state)?;
    let extra = hooks.write_outputs(&s, &dir, state.wall_time_s)?;
    let d = s.diagnostics();
    let mut summary = json!({
        "case": case.path.display().to_string(),
        "status": status,
        "error": error,
        "simulated_time_s": s.time_s(),
        "end_time_s": end,
        "steps": s.step_count(),
        "particles": s.particles().len(),
        "wall_time_s": state.wall_time_s,
        "neighbour_search_share_of_this_invocation": s.neighbour_search_time_s() / started.elapsed().as_secs_f64().max(1e-12),
        "time_step_limits": state.limit_counts,
        "last_time_step_limit": last_limit.to_string(),
        "final": d,
        "mass_conservation_relative_error": if state.initial_mass_kg > 0.0 { (d.mass_kg - state.initial_mass_kg) / state.initial_mass_kg } else { 0.0 },
        "snapshots": state.snapshots.len(),
    });
    if let (Some(m), serde_json::Value::Object(e)) = (summary.as_object_mut(), extra) {
        m.extend(e);
    }
    write_file(&dir.join("summary.json"), &serde_json::to_vec_pretty(&summary).map_err(other)?)?;
    writeln!(
        out,
        "{status}: t = {:.6e} s of {:.6e} s, {} steps, {} particles, wall {:.2} s; results in {}",
        s.time_s(),
        end,
        s.step_count(),
        s.particles().len(),
        state.wall_time_s,
        dir.display()
    )
    .map_err(|e| AppError::io("stdout", e))?;
    if let Some(e) = error {
        return Err(AppError::Usage(format!("run stopped: {e}; the last good snapshot is in {}", dir.display())));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const CASE: &str = r#"
[simulation]
dimension = 2
particle_spacing = "10 mm"
end_time = "60 ms"
domain_min = ["-40 mm", "-40 mm"]
domain_max = ["440 mm", "1 m"]

[physics]
gravity_m_s2 = [0.0, -9.81, 0.0]

[[materials]]
name = "water"
constant = { density_kg_m3 = 1000.0, conductivity_w_m_k = 0.6, specific_heat_j_kg_k = 4180.0, viscosity_pa_s = 1e-3, solidus_k = 1.0, liquidus_k = 2.0 }
sound_speed_m_s = 20.0
reference_density_kg_m3 = 1000.0

[[blocks]]
material = "water"
temperature_k = 293.15
shapes = [{ type = "box", min = [0, 0], max = ["100 mm", "200 mm"] }]

[[blocks]]
material = "water"
kind = "wall"
temperature_k = 293.15
shapes = [{ type = "box", min = ["-30 mm", "-30 mm"], max = ["430 mm", "400 mm"] }, { type = "box", min = [0, 0], max = ["400 mm", "400 mm"], op = "subtract" }]

[[probes]]
name = "corner"
position = ["5 mm", "5 mm"]
quantity = "pressure"

[output]
snapshot_interval = "20 ms"
timeseries_interval = "5 ms"
checkpoint_interval = "10 ms"
"#;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("keyhole-run-test-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn args(case: &Path, out: &Path) -> RunArgs {
        RunArgs { case: case.into(), out: Some(out.into()), restart: None, quiet: true, stop_after_steps: None }
    }

    #[test]
    fn run_writes_outputs_and_restart_is_bit_identical() {
        let d = tmp("restart");
        let case = d.join("dam.toml");
        std::fs::write(&case, CASE).unwrap();
        let (a, b) = (d.join("a"), d.join("b"));
        let mut sink = Vec::new();
        run(args(&case, &a), &mut sink).unwrap();
        for f in ["particles.pvd", "particles_00000.vtu", "particles_00003.vtu", "timeseries.csv", "summary.json", "checkpoint.bin"] {
            assert!(a.join(f).is_file(), "{f} missing");
        }
        let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
        assert_eq!(summary["status"], "completed");
        assert!((summary["simulated_time_s"].as_f64().unwrap() - 0.06).abs() < 1e-12);
        assert!(summary["mass_conservation_relative_error"].as_f64().unwrap().abs() < 1e-12);
        let csv = std::fs::read_to_string(a.join("timeseries.csv")).unwrap();
        assert!(csv.lines().next().unwrap().ends_with("corner_pressure_pa"));
        assert_eq!(csv.lines().count(), 1 + 13, "header + t = 0 + 12 rows every 5 ms");

        // Interrupted after 100 steps, then restarted: the same final state, bit for bit.
        let mut interrupted = args(&case, &b);
        interrupted.stop_after_steps = Some(100);
        run(interrupted, &mut sink).unwrap();
        let s: serde_json::Value = serde_json::from_slice(&std::fs::read(b.join("summary.json")).unwrap()).unwrap();
        assert_eq!(s["status"], "interrupted");
        let restart = RunArgs { case: case.clone(), out: None, restart: Some(b.clone()), quiet: true, stop_after_steps: None };
        run(restart, &mut sink).unwrap();
        assert_eq!(std::fs::read(a.join("checkpoint.bin")).unwrap(), std::fs::read(b.join("checkpoint.bin")).unwrap());
        let _ = std::fs::remove_dir_all(&d);
    }

    /// An aluminium bar clamped at its left end by wall particles, sagging under
    /// gravity with `[elastic]` on: the solid moves at the elastic time step and
    /// the snapshots carry the von Mises stress.
    const ELASTIC_CASE: &str = r#"
[simulation]
dimension = 2
particle_spacing = "5 mm"
end_time = "20 us"
domain_min = ["-40 mm", "-40 mm"]
domain_max = ["140 mm", "60 mm"]

[physics]
heat = false
gravity_m_s2 = [0.0, -9.81, 0.0]

[[materials]]
name = "al"
material = "Al"
sound_speed_m_s = 100.0

[[blocks]]
material = "al"
temperature_k = 300.0
shapes = [{ type = "box", min = [0, 0], max = ["100 mm", "20 mm"] }]

[[blocks]]
material = "al"
kind = "wall"
temperature_k = 300.0
shapes = [{ type = "box", min = ["-15 mm", "-15 mm"], max = [0, "35 mm"] }]

[elastic]
enabled = true

[output]
snapshot_interval = "10 us"
"#;

    #[test]
    fn elastic_section_moves_the_solid_and_writes_its_stress() {
        let d = tmp("elastic");
        let case = d.join("bar.toml");
        std::fs::write(&case, ELASTIC_CASE).unwrap();
        let out = d.join("out");
        run(args(&case, &out), &mut Vec::new()).unwrap();
        let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        let limits = &summary["time_step_limits"];
        assert!(limits["elastic"].as_u64().unwrap_or(0) > 0, "the elastic wave speed must limit the step: {limits}");
        let vtu = std::fs::read_to_string(out.join("particles_00002.vtu")).unwrap();
        assert!(vtu.contains("von_mises_stress_pa"), "no stress field in the snapshot");
        let bad = ELASTIC_CASE.replace("enabled = true", "enabled = true\nstifness = 2");
        std::fs::write(&case, bad).unwrap();
        let e = run(args(&case, &d.join("never")), &mut Vec::new()).unwrap_err().to_string();
        assert!(e.contains("stifness"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn broken_case_is_rejected_before_the_run() {
        let d = tmp("broken");
        let case = d.join("bad.toml");
        std::fs::write(&case, CASE.replace("sound_speed_m_s = 20.0", "sound_speed_m_s = 20.0\nsound_sped = 3")).unwrap();
        let out = d.join("out");
        let e = run(args(&case, &out), &mut Vec::new()).unwrap_err().to_string();
        assert!(e.contains("bad.toml") && e.contains("sound_sped"), "{e}");
        assert!(!out.exists(), "nothing written for a rejected case");
        let _ = std::fs::remove_dir_all(&d);
    }
}
