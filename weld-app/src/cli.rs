//! Command-line interface (clap). Each subcommand's arguments live beside its
//! implementation in [`crate::commands`].

use clap::{Parser, Subcommand};

use crate::commands;

/// Keyhole: SPH melt pool + Monte-Carlo ray tracing for deep-penetration laser
/// beam welding. SI units inside; flags name their unit (`--power-w`, ...).
#[derive(Debug, Parser)]
#[command(name = "weld-app", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Inspect built-in materials and check custom material files.
    #[command(subcommand)]
    Materials(commands::materials::MaterialsCommand),
}
