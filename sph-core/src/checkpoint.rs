//! Bit-exact checkpoints: the particle state, the clock and the positions the
//! neighbour lists were last built from, in a small binary format (little-endian
//! f64 bit patterns), so that a restart reproduces the uninterrupted run bit for
//! bit: the lists are rebuilt from those positions, in the same order, and the
//! next rebuild comes at the same step.
//!
//! Layout: `b"KHSPHCK3"`, u64 step, f64 time_s, f64 heat_input_j, u64 next_id,
//! u64 n, then per particle: id u64, position 3×f64, velocity 3×f64, mass,
//! density, pressure, enthalpy (f64), material u16, smoothing length f64, flags u8,
//! deviatoric stress 6×f64 (xx, yy, zz, xy, xz, yz; the elastic solid); then u64 m
//! (n when the lists are current, 0 when they are to be rebuilt on the next step)
//! and m list-build positions 3×f64.
//! Temperature, liquid fraction and phase are recomputed from h. Older files are
//! still read (lists rebuilt from the restored positions: the restart then agrees
//! to round-off, not bit for bit): `b"KHSPHCK2"` (no list positions) and
//! `b"KHSPHCK1"` (no stress either, S = 0).
//!
//! ```
//! use sph_core::checkpoint::{read_checkpoint, write_checkpoint};
//! # use sph_core::{Solver, SolverConfig, MaterialSlot, TaitEos, BlockSpec, Domain};
//! # use sph_core::kernel::{WendlandC2, Dimension};
//! # use sph_core::geometry::{Shape, ShapeOp};
//! # use sph_core::nalgebra::Vector3;
//! # let make = || {
//! #   let al = materials::MaterialRegistry::with_builtins().get("Al").unwrap();
//! #   let mut cfg = SolverConfig::new(Domain::new(Dimension::Two, Vector3::zeros(), Vector3::new(1e-3, 1e-3, 0.0)));
//! #   cfg.fluid = false;
//! #   let mut s = Solver::new(WendlandC2, cfg, vec![MaterialSlot { model: al, eos: TaitEos::default() }], 1e-4, 1.3).unwrap();
//! #   s.add_block(&BlockSpec { material: 0, shapes: vec![(ShapeOp::Fill, Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::new(1e-3, 1e-3, 0.0) })],
//! #       temperature_k: 300.0, velocity_m_s: Vector3::zeros(), wall: false, fixed_temperature: false }).unwrap();
//! #   s };
//! let mut a = make();
//! a.step().unwrap();
//! let mut bytes = Vec::new();
//! write_checkpoint(&a, &mut bytes).unwrap();
//! let mut b = make();
//! read_checkpoint(&mut b, &mut bytes.as_slice()).unwrap();
//! assert_eq!(a.particles().enthalpy, b.particles().enthalpy);
//! ```

use std::io::{self, Read, Write};

use nalgebra::Vector3;

use crate::kernel::Kernel;
use crate::particles::{ParticleFlags, ParticleInit, Particles};
use crate::solver::Solver;
use crate::symmetric_tensor::SymmetricTensor3;

const MAGIC: &[u8; 8] = b"KHSPHCK3";
/// The format before the list-build positions.
const MAGIC_V2: &[u8; 8] = b"KHSPHCK2";
/// The format before the deviatoric stress.
const MAGIC_V1: &[u8; 8] = b"KHSPHCK1";

/// Why a checkpoint could not be read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// Read failure (including a truncated file).
    #[error("checkpoint read failed: {0}")]
    Io(#[from] io::Error),
    /// Not a checkpoint of this format.
    #[error("not a Keyhole SPH checkpoint (bad magic bytes)")]
    BadMagic,
    /// The list-build positions do not match the particle count.
    #[error("checkpoint holds {found} neighbour-list positions for {particles} particles (expected 0 or {particles})")]
    ListPositions {
        /// Positions stored.
        found: u64,
        /// Particles stored.
        particles: usize,
    },
    /// A particle refers to a material the solver does not have.
    #[error("checkpoint particle {id} uses material {material}, but the case defines only {available} materials")]
    Material {
        /// Particle id.
        id: u64,
        /// Its material index.
        material: u16,
        /// Materials in the solver.
        available: usize,
    },
}

fn f(w: &mut impl Write, v: f64) -> io::Result<()> {
    w.write_all(&v.to_bits().to_le_bytes())
}
fn u(w: &mut impl Write, v: u64) -> io::Result<()> {
    w.write_all(&v.to_le_bytes())
}
fn rf(r: &mut impl Read) -> io::Result<f64> {
    Ok(f64::from_bits(ru(r)?))
}
fn ru(r: &mut impl Read) -> io::Result<u64> {
    let mut b = [0u8; 8];
    r.read_exact(&mut b)?;
    Ok(u64::from_le_bytes(b))
}
fn rv(r: &mut impl Read) -> io::Result<Vector3<f64>> {
    Ok(Vector3::new(rf(r)?, rf(r)?, rf(r)?))
}

/// Writes the solver state.
pub fn write_checkpoint<K: Kernel>(solver: &Solver<K>, w: &mut impl Write) -> io::Result<()> {
    let p = solver.particles();
    w.write_all(MAGIC)?;
    u(w, solver.step_count())?;
    f(w, solver.time_s())?;
    f(w, solver.heat_input_j())?;
    u(w, p.next_id())?;
    u(w, p.len() as u64)?;
    for i in 0..p.len() {
        u(w, p.id[i])?;
        for v in [p.position[i], p.velocity[i]] {
            for c in v.iter() {
                f(w, *c)?;
            }
        }
        for v in [p.mass[i], p.density[i], p.pressure[i], p.enthalpy[i]] {
            f(w, v)?;
        }
        w.write_all(&p.material[i].to_le_bytes())?;
        f(w, p.smoothing_length[i])?;
        w.write_all(&[p.flags[i].0])?;
        for c in p.deviatoric_stress[i].components() {
            f(w, c)?;
        }
    }
    let nb = solver.neighbours();
    let reference = if nb.is_valid_for(p.len()) { nb.reference_positions() } else { &[] };
    u(w, reference.len() as u64)?;
    for x in reference {
        for c in x.iter() {
            f(w, *c)?;
        }
    }
    Ok(())
}

/// Replaces the solver's particles and clock with a checkpoint's. The solver
/// must have been built from the same case (materials, kernel, configuration).
pub fn read_checkpoint<K: Kernel>(solver: &mut Solver<K>, r: &mut impl Read) -> Result<(), CheckpointError> {
    let mut magic = [0u8; 8];
    r.read_exact(&mut magic)?;
    let (with_stress, with_lists) = match &magic {
        m if m == MAGIC => (true, true),
        m if m == MAGIC_V2 => (true, false),
        m if m == MAGIC_V1 => (false, false),
        _ => return Err(CheckpointError::BadMagic),
    };
    let step = ru(r)?;
    let time_s = rf(r)?;
    let heat_input_j = rf(r)?;
    let next_id = ru(r)?;
    let n = ru(r)? as usize;
    let available = solver.materials().len();
    let mut p = Particles::default();
    let mut pressures = Vec::with_capacity(n.min(1 << 24));
    let mut stresses = Vec::with_capacity(if with_stress { n.min(1 << 24) } else { 0 });
    for _ in 0..n {
        let id = ru(r)?;
        let position = rv(r)?;
        let velocity = rv(r)?;
        let (mass_kg, density_kg_m3, pressure, enthalpy_j_kg) = (rf(r)?, rf(r)?, rf(r)?, rf(r)?);
        let mut m = [0u8; 2];
        r.read_exact(&mut m)?;
        let material = u16::from_le_bytes(m);
        if material as usize >= available {
            return Err(CheckpointError::Material { id, material, available });
        }
        let smoothing_length_m = rf(r)?;
        let mut fl = [0u8; 1];
        r.read_exact(&mut fl)?;
        if with_stress {
            stresses.push(SymmetricTensor3::from_components([rf(r)?, rf(r)?, rf(r)?, rf(r)?, rf(r)?, rf(r)?]));
        }
        p.push_with_id(
            id,
            ParticleInit {
                position,
                velocity,
                mass_kg,
                density_kg_m3,
                enthalpy_j_kg,
                material,
                smoothing_length_m,
                flags: ParticleFlags(fl[0]),
            },
        );
        pressures.push(pressure);
    }
    p.set_next_id(next_id);
    if with_stress {
        p.deviatoric_stress = stresses;
    }
    let mut reference = Vec::new();
    if with_lists {
        let m = ru(r)?;
        if m != 0 && m != n as u64 {
            return Err(CheckpointError::ListPositions { found: m, particles: n });
        }
        reference.reserve(m as usize);
        for _ in 0..m {
            reference.push(rv(r)?);
        }
    }
    *solver.particles_mut() = p;
    solver.update_thermodynamics();
    // Wall pressures are extrapolated each step; restore the stored values anyway.
    solver.particles_mut().pressure.copy_from_slice(&pressures);
    // Last: `particles_mut` invalidates the lists.
    if !reference.is_empty() {
        solver.restore_neighbour_lists(&reference);
    }
    solver.set_clock(time_s, step, heat_input_j);
    Ok(())
}
