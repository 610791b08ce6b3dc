//! `vamp compare`: named variants of a design, each optionally re-optimised,
//! run, analysed and ranked.

use super::common::{open_journal, open_journal_whole, pool, progress, StudyArgs};
use anyhow::{Context, Result};
use std::path::Path;
use std::time::Instant;
use vamp::report;
use vamp::study::compare::{self, ranking, Outcome};
use vamp::study::shards::Variants;
use vamp::study::Journal;

/// A variant's journal: a shard's own (the variant belongs to it), or one
/// that a merge answers from without simulating.
fn open_named_journal_for(dir: &Path, resume: bool, share: Variants) -> Result<Journal> {
    match share {
        Variants::All { merge: false } => open_journal(dir, resume),
        Variants::Shard { .. } => open_journal_whole(dir, resume),
        Variants::All { merge: true } => {
            if !dir.join("journal.jsonl").exists() {
                anyhow::bail!(
                    "{} holds no journal: the shard that owns this variant has not run",
                    dir.display()
                );
            }
            let j = open_journal_whole(dir, true)?;
            // the shards divided the variants; within one, its optimiser streams
            j.set_mode(vamp::study::journal::Mode::Merge(
                vamp::study::journal::ShardBy::Stream,
            ));
            Ok(j)
        }
    }
}

/// Run `vamp compare`.
pub fn compare(args: &StudyArgs) -> Result<()> {
    let (file, out) = (args.study.as_path(), args.out.as_path());
    let start = Instant::now();
    let (mut spec, mut models) = compare::load(file)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    // a shard re-optimises its share of the variants, each into its own journal
    let share = super::cluster::variants(out, spec.reoptimise.is_some())?;
    share.keep(&mut models);
    share.keep(&mut spec.variants);
    // every journal is opened before anything runs, so a refusal comes first
    let journals: Vec<Option<Journal>> = spec
        .variants
        .iter()
        .map(|v| match spec.reoptimise {
            Some(_) => open_named_journal_for(&out.join(&v.name), args.run.resume, share).map(Some),
            None => Ok(None),
        })
        .collect::<Result<_>>()?;
    let pool = pool(args.run.threads)?;
    let pb = progress(compare::run::planned_evaluations(&spec), args.run.quiet);
    let done = pool.install(|| compare::run(&spec, &models, &journals, &pb))?;
    pb.finish_and_clear();
    match share {
        Variants::Shard { index, count } => {
            let names: Vec<&str> = spec.variants.iter().map(|v| v.name.as_str()).collect();
            let what = format!("re-optimised {}", names.join(", "));
            return super::cluster::shard_done(out, index, count, &what);
        }
        Variants::All { merge: true } => {
            let named: Vec<(&str, &Journal)> = spec
                .variants
                .iter()
                .zip(&journals)
                .filter_map(|(v, j)| j.as_ref().map(|j| (v.name.as_str(), j)))
                .collect();
            vamp::study::shards::check_merged(&named)?;
        }
        Variants::All { merge: false } => {}
    }
    let ran = start.elapsed().as_secs_f64();
    let outcomes: Vec<Outcome> = done.iter().map(|d| d.outcome.clone()).collect();
    let order = ranking(&outcomes);
    let threads = pool.current_num_threads();
    let wall = report::compare::write(out, file, &spec, &done, &order, ran, threads, start)?;
    super::common::announce(
        report::compare::summary(&spec, &done, &order, wall, threads),
        out,
    )
}
