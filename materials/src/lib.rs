//! # materials — temperature-dependent material models for laser welding
//!
//! One material model, read by both the SPH melt-pool solver (thermal and fluid
//! properties, phase change, evaporation) and the ray tracer (optical constants).
//!
//! ## Model
//! All quantities SI (K, kg/m³, W/(m K), J/(kg K), Pa s, N/m, Pa, m).
//! * **Enthalpy method**: h(T) = ∫ c_p dT + L_f φ(T), φ rising linearly from 0 at
//!   T_s to 1 at T_l; T(h) is its exact inverse ([`EnthalpyTable`]) and the
//!   liquid fraction f_l(h) = φ(T(h)).
//! * **Saturation pressure** (Clausius–Clapeyron, anchored at T_b, 1 atm):
//!   p_sat(T) = 101 325 Pa · exp[(M L_v / R)(1/T_b − 1/T)].
//! * **Recoil pressure** p_r = β p_sat, β = 0.54 by default (Anisimov/Knight).
//! * **Evaporation** (Hertz–Knudsen–Langmuir): j = (1 − β_r) p_sat √(M/(2π R T)),
//!   (1 − β_r) = 0.82 by default, heat flux q_r = j L_v.
//! * **Optics**: complex refractive index n + ik (k > 0) per state, interpolated
//!   linearly in wavelength, or a fixed absorptance override.
//!
//! ## Entry points
//! * [`MaterialModel`] — the trait every material implements (write your own!).
//! * [`Material`] / [`MaterialData`] — the tabulated model behind the built-ins
//!   and TOML files; [`Curve`] — constant or piecewise-linear property.
//! * [`builtin`] — `Al`, `AlMg3`, `Ti6Al4V`, every value with its source.
//! * [`load_material_file`], [`parse_material_toml`], [`to_toml`] — TOML files.
//! * [`MaterialRegistry`], [`MaterialSpec`] — lookup by name for case files.
//!
//! ```
//! use materials::{MaterialRegistry, MaterialModel};
//! let al = MaterialRegistry::with_builtins().get("Al").unwrap();
//! let p_r = al.recoil_pressure_pa(al.boiling_k());
//! assert!((p_r - 0.54 * 101_325.0).abs() < 1e-6);
//! ```

#![warn(missing_docs)]

pub use nalgebra;
pub use nalgebra::Complex;

pub mod builtin;
mod curve;
mod enthalpy;
mod error;
pub mod evaporation;
mod file;
mod model;
mod registry;
mod tabulated;

pub use curve::Curve;
pub use enthalpy::EnthalpyTable;
pub use error::MaterialError;
pub use file::{load_material_file, parse_material_toml, to_toml};
pub use model::{
    ATMOSPHERIC_PRESSURE_PA, DEFAULT_EVAPORATION_FLUX_FACTOR, DEFAULT_RECOIL_COEFFICIENT, GAS_CONSTANT_J_MOL_K, MaterialModel, OpticalState,
};
pub use registry::{MaterialRegistry, MaterialSpec};
pub use tabulated::{ENTHALPY_ZERO_K, Material, MaterialData, OPTICAL_EXTRAPOLATION, OpticalData, REQUIRED_FIELDS};
