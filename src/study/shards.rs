//! Studies split across processes and machines: the plan a sharded study
//! records in `DIR/shards/plan.json`, the marker a finished shard leaves, the
//! union of the shard journals that a merge answers from, the list of the
//! evaluations no shard holds, and which study command runs a sharded study
//! file.
//!
//! A shard replays the whole study and simulates only what it owns (see
//! [`super::journal::Shard`]); ownership depends on a design's key, its
//! optimiser start or its job, never on timing, so the union of the shards
//! is the journal one process would have written.

use super::evaluate::Evaluation;
use super::journal::{hash, Journal, Mode, Shard, ShardBy};
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The folder of a study's shard journals, its plan and Slurm logs.
pub const SHARDS: &str = "shards";
/// The plan of a sharded study: what every shard runs.
pub const PLAN: &str = "plan.json";

/// The commands whose evaluations can be split into shards, for messages.
pub const SHARDABLE: &str = "`vamp sensitivity` (oat, morris, sobol), `vamp map`, `vamp frf`, `vamp optimise` with method nelder-mead (by start), with several swarms or categorical variables searched combination by combination (by swarm), `vamp compare` with [reoptimise] (by variant) and `vamp thresholds` (by mechanism and assumption)";

/// The study command that runs a sharded study file: `kind` (as `vamp slurm
/// --kind` gives it) when given, else read off the file's tables.
pub fn kind_of(study: &Path, kind: Option<&str>) -> Result<String> {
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

/// What every shard of a study runs, recorded in `DIR/shards/plan.json` by
/// the first shard and checked by the others and by the merge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The command line without `--shard`, `--resume`, `--threads`, `--quiet`.
    pub command: Vec<String>,
    /// The folder the command was run from (its relative paths start there).
    pub cwd: PathBuf,
    /// Number of shards.
    pub count: usize,
    /// "key", "stream", "swarm-K" (K swarms to a combination), "job" or
    /// "variant": how evaluations are divided.
    pub divide_by: String,
    /// SHA-256 of the study file, to refuse a merge after it changed.
    pub study_sha256: Option<String>,
}

impl Plan {
    /// The plan of `count` shards of `command` (run from `cwd`), divided
    /// `divide_by` (see [`Plan::divide_by`]).
    pub fn new(command: Vec<String>, cwd: PathBuf, count: usize, divide_by: &str) -> Plan {
        Plan {
            study_sha256: study_file(&command).and_then(|s| sha_of(&cwd.join(s))),
            command,
            cwd,
            count,
            divide_by: divide_by.into(),
        }
    }

    /// The study file its command names (the first positional argument).
    pub fn study_file(&self) -> Option<&str> {
        study_file(&self.command)
    }

    /// Whether the study file (relative to the current folder) differs
    /// from the one the shards ran.
    pub fn study_changed(&self) -> bool {
        match (self.study_file(), &self.study_sha256) {
            (Some(study), Some(sha)) => sha_of(Path::new(study)).as_ref() != Some(sha),
            _ => false,
        }
    }

    /// An error when the study file differs from the one the shards ran
    /// (see [`Plan::study_changed`]).
    pub fn check_study_unchanged(&self) -> Result<()> {
        if self.study_changed() {
            bail!(
                "{} changed since the shards ran: run the shards again (or restore the file)",
                self.study_file().unwrap_or("the study file")
            );
        }
        Ok(())
    }

    /// How its evaluations are divided.
    pub fn by(&self) -> ShardBy {
        match self.divide_by.as_str() {
            "stream" => ShardBy::Stream,
            "job" => ShardBy::Job,
            other => match other.strip_prefix("swarm-").map(str::parse) {
                Some(Ok(swarms)) => ShardBy::Swarm(swarms),
                _ => ShardBy::Key,
            },
        }
    }
}

/// The study file named by a command line (its first positional argument).
fn study_file(command: &[String]) -> Option<&str> {
    command.get(1).map(String::as_str)
}

fn sha_of(path: &Path) -> Option<String> {
    let bytes = std::fs::read(path).ok()?;
    Some(hash(&String::from_utf8_lossy(&bytes)))
}

/// How a plan names a division.
pub fn by_name(by: ShardBy) -> String {
    match by {
        ShardBy::Key => "key".into(),
        ShardBy::Stream => "stream".into(),
        ShardBy::Swarm(swarms) => format!("swarm-{swarms}"),
        ShardBy::Job => "job".into(),
    }
}

/// Check `plan` against the plan already recorded in `out` (every shard
/// must run the same study): `Ok(None)` when it matches, the text of
/// `plan.json` to write when there is none yet (the first shard records it).
pub fn check_plan(out: &Path, plan: &Plan) -> Result<Option<String>> {
    let path = out.join(SHARDS).join(PLAN);
    if path.exists() {
        let old = read_plan(out)?;
        if old != *plan {
            bail!(
                "{} is the plan of another sharded run ({} shards of `vamp {}`, run from {}); this one is {} shards of `vamp {}`: choose another --out, or remove {} to start over",
                path.display(),
                old.count,
                old.command.join(" "),
                old.cwd.display(),
                plan.count,
                plan.command.join(" "),
                out.join(SHARDS).display()
            );
        }
        return Ok(None);
    }
    Ok(Some(serde_json::to_string_pretty(&plan)? + "\n"))
}

/// The plan recorded in `out`.
pub fn read_plan(out: &Path) -> Result<Plan> {
    let path = out.join(SHARDS).join(PLAN);
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "cannot read {}: is {} the --out of a study run with --shard K/N?",
            path.display(),
            out.display()
        )
    })?;
    serde_json::from_str(&text).with_context(|| format!("in {}", path.display()))
}

/// The marker a finished shard leaves for the merge.
pub fn done_marker(out: &Path, index: usize, count: usize) -> PathBuf {
    out.join(SHARDS).join(format!("done-{index}-of-{count}"))
}

/// The union of the shard journals in `dir` (canonical), each evaluation
/// once: an error for a shard that left nothing, or for an evaluation that
/// two shards of a key division both hold (a plan that changed under the
/// run).
pub fn union(dir: &Path, plan: &Plan) -> Result<Vec<Evaluation>> {
    let shards = dir.join(SHARDS);
    let mut absent = Vec::new();
    let by_variant = plan.divide_by == "variant";
    let mut owner: BTreeMap<String, usize> = BTreeMap::new();
    let mut duplicated: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    let mut records = Vec::new();
    for k in 1..=plan.count {
        if by_variant {
            // each variant's journal sits in its own folder, from one shard
            if !done_marker(dir, k, plan.count).exists() {
                absent.push(format!("{k}/{}", plan.count));
            }
            continue;
        }
        let shard = Shard {
            index: k,
            count: plan.count,
            by: plan.by(),
        };
        let path = shards.join(shard.file_name());
        if !path.exists() {
            absent.push(format!("{k}/{}", plan.count));
            continue;
        }
        let mut seen = std::collections::BTreeSet::new();
        for e in Journal::<Evaluation>::read(&path)? {
            // a resumed shard never writes a key twice; a key in two shards is
            // a plan that changed under the run
            if !seen.insert(e.key.clone()) {
                continue;
            }
            match owner.get(&e.key) {
                // two jobs or searches may ask for one design: the same
                // record twice (a key division gives each design one owner)
                Some(_) if plan.by() != ShardBy::Key => {}
                Some(first) => duplicated
                    .entry(e.key.clone())
                    .or_insert_with(|| vec![*first])
                    .push(k),
                None => {
                    owner.insert(e.key.clone(), k);
                    records.push(e);
                }
            }
        }
    }
    if !absent.is_empty() {
        bail!(
            "{}: {} {} of `vamp {}`: run {} with --shard (and --resume), then merge again",
            shards.display(),
            if by_variant {
                "no finished run of shard"
            } else {
                "no journal from shard"
            },
            absent.join(", "),
            plan.command.join(" "),
            if absent.len() == 1 { "it" } else { "them" }
        );
    }
    if !duplicated.is_empty() {
        let list: Vec<String> = duplicated
            .iter()
            .take(5)
            .map(|(key, ks)| {
                let ks: Vec<String> = ks.iter().map(|k| k.to_string()).collect();
                format!(
                    "{} in shards {}",
                    &key[..12.min(key.len())],
                    ks.join(" and ")
                )
            })
            .collect();
        bail!(
            "{} evaluations are in more than one shard journal ({}): the shards did not share one plan; remove {} and run the shards again",
            duplicated.len(),
            list.join("; "),
            shards.display()
        );
    }
    Ok(records)
}

/// Which variants of a comparison this process re-optimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variants {
    /// Every variant, with its reports (one process, or a merge).
    All { merge: bool },
    /// Variant `i` where `i mod count = index - 1`; no report.
    Shard { index: usize, count: usize },
}

impl Variants {
    /// Whether variant `i` (0-based, in file order) runs here.
    pub fn owns(&self, i: usize) -> bool {
        match *self {
            Variants::All { .. } => true,
            Variants::Shard { index, count } => i % count == index - 1,
        }
    }

    /// Keep the items (variants, their models) of the variants that run here.
    pub fn keep<T>(&self, items: &mut Vec<T>) {
        let mut i = 0;
        items.retain(|_| {
            i += 1;
            self.owns(i - 1)
        });
    }
}

/// The journal a merge answers from: the union of the shard journals, one
/// record a line.
pub fn journal_text(records: &[Evaluation]) -> Result<String> {
    records.iter().map(super::journal::line).collect()
}

/// For a merge: the error that lists the evaluations the replay asked for
/// and no shard journal holds, by owning shard; `None` when nothing is missing.
pub fn missing_error(journal: &Journal, out: &Path, by: ShardBy) -> Result<Option<String>> {
    let missing = journal.missing();
    if missing.is_empty() {
        return Ok(None);
    }
    let plan = read_plan(out)?;
    let mut by_shard: BTreeMap<usize, usize> = BTreeMap::new();
    for m in &missing {
        *by_shard
            .entry(Shard::owner(by, plan.count, m.unit, &m.key))
            .or_default() += 1;
    }
    let owners: Vec<String> = by_shard
        .iter()
        .map(|(k, n)| format!("{n} of shard {k}/{}", plan.count))
        .collect();
    let first: Vec<String> = missing
        .iter()
        .take(5)
        .map(|m| {
            format!(
                "stream {} request {}: {}",
                m.stream,
                m.seq,
                m.design.join(" ")
            )
        })
        .collect();
    // journal keys name the code: shards of another build answer nothing
    let held = journal.len();
    let hint = if held > 0 && journal.answered() == 0 {
        format!(" None of the {held} evaluations in the shard journals was asked for: they were written by another build of vamp (journal keys name the code's physics fingerprint) or for another study.")
    } else {
        String::new()
    };
    Ok(Some(format!(
            "{} evaluations are in no shard journal ({}): re-run those shards with --resume, then merge again.{hint} The first: {}",
            missing.len(),
            owners.join(", "),
            first.join("; ")
        )))
}

/// A command line (without the program name), less the options that do
/// not change the study's results (`--shard`, `--threads`, `--resume`,
/// `--quiet`).
pub fn study_command(args: impl IntoIterator<Item = String>) -> Vec<String> {
    let mut out = Vec::new();
    let mut args = args.into_iter();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--shard" | "--threads" => {
                args.next();
            }
            "--resume" | "--quiet" => {}
            _ if a.starts_with("--shard=") || a.starts_with("--threads=") => {}
            _ => out.push(a),
        }
    }
    out
}

impl Plan {
    /// The command line of the merge's replay: the shards' command with
    /// `--out` (as the shards spelt it, where it names `dir`, so that the
    /// reports quote a single process's command), `--resume`, and the
    /// merge's own `--threads` and `--quiet`.
    pub fn merge_command(&self, dir: &Path, threads: Option<usize>, quiet: bool) -> Vec<String> {
        let mut command = vec!["vamp".to_string()];
        let mut spelt = None;
        let mut args = self.command.iter();
        while let Some(a) = args.next() {
            if a == "--out" {
                spelt = args.next().cloned();
            } else if let Some(o) = a.strip_prefix("--out=") {
                spelt = Some(o.to_string());
            } else {
                command.push(a.clone());
            }
        }
        // the folder as the shards' command line spelt it, so that the reports
        // quote the same command as a single-process run's
        let out = match spelt {
            Some(o) if std::fs::canonicalize(&o).ok().as_deref() == Some(dir) => o,
            _ => dir.display().to_string(),
        };
        command.push("--out".into());
        command.push(out);
        command.push("--resume".into());
        if let Some(t) = threads {
            command.push("--threads".into());
            command.push(t.to_string());
        }
        if quiet {
            command.push("--quiet".into());
        }
        command
    }
}

/// After a merged comparison's re-optimisations: an error naming every
/// variant whose journal lacks an evaluation the replay asked for; else
/// the journals go on as whole runs.
pub fn check_merged(journals: &[(&str, &Journal)]) -> Result<()> {
    let short: Vec<String> = journals
        .iter()
        .filter(|(_, j)| !j.missing().is_empty())
        .map(|(name, j)| format!("{name} ({} evaluations)", j.missing().len()))
        .collect();
    if !short.is_empty() {
        bail!(
            "the journals of {} lack evaluations their re-optimisation asks for: re-run their shards with --resume, then merge again",
            short.join(", ")
        );
    }
    for (_, j) in journals {
        j.set_mode(Mode::Whole);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn a_sharded_study_is_run_by_the_command_its_tables_name() {
        let dir = std::env::temp_dir().join(format!("vamp-kind-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let kind = |text: &str, given: Option<&str>| {
            let path = dir.join("study.toml");
            std::fs::write(&path, text).unwrap();
            kind_of(&path, given).map_err(|e| e.to_string())
        };
        assert_eq!(kind("[sensitivity]\n", None).unwrap(), "sensitivity");
        assert_eq!(kind("[frf]\n", None).unwrap(), "frf");
        assert_eq!(kind("[[variant]]\n", None).unwrap(), "compare");
        assert_eq!(kind("[[sweep]]\n", None).unwrap(), "thresholds");
        // a calibration has sweeps and a [match]; it is not sharded
        assert!(kind("[[sweep]]\n[match]\n", None)
            .unwrap_err()
            .contains("give --kind map or --kind optimise"));
        assert_eq!(kind("[study]\n", Some("map")).unwrap(), "map");
        assert_eq!(
            kind("[study]\n", Some("paper")).unwrap_err(),
            "--kind = \"paper\": a sharded study is one of sensitivity, map, frf, optimise, compare, thresholds"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn shard_k_of_n_re_optimises_every_nth_variant_from_the_kth() {
        let mut names = vec!["a", "b", "c", "d", "e"];
        Variants::Shard { index: 2, count: 2 }.keep(&mut names);
        assert_eq!(names, ["b", "d"]);
        let mut names = vec!["a", "b", "c", "d", "e"];
        Variants::Shard { index: 1, count: 3 }.keep(&mut names);
        assert_eq!(names, ["a", "d"]);
        let mut names = vec!["a", "b", "c"];
        Variants::All { merge: true }.keep(&mut names);
        assert_eq!(names, ["a", "b", "c"]);
    }

    #[test]
    fn a_plan_records_the_command_without_the_options_that_do_not_change_results() {
        let argv = words("map s.toml --x a --shard 2/4 --threads 3 --out d --resume --quiet --shard=1/2 --threads=2");
        assert_eq!(study_command(argv), words("map s.toml --x a --out d"));
    }

    #[test]
    fn the_merge_replays_the_command_over_the_folder_with_resume() {
        let plan = Plan {
            command: words("map s.toml --out=elsewhere --x a"),
            cwd: PathBuf::from("/"),
            count: 2,
            divide_by: "key".into(),
            study_sha256: None,
        };
        let dir = Path::new("/no/such/dir");
        assert_eq!(
            plan.merge_command(dir, Some(4), true),
            words("vamp map s.toml --x a --out /no/such/dir --resume --threads 4 --quiet")
        );
    }
}
