//! Particle counts and wall time per simulated millisecond, uniform fine vs
//! three-level refinement, for the two bundled workpieces (issue 7).
//!
//! `cargo run --release -p sph-core --example refinement_performance -- [al|ti] [STEPS]`
//!
//! Conduction only (fluid off), a 1 kW (Al) / 84 W (Ti) Gaussian volume source
//! (σ = 25 µm) moving at the feed speed on the top surface, the refiner called
//! every 10 steps. The wall time of STEPS steps (default 20, after 2 warm-up
//! steps) is extrapolated to 1 ms of simulated time with the measured Δt (the
//! same Δt both ways: it is set by the finest h). Also printed: the number of
//! interacting pairs (r < support of the mean h) and of neighbour-list entries,
//! which is what the step cost scales with.

use std::time::Instant;

use sph_core::geometry::{Shape, ShapeOp};
use sph_core::heat_source::GaussianVolumeSource;
use sph_core::kernel::{Kernel, WendlandC2};
use sph_core::nalgebra::Vector3;
use sph_core::refinement::{RefinementConfig, Refiner, ZoneShape};
use sph_core::{BlockSpec, Domain, MaterialSlot, Solver, SolverConfig, TaitEos};

struct Case {
    name: &'static str,
    material: &'static str,
    size_m: Vector3<f64>,
    finest_m: f64,
    power_w: f64,
    speed_m_s: f64,
    /// Beam position at the counted instant (x, y) in m.
    beam_m: [f64; 2],
    /// Fine zone relative to the beam: x behind, x ahead, half-width y, depth below the top.
    fine_zone_m: [f64; 4],
}

fn zones(c: &Case, levels: usize) -> Vec<ZoneShape> {
    let [xb, xa, y, z] = c.fine_zone_m;
    let mut out = Vec::new();
    let mut grow = 0.0;
    for k in 0..levels - 1 {
        if k > 0 {
            // (2 + hysteresis) level-k spacings + one more: the validated minimum gap plus margin.
            grow += 3.5 * c.finest_m * (1u64 << k) as f64;
        }
        out.push(ZoneShape::Box {
            min_offset_m: Vector3::new(-xb - grow, -y - grow, -z - grow),
            max_offset_m: Vector3::new(xa + grow, y + grow, 1e-4 + 2.0 * grow),
        });
    }
    out
}

fn solver(c: &Case) -> Solver<WendlandC2> {
    let domain = Domain::new(sph_core::kernel::Dimension::Three, Vector3::zeros(), c.size_m);
    let mut cfg = SolverConfig::new(domain);
    cfg.fluid = false;
    let model = materials::MaterialRegistry::with_builtins().get(c.material).expect("built-in material");
    let slot = MaterialSlot { model, eos: TaitEos::default() };
    let mut s = Solver::new(WendlandC2, cfg, vec![slot], c.finest_m, 1.3).expect("solver");
    let beam = Vector3::new(c.beam_m[0], c.beam_m[1], c.size_m.z);
    s.add_heat_source(Box::new(GaussianVolumeSource::new(c.power_w, 2.5e-5, beam, Vector3::new(c.speed_m_s, 0.0, 0.0))));
    s
}

fn block(c: &Case) -> BlockSpec {
    BlockSpec {
        material: 0,
        shapes: vec![(ShapeOp::Fill, Shape::Box { min_m: Vector3::zeros(), max_m: c.size_m })],
        temperature_k: 293.0,
        velocity_m_s: Vector3::zeros(),
        wall: false,
        fixed_temperature: false,
    }
}

fn pair_counts<K: Kernel>(s: &Solver<K>) -> (usize, usize) {
    let p = s.particles();
    let nb = s.neighbours();
    let (mut inter, mut listed) = (0, 0);
    for i in 0..p.len() {
        for &j in nb.of(i) {
            let j = j as usize;
            listed += 1;
            let h = 0.5 * (p.smoothing_length[i] + p.smoothing_length[j]);
            if (p.position[i] - p.position[j]).norm() < s.kernel().support_radius(h) {
                inter += 1;
            }
        }
    }
    (inter, listed)
}

fn timed(mut s: Solver<WendlandC2>, mut refiner: Option<Refiner>, steps: usize) -> (f64, f64, usize, usize, usize) {
    for _ in 0..2 {
        s.step().expect("step");
        if let Some(r) = refiner.as_mut() {
            r.after_step(&mut s);
        }
    }
    let t0 = Instant::now();
    let sim0 = s.time_s();
    for _ in 0..steps {
        s.step().expect("step");
        if let Some(r) = refiner.as_mut() {
            r.after_step(&mut s);
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let sim = s.time_s() - sim0;
    let (inter, listed) = pair_counts(&s);
    (wall, sim, s.particles().len(), inter, listed)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("al");
    let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(20);
    let al = Case {
        name: "aluminium 2.08 x 1.60 x 1.44 mm, 0.02/0.04/0.08 mm",
        material: "Al",
        size_m: Vector3::new(2.08e-3, 1.60e-3, 1.44e-3),
        finest_m: 2e-5,
        power_w: 1000.0,
        speed_m_s: 0.1,
        beam_m: [1.0e-3, 0.8e-3],
        fine_zone_m: [6e-4, 2e-4, 3e-4, 9e-4],
    };
    let ti = Case {
        name: "titanium 1.47 x 0.4 x 0.4 mm, 0.0083/0.0166/0.0332 mm",
        material: "Ti6Al4V",
        size_m: Vector3::new(1.47e-3, 0.4e-3, 0.4e-3),
        finest_m: 8.3e-6,
        power_w: 84.0,
        speed_m_s: 0.15,
        beam_m: [0.7e-3, 0.2e-3],
        fine_zone_m: [2.5e-4, 8e-5, 1e-4, 2.5e-4],
    };
    let cases: Vec<&Case> = match which {
        "al" => vec![&al],
        "ti" => vec![&ti],
        "counts" => vec![&al, &ti],
        other => {
            eprintln!("unknown case {other:?}: use al, ti or counts");
            std::process::exit(2);
        }
    };
    for c in cases {
        println!("== {}", c.name);
        let mut s = solver(c);
        let cfg = RefinementConfig {
            enabled: true,
            finest_spacing_m: c.finest_m,
            levels: 3,
            zones: zones(c, 3),
            reference_point_m: Vector3::new(c.beam_m[0], c.beam_m[1], c.size_m.z),
            velocity_m_s: Vector3::new(c.speed_m_s, 0.0, 0.0),
            interval_steps: 10,
            merge_hysteresis: 0.5,
            grading_width: 0.0,
            allow_molten: false,
        };
        let mut refiner = Refiner::for_solver(&cfg, &s).expect("refinement config");
        let t = Instant::now();
        let n_ref = refiner.add_refined_block(&mut s, &block(c)).expect("refined block");
        let setup_ref = t.elapsed().as_secs_f64();
        let mut u = solver(c);
        let n_uni = u.add_block(&block(c)).expect("uniform block");
        let vol_ref: f64 = (0..s.particles().len()).map(|i| s.particles().mass[i] / s.particles().density[i]).sum();
        let vol_uni: f64 = (0..u.particles().len()).map(|i| u.particles().mass[i] / u.particles().density[i]).sum();
        println!(
            "particles: uniform fine {n_uni}, refined {n_ref} ({:.2}x fewer; refined set-up {setup_ref:.2} s; volumes {:.4} vs {:.4} mm^3)",
            n_uni as f64 / n_ref as f64,
            vol_ref * 1e9,
            vol_uni * 1e9
        );
        if which == "counts" {
            continue;
        }
        let (w_r, sim_r, n_r, inter_r, list_r) = timed(s, Some(refiner), steps);
        println!(
            "refined: {steps} steps {w_r:.2} s wall, dt {:.3e} s -> {:.1} s wall per simulated ms; {n_r} particles, {inter_r} interacting pairs, {list_r} list entries",
            sim_r / steps as f64,
            w_r / sim_r * 1e-3
        );
        let (w_u, sim_u, n_u, inter_u, list_u) = timed(u, None, steps);
        println!(
            "uniform: {steps} steps {w_u:.2} s wall, dt {:.3e} s -> {:.1} s wall per simulated ms; {n_u} particles, {inter_u} interacting pairs, {list_u} list entries",
            sim_u / steps as f64,
            w_u / sim_u * 1e-3
        );
        println!(
            "speed-up refined vs uniform: {:.2}x measured; interacting-pair ratio {:.2}x, list-entry ratio {:.2}x",
            (w_u / sim_u) / (w_r / sim_r),
            inter_u as f64 / inter_r as f64,
            list_u as f64 / list_r as f64
        );
    }
}
