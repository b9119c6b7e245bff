//! Materials by name, and the `material = ...` entry of case files.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::error::MaterialError;
use crate::file::load_material_file;
use crate::model::MaterialModel;

/// How a case file names a material: `material = "Ti6Al4V"` or
/// `material = { file = "alloys/my_alloy.toml" }` (relative to the case file).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum MaterialSpec {
    /// A registered name (built-in or user-registered).
    Name(String),
    /// A TOML material file.
    File {
        /// Path, relative to the referring file's folder unless absolute.
        file: PathBuf,
    },
}

/// A registry of materials by name (case-insensitive), with aliases.
///
/// ```
/// use materials::{MaterialRegistry, MaterialModel};
/// let reg = MaterialRegistry::with_builtins();
/// let ti = reg.get("Ti-6Al-4V").unwrap();
/// assert_eq!(ti.name(), "Ti6Al4V");
/// assert!(reg.get("Unobtainium").unwrap_err().to_string().contains("AlMg3"));
/// ```
#[derive(Clone, Default)]
pub struct MaterialRegistry {
    entries: Vec<Arc<dyn MaterialModel>>,
    aliases: Vec<(String, String)>,
}

impl std::fmt::Debug for MaterialRegistry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MaterialRegistry").field("names", &self.names()).finish()
    }
}

impl MaterialRegistry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// The built-in materials `Al` (aliases `aluminium`, `aluminum`),
    /// `AlMg3` (`AA5754`) and `Ti6Al4V` (`Ti-6Al-4V`, `Ti64`).
    pub fn with_builtins() -> Self {
        let mut r = Self::new();
        for m in [crate::builtin::aluminium(), crate::builtin::almg3(), crate::builtin::ti6al4v()] {
            r.register(Arc::new(m)).expect("built-in names are unique");
        }
        for (alias, name) in [("aluminium", "Al"), ("aluminum", "Al"), ("AA5754", "AlMg3"), ("Ti-6Al-4V", "Ti6Al4V"), ("Ti64", "Ti6Al4V")] {
            r.aliases.push((alias.to_string(), name.to_string()));
        }
        r
    }

    /// Adds a model under its [`MaterialModel::name`].
    pub fn register(&mut self, model: Arc<dyn MaterialModel>) -> Result<(), MaterialError> {
        let name = model.name().to_string();
        if self.find(&name).is_some() {
            return Err(MaterialError::DuplicateName { name });
        }
        self.entries.push(model);
        Ok(())
    }

    fn find(&self, name: &str) -> Option<Arc<dyn MaterialModel>> {
        let canonical = self.aliases.iter().find(|(a, _)| a.eq_ignore_ascii_case(name)).map(|(_, n)| n.as_str()).unwrap_or(name);
        self.entries.iter().find(|m| m.name().eq_ignore_ascii_case(canonical)).cloned()
    }

    /// Looks a material up by name or alias (case-insensitive).
    pub fn get(&self, name: &str) -> Result<Arc<dyn MaterialModel>, MaterialError> {
        self.find(name).ok_or_else(|| MaterialError::UnknownMaterial { name: name.to_string(), known: self.names().join(", ") })
    }

    /// Registered names, in registration order.
    pub fn names(&self) -> Vec<String> {
        self.entries.iter().map(|m| m.name().to_string()).collect()
    }

    /// Aliases as `(alias, name)` pairs.
    pub fn aliases(&self) -> &[(String, String)] {
        &self.aliases
    }

    /// Resolves a case-file material entry; relative file paths are taken from
    /// `base_dir` (the case file's folder).
    pub fn resolve(&self, spec: &MaterialSpec, base_dir: &Path) -> Result<Arc<dyn MaterialModel>, MaterialError> {
        match spec {
            MaterialSpec::Name(n) => self.get(n),
            MaterialSpec::File { file } => {
                let path = if file.is_absolute() { file.clone() } else { base_dir.join(file) };
                Ok(Arc::new(load_material_file(&path)?))
            }
        }
    }
}
