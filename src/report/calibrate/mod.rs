//! The files of `vamp calibrate`: calibration.json, evaluations.csv, the
//! figures ([`figures`]) and the generated README ([`readme`](mod@readme)), and the
//! lines the command prints when it is done.

pub mod figures;
pub mod readme;

pub use figures::{BEST_SWEEP_FIGURE, CONVERGENCE_FIGURE, SLICE_FIGURE};
pub use readme::readme;

use super::files;
use super::format::csv_opt;
use super::plot::write_figure;
use crate::study::calibrate::{claim_ids, CalibrationReport};
use anyhow::Result;
use std::path::Path;

/// calibration.json, evaluations.csv, the figures and README.md.
pub fn write(out: &Path, report: &CalibrationReport) -> Result<()> {
    files::write_json(
        &out.join("calibration.json"),
        report,
        Some(report.study.study.seed),
    )?;
    let spec = &report.study;
    let mut csv = files::csv_writer(out.join("evaluations.csv"))?;
    let mut header = vec!["seq".to_string()];
    header.extend(spec.variables.iter().map(|v| v.key.clone()));
    header.extend(["status", "mismatch", "reproduces"].map(String::from));
    for m in &spec.mechanisms {
        header.push(format!("{} tuned (rad)", m.name));
        header.push(format!("{} plateau lo (rad)", m.name));
        header.push(format!("{} plateau hi (rad)", m.name));
        header.push(format!("{} distance (rad)", m.name));
    }
    for id in claim_ids() {
        header.push(format!("{id} shortfall"));
    }
    header.push("reason".into());
    csv.write_record(&header)?;
    for (k, e) in report.evaluations.iter().enumerate() {
        let mut row = vec![k.to_string()];
        row.extend(e.values.iter().map(|v| format!("{v:e}")));
        row.push(e.status.to_string());
        row.push(format!("{:e}", e.cost));
        row.push(e.reproduces.to_string());
        for m in &spec.mechanisms {
            let f = e.mechanisms.iter().find(|x| x.name == m.name);
            let p = f.and_then(|f| f.optimum);
            row.push(csv_opt(p.map(|p| p.at)));
            row.push(csv_opt(p.map(|p| p.lo)));
            row.push(csv_opt(p.map(|p| p.hi)));
            row.push(csv_opt(f.map(|f| f.distance)));
        }
        for id in claim_ids() {
            row.push(csv_opt(
                e.claims.iter().find(|c| c.id == id).map(|c| c.shortfall),
            ));
        }
        row.push(e.reason.clone().unwrap_or_default());
        csv.write_record(&row)?;
    }
    files::finish_csv(csv)?;
    write_figure(
        out,
        CONVERGENCE_FIGURE,
        &figures::convergence_figure(report),
    )?;
    if !report.slices.is_empty() {
        write_figure(out, SLICE_FIGURE, &figures::slice_figure(report))?;
    }
    if !report.best_sweeps.is_empty() {
        write_figure(out, BEST_SWEEP_FIGURE, &figures::best_sweep_figure(report))?;
    }
    let readme = readme(report, CONVERGENCE_FIGURE, SLICE_FIGURE, BEST_SWEEP_FIGURE);
    files::write_atomic(out.join("README.md"), readme)?;
    Ok(())
}

/// The lines `vamp calibrate` prints when it is done: the cost, the best
/// set, each mechanism's tuning there and the claims that hold.
pub fn summary(report: &CalibrationReport) -> Vec<String> {
    let mut lines = Vec::new();
    lines.push(format!(
        "{}: {} outer evaluations ({} answered from the journal or an identical request, {} simulations) in {:.1} s on {} threads",
        report.study.study.name,
        report.outer_evaluations,
        report.reused,
        report.simulations,
        report.wall_time_s,
        report.threads
    ));
    if let Some(b) = &report.best {
        let vars: Vec<String> = report
            .study
            .variables
            .iter()
            .zip(&b.values)
            .map(|(v, x)| format!("{} = {x:.5}", v.key))
            .collect();
        lines.push(format!(
            "best mismatch {:.4} ({}): {}",
            b.cost,
            if b.reproduces {
                "reproduces the paper"
            } else {
                "does not reproduce the paper"
            },
            vars.join(", ")
        ));
        for m in &b.mechanisms {
            lines.push(format!(
                "  {}: paper {:.2} rad, tuned {} (distance {:.4} rad)",
                m.name,
                m.paper,
                m.optimum
                    .map(|p| format!("{:.4} rad, plateau [{:.4}, {:.4}]", p.at, p.lo, p.hi))
                    .unwrap_or_else(|| "none feasible".into()),
                m.distance
            ));
        }
        let failing: Vec<&str> = b
            .claims
            .iter()
            .filter(|c| !c.holds)
            .map(|c| c.id.as_str())
            .collect();
        lines.push(format!(
            "  claims: {} of {} hold{}",
            b.claims.len() - failing.len(),
            b.claims.len(),
            if failing.is_empty() {
                String::new()
            } else {
                format!(" (not: {})", failing.join(", "))
            }
        ));
    }
    lines
}
