//! `vamp paper`: run the paper's six cases in parallel, write their results,
//! draw the figures and write the README that checks the paper's claims.

use super::output::write_run;
use crate::cases::{case, Case, CASES};
use crate::config::Model;
use crate::paper::{self, outcome};
use crate::report::paper_figures::{paper_figures, write_entry};
use crate::report::shape::initial_shape;
use crate::sim::{modal_analysis, simulate, ModalReport, Run};
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::path::Path;
use std::time::Instant;

/// Folder of the figures, relative to the output folder.
pub const FIGURES: &str = "figures";

/// One case run: its model, run and modal analysis.
struct Done {
    case: Case,
    model: Model,
    run: Run,
    modes: ModalReport,
}

/// Run the paper reproduction into `out`.
pub fn paper(out: &Path) -> Result<()> {
    let start = Instant::now();
    let models: Vec<(Case, Model)> = CASES
        .iter()
        .map(|c| Ok((*c, case(c.name)?)))
        .collect::<Result<_>>()?;
    let bar = ProgressBar::new(models.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} running the paper's cases [{bar:30}] {pos}/{len} {msg}",
        )
        .expect("valid progress template")
        .progress_chars("=> "),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    let done: Vec<Done> = models
        .into_par_iter()
        .map(|(case, model)| -> Result<Done> {
            let run = simulate(&model).with_context(|| format!("case {}", case.name))?;
            let modes = modal_analysis(&model).with_context(|| format!("case {}", case.name))?;
            bar.inc(1);
            bar.set_message(format!("{} done", case.name));
            Ok(Done {
                case,
                model,
                run,
                modes,
            })
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    let ran = start.elapsed().as_secs_f64();

    let mut outcomes = Vec::with_capacity(done.len());
    for d in &done {
        write_run(&out.join(d.case.name), &d.model, &d.run)?;
        outcomes.push(outcome(&d.case, &d.model, &d.run, &d.modes));
    }
    let claims = paper::assess(&outcomes);

    // The initial state is the same in every case; draw it from the first.
    let first = &done[0].model;
    let shape = initial_shape(first, 24)?;
    let figures = paper_figures(
        &outcomes,
        &shape,
        first.mechanism.attach_node,
        first.initial.force_node,
        FIGURES,
    );
    figures
        .par_iter()
        .map(|(entry, fig)| write_entry(out, entry, fig))
        .collect::<Result<Vec<()>, _>>()?;
    let entries: Vec<_> = figures.iter().map(|(e, _)| e.clone()).collect();
    let overview = entries.last().map(|e| e.stem.clone()).unwrap_or_default();
    let readme = paper::readme(&outcomes, &claims, &entries, &overview);
    let readme_path = out.join("README.md");
    crate::report::files::write_atomic(&readme_path, readme)
        .with_context(|| format!("cannot write {}", readme_path.display()))?;

    let held = claims.iter().filter(|c| c.holds).count();
    eprintln!(
        "ran {} cases in {:.2} s; wrote everything in {:.2} s",
        done.len(),
        ran,
        start.elapsed().as_secs_f64()
    );
    eprintln!(
        "results:  {}/<case>/ (timeseries.csv, summary.json, model.toml)",
        out.display()
    );
    eprintln!(
        "figures:  {} ({} figures, PNG and SVG)",
        out.join(FIGURES).display(),
        entries.len()
    );
    eprintln!(
        "claims:   {held} of {} hold; see {}",
        claims.len(),
        readme_path.display()
    );
    for c in &claims {
        eprintln!(
            "  {:<14} {}",
            if c.holds { "holds" } else { "does not hold" },
            c.statement
        );
    }
    Ok(())
}
