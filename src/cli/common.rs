//! What every study command shares: the worker pool, the progress bar and
//! the journal in the output folder. A single process opens its journal
//! here; a shard or a merge opens its own in `cluster`, and registers it
//! here like any other.

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use std::path::Path;
use std::path::PathBuf;
use vamp::study::journal::Entry;
use vamp::study::progress::Progress;
use vamp::study::Journal;

/// The options every study command shares.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct RunArgs {
    /// Worker threads (default: all cores; inside a Slurm job, SLURM_CPUS_PER_TASK).
    #[arg(long, value_parser = thread_count)]
    pub threads: Option<usize>,
    /// Continue the study from its journal in --out.
    #[arg(long)]
    pub resume: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// A study command's file, folder and shared options.
#[derive(Debug, Clone, clap::Args)]
pub struct StudyArgs {
    /// The study file (see studies/).
    pub study: PathBuf,
    /// Output folder for the study's tables, figures, README.md and journal.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub run: RunArgs,
}

/// A progress bar for `n` evaluations, hidden when `quiet`.
pub fn progress(n: usize, quiet: bool) -> Bar {
    if quiet {
        return Bar(ProgressBar::hidden());
    }
    let pb = ProgressBar::new(n as u64);
    pb.set_style(
        ProgressStyle::with_template(
            "{bar:32} {pos}/{len} evaluations  {per_sec}  eta {eta}  {msg}",
        )
        .expect("valid template"),
    );
    Bar(pb)
}

/// Open a study's journal in `out`, refusing to overwrite one without
/// `--resume`, and refusing `--shard` (see [`super::cluster::open_sharded`]
/// for the studies that can be split).
pub fn open_journal(out: &Path, resume: bool) -> Result<Journal> {
    super::cluster::refuse_shard()?;
    open_journal_whole(out, resume)
}

/// Open a study's journal in `out`, refusing to overwrite one without `--resume`.
pub fn open_journal_whole(out: &Path, resume: bool) -> Result<Journal> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let path = out.join("journal.jsonl");
    // a folder in the journal's place is refused by Journal::open
    if path.is_file() && !resume {
        bail!(
            "{} already holds a study journal: pass --resume to continue it, or choose another --out",
            out.display()
        );
    }
    Journal::open(&path, resume).map(registered)
}

/// Open a journal that sits in a folder of its own (created if need be)
/// under the name journals go by, continuing it when `resume`.
pub fn open_named_journal<R: Entry>(dir: &Path, resume: bool) -> Result<Journal<R>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    Journal::open(&dir.join("journal.jsonl"), resume).map(registered)
}

/// The journals this process opened, with their failed appends.
type Opened = Vec<(std::path::PathBuf, JournalFailures)>;
type JournalFailures = std::sync::Arc<std::sync::Mutex<Vec<String>>>;
static OPENED: std::sync::Mutex<Opened> = std::sync::Mutex::new(Vec::new());

/// Keep track of a journal's failed appends, to report them at the end.
pub fn registered<R: Entry>(j: Journal<R>) -> Journal<R> {
    if j.corrupt_lines() > 0 {
        // never panic, even when standard error is gone
        let _ = writeln!(
            std::io::stderr(),
            "warning: {} line(s) of the journal {} could not be read as records (neither whole nor cut short by an interruption) and were skipped; their evaluations, if any, will be run again",
            j.corrupt_lines(),
            j.path().display()
        );
    }
    let entry = (j.path().to_path_buf(), j.write_failures());
    OPENED.lock().expect("journal registry").push(entry);
    j
}

/// Warn of every journal append that failed in this process (the study went
/// on with the evaluations in memory; a resume would run them again).
pub fn warn_of_journal_failures() {
    for (path, failures) in OPENED.lock().expect("journal registry").drain(..) {
        let failures = failures.lock().expect("failures lock");
        if let Some(first) = failures.first() {
            // never panic, even when standard error is gone
            let _ = writeln!(
                std::io::stderr(),
                "warning: {} of this run's evaluations could not be written to the journal {} ({first}); they are in the results, but a --resume would run them again",
                failures.len(),
                path.display()
            );
        }
    }
}

/// The most threads a study may ask for.
pub const MAX_THREADS: usize = 1024;

/// `--threads N`, checked as it is read, before any output is written.
pub fn thread_count(s: &str) -> Result<usize, String> {
    let t: usize = s
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number of threads"))?;
    if !(1..=MAX_THREADS).contains(&t) {
        return Err(format!("give at least 1 and at most {MAX_THREADS}"));
    }
    Ok(t)
}

/// A rayon pool with the requested number of threads (default: Slurm's
/// `SLURM_CPUS_PER_TASK` inside a job, else every core).
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    // inside a Slurm job, the cores it was given
    if let Some(t) = threads.map_or_else(super::slurm::default_threads, |t| Ok(Some(t)))? {
        if t == 0 {
            bail!("--threads = 0: give at least 1");
        }
        // a thread per core is the most that helps; thousands only thrash
        if t > MAX_THREADS {
            bail!("--threads = {t}: give at most {MAX_THREADS}");
        }
        b = b.num_threads(t);
    }
    Ok(b.build()?)
}

/// Print a study's summary lines on standard output, then where its
/// results are.
pub fn announce<L: std::fmt::Display>(
    lines: impl IntoIterator<Item = L>,
    out: &Path,
) -> Result<()> {
    for line in lines {
        crate::outln!("{line}");
    }
    crate::outln!("results in {}", out.display());
    Ok(())
}

/// A command's progress bar, which the studies see as their [`Progress`].
pub struct Bar(pub ProgressBar);

impl std::ops::Deref for Bar {
    type Target = ProgressBar;

    fn deref(&self) -> &ProgressBar {
        &self.0
    }
}

impl Progress for Bar {
    fn inc(&self, n: u64) {
        self.0.inc(n);
    }

    fn inc_length(&self, n: u64) {
        self.0.inc_length(n);
    }

    fn set_message(&self, message: String) {
        self.0.set_message(message);
    }
}
