//! The job scripts of a sharded study on Slurm: one array task per shard
//! (each the study's own command with `--shard K/N --resume`) and a merge
//! job that `vamp slurm --submit` makes depend on the array (`afterok`).

use crate::study::shards::SHARDS;
use std::path::{Path, PathBuf};

/// A sharded study as a Slurm job array.
#[derive(Debug, Clone)]
pub struct JobArray {
    /// The study file, as the user spelt it.
    pub study: PathBuf,
    /// The study's output folder, as the user spelt it.
    pub out: PathBuf,
    /// Array tasks, one shard each.
    pub tasks: usize,
    pub partition: Option<String>,
    /// Slurm's time limit per task, e.g. "01:00:00".
    pub time: Option<String>,
    pub cpus_per_task: Option<usize>,
    /// Further options of the study command.
    pub args: Vec<String>,
}

impl JobArray {
    /// The study command every array task runs (before its `--shard`),
    /// with `program` as the executable: the study file and the folder as
    /// the user spelt them, then the further options.
    pub fn command(&self, program: &str, kind: &str) -> Vec<String> {
        let mut cmd = vec![
            program.to_string(),
            kind.to_string(),
            self.study.display().to_string(),
            "--out".into(),
            self.out.display().to_string(),
        ];
        cmd.extend(self.args.iter().cloned());
        cmd
    }
}

/// A word as the shell reads it back: bare where that is safe, else quoted.
pub fn shell_quote(s: &str) -> String {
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
pub fn scripts(a: &JobArray, kind: &str, exe: &Path, cwd: &Path, out: &Path) -> (String, String) {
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
    let cmd: Vec<String> = a
        .command(&exe.display().to_string(), kind)
        .iter()
        .map(|s| shell_quote(s))
        .collect();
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
