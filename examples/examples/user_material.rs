//! A user-defined material registered by name and shown through the same
//! report as the built-ins (`weld-app materials show`).
//!
//! Run: `cargo run -p keyhole-examples --example user_material [-- --json]`

use std::sync::Arc;

use keyhole_examples::sahoo_surface_tension::{SahooMaterial, SahooParameters};
use materials::MaterialRegistry;
use weld_app::commands::materials::{format_table, show};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut registry = MaterialRegistry::with_builtins();
    let base = registry.get("Ti6Al4V")?;
    // Illustration: the Fe–S parameters of Sahoo et al. (1988) on a Ti-6Al-4V base.
    registry.register(Arc::new(SahooMaterial::new("Ti6Al4V-S", base, SahooParameters::iron_sulphur(0.02))))?;

    let model = registry.get("Ti6Al4V-S")?;
    let report = show(model.as_ref(), &[1923.0, 2200.0, 2600.0, 3000.0], 1070e-9)?;
    if std::env::args().any(|a| a == "--json") {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", format_table(&report));
    }
    Ok(())
}
