//! Built-in materials: pure aluminium, AlMg3 (AA5754) and Ti-6Al-4V.
//!
//! Every constant cites its source; tags follow `shared/reference/materials.md`:
//! **[V]** checked in the cited source, **[R]** from the named source but not
//! checked (provisional), **[D]** derived from the others. Any value can be
//! overridden by writing the material to TOML
//! (`weld-app materials show NAME --toml`), editing it and loading the file.

mod almg3;
mod aluminium;
mod ti6al4v;

pub use almg3::{almg3, almg3_data};
pub use aluminium::{aluminium, aluminium_data};
pub use ti6al4v::{ti6al4v, ti6al4v_data};

/// Names of the built-ins, as accepted by the registry (aliases in
/// [`crate::MaterialRegistry::with_builtins`]).
pub const BUILTIN_NAMES: &[&str] = &["Al", "AlMg3", "Ti6Al4V"];

/// `n` temperatures evenly spaced over [a, b] (for sampling formulas).
pub(crate) fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect()
}
