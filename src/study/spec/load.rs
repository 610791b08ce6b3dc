//! Reading a study file: the base model it resolves to, model-file
//! overlays, and errors that name the file.

use super::StudySpec;
use crate::cases;
use crate::config::{ConfigError, Model};
use std::path::Path;

impl StudySpec {
    /// The base model: MODEL.md defaults, the case, the model file (relative
    /// to `dir`), then the overrides. Checks that every variable is a model key.
    pub fn base_model(&self, dir: &Path) -> anyhow::Result<Model> {
        let mut model = match &self.base.case {
            Some(name) => cases::case(name)?,
            None => Model::default(),
        };
        if let Some(file) = &self.base.model {
            model = overlay_file(&model, &dir.join(file))?;
        }
        let model = model.with_overrides(&self.base.set)?;
        model.validate()?;
        self.check_against(&model)?;
        for v in self.variables.iter().filter(|v| v.has_range()) {
            // the middle of the range, spelt as an evaluation spells it
            let mid = v.value(0.5);
            if let Err(e) = model.with_overrides(&[v.set_number(mid)]) {
                let whole = format!("{}={}", v.key, mid.round() as i64);
                if !v.integer && model.with_overrides(&[whole]).is_ok() {
                    anyhow::bail!(
                        "variable `{}` is an integer key: add `integer = true` to its [[variable]]",
                        v.key
                    );
                }
                anyhow::bail!(
                    "variable `{}` cannot take the middle of its range, {mid:?}: {e}",
                    v.key
                );
            }
        }
        Ok(model)
    }
}

/// Read and check a study file.
pub fn load(path: &Path) -> anyhow::Result<(StudySpec, Model)> {
    use anyhow::Context;
    let spec = read_file(path, "study", StudySpec::from_toml_str)?;
    spec.validate().with_context(|| in_file("study", path))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let base = spec
        .base_model(dir)
        .with_context(|| in_file("study", path))?;
    Ok((spec, base))
}

/// Apply a model file's keys on top of `base`.
pub fn overlay_file(base: &Model, path: &Path) -> anyhow::Result<Model> {
    use anyhow::Context as _;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read model file {}", path.display()))?;
    let file: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ConfigError::Parse(format!("{}: {e}", path.display())))?;
    base.overlay(file)
        .with_context(|| format!("in model file {}", path.display()))
}

/// Read and parse a study-like file (`kind`: "study" or "comparison"),
/// naming the file in any error.
pub fn read_file<T>(
    path: &Path,
    kind: &str,
    parse: impl FnOnce(&str) -> Result<T, ConfigError>,
) -> anyhow::Result<T> {
    use anyhow::Context as _;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read {kind} file {}", path.display()))?;
    parse(&text).with_context(|| in_file(kind, path))
}

/// The context of a problem found in a study-like file.
pub fn in_file(kind: &str, path: &Path) -> String {
    format!("in {kind} file {}", path.display())
}
