//! `vamp optimise`: run a study's optimiser with a progress bar, then write
//! the evaluations, the best design and its figures.

use super::common::{open_journal, pool, progress};
use anyhow::{bail, Result};
use std::path::Path;
use vamp::study::journal::ShardBy;
use vamp::study::optimise;
use vamp::study::spec::Method;

/// Options of `vamp optimise` besides the study file.
#[derive(Debug, Clone, Default)]
pub struct OptimiseArgs {
    pub budget: Option<usize>,
    pub seed: Option<u64>,
    pub threads: Option<usize>,
    pub resume: bool,
    pub quiet: bool,
}

/// Run `vamp optimise`.
pub fn optimise(study: &Path, out: &Path, args: &OptimiseArgs) -> Result<()> {
    let (mut spec, base) = vamp::study::load(study)?;
    if let Some(b) = args.budget {
        if b == 0 {
            bail!("--budget = 0: give at least 1 evaluation");
        }
        spec.study.budget = b;
    }
    if let Some(s) = args.seed {
        spec.study.seed = s;
    }
    if let Some(note) = optimise::gear_margin_note(&spec, &base) {
        eprintln!("{note}");
    }
    if spec.objective.scores.is_some() {
        return super::front::front(&spec, &base, out, args);
    }
    // Nelder-Mead's starts are independent: a shard runs a share of them
    let journal = if spec.optimiser.method == Method::NelderMead {
        super::cluster::open_sharded(out, args.resume, ShardBy::Stream)?
    } else {
        open_journal(out, args.resume)?
    };
    let pool = pool(args.threads)?;
    let pb = progress(spec.study.budget, args.quiet);
    let searched = pool.install(|| optimise::search(&spec, &base, Some(&journal), &pb));
    if super::cluster::evaluated(&journal, out)? {
        pb.finish_and_clear();
        return Ok(());
    }
    let report = pool.install(|| searched.conclude(&pb))?;
    pb.finish_and_clear();
    vamp::report::optimise::write(out, study, &report)?;
    for line in vamp::report::optimise::summary(&report, out) {
        crate::outln!("{line}");
    }
    crate::outln!("results in {}", out.display());
    Ok(())
}
