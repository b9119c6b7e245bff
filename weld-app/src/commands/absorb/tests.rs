//! Tests of `weld-app absorb`: synthetic and STL meshes, JSON keys, bad input, the study.

use std::path::PathBuf;

use clap::Parser;

use super::*;
use crate::cli::{Cli, Command};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("weld-absorb-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn args(line: &str) -> AbsorbArgs {
    let cli = Cli::try_parse_from(std::iter::once("weld-app").chain(line.split_whitespace())).unwrap();
    match cli.command {
        Command::Absorb(a) => *a,
        other => panic!("parsed {other:?}"),
    }
}

#[test]
fn synthetic_run_writes_json_with_the_named_keys() {
    let d = tmp("json");
    let json = d.join("r.json");
    let vtp = d.join("r.vtp");
    let png = d.join("r.png");
    let a = args(&format!(
        "absorb --rays 3000 --seed 3 --material Ti6Al4V --power-w 84 --beam-x-mm 0.025 --json {} --vtp {} --png {}",
        json.display(),
        vtp.display(),
        png.display()
    ));
    let mut out = Vec::new();
    run(a, &mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("absorbed"), "{text}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for k in ["power_in_w", "power_absorbed_w", "power_vapour_w", "power_escaped_w", "power_truncated_w", "rays", "mean_reflections"] {
        assert!(v[k].is_number(), "missing {k}");
    }
    let pin = v["power_in_w"].as_f64().unwrap();
    let sum: f64 =
        ["power_absorbed_w", "power_vapour_w", "power_escaped_w", "power_truncated_w"].iter().map(|k| v[k].as_f64().unwrap()).sum();
    assert!((pin - 84.0).abs() < 1e-9 * 84.0 && (pin - sum).abs() < 1e-9 * pin);
    // The depth profile holds every absorbed watt.
    let prof: f64 = v["depth_profile"]["absorbed_w"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).sum();
    assert!((prof - v["power_absorbed_w"].as_f64().unwrap()).abs() < 1e-9 * pin);
    assert_eq!(v["depth_profile"]["bin_centres_m"].as_array().unwrap().len(), 20);
    assert!(std::fs::read_to_string(&vtp).unwrap().contains("absorbed_irradiance_w_m2"));
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn black_walls_absorb_every_ray() {
    // A = 1: every ray hits the plate or the wall once and is absorbed; the
    // Gaussian tail beyond the plate (r > 0.225 mm, w = 0.05 mm) carries e^-40.
    let a = args("absorb --rays 2000 --absorptance 1");
    let o = run_absorb(&a.settings().unwrap()).unwrap();
    assert!((o.report.power_absorbed_w - 1000.0).abs() < 1e-9, "{}", o.report.power_absorbed_w);
    assert_eq!(o.report.mean_reflections, 1.0);
}

#[test]
fn stl_mesh_gives_the_synthetic_answer() {
    // The synthetic capillary written as binary STL (f32 coordinates) and read
    // back traces to the same absorbed power within 0.5 % (f32 rounding of the
    // vertices changes individual ray paths, not the physics).
    let d = tmp("stl");
    let stl = d.join("cap.stl");
    let s = AbsorbSettings { rays: 4000, material: "Ti6Al4V".into(), ..Default::default() };
    let (v, t) = mesh_of(&s).unwrap();
    surface_recon::io::write_mesh(&stl, &surface_recon::IndexedMesh { vertices: v, triangles: t }).unwrap();
    let synthetic = run_absorb(&s).unwrap();
    let from_file = run_absorb(&AbsorbSettings { mesh: Some(stl.clone()), ..s.clone() }).unwrap();
    let (a, b) = (synthetic.report.power_absorbed_w, from_file.report.power_absorbed_w);
    assert!((a - b).abs() < 5e-3 * a, "{a} vs {b}");
    assert_eq!(from_file.report.triangles, synthetic.report.triangles);
    // state = "mesh" needs a `liquid` face property: an STL has none.
    let e = run_absorb(&AbsorbSettings { mesh: Some(stl.clone()), state: StateArg::Mesh, ..s.clone() }).unwrap_err().to_string();
    assert!(e.contains("liquid") && e.contains("--state mesh"), "{e}");
    let e = run_absorb(&AbsorbSettings { state: StateArg::Mesh, ..s.clone() }).unwrap_err().to_string();
    assert!(e.contains("needs --mesh"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_input_is_reported_with_the_field() {
    let e = run_absorb(&AbsorbSettings { mesh: Some("/nonexistent/cap.stl".into()), ..Default::default() }).unwrap_err().to_string();
    assert!(e.contains("/nonexistent/cap.stl"), "{e}");
    let e = args("absorb --n-diff 1.5").settings().and_then(|s| config_of(&s).map(|_| ())).unwrap_err().to_string();
    assert!(e.contains("--n-diff"), "{e}");
    let e = config_of(&AbsorbSettings { reflection: ReflectionArg::Mixed, ..Default::default() }).unwrap_err().to_string();
    assert!(e.contains("--n-diff"), "{e}");
    let e = config_of(&AbsorbSettings { lambda_per_mm: 3.5, g: 1.0, ..Default::default() }).unwrap_err().to_string();
    assert!(e.contains("--g"), "{e}");
    let e = run_absorb(&AbsorbSettings { material: "Unobtainium".into(), ..Default::default() }).unwrap_err().to_string();
    assert!(e.contains("Unobtainium"), "{e}");
    let e = run_absorb(&AbsorbSettings { absorptance: Some(1.2), ..Default::default() }).unwrap_err().to_string();
    assert!(e.contains("--absorptance"), "{e}");
    // A mesh with one flipped triangle: rejected naming it, repaired with the flag.
    let d = tmp("flip");
    let obj = d.join("flip.obj");
    let s = AbsorbSettings { rays: 500, triangles: 2000, ..Default::default() };
    let (v, mut t) = mesh_of(&s).unwrap();
    t[7].swap(1, 2);
    surface_recon::io::write_mesh(&obj, &surface_recon::IndexedMesh { vertices: v, triangles: t }).unwrap();
    let e = run_absorb(&AbsorbSettings { mesh: Some(obj.clone()), ..s.clone() }).unwrap_err().to_string();
    assert!(e.contains("triangles 7 and") || e.contains("and 7 share"), "{e}");
    let o = run_absorb(&AbsorbSettings { mesh: Some(obj), repair_orientation: true, ..s }).unwrap();
    assert_eq!(o.report.flipped_triangles, 1);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn case_file_sets_keys_and_flags_override() {
    let d = tmp("case");
    let case = d.join("c.toml");
    std::fs::write(&case, "material = \"Ti6Al4V\"\nrays = 1234\nlambda_per_mm = 2.0\ng = 0.3\n").unwrap();
    let s = args(&format!("absorb --case {} --rays 99", case.display())).settings().unwrap();
    assert_eq!((s.material.as_str(), s.rays, s.lambda_per_mm, s.g), ("Ti6Al4V", 99, 2.0, 0.3));
    std::fs::write(&case, "materal = \"Ti\"\n").unwrap();
    let e = read_settings(&case).unwrap_err().to_string();
    assert!(e.contains("materal"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn section41_study_writes_table_and_six_pictures() {
    let d = tmp("study");
    let base = AbsorbSettings { rays: 1500, triangles: 4000, ..Default::default() };
    let rows = section41(&d, &base).unwrap();
    assert_eq!(rows.len(), 6);
    for r in &rows {
        assert!(r.balance_residual < 1e-9);
        for ext in ["png", "vtp"] {
            let tag = if r.material == "Al" { "al" } else { "ti" };
            assert!(d.join(format!("{tag}_{}.{ext}", r.variant)).is_file());
        }
    }
    assert!(std::fs::read_to_string(d.join("section41.md")).unwrap().contains("| Ti6Al4V | V |"));
    std::fs::remove_dir_all(&d).ok();
    // Refused settings: an error naming the field and no output folder.
    let never = d.join("never");
    let e = section41(&never, &AbsorbSettings { wavelength_nm: -1.0, ..base.clone() }).unwrap_err().to_string();
    assert!(e.contains("--wavelength-nm"), "{e}");
    let e = scattering(&never, &AbsorbSettings { absorptance: Some(1.2), ..base }, "N,S:1").unwrap_err().to_string();
    assert!(e.contains("--absorptance"), "{e}");
    assert!(!never.exists(), "a refused study left its folder behind");
}

#[test]
fn ray_paths_flag_writes_polylines_of_the_first_rays() {
    let d = tmp("paths");
    let vtp = d.join("paths.vtp");
    let a = args(&format!("absorb --rays 2000 --triangles 3000 --ray-paths 7 {}", vtp.display()));
    let s = a.settings().unwrap();
    assert_eq!((s.ray_paths, s.ray_paths_vtp.as_deref()), (7, Some(vtp.as_path())));
    let o = run_absorb(&s).unwrap();
    write_outputs(&o, &s, "t").unwrap();
    assert_eq!(o.result.paths.len(), 7);
    let text = std::fs::read_to_string(&vtp).unwrap();
    let points: usize = o.result.paths.iter().map(|p| p.points.len()).sum();
    assert!(text.contains(&format!(r#"NumberOfPoints="{points}""#)) && text.contains(r#"NumberOfLines="7""#), "{text}");
    assert!(text.contains(r#"Name="power_w""#) && text.contains(r#"Name="fate""#));
    // Every path starts above the workpiece top with the ray's share of the power and never gains power.
    for p in &o.result.paths {
        assert!(p.points[0].z > 0.0 && p.points.len() >= 2);
        assert!((p.power_w[0] - 1000.0 / 2000.0).abs() < 1e-12);
        assert!(p.power_w.windows(2).all(|w| w[1] <= w[0]));
    }
    // Bad N and a count without a file are usage errors.
    let e = args(&format!("absorb --ray-paths many {}", vtp.display())).settings().unwrap_err().to_string();
    assert!(e.contains("--ray-paths"), "{e}");
    let e = config_of(&AbsorbSettings { ray_paths: 3, ..Default::default() }).unwrap_err().to_string();
    assert!(e.contains("ray_paths_vtp"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}
