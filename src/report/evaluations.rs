//! evaluations.csv: one row per evaluation of a study in request order,
//! the table every optimising, comparing and sensitivity command writes.

use super::files::AtomicFile;
use super::format::csv_opt;
use crate::study::evaluate::{Evaluator, Record};
use crate::study::space::{Level, Space};
use crate::study::spec::SCORES;
use crate::study::StudySpec;
use anyhow::Result;
use std::path::Path;

/// One row per evaluation, in request order.
pub fn write_evaluations(path: &Path, spec: &StudySpec, records: &[Record]) -> Result<()> {
    let space = Space::unchecked(&spec.variables);
    let mut w = AtomicFile::create(path)?;
    let mut header = vec!["stream".to_string(), "seq".to_string()];
    header.extend(spec.variables.iter().map(|v| v.key.clone()));
    header.extend(
        [
            "status",
            "feasible",
            "objective",
            "objective_nominal",
            "objective_robust",
            "cost",
        ]
        .map(String::from),
    );
    header.extend(SCORES.iter().map(|(n, u)| format!("{n} ({u})")));
    header.extend(["limit_time (s)", "simulations", "wall_time (s)", "reason"].map(String::from));
    let mut csv = csv::Writer::from_writer(&mut w);
    csv.write_record(&header)?;
    for r in records {
        let e = &r.eval;
        let mut row = vec![r.stream.to_string(), r.seq.to_string()];
        let p = Evaluator::point_of(e);
        row.extend((0..spec.variables.len()).map(|i| match p.levels[i] {
            Level::Number if !spec.variables[i].integer => {
                format!("{:e}", p.values[i])
            }
            _ => space.describe(i, &p),
        }));
        row.push(e.status.to_string());
        row.push(e.feasible.to_string());
        row.push(csv_opt(e.objective));
        row.push(csv_opt(e.nominal));
        row.push(csv_opt(e.robust));
        row.push(format!("{:e}", e.cost));
        row.extend(
            SCORES
                .iter()
                .map(|(n, _)| csv_opt(e.scores.get(*n).copied().flatten())),
        );
        row.push(csv_opt(e.limit_time));
        row.push(e.simulations.to_string());
        row.push(format!("{:.4}", e.wall_time_s));
        row.push(e.reason.clone().unwrap_or_default());
        csv.write_record(&row)?;
    }
    csv.flush()?;
    drop(csv);
    w.commit()
}
