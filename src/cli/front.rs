//! `vamp optimise` with `objective.scores`: the trade-off front by NSGA-II,
//! with the baselines marked, the hypervolume and the knee design.

use super::common::{open_journal, pool, progress};
use super::optimise::OptimiseArgs;
use anyhow::Result;
use std::path::Path;
use vamp::study::StudySpec;
use vamp::Model;

/// Run a multi-objective study.
pub fn front(spec: &StudySpec, base: &Model, out: &Path, args: &OptimiseArgs) -> Result<()> {
    let journal = open_journal(out, args.run.resume)?;
    let pool = pool(args.run.threads)?;
    let pb = progress(spec.study.budget, args.run.quiet);
    let report = pool.install(|| vamp::study::front::run(spec, base, Some(&journal), &pb));
    pb.finish_and_clear();
    vamp::report::front::write(out, &report)?;
    crate::outln!("{}", vamp::report::front::summary(&report));
    crate::outln!("results in {}", out.display());
    Ok(())
}
