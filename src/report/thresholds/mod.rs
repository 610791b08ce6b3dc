//! The files of `vamp thresholds`: thresholds.json, sweep.csv,
//! assumptions.csv, the figures ([`figures`]) and the generated README
//! ([`readme`](mod@readme)), and the lines the command prints when it is done.

pub mod figures;
pub mod readme;

pub use figures::{ASSUMPTION_FIGURE, DECAY_FIGURE};
pub use readme::{interval_text, plateau_text, readme};

use super::files;
use super::format::csv_opt;
use super::plot::write_figure;
use crate::study::thresholds::{Plateau, ThresholdReport};
use anyhow::Result;
use std::path::Path;

/// thresholds.json, sweep.csv, assumptions.csv, the figures and README.md.
pub fn write(out: &Path, report: &ThresholdReport) -> Result<()> {
    files::write_json(
        &out.join("thresholds.json"),
        report,
        Some(report.study.study.seed),
    )?;
    let mut csv = files::csv_writer(out.join("sweep.csv"))?;
    csv.write_record([
        "mechanism",
        "threshold (rad)",
        "status",
        "limit_time (s)",
        "decay_rate_energy nominal (1/s)",
        "decay_rate_energy robust mean (1/s)",
        "feasible",
        "min_reach_margin (m)",
        "ramps",
        "reason",
    ])?;
    for m in &report.mechanisms {
        for r in &m.sweep {
            csv.write_record([
                m.name.clone(),
                format!("{:e}", r.threshold),
                r.status.to_string(),
                csv_opt(r.limit_time),
                csv_opt(r.nominal),
                csv_opt(r.robust),
                r.feasible.to_string(),
                csv_opt(r.min_reach_margin),
                r.ramps.map(|v| v.to_string()).unwrap_or_default(),
                r.reason.clone().unwrap_or_default(),
            ])?;
        }
    }
    files::finish_csv(csv)?;
    let mut csv = files::csv_writer(out.join("assumptions.csv"))?;
    csv.write_record([
        "key",
        "value",
        "mechanism",
        "nominal optimum (rad)",
        "nominal decay rate (1/s)",
        "plateau lo (rad)",
        "plateau hi (rad)",
        "robust optimum (rad)",
        "robust decay rate (1/s)",
        "robust plateau lo (rad)",
        "robust plateau hi (rad)",
        "nominal decay rate at the paper's threshold (1/s)",
    ])?;
    for p in &report.assumptions {
        let n = p.nominal;
        let r = p.robust;
        csv.write_record([
            p.key.clone(),
            format!("{:e}", p.value),
            p.mechanism.clone(),
            csv_opt(n.map(|p| p.at)),
            csv_opt(n.map(|p| p.value)),
            csv_opt(n.map(|p| p.lo)),
            csv_opt(n.map(|p| p.hi)),
            csv_opt(r.map(|p| p.at)),
            csv_opt(r.map(|p| p.value)),
            csv_opt(r.map(|p| p.lo)),
            csv_opt(r.map(|p| p.hi)),
            csv_opt(p.at_paper),
        ])?;
    }
    files::finish_csv(csv)?;
    write_figure(out, DECAY_FIGURE, &figures::decay_figure(report))?;
    if !report.assumptions.is_empty() {
        write_figure(out, ASSUMPTION_FIGURE, &figures::assumption_figure(report))?;
    }
    let readme = readme(report, DECAY_FIGURE, ASSUMPTION_FIGURE);
    files::write_atomic(out.join("README.md"), readme)?;
    Ok(())
}

/// The lines `vamp thresholds` prints when it is done: the cost, each
/// mechanism's optima and whether the paper's ordering holds.
pub fn summary(report: &ThresholdReport) -> Vec<String> {
    let mut lines = vec![format!(
        "{}: {} evaluations ({} answered from the journal or an identical request, {} simulations) in {:.1} s on {} threads",
        report.study.study.name,
        report.evaluations,
        report.reused,
        report.simulations,
        report.wall_time_s,
        report.threads
    )];
    for m in &report.mechanisms {
        let show = |p: Option<Plateau>| {
            p.map_or("none feasible".to_string(), |p| {
                format!(
                    "{:.4} rad ({:.4} 1/s; plateau [{:.4}, {:.4}])",
                    p.at, p.value, p.lo, p.hi
                )
            })
        };
        lines.push(format!(
            "{}: paper {:.2} rad; nominal optimum {}; robust optimum {}",
            m.name,
            m.paper,
            show(m.nominal_plateau),
            show(m.robust_plateau)
        ));
    }
    if let Some(o) = &report.ordering {
        lines.push(format!(
            "the paper's ordering ({} tuned lower than {}): {}",
            o.lower,
            o.higher,
            if o.nominal { "holds" } else { "does not hold" }
        ));
    }
    lines
}
