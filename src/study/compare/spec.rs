//! The comparison file of `vamp compare`: the variants, the base design and
//! the optional re-optimisation each variant becomes a study of.

use crate::config::{bad, ConfigError, Model};
use crate::study::spec::{
    in_file, read_file, Base, Constraint, EvaluationSettings, Objective, Optimiser, StudyInfo,
    StudySpec, Variable,
};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[comparison]`: the comparison's name and what it is about.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComparisonInfo {
    pub name: String,
    /// One paragraph for the generated README.
    #[serde(default)]
    pub about: String,
}

/// `[[variant]]`: one named design, the base with some keys changed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// Short name; also the folder of its results (letters, digits, `-`, `_`, `.`).
    pub name: String,
    /// One line about it.
    #[serde(default)]
    pub about: String,
    /// Overrides `KEY=VALUE` applied on top of the base.
    #[serde(default)]
    pub set: Vec<String>,
}

/// `[reoptimise]`: the variables searched again for every variant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reoptimise {
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Design evaluations per variant.
    #[serde(default = "default_budget")]
    pub budget: usize,
    #[serde(rename = "variable")]
    pub variables: Vec<Variable>,
    #[serde(default)]
    pub objective: Objective,
    #[serde(default, rename = "constraint")]
    pub constraints: Vec<Constraint>,
    #[serde(default)]
    pub optimiser: Optimiser,
    #[serde(default)]
    pub evaluation: EvaluationSettings,
}

fn default_seed() -> u64 {
    1
}
fn default_budget() -> usize {
    40
}

/// A whole comparison file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComparisonSpec {
    pub comparison: ComparisonInfo,
    #[serde(default)]
    pub base: Base,
    #[serde(rename = "variant")]
    pub variants: Vec<Variant>,
    pub reoptimise: Option<Reoptimise>,
}

/// Folder names the command writes beside the variants' folders.
pub const RESERVED: [&str; 1] = ["figures"];

impl ComparisonSpec {
    /// Parse a comparison from TOML text.
    pub fn from_toml_str(text: &str) -> Result<ComparisonSpec, ConfigError> {
        crate::config::from_toml_str(text)
    }

    /// The study that evaluates (and, with `[reoptimise]`, re-optimises)
    /// variant `v`: its base is the comparison's base with the variant's
    /// overrides after the base's own; every study key not given here keeps
    /// its default.
    pub fn study_for(&self, v: &Variant) -> StudySpec {
        let mut set = self.base.set.clone();
        set.extend(v.set.iter().cloned());
        let base = Base {
            case: self.base.case.clone(),
            model: self.base.model.clone(),
            set,
        };
        let name = format!("{}/{}", self.comparison.name, v.name);
        match &self.reoptimise {
            Some(r) => StudySpec::new(
                StudyInfo {
                    name,
                    seed: r.seed,
                    budget: r.budget,
                },
                base,
            )
            .with_variables(r.variables.clone())
            .with_objective(r.objective.clone())
            .with_constraints(r.constraints.clone())
            .with_optimiser(r.optimiser.clone())
            .with_evaluation(r.evaluation.clone()),
            None => StudySpec::new(
                StudyInfo {
                    name,
                    seed: default_seed(),
                    budget: 1,
                },
                base,
            ),
        }
    }

    /// Check the comparison's own values; the models are checked when resolved.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.comparison.name.trim().is_empty() {
            return Err(bad("comparison.name", "\"\"", "must not be empty"));
        }
        if self.variants.len() < 2 {
            return Err(bad(
                "variant",
                self.variants.len(),
                "a comparison needs at least two [[variant]]s",
            ));
        }
        for (i, v) in self.variants.iter().enumerate() {
            let key = format!("variant[{i}].name");
            let ok_chars = v
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
            if v.name.is_empty() || !ok_chars || v.name.starts_with('.') {
                return Err(bad(
                    &key,
                    format!("{:?}", v.name),
                    "must be a non-empty folder name of letters, digits, `-`, `_` and `.` (not starting with `.`)",
                ));
            }
            if RESERVED.contains(&v.name.as_str()) {
                return Err(bad(
                    &key,
                    format!("{:?}", v.name),
                    format!("is reserved for the comparison's own {} folder", v.name),
                ));
            }
            if self.variants[..i].iter().any(|w| w.name == v.name) {
                return Err(bad(&key, format!("{:?}", v.name), "appears twice"));
            }
            for (j, s) in v.set.iter().enumerate() {
                if !s.contains('=') {
                    return Err(bad(
                        &format!("variant[{i}].set[{j}]"),
                        format!("{s:?}"),
                        "must be KEY=VALUE, e.g. \"mechanism.pivot_height=0.38\"",
                    ));
                }
            }
        }
        if let Some(r) = &self.reoptimise {
            crate::config::check_count("reoptimise.budget", r.budget, 1)?;
            let spec = self.study_for(&self.variants[0]);
            spec.validate().map_err(|e| match e {
                ConfigError::OutOfRange {
                    key,
                    value,
                    allowed,
                } => {
                    // the study's own names: [[variable]] is [[reoptimise.variable]] here
                    let key = key
                        .strip_prefix("study.")
                        .map(str::to_string)
                        .unwrap_or(key);
                    bad(&format!("reoptimise.{key}"), value, allowed)
                }
                other => other,
            })?;
        }
        Ok(())
    }

    /// Every variant's model: the base, then the variant's overrides, checked
    /// (and, with `[reoptimise]`, with every variable a usable model key).
    /// `dir` is the folder the comparison file is in.
    pub fn models(&self, dir: &Path) -> anyhow::Result<Vec<Model>> {
        self.variants
            .iter()
            .enumerate()
            .map(|(i, v)| {
                self.study_for(v)
                    .base_model(dir)
                    .map_err(|e| anyhow::anyhow!("variant[{i}] `{}`: {e:#}", v.name))
            })
            .collect()
    }
}

/// Read and check a comparison file: the spec and every variant's model.
pub fn load(path: &Path) -> anyhow::Result<(ComparisonSpec, Vec<Model>)> {
    use anyhow::Context;
    let spec = read_file(path, "comparison", ComparisonSpec::from_toml_str)?;
    spec.validate()
        .with_context(|| in_file("comparison", path))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let models = spec
        .models(dir)
        .with_context(|| in_file("comparison", path))?;
    Ok((spec, models))
}

#[cfg(test)]
mod tests {
    use super::*;

    const COMPARISON: &str = r#"
        [comparison]
        name = "pair"
        [base]
        case = "inertial-resistor"
        set = ["mechanism.l2=0.222"]
        [[variant]]
        name = "paper"
        set = []
        [[variant]]
        name = "left"
        set = ["mechanism.elbow=left"]
    "#;

    const REOPTIMISE: &str = r#"
        [reoptimise]
        seed = 4
        budget = 12
        [[reoptimise.variable]]
        key = "generator.resistance"
        min = 0.5
        max = 200.0
        log = true
        [reoptimise.objective]
        score = "decay_rate_energy"
        sense = "maximise"
        [[reoptimise.constraint]]
        score = "peak_current_a"
        max = 0.25
        [reoptimise.optimiser]
        method = "golden-section"
        tolerance = 1e-3
        [reoptimise.evaluation]
        wall_limit_s = 9.0
    "#;

    /// A variant's study is the study file a user would write for it: the
    /// comparison's name and the variant's, the base's overrides then the
    /// variant's, and (with `[reoptimise]`) its sections as they are.
    #[test]
    fn a_variant_study_is_the_file_written_for_it() {
        let plain = ComparisonSpec::from_toml_str(COMPARISON).unwrap();
        let file = StudySpec::from_toml_str(
            r#"
            variable = []
            [study]
            name = "pair/left"
            budget = 1
            [base]
            case = "inertial-resistor"
            set = ["mechanism.l2=0.222", "mechanism.elbow=left"]
            "#,
        )
        .unwrap();
        assert_eq!(plain.study_for(&plain.variants[1]), file);

        let text = format!("{COMPARISON}{REOPTIMISE}");
        let re = ComparisonSpec::from_toml_str(&text).unwrap();
        let file = StudySpec::from_toml_str(
            r#"
            [study]
            name = "pair/paper"
            seed = 4
            budget = 12
            [base]
            case = "inertial-resistor"
            set = ["mechanism.l2=0.222"]
            [[variable]]
            key = "generator.resistance"
            min = 0.5
            max = 200.0
            log = true
            [objective]
            score = "decay_rate_energy"
            sense = "maximise"
            [[constraint]]
            score = "peak_current_a"
            max = 0.25
            [optimiser]
            method = "golden-section"
            tolerance = 1e-3
            [evaluation]
            wall_limit_s = 9.0
            "#,
        )
        .unwrap();
        assert_eq!(re.study_for(&re.variants[0]), file);
    }
}
