//! Study files: the base design, the variables with their bounds, the
//! objective (nominal or robust), constraints, the optimiser and the budget.
//!
//! A study is a TOML file (see `studies/`); unknown keys are rejected with
//! their full path, and every value is checked with the key named.

mod design;
mod load;
mod objective;
mod optimiser;
mod validate;
mod variable;

pub use design::KnownDesign;
pub use load::{in_file, load, overlay_file, read_file};
pub use objective::{
    check_amplitude_factors, check_jitter, Constraint, Objective, Over, Robust, Sense, SCORES,
};
pub use optimiser::{Method, Optimiser};
pub use variable::{require_numeric, validate_variables, Variable};

use crate::config::ConfigError;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// `[study]`: name, seed and evaluation budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyInfo {
    pub name: String,
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Number of design evaluations (each may run several simulations).
    #[serde(default = "default_budget")]
    pub budget: usize,
}

fn default_seed() -> u64 {
    1
}
fn default_budget() -> usize {
    200
}

/// `[base]`: the design the variables are applied to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Base {
    /// A built-in case name.
    pub case: Option<String>,
    /// A model file, relative to the study file.
    pub model: Option<PathBuf>,
    /// Overrides `KEY=VALUE` applied last.
    #[serde(default)]
    pub set: Vec<String>,
}

/// `[evaluation]`: limits and the infeasibility rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluationSettings {
    /// Wall-clock limit of one simulation, s; a run past it is a failure.
    #[serde(default = "default_wall")]
    pub wall_limit_s: f64,
    /// Cost of an infeasible design before its violation is added (see `study::evaluate`).
    #[serde(default)]
    pub penalty: f64,
}

fn default_wall() -> f64 {
    60.0
}

impl Default for EvaluationSettings {
    fn default() -> Self {
        EvaluationSettings {
            wall_limit_s: default_wall(),
            penalty: 0.0,
        }
    }
}

/// A whole study file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    pub study: StudyInfo,
    #[serde(default)]
    pub base: Base,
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
    /// `[sensitivity]`: the settings of `vamp sensitivity`.
    #[serde(default)]
    pub sensitivity: Option<crate::study::sensitivity::SensitivitySettings>,
    /// `[[design]]`: known designs the refinement also starts from.
    #[serde(default, rename = "design", skip_serializing_if = "Vec::is_empty")]
    pub designs: Vec<KnownDesign>,
}

impl StudySpec {
    /// A study built in code, with `[study]` and `[base]` given, no
    /// variables or constraints, and the objective, optimiser and
    /// evaluation at the defaults a study file gets when it leaves those
    /// sections out; the `with_*` methods set the others.
    pub fn new(study: StudyInfo, base: Base) -> StudySpec {
        StudySpec {
            study,
            base,
            variables: Vec::new(),
            objective: Objective::default(),
            constraints: Vec::new(),
            optimiser: Optimiser::default(),
            evaluation: EvaluationSettings::default(),
            sensitivity: None,
            designs: Vec::new(),
        }
    }

    /// The study with these `[[variable]]`s.
    pub fn with_variables(mut self, variables: Vec<Variable>) -> StudySpec {
        self.variables = variables;
        self
    }

    /// The study with this `[objective]`.
    pub fn with_objective(mut self, objective: Objective) -> StudySpec {
        self.objective = objective;
        self
    }

    /// The study with these `[[constraint]]`s.
    pub fn with_constraints(mut self, constraints: Vec<Constraint>) -> StudySpec {
        self.constraints = constraints;
        self
    }

    /// The study with this `[optimiser]`.
    pub fn with_optimiser(mut self, optimiser: Optimiser) -> StudySpec {
        self.optimiser = optimiser;
        self
    }

    /// The study with these `[evaluation]` settings.
    pub fn with_evaluation(mut self, evaluation: EvaluationSettings) -> StudySpec {
        self.evaluation = evaluation;
        self
    }

    /// Parse a study from TOML text.
    pub fn from_toml_str(text: &str) -> Result<StudySpec, ConfigError> {
        crate::config::from_toml_str(text)
    }

    /// Whether any variable is a controller setting (robust objective by default).
    pub fn has_controller_variable(&self) -> bool {
        self.variables
            .iter()
            .any(|v| v.key.starts_with("controller."))
    }

    /// Whether the space is mixed (a categorical or conditional variable):
    /// its combinations are then searched one by one (see `study::mixed`).
    pub fn is_mixed(&self) -> bool {
        self.variables
            .iter()
            .any(|v| v.is_categorical() || v.when.is_some())
    }

    /// The robust mode in force.
    pub fn robust(&self) -> Robust {
        self.objective
            .robust
            .unwrap_or(if self.has_controller_variable() {
                Robust::Mean
            } else {
                Robust::None
            })
    }

    /// The relative jitter of variable `i` in the robust ensemble: its own
    /// `jitter`, or else `objective.jitter`.
    pub fn jitter_of(&self, i: usize) -> f64 {
        self.variables[i].jitter.unwrap_or(self.objective.jitter)
    }

    /// Ensemble size in force (0 without a robust objective).
    pub fn members(&self) -> usize {
        match self.robust() {
            Robust::None => 0,
            _ => self
                .objective
                .members
                .unwrap_or(self.objective.amplitude_factors.len()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A study built in code is the study file that gives only what the
    /// code gives: each section's defaults are the file's.
    #[test]
    fn a_built_study_is_the_file_with_the_same_sections() {
        let info = StudyInfo {
            name: "built".into(),
            seed: 3,
            budget: 7,
        };
        let base = Base {
            case: Some("inertial-control".into()),
            model: None,
            set: vec!["mechanism.l2=0.222".into()],
        };
        let file = StudySpec::from_toml_str(
            r#"
            variable = []
            [study]
            name = "built"
            seed = 3
            budget = 7
            [base]
            case = "inertial-control"
            set = ["mechanism.l2=0.222"]
            "#,
        )
        .unwrap();
        assert_eq!(StudySpec::new(info.clone(), base.clone()), file);

        let file = StudySpec::from_toml_str(
            r#"
            [study]
            name = "built"
            seed = 3
            budget = 7
            [base]
            case = "inertial-control"
            set = ["mechanism.l2=0.222"]
            [[variable]]
            key = "generator.resistance"
            min = 1.0
            max = 50.0
            log = true
            [objective]
            score = "settling_time"
            sense = "minimise"
            [[constraint]]
            score = "min_reach_margin"
            min = 0.001
            [optimiser]
            method = "nelder-mead"
            [evaluation]
            wall_limit_s = 5.0
            "#,
        )
        .unwrap();
        let built = StudySpec::new(info, base)
            .with_variables(vec![Variable::numeric(
                "generator.resistance",
                1.0,
                50.0,
                true,
            )])
            .with_objective(Objective {
                score: "settling_time".into(),
                sense: Sense::Minimise,
                ..Objective::default()
            })
            .with_constraints(vec![Constraint {
                score: "min_reach_margin".into(),
                min: Some(0.001),
                max: None,
                over: Over::Nominal,
            }])
            .with_optimiser(Optimiser {
                method: Method::NelderMead,
                ..Optimiser::default()
            })
            .with_evaluation(EvaluationSettings {
                wall_limit_s: 5.0,
                ..EvaluationSettings::default()
            });
        assert_eq!(built, file);
    }
}
