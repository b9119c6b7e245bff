//! `weld-app run` / `sweep` on a tiny weld case (conduction only so that it runs
//! in seconds): outputs, restart through ray-tracing calls, bad weld input.

use std::path::{Path, PathBuf};
use std::process::Command;

const CASE: &str = r#"
description = "tiny conduction-only weld for the tests"
[simulation]
dimension = 3
particle_spacing = "20 um"
end_time = "30 us"
domain_min = ["-0.3 mm", "-0.3 mm", "-0.3 mm"]
domain_max = ["0.3 mm", "0.3 mm", "0.1 mm"]
[physics]
fluid = false
[[materials]]
name = "ti"
material = "Ti6Al4V"
sound_speed_m_s = 50.0
[[blocks]]
material = "ti"
temperature_k = 293.0
shapes = [{ type = "box", min = ["-0.2 mm", "-0.2 mm", "-0.2 mm"], max = ["0.2 mm", "0.2 mm", 0] }]
[laser]
power_w = 84.0
focal_diameter = "0.1 mm"
start = ["-0.05 mm", 0]
feed_velocity_m_s = [0.15, 0.0]
top_z = 0
[raytracing]
interval = "5 us"
rays = 2000
seed = 3
[coupling]
capillary_radius = "0.15 mm"
cross_section_times = ["20 us", "30 us"]
[output]
snapshot_interval = "10 us"
checkpoint_interval = "10 us"
"#;

fn weld_app(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_weld-app")).args(args).output().expect("weld-app runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("keyhole-weld-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_case(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("tiny_weld.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn run_writes_the_weld_outputs_and_restarts_bit_identically() {
    let dir = tmp("run");
    let case = write_case(&dir, CASE);
    let full = dir.join("full");
    let out = weld_app(&["run", case.to_str().unwrap(), "--out", full.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let ts = std::fs::read_to_string(full.join("timeseries.csv")).unwrap();
    let header = ts.lines().next().unwrap();
    for col in ["time_s", "capillary_depth_m", "absorbed_power_w", "escaped_power_w", "max_temperature_k", "melt_volume_m3", "particles"] {
        assert!(header.split(',').any(|c| c == col), "missing column {col} in {header}");
    }
    assert_eq!(ts.lines().count(), 1 + 6, "one row per ray-tracing call at 0, 5, ..., 25 us");
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(full.join("summary.json")).unwrap()).unwrap();
    let w = &summary["weld"];
    assert_eq!(w["ray_tracing_calls"], 6);
    for q in ["capillary_depth_m", "absorbed_power_w"] {
        for k in ["mean", "std", "standard_error", "autocorrelation_samples"] {
            assert!(w[q].get(k).is_some(), "summary.json weld.{q}.{k} missing");
        }
    }
    let l = &w["energy_ledger_j"];
    assert!(l["optics_residual"].as_f64().unwrap().abs() < 1e-9 * l["laser_in"].as_f64().unwrap());
    assert!(l["metal_residual"].as_f64().unwrap().abs() < 1e-9 * l["deposited_into_sph"].as_f64().unwrap());
    for f in [
        "capillary.pvd",
        "capillary_000000.vtp",
        "particles.pvd",
        "depth_power.png",
        "cross_section_0.020ms.png",
        "cross_section_0.030ms.png",
        "sph_timeseries.csv",
    ] {
        assert!(full.join(f).exists(), "{f} missing");
    }
    // interrupted after 7 steps, then restarted: identical timeseries
    let part = dir.join("part");
    let out = weld_app(&["run", case.to_str().unwrap(), "--out", part.to_str().unwrap(), "--quiet", "--stop-after-steps", "7"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = weld_app(&["run", case.to_str().unwrap(), "--restart", part.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read_to_string(part.join("timeseries.csv")).unwrap(), ts);
}

#[test]
fn bad_weld_cases_are_rejected_before_the_run() {
    let dir = tmp("bad");
    for (from, to, needle) in [
        (r#"start = ["-0.05 mm", 0]"#, r#"start = ["2 mm", 0]"#, "outside the workpiece"),
        (r#"focal_diameter = "0.1 mm""#, r#"focal_diameter = "5 um""#, "below the particle spacing"),
        ("power_w = 84.0", "power_w = -84.0", "positive"),
        ("[coupling]\ncapillary_radius = \"0.15 mm\"", "[coupling]\ncapillary_radius = \"0.05 mm\"", "capillary_radius"),
        ("[raytracing]\n", "[raytracing]\nbogus = 1\n", "unknown field"),
        ("[coupling]\ncapillary_radius = \"0.15 mm\"\ncross_section_times = [\"20 us\", \"30 us\"]\n", "", "all three sections"),
        // A mistyped spacing (0.02 um for 20 um: ~1e16 lattice sites) is refused at
        // once instead of scanning the lattice for hours.
        (r#"particle_spacing = "20 um""#, r#"particle_spacing = "0.02 um""#, "lattice sites"),
    ] {
        assert!(CASE.contains(from), "test setup: {from}");
        let case = write_case(&dir, &CASE.replace(from, to));
        let out_dir = dir.join("never");
        let out = weld_app(&["run", case.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--quiet"]);
        assert!(!out.status.success(), "{needle}: accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "expected `{needle}` in: {err}");
        assert!(!out_dir.exists(), "{needle}: a refused case left its output folder behind");
    }
}

const REFINEMENT: &str = r#"
[refinement]
finest_spacing_m = 2e-5
levels = 2
reference_point_m = [-5e-5, 0.0, 0.0]
velocity_m_s = [0.15, 0.0, 0.0]
zones = [{ type = "box", min_offset_m = [-1.2e-4, -1.2e-4, -1.6e-4], max_offset_m = [1.2e-4, 1.2e-4, 1e-4] }]
"#;

/// A refined weld case runs and conserves energy through splits/merges; a
/// zone that misses the beam is rejected before the run.
#[test]
fn refined_weld_runs_and_bad_zones_are_rejected() {
    let dir = tmp("refined");
    let case = write_case(&dir, &format!("{CASE}{REFINEMENT}").replace(r#"end_time = "30 us""#, r#"end_time = "10 us""#));
    let out_dir = dir.join("out");
    let out = weld_app(&["run", case.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
    let particles = summary["particles"].as_u64().unwrap();
    assert!(particles < 4000, "refined block has {particles} particles, uniform fine has 4000");
    assert!(summary["refinement"]["merges"].as_u64().unwrap() > 0);
    assert!(summary["refinement"]["max_conservation_residual"].as_f64().unwrap() < 1e-10);
    let l = &summary["weld"]["energy_ledger_j"];
    assert!(l["metal_residual"].as_f64().unwrap().abs() < 1e-9 * l["deposited_into_sph"].as_f64().unwrap());
    let bad = write_case(
        &dir,
        &format!("{CASE}{REFINEMENT}").replace("reference_point_m = [-5e-5, 0.0, 0.0]", "reference_point_m = [1.5e-4, 0.0, 0.0]"),
    );
    let out = weld_app(&["run", bad.to_str().unwrap(), "--out", dir.join("never").to_str().unwrap(), "--quiet"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("does not contain the beam"), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn sweep_compares_scattering_variants() {
    let dir = tmp("sweep");
    let case = write_case(&dir, &CASE.replace(r#"end_time = "30 us""#, r#"end_time = "10 us""#));
    let out_dir = dir.join("sweep");
    let out = weld_app(&["sweep", case.to_str().unwrap(), "--scattering", "N,S:1,V:3.5:0", "--out", out_dir.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(out_dir.join("comparison.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
    assert!(csv.starts_with("variant,depth_mean_m,depth_std_m,depth_standard_error_m,"), "{csv}");
    assert!(csv.contains("\nN,") && csv.contains("\nS:1,") && csv.contains("\nV:3.5:0,"));
    assert!(out_dir.join("depth_error_bars.png").exists());
    // Branching: every variant restarts from the N run's last checkpoint (10 us)
    // and goes on to 20 us; the rows before the branch point are the trunk's.
    let trunk = out_dir.join("N");
    let branched = dir.join("branched");
    let out = weld_app(&[
        "sweep",
        case.to_str().unwrap(),
        "--scattering",
        "S:1,V:3.5:0",
        "--branch-from",
        trunk.to_str().unwrap(),
        "--end-time",
        "20 us",
        "--out",
        branched.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let trunk_rows = std::fs::read_to_string(trunk.join("timeseries.csv")).unwrap();
    for v in ["S_1", "V_3.5_0"] {
        let rows = std::fs::read_to_string(branched.join(v).join("timeseries.csv")).unwrap();
        assert!(rows.starts_with(&trunk_rows), "{v}: the trunk's rows come first");
        assert_eq!(rows.lines().count(), 1 + 4, "{v}: calls at 0, 5, 10, 15 us");
        assert!(branched.join(v).join("particles_00000.vtu").exists(), "{v}: the trunk's snapshots are linked");
    }
    let bad = weld_app(&["sweep", case.to_str().unwrap(), "--scattering", "Q:1"]);
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("--scattering"));
}

/// A liquid droplet beside the plate thrown at 8 m/s towards the domain's +x face: without
/// `remove_ejected_particles` the run stops when it leaves the domain; with it the droplet's
/// particles are removed and booked, and the metal energy balance closes with them.
#[test]
fn spatter_is_removed_and_booked_or_stops_the_run() {
    let case = |remove: bool| {
        format!(
            r#"
description = "droplet leaving the domain"
[simulation]
dimension = 3
particle_spacing = "20 um"
end_time = "30 us"
domain_min = ["-0.2 mm", "-0.2 mm", "-0.2 mm"]
domain_max = ["0.4 mm", "0.2 mm", "0.1 mm"]
[physics]
remove_ejected_particles = {remove}
[[materials]]
name = "ti"
material = "Ti6Al4V"
sound_speed_m_s = 50.0
[[blocks]]
material = "ti"
temperature_k = 293.0
shapes = [{{ type = "box", min = ["-0.1 mm", "-0.1 mm", "-0.1 mm"], max = ["0.1 mm", "0.1 mm", 0] }}]
[[blocks]]
material = "ti"
temperature_k = 2500.0
velocity_m_s = [8.0, 0.0, 0.0]
shapes = [{{ type = "box", min = ["0.13 mm", "-0.03 mm", "-0.06 mm"], max = ["0.19 mm", "0.03 mm", 0] }}]
[laser]
power_w = 84.0
focal_diameter = "0.1 mm"
start = [0, 0]
feed_velocity_m_s = [0.0, 0.0]
top_z = 0
[raytracing]
interval = "10 us"
rays = 1000
seed = 3
[coupling]
capillary_radius = "0.1 mm"
write_meshes = false
[output]
snapshot_interval = "30 us"
"#
        )
    };
    let dir = tmp("spatter");
    let stop = dir.join("stop.toml");
    std::fs::write(&stop, case(false)).unwrap();
    let out = weld_app(&["run", stop.to_str().unwrap(), "--out", dir.join("stop").to_str().unwrap(), "--quiet"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("left the domain"), "{err}");
    let keep = dir.join("keep.toml");
    std::fs::write(&keep, case(true)).unwrap();
    let out = weld_app(&["run", keep.to_str().unwrap(), "--out", dir.join("keep").to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("keep/summary.json")).unwrap()).unwrap();
    let e = &s["ejected"];
    // every droplet particle (the box holds 3-4 lattice rows per axis) and none of the plate's
    let n = e["particles"].as_u64().unwrap();
    let sph = std::fs::read_to_string(dir.join("keep/sph_timeseries.csv")).unwrap();
    let col = |line: &str| line.rsplit(',').next().unwrap().parse::<u64>().unwrap();
    let (first, last) = (col(sph.lines().nth(1).unwrap()), col(sph.lines().last().unwrap()));
    assert!((27..=64).contains(&n) && first - last == n, "{e}: {first} -> {last} particles");
    let speed = e["max_speed_m_s"].as_f64().unwrap();
    assert!((7.0..9.0).contains(&speed), "droplet speed {speed} m/s");
    // n particles of (20 um)^3 at Ti-6Al-4V's liquid density (≈ 3.9-4.0 t/m^3 at 2500 K, 3 %)
    let m = e["mass_kg"].as_f64().unwrap();
    assert!((m / (n as f64 * 8e-15 * 3950.0) - 1.0).abs() < 0.03, "ejected mass {m} kg");
    // The balance closes with the ejected energy booked (the droplet flies free, so no kinetic
    // energy is exchanged through the SPH forces, which the enthalpy equation would not carry).
    let l = &s["weld"]["energy_ledger_j"];
    let ejected = l["ejected"].as_f64().unwrap();
    assert!((ejected - e["energy_j"].as_f64().unwrap()).abs() < 1e-15);
    assert!(ejected > 1e-4, "the droplet carried its enthalpy away: {ejected} J");
    let r = l["metal_residual"].as_f64().unwrap();
    assert!(r.abs() < 1e-9 * ejected, "metal residual {r} J with {ejected} J ejected");
}
