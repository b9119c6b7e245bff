//! The between-steps refinement driver with a reusable workspace.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::config::{RefinementConfig, RefinementConfigError};
use super::merge::merge_into;
use super::split::{daughter_count, split_cubic};
use super::zones::RefinementZones;
use crate::domain::Domain;
use crate::geometry::{check_lattice_size, lattice_points};
use crate::kernel::{Dimension, Kernel};
use crate::particles::{ParticleFlags, ParticleInit, Particles, Phase};
use crate::solver::{BlockSpec, Solver};

/// What one [`Refiner::refine`] call did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RefineStats {
    /// Particles split (each into 2^d daughters).
    pub splits: usize,
    /// Groups of 2^d merged into one.
    pub merges: usize,
    /// Splits refused because the particle was mushy/liquid/vapour
    /// (with `allow_molten = false`): the zone is too small for the melt pool.
    pub refused_molten: usize,
    /// Splits refused because a daughter would leave the domain.
    pub refused_outside: usize,
    /// Particles after the call.
    pub particles: usize,
    /// Largest relative conservation residual of any single split or merge
    /// (mass, momentum and total energy Σ m (h + ½|v|²)).
    pub max_residual: f64,
    /// Passes run (each: classify, merge, split).
    pub passes: usize,
}

impl RefineStats {
    fn add(&mut self, o: &RefineStats) {
        self.splits += o.splits;
        self.merges += o.merges;
        self.refused_molten += o.refused_molten;
        self.refused_outside += o.refused_outside;
        self.max_residual = self.max_residual.max(o.max_residual);
        self.passes += o.passes;
        self.particles = o.particles;
    }
}

/// Why a refined block could not be added.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RefineError {
    /// The refinement configuration is unusable.
    #[error(transparent)]
    Config(#[from] RefinementConfigError),
    /// A block parameter is out of range.
    #[error("{field}: {problem}")]
    Block {
        /// Which parameter.
        field: String,
        /// What is wrong.
        problem: String,
    },
}

const NONE: u8 = 0;
const SPLIT: u8 = 1;
const MERGE: u8 = 2;
const REFUSED_MOLTEN: u8 = 3;

/// Reusable buffers of a [`Refiner`] (capacity kept between calls).
#[derive(Clone, Debug, Default)]
struct RefineWorkspace {
    action: Vec<u8>,
    level: Vec<u8>,
    grid: Vec<(u64, u32)>,
    h_new: Vec<f64>,
    keys: Vec<(u64, u32)>,
    remove: Vec<bool>,
    members: Vec<usize>,
}

/// Splits and merges particles between solver steps so that the lattice
/// spacing follows the moving [`RefinementZones`].
///
/// Rules (checked by the tests in `sph-core/tests/refinement_*.rs`):
/// * Only non-wall, non-fixed-temperature particles whose volume m/ρ is on the
///   hierarchy (dx_k^d within a factor 2^(±d/4)) take part; walls and
///   fixed-temperature blocks are refined once, in [`Refiner::add_refined_block`].
/// * Only **solid** particles split or merge (unless `allow_molten`): the solver
///   holds solid particles on their lattice sites, so splits land exactly on the
///   finer lattice and siblings stay exactly 2^d to a parent cell. Molten
///   particles that should split are counted in [`RefineStats::refused_molten`]
///   — make the zone enclose the melt pool with margin (the zone must reach the
///   material before it melts, i.e. extend ahead of the beam by at least the
///   feed distance per refinement interval plus a few spacings).
/// * Each split and merge conserves mass, momentum and Σ m (h + ½|v|²) to
///   round-off (residuals reported in [`RefineStats::max_residual`]); new
///   particles get fresh ids (ids stay unique); a split whose daughters would
///   leave the domain is refused.
/// * Merges run before splits, finest level first; passes repeat until nothing
///   changes (at most 2 × levels), so one call brings every particle to its
///   required level.
///
/// Allocation-free after warm-up except for the mask inside
/// [`Particles::retain`] when particles are removed by merging. The
/// classification runs in parallel (rayon); the splits and merges themselves
/// are sequential in index order (deterministic for any thread count).
#[derive(Clone, Debug)]
pub struct Refiner {
    zones: RefinementZones,
    ws: RefineWorkspace,
    totals: RefineStats,
    setup_first_id: Option<u64>,
}

impl Refiner {
    /// A refiner for `config` with h/dx = `smoothing_ratio` in `dim` dimensions.
    pub fn new(config: &RefinementConfig, smoothing_ratio: f64, dim: Dimension) -> Result<Self, RefinementConfigError> {
        Ok(Refiner {
            zones: RefinementZones::new(config, smoothing_ratio, dim)?,
            ws: RefineWorkspace::default(),
            totals: RefineStats::default(),
            setup_first_id: None,
        })
    }

    /// A refiner whose h/dx and dimension are the solver's. Create the solver
    /// with the finest spacing (its default h sets the neighbour skin and the
    /// lower bound of the cutoff).
    pub fn for_solver<K: Kernel>(config: &RefinementConfig, solver: &Solver<K>) -> Result<Self, RefinementConfigError> {
        Self::new(config, solver.smoothing_length_m() / solver.particle_spacing_m(), solver.config().domain.dim)
    }

    /// The zones and level hierarchy.
    pub fn zones(&self) -> &RefinementZones {
        &self.zones
    }

    /// Sum of all calls' statistics so far.
    pub fn totals(&self) -> &RefineStats {
        &self.totals
    }

    /// Calls [`refine`](Self::refine) when the solver's step count is a multiple
    /// of `interval_steps` (call after every step).
    pub fn after_step<K: Kernel>(&mut self, solver: &mut Solver<K>) -> Option<RefineStats> {
        if solver.step_count().is_multiple_of(self.zones.config().interval_steps) { Some(self.refine(solver)) } else { None }
    }

    /// Brings every particle of the solver to its required level at the
    /// solver's current time; recomputes T, f_l and phase and invalidates the
    /// neighbour lists only if something changed.
    pub fn refine<K: Kernel>(&mut self, solver: &mut Solver<K>) -> RefineStats {
        let time_s = solver.time_s();
        let mut stats = RefineStats { particles: solver.particles().len(), ..Default::default() };
        if !self.zones.config().enabled || self.classify(solver.particles(), time_s, false, &mut stats) == 0 {
            self.totals.add(&RefineStats { passes: 1, ..stats });
            return RefineStats { passes: 1, ..stats };
        }
        let domain = solver.config().domain.clone();
        let p = solver.particles_mut();
        self.run_passes(p, &domain, time_s, false, &mut stats);
        solver.update_thermodynamics();
        self.totals.add(&stats);
        stats
    }

    /// The same on a bare particle set (the caller recomputes T, f_l and phase).
    /// `setup = true` ignores the phase rule (initial refinement of a block).
    pub fn refine_particles(&mut self, p: &mut Particles, domain: &Domain, time_s: f64, setup: bool) -> RefineStats {
        let mut stats = RefineStats { particles: p.len(), ..Default::default() };
        if self.zones.config().enabled && self.classify(p, time_s, setup, &mut stats) > 0 {
            self.run_passes(p, domain, time_s, setup, &mut stats);
        } else {
            stats.passes = 1;
        }
        self.totals.add(&stats);
        stats
    }

    /// Fills `block` (shapes, material, temperature, velocity) at the coarsest
    /// spacing (lattice (i + ½) dx, mass ρ₀(T₀) dx^d as in
    /// [`Solver::add_block`]) and splits it down to the levels the zones require
    /// at the solver's time. Returns the number of particles after refinement
    /// that belong to the block.
    pub fn add_refined_block<K: Kernel>(&mut self, solver: &mut Solver<K>, block: &BlockSpec) -> Result<usize, RefineError> {
        let bad = |f: &str, m: String| RefineError::Block { field: f.into(), problem: m };
        let slot = solver
            .materials()
            .get(block.material as usize)
            .ok_or_else(|| bad("block.material", format!("no material with index {}", block.material)))?
            .clone();
        if !(block.temperature_k.is_finite() && block.temperature_k > 0.0) {
            return Err(bad("block.temperature_k", format!("must be positive, got {}", block.temperature_k)));
        }
        for (k, (_, s)) in block.shapes.iter().enumerate() {
            s.validate().map_err(|e| bad(&format!("block.shapes[{k}]"), e))?;
        }
        let dim = solver.config().domain.dim;
        if dim != self.zones.dim() {
            return Err(bad("refinement", "the refiner's dimension differs from the solver's".into()));
        }
        let top = self.zones.levels() - 1;
        let dx = self.zones.spacing_m(top);
        check_lattice_size(dim, dx, &block.shapes, solver.particles().len()).map_err(|e| bad("block.shapes", e))?;
        let pts = lattice_points(dim, dx, &block.shapes);
        let domain = solver.config().domain.clone();
        if let Some(x) = pts.iter().find(|x| !domain.contains(x)) {
            return Err(bad("block.shapes", format!("particle at ({}, {}, {}) m lies outside the domain", x.x, x.y, x.z)));
        }
        let rho = slot.reference_density_kg_m3(block.temperature_k);
        let vol = dx.powi(dim.as_usize() as i32);
        let h = slot.model.specific_enthalpy_j_kg(block.temperature_k);
        let mut flags = ParticleFlags::default();
        flags.set(ParticleFlags::WALL, block.wall);
        flags.set(ParticleFlags::FIXED_TEMPERATURE, block.fixed_temperature);
        let first_id = solver.particles().next_id();
        let time_s = solver.time_s();
        {
            let p = solver.particles_mut();
            for x in &pts {
                p.push(ParticleInit {
                    position: domain.wrap(*x),
                    velocity: if block.wall { Vector3::zeros() } else { block.velocity_m_s },
                    mass_kg: rho * vol,
                    density_kg_m3: rho,
                    enthalpy_j_kg: h,
                    material: block.material,
                    smoothing_length_m: self.zones.smoothing_length_m(top),
                    flags,
                });
            }
        }
        solver.update_thermodynamics();
        // Set-up refinement: walls and fixed-temperature blocks are refined
        // once here (they stay at their level afterwards) and the phase rule
        // does not apply. Only the new particles are touched.
        {
            let p = solver.particles_mut();
            self.setup_first_id = Some(first_id);
            self.refine_particles(p, &domain, time_s, true);
            self.setup_first_id = None;
            solver.update_thermodynamics();
        }
        Ok(solver.particles().id.iter().filter(|&&id| id >= first_id).count())
    }

    fn eligible(&self, p: &Particles, i: usize, setup: bool) -> Option<usize> {
        let f = p.flags[i];
        if !setup && (f.has(ParticleFlags::WALL) || f.has(ParticleFlags::FIXED_TEMPERATURE)) {
            return None;
        }
        self.zones.level_of_volume(p.mass[i] / p.density[i])
    }

    /// Fills `ws.action`; returns the number of particles with an action.
    fn classify(&mut self, p: &Particles, time_s: f64, setup: bool, stats: &mut RefineStats) -> usize {
        let allow_molten = setup || self.zones.config().allow_molten;
        let n = p.len();
        self.ws.action.clear();
        self.ws.action.resize(n, NONE);
        let mut action = std::mem::take(&mut self.ws.action);
        let this = &*self;
        let first_id = self.setup_first_id.unwrap_or(0);
        action.par_iter_mut().enumerate().for_each(|(i, a)| {
            if p.id[i] < first_id {
                return;
            }
            let Some(level) = this.eligible(p, i, setup) else {
                return;
            };
            let solid = p.phase[i] == Phase::Solid;
            let x = &p.position[i];
            if this.zones.must_split(x, level, time_s) {
                *a = if solid || allow_molten { SPLIT } else { REFUSED_MOLTEN };
            } else if (solid || allow_molten) && level + 1 < this.zones.levels() {
                let parent = this.zones.site(this.zones.cell_index(x, level + 1), level + 1);
                if this.zones.may_merge(&parent, level, time_s) {
                    *a = MERGE;
                }
            }
        });
        let mut count = 0;
        for &a in &action {
            match a {
                SPLIT | MERGE => count += 1,
                _ => {}
            }
        }
        stats.refused_molten = action.iter().filter(|&&a| a == REFUSED_MOLTEN).count();
        self.ws.action = action;
        count
    }

    fn run_passes(&mut self, p: &mut Particles, domain: &Domain, time_s: f64, setup: bool, stats: &mut RefineStats) {
        let max_passes = 2 * self.zones.levels();
        let mut any = false;
        loop {
            stats.passes += 1;
            let changed = self.apply(p, domain, stats);
            any |= changed;
            stats.particles = p.len();
            if !changed || stats.passes >= max_passes {
                break;
            }
            if self.classify(p, time_s, setup, stats) == 0 {
                break;
            }
        }
        if any || setup {
            self.grade(p, domain);
        }
    }

    /// Sets every managed particle's smoothing length: h_k on level k, graded
    /// towards h_{k+1} within `grading_width` coarser spacings of the nearest
    /// coarser particle (see [`RefinementConfig::grading_width`]).
    /// Cell grid over the coarser particles (sorted keys, binary search), parallel.
    pub fn grade(&mut self, p: &mut Particles, domain: &Domain) {
        let z = &self.zones;
        let levels = z.levels();
        let w = z.config().grading_width;
        let n = p.len();
        let ws = &mut self.ws;
        ws.level.clear();
        ws.level.extend((0..n).map(|i| z.level_of_volume(p.mass[i] / p.density[i]).map_or(u8::MAX, |k| k as u8)));
        ws.h_new.clear();
        ws.h_new.extend(
            (0..n).map(|i| if ws.level[i] == u8::MAX { p.smoothing_length[i] } else { z.smoothing_length_m(ws.level[i] as usize) }),
        );
        if w > 0.0 {
            let d = z.dim().as_usize();
            for k in 0..levels - 1 {
                let dxc = z.spacing_m(k + 1);
                let r0 = 0.75 * dxc;
                let reach = r0 + w * dxc;
                // Grid of cell size ≥ reach (periodic axes: a whole number of cells).
                let mut cell = [reach; 3];
                let mut ncell = [i64::MAX; 3];
                for a in 0..d {
                    if domain.periodic[a] {
                        let l = domain.max_m[a] - domain.min_m[a];
                        let m = ((l / reach).floor() as i64).max(1);
                        cell[a] = l / m as f64;
                        ncell[a] = m;
                    }
                }
                let key_of = |c: [i64; 3]| -> u64 { c.iter().fold(0u64, |acc, &v| acc << 21 | ((v + (1 << 20)) as u64 & 0x1F_FFFF)) };
                let index_of = |x: &Vector3<f64>| -> [i64; 3] {
                    let mut c = [0i64; 3];
                    for a in 0..d {
                        c[a] = ((x[a] - domain.min_m[a]) / cell[a]).floor() as i64;
                    }
                    c
                };
                ws.grid.clear();
                for i in 0..n {
                    let l = ws.level[i];
                    if l != u8::MAX && (l as usize) > k {
                        ws.grid.push((key_of(index_of(&p.position[i])), i as u32));
                    }
                }
                if ws.grid.is_empty() {
                    continue;
                }
                ws.grid.par_sort_unstable();
                let grid = &ws.grid;
                let level = &ws.level;
                let pos = &p.position;
                let hk = z.smoothing_length_m(k);
                let range: [i64; 3] = std::array::from_fn(|a| if a < d { 1 } else { 0 });
                ws.h_new.par_iter_mut().enumerate().for_each(|(i, h)| {
                    if level[i] as usize != k {
                        return;
                    }
                    let c = index_of(&pos[i]);
                    let mut best = f64::INFINITY;
                    for dz in -range[2]..=range[2] {
                        for dy in -range[1]..=range[1] {
                            for dx in -range[0]..=range[0] {
                                let mut q = [c[0] + dx, c[1] + dy, c[2] + dz];
                                for a in 0..d {
                                    if domain.periodic[a] {
                                        q[a] = q[a].rem_euclid(ncell[a]);
                                    }
                                }
                                let key = key_of(q);
                                let start = grid.partition_point(|e| e.0 < key);
                                for e in grid[start..].iter().take_while(|e| e.0 == key) {
                                    let r = domain.min_image(pos[i] - pos[e.1 as usize]).norm();
                                    best = best.min(r);
                                }
                            }
                        }
                    }
                    if best < reach {
                        let t = (1.0 - (best - r0) / (w * dxc)).clamp(0.0, 1.0);
                        *h = hk * (1.0 + t * t * (3.0 - 2.0 * t));
                    }
                });
            }
        }
        p.smoothing_length.copy_from_slice(&ws.h_new);
    }

    /// Merges then splits according to `ws.action`; returns whether anything changed.
    fn apply(&mut self, p: &mut Particles, domain: &Domain, stats: &mut RefineStats) -> bool {
        let dim = self.zones.dim();
        let d = dim.as_usize();
        let nd = daughter_count(dim);
        let n0 = p.len();
        let ratio = self.zones.smoothing_length_m(0) / self.zones.spacing_m(0);
        let mut changed = false;
        // --- merges: group candidates by (level, parent cell) ---
        self.ws.keys.clear();
        for i in 0..n0 {
            if self.ws.action[i] != MERGE {
                continue;
            }
            let Some(level) = self.zones.level_of_volume(p.mass[i] / p.density[i]) else { continue };
            let c = self.zones.cell_index(&p.position[i], level + 1);
            if c.iter().any(|&v| v.unsigned_abs() >= 1 << 19) {
                continue;
            }
            let mut key = level as u64;
            for v in c {
                key = key << 20 | (v + (1 << 19)) as u64;
            }
            self.ws.keys.push((key, i as u32));
        }
        self.ws.keys.par_sort_unstable();
        self.ws.remove.clear();
        self.ws.remove.resize(n0, false);
        let mut s = 0;
        while s < self.ws.keys.len() {
            let mut e = s + 1;
            while e < self.ws.keys.len() && self.ws.keys[e].0 == self.ws.keys[s].0 {
                e += 1;
            }
            if e - s == nd {
                self.ws.members.clear();
                self.ws.members.extend(self.ws.keys[s..e].iter().map(|&(_, i)| i as usize));
                let m0 = self.ws.members[0];
                let level = self.zones.level_of_volume(p.mass[m0] / p.density[m0]).unwrap_or(0);
                let parent = self.zones.site(self.zones.cell_index(&p.position[m0], level + 1), level + 1);
                let mut octants = 0u32;
                let mut same = true;
                for &i in &self.ws.members {
                    let mut o = 0;
                    for a in 0..d {
                        if p.position[i][a] > parent[a] {
                            o |= 1 << a;
                        }
                    }
                    octants |= 1 << o;
                    same &= p.material[i] == p.material[m0] && p.flags[i] == p.flags[m0];
                }
                if same && octants == (1u32 << nd) - 1 {
                    let r = merge_into(p, &self.ws.members, ratio, d);
                    stats.max_residual = stats.max_residual.max(r.mass).max(r.momentum).max(r.energy);
                    for &i in &self.ws.members[1..] {
                        self.ws.remove[i] = true;
                    }
                    stats.merges += 1;
                    changed = true;
                }
            }
            s = e;
        }
        // --- splits (slots < n0 untouched by merges) ---
        for i in 0..n0 {
            if self.ws.action[i] != SPLIT {
                continue;
            }
            let Some(level) = self.zones.level_of_volume(p.mass[i] / p.density[i]) else { continue };
            let (m, mv, e) = (p.mass[i], p.velocity[i] * p.mass[i], p.mass[i] * (p.enthalpy[i] + 0.5 * p.velocity[i].norm_squared()));
            let first_new = p.len();
            match split_cubic(p, i, self.zones.spacing_m(level), domain) {
                Ok(()) => {
                    let (mut m2, mut mv2, mut e2) = (p.mass[i], p.velocity[i] * p.mass[i], 0.0);
                    e2 += p.mass[i] * (p.enthalpy[i] + 0.5 * p.velocity[i].norm_squared());
                    for j in first_new..p.len() {
                        m2 += p.mass[j];
                        mv2 += p.velocity[j] * p.mass[j];
                        e2 += p.mass[j] * (p.enthalpy[j] + 0.5 * p.velocity[j].norm_squared());
                    }
                    let mom = if mv.norm() > 0.0 { (mv2 - mv).norm() / mv.norm() } else { mv2.norm() };
                    let en = if e != 0.0 { ((e2 - e) / e).abs() } else { e2.abs() };
                    stats.max_residual = stats.max_residual.max(((m2 - m) / m).abs()).max(mom).max(en);
                    stats.splits += 1;
                    changed = true;
                }
                Err(_) => stats.refused_outside += 1,
            }
        }
        if self.ws.remove.iter().any(|&r| r) {
            self.ws.remove.resize(p.len(), false);
            let remove = &self.ws.remove;
            p.retain(|i, _| !remove[i]);
        }
        changed
    }
}
