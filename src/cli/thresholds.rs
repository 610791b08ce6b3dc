//! `vamp thresholds` (tune the controller threshold of each mechanism, check
//! the tuning with a fine sweep and tune again under other assumptions) and
//! `vamp calibrate` (search the assumed parameters for a set under which the
//! paper's thresholds and claims come out).

use super::common::{open_journal, open_named_journal, pool, progress, StudyArgs};
use anyhow::Result;
use vamp::report;
use vamp::report::files::update_timing;
use vamp::study::journal::ShardBy;
use vamp::study::{calibrate as cal, thresholds as th};

/// Run `vamp thresholds`.
pub fn thresholds(args: &StudyArgs) -> Result<()> {
    let (study, out) = (args.study.as_path(), args.out.as_path());
    let (spec, models) = th::load(study)?;
    // each mechanism's tuning, and each assumption's, is a job of its own
    let journal = super::cluster::open_sharded(out, args.run.resume, ShardBy::Job)?;
    let pool = pool(args.run.threads)?;
    let pb = progress(
        th::run::planned_evaluations(&spec, models.len()),
        args.run.quiet,
    );
    let mut report = pool.install(|| th::run(&spec, &models, Some(&journal), &pb))?;
    pb.finish_and_clear();
    if super::cluster::evaluated(&journal, out)? {
        return Ok(());
    }
    report.timing = update_timing(out, args.run.resume, report.wall_time_s, report.simulations)?;
    report::thresholds::write(out, &report)?;
    super::common::announce(report::thresholds::summary(&report), out)
}

/// Run `vamp calibrate`.
pub fn calibrate(args: &StudyArgs) -> Result<()> {
    let (study, out) = (args.study.as_path(), args.out.as_path());
    let (spec, controls) = cal::load(study)?;
    let journal = open_journal(out, args.run.resume)?;
    // the outer journal in a folder of its own, under the name journals go by
    let outer = open_named_journal(&out.join("outer"), args.run.resume)?;
    let pool = pool(args.run.threads)?;
    let pb = progress(cal::run::planned_evaluations(&spec), args.run.quiet);
    let mut report =
        pool.install(|| cal::run(&spec, controls, Some(&journal), Some(&outer), &pb))?;
    pb.finish_and_clear();
    report.timing = update_timing(out, args.run.resume, report.wall_time_s, report.simulations)?;
    report::calibrate::write(out, &report)?;
    super::common::announce(report::calibrate::summary(&report), out)
}
