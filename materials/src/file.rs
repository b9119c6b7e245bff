//! Custom materials from TOML files.
//!
//! The file is the serde form of [`MaterialData`]: every property is either a
//! number or `{ table = [[T_K, value], ...] }`. Unknown keys are rejected,
//! missing ones named, and the data validated (see [`Material::new`]).

use std::path::Path;

use crate::error::MaterialError;
use crate::tabulated::{Material, MaterialData, REQUIRED_FIELDS};

/// Parses a material from TOML text; `origin` names it in errors.
///
/// ```
/// let al = materials::builtin::aluminium_data();
/// let text = materials::to_toml(&al);
/// let m = materials::parse_material_toml(&text, "inline").unwrap();
/// assert_eq!(m.data(), &al);
/// ```
pub fn parse_material_toml(text: &str, origin: &str) -> Result<Material, MaterialError> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| MaterialError::Syntax { origin: origin.into(), message: e.to_string().trim_end().to_string() })?;
    for field in REQUIRED_FIELDS {
        if !table.contains_key(*field) {
            return Err(MaterialError::MissingField { origin: origin.into(), field: (*field).into() });
        }
    }
    let data: MaterialData =
        toml::from_str(text).map_err(|e| MaterialError::Syntax { origin: origin.into(), message: e.to_string().trim_end().to_string() })?;
    Material::new(data, origin)
}

/// Reads and validates a TOML material file.
pub fn load_material_file(path: &Path) -> Result<Material, MaterialError> {
    let text = std::fs::read_to_string(path).map_err(|source| MaterialError::Io { path: path.to_path_buf(), source })?;
    parse_material_toml(&text, &path.display().to_string())
}

/// Writes material data as TOML (the format [`parse_material_toml`] reads).
pub fn to_toml(data: &MaterialData) -> String {
    toml::to_string(data).expect("material data is always representable in TOML")
}
