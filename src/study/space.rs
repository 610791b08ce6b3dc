//! Mixed design spaces: continuous, integer, categorical and conditional
//! variables, and how a design is encoded for the optimisers and the journal.
//!
//! A `[[variable]]` is continuous (`min`, `max`, `log`), integer (`integer =
//! true`, rounded to the nearest whole number), categorical (`choices =
//! [...]`), or both: `choices` may name `"range"` to stand for the numeric
//! interval beside fixed choices (`generator.resistance`: `choices =
//! ["open", "range"]`). A variable with `when = "KEY=VALUE"` counts only
//! where the categorical variable KEY takes VALUE.
//!
//! The categorical variables span a finite set of *combinations*; within
//! each, the active numeric variables span a unit cube that the continuous
//! optimisers search. An inactive variable is never applied to the model,
//! so two designs that differ only there are one model, simulated and
//! journaled once.

use super::spec::Variable;
use crate::config::{bad, ConfigError, Model};
use serde::{Deserialize, Serialize};

/// The word in `choices` that stands for the numeric range `[min, max]`.
pub const RANGE: &str = "range";

/// The value of a model key in the base model, as TOML.
pub fn base_value(base: &Model, key: &str) -> Option<toml::Value> {
    let (section, name) = key.split_once('.')?;
    base.to_table().get(section)?.get(name).cloned()
}

/// How one variable's entry of a design is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    /// The numeric value in `values`.
    Number,
    /// Choice number k of `choices` (never the `range` entry).
    Choice(usize),
    /// Not applied: its `when` condition does not hold.
    Inactive,
}

/// A design: per variable its level and, for numbers, its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Numeric values (0 where the level is not a number).
    pub values: Vec<f64>,
    pub levels: Vec<Level>,
}

impl Point {
    /// A design whose every variable is a number.
    pub fn numbers(values: &[f64]) -> Point {
        Point {
            values: values.to_vec(),
            levels: vec![Level::Number; values.len()],
        }
    }

    /// The levels as a record stores them: empty when every entry is a number.
    pub fn levels_for_record(&self) -> Vec<Level> {
        if self.levels.iter().all(|l| *l == Level::Number) {
            Vec::new()
        } else {
            self.levels.clone()
        }
    }
}

/// A choice of every categorical variable: the option index per variable
/// (None for a purely numeric one, or one made inactive by a condition).
pub type Combination = Vec<Option<usize>>;

/// A study's variables as a mixed design space.
#[derive(Debug, Clone)]
pub struct Space {
    pub variables: Vec<Variable>,
    /// Per variable: the index of the variable and the option its `when` needs.
    conditions: Vec<Option<(usize, usize)>>,
}

/// A TOML value as text for `--set` (strings bare, as `parse_value` reads them).
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

impl Variable {
    /// The options of a categorical variable (its `choices`); empty for a numeric one.
    pub fn options(&self) -> &[toml::Value] {
        self.choices.as_deref().unwrap_or(&[])
    }

    /// Whether option `k` is the numeric range.
    pub fn is_range(&self, k: usize) -> bool {
        self.options()
            .get(k)
            .is_some_and(|v| v.as_str() == Some(RANGE))
    }

    /// Whether the variable has a numeric range (alone or as a choice).
    pub fn has_range(&self) -> bool {
        self.choices.is_none() || (0..self.options().len()).any(|k| self.is_range(k))
    }

    /// Whether the variable is categorical (has `choices`).
    pub fn is_categorical(&self) -> bool {
        self.choices.is_some()
    }

    /// The `KEY=VALUE` override that sets the variable to the number `x`:
    /// rounded on an integer variable, every digit kept on a real one.
    pub fn set_number(&self, x: f64) -> String {
        if self.integer {
            format!("{}={}", self.key, x.round() as i64)
        } else {
            format!("{}={x:?}", self.key)
        }
    }
}

impl Space {
    /// Build and check the space against the base model: every choice a
    /// valid value of its key, every `when` naming a categorical variable
    /// and one of its choices, `integer` only on integer keys.
    pub fn new(variables: &[Variable], base: &Model) -> Result<Space, ConfigError> {
        let mut conditions = Vec::with_capacity(variables.len());
        for (i, v) in variables.iter().enumerate() {
            let name = format!("variable[{i}] ({})", v.key);
            if let Some(ch) = &v.choices {
                if ch.is_empty() {
                    return Err(bad(
                        &format!("{name}.choices"),
                        "[]",
                        "must list at least one value",
                    ));
                }
                for (k, c) in ch.iter().enumerate() {
                    if v.is_range(k) {
                        continue;
                    }
                    if ch[..k].contains(c) {
                        return Err(bad(&format!("{name}.choices"), c, "appears twice"));
                    }
                    base.with_overrides(&[format!("{}={}", v.key, value_text(c))])
                        .and_then(|m| m.validate())
                        .map_err(|e| {
                            bad(
                                &format!("{name}.choices"),
                                c,
                                format!("is not a valid value of {}: {e}", v.key),
                            )
                        })?;
                }
            }
            if v.has_range() && v.integer {
                let probe = format!("{}=0.5", v.key);
                if base.with_overrides(&[probe]).is_ok() {
                    return Err(bad(
                        &format!("{name}.integer"),
                        "true",
                        format!("{} takes real values; integer = true is for integer keys such as mechanism.attach_node", v.key),
                    ));
                }
            }
            let cond = match &v.when {
                None => None,
                Some(w) => {
                    let (key, val) = w.split_once('=').ok_or_else(|| {
                        bad(
                            &format!("{name}.when"),
                            w,
                            "must be KEY=VALUE, for example controller.kind=range-threshold",
                        )
                    })?;
                    let (key, val) = (key.trim(), val.trim());
                    let j = variables.iter().position(|u| u.key == key).ok_or_else(|| {
                        bad(
                            &format!("{name}.when"),
                            w,
                            format!("names {key}, which is not a variable of this study; a condition names a categorical variable"),
                        )
                    })?;
                    if j == i || !variables[j].is_categorical() {
                        return Err(bad(
                            &format!("{name}.when"),
                            w,
                            format!("names {key}, which is not a categorical variable (give it choices = [...])"),
                        ));
                    }
                    let opts = variables[j].options();
                    let k = opts
                        .iter()
                        .position(|o| value_text(o) == val)
                        .ok_or_else(|| {
                            let names: Vec<String> = opts.iter().map(value_text).collect();
                            bad(
                                &format!("{name}.when"),
                                w,
                                format!(
                                    "{val} is not one of the choices of {key}: {}",
                                    names.join(", ")
                                ),
                            )
                        })?;
                    Some((j, k))
                }
            };
            conditions.push(cond);
        }
        let space = Space {
            variables: variables.to_vec(),
            conditions,
        };
        // a cycle of conditions would never settle
        for i in 0..variables.len() {
            let mut at = i;
            for _ in 0..=variables.len() {
                match space.conditions[at] {
                    Some((j, _)) => at = j,
                    None => break,
                }
                if at == i {
                    return Err(bad(
                        &format!("variable[{i}] ({}).when", variables[i].key),
                        variables[i].when.clone().unwrap_or_default(),
                        "conditions form a cycle",
                    ));
                }
            }
        }
        Ok(space)
    }

    /// The space without the checks against a model (they are made when
    /// the study is loaded); a condition that names no categorical variable
    /// is taken as always true.
    pub fn unchecked(variables: &[Variable]) -> Space {
        let conditions = variables
            .iter()
            .map(|v| {
                let (key, val) = v.when.as_deref()?.split_once('=')?;
                let j = variables.iter().position(|u| u.key == key.trim())?;
                let k = variables[j]
                    .options()
                    .iter()
                    .position(|o| value_text(o) == val.trim())?;
                Some((j, k))
            })
            .collect();
        Space {
            variables: variables.to_vec(),
            conditions,
        }
    }

    /// Whether every variable is a plain numeric one without conditions
    /// (the space of the first vamp studies: one combination, a unit cube).
    pub fn is_plain(&self) -> bool {
        self.variables
            .iter()
            .zip(&self.conditions)
            .all(|(v, c)| !v.is_categorical() && c.is_none())
    }

    /// Whether variable `i` is active under `combo`.
    pub fn active(&self, i: usize, combo: &Combination) -> bool {
        let mut at = i;
        loop {
            match self.conditions[at] {
                None => return true,
                Some((j, k)) => {
                    if combo[j] != Some(k) {
                        return false;
                    }
                    at = j;
                }
            }
        }
    }

    /// Every combination of the categorical variables, in lexicographic
    /// order of the choices, an inactive variable collapsed to one entry.
    pub fn combinations(&self) -> Vec<Combination> {
        let n = self.variables.len();
        let mut all: Vec<Combination> = vec![vec![None; n]];
        for (i, v) in self.variables.iter().enumerate() {
            if !v.is_categorical() {
                continue;
            }
            let mut next = Vec::new();
            for c in &all {
                for k in 0..v.options().len() {
                    let mut c2 = c.clone();
                    c2[i] = Some(k);
                    next.push(c2);
                }
            }
            all = next;
        }
        // collapse what conditions switch off; keep the first of duplicates
        let mut out: Vec<Combination> = Vec::new();
        for mut c in all {
            for i in 0..n {
                if !self.active(i, &c) {
                    c[i] = None;
                }
            }
            // a second pass: an inactive variable's own dependants
            for i in 0..n {
                if !self.active(i, &c) {
                    c[i] = None;
                }
            }
            if !out.contains(&c) {
                out.push(c);
            }
        }
        out
    }

    /// The choices in effect in the design `p`: its own, and for each
    /// categorical variable it leaves at the base (a baseline's
    /// `Level::Inactive` entries) the base's option, or the numeric range
    /// where the base holds a number; a number of `p`'s stands on the range.
    pub fn choices_in_effect(&self, base: &Model, p: &Point) -> Combination {
        let range = |v: &Variable| (0..v.options().len()).find(|&k| v.is_range(k));
        self.variables
            .iter()
            .zip(&p.levels)
            .map(|(v, level)| match level {
                _ if !v.is_categorical() => None,
                Level::Choice(k) => Some(*k),
                Level::Number => range(v),
                Level::Inactive => {
                    let b = base_value(base, &v.key).map(|b| value_text(&b));
                    (0..v.options().len())
                        .find(|&k| !v.is_range(k) && Some(value_text(&v.options()[k])) == b)
                        .or_else(|| base.number(&v.key).and(range(v)))
                }
            })
            .collect()
    }

    /// The design `p` with every numeric variable it leaves at the base
    /// (a baseline's `Level::Inactive` entries whose `when` holds) made
    /// explicit at the base's value: the same design, spelt so that a robust
    /// ensemble jitters those numbers like any design's. A design whose
    /// numbers are all set is returned as it is.
    pub fn explicit_numbers(&self, base: &Model, p: &Point) -> Point {
        let combo = self.choices_in_effect(base, p);
        let mut out = p.clone();
        for (i, v) in self.variables.iter().enumerate() {
            let numeric = match combo[i] {
                None => !v.is_categorical(),
                Some(k) => v.is_range(k),
            };
            if p.levels[i] != Level::Inactive || !numeric || !self.active(i, &combo) {
                continue;
            }
            if let Some(x) = base.number(&v.key) {
                out.values[i] = x;
                out.levels[i] = Level::Number;
            }
        }
        out
    }

    /// The numeric variables searched under `combo`, in study order.
    pub fn numeric_dims(&self, combo: &Combination) -> Vec<usize> {
        (0..self.variables.len())
            .filter(|&i| {
                let v = &self.variables[i];
                self.active(i, combo)
                    && match combo[i] {
                        None => !v.is_categorical(),
                        Some(k) => v.is_range(k),
                    }
            })
            .collect()
    }

    /// The design of `combo` with its numeric dimensions at unit coordinates `unit`.
    pub fn point(&self, combo: &Combination, unit: &[f64]) -> Point {
        let dims = self.numeric_dims(combo);
        let n = self.variables.len();
        let mut values = vec![0.0; n];
        let mut levels = vec![Level::Inactive; n];
        for i in 0..n {
            if !self.active(i, combo) {
                continue;
            }
            if let Some(k) = combo[i] {
                if !self.variables[i].is_range(k) {
                    levels[i] = Level::Choice(k);
                }
            }
        }
        for (d, &i) in dims.iter().enumerate() {
            values[i] = self.variables[i].value(unit[d]);
            levels[i] = Level::Number;
        }
        Point { values, levels }
    }

    /// The combination a design belongs to.
    pub fn combination_of(&self, p: &Point) -> Combination {
        self.variables
            .iter()
            .zip(&p.levels)
            .map(|(v, l)| match l {
                Level::Choice(k) => Some(*k),
                Level::Number if v.is_categorical() => {
                    (0..v.options().len()).find(|&k| v.is_range(k))
                }
                _ => None,
            })
            .collect()
    }

    /// The `KEY=VALUE` overrides of a design (its active variables only).
    pub fn sets(&self, p: &Point) -> Vec<String> {
        self.variables
            .iter()
            .zip(p.levels.iter().zip(&p.values))
            .filter_map(|(v, (l, x))| match l {
                Level::Number => Some(v.set_number(*x)),
                Level::Choice(k) => Some(format!("{}={}", v.key, value_text(&v.options()[*k]))),
                Level::Inactive => None,
            })
            .collect()
    }

    /// Variable `i` of a design as a person reads it ("" when inactive).
    pub fn describe(&self, i: usize, p: &Point) -> String {
        let v = &self.variables[i];
        match p.levels[i] {
            Level::Number if v.integer => format!("{}", p.values[i].round() as i64),
            Level::Number => format!("{}", p.values[i]),
            Level::Choice(k) => value_text(&v.options()[k]),
            Level::Inactive => String::new(),
        }
    }

    /// A design's active variables in words, `key = value, ...` (`(the
    /// base)` when none is active).
    pub fn describe_point(&self, p: &Point) -> String {
        let parts: Vec<String> = (0..self.variables.len())
            .filter(|&i| p.levels[i] != Level::Inactive)
            .map(|i| format!("{} = {}", self.variables[i].key, self.describe(i, p)))
            .collect();
        if parts.is_empty() {
            "(the base)".into()
        } else {
            parts.join(", ")
        }
    }

    /// A combination in words, e.g. `controller.kind = none, generator.resistance = range`.
    pub fn describe_combination(&self, combo: &Combination) -> String {
        let parts: Vec<String> = self
            .variables
            .iter()
            .zip(combo)
            .filter_map(|(v, c)| c.map(|k| format!("{} = {}", v.key, value_text(&v.options()[k]))))
            .collect();
        if parts.is_empty() {
            "all variables numeric".into()
        } else {
            parts.join(", ")
        }
    }
}
