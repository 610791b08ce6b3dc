//! The paper's six test cases (MODEL.md section 8), built in from the TOML
//! files in `studies/paper/` so that `--case NAME` works anywhere.

use crate::config::{ConfigError, Model};

/// A built-in case: its name, one line about it and its model file.
#[derive(Debug, Clone, Copy)]
pub struct Case {
    pub name: &'static str,
    pub about: &'static str,
    pub toml: &'static str,
}

/// The six cases, in the paper's order.
pub const CASES: [Case; 6] = [
    Case {
        name: "inertia-free-open",
        about: "inertia-free dyad, open circuit, no control",
        toml: include_str!("../studies/paper/inertia-free-open.toml"),
    },
    Case {
        name: "inertia-free-resistor",
        about: "inertia-free dyad, 10 ohm, no control",
        toml: include_str!("../studies/paper/inertia-free-resistor.toml"),
    },
    Case {
        name: "inertia-free-control",
        about: "inertia-free dyad, 10 ohm, range-threshold control at 0.16 rad",
        toml: include_str!("../studies/paper/inertia-free-control.toml"),
    },
    Case {
        name: "inertial-open",
        about: "inertial dyad, open circuit, no control",
        toml: include_str!("../studies/paper/inertial-open.toml"),
    },
    Case {
        name: "inertial-resistor",
        about: "inertial dyad, 10 ohm, no control",
        toml: include_str!("../studies/paper/inertial-resistor.toml"),
    },
    Case {
        name: "inertial-control",
        about: "inertial dyad, 10 ohm, range-threshold control at 0.12 rad",
        toml: include_str!("../studies/paper/inertial-control.toml"),
    },
];

/// The model of a built-in case.
pub fn case(name: &str) -> Result<Model, ConfigError> {
    let c = CASES.iter().find(|c| c.name == name).ok_or_else(|| {
        let names: Vec<&str> = CASES.iter().map(|c| c.name).collect();
        ConfigError::Parse(format!(
            "unknown case `{name}`; the built-in cases are: {}",
            names.join(", ")
        ))
    })?;
    Model::from_toml_str(c.toml)
}
