//! `[[design]]`: designs a study file names by hand (an engineer's own, or
//! another search's answer), evaluated after the search and refined like
//! its best, so that the answer is never worse than a design already known.

use crate::config::{bad, ConfigError, Model};
use crate::study::space::{base_value, value_text, Level, Point, Space};
use crate::study::spec::Variable;
use serde::{Deserialize, Serialize};

/// One known design: a name for the reports and the variables' values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KnownDesign {
    /// Where the design comes from, in words.
    pub name: String,
    /// `KEY=VALUE` for the study's variables; a variable left out takes
    /// the base design's value.
    #[serde(default)]
    pub set: Vec<String>,
}

impl KnownDesign {
    /// The design as a point of `space`, design number `at` of the file:
    /// each key a variable of the study, each value one of its choices or
    /// inside its bounds, none given to a variable that its `when` switches
    /// off.
    pub fn point(&self, at: usize, space: &Space, base: &Model) -> Result<Point, ConfigError> {
        let key = format!("design[{at}].set");
        let vars = &space.variables;
        let mut given: Vec<Option<String>> = vec![None; vars.len()];
        for s in &self.set {
            let (k, v) = s.split_once('=').ok_or_else(|| {
                bad(
                    &key,
                    s,
                    "each entry is KEY=VALUE, e.g. \"generator.resistance=10\"",
                )
            })?;
            let (k, v) = (k.trim(), v.trim());
            let i = vars.iter().position(|x| x.key == k).ok_or_else(|| {
                let keys: Vec<&str> = vars.iter().map(|x| x.key.as_str()).collect();
                bad(
                    &key,
                    s,
                    format!("{k} is not a variable of this study ({})", keys.join(", ")),
                )
            })?;
            if given[i].is_some() {
                return Err(bad(&key, s, format!("{k} is given twice")));
            }
            given[i] = Some(v.to_string());
        }
        // the file's entries; a variable left out stands at the base, as a
        // baseline's does, and is made explicit below
        let mut p = Point {
            values: vec![0.0; vars.len()],
            levels: vec![Level::Inactive; vars.len()],
        };
        for (i, v) in vars.iter().enumerate() {
            let Some(text) = &given[i] else { continue };
            let choice = (0..v.options().len())
                .find(|&k| !v.is_range(k) && value_text(&v.options()[k]) == *text);
            if let Some(k) = choice {
                p.levels[i] = Level::Choice(k);
            } else if v.has_range() {
                let x: f64 = text
                    .parse()
                    .map_err(|_| bad(&key, format!("{}={text}", v.key), "is not a number"))?;
                p.values[i] = x;
                p.levels[i] = Level::Number;
            } else {
                return Err(not_a_choice(&key, v, text));
            }
        }
        // the base's choices and numbers where the file leaves them out
        let combo = space.choices_in_effect(base, &p);
        for (i, v) in vars.iter().enumerate() {
            match combo[i] {
                Some(k) if given[i].is_none() && !v.is_range(k) => p.levels[i] = Level::Choice(k),
                None if given[i].is_none() && v.is_categorical() => {
                    let b = base_value(base, &v.key).map_or(String::new(), |b| value_text(&b));
                    return Err(not_a_choice(&key, v, &b));
                }
                _ => {}
            }
        }
        let mut p = space.explicit_numbers(base, &p);
        for (i, v) in vars.iter().enumerate() {
            let x = p.values[i];
            if p.levels[i] == Level::Number && !(v.min..=v.max).contains(&x) {
                let (text, whose) = match &given[i] {
                    Some(t) => (t.clone(), ""),
                    None => (format!("{x:?}"), " (the base design's value: set it)"),
                };
                return Err(bad(
                    &key,
                    format!("{}={text}", v.key),
                    format!(
                        "lies outside the variable's bounds [{}, {}]{whose}",
                        v.min, v.max
                    ),
                ));
            }
        }
        // what the choices switch off: an error where the file set it
        let combo = space.combination_of(&p);
        for i in 0..vars.len() {
            if !space.active(i, &combo) {
                if given[i].is_some() {
                    return Err(bad(
                        &key,
                        format!("{}={}", vars[i].key, given[i].as_deref().unwrap_or("")),
                        format!(
                            "does not count in this design ({}: the variable's `when` does not hold)",
                            vars[i].when.as_deref().unwrap_or("")
                        ),
                    ));
                }
                p.levels[i] = Level::Inactive;
                p.values[i] = 0.0;
            }
        }
        Ok(p)
    }
}

/// The error for a value of categorical variable `v` that is none of its
/// choices (and it has no range).
fn not_a_choice(key: &str, v: &Variable, text: &str) -> ConfigError {
    let options: Vec<String> = v.options().iter().map(value_text).collect();
    bad(
        key,
        format!("{}={text}", v.key),
        format!("is none of its choices ({})", options.join(", ")),
    )
}
