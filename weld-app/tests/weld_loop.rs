//! The co-simulation loop on a flat Ti-6Al-4V plate (heat conduction only, so
//! the capillary stays flat and every quantity has an exact reference):
//! * a Gaussian beam at normal incidence on a flat specular surface absorbs
//!   exactly the Fresnel absorptance A(0°) = 4n/((n+1)² + k²) of its power;
//! * the power deposited into the SPH particles equals the absorbed power;
//! * the enthalpy gained equals the deposited energy (adiabatic plate);
//! * the loop through `weld-app raytrace-server` over TCP gives bit-identical
//!   rows and particle states to the in-process tracer.

use std::net::TcpListener;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use materials::{MaterialModel, MaterialRegistry, OpticalState};
use nalgebra::Vector3;
use sph_core::geometry::{Shape, ShapeOp};
use sph_core::kernel::{Dimension, WendlandC2};
use sph_core::{BlockSpec, Domain, MaterialSlot, Solver, SolverConfig, TaitEos};
use weld_app::case::{Duration, Length};
use weld_app::weld::config::{CouplingSection, DetectorChoice, LaserSection, RayTracingSection, ReflectionChoice};
use weld_app::weld::driver::{WeldDriver, WeldRow, WeldSections, WeldState};

const DX: f64 = 10e-6;

fn plate() -> (Solver<WendlandC2>, Arc<dyn MaterialModel>) {
    let ti = MaterialRegistry::with_builtins().get("Ti6Al4V").unwrap();
    let domain = Domain::new(Dimension::Three, Vector3::new(-0.2e-3, -0.2e-3, -0.2e-3), Vector3::new(0.2e-3, 0.2e-3, 0.05e-3));
    let mut cfg = SolverConfig::new(domain);
    cfg.fluid = false;
    let slot = MaterialSlot { model: ti.clone(), eos: TaitEos::default() };
    let mut s = Solver::new(WendlandC2, cfg, vec![slot], DX, 1.2).unwrap();
    s.add_block(&BlockSpec {
        material: 0,
        shapes: vec![(
            ShapeOp::Fill,
            Shape::Box { min_m: Vector3::new(-0.16e-3, -0.16e-3, -0.12e-3), max_m: Vector3::new(0.16e-3, 0.16e-3, 0.0) },
        )],
        temperature_k: 293.0,
        velocity_m_s: Vector3::zeros(),
        wall: false,
        fixed_temperature: false,
    })
    .unwrap();
    (s, ti)
}

fn sections(tracer: &str) -> WeldSections {
    WeldSections {
        laser: LaserSection {
            power_w: 84.0,
            wavelength_nm: 1070.0,
            focal_diameter: Length(100e-6),
            diameter_definition: Default::default(),
            profile: Default::default(),
            focal_height: Length(0.0),
            rayleigh_length: None,
            m2: None,
            start: [Length(-0.02e-3), Length(0.0)],
            feed_velocity_m_s: [0.15, 0.0],
            top_z: Length(0.0),
            polarisation: Default::default(),
        },
        raytracing: RayTracingSection {
            interval: Duration(4e-6),
            rays: 3000,
            seed: 7,
            reflection: ReflectionChoice::Specular,
            n_diff: 0.0,
            lambda_per_mm: 0.0,
            g: 0.0,
            albedo: 1.0,
            max_reflections: 100,
            min_power_fraction: 1e-4,
            tracer: tracer.into(),
            timeout_s: 30.0,
        },
        coupling: CouplingSection {
            capillary_radius: Length(0.11e-3),
            radii_dx: vec![1.0, 1.5, 3.0],
            fill_holes_max_edges: 48,
            detector: DetectorChoice::Marrone,
            depth_probe_radius: None,
            quasi_steady_start: Duration(0.0),
            cross_section_times: vec![],
            write_meshes: false,
        },
    }
}

/// Runs the loop to `t_end` and returns the rows and the final enthalpies.
fn run(tracer: &str, t_end: f64) -> (Vec<WeldRow>, Vec<f64>, f64, f64) {
    let (rows, h, dh, deposited, _) = run_into(sections(tracer), t_end, &std::env::temp_dir());
    (rows, h, dh, deposited)
}

/// Runs the loop to `t_end` writing into `out`; also returns the driver state.
fn run_into(sections: WeldSections, t_end: f64, out: &std::path::Path) -> (Vec<WeldRow>, Vec<f64>, f64, f64, WeldState) {
    let (mut solver, ti) = plate();
    let h0 = solver.diagnostics().enthalpy_j;
    let mut driver = WeldDriver::new(sections, &mut solver, ti.as_ref(), -0.12e-3).unwrap();
    let out = out.to_path_buf();
    while solver.time_s() < t_end {
        driver.before_step(&solver, &out).unwrap();
        let base = solver.config().time_step.max_dt_s;
        let cap = driver.max_step_s(solver.time_s());
        solver.config_mut().time_step.max_dt_s = Some(base.map_or(cap, |b| b.min(cap)));
        let info = solver.step().unwrap();
        solver.config_mut().time_step.max_dt_s = base;
        driver.after_step(info.dt_s);
    }
    let dh = solver.diagnostics().enthalpy_j - h0;
    (driver.state.rows.clone(), solver.particles().enthalpy.clone(), dh, driver.state.ledger.deposited_j, driver.state.clone())
}

/// Every call's capillary is exported as PLY (with the per-triangle `liquid`
/// face property) with a `capillaries.csv` row, and the `absorb.toml` study
/// file retraces the latest call with `weld-app absorb`: it reproduces the
/// weld's absorbed power (the same trace; 1e-9 allows the m → mm → m round trip
/// of the beam position).
#[test]
fn exported_capillary_is_retraced_by_absorb() {
    let dir = std::env::temp_dir().join(format!("keyhole-capillary-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut sec = sections("in-process");
    sec.coupling.write_meshes = true;
    let (rows, _, _, _, state) = run_into(sec, 9e-6, &dir);
    assert!(rows.len() >= 3, "{} calls", rows.len());
    assert_eq!(state.capillaries.len(), rows.len());
    let csv = std::fs::read_to_string(dir.join("capillaries.csv")).unwrap();
    assert_eq!(csv.lines().count(), rows.len() + 1, "{csv}");
    for (c, r) in state.capillaries.iter().zip(&rows) {
        let mesh = surface_recon::read_mesh(dir.join(&c.mesh)).unwrap();
        assert_eq!(mesh.triangles.len(), r.triangles);
        assert_eq!((c.liquid_triangles, c.liquid_absorbed_power_w), (0, 0.0), "the plate stays solid");
        assert_eq!(c.absorbed_power_w, r.absorbed_power_w);
    }
    let s = weld_app::commands::absorb::read_settings(&dir.join("absorb.toml")).unwrap();
    assert_eq!(s.mesh.as_deref(), Some(dir.join(&state.capillaries.last().unwrap().mesh).as_path()));
    assert_eq!(s.state, weld_app::commands::absorb::StateArg::Mesh);
    let (_, liquid) = surface_recon::io::read_ply_with_face_property(s.mesh.as_ref().unwrap(), "liquid").unwrap();
    assert_eq!(liquid.map(|l| l.len()), Some(rows.last().unwrap().triangles), "one liquid flag per triangle");
    let o = weld_app::commands::absorb::run_absorb(&s).unwrap();
    let weld = rows.last().unwrap().absorbed_power_w;
    assert!(
        (o.report.power_absorbed_w - weld).abs() <= 1e-9 * weld,
        "absorb on the exported mesh: {} W, the weld's trace: {weld} W",
        o.report.power_absorbed_w
    );
    // the scattering study runs on the same file
    let study = weld_app::commands::absorb::scattering(&dir.join("study"), &s, "N,S:1,V:3.5:0").unwrap();
    assert_eq!(study.len(), 3);
    assert_eq!(study[0].power_absorbed_w, o.report.power_absorbed_w, "variant N is the study file's own specular trace");
    for r in &study {
        assert!(r.balance_residual < 1e-9, "{r:?}");
    }
    assert!(dir.join("study/scattering.md").is_file() && dir.join("study/V_3.5_0.png").is_file());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn flat_plate_absorbs_the_fresnel_share_and_conserves_energy() {
    let ti = MaterialRegistry::with_builtins().get("Ti6Al4V").unwrap();
    let n = ti.refractive_index(1070e-9, OpticalState::Solid).unwrap();
    let a0 = 4.0 * n.re / ((n.re + 1.0).powi(2) + n.im * n.im);
    let (rows, _, dh, deposited) = run("in-process", 12e-6);
    assert!(rows.len() >= 3, "{} calls", rows.len());
    for r in &rows {
        assert!((r.power_in_w - 84.0).abs() < 1e-9 * 84.0);
        // every ray meets the flat mesh at normal incidence: A = A(0°) exactly
        // (1e-6: rays in the far Gaussian tail beyond the meshed disc escape)
        assert!((r.absorbed_power_w / r.power_in_w - a0).abs() < 1e-6, "A = {} vs A(0) = {a0}", r.absorbed_power_w / r.power_in_w);
        let balance = r.absorbed_power_w + r.escaped_power_w + r.vapour_power_w + r.truncated_power_w;
        assert!((balance - r.power_in_w).abs() < 1e-9 * r.power_in_w);
        assert!(r.capillary_depth_m.abs() < 1e-12, "flat plate has no capillary: {}", r.capillary_depth_m);
        assert!(r.triangles > 100);
    }
    // adiabatic, conduction only: the enthalpy gained is the deposited energy
    assert!((dh - deposited).abs() <= 1e-9 * deposited, "ΔH = {dh} J, deposited {deposited} J");
    assert!(deposited > 0.0);
}

#[test]
fn remote_tracer_over_tcp_is_bit_identical_to_in_process() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    std::thread::spawn(move || {
        weld_app::raytrace_tcp::server::serve(
            listener,
            Arc::new(weld_app::weld::capillary_trace::serve_request),
            Arc::new(AtomicBool::new(false)),
        )
    });
    let (rows_local, h_local, _, _) = run("in-process", 9e-6);
    let (rows_remote, h_remote, _, _) = run(&format!("tcp://{addr}"), 9e-6);
    assert_eq!(rows_local.len(), rows_remote.len());
    for (a, b) in rows_local.iter().zip(&rows_remote) {
        assert_eq!(a.csv(), b.csv());
    }
    assert!(h_local.iter().zip(&h_remote).all(|(a, b)| a.to_bits() == b.to_bits()));
}

#[test]
fn bad_weld_sections_are_rejected_with_advice() {
    use weld_app::weld::driver::validate_sections;
    let min = [-0.16e-3, -0.16e-3, -0.12e-3];
    let max = [0.16e-3, 0.16e-3, 0.0];
    let mut s = sections("in-process");
    s.laser.start = [Length(1.0e-3), Length(0.0)];
    assert!(validate_sections(&s, DX, min, max).unwrap_err().contains("outside the workpiece"));
    let mut s = sections("in-process");
    s.laser.focal_diameter = Length(5e-6);
    assert!(validate_sections(&s, DX, min, max).unwrap_err().contains("below the particle spacing"));
    let mut s = sections("in-process");
    s.laser.power_w = -1.0;
    assert!(validate_sections(&s, DX, min, max).unwrap_err().contains("positive"));
    assert!(validate_sections(&sections("in-process"), DX, min, max).is_ok());
    let e = WeldDriver::new(sections("tcp://127.0.0.1:1"), &mut plate().0, plate().1.as_ref(), -0.12e-3).unwrap_err();
    assert!(e.to_string().contains("cannot reach the ray-trace server"), "{e}");
}
