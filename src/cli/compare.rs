//! `vamp compare`: named variants of a design, each optionally re-optimised,
//! run, analysed and ranked.

use super::common::{open_journal, pool, progress};
use anyhow::{Context, Result};
use std::path::Path;
use std::time::Instant;
use vamp::report;
use vamp::study::compare::{self, ranking, Outcome};
use vamp::study::Journal;

/// Options of `vamp compare` besides the comparison file and the output folder.
#[derive(Debug, Clone, Default)]
pub struct CompareArgs {
    pub resume: bool,
    pub threads: Option<usize>,
    pub quiet: bool,
}

/// Run `vamp compare`.
pub fn compare(file: &Path, out: &Path, args: &CompareArgs) -> Result<()> {
    let start = Instant::now();
    let (spec, models) = compare::load(file)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    // every journal is opened before anything runs, so a refusal comes first
    let journals: Vec<Option<Journal>> = spec
        .variants
        .iter()
        .map(|v| match spec.reoptimise {
            Some(_) => open_journal(&out.join(&v.name), args.resume).map(Some),
            None => Ok(None),
        })
        .collect::<Result<_>>()?;
    let pool = pool(args.threads)?;
    let pb = progress(compare::run::planned_evaluations(&spec), args.quiet);
    let done = pool.install(|| compare::run(&spec, &models, &journals, &pb))?;
    pb.finish_and_clear();
    let ran = start.elapsed().as_secs_f64();
    let outcomes: Vec<Outcome> = done.iter().map(|d| d.outcome.clone()).collect();
    let order = ranking(&outcomes);
    let threads = pool.current_num_threads();
    let wall = report::compare::write(out, file, &spec, &done, &order, ran, threads, start)?;
    for line in report::compare::summary(&spec, &done, &order, wall, threads) {
        crate::outln!("{line}");
    }
    crate::outln!("results in {}", out.display());
    Ok(())
}
