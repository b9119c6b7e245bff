//! # weld-app — the Keyhole application
//!
//! Composes [`materials`] (and, as they land, the SPH solver, the ray tracer
//! and the surface reconstruction) into the `weld-app` command-line tool.
//! `main` only parses arguments and calls [`run`]; every command is a library
//! function in [`commands`] so that examples and tests use the same code path.

#![warn(missing_docs)]

pub mod case;
pub mod cli;
pub mod commands;
pub mod coupling;
pub mod error;
pub mod output;
pub mod raytrace_tcp;
pub mod weld;

pub use error::AppError;

/// Runs a parsed command line, writing the report to stdout.
pub fn run(cli: cli::Cli) -> Result<(), AppError> {
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    commands::dispatch(cli.command, &mut lock)
}
