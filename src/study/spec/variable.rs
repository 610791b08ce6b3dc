//! `[[variable]]`: one model key searched over bounds or choices, its map
//! to and from unit coordinates, and the checks of a list of variables.

use crate::config::{bad, ConfigError};
use serde::{Deserialize, Serialize};

/// `[[variable]]`: one MODEL.md key searched between bounds, over a list
/// of choices, or both (see [`crate::study::space`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variable {
    pub key: String,
    /// Lower bound (numeric variables).
    #[serde(default = "nan", skip_serializing_if = "is_nan")]
    pub min: f64,
    /// Upper bound (numeric variables).
    #[serde(default = "nan", skip_serializing_if = "is_nan")]
    pub max: f64,
    /// Search in log space (for scale parameters such as a resistance).
    #[serde(default, skip_serializing_if = "is_false")]
    pub log: bool,
    /// Round to whole numbers (integer keys such as mechanism.attach_node).
    #[serde(default, skip_serializing_if = "is_false")]
    pub integer: bool,
    /// The values of a categorical variable; `"range"` stands for `[min, max]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub choices: Option<Vec<toml::Value>>,
    /// `KEY=VALUE`: the variable counts only where the categorical variable KEY is VALUE.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub when: Option<String>,
    /// Relative jitter of this variable in a robust ensemble, in place of
    /// `objective.jitter`: a tolerance of its own (an arm machined to a
    /// tenth of a millimetre, a resistor to a per cent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jitter: Option<f64>,
}

fn nan() -> f64 {
    f64::NAN
}
fn is_nan(v: &f64) -> bool {
    v.is_nan()
}
fn is_false(v: &bool) -> bool {
    !*v
}

impl Variable {
    /// A numeric variable between `min` and `max`.
    pub fn numeric(key: &str, min: f64, max: f64, log: bool) -> Variable {
        Variable {
            key: key.into(),
            min,
            max,
            log,
            integer: false,
            choices: None,
            when: None,
            jitter: None,
        }
    }

    /// The physical value at unit coordinate `u` in [0, 1] (rounded for an integer variable).
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let v = if self.log {
            (self.min.ln() + u * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + u * (self.max - self.min)
        };
        if self.integer {
            v.round()
        } else {
            v
        }
    }

    /// The unit coordinate of a physical value.
    pub fn unit(&self, v: f64) -> f64 {
        let u = if self.log {
            (v.ln() - self.min.ln()) / (self.max.ln() - self.min.ln())
        } else {
            (v - self.min) / (self.max - self.min)
        };
        u.clamp(0.0, 1.0)
    }
}

/// Check that a study kind that samples a numeric box (sensitivity,
/// calibration) got only plain numeric variables.
pub fn require_numeric(variables: &[Variable], what: &str) -> Result<(), ConfigError> {
    for (i, v) in variables.iter().enumerate() {
        if v.is_categorical() || v.when.is_some() {
            return Err(bad(
                &format!("variable[{i}] ({})", v.key),
                if v.is_categorical() { "choices" } else { "when" },
                format!(
                    "a {what} samples a numeric box: give min and max only, and run one study per choice (vamp optimise handles categorical and conditional variables)"
                ),
            ));
        }
    }
    Ok(())
}

/// Check a list of `[[variable]]`s: at least one, finite bounds with
/// min < max, positive bounds on a log scale, no key twice.
pub fn validate_variables(variables: &[Variable], what: &str) -> Result<(), ConfigError> {
    if variables.is_empty() {
        return Err(bad(
            "variable",
            "none",
            format!("a {what} needs at least one [[variable]]"),
        ));
    }
    for (i, v) in variables.iter().enumerate() {
        let k = format!("variable[{i}] ({})", v.key);
        if let Some(j) = v.jitter {
            super::objective::check_jitter(&format!("{k}.jitter"), j)?;
            if !v.has_range() || v.integer {
                return Err(bad(
                    &format!("{k}.jitter"),
                    j,
                    "only real numbers are jittered: leave it out of an integer variable or one of choices alone",
                ));
            }
        }
        if !v.has_range() {
            if !(v.min.is_nan() && v.max.is_nan()) {
                return Err(bad(
                    &format!("{k}.min/max"),
                    format!("[{}, {}]", v.min, v.max),
                    "a categorical variable takes bounds only with \"range\" among its choices",
                ));
            }
            if variables[..i].iter().any(|w| w.key == v.key) {
                return Err(bad(&k, &v.key, "appears twice"));
            }
            continue;
        }
        if !(v.min.is_finite() && v.max.is_finite() && v.min < v.max && (v.max - v.min).is_finite())
        {
            return Err(bad(
                &format!("{k}.min/max"),
                format!("[{}, {}]", v.min, v.max),
                "must be finite with min < max (and max - min finite)",
            ));
        }
        if v.log && v.min <= 0.0 {
            return Err(bad(
                &format!("{k}.min"),
                v.min,
                "must be > 0 for a log-scaled variable",
            ));
        }
        if variables[..i].iter().any(|w| w.key == v.key) {
            return Err(bad(&k, &v.key, "appears twice"));
        }
    }
    Ok(())
}
