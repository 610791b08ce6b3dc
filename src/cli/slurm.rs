//! `vamp slurm`: a sharded study as a Slurm job array and a merge job that
//! depends on it (`afterok`); and the thread count inside a Slurm job.

use super::cluster::{SHARDABLE, SHARDS};
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use vamp::report::files::write_atomic;

/// Options of `vamp slurm`.
#[derive(Debug, Clone)]
pub struct SlurmArgs {
    pub study: PathBuf,
    pub out: PathBuf,
    pub kind: Option<String>,
    pub tasks: usize,
    pub partition: Option<String>,
    pub time: Option<String>,
    pub cpus_per_task: Option<usize>,
    pub submit: bool,
    pub args: Vec<String>,
}

/// The study command that runs a study file: from `--kind`, else from its tables.
fn kind_of(study: &Path, kind: Option<&str>) -> Result<String> {
    const KINDS: [&str; 6] = [
        "sensitivity",
        "map",
        "frf",
        "optimise",
        "compare",
        "thresholds",
    ];
    if let Some(k) = kind {
        if !KINDS.contains(&k) {
            bail!(
                "--kind = {k:?}: a sharded study is one of {}",
                KINDS.join(", ")
            );
        }
        return Ok(k.to_string());
    }
    let text = std::fs::read_to_string(study)
        .with_context(|| format!("cannot read study file {}", study.display()))?;
    let table: toml::Table = text
        .parse()
        .with_context(|| format!("in study file {}", study.display()))?;
    if table.contains_key("sensitivity") {
        Ok("sensitivity".into())
    } else if table.contains_key("frf") {
        Ok("frf".into())
    } else if table.contains_key("variant") {
        Ok("compare".into())
    } else if table.contains_key("sweep") && !table.contains_key("match") {
        Ok("thresholds".into())
    } else {
        bail!(
            "{}: give --kind map or --kind optimise (the file could be run by either); sharded studies are {SHARDABLE}",
            study.display()
        )
    }
}

fn shell_quote(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// The job-array script and the merge job's script of a sharded study.
pub fn scripts(a: &SlurmArgs, kind: &str, exe: &Path, cwd: &Path, out: &Path) -> (String, String) {
    let name = a
        .study
        .file_stem()
        .map_or("study".into(), |s| s.to_string_lossy().to_string());
    let mut head = String::new();
    let sbatch = |h: &mut String, k: &str, v: &str| {
        h.push_str(&format!("#SBATCH --{k}={v}\n"));
    };
    let mut common = String::new();
    if let Some(p) = &a.partition {
        sbatch(&mut common, "partition", p);
    }
    if let Some(t) = &a.time {
        sbatch(&mut common, "time", t);
    }
    if let Some(c) = a.cpus_per_task {
        sbatch(&mut common, "cpus-per-task", &c.to_string());
    }
    let logs = out.join(SHARDS);
    sbatch(&mut head, "job-name", &format!("vamp-{name}"));
    sbatch(&mut head, "array", &format!("1-{}", a.tasks));
    sbatch(
        &mut head,
        "output",
        &logs.join("slurm-%A_%a.out").display().to_string(),
    );
    // the folder as the user spelt it (the task starts in `cwd`), so that
    // the reports quote the command a single process would have run
    let mut cmd = vec![
        exe.display().to_string(),
        kind.to_string(),
        a.study.display().to_string(),
        "--out".into(),
        a.out.display().to_string(),
    ];
    cmd.extend(a.args.iter().cloned());
    let cmd: Vec<String> = cmd.iter().map(|s| shell_quote(s)).collect();
    let job = format!(
        "#!/bin/bash\n# One shard of `vamp {kind} {}` per array task; vamp merge runs after them.\n{head}{common}set -euo pipefail\ncd {}\nexec {} --shard \"${{SLURM_ARRAY_TASK_ID}}/{}\" --resume --quiet\n",
        a.study.display(),
        shell_quote(&cwd.display().to_string()),
        cmd.join(" "),
        a.tasks
    );
    let mut mhead = String::new();
    sbatch(&mut mhead, "job-name", &format!("vamp-{name}-merge"));
    sbatch(
        &mut mhead,
        "output",
        &logs.join("slurm-merge-%j.out").display().to_string(),
    );
    let merge = format!(
        "#!/bin/bash\n# Merge the shards of `vamp {kind} {}` into one study; submitted with --dependency=afterok on the array.\n{mhead}{common}set -euo pipefail\ncd {}\nexec {} merge {} --quiet\n",
        a.study.display(),
        shell_quote(&cwd.display().to_string()),
        shell_quote(&exe.display().to_string()),
        shell_quote(&a.out.display().to_string()),
    );
    (job, merge)
}

/// `vamp slurm`: write `DIR/job.sbatch` and `DIR/merge.sbatch`, and with
/// `--submit` submit both, the merge after the array (`afterok`).
pub fn slurm(a: &SlurmArgs) -> Result<()> {
    if a.tasks == 0 {
        bail!("--tasks = 0: give at least 1 array task");
    }
    if a.cpus_per_task == Some(0) {
        bail!("--cpus-per-task = 0: give at least 1");
    }
    let kind = kind_of(&a.study, a.kind.as_deref())?;
    // the command line each task runs must parse
    let mut probe = vec![
        "vamp".to_string(),
        kind.clone(),
        a.study.display().to_string(),
        "--out".into(),
        a.out.display().to_string(),
    ];
    probe.extend(a.args.iter().cloned());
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
    if !a.submit {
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
