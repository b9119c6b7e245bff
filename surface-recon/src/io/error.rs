//! The error of mesh reading and writing.

use std::path::PathBuf;

/// Why a mesh or point-cloud file could not be read or written. Every variant names the file;
/// parse errors in text formats also give the 1-based line number.
#[derive(Debug, thiserror::Error)]
pub enum MeshIoError {
    /// The operating system refused to open, read, write or rename the file.
    #[error("{path}: {source}", path = .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file extension is not one of `.stl`, `.obj`, `.ply` (case-insensitive).
    #[error("{path}: unsupported mesh format (expected a .stl, .obj or .ply file)", path = .path.display())]
    UnsupportedFormat {
        /// The file.
        path: PathBuf,
    },
    /// The content is malformed.
    #[error("{path}{loc}: {message}", path = .path.display(), loc = .line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number (text formats), if known.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// The data to write is inconsistent (e.g. a normal array of the wrong length, an index out of range).
    #[error("{path}: cannot write: {message}", path = .path.display())]
    InvalidData {
        /// The file that was to be written.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl MeshIoError {
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        MeshIoError::Io { path: path.to_path_buf(), source }
    }
    pub(crate) fn parse(path: &std::path::Path, line: Option<usize>, message: impl Into<String>) -> Self {
        MeshIoError::Parse { path: path.to_path_buf(), line, message: message.into() }
    }
}
