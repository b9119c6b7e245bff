//! The app's error type: every failure the CLI reports before exiting non-zero.

use std::path::PathBuf;

/// An error of a `weld-app` command. `main` prints it and exits with status 1.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// A material could not be loaded, validated or found.
    #[error(transparent)]
    Material(#[from] materials::MaterialError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A command-line value is invalid (the message names the flag).
    #[error("{0}")]
    Usage(String),
    /// Any other error from a library crate, with its own message.
    #[error(transparent)]
    Other(#[from] Box<dyn std::error::Error + Send + Sync>),
}

impl AppError {
    /// An [`AppError::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        AppError::Io { path: path.into(), source }
    }
}
