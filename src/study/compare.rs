//! Comparison files: named variants of one base design, each optionally
//! re-optimised over the same variables, and the table, ranking and verdict
//! that compare them.
//!
//! A comparison is a TOML file (see `studies/geometries.toml`):
//!
//! ```toml
//! [comparison]
//! name = "geometries"
//!
//! [base]                      # as in a study file
//! case = "inertial-resistor"
//!
//! [[variant]]
//! name = "paper"              # also the folder of its results
//! about = "the paper's dyad"
//! set = []                    # MODEL.md keys, KEY=VALUE, applied on the base
//!
//! [reoptimise]                # optional: per variant, a study of these variables
//! budget = 30
//! [[reoptimise.variable]]
//! key = "generator.resistance"
//! min = 0.5
//! max = 200.0
//! log = true
//! ```
//!
//! `[reoptimise]` takes the keys of a study file's `[study]` (`seed`,
//! `budget`), `[[variable]]`, `[objective]`, `[[constraint]]`, `[optimiser]`
//! and `[evaluation]`; each variant becomes one [`StudySpec`] whose base is the
//! variant, run by the study layer's optimiser. Unknown keys are rejected with
//! their full path.
//!
//! Variants are ranked by `decay_rate_energy` (MODEL.md's primary score),
//! whatever the re-optimisation's objective; a variant whose run could not
//! start or did not end `ok` is listed after the ranked ones, with its status
//! and reason. The linear modal analysis predicts the ranking: the first
//! damped mode's `zeta * omega` is the decay rate of the beam energy in the
//! linear limit ([`modal_ranking`], [`modal_disagreements`]).
//!
//! Everything here is pure: the command (`vamp compare`) runs the variants
//! and writes the files.

use super::spec::{
    Base, Constraint, EvaluationSettings, Objective, Optimiser, StudyInfo, StudySpec, Variable,
};
use crate::config::{ConfigError, Model};
use crate::sim::modal::DampedMode;
use crate::sim::Summary;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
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

/// The parts of a study file that a comparison fills in.
#[derive(Serialize)]
struct StudyParts {
    study: StudyInfo,
    base: Base,
    variable: Vec<Variable>,
    objective: Objective,
    constraint: Vec<Constraint>,
    optimiser: Optimiser,
    evaluation: EvaluationSettings,
}

/// Folder names the command writes beside the variants' folders.
pub const RESERVED: [&str; 1] = ["figures"];

fn bad(key: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> ConfigError {
    ConfigError::OutOfRange {
        key: key.to_string(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

impl ComparisonSpec {
    /// Parse a comparison from TOML text.
    pub fn from_toml_str(text: &str) -> Result<ComparisonSpec, ConfigError> {
        crate::config::from_toml_str(text)
    }

    /// The study that evaluates (and, with `[reoptimise]`, re-optimises)
    /// variant `v`: its base is the comparison's base with the variant's
    /// overrides after the base's own. Built through the study file's own
    /// deserialiser, so every study key not given here keeps its default.
    pub fn study_for(&self, v: &Variant) -> Result<StudySpec, ConfigError> {
        let mut set = self.base.set.clone();
        set.extend(v.set.iter().cloned());
        let base = Base {
            case: self.base.case.clone(),
            model: self.base.model.clone(),
            set,
        };
        let name = format!("{}/{}", self.comparison.name, v.name);
        let parts = match &self.reoptimise {
            Some(r) => StudyParts {
                study: StudyInfo {
                    name,
                    seed: r.seed,
                    budget: r.budget,
                },
                base,
                variable: r.variables.clone(),
                objective: r.objective.clone(),
                constraint: r.constraints.clone(),
                optimiser: r.optimiser.clone(),
                evaluation: r.evaluation.clone(),
            },
            None => StudyParts {
                study: StudyInfo {
                    name,
                    seed: default_seed(),
                    budget: 1,
                },
                base,
                variable: Vec::new(),
                objective: Objective::default(),
                constraint: Vec::new(),
                optimiser: Optimiser::default(),
                evaluation: EvaluationSettings::default(),
            },
        };
        let value = toml::Value::try_from(&parts)
            .map_err(|e| ConfigError::Parse(format!("variant `{}`: {e}", v.name)))?;
        StudySpec::deserialize(value)
            .map_err(|e| ConfigError::Parse(format!("variant `{}`: {e}", v.name)))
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
            if r.budget < 1 {
                return Err(bad("reoptimise.budget", r.budget, "must be at least 1"));
            }
            let spec = self.study_for(&self.variants[0])?;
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
                    .map_err(anyhow::Error::from)
                    .and_then(|spec| spec.base_model(dir))
                    .map_err(|e| anyhow::anyhow!("variant[{i}] `{}`: {e:#}", v.name))
            })
            .collect()
    }
}

/// Read and check a comparison file: the spec and every variant's model.
pub fn load(path: &Path) -> anyhow::Result<(ComparisonSpec, Vec<Model>)> {
    use anyhow::Context;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read comparison file {}", path.display()))?;
    let spec = ComparisonSpec::from_toml_str(&text)
        .with_context(|| format!("in comparison file {}", path.display()))?;
    spec.validate()
        .with_context(|| format!("in comparison file {}", path.display()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let models = spec
        .models(dir)
        .with_context(|| format!("in comparison file {}", path.display()))?;
    Ok((spec, models))
}

/// The value of a numeric model key (`section.key`), if it has one.
pub fn model_value(model: &Model, key: &str) -> Option<f64> {
    let (section, name) = key.split_once('.')?;
    let table = model.to_table();
    match table.get(section)?.get(name)? {
        toml::Value::Float(v) => Some(*v),
        toml::Value::Integer(v) => Some(*v as f64),
        _ => None,
    }
}

/// What the re-optimisation of one variant found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reoptimised {
    /// The best feasible values (the variant's own where none was feasible),
    /// in `[[reoptimise.variable]]` order.
    pub values: Vec<(String, f64)>,
    /// Whether a feasible design was found.
    pub feasible: bool,
    /// The optimised objective at the best design (robust or nominal).
    pub objective: Option<f64>,
    /// The objective at the variant's own values, when they are inside the bounds.
    pub start_objective: Option<f64>,
    pub evaluations: usize,
    pub infeasible: usize,
    /// Of the infeasible, those stopped by the wall-clock limit (status
    /// "timeout": not journaled, run again by a resume).
    pub timeouts: usize,
    /// Answered from the journal (or an identical earlier request).
    pub reused: usize,
    /// Why each optimiser stream stopped.
    pub stopped: Vec<String>,
}

/// Everything the table needs from one finished variant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    pub name: String,
    pub about: String,
    /// "ok", "limit", "diverged", "timeout", or "invalid" (the run could not start).
    pub status: String,
    /// Why the run did not reach its end time (or could not start).
    pub reason: Option<String>,
    /// The run's summary (none when it could not start).
    pub summary: Option<Summary>,
    /// First oscillatory mode of the damped modal analysis about the rest state.
    pub first_mode: Option<DampedMode>,
    /// Why the modal analysis failed, if it did.
    pub modal_error: Option<String>,
    /// |d phi / d w_a| of the generator's joint at rest, rad/m.
    pub generator_ratio: Option<f64>,
    pub reoptimised: Option<Reoptimised>,
}

impl Outcome {
    /// The primary score, when the run ended `ok` and it could be fitted.
    pub fn decay_rate(&self) -> Option<f64> {
        if self.status != "ok" {
            return None;
        }
        self.summary.as_ref().and_then(|s| s.decay_rate_energy)
    }

    /// The first mode's decay rate `zeta * omega` = `-Re(lambda)`, 1/s.
    pub fn modal_decay_rate(&self) -> Option<f64> {
        self.first_mode.map(|m| modal_decay_rate(&m))
    }
}

/// `zeta * omega` of a damped mode: `-Re(lambda)`, 1/s. The beam energy of a
/// run dominated by this mode falls as `exp(-2 zeta omega t)`, so this is
/// what `decay_rate_energy` measures in the linear limit.
pub fn modal_decay_rate(m: &DampedMode) -> f64 {
    m.damping_ratio * 2.0 * std::f64::consts::PI * m.freq_hz
}

/// Indices of the outcomes, best first: the variants that ran `ok` by
/// `decay_rate_energy` (highest first; ties keep file order), then the rest
/// in file order.
pub fn ranking(outcomes: &[Outcome]) -> Vec<usize> {
    let mut ranked: Vec<usize> = (0..outcomes.len())
        .filter(|&i| outcomes[i].decay_rate().is_some())
        .collect();
    ranked.sort_by(|&a, &b| {
        let (x, y) = (outcomes[a].decay_rate(), outcomes[b].decay_rate());
        y.unwrap_or(f64::NEG_INFINITY)
            .total_cmp(&x.unwrap_or(f64::NEG_INFINITY))
            .then(a.cmp(&b))
    });
    ranked.extend((0..outcomes.len()).filter(|&i| outcomes[i].decay_rate().is_none()));
    ranked
}

/// Indices of the outcomes by the modal prediction `zeta * omega` (highest
/// first), among those that have both a ranked run and a first mode.
pub fn modal_ranking(outcomes: &[Outcome]) -> Vec<usize> {
    let mut v: Vec<usize> = (0..outcomes.len())
        .filter(|&i| outcomes[i].decay_rate().is_some() && outcomes[i].first_mode.is_some())
        .collect();
    v.sort_by(|&a, &b| {
        let (x, y) = (
            outcomes[a].modal_decay_rate(),
            outcomes[b].modal_decay_rate(),
        );
        y.unwrap_or(0.0)
            .total_cmp(&x.unwrap_or(0.0))
            .then(a.cmp(&b))
    });
    v
}

/// Pairs (better, worse) by the simulation that the modal prediction orders
/// the other way round, among the variants both rank.
pub fn modal_disagreements(outcomes: &[Outcome]) -> Vec<(usize, usize)> {
    let ranked: Vec<usize> = ranking(outcomes)
        .into_iter()
        .filter(|&i| outcomes[i].decay_rate().is_some() && outcomes[i].first_mode.is_some())
        .collect();
    let mut out = Vec::new();
    for (p, &a) in ranked.iter().enumerate() {
        for &b in &ranked[p + 1..] {
            let (ma, mb) = (
                outcomes[a].modal_decay_rate(),
                outcomes[b].modal_decay_rate(),
            );
            if let (Some(ma), Some(mb)) = (ma, mb) {
                if mb > ma {
                    out.push((a, b));
                }
            }
        }
    }
    out
}

fn num(v: Option<f64>, digits: usize) -> String {
    v.filter(|x| x.is_finite())
        .map(|x| format!("{x:.digits$}"))
        .unwrap_or_else(|| "n/a".into())
}

/// The table of scores, one row per variant in ranking order (markdown).
pub fn table(outcomes: &[Outcome], order: &[usize], spec: &ComparisonSpec) -> String {
    let vars: Vec<&Variable> = spec
        .reoptimise
        .iter()
        .flat_map(|r| r.variables.iter())
        .collect();
    let mut s = String::from(
        "| rank | variant | status | decay_rate_energy (1/s) | decay_rate_envelope (1/s) | settling_time (s) | min_reach_margin (mm) | peak_current (A) | first mode (Hz) | damping ratio | ζω (1/s) | generator ratio (rad/m) | W_a (J) | l2 travel (mm) |",
    );
    for v in &vars {
        let _ = write!(s, " {} |", v.key);
    }
    s.push_str("\n|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for _ in &vars {
        s.push_str("---:|");
    }
    s.push('\n');
    let mut rank = 0;
    for &i in order {
        let o = &outcomes[i];
        let r = if o.decay_rate().is_some() {
            rank += 1;
            rank.to_string()
        } else {
            "-".into()
        };
        let sm = o.summary.as_ref();
        let status = match (&o.status[..], sm.and_then(|s| s.limit_time)) {
            ("limit", Some(t)) => format!("limit at {t:.3} s"),
            (st, _) => st.to_string(),
        };
        let _ = write!(
            s,
            "| {r} | {} | {status} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            o.name,
            num(sm.and_then(|s| s.decay_rate_energy), 4),
            num(sm.and_then(|s| s.decay_rate_envelope), 4),
            num(sm.and_then(|s| s.settling_time), 3),
            num(sm.map(|s| 1e3 * s.min_reach_margin), 3),
            num(sm.map(|s| s.peak_current_a), 4),
            num(o.first_mode.map(|m| m.freq_hz), 4),
            num(o.first_mode.map(|m| m.damping_ratio), 5),
            num(o.modal_decay_rate(), 4),
            num(o.generator_ratio, 3),
            num(sm.map(|s| s.actuator_work_j), 4),
            num(sm.map(|s| 1e3 * s.l2_travel_m), 2),
        );
        for (k, _) in vars.iter().enumerate() {
            let v = o
                .reoptimised
                .as_ref()
                .and_then(|r| r.values.get(k))
                .map(|(_, x)| *x);
            let _ = write!(s, " {} |", num(v, 4));
        }
        s.push('\n');
    }
    s
}

/// Why the best variant is best, in a few sentences from the numbers:
/// decay rates, the modal damping ratio and prediction, the generator's
/// velocity ratio, the reach margin, the actuator work and the re-optimised
/// values. `reference` is the variant it is compared with (the first in the
/// file, unless that is the best: then the runner-up).
pub fn verdict(outcomes: &[Outcome], spec: &ComparisonSpec) -> String {
    let order = ranking(outcomes);
    let ok: Vec<usize> = order
        .iter()
        .copied()
        .filter(|&i| outcomes[i].decay_rate().is_some())
        .collect();
    let Some(&b) = ok.first() else {
        return "No variant ran to its end time with a fitted decay rate, so none is ranked."
            .into();
    };
    let best = &outcomes[b];
    let mut s = String::new();
    let rate = best.decay_rate().unwrap_or(f64::NAN);
    let _ = write!(
        s,
        "**{}** decays fastest: decay_rate_energy {rate:.4} 1/s",
        best.name
    );
    if let Some(&second) = ok.get(1) {
        let o = &outcomes[second];
        let _ = write!(
            s,
            ", {:.2} times the runner-up **{}** ({:.4} 1/s)",
            rate / o.decay_rate().unwrap_or(f64::NAN),
            o.name,
            o.decay_rate().unwrap_or(f64::NAN)
        );
    }
    let reference = if b != 0 && outcomes[0].decay_rate().is_some() {
        Some(0)
    } else {
        ok.get(1).copied()
    };
    if let Some(r) = reference.filter(|&r| ok.get(1) != Some(&r)) {
        let o = &outcomes[r];
        let _ = write!(
            s,
            " and {:.2} times the reference **{}** ({:.4} 1/s)",
            rate / o.decay_rate().unwrap_or(f64::NAN),
            o.name,
            o.decay_rate().unwrap_or(f64::NAN)
        );
    }
    s.push_str(". ");
    let refo = reference.map(|r| &outcomes[r]);
    if let Some(m) = best.first_mode {
        let _ = write!(
            s,
            "The linear modal analysis explains it: the first coupled mode ({:.3} Hz) has damping ratio {:.4}",
            m.freq_hz, m.damping_ratio
        );
        if let Some(rm) = refo.and_then(|o| o.first_mode) {
            let _ = write!(
                s,
                " against {:.4} for {} ({:.3} Hz)",
                rm.damping_ratio,
                refo.map_or("", |o| o.name.as_str()),
                rm.freq_hz
            );
        }
        let _ = write!(
            s,
            ", and its decay rate ζω = {:.4} 1/s is within {:.1} % of the simulated one",
            modal_decay_rate(&m),
            100.0 * (modal_decay_rate(&m) - rate).abs() / rate.abs().max(1e-300)
        );
        if let (Some(g), Some(rg)) = (best.generator_ratio, refo.and_then(|o| o.generator_ratio)) {
            let _ = write!(
                s,
                "; the generator's joint turns {g:.2} rad per metre of attachment-node motion against {rg:.2} rad/m"
            );
            if (g / rg - 1.0).abs() > 0.02 {
                let _ = write!(
                    s,
                    " ({:.2} times the velocity ratio, so {:.2} times the electrical damping at the same resistance)",
                    g / rg,
                    (g / rg) * (g / rg)
                );
            }
        }
        s.push_str(". ");
    } else if let Some(e) = &best.modal_error {
        let _ = write!(s, "Its modal analysis failed ({e}). ");
    }
    if let Some(sm) = &best.summary {
        let mu = 1e3 * sm.min_reach_margin;
        match refo.and_then(|o| o.summary.as_ref()) {
            Some(rs) => {
                let rmu = 1e3 * rs.min_reach_margin;
                let rel = if mu < 0.95 * rmu {
                    "closer to the hard limit than"
                } else if mu > 1.05 * rmu {
                    "further from the hard limit than"
                } else {
                    "as far from the hard limit as"
                };
                let _ = write!(
                    s,
                    "It keeps a least reach margin of {mu:.2} mm, {rel} the reference ({rmu:.2} mm)"
                );
            }
            None => {
                let _ = write!(s, "It keeps a least reach margin of {mu:.2} mm");
            }
        }
        let wa = sm.actuator_work_j;
        if wa.abs() > 1e-12 {
            let _ = write!(
                s,
                ", and its arm-length actuator does W_a = {wa:.4} J ({:.1} % of E(0))",
                100.0 * wa / sm.initial_energy_j.max(1e-300)
            );
        } else {
            s.push_str(", and no arm-length actuator work goes in (W_a = 0)");
        }
        let _ = write!(
            s,
            "; the generator's Joule loss takes {:.1} % of E(0) and the structural damping {:.1} %",
            100.0 * sm.joule_loss_j / sm.initial_energy_j.max(1e-300),
            100.0 * sm.structural_loss_j / sm.initial_energy_j.max(1e-300)
        );
        s.push_str(". ");
    }
    if let (Some(r), Some(ro)) = (&spec.reoptimise, &best.reoptimised) {
        let vals: Vec<String> = ro
            .values
            .iter()
            .map(|(k, v)| format!("{k} = {v:.4}"))
            .collect();
        if ro.feasible {
            let _ = write!(s, "Re-optimised, it runs at {}", vals.join(", "));
            if let Some(rr) = refo
                .and_then(|o| o.reoptimised.as_ref())
                .filter(|rr| rr.feasible)
            {
                let rv: Vec<String> = rr.values.iter().map(|(_, v)| format!("{v:.4}")).collect();
                let _ = write!(s, " (the reference at {})", rv.join(", "));
            }
            let binding: Vec<String> = r
                .constraints
                .iter()
                .filter_map(|c| {
                    let v = best
                        .summary
                        .as_ref()
                        .and_then(|sm| super::evaluate::score_of(sm, &c.score))?;
                    let near = |bound: f64| (v - bound).abs() <= 0.02 * bound.abs().max(1e-12);
                    match (c.min, c.max) {
                        (_, Some(hi)) if near(hi) => {
                            Some(format!("{} = {v:.4} at its bound {hi}", c.score))
                        }
                        (Some(lo), _) if near(lo) => {
                            Some(format!("{} = {v:.4} at its bound {lo}", c.score))
                        }
                        _ => None,
                    }
                })
                .collect();
            if !binding.is_empty() {
                let _ = write!(s, ", where the constraint binds ({})", binding.join(", "));
            }
            s.push_str(". ");
        } else {
            let _ = write!(
                s,
                "Its re-optimisation found no feasible design, so it is shown at its own settings ({}). ",
                vals.join(", ")
            );
        }
    }
    let dis = modal_disagreements(outcomes);
    let n_modal = modal_ranking(outcomes).len();
    if n_modal >= 2 {
        if dis.is_empty() {
            let _ = write!(
                s,
                "Across all {n_modal} ranked variants the modal prediction ζω orders them exactly as the simulations do."
            );
        } else {
            let gap = |&(a, b): &(usize, usize)| {
                let (x, y) = (outcomes[a].decay_rate(), outcomes[b].decay_rate());
                (x.unwrap_or(0.0) - y.unwrap_or(0.0)) / x.unwrap_or(1.0).abs().max(1e-300)
            };
            let widest = dis.iter().map(gap).fold(0.0, f64::max);
            let pairs: Vec<String> = dis
                .iter()
                .take(6)
                .map(|&(a, b)| {
                    format!(
                        "{} {:.4} over {} {:.4} 1/s",
                        outcomes[a].name,
                        outcomes[a].decay_rate().unwrap_or(f64::NAN),
                        outcomes[b].name,
                        outcomes[b].decay_rate().unwrap_or(f64::NAN)
                    )
                })
                .collect();
            let _ = write!(
                s,
                "The modal prediction ζω orders the {n_modal} ranked variants as the simulations do \
                 except for {} pair{} whose simulated decay rates differ by at most {:.1} % ({}{}): \
                 the modal analysis linearises about the rest state, and the simulations include \
                 the dyad's nonlinearity over the swing.",
                dis.len(),
                if dis.len() == 1 { "" } else { "s" },
                100.0 * widest,
                pairs.join("; "),
                if dis.len() > 6 { "; ..." } else { "" }
            );
        }
    }
    s.trim_end().to_string()
}
