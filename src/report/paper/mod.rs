//! The files of `vamp paper`: each case's run, the figures ([`figures`])
//! and the README that checks the claims ([`readme`](mod@readme)), and the lines the
//! command prints when it is done.

pub mod figures;
pub mod readme;

pub use readme::{case_table, claim_lines, readme, FigureEntry};

use super::files;
use super::run::write_run;
use super::shape::initial_shape;
use crate::study::paper::run::PaperRun;
use anyhow::{Context, Result};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Folder of the figures, relative to the output folder.
pub const FIGURES: &str = "figures";

/// What the paper's files came to: the figures drawn and the README.
pub struct Written {
    pub figures: usize,
    pub readme: PathBuf,
}

/// Every file of the paper reproduction into `out`.
pub fn write(out: &Path, paper: &PaperRun) -> Result<Written> {
    for d in &paper.cases {
        write_run(&out.join(d.case.name), &d.model, &d.run)?;
    }
    let outcomes = &paper.outcomes;
    // The initial state is the same in every case; draw it from the first.
    let first = &paper.cases[0].model;
    let shape = initial_shape(first, 24)?;
    let figures = figures::paper_figures(
        outcomes,
        &shape,
        first.mechanism.attach_node,
        first.initial.force_node,
        FIGURES,
    );
    figures
        .par_iter()
        .map(|(entry, fig)| figures::write_entry(out, entry, fig))
        .collect::<Result<Vec<()>, _>>()?;
    let entries: Vec<_> = figures.iter().map(|(e, _)| e.clone()).collect();
    let overview = entries.last().map(|e| e.stem.clone()).unwrap_or_default();
    let readme = readme(outcomes, &paper.claims, &entries, &overview);
    let readme_path = out.join("README.md");
    files::write_atomic(&readme_path, readme)
        .with_context(|| format!("cannot write {}", readme_path.display()))?;
    Ok(Written {
        figures: entries.len(),
        readme: readme_path,
    })
}

/// The lines `vamp paper` prints (on standard error) when it is done.
pub fn summary(
    out: &Path,
    paper: &PaperRun,
    written: &Written,
    ran: f64,
    wall: f64,
) -> Vec<String> {
    let claims = &paper.claims;
    let held = claims.iter().filter(|c| c.holds).count();
    let mut lines = vec![
        format!(
            "ran {} cases in {:.2} s; wrote everything in {:.2} s",
            paper.cases.len(),
            ran,
            wall
        ),
        format!(
            "results:  {}/<case>/ (timeseries.csv, summary.json, model.toml)",
            out.display()
        ),
        format!(
            "figures:  {} ({} figures, PNG and SVG)",
            out.join(FIGURES).display(),
            written.figures
        ),
        format!(
            "claims:   {held} of {} hold; see {}",
            claims.len(),
            written.readme.display()
        ),
    ];
    for c in claims {
        lines.push(format!(
            "  {:<14} {}",
            if c.holds { "holds" } else { "does not hold" },
            c.statement
        ));
    }
    lines
}
