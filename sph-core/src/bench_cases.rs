//! The two throughput set-ups of issue 5 ("Performance"), shared by the criterion
//! bench (`cargo bench -p sph-core --bench sph_step`) and `weld-app bench`:
//!
//! * [`dam_break`]: a 3D water column (n × n × 2n particles) in a tank with three
//!   wall layers, fluid only (no heat), Tait EOS with c₀ = 40 m/s;
//! * [`heated_block`]: an n³ block of liquid aluminium (built-in `Al` at 1000 K,
//!   tabulated properties) periodic in x and y on a wall floor, gravity, fluid +
//!   heat conduction + a 200 W Gaussian volume source.
//!
//! Both use Wendland C2 with h/dx = 1.3. [`measure`] steps a solver on a rayon
//! pool of a given size and reports particle-steps per second per core and the
//! share of the step time spent in the neighbour search.
//!
//! ```
//! use sph_core::bench_cases::{heated_block, measure};
//! let mut s = heated_block(1000).unwrap(); // 10³ particles + the floor
//! let r = measure(&mut s, 1, 3, 1).unwrap();
//! assert_eq!(r.steps, 3);
//! assert!(r.particle_steps_per_s_per_core > 0.0);
//! assert!((0.0..=1.0).contains(&r.neighbour_share));
//! ```

use std::sync::Arc;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::geometry::{Shape, ShapeOp};
use crate::heat_source::GaussianVolumeSource;
use crate::kernel::{Dimension, WendlandC2};
use crate::solver::{BlockSpec, MaterialSlot, SetupError, Solver, StepError};
use crate::validation::ConstantMaterial;
use crate::{Domain, SolverConfig, TaitEos};

/// Particles per edge n with n³ ≈ `particles` (at least 2).
fn edge(particles: f64) -> usize {
    (particles.cbrt().round() as usize).max(2)
}

fn block(material: u16, shapes: Vec<(ShapeOp, Shape)>, temperature_k: f64, wall: bool) -> BlockSpec {
    BlockSpec { material, shapes, temperature_k, velocity_m_s: Vector3::zeros(), wall, fixed_temperature: false }
}

/// 3D dam break with about `fluid_particles` fluid particles: an n × n × 2n
/// column (2n³ ≈ `fluid_particles`) of width 0.36 m (dx = 0.36 m / n) at one end
/// of a 1.0 × 0.36 × 1.0 m tank with three wall layers; fluid only, gravity.
/// `dam_break(93_312)` is the 36 × 36 × 72 column of the README figures.
pub fn dam_break(fluid_particles: usize) -> Result<Solver<WendlandC2>, SetupError> {
    let n = edge(fluid_particles as f64 / 2.0);
    let (w, h, l) = (0.36, 0.72, 1.0);
    let dx = w / n as f64;
    let t = 3.0 * dx;
    let domain = Domain::new(Dimension::Three, Vector3::repeat(-t - dx), Vector3::new(l + t + dx, w + t + dx, 2.0));
    let mut cfg = SolverConfig::new(domain);
    cfg.heat = false;
    cfg.gravity_m_s2 = Vector3::new(0.0, 0.0, -9.81);
    let eos = TaitEos { sound_speed_m_s: 40.0, gamma: 7.0, reference_density_kg_m3: Some(1000.0) };
    let slot = MaterialSlot { model: Arc::new(ConstantMaterial::liquid(1000.0, 1e-3)), eos };
    let mut s = Solver::new(WendlandC2, cfg, vec![slot], dx, 1.3)?;
    let column = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(w, w, h) };
    let tank = Shape::Box { min_m: Vector3::repeat(-t), max_m: Vector3::new(l + t, w + t, 1.0) };
    let inner = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(l, w, 1.0) };
    s.add_block(&block(0, vec![(ShapeOp::Fill, column)], 293.0, false))?;
    s.add_block(&block(0, vec![(ShapeOp::Fill, tank), (ShapeOp::Subtract, inner)], 293.0, true))?;
    Ok(s)
}

/// Heated block with about `particles` non-wall particles: n³ liquid-aluminium
/// particles (built-in `Al` at 1000 K, dx = 20 µm) periodic in x and y on a
/// three-layer wall floor, gravity, a 200 W Gaussian volume source of radius 5 dx
/// at 0.8 of the height. `heated_block(97_336)` is the 46³ block of the README.
pub fn heated_block(particles: usize) -> Result<Solver<WendlandC2>, SetupError> {
    let n = edge(particles as f64);
    let dx = 2e-5;
    let l = n as f64 * dx;
    let t = 3.0 * dx;
    let mut domain = Domain::new(Dimension::Three, Vector3::new(0.0, 0.0, -t - dx), Vector3::new(l, l, 2.0 * l));
    domain.periodic = [true, true, false];
    let mut cfg = SolverConfig::new(domain);
    cfg.gravity_m_s2 = Vector3::new(0.0, 0.0, -9.81);
    let al = materials::MaterialRegistry::with_builtins()
        .get("Al")
        .map_err(|e| SetupError::Invalid { field: "material".into(), problem: e.to_string() })?;
    let slot = MaterialSlot { model: al, eos: TaitEos { sound_speed_m_s: 10.0, gamma: 7.0, reference_density_kg_m3: None } };
    let mut s = Solver::new(WendlandC2, cfg, vec![slot], dx, 1.3)?;
    let body = Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(l, l, l) };
    let floor = Shape::Box { min_m: Vector3::new(0.0, 0.0, -t), max_m: Vector3::new(l, l, 0.0) };
    s.add_block(&block(0, vec![(ShapeOp::Fill, body)], 1000.0, false))?;
    s.add_block(&block(0, vec![(ShapeOp::Fill, floor)], 1000.0, true))?;
    s.add_heat_source(Box::new(GaussianVolumeSource::new(200.0, 5.0 * dx, Vector3::new(0.5 * l, 0.5 * l, 0.8 * l), Vector3::zeros())));
    Ok(s)
}

/// Throughput of [`measure`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchReport {
    /// All particles (walls included).
    pub particles: usize,
    /// Non-wall particles.
    pub fluid_particles: usize,
    /// Threads of the rayon pool.
    pub threads: usize,
    /// Timed steps.
    pub steps: u64,
    /// Wall-clock seconds of the timed steps.
    pub wall_s: f64,
    /// Wall-clock seconds per step.
    pub s_per_step: f64,
    /// particles · steps / (wall · threads), all particles counted.
    pub particle_steps_per_s_per_core: f64,
    /// As above with the non-wall particles only.
    pub fluid_particle_steps_per_s_per_core: f64,
    /// CPU seconds of the whole process (all threads) during the timed steps, from
    /// `/proc/self/stat` (Linux, 10 ms resolution; `None` elsewhere). Robust to
    /// other jobs on the machine, unlike the wall clock.
    pub cpu_s: Option<f64>,
    /// particles · steps / CPU seconds, all particles counted.
    pub particle_steps_per_cpu_s: Option<f64>,
    /// Share of the step time spent in the neighbour search (list updates and rebuilds).
    pub neighbour_share: f64,
    /// Neighbour-list rebuilds during the timed steps.
    pub neighbour_rebuilds: u64,
    /// Wall-clock seconds of one full neighbour-list build of the final state
    /// (timed separately: short runs often see no rebuild; the lists are rebuilt
    /// when the two largest displacements sum to more than the skin).
    pub rebuild_s: f64,
}

/// Why [`measure`] failed.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The rayon pool could not be built.
    #[error("cannot build a rayon pool of {threads} threads: {message}")]
    Pool {
        /// Requested threads.
        threads: usize,
        /// rayon's message.
        message: String,
    },
    /// A step failed.
    #[error(transparent)]
    Step(#[from] StepError),
}

/// Runs `warm_up` untimed and then `steps` timed steps of `solver` on a rayon
/// pool of `threads` threads (0: rayon's default) and reports the throughput.
pub fn measure<K: crate::Kernel>(solver: &mut Solver<K>, threads: usize, steps: u64, warm_up: u64) -> Result<BenchReport, BenchError> {
    let pool =
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| BenchError::Pool { threads, message: e.to_string() })?;
    let threads = pool.current_num_threads();
    pool.install(|| -> Result<BenchReport, BenchError> {
        for _ in 0..warm_up {
            solver.step()?;
        }
        let (nb0, rb0) = (solver.neighbour_search_time_s(), solver.neighbours().rebuild_count());
        let cpu0 = process_cpu_s();
        let t0 = std::time::Instant::now();
        for _ in 0..steps {
            solver.step()?;
        }
        let wall_s = t0.elapsed().as_secs_f64();
        let cpu_s = process_cpu_s().zip(cpu0).map(|(b, a)| b - a);
        let p = solver.particles();
        let particles = p.len();
        let fluid_particles = (0..particles).filter(|&i| !p.is_wall(i)).count();
        let per_core = |n: usize| if wall_s > 0.0 { n as f64 * steps as f64 / (wall_s * threads as f64) } else { 0.0 };
        let nb = solver.neighbour_search_time_s() - nb0;
        let mut fresh = crate::NeighbourSearch::new(solver.neighbours().skin_m());
        let t1 = std::time::Instant::now();
        fresh.update_for_particles(&solver.config().domain, solver.particles(), solver.kernel().support_factor());
        let rebuild_s = t1.elapsed().as_secs_f64();
        Ok(BenchReport {
            particles,
            fluid_particles,
            threads,
            steps,
            wall_s,
            s_per_step: if steps > 0 { wall_s / steps as f64 } else { 0.0 },
            particle_steps_per_s_per_core: per_core(particles),
            fluid_particle_steps_per_s_per_core: per_core(fluid_particles),
            cpu_s,
            particle_steps_per_cpu_s: cpu_s.filter(|&c| c > 0.0).map(|c| particles as f64 * steps as f64 / c),
            neighbour_share: if wall_s > 0.0 { (nb / wall_s).clamp(0.0, 1.0) } else { 0.0 },
            neighbour_rebuilds: solver.neighbours().rebuild_count() - rb0,
            rebuild_s,
        })
    })
}

/// User + system CPU seconds of this process (all threads) from `/proc/self/stat`
/// (fields 14 and 15 in clock ticks of 1/100 s); `None` where it cannot be read.
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) is in parentheses and may hold spaces.
    let rest = &stat[stat.rfind(')')? + 1..];
    let mut fields = rest.split_whitespace();
    // `rest` starts at field 3: utime is field 14, stime 15.
    let utime: f64 = fields.nth(11)?.parse().ok()?;
    let stime: f64 = fields.next()?.parse().ok()?;
    Some((utime + stime) / 100.0)
}
