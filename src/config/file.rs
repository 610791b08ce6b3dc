//! Reading model files and `--set` overrides: TOML into the model's
//! structs with unknown keys named by their full path (and the nearest
//! known one), and `KEY=VALUE` assignments applied to a table.

use super::ConfigError;

/// Deserialize any configuration type (a model, a study file) from a TOML
/// table, naming the full dotted path of an unknown or mistyped key.
pub fn from_table<T: serde::de::DeserializeOwned>(table: toml::Table) -> Result<T, ConfigError> {
    let value = toml::Value::Table(table);
    serde_path_to_error::deserialize(value.clone()).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner().to_string();
        if let Some(msg) = unknown_key_message(&value, &path, &inner) {
            return ConfigError::Parse(msg);
        }
        // a number or a list where a word is wanted: serde names no words,
        // the same value read as a word names them all
        if inner.contains("expected string only") {
            if let Some(word) = as_word(&value, &path) {
                if let Err(e) = serde_path_to_error::deserialize::<_, T>(word) {
                    return ConfigError::Parse(format!(
                        "{path}: {}",
                        without_key_line(&e.into_inner().to_string())
                    ));
                }
            }
        }
        let inner = without_key_line(&inner);
        if path.is_empty() || path == "." {
            ConfigError::Parse(inner.to_string())
        } else {
            ConfigError::Parse(format!("{path}: {inner}"))
        }
    })
}

/// A serde message without the TOML reader's own "in `key`" line: the path
/// is given in front.
fn without_key_line(inner: &str) -> String {
    inner
        .lines()
        .filter(|l| !l.starts_with("in `"))
        .collect::<Vec<_>>()
        .join(" ")
        .trim_end()
        .to_string()
}

/// `value` with the entry at the dotted `path` (section.key) replaced by
/// its text as a TOML string; `None` where there is no such entry or it is
/// a string already.
fn as_word(value: &toml::Value, path: &str) -> Option<toml::Value> {
    let (section, key) = path.split_once('.')?;
    let mut out = value.clone();
    let slot = out.get_mut(section)?.get_mut(key)?;
    if slot.is_str() {
        return None;
    }
    let text = match &*slot {
        toml::Value::Array(a) if a.is_empty() => "[]".to_string(),
        other => other.to_string(),
    };
    *slot = toml::Value::String(text);
    Some(out)
}

/// The message for an unknown key: the whole dotted key (for an unknown
/// section, with the keys given under it), the nearest valid key where one
/// is close, and the valid keys or sections at that level. `None` when
/// `inner` is not serde's "unknown field" error.
fn unknown_key_message(value: &toml::Value, path: &str, inner: &str) -> Option<String> {
    let first = inner.lines().next().unwrap_or("");
    let rest = first.trim().strip_prefix("unknown field `")?;
    let (field, rest) = rest.split_once('`')?;
    let expected: Vec<&str> = rest
        .split('`')
        .skip(1)
        .step_by(2)
        .filter(|s| !s.is_empty())
        .collect();
    // the unknown key's parent path ("" at the top level) and its value
    let parent = path
        .strip_suffix(field)
        .map(|p| p.trim_end_matches('.'))
        .unwrap_or("");
    let join = |a: &str, b: &str| {
        if a.is_empty() {
            b.to_string()
        } else {
            format!("{a}.{b}")
        }
    };
    let full = join(parent, field);
    let mut node = value;
    for part in full.split('.') {
        node = node.get(part)?;
    }
    // an unknown section: name the keys given under it
    let (named, suggestion) = match node.as_table() {
        Some(t) if !t.is_empty() => {
            let keys: Vec<String> = t.keys().map(|k| format!("`{}`", join(&full, k))).collect();
            let first = t.keys().next().map(String::as_str).unwrap_or("");
            (
                keys.join(", "),
                nearest(field, &expected).map(|s| format!("`{}`", join(&join(parent, s), first))),
            )
        }
        _ => (
            format!("`{full}`"),
            nearest(field, &expected).map(|s| format!("`{}`", join(parent, s))),
        ),
    };
    let mut msg = if node.is_table() {
        format!("{named}: unknown field: `{full}` is not a section")
    } else {
        format!("{named}: unknown field `{field}`")
    };
    if !parent.is_empty() {
        msg.push_str(&format!(" in [{parent}]"));
    }
    if let Some(s) = suggestion {
        msg.push_str(&format!("; did you mean {s}?"));
    }
    if !expected.is_empty() {
        let level = if parent.is_empty() {
            "the sections are".to_string()
        } else {
            format!("the keys of [{parent}] are")
        };
        msg.push_str(&format!(" ({level} {})", expected.join(", ")));
    }
    Some(msg)
}

/// The candidate closest to `word` by edit distance, when it is close
/// (at most a third of the word's length, and at least one edit allowed).
fn nearest<'c>(word: &str, candidates: &[&'c str]) -> Option<&'c str> {
    let limit = (word.chars().count() / 3).max(1);
    candidates
        .iter()
        .map(|c| (levenshtein(word, c), *c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// The edit distance (insertions, deletions, substitutions) between two words.
fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = if ca == *cb {
                prev
            } else {
                1 + prev.min(cur).min(row[j])
            };
            prev = cur;
        }
    }
    row[b.len()]
}

/// Parse TOML text into any configuration type, keys named as in [`from_table`].
pub fn from_toml_str<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, ConfigError> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ConfigError::Parse(e.to_string()))?;
    from_table(table)
}

/// Parse a `--set` value: TOML syntax where it parses (numbers, arrays,
/// quoted strings), otherwise a bare word taken as a string (`open`, `left`).
pub fn parse_value(text: &str) -> toml::Value {
    let doc = format!("v = {text}");
    match doc.parse::<toml::Table>() {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| toml::Value::String(text.into())),
        Err(_) => toml::Value::String(text.trim().to_string()),
    }
}

/// Set `section.key=value` in a model table.
pub fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), ConfigError> {
    let (key, value) = assignment.split_once('=').ok_or_else(|| {
        ConfigError::Parse(format!(
            "override `{assignment}` is not of the form KEY=VALUE (for example mechanism.l2=0.21)"
        ))
    })?;
    let key = key.trim();
    let parts: Vec<&str> = key.split('.').collect();
    if parts.len() != 2 || parts.iter().any(|p| p.is_empty()) {
        return Err(ConfigError::Parse(format!(
            "override key `{key}` must be SECTION.KEY, for example generator.resistance"
        )));
    }
    let section = table
        .entry(parts[0].to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let section = section.as_table_mut().ok_or_else(|| {
        ConfigError::Parse(format!("`{}` is not a section of the model", parts[0]))
    })?;
    // one element of a list key: mechanism.friction_coulomb[0]=0.001
    if let Some((name, rest)) = parts[1].split_once('[') {
        let bad = |why: String| ConfigError::Parse(format!("override key `{key}`: {why}"));
        let index: usize = rest
            .strip_suffix(']')
            .and_then(|i| i.trim().parse().ok())
            .ok_or_else(|| bad("an element is written KEY[INDEX], for example mechanism.friction_coulomb[0] (joint 1)".into()))?;
        let list = match section.get_mut(name) {
            Some(toml::Value::Array(a)) => a,
            Some(_) => return Err(bad(format!("`{}.{name}` is not a list", parts[0]))),
            None => {
                return Err(bad(format!(
                    "[{}] has no list `{name}` (the list keys are joint pairs such as mechanism.friction_coulomb)",
                    parts[0]
                )))
            }
        };
        let len = list.len();
        let slot = list.get_mut(index).ok_or_else(|| {
            bad(format!(
                "index {index} is out of range: `{}.{name}` has {len} elements, indices 0 to {}",
                parts[0],
                len.saturating_sub(1)
            ))
        })?;
        *slot = parse_value(value.trim());
        return Ok(());
    }
    section.insert(parts[1].to_string(), parse_value(value.trim()));
    Ok(())
}
