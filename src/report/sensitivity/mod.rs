//! The files of `vamp sensitivity`: `<method>_evaluations.csv`, the
//! method's figures ([`figures`]), `<method>.csv` ([`indices`]),
//! `<method>.json` and the README over every method the folder holds
//! ([`readme`](mod@readme)), and the lines the command prints when it is done.

pub mod figures;
pub mod indices;
pub mod readme;

pub use figures::PointStatus;
pub use readme::readme;

use super::evaluations::write_evaluations;
use super::files;
use super::plot::write_figure;
use crate::study::evaluate::{Evaluation, Record};
use crate::study::sensitivity::oat;
use crate::study::sensitivity::report::{MethodResult, Report};
use crate::study::sensitivity::Method;
use crate::study::spec::{StudySpec, Variable};
use anyhow::Result;
use std::collections::HashMap;
use std::path::Path;

/// Write a method's files into `out` (filling in `report.figures`) and the
/// README over every method's report there. `evaluated` is the study as
/// its evaluator saw it. Returns the warnings about reports left out of the
/// README.
pub fn write(
    out: &Path,
    report: &mut Report,
    evaluated: &StudySpec,
    records: &[Record],
) -> Result<Vec<String>> {
    let method = report.method();
    let name = method.name();
    write_evaluations(
        &out.join(format!("{name}_evaluations.csv")),
        evaluated,
        records,
    )?;
    let score_names: Vec<(&str, &str)> = report
        .scores
        .iter()
        .map(|s| (s.name.as_str(), s.unit.as_str()))
        .collect();
    report.figures = write_figures(
        out,
        &report.study,
        &report.variables,
        &report.result,
        records,
        &score_names,
    )?;
    indices::write_indices(&out.join(format!("{name}.csv")), report)?;
    files::write_json(
        &out.join(format!("{name}.json")),
        &*report,
        Some(report.seed),
    )?;
    let mut warnings = Vec::new();
    let mut reports = vec![report.clone()];
    for m in Method::ALL {
        if m == method {
            continue;
        }
        let p = out.join(format!("{}.json", m.name()));
        if let Ok(text) = std::fs::read_to_string(&p) {
            match serde_json::from_str::<Report>(&text) {
                Ok(r) if r.study == report.study => reports.push(r),
                Ok(_) => warnings.push(format!(
                    "warning: {} belongs to another study; left out of the README",
                    p.display()
                )),
                Err(e) => warnings.push(format!(
                    "warning: {} could not be read ({e}); left out of the README",
                    p.display()
                )),
            }
        }
    }
    reports.sort_by_key(Report::method);
    files::write_atomic(out.join("README.md"), readme(&reports))?;
    Ok(warnings)
}

/// The lines `vamp sensitivity` prints when it is done: the cost and the
/// ranking of the variables for each score.
pub fn summary(report: &Report) -> Vec<String> {
    let failed: usize = report.not_ok.values().sum();
    let mut lines = vec![format!(
        "{}: {}, {} evaluations ({} answered from the journal or an identical request, {} not ok, {} simulations) in {:.1} s on {} threads",
        report.study,
        report.method().name(),
        report.evaluations,
        report.reused,
        failed,
        report.simulations,
        report.wall_time_s,
        report.threads
    )];
    for (s, order) in &report.ranking {
        lines.push(format!("  {s}: {}", order.join(" > ")));
    }
    lines
}

fn file_stem(key: &str) -> String {
    key.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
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
                // the points of sweep i, numbered in order
                let status: Vec<PointStatus> = (0..sw.values.len())
                    .map(|k| match by_tag.get(&(oat::sweep_stream(i), k)) {
                        Some(e) if e.status.is_ok() => PointStatus::Ok,
                        Some(e) if e.status == crate::study::evaluate::EvalStatus::Limit => {
                            PointStatus::Limit(
                                scores
                                    .iter()
                                    .map(|(s, _)| e.scores.get(*s).copied().flatten())
                                    .collect(),
                            )
                        }
                        _ => PointStatus::Failed,
                    })
                    .collect();
                let stem = format!("oat_{}", file_stem(&v.key));
                write_figure(
                    out,
                    &stem,
                    &figures::oat_sweep(title, v, sw, &status, scores),
                )?;
                figures.push(format!("{stem}.png"));
            }
            return Ok(figures);
        }
        MethodResult::Local(r) => {
            write_figure(
                out,
                "local_tornado",
                &figures::tornado(title, vars, r, scores),
            )?;
            "local_tornado"
        }
        MethodResult::Morris(r) => {
            write_figure(out, "morris", &figures::morris(title, vars, r, scores))?;
            "morris"
        }
        MethodResult::Sobol(r) => {
            write_figure(out, "sobol", &figures::sobol(title, vars, r, scores))?;
            "sobol"
        }
    };
    Ok(vec![format!("{stem}.png")])
}
