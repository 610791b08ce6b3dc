//! Studies split across processes and machines: `--shard K/N` runs, the
//! plan their folder records and `vamp merge` (`vamp slurm`, which writes
//! and submits the job scripts, is in [`super::slurm`]).
//!
//! A shard run is the study's own command with `--shard K/N`: it replays the
//! study, simulates only the evaluations its shard owns (by design key, or by
//! optimiser start) into `DIR/shards/shard-K-of-N.jsonl`, and writes no
//! report. `vamp merge DIR` checks that every evaluation is in exactly one
//! shard journal, writes their union to `DIR/journal.jsonl`, and runs the
//! same command once more over it: the sharded evaluations are answered from
//! the journal (nothing is simulated; what is missing is listed), the
//! follow-up work (baselines, figures) runs as in a single process, and the
//! reports are those of a single-process run, to the last bit.

use anyhow::{bail, Context, Result};
use std::path::Path;
use std::sync::Mutex;
use vamp::report::files::{write_atomic, OutLock};
use vamp::study::evaluate::Evaluation;
use vamp::study::journal::{Journal, Mode, Shard, ShardBy};
use vamp::study::shards::{self, Plan, Variants, SHARDABLE, SHARDS};

/// What this process does with its study's evaluations.
#[derive(Debug, Clone, PartialEq)]
pub enum Role {
    /// One process, the whole study.
    Whole,
    /// Shard `K/N` (as `--shard` gave it; how it divides is the command's).
    Shard { index: usize, count: usize },
    /// A merge over the union of the shard journals.
    Merge(Vec<Evaluation>),
}

static ROLE: Mutex<Role> = Mutex::new(Role::Whole);

fn role() -> Role {
    ROLE.lock().expect("role lock").clone()
}

fn set_role(r: Role) {
    *ROLE.lock().expect("role lock") = r;
}

/// Parse `--shard K/N` and make this process that shard.
pub fn set_shard(text: &str) -> Result<()> {
    let s = Shard::parse(text, ShardBy::Key).map_err(anyhow::Error::msg)?;
    set_role(Role::Shard {
        index: s.index,
        count: s.count,
    });
    Ok(())
}

/// Lock the output folder for this process: the whole folder, or for a
/// shard only its own part, so that the shards of one study run side by
/// side in one folder.
pub fn lock(out: &Path) -> Result<OutLock> {
    match role() {
        Role::Shard { index, count } => OutLock::acquire_named(
            &out.join(SHARDS),
            &format!(".shard-{index}-of-{count}.lock"),
        ),
        _ => OutLock::acquire(out),
    }
}

/// Refuse `--shard` for a study whose evaluations depend on each other's
/// results (an optimiser's generations, a bracketing search, a calibration).
pub fn refuse_shard() -> Result<()> {
    if let Role::Shard { .. } = role() {
        bail!(
            "--shard: this study's evaluations depend on each other's results, so it cannot be split into shards; run it as one job (it uses every core of its machine). Shards exist for {SHARDABLE}"
        );
    }
    Ok(())
}

/// Open the journal of a study whose evaluations can be divided `by`: a
/// shard's own journal, the union of a merge, or the study's journal.
pub fn open_sharded(out: &Path, resume: bool, by: ShardBy) -> Result<Journal> {
    match role() {
        Role::Whole => super::common::open_journal_whole(out, resume),
        Role::Shard { index, count } => {
            let dir = out.join(SHARDS);
            std::fs::create_dir_all(&dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
            write_plan(out, count, &shards::by_name(by))?;
            let shard = Shard { index, count, by };
            let path = dir.join(shard.file_name());
            if path.exists() && !resume {
                bail!(
                    "{} already holds this shard's journal: pass --resume to continue it",
                    path.display()
                );
            }
            let j = super::common::registered(Journal::<Evaluation>::open(&path, resume)?);
            j.set_mode(Mode::Shard(shard));
            Ok(j)
        }
        Role::Merge(records) => {
            let path = out.join("journal.jsonl");
            write_atomic(&path, shards::journal_text(&records)?)?;
            let j = super::common::registered(Journal::<Evaluation>::open(&path, true)?);
            j.set_mode(Mode::Merge(by));
            Ok(j)
        }
    }
}

/// After a study's sharded evaluations: `true` when this process is a shard
/// and is done (no report); for a merge, an error listing what no shard
/// holds, else the journal goes on as a whole run for the follow-up work.
pub fn evaluated(journal: &Journal, out: &Path) -> Result<bool> {
    match journal.mode() {
        Mode::Whole => Ok(false),
        Mode::Shard(s) => {
            let n = Journal::<Evaluation>::read(journal.path())?.len();
            let what = format!("{n} evaluations in {}", journal.path().display());
            shard_done(out, s.index, s.count, &what)?;
            Ok(true)
        }
        Mode::Merge(by) => {
            if let Some(why) = shards::missing_error(journal, out, by)? {
                bail!("{why}");
            }
            journal.set_mode(Mode::Whole);
            Ok(false)
        }
    }
}

/// The variants of a comparison this process re-optimises: a comparison
/// with `[reoptimise]` splits by variant, each variant's journal in its own
/// folder, written by one shard.
pub fn variants(out: &Path, reoptimise: bool) -> Result<Variants> {
    match role() {
        Role::Whole => Ok(Variants::All { merge: false }),
        Role::Merge(_) => Ok(Variants::All { merge: true }),
        Role::Shard { index, count } => {
            if !reoptimise {
                bail!(
                    "--shard: this comparison has no [reoptimise], so it runs one simulation per variant and there is nothing to split; run it as one job"
                );
            }
            std::fs::create_dir_all(out.join(SHARDS))
                .with_context(|| format!("cannot create {}", out.join(SHARDS).display()))?;
            write_plan(out, count, "variant")?;
            Ok(Variants::Shard { index, count })
        }
    }
}

/// A shard has finished: record it for the merge and say what is next.
pub fn shard_done(out: &Path, index: usize, count: usize, what: &str) -> Result<()> {
    write_atomic(shards::done_marker(out, index, count), "finished\n")?;
    eprintln!(
        "shard {index}/{count}: {what}; when every shard has finished, run `vamp merge {}`",
        out.display()
    );
    Ok(())
}

/// `vamp merge DIR`: check the shard journals, then rerun the study's
/// command over their union. Returns the command line to run.
pub fn merge(dir: &Path, threads: Option<usize>, quiet: bool) -> Result<Vec<String>> {
    let plan = shards::read_plan(dir)?;
    let dir = std::fs::canonicalize(dir)?;
    let records = shards::union(&dir, &plan)?;
    std::env::set_current_dir(&plan.cwd).with_context(|| {
        format!(
            "the shards ran from {}, which this machine cannot enter: merge on a machine that sees the same file system",
            plan.cwd.display()
        )
    })?;
    plan.check_study_unchanged()?;
    set_role(Role::Merge(records));
    Ok(plan.merge_command(&dir, threads, quiet))
}

/// Record this process's plan: its command line, its folder, `count` shards
/// divided `divide_by`.
fn write_plan(out: &Path, count: usize, divide_by: &str) -> Result<()> {
    let command = shards::study_command(std::env::args().skip(1));
    let plan = Plan::new(command, std::env::current_dir()?, count, divide_by);
    match shards::check_plan(out, &plan)? {
        Some(text) => write_atomic(out.join(SHARDS).join(shards::PLAN), text),
        None => Ok(()),
    }
}
