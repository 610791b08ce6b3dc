//! `vamp slurm`: a sharded study as a Slurm job array and a merge job that
//! depends on it (`afterok`); and the thread count inside a Slurm job.

use anyhow::{bail, Context, Result};
use std::path::PathBuf;
use vamp::report::files::write_atomic;
use vamp::report::slurm::{scripts, JobArray};
use vamp::study::shards::{kind_of, SHARDS};

/// Options of `vamp slurm`.
#[derive(Debug, Clone, clap::Args)]
pub struct SlurmArgs {
    /// The study file, e.g. studies/sensitivity-inertial.toml.
    pub study: PathBuf,
    /// Output folder, on a file system every node sees.
    #[arg(long)]
    pub out: PathBuf,
    /// Array tasks, one shard each.
    #[arg(long)]
    pub tasks: usize,
    /// The study command: sensitivity, map, frf, optimise, compare or
    /// thresholds (all but map and optimise are read off the study file).
    #[arg(long)]
    pub kind: Option<String>,
    /// Slurm partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per task, as Slurm writes it (e.g. 01:00:00).
    #[arg(long)]
    pub time: Option<String>,
    /// Cores per task (vamp sizes its threads from SLURM_CPUS_PER_TASK).
    #[arg(long)]
    pub cpus_per_task: Option<usize>,
    /// Submit with sbatch and print the job ids.
    #[arg(long)]
    pub submit: bool,
    /// Further options of the study command, e.g. -- --x generator.resistance --y mechanism.l2.
    #[arg(last = true)]
    pub args: Vec<String>,
}

impl SlurmArgs {
    /// The job array these options describe.
    fn job(&self) -> JobArray {
        JobArray {
            study: self.study.clone(),
            out: self.out.clone(),
            tasks: self.tasks,
            partition: self.partition.clone(),
            time: self.time.clone(),
            cpus_per_task: self.cpus_per_task,
            args: self.args.clone(),
        }
    }
}

/// `vamp slurm`: write `DIR/job.sbatch` and `DIR/merge.sbatch`, and with
/// `--submit` submit both, the merge after the array (`afterok`).
pub fn slurm(args: &SlurmArgs) -> Result<()> {
    let a = &args.job();
    if a.tasks == 0 {
        bail!("--tasks = 0: give at least 1 array task");
    }
    if a.cpus_per_task == Some(0) {
        bail!("--cpus-per-task = 0: give at least 1");
    }
    // each is written into a `#SBATCH` line: one word, no line break
    for (name, v) in [("--partition", &a.partition), ("--time", &a.time)] {
        if let Some(v) = v.as_deref() {
            if v.is_empty()
                || v.chars()
                    .any(|c| c.is_whitespace() || c.is_control() || c == ';')
            {
                bail!("{name} = {v:?}: give one word without spaces, line breaks or `;` (e.g. 01:00:00)");
            }
        }
    }
    let kind = kind_of(&a.study, args.kind.as_deref())?;
    // the command line each task runs must parse
    let probe = a.command("vamp", &kind);
    if let Err(e) = <super::Cli as clap::Parser>::try_parse_from(&probe) {
        bail!(
            "the shards' command `{}` does not parse: {e}",
            probe.join(" ")
        );
    }
    std::fs::create_dir_all(a.out.join(SHARDS))
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let out = std::fs::canonicalize(&a.out)?;
    let cwd = std::env::current_dir()?;
    let exe = std::env::current_exe().context("cannot find the vamp executable")?;
    let (job, merge) = scripts(a, &kind, &exe, &cwd, &out);
    let job_path = out.join("job.sbatch");
    let merge_path = out.join("merge.sbatch");
    write_atomic(&job_path, job)?;
    write_atomic(&merge_path, merge)?;
    crate::outln!(
        "wrote {} ({} array tasks) and {}",
        job_path.display(),
        a.tasks,
        merge_path.display()
    );
    if !args.submit {
        crate::outln!(
            "submit with: merge_after=$(sbatch --parsable {}) && sbatch --dependency=afterok:$merge_after {}",
            job_path.display(),
            merge_path.display()
        );
        return Ok(());
    }
    let array = sbatch(&[job_path.as_os_str()])?;
    let dep = format!("--dependency=afterok:{array}");
    let merge_id = sbatch(&[std::ffi::OsStr::new(&dep), merge_path.as_os_str()])?;
    crate::outln!("submitted array job {array} ({} tasks)", a.tasks);
    crate::outln!("submitted merge job {merge_id} (after array job {array} succeeds)");
    Ok(())
}

/// Run `sbatch --parsable ARGS` and return the job id.
fn sbatch(args: &[&std::ffi::OsStr]) -> Result<String> {
    let out = std::process::Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .output()
        .context("cannot run sbatch: is Slurm installed here (sbatch on PATH)?")?;
    if !out.status.success() {
        bail!(
            "sbatch failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let text = String::from_utf8_lossy(&out.stdout);
    // `--parsable` prints "id" or "id;cluster"
    Ok(text.trim().split(';').next().unwrap_or("").to_string())
}

/// Threads for a study's pool when `--threads` is not given: Slurm's
/// `SLURM_CPUS_PER_TASK` inside a job, else every core.
pub fn default_threads() -> Result<Option<usize>> {
    match std::env::var("SLURM_CPUS_PER_TASK") {
        Ok(v) => match v.trim().parse::<usize>() {
            Ok(n) if n > 0 => Ok(Some(n)),
            _ => bail!("SLURM_CPUS_PER_TASK = {v:?}: expected a positive whole number"),
        },
        Err(_) => Ok(None),
    }
}
