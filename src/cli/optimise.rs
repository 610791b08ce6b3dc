//! `vamp optimise`: run a study's optimiser with a progress bar, then write
//! the evaluations, the best design and its figures; with
//! `objective.scores`, the trade-off front by NSGA-II, with the baselines
//! marked, the hypervolume and the knee design.

use super::common::{open_journal, pool, progress, RunArgs};
use anyhow::{bail, Result};
use std::path::{Path, PathBuf};
use vamp::study::optimise;
use vamp::study::StudySpec;
use vamp::Model;

/// Options of `vamp optimise`.
#[derive(Debug, Clone, clap::Args)]
pub struct OptimiseArgs {
    /// The study file, e.g. studies/optimise-inertial.toml.
    pub study: PathBuf,
    /// Output folder for evaluations.csv, best.json, best.toml and figures.
    #[arg(long)]
    pub out: PathBuf,
    /// Number of design evaluations (overrides study.budget).
    #[arg(long)]
    pub budget: Option<usize>,
    /// Random seed (overrides study.seed).
    #[arg(long)]
    pub seed: Option<u64>,
    #[command(flatten)]
    pub run: RunArgs,
}

/// Run `vamp optimise`.
pub fn optimise(args: &OptimiseArgs) -> Result<()> {
    let (study, out) = (args.study.as_path(), args.out.as_path());
    let (mut spec, base) = vamp::study::load(study)?;
    if let Some(b) = args.budget {
        if b == 0 {
            bail!("--budget = 0: give at least 1 evaluation");
        }
        spec.study.budget = b;
        // the budget bounds other settings (Nelder-Mead's starts, the cap)
        spec.validate()
            .and_then(|()| spec.check_against(&base))
            .map_err(|e| anyhow::anyhow!("with --budget {b}: {e}"))?;
    }
    if let Some(s) = args.seed {
        spec.study.seed = s;
    }
    if let Some(note) = optimise::gear_margin_note(&spec, &base) {
        eprintln!("{note}");
    }
    for note in spec
        .optimiser
        .unused_settings(spec.is_mixed(), spec.objective.scores.is_some())
    {
        eprintln!("{note}");
    }
    if spec.objective.scores.is_some() {
        return front(&spec, &base, out, args);
    }
    // independent searches (Nelder-Mead's starts, several swarms, the
    // combinations of a mixed space): a shard runs a share of them
    let journal = match optimise::shard_division(&spec, &base) {
        Some(by) => super::cluster::open_sharded(out, args.run.resume, by)?,
        None => open_journal(out, args.run.resume)?,
    };
    let pool = pool(args.run.threads)?;
    let pb = progress(spec.study.budget, args.run.quiet);
    let searched = pool.install(|| optimise::search(&spec, &base, Some(&journal), &pb));
    if super::cluster::evaluated(&journal, out)? {
        pb.finish_and_clear();
        return Ok(());
    }
    let report = pool.install(|| searched.conclude(&pb))?;
    pb.finish_and_clear();
    vamp::report::optimise::write(out, study, &report)?;
    super::common::announce(vamp::report::optimise::summary(&report, out), out)
}

/// Run a multi-objective study.
fn front(spec: &StudySpec, base: &Model, out: &Path, args: &OptimiseArgs) -> Result<()> {
    let journal = open_journal(out, args.run.resume)?;
    let pool = pool(args.run.threads)?;
    let pb = progress(spec.study.budget, args.run.quiet);
    let report = pool.install(|| vamp::study::front::run(spec, base, Some(&journal), &pb));
    pb.finish_and_clear();
    vamp::report::front::write(out, &report)?;
    super::common::announce([vamp::report::front::summary(&report)], out)
}
