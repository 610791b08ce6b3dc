//! `vamp sensitivity`: run one sensitivity method over a study's variables
//! (with the study's journal, parallel evaluator and progress bar), then
//! write the indices as CSV and JSON, the figures, and a README that ranks
//! the parameters.
//!
//! Every design is evaluated by its nominal run (no robust ensemble). The
//! methods share the folder's journal: a second method run into the same
//! folder with `--resume` reuses every design already evaluated, and the
//! README lists every method whose results the folder holds.

use super::common::{open_journal, pool, progress};
use super::optimise::write_evaluations;
use crate::config::Model;
use crate::report::plot::write_figure;
use crate::report::sensitivity::{self as figs, PointStatus};
use crate::study::evaluate::{Evaluation, Evaluator, Record};
use crate::study::sensitivity::local::{LocalResult, Outcome};
use crate::study::sensitivity::morris::MorrisResult;
use crate::study::sensitivity::oat::OatResult;
use crate::study::sensitivity::sobol::SobolResult;
use crate::study::sensitivity::{local, morris, oat, sobol, Method, Response, SensitivitySettings};
use crate::study::spec::{Robust, Variable, SCORES};
use anyhow::{bail, Context, Result};
use indicatif::ProgressBar;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `vamp sensitivity` besides the study file and the folder.
#[derive(Debug, Clone, Default)]
pub struct SensitivityArgs {
    /// Overrides `sensitivity.method`.
    pub method: Option<String>,
    /// A `best.json` of `vamp optimise`: its model is the base design.
    pub at: Option<PathBuf>,
    pub threads: Option<usize>,
    pub resume: bool,
    pub quiet: bool,
}

/// The study's evaluator seen as a sensitivity [`Response`]: the requested
/// scores of a design's nominal run, `None` unless the run ended `ok`.
struct StudyResponse<'a, 'e> {
    ev: &'a Evaluator<'e>,
    scores: &'a [String],
    pb: &'a ProgressBar,
}

impl Response for StudyResponse<'_, '_> {
    fn outputs(&self) -> usize {
        self.scores.len()
    }

    fn eval(&self, stream: usize, seq: usize, unit: &[f64]) -> Vec<Option<f64>> {
        let e = self.ev.evaluate(stream, seq, unit);
        ok_scores(&e, self.scores)
    }

    fn announce(&self, n: usize) {
        self.pb.inc_length(n as u64);
    }
}

fn ok_scores(e: &Evaluation, scores: &[String]) -> Vec<Option<f64>> {
    scores
        .iter()
        .map(|s| {
            if e.status == "ok" {
                e.scores.get(s).copied().flatten().filter(|v| v.is_finite())
            } else {
                None
            }
        })
        .collect()
}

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
    /// "the study's [base]" or the best.json it came from.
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
    fn method(&self) -> Method {
        match self.result {
            MethodResult::Oat(_) => Method::Oat,
            MethodResult::Local(_) => Method::Local,
            MethodResult::Morris(_) => Method::Morris,
            MethodResult::Sobol(_) => Method::Sobol,
        }
    }
}

fn unit_of(score: &str) -> &'static str {
    SCORES
        .iter()
        .find(|(n, _)| *n == score)
        .map_or("", |(_, u)| u)
}

/// The value of a numeric model key such as `mechanism.l2`.
fn model_value(model: &Model, key: &str) -> Result<f64> {
    let table = model.to_table();
    let mut parts = key.split('.');
    let first = table.get(parts.next().unwrap_or_default());
    match parts.fold(first, |v, part| v.and_then(|t| t.get(part))) {
        Some(toml::Value::Float(x)) => Ok(*x),
        Some(toml::Value::Integer(i)) => Ok(*i as f64),
        Some(other) => bail!("the base design's {key} = {other} is not a number"),
        None => bail!("the base design has no key {key}"),
    }
}

/// The model of a `best.json` written by `vamp optimise`.
pub(crate) fn read_best(path: &Path) -> Result<Model> {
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

fn file_stem(key: &str) -> String {
    key.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// Run `vamp sensitivity`.
pub fn sensitivity(study: &Path, out: &Path, args: &SensitivityArgs) -> Result<()> {
    let (spec, study_base) = crate::study::load(study)?;
    crate::study::spec::require_numeric(&spec.variables, "sensitivity study")
        .with_context(|| format!("in study file {}", study.display()))?;
    let mut settings = spec.sensitivity.clone().unwrap_or_default();
    if let Some(m) = &args.method {
        settings.method = Method::parse(m).context("--method")?;
    }
    settings
        .validate()
        .with_context(|| format!("in study file {}", study.display()))?;
    let method = settings.method;
    let scores = settings.scores_for(&spec);
    let vars = &spec.variables;

    // the base design: the study's, or the model of a best.json
    let (base_model, source) = match &args.at {
        Some(p) => (read_best(p)?, format!("the model of `{}`", p.display())),
        None => (study_base, "the study's `[base]`".to_string()),
    };
    let base_values: Vec<f64> = vars
        .iter()
        .map(|v| model_value(&base_model, &v.key))
        .collect::<Result<_>>()?;
    if matches!(method, Method::Oat | Method::Local) {
        for (v, x) in vars.iter().zip(&base_values) {
            let tol = 1e-9 * (v.max - v.min);
            if *x < v.min - tol || *x > v.max + tol {
                bail!(
                    "the base design's {} = {x} lies outside the variable's bounds [{}, {}]; widen them or choose another base",
                    v.key,
                    v.min,
                    v.max
                );
            }
        }
    }
    let base_unit: Vec<f64> = vars
        .iter()
        .zip(&base_values)
        .map(|(v, x)| v.unit(*x))
        .collect();

    // the nominal run of every design, journaled
    let mut nominal = spec.clone();
    nominal.objective.robust = Some(Robust::None);
    let journal = open_journal(out, args.resume)?;
    let pool = pool(args.threads)?;
    let pb = progress(0, args.quiet);
    pb.set_message(method.name());
    let ev =
        Evaluator::new(&nominal, base_model.clone(), Some(&journal)).with_observer(|_| pb.inc(1));
    let resp = StudyResponse {
        ev: &ev,
        scores: &scores,
        pb: &pb,
    };
    let start = Instant::now();
    let seed = spec.study.seed;
    let result = pool.install(|| match method {
        Method::Oat => MethodResult::Oat(oat::run(&resp, vars, &base_unit, &settings.oat)),
        Method::Local => MethodResult::Local(local::run(&resp, vars, &base_unit, &settings.local)),
        Method::Morris => {
            MethodResult::Morris(morris::run(&resp, vars.len(), &settings.morris, seed))
        }
        Method::Sobol => MethodResult::Sobol(sobol::run(&resp, vars.len(), &settings.sobol, seed)),
    });
    pb.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let records = ev.records();
    let name = method.name();
    write_evaluations(&out.join(format!("{name}_evaluations.csv")), &ev, &records)?;

    let score_names: Vec<(&str, &str)> = scores.iter().map(|s| (s.as_str(), unit_of(s))).collect();
    let figures = write_figures(out, &spec.study.name, vars, &result, &records, &score_names)?;

    let mut not_ok = BTreeMap::new();
    for r in &records {
        if r.eval.status != "ok" {
            *not_ok.entry(r.eval.status.clone()).or_insert(0) += 1;
        }
    }
    let reused = records.iter().filter(|r| r.reused).count();
    let simulations = records
        .iter()
        .filter(|r| !r.reused)
        .map(|r| r.eval.simulations)
        .sum();
    let ranking = scores
        .iter()
        .enumerate()
        .map(|(o, s)| {
            (
                s.clone(),
                ranked(&result, o)
                    .into_iter()
                    .map(|i| vars[i].key.clone())
                    .collect(),
            )
        })
        .collect();
    let mut command = format!(
        "vamp sensitivity {} --out {} --method {name}",
        study.display(),
        out.display()
    );
    if let Some(p) = &args.at {
        let _ = write!(command, " --at {}", p.display());
    }
    let report = Report {
        study: spec.study.name.clone(),
        study_file: study.display().to_string(),
        command,
        vamp_version: env!("CARGO_PKG_VERSION").into(),
        seed,
        base: BaseDesign {
            source,
            values: base_values,
        },
        variables: vars.clone(),
        scores: score_names
            .iter()
            .map(|(n, u)| ScoreInfo {
                name: n.to_string(),
                unit: u.to_string(),
            })
            .collect(),
        settings,
        evaluations: records.len(),
        reused,
        simulations,
        not_ok,
        wall_time_s: wall,
        threads: pool.current_num_threads(),
        ranking,
        figures,
        result,
    };
    write_indices(&out.join(format!("{name}.csv")), &report)?;
    crate::report::files::write_json(
        &out.join(format!("{name}.json")),
        &report,
        Some(report.seed),
    )?;
    let mut reports = vec![report.clone()];
    for m in Method::ALL {
        if m == method {
            continue;
        }
        let p = out.join(format!("{}.json", m.name()));
        if let Ok(text) = std::fs::read_to_string(&p) {
            match serde_json::from_str::<Report>(&text) {
                Ok(r) if r.study == report.study => reports.push(r),
                Ok(_) => eprintln!(
                    "warning: {} belongs to another study; left out of the README",
                    p.display()
                ),
                Err(e) => eprintln!(
                    "warning: {} could not be read ({e}); left out of the README",
                    p.display()
                ),
            }
        }
    }
    reports.sort_by_key(Report::method);
    crate::report::files::write_atomic(out.join("README.md"), readme(&reports))?;

    let failed: usize = report.not_ok.values().sum();
    crate::outln!(
        "{}: {name}, {} evaluations ({} answered from the journal or an identical request, {} not ok, {} simulations) in {:.1} s on {} threads",
        report.study,
        report.evaluations,
        reused,
        failed,
        simulations,
        wall,
        report.threads
    );
    for (s, order) in &report.ranking {
        crate::outln!("  {s}: {}", order.join(" > "));
    }
    crate::outln!("results in {}", out.display());
    Ok(())
}

/// The method's figures in `out`; returns their PNG file names.
fn write_figures(
    out: &Path,
    title: &str,
    vars: &[Variable],
    result: &MethodResult,
    records: &[Record],
    scores: &[(&str, &str)],
) -> Result<Vec<String>> {
    let stem = match result {
        MethodResult::Oat(r) => {
            let by_tag: HashMap<(usize, usize), &Evaluation> = records
                .iter()
                .map(|r| ((r.stream, r.seq), &r.eval))
                .collect();
            let mut figures = Vec::new();
            for (i, (v, sw)) in vars.iter().zip(&r.sweeps).enumerate() {
                // sweep i is stream i + 1, its points numbered in order
                let status: Vec<PointStatus> = (0..sw.values.len())
                    .map(|k| match by_tag.get(&(i + 1, k)) {
                        Some(e) if e.status == "ok" => PointStatus::Ok,
                        Some(e) if e.status == "limit" => PointStatus::Limit(
                            scores
                                .iter()
                                .map(|(s, _)| e.scores.get(*s).copied().flatten())
                                .collect(),
                        ),
                        _ => PointStatus::Failed,
                    })
                    .collect();
                let stem = format!("oat_{}", file_stem(&v.key));
                write_figure(out, &stem, &figs::oat_sweep(title, v, sw, &status, scores))?;
                figures.push(format!("{stem}.png"));
            }
            return Ok(figures);
        }
        MethodResult::Local(r) => {
            write_figure(out, "local_tornado", &figs::tornado(title, vars, r, scores))?;
            "local_tornado"
        }
        MethodResult::Morris(r) => {
            write_figure(out, "morris", &figs::morris(title, vars, r, scores))?;
            "morris"
        }
        MethodResult::Sobol(r) => {
            write_figure(out, "sobol", &figs::sobol(title, vars, r, scores))?;
            "sobol"
        }
    };
    Ok(vec![format!("{stem}.png")])
}

/// Variables from the most to the least influential on output `o`:
/// OAT by swing, local by [`Outcome::rank_key`] (jumps first, failures last),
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

/// A number with 4 significant digits, or "n/a".
fn num(v: Option<f64>) -> String {
    match v {
        None => "n/a".into(),
        Some(0.0) => "0".into(),
        Some(x) if x.is_finite() && (1e-3..1e5).contains(&x.abs()) => {
            let decimals = (3 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
            format!("{x:.decimals$}")
        }
        Some(x) => format!("{x:.3e}"),
    }
}

/// A location with its bracket, with the digits the bracket resolves.
fn located(at: f64, bracket: &[f64; 2]) -> String {
    let half = 0.5 * (bracket[1] - bracket[0]).abs();
    if half.is_nan() || half <= 0.0 || at == 0.0 {
        return num(Some(at));
    }
    if (1e-3..1e5).contains(&at.abs()) {
        let decimals = ((-half.log10()).ceil() as i32 + 1).clamp(0, 15) as usize;
        format!("{at:.decimals$} ± {half:.1e}")
    } else {
        let digits = ((at.abs() / half).log10().ceil() as i32 + 1).clamp(1, 15) as usize;
        format!("{at:.digits$e} ± {half:.1e}", digits = digits - 1)
    }
}

fn csv_num(v: Option<f64>) -> String {
    v.map(|x| format!("{x:e}")).unwrap_or_default()
}

/// `DIR/<method>.csv`: one row per score and variable, in rank order.
fn write_indices(path: &Path, rep: &Report) -> Result<()> {
    let mut w = crate::report::files::csv_writer(path)?;
    let head: &[&str] = match rep.result {
        MethodResult::Oat(_) => &[
            "score_at_base",
            "min",
            "max",
            "variable_at_min",
            "variable_at_max",
            "swing",
            "relative_swing",
            "points",
            "failed",
            "failed_at",
        ],
        MethodResult::Local(_) => &[
            "score_at_base",
            "kind",
            "stencil",
            "elasticity",
            "elasticity_error",
            "df_dp",
            "df_dp_error",
            "df_du",
            "df_du_error",
            "jump",
            "relative_jump",
            "jump_at",
            "bracket_low",
            "bracket_high",
            "failed_points",
            "nearest_failure",
        ],
        MethodResult::Morris(_) => &[
            "mu",
            "mu_star",
            "mu_star_low",
            "mu_star_high",
            "sigma",
            "sigma_low",
            "sigma_high",
            "effects",
            "failed",
        ],
        MethodResult::Sobol(_) => &[
            "s1",
            "s1_low",
            "s1_high",
            "st",
            "st_low",
            "st_high",
            "rows_used",
            "rows_dropped",
            "note",
        ],
    };
    let mut header = vec!["score", "unit", "rank", "variable", "base_value"];
    header.extend_from_slice(head);
    w.write_record(&header)?;
    for (o, s) in rep.scores.iter().enumerate() {
        let mut order = ranked(&rep.result, o);
        for i in 0..rep.variables.len() {
            if !order.contains(&i) {
                order.push(i);
            }
        }
        for (rank, &i) in order.iter().enumerate() {
            let mut row = vec![
                s.name.clone(),
                s.unit.clone(),
                (rank + 1).to_string(),
                rep.variables[i].key.clone(),
                csv_num(Some(rep.base.values[i])),
            ];
            match &rep.result {
                MethodResult::Oat(r) => {
                    let x = &r.indices[i][o];
                    row.extend([
                        csv_num(x.base),
                        csv_num(x.min),
                        csv_num(x.max),
                        csv_num(x.at_min),
                        csv_num(x.at_max),
                        csv_num(x.swing),
                        csv_num(x.relative_swing),
                        x.points.to_string(),
                        x.failed.to_string(),
                        x.failed_at
                            .iter()
                            .map(|v| format!("{v:e}"))
                            .collect::<Vec<_>>()
                            .join(" "),
                    ]);
                }
                MethodResult::Local(r) => {
                    let x = &r.indices[i][o];
                    let st = format!("{:?}", r.probes[i].stencil).to_lowercase();
                    let mut cells = vec![String::new(); 16];
                    cells[0] = csv_num(x.base);
                    cells[2] = st;
                    match &x.outcome {
                        Outcome::Derivative {
                            df_du,
                            df_du_error,
                            df_dp,
                            df_dp_error,
                            elasticity,
                            elasticity_error,
                        } => {
                            cells[1] = "derivative".into();
                            cells[3] = csv_num(*elasticity);
                            cells[4] = csv_num(*elasticity_error);
                            cells[5] = csv_num(Some(*df_dp));
                            cells[6] = csv_num(Some(*df_dp_error));
                            cells[7] = csv_num(Some(*df_du));
                            cells[8] = csv_num(Some(*df_du_error));
                        }
                        Outcome::Jump {
                            jump,
                            relative_jump,
                            at,
                            bracket,
                            rough,
                            ..
                        } => {
                            cells[1] = if *rough { "jump (rough)" } else { "jump" }.into();
                            cells[9] = csv_num(Some(*jump));
                            cells[10] = csv_num(*relative_jump);
                            cells[11] = csv_num(Some(*at));
                            cells[12] = csv_num(Some(bracket[0]));
                            cells[13] = csv_num(Some(bracket[1]));
                        }
                        Outcome::Failed {
                            failed_points,
                            nearest,
                        } => {
                            cells[1] = "failed".into();
                            cells[14] = failed_points.to_string();
                            cells[15] = csv_num(Some(*nearest));
                        }
                    }
                    row.extend(cells);
                }
                MethodResult::Morris(r) => {
                    let x = &r.indices[i][o];
                    row.extend([
                        csv_num(x.mu),
                        csv_num(x.mu_star),
                        csv_num(x.mu_star_ci.map(|c| c[0])),
                        csv_num(x.mu_star_ci.map(|c| c[1])),
                        csv_num(x.sigma),
                        csv_num(x.sigma_ci.map(|c| c[0])),
                        csv_num(x.sigma_ci.map(|c| c[1])),
                        x.effects.to_string(),
                        x.failed.to_string(),
                    ]);
                }
                MethodResult::Sobol(r) => {
                    let out = &r.outputs[o];
                    let x = out.indices.as_ref().map(|v| &v[i]);
                    row.extend([
                        csv_num(x.map(|x| x.s1)),
                        csv_num(x.map(|x| x.s1_ci[0])),
                        csv_num(x.map(|x| x.s1_ci[1])),
                        csv_num(x.map(|x| x.st)),
                        csv_num(x.map(|x| x.st_ci[0])),
                        csv_num(x.map(|x| x.st_ci[1])),
                        out.rows_used.to_string(),
                        out.rows_dropped.to_string(),
                        out.note.clone().unwrap_or_default(),
                    ]);
                }
            }
            w.write_record(&row)?;
        }
    }
    crate::report::files::finish_csv(w)?;
    Ok(())
}

fn measure(m: Method) -> &'static str {
    match m {
        Method::Oat => "swing over the bounds",
        Method::Local => "size of the elasticity (jumps first)",
        Method::Morris => "mu*",
        Method::Sobol => "total index ST",
    }
}

fn heading(m: Method) -> &'static str {
    match m {
        Method::Oat => "One at a time (`oat`)",
        Method::Local => "Local elasticities (`local`)",
        Method::Morris => "Morris elementary effects (`morris`)",
        Method::Sobol => "Sobol indices (`sobol`)",
    }
}

/// `DIR/README.md` from the reports of every method the folder holds.
pub fn readme(reports: &[Report]) -> String {
    let mut s = String::new();
    let Some(first) = reports.first() else {
        return s;
    };
    let _ = writeln!(s, "# Sensitivity study `{}`\n", first.study);
    let _ = writeln!(
        s,
        "Generated by `vamp sensitivity` (vamp {}) from `{}`; every table, figure and \
         number below comes from the files beside this README (`<method>.json`, \
         `<method>.csv`, `<method>_evaluations.csv`, `journal.jsonl`). Rerun a method \
         with its command below; `--resume` answers every design already in the journal.\n",
        first.vamp_version, first.study_file
    );
    let _ = writeln!(s, "Base design: {}.\n", first.base.source);
    let _ = writeln!(
        s,
        "| variable | min | max | scale | base value |\n|---|---|---|---|---|"
    );
    for (v, x) in first.variables.iter().zip(&first.base.values) {
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {} | {} |",
            v.key,
            num(Some(v.min)),
            num(Some(v.max)),
            if v.log { "log" } else { "linear" },
            num(Some(*x))
        );
    }
    let names: Vec<String> = first
        .scores
        .iter()
        .map(|x| format!("`{}` ({})", x.name, x.unit))
        .collect();
    let _ = writeln!(
        s,
        "\nScores: {}. Each design is scored by its nominal run (no robust ensemble). \
         An evaluation counts as failed when its run did not end with status `ok` \
         (it hit the hard limit, diverged, or the model rejected the design) or the \
         score is undefined there; each method's section says what it does with failures.\n",
        names.join(", ")
    );

    let _ = writeln!(s, "## Ranking\n");
    let _ = writeln!(s, "Most influential first.\n");
    let _ = writeln!(
        s,
        "| method | measure | score | ranking |\n|---|---|---|---|"
    );
    for r in reports {
        for sc in &r.scores {
            let order = r.ranking.get(&sc.name).cloned().unwrap_or_default();
            let order: Vec<String> = order.iter().map(|k| format!("`{k}`")).collect();
            let _ = writeln!(
                s,
                "| {} | {} | `{}` | {} |",
                r.method().name(),
                measure(r.method()),
                sc.name,
                if order.is_empty() {
                    "n/a".into()
                } else {
                    order.join(" > ")
                }
            );
        }
    }

    let _ = writeln!(s, "\n## Runs\n");
    let _ = writeln!(
        s,
        "| method | command | evaluations | reused | simulations run | not ok | wall time | threads |\n|---|---|---|---|---|---|---|---|"
    );
    for r in reports {
        let not_ok: Vec<String> = r.not_ok.iter().map(|(k, n)| format!("{n} {k}")).collect();
        let _ = writeln!(
            s,
            "| {} | `{}` | {} | {} | {} | {} | {:.1} s | {} |",
            r.method().name(),
            r.command,
            r.evaluations,
            r.reused,
            r.simulations,
            if not_ok.is_empty() {
                "0".into()
            } else {
                not_ok.join(", ")
            },
            r.wall_time_s,
            r.threads
        );
    }
    let _ = writeln!(
        s,
        "\nWall time: the evaluations and the indices of one command, on the machine and \
         with the threads that ran it. Reused: evaluations answered without simulating, \
         from the journal or by an identical design requested earlier in the same command \
         (a method's base design, a bisection point shared by two scores). Not ok: \
         evaluations whose run did not end `ok`, by status.\n"
    );
    for r in reports {
        section(&mut s, r, &first.base);
    }
    s
}

fn section(s: &mut String, r: &Report, base: &BaseDesign) {
    let m = r.method();
    let _ = writeln!(s, "## {}\n", heading(m));
    if r.base != *base {
        let vals: Vec<String> = r
            .variables
            .iter()
            .zip(&r.base.values)
            .map(|(v, x)| format!("`{}` = {}", v.key, num(Some(*x))))
            .collect();
        let _ = writeln!(
            s,
            "Base design of this method: {} ({}).\n",
            r.base.source,
            vals.join(", ")
        );
    }
    match &r.result {
        MethodResult::Oat(res) => oat_section(s, r, res),
        MethodResult::Local(res) => local_section(s, r, res),
        MethodResult::Morris(res) => morris_section(s, r, res),
        MethodResult::Sobol(res) => sobol_section(s, r, res),
    }
    for f in &r.figures {
        let _ = writeln!(s, "![{f}]({f})\n");
    }
}

fn order_of(r: &Report, o: usize) -> Vec<usize> {
    let mut order = ranked(&r.result, o);
    for i in 0..r.variables.len() {
        if !order.contains(&i) {
            order.push(i);
        }
    }
    order
}

fn oat_section(s: &mut String, r: &Report, res: &OatResult) {
    let _ = writeln!(
        s,
        "Each variable swept across its bounds at {} evenly spaced unit coordinates \
         (log-spaced values for a log-scaled variable) plus its base value, the others \
         held at the base design. The swing is the largest minus the least score over \
         the points that ran `ok`; failed points are left out of the swing and counted \
         (their values in `oat.csv`). In the plots, runs that hit the hard limit are red \
         dots (scored over the span they ran, so not comparable), points without a \
         score are red dashed lines, and the base design is orange.\n",
        r.settings.oat.points
    );
    for (o, sc) in r.scores.iter().enumerate() {
        let _ = writeln!(s, "**`{}`** ({})\n", sc.name, sc.unit);
        let _ = writeln!(
            s,
            "| rank | variable | at base | least (at) | largest (at) | swing | swing / base | failed |\n|---|---|---|---|---|---|---|---|"
        );
        for (k, &i) in order_of(r, o).iter().enumerate() {
            let x = &res.indices[i][o];
            let _ = writeln!(
                s,
                "| {} | `{}` | {} | {} ({}) | {} ({}) | {} | {} | {} of {} |",
                k + 1,
                r.variables[i].key,
                num(x.base),
                num(x.min),
                num(x.at_min),
                num(x.max),
                num(x.at_max),
                num(x.swing),
                x.relative_swing
                    .map_or("n/a".into(), |v| format!("{:.1} %", 100.0 * v)),
                x.failed,
                x.points
            );
        }
        let _ = writeln!(s);
    }
}

fn local_section(s: &mut String, r: &Report, res: &LocalResult) {
    let st = &r.settings.local;
    let _ = writeln!(
        s,
        "Elasticities `e = d ln(score) / d ln(p)` at the base design by finite differences. \
         The step is `h = {}` of each variable's range in unit coordinates (of its log range \
         for a log-scaled variable), the same share of the declared range for every \
         variable; the stencil is `u0 + {{-2, -1, 0, 1, 2}} h`, one-sided \
         (`u0 + {{0..4}} h` or its mirror) within `2h` of a bound. The derivative is the \
         second-order difference with step `h`; its error is estimated from the one with \
         step `2h` as `|D(2h) - D(h)| / 3` (Richardson). Where the four increments \
         between neighbouring stencil points spread by more than half the largest (and it \
         exceeds {} of the score), the largest one's interval is bisected {} times: if the \
         change across the final bracket does not shrink with it, the score jumps there (a \
         controller decision flips) and the jump, its location and bracket are reported \
         instead of a derivative (\"rough\": the rest of the stencil is uneven too, more \
         jumps lie inside the step); if it shrinks, the derivative stands. A variable whose \
         stencil holds a failed point gets no derivative (`failed`, with the value of the \
         failure nearest the base). `df/du` in `local.csv` is the derivative per whole \
         range of the variable, for comparing variables on the study's own scale.\n",
        st.step, st.jump_floor, st.bisections
    );
    for (o, sc) in r.scores.iter().enumerate() {
        let _ = writeln!(s, "**`{}`** ({})\n", sc.name, sc.unit);
        let _ = writeln!(s, "| rank | variable | elasticity | df/dp ({} per SI unit) | note |\n|---|---|---|---|---|", sc.unit);
        for (k, &i) in order_of(r, o).iter().enumerate() {
            let x = &res.indices[i][o];
            let v = &r.variables[i];
            let stencil = res.probes[i].stencil;
            let side = if stencil == local::Stencil::Central {
                String::new()
            } else {
                format!("{stencil:?} stencil (near a bound)").to_lowercase()
            };
            let (e, d, note) = match &x.outcome {
                Outcome::Derivative {
                    elasticity,
                    elasticity_error,
                    df_dp,
                    df_dp_error,
                    ..
                } => (
                    match (elasticity, elasticity_error) {
                        (Some(e), Some(err)) => format!("{} ± {}", num(Some(*e)), num(Some(*err))),
                        _ => "n/a (score 0 at the base)".into(),
                    },
                    format!("{} ± {}", num(Some(*df_dp)), num(Some(*df_dp_error))),
                    side,
                ),
                Outcome::Jump {
                    jump,
                    relative_jump,
                    at,
                    bracket,
                    below,
                    above,
                    rough,
                } => (
                    "jump".into(),
                    "n/a".into(),
                    format!(
                        "{}jumps by {} ({}) from {} to {} at `{}` = {}",
                        if *rough {
                            "rough: the largest of several jumps; "
                        } else {
                            ""
                        },
                        num(Some(*jump)),
                        relative_jump.map_or("n/a".into(), |v| format!("{:+.1} %", 100.0 * v)),
                        num(Some(*below)),
                        num(Some(*above)),
                        v.key,
                        located(*at, bracket)
                    ),
                ),
                Outcome::Failed {
                    failed_points,
                    nearest,
                } => (
                    "failed".into(),
                    "n/a".into(),
                    format!(
                        "{failed_points} failed point(s) in the stencil, the nearest at {}",
                        num(Some(*nearest))
                    ),
                ),
            };
            let _ = writeln!(s, "| {} | `{}` | {e} | {d} | {note} |", k + 1, v.key);
        }
        let _ = writeln!(s);
    }
}

fn morris_section(s: &mut String, r: &Report, res: &MorrisResult) {
    let st = &r.settings.morris;
    let _ = writeln!(
        s,
        "{} trajectories on a {}-level grid (step {:.4} of each range), {} evaluations. An \
         elementary effect is the change of the score over one step divided by the step, \
         in unit coordinates: the score's change across the variable's whole range, \
         linearised. `mu*` (the mean |effect|) ranks the overall influence, `sigma` (the \
         standard deviation of the effects) measures non-linearity and interactions: \
         `sigma / mu*` below about 0.1 is a nearly linear, additive effect, above 1 a \
         strongly non-linear or interacting one. Intervals: {:.0} % percentile bootstrap \
         over the variable's effects ({} resamples). An effect with a failed end is \
         dropped and counted; the measures are over the effects that exist.\n",
        st.trajectories,
        st.levels,
        res.delta,
        r.evaluations,
        100.0 * st.confidence,
        st.bootstrap
    );
    for (o, sc) in r.scores.iter().enumerate() {
        let _ = writeln!(s, "**`{}`** ({} per range)\n", sc.name, sc.unit);
        let _ = writeln!(
            s,
            "| rank | variable | mu* [interval] | sigma [interval] | mu | sigma / mu* | effects (failed) |\n|---|---|---|---|---|---|---|"
        );
        for (k, &i) in order_of(r, o).iter().enumerate() {
            let x = &res.indices[i][o];
            let ci = |c: Option<[f64; 2]>| {
                c.map_or(String::new(), |c| {
                    format!(" [{}, {}]", num(Some(c[0])), num(Some(c[1])))
                })
            };
            let ratio = match (x.sigma, x.mu_star) {
                (Some(a), Some(b)) if b > 0.0 => format!("{:.2}", a / b),
                _ => "n/a".into(),
            };
            let _ = writeln!(
                s,
                "| {} | `{}` | {}{} | {}{} | {} | {ratio} | {} ({}) |",
                k + 1,
                r.variables[i].key,
                num(x.mu_star),
                ci(x.mu_star_ci),
                num(x.sigma),
                ci(x.sigma_ci),
                num(x.mu),
                x.effects,
                x.failed
            );
        }
        let _ = writeln!(s);
    }
}

fn sobol_section(s: &mut String, r: &Report, res: &SobolResult) {
    let st = &r.settings.sobol;
    let _ = writeln!(
        s,
        "A Saltelli sample of {} random rows (matrices A, B and one AB_i per variable: {} \
         evaluations). First-order indices `S1` by the estimator of Saltelli et al. (2010), \
         total indices `ST` by Jansen's (1999), on outputs centred on their mean. `S1` is \
         the share of the score's variance due to the variable alone, `ST` the share it \
         takes part in with its interactions; `1 - sum S1` is the interactions' share. \
         Intervals: {:.0} % percentile bootstrap over the rows ({} resamples); estimates \
         can stray slightly outside [0, 1] by sampling error. The estimators use only the \
         complete rows (every evaluation of the row ran `ok` with a score): the rows \
         dropped are counted below, and with drops the indices describe the score on the \
         feasible part of the box.\n",
        res.samples,
        res.evaluations,
        100.0 * st.confidence,
        st.bootstrap
    );
    for (o, sc) in r.scores.iter().enumerate() {
        let out = &res.outputs[o];
        let _ = writeln!(s, "**`{}`** ({})\n", sc.name, sc.unit);
        let Some(idx) = &out.indices else {
            let _ = writeln!(
                s,
                "No indices: {} ({} rows used, {} dropped).\n",
                out.note.as_deref().unwrap_or("undefined"),
                out.rows_used,
                out.rows_dropped
            );
            continue;
        };
        let _ = writeln!(
            s,
            "| rank | variable | S1 [interval] | ST [interval] |\n|---|---|---|---|"
        );
        for (k, &i) in order_of(r, o).iter().enumerate() {
            let x = &idx[i];
            let _ = writeln!(
                s,
                "| {} | `{}` | {:.3} [{:.3}, {:.3}] | {:.3} [{:.3}, {:.3}] |",
                k + 1,
                r.variables[i].key,
                x.s1,
                x.s1_ci[0],
                x.s1_ci[1],
                x.st,
                x.st_ci[0],
                x.st_ci[1]
            );
        }
        let sum: f64 = idx.iter().map(|x| x.s1).sum();
        let _ = writeln!(
            s,
            "\n{} rows used, {} dropped for failures; mean {} {u}, standard deviation {} {u}; sum of S1 = {:.3}.\n",
            out.rows_used,
            out.rows_dropped,
            num(out.mean),
            num(out.variance.map(f64::sqrt)),
            sum,
            u = sc.unit
        );
    }
}
