//! Errors of loading, validating and looking up materials.

use std::path::PathBuf;

/// Everything that can go wrong when a material is read, validated or looked up.
///
/// `origin` names where the data came from: a file path, or `built-in NAME`.
#[derive(Debug, thiserror::Error)]
pub enum MaterialError {
    /// The file could not be read.
    #[error("{path}: cannot read material file: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// OS error.
        source: std::io::Error,
    },
    /// TOML syntax error, wrong type or unknown key (the message names line and key).
    #[error("{origin}: {message}")]
    Syntax {
        /// File or origin.
        origin: String,
        /// Parser message.
        message: String,
    },
    /// A required field is absent.
    #[error("{origin}: missing required field `{field}`")]
    MissingField {
        /// File or origin.
        origin: String,
        /// Field name.
        field: String,
    },
    /// A value is NaN or infinite.
    #[error("{origin}: field `{field}`{}: value is not a finite number", at_k.map(|t| format!(" at T = {t} K")).unwrap_or_default())]
    NotFinite {
        /// File or origin.
        origin: String,
        /// Field name.
        field: String,
        /// Table temperature of the offending row, if any.
        at_k: Option<f64>,
    },
    /// A value that must be positive (or non-negative) is not.
    #[error("{origin}: field `{field}`{}: value {value} must be {}", at_k.map(|t| format!(" at T = {t} K")).unwrap_or_default(), if *strict { "> 0" } else { ">= 0" })]
    NonPositive {
        /// File or origin.
        origin: String,
        /// Field name.
        field: String,
        /// The value.
        value: f64,
        /// Table temperature of the offending row, if any.
        at_k: Option<f64>,
        /// Whether zero is also rejected.
        strict: bool,
    },
    /// A table's temperatures are not strictly increasing, or not positive.
    #[error("{origin}: field `{field}`: table row {row} has T = {t_k} K, {problem}")]
    BadTable {
        /// File or origin.
        origin: String,
        /// Field name.
        field: String,
        /// Row index (0-based).
        row: usize,
        /// Temperature or wavelength of that row.
        t_k: f64,
        /// What is wrong.
        problem: String,
    },
    /// T_solidus < T_liquidus < T_boil violated.
    #[error(
        "{origin}: fields `solidus_k`, `liquidus_k`, `boiling_k` must satisfy solidus < liquidus < boiling, got {solidus_k} K, {liquidus_k} K, {boiling_k} K{hint}"
    )]
    TemperatureOrder {
        /// File or origin.
        origin: String,
        /// Solidus.
        solidus_k: f64,
        /// Liquidus.
        liquidus_k: f64,
        /// Boiling point.
        boiling_k: f64,
        /// Extra advice.
        hint: String,
    },
    /// A value outside its admissible range (e.g. an absorptance above 1).
    #[error("{origin}: field `{field}`: value {value} is outside {expected}")]
    OutOfRange {
        /// File or origin.
        origin: String,
        /// Field name.
        field: String,
        /// The value.
        value: f64,
        /// The admissible range, in words.
        expected: String,
    },
    /// No material of that name in the registry.
    #[error("unknown material `{name}`; known materials: {known}")]
    UnknownMaterial {
        /// The name asked for.
        name: String,
        /// Comma-separated known names.
        known: String,
    },
    /// A material of that name is already registered.
    #[error("a material named `{name}` is already registered")]
    DuplicateName {
        /// The name.
        name: String,
    },
}
