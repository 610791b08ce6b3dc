//! What one sensitivity method's run found, as `<method>.json` keeps it:
//! the study, the base design, the scores, the counts and the method's
//! result, and the ranking of the variables it implies.

use super::local::LocalResult;
use super::morris::MorrisResult;
use super::oat::OatResult;
use super::sobol::SobolResult;
use super::{Method, SensitivitySettings};
use crate::study::spec::Variable;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A method's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "lowercase")]
pub enum MethodResult {
    Oat(OatResult),
    Local(LocalResult),
    Morris(MorrisResult),
    Sobol(SobolResult),
}

/// The base design of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaseDesign {
    /// "the study's \[base\]" or the best.json it came from.
    pub source: String,
    /// The value of each variable at the base design, in study order.
    pub values: Vec<f64>,
}

/// A score and its unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScoreInfo {
    pub name: String,
    pub unit: String,
}

/// Everything one method's run wrote: `DIR/<method>.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    pub study: String,
    pub study_file: String,
    pub command: String,
    pub vamp_version: String,
    pub seed: u64,
    pub base: BaseDesign,
    pub variables: Vec<Variable>,
    pub scores: Vec<ScoreInfo>,
    pub settings: SensitivitySettings,
    /// Evaluation requests, those answered from the journal or an identical
    /// request, and the simulations run.
    pub evaluations: usize,
    pub reused: usize,
    pub simulations: usize,
    /// Evaluations whose run did not end `ok`, by status.
    pub not_ok: BTreeMap<String, usize>,
    pub wall_time_s: f64,
    pub threads: usize,
    /// Per score, the variables from the most to the least influential.
    pub ranking: BTreeMap<String, Vec<String>>,
    /// The figures' file names (PNG; an SVG beside each).
    pub figures: Vec<String>,
    pub result: MethodResult,
}

impl Report {
    /// The method that made this report.
    pub fn method(&self) -> Method {
        match self.result {
            MethodResult::Oat(_) => Method::Oat,
            MethodResult::Local(_) => Method::Local,
            MethodResult::Morris(_) => Method::Morris,
            MethodResult::Sobol(_) => Method::Sobol,
        }
    }
}

/// Variables from the most to the least influential on output `o`:
/// OAT by swing, local by [`super::local::Outcome::rank_key`] (jumps first, failures last),
/// Morris by mu*, Sobol by the total index; undefined measures last.
pub fn ranked(r: &MethodResult, o: usize) -> Vec<usize> {
    let key: Vec<f64> = match r {
        MethodResult::Oat(r) => r
            .indices
            .iter()
            .map(|v| v[o].swing.unwrap_or(f64::NEG_INFINITY))
            .collect(),
        MethodResult::Local(r) => r.indices.iter().map(|v| v[o].outcome.rank_key()).collect(),
        MethodResult::Morris(r) => r
            .indices
            .iter()
            .map(|v| v[o].mu_star.unwrap_or(f64::NEG_INFINITY))
            .collect(),
        MethodResult::Sobol(r) => match &r.outputs[o].indices {
            Some(idx) => idx.iter().map(|x| x.st).collect(),
            None => return Vec::new(),
        },
    };
    let mut order: Vec<usize> = (0..key.len()).collect();
    order.sort_by(|&a, &b| key[b].total_cmp(&key[a]).then(a.cmp(&b)));
    order
}
