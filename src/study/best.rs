//! The best design `vamp optimise` wrote (its best.json), read back as the
//! base design of another study.

use crate::config::Model;
use anyhow::{Context, Result};
use std::path::Path;

/// The model of a `best.json` written by `vamp optimise`.
pub fn read_best(path: &Path) -> Result<Model> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{} is not JSON", path.display()))?;
    let m = json.get("model").with_context(|| {
        format!(
            "{} has no \"model\" (is it a best.json of vamp optimise?)",
            path.display()
        )
    })?;
    let model: Model = serde_json::from_value(m.clone())
        .with_context(|| format!("the model in {} is not a vamp model", path.display()))?;
    model
        .validate()
        .with_context(|| format!("the model in {}", path.display()))?;
    Ok(model)
}
