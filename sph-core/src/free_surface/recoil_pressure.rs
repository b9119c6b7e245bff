//! Recoil pressure of the evaporating surface, applied as a CSF volume force so
//! that its total on a flat surface is exactly p_r × area.
//!
//! f = −p_r(T) n̂ δ_s with p_r(T) = [`materials::MaterialModel::recoil_pressure_pa`]
//! and δ_i = 2|∇c_i|/P̄; with the inward area vector s_i = −n̂ δ_i = 2∇c_i/P̄,
//!
//! a_i = p_r(T_i) s_i / ρ_i,  F_i = m_i a_i = p_r(T_i) V_i s_i.
//!
//! # Why this form
//! Applying p_r × dx^(d−1) to detected surface particles makes the total force
//! depend on how many layers the detector flags and on the normal/area estimate
//! (the concern behind the "improved boundary condition" of the paper's
//! reference [2]). Here no flag is used: by the antisymmetry ∇_iW_ij = −∇_jW_ji
//! the sum Σ_i V_i ∇c_i over the particles near a flat surface reduces to the
//! kernel interaction across a plane inside the material, which is (A/2) P̄ for
//! any kernel, P̄ its lattice second moment (see [`InterfaceField`]). With uniform p_r the total force is therefore
//! p_r A whatever the spacing, the smoothing length or the surface layering
//! (tested at three resolutions to 2 %). The force is spread over the kernel
//! depth (≈ 2h) below the surface, as the CSF model spreads σκ.
//!
//! All non-wall particles receive it (solid ones are held by the solver).

use nalgebra::Vector3;
use rayon::prelude::*;

use super::interface_field::{FieldNeeds, InterfaceConfig, InterfaceField};
use crate::kernel::Kernel;
use crate::particles::ParticleFlags;
use crate::source::{Force, StepContext};

/// Adds the recoil acceleration from a computed field.
pub(crate) fn add_recoil<K: Kernel>(ctx: &StepContext<'_, K>, field: &InterfaceField, acc: &mut [Vector3<f64>]) {
    let p = ctx.particles;
    acc.par_iter_mut().enumerate().for_each(|(i, a)| {
        let g = field.inward_area_density[i];
        if p.flags[i].has(ParticleFlags::WALL) || g == Vector3::zeros() {
            return;
        }
        let pr = ctx.materials[p.material[i] as usize].model.recoil_pressure_pa(p.temperature[i]);
        *a += g * (pr / p.density[i]);
    });
}

/// Total recoil force Σ_i p_r(T_i) V_i s_i in N (N/m in 2D) from a computed
/// field: the number checked against p_r × area.
pub fn recoil_total_force_n<K: Kernel>(ctx: &StepContext<'_, K>, field: &InterfaceField) -> Vector3<f64> {
    let p = ctx.particles;
    let mut total = Vector3::zeros();
    for i in 0..p.len() {
        if p.flags[i].has(ParticleFlags::WALL) {
            continue;
        }
        let pr = ctx.materials[p.material[i] as usize].model.recoil_pressure_pa(p.temperature[i]);
        total += field.inward_area_density[i] * (pr * p.mass[i] / p.density[i]);
    }
    total
}

/// The recoil pressure as a [`Force`] (see the module docs).
///
/// ```
/// use sph_core::free_surface::RecoilPressure;
/// use sph_core::{Force, kernel::WendlandC2};
/// assert_eq!(Force::<WendlandC2>::name(&RecoilPressure::default()), "recoil-pressure");
/// ```
#[derive(Clone, Debug, Default)]
pub struct RecoilPressure {
    /// Normal parameters (only ∇c is used).
    pub interface: InterfaceConfig,
    field: InterfaceField,
}

impl RecoilPressure {
    /// A new term.
    pub fn new(interface: InterfaceConfig) -> Self {
        RecoilPressure { interface, field: InterfaceField::default() }
    }
    /// The field of the last call (diagnostics).
    pub fn field(&self) -> &InterfaceField {
        &self.field
    }
}

impl<K: Kernel> Force<K> for RecoilPressure {
    fn name(&self) -> &str {
        "recoil-pressure"
    }
    fn uses_colour_gradient(&self) -> bool {
        true // the interface field's first pass
    }
    fn accumulate(&mut self, ctx: &StepContext<'_, K>, acc: &mut [Vector3<f64>]) {
        self.field.compute_into(ctx, &self.interface, FieldNeeds::default());
        add_recoil(ctx, &self.field, acc);
    }
}
