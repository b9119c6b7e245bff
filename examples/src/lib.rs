//! # keyhole-examples
//!
//! Plugins written the way a Keyhole user writes them: outside the library
//! crates, against their public traits only.
//!
//! * [`sahoo_surface_tension`] — a user-defined [`materials::MaterialModel`]
//!   whose surface tension follows Sahoo, DebRoy & McNallan (1988); see
//!   `cargo run -p keyhole-examples --example user_material`.
//!
//! The other examples live in `examples/examples/` (run them with
//! `cargo run -p keyhole-examples --example NAME`).

#![warn(missing_docs)]

pub mod sahoo_surface_tension;
