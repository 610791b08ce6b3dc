//! A study split into shards (`--shard K/N`, by hand, through the job
//! scripts of `vamp slurm`, or on a real Slurm cluster) and merged with
//! `vamp merge` writes the same reports as one process, to the last bit
//! (wall times aside); a merge that lacks or doubles an evaluation says so.

mod common;

use common::{stable_json, tmp, vamp, vamp_in};
use std::path::{Path, PathBuf};

const SOBOL: &str = r#"
[study]
name = "sobol-shards"
seed = 5

[base]
case = "inertial-resistor"
set = ["simulation.duration=2.0"]

[[variable]]
key = "generator.resistance"
min = 1.0
max = 10.0
log = true

[[variable]]
key = "mechanism.l2"
min = 0.2205
max = 0.2320

[objective]
score = "decay_rate_energy"

[sensitivity]
method = "sobol"
scores = ["decay_rate_energy", "peak_current_a"]

[sensitivity.sobol]
samples = 16
"#;

const MAP: &str = r#"
[study]
name = "map-shards"
budget = 1

[base]
case = "inertial-resistor"
set = ["simulation.duration=2.0"]

[[variable]]
key = "generator.resistance"
min = 0.1
max = 100.0
log = true

[[variable]]
key = "mechanism.l2"
min = 0.2205
max = 0.2320

[objective]
score = "decay_rate_energy"
robust = "none"

[[constraint]]
score = "peak_current_a"
max = 0.252
"#;

const NELDER_MEAD: &str = r#"
[study]
name = "nm-shards"
seed = 3
budget = 24

[base]
case = "inertial-resistor"
set = ["simulation.duration=2.0"]

[[variable]]
key = "generator.resistance"
min = 1.0
max = 20.0
log = true

[[variable]]
key = "mechanism.l2"
min = 0.2205
max = 0.2320

[objective]
score = "decay_rate_energy"
robust = "none"

[optimiser]
method = "nelder-mead"
starts = 3
"#;

/// The controller's choice, added to the Nelder-Mead study's space: two
/// combinations.
const MIXED_SWARMS: &str = r#"
[[variable]]
key = "controller.kind"
choices = ["none", "range-threshold"]
"#;

const COMPARE: &str = r#"
[comparison]
name = "compare-shards"
about = "three pivot heights, each at its best resistance"

[base]
case = "inertial-resistor"
set = ["simulation.duration=2.0"]

[[variant]]
name = "paper"
about = "the paper's pivot"
set = []

[[variant]]
name = "closer"
about = "pivot 2 mm higher"
set = ["mechanism.pivot_height=0.402"]

[[variant]]
name = "further"
about = "pivot 10 mm lower"
set = ["mechanism.pivot_height=0.39"]

[reoptimise]
seed = 1
budget = 10

[[reoptimise.variable]]
key = "generator.resistance"
min = 0.5
max = 200.0
log = true

[reoptimise.objective]
score = "decay_rate_energy"
sense = "maximise"

[reoptimise.optimiser]
method = "golden-section"
"#;

const THRESHOLDS: &str = r#"
[study]
name = "thresholds-shards"
seed = 7

[base]
set = ["generator.resistance=10.0", "simulation.duration=3.0"]

[[mechanism]]
name = "inertia-free"
case = "inertia-free-control"
paper = 0.16

[[mechanism]]
name = "inertial"
case = "inertial-control"
paper = 0.12

[tuning]
min = 0.02
max = 0.50
coarse = 7
budget = 4
method = "brent"

[robust]
amplitude_factors = [0.95, 1.05]
jitter = 0.01

[sweep]
points = 9

[[assumption]]
key = "generator.k_phi"
values = [0.75, 1.0, 1.25]
"#;

const MAP_ARGS: [&str; 6] = [
    "--x",
    "generator.resistance",
    "--y",
    "mechanism.l2",
    "--points",
    "5",
];

/// Write a study file into `dir`.
fn study(dir: &Path, name: &str, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn ok(args: &[&str]) -> String {
    let (code, out, err) = vamp(args);
    assert_eq!(code, 0, "vamp {}: {err}", args.join(" "));
    out + &err
}

/// Run `vamp ARGS` in `cwd`; it must succeed. Returns what it printed.
fn ok_in(cwd: &Path, args: &[&str]) -> String {
    let (code, out) = run_in(cwd, args);
    assert_eq!(code, 0, "vamp {}: {out}", args.join(" "));
    out
}

/// Two folders holding the same study file, `one/` for the single process
/// and `sharded/`: run from each, one command line reads the same in both
/// (the reports quote it), so their reports can be compared whole.
fn pair(test: &str, name: &str, text: &str) -> (PathBuf, PathBuf) {
    let d = tmp(test);
    let (one, sharded) = (d.join("one"), d.join("sharded"));
    study(&one, name, text);
    study(&sharded, name, text);
    (one, sharded)
}

/// JSON fields that differ between any two runs, besides `common::VOLATILE`;
/// "command" is also the provenance's: the process's own command line.
const WALL: &[&str] = &[
    "command",
    "search_wall_time_s",
    "simulated_wall_time_s",
    "modal_wall_time_s",
];

/// Seconds of wall time in a README, masked (they differ between any two runs).
fn mask_wall_times(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let words: Vec<&str> = line.split(' ').collect();
        let mut masked = Vec::with_capacity(words.len());
        for (i, w) in words.iter().enumerate() {
            let seconds = words.get(i + 1).is_some_and(|n| n.starts_with('s'));
            let digits = w.trim_start_matches('(');
            let number = !digits.is_empty() && digits.parse::<f64>().is_ok();
            masked.push(if seconds && number { "#" } else { w });
        }
        out.push_str(&masked.join(" "));
        out.push('\n');
    }
    out
}

/// A CSV without its wall-time column.
fn csv_without_wall(path: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let head = r.headers().unwrap().clone();
    let keep: Vec<usize> = (0..head.len())
        .filter(|&i| !head[i].contains("wall"))
        .collect();
    let mut rows = vec![keep.iter().map(|&i| head[i].to_string()).collect()];
    for rec in r.records() {
        let rec = rec.unwrap();
        rows.push(keep.iter().map(|&i| rec[i].to_string()).collect());
    }
    rows
}

/// Every report of `one` (a single-process run) equals the same file of
/// `merged`, wall times aside.
fn assert_same_reports(one: &Path, merged: &Path) {
    assert_same_files(one, merged, 4);
}

/// As [`assert_same_reports`], for a folder of at least `least` files.
fn assert_same_files(one: &Path, merged: &Path, least: usize) {
    let mut compared = 0;
    for entry in std::fs::read_dir(one).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        // the journal's order depends on timing; the lock is the writer's pid
        if path.is_dir() || name == "journal.jsonl" || name.starts_with('.') {
            continue;
        }
        let other = merged.join(&name);
        assert!(other.exists(), "the merge wrote no {name}");
        match path.extension().and_then(|e| e.to_str()) {
            // "command" is also the provenance's: the process's own command line
            Some("json") => assert_eq!(
                stable_json(&path, WALL),
                stable_json(&other, WALL),
                "{name} differs"
            ),
            Some("csv") => assert_eq!(
                csv_without_wall(&path),
                csv_without_wall(&other),
                "{name} differs"
            ),
            Some("md") => assert_eq!(
                mask_wall_times(&std::fs::read_to_string(&path).unwrap()),
                mask_wall_times(&std::fs::read_to_string(&other).unwrap()),
                "{name} differs"
            ),
            _ => assert!(
                std::fs::read(&path).unwrap() == std::fs::read(&other).unwrap(),
                "{name} differs"
            ),
        }
        compared += 1;
    }
    assert!(compared >= least, "only {compared} reports compared");
}

/// Run `vamp ARGS` in `cwd`: exit code, and what it printed (stdout, then stderr).
fn run_in(cwd: &Path, args: &[&str]) -> (i32, String) {
    let (code, out, err) = vamp_in(cwd, args);
    (code, out + &err)
}

/// Run `vamp ARGS --shard K/N` in `cwd` for every K, each as its own
/// process; returns what each shard printed.
fn in_shards(cwd: &Path, args: &[&str], n: usize) -> Vec<String> {
    (1..=n)
        .map(|k| {
            let shard = format!("{k}/{n}");
            let mut a = args.to_vec();
            a.extend(["--shard", &shard]);
            ok_in(cwd, &a)
        })
        .collect()
}

#[test]
fn a_sobol_study_in_three_shards_merges_to_the_single_process_study() {
    let (one, sh) = pair("sobol", "sobol.toml", SOBOL);
    let args = ["sensitivity", "sobol.toml", "--out", "out", "--quiet"];
    ok_in(&one, &args);
    for (k, out) in in_shards(&sh, &args, 3).iter().enumerate() {
        assert!(out.contains(&format!("shard {}/3", k + 1)), "{out}");
    }
    // a shard writes its journal and no report
    assert!(!sh.join("out/sobol.json").exists());
    // every evaluation in exactly one shard: 16 (d + 2) = 64
    let mut total = 0;
    for k in 1..=3 {
        let path = sh.join(format!("out/shards/shard-{k}-of-3.jsonl"));
        let n = std::fs::read_to_string(path).unwrap().lines().count();
        assert!(n > 0, "shard {k} simulated nothing");
        total += n;
    }
    assert_eq!(total, 64);
    // merged from another folder: the plan knows where the shards ran
    ok_in(
        &std::env::temp_dir(),
        &["merge", sh.join("out").to_str().unwrap(), "--quiet"],
    );
    assert_same_reports(&one.join("out"), &sh.join("out"));
}

#[test]
fn a_design_map_in_four_shards_merges_to_the_single_process_map() {
    let (one, sh) = pair("map", "map.toml", MAP);
    let mut args = vec!["map", "map.toml", "--out", "out", "--quiet"];
    args.extend(MAP_ARGS);
    ok_in(&one, &args);
    in_shards(&sh, &args, 4);
    ok_in(&sh, &["merge", "out", "--quiet"]);
    assert_same_reports(&one.join("out"), &sh.join("out"));
}

#[test]
fn nelder_mead_starts_split_into_shards_merge_to_the_single_process_optimum() {
    // with the answer refined after the merge, as after the single search
    let refined = NELDER_MEAD.replace("starts = 3", "starts = 3\nrefine = true");
    for (name, text) in [("nm", NELDER_MEAD.to_string()), ("nm-refined", refined)] {
        let (one, sh) = pair(name, "nm.toml", &text);
        let args = ["optimise", "nm.toml", "--out", "out", "--quiet"];
        ok_in(&one, &args);
        in_shards(&sh, &args, 2);
        ok_in(&sh, &["merge", "out", "--quiet"]);
        assert_same_reports(&one.join("out"), &sh.join("out"));
    }
}

/// Each swarm runs whole in one shard with its polish, which starts from
/// that swarm's best: the merge is the single-process optimum, for several
/// swarms and for the combinations of a mixed space (one swarm each, or
/// two).
#[test]
fn swarms_split_into_shards_merge_to_the_single_process_optimum() {
    // the Nelder-Mead study's space, searched by two swarms with their polish
    let swarms = NELDER_MEAD.replace("budget = 24", "budget = 48").replace(
        "method = \"nelder-mead\"\nstarts = 3",
        "particles = 4\nswarms = 2\npolish = 0.5",
    );
    assert!(swarms.contains("swarms = 2") && swarms.contains("budget = 48"));
    let mixed = swarms.replace("[objective]", &format!("{MIXED_SWARMS}\n[objective]"));
    let mixed_one = mixed.replace("swarms = 2", "swarms = 1");
    for (name, text, n) in [
        ("swarms", swarms.clone(), 2),
        // four searches in four shards: one each
        ("mixed-swarms", mixed, 4),
        ("mixed-one-swarm", mixed_one, 2),
    ] {
        let (one, sh) = pair(name, "swarms.toml", &text);
        let args = ["optimise", "swarms.toml", "--out", "out", "--quiet"];
        ok_in(&one, &args);
        in_shards(&sh, &args, n);
        // every shard simulated a part
        for k in 1..=n {
            let j = sh.join(format!("out/shards/shard-{k}-of-{n}.jsonl"));
            let lines = std::fs::read_to_string(&j).unwrap().lines().count();
            assert!(lines > 0, "{name}: shard {k} simulated nothing");
        }
        ok_in(&sh, &["merge", "out", "--quiet"]);
        assert_same_reports(&one.join("out"), &sh.join("out"));
    }
    // one swarm over a plain space is one search, and refuses shards
    let d = tmp("one-swarm");
    let s = study(&d, "one.toml", &swarms.replace("swarms = 2", "swarms = 1"));
    let out = d.join("out");
    refuses_shards(&[
        "optimise",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
}

/// `vamp ARGS --shard 1/2` is refused: the study's evaluations depend on
/// each other's results.
fn refuses_shards(args: &[&str]) {
    let mut a = args.to_vec();
    a.extend(["--shard", "1/2"]);
    let (code, _, err) = vamp(&a);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot be split into shards"), "{err}");
}

#[test]
fn a_comparison_split_by_variant_merges_to_the_single_process_comparison() {
    let (one, sh) = pair("compare", "compare.toml", COMPARE);
    let args = ["compare", "compare.toml", "--out", "out", "--quiet"];
    ok_in(&one, &args);
    let said = in_shards(&sh, &args, 2);
    // variants 1 and 3 in shard 1, variant 2 in shard 2
    assert!(said[0].contains("paper, further"), "{}", said[0]);
    assert!(said[1].contains("closer"), "{}", said[1]);
    assert!(!sh.join("out/README.md").exists());
    ok_in(&sh, &["merge", "out", "--quiet"]);
    // the table, comparison.json and README, the figures, and each
    // variant's folder (its journal aside)
    assert_same_files(&one.join("out"), &sh.join("out"), 3);
    assert_same_files(&one.join("out/figures"), &sh.join("out/figures"), 2);
    for v in ["paper", "closer", "further"] {
        assert_same_files(&one.join("out").join(v), &sh.join("out").join(v), 2);
    }
}

#[test]
fn a_threshold_study_split_by_job_merges_to_the_single_process_study() {
    let (one, sh) = pair("thresholds", "thresholds.toml", THRESHOLDS);
    let args = ["thresholds", "thresholds.toml", "--out", "out", "--quiet"];
    ok_in(&one, &args);
    in_shards(&sh, &args, 3);
    assert!(!sh.join("out/thresholds.json").exists());
    ok_in(&sh, &["merge", "out", "--quiet"]);
    assert_same_files(&one.join("out"), &sh.join("out"), 4);
}

#[test]
fn a_merge_of_a_comparison_names_the_shard_that_has_not_run() {
    let d = tmp("compare-missing");
    study(&d, "compare.toml", COMPARE);
    ok_in(
        &d,
        &[
            "compare",
            "compare.toml",
            "--out",
            "out",
            "--quiet",
            "--shard",
            "2/2",
        ],
    );
    let (code, said) = run_in(&d, &["merge", "out"]);
    assert_eq!(code, 2, "{said}");
    assert!(said.contains("no finished run of shard 1/2"), "{said}");
}

#[test]
fn a_merge_names_the_shard_that_has_not_run_and_the_evaluations_in_two_shards() {
    let d = tmp("broken");
    let s = study(&d, "sobol.toml", SOBOL);
    let s = s.to_str().unwrap();
    let sh = d.join("sharded");
    let shd = sh.to_str().unwrap();
    for k in [1, 2] {
        let shard = format!("{k}/3");
        ok(&["sensitivity", s, "--out", shd, "--shard", &shard, "--quiet"]);
    }
    let (code, _, err) = vamp(&["merge", shd]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no journal from shard 3/3"), "{err}");
    // shard 3 runs, but a record of shard 1 is copied into shard 2's journal
    ok(&["sensitivity", s, "--out", shd, "--shard", "3/3", "--quiet"]);
    let one = std::fs::read_to_string(sh.join("shards/shard-1-of-3.jsonl")).unwrap();
    let first = one.lines().next().unwrap().to_string();
    let two = sh.join("shards/shard-2-of-3.jsonl");
    let mut text = std::fs::read_to_string(&two).unwrap();
    text.push_str(&first);
    text.push('\n');
    std::fs::write(&two, &text).unwrap();
    let (code, _, err) = vamp(&["merge", shd]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("more than one shard journal"), "{err}");
    assert!(err.contains("in shards 1 and 2"), "{err}");
    // a shard that lost evaluations: the merge lists them and their shard
    let kept: Vec<&str> = one.lines().skip(3).collect();
    std::fs::write(sh.join("shards/shard-1-of-3.jsonl"), kept.join("\n") + "\n").unwrap();
    std::fs::write(
        &two,
        text.lines()
            .take(text.lines().count() - 1)
            .collect::<Vec<_>>()
            .join("\n")
            + "\n",
    )
    .unwrap();
    let (code, _, err) = vamp(&["merge", shd]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("3 evaluations are in no shard journal (3 of shard 1/3)"),
        "{err}"
    );
    // the re-run shard resumes, and the merge then succeeds
    ok(&[
        "sensitivity",
        s,
        "--out",
        shd,
        "--shard",
        "1/3",
        "--resume",
        "--quiet",
    ]);
    ok(&["merge", shd, "--quiet"]);
    assert!(sh.join("sobol.json").exists());
}

#[test]
fn studies_whose_evaluations_depend_on_each_other_refuse_shards() {
    let d = tmp("refuse");
    let out = d.join("out");
    refuses_shards(&[
        "calibrate",
        "studies/paper-calibration.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    for bad in ["0/2", "3/2", "two", "1/0"] {
        let (code, _, err) = vamp(&[
            "map",
            "studies/map-inertial-resistor.toml",
            "--x",
            "generator.resistance",
            "--y",
            "mechanism.l2",
            "--out",
            out.to_str().unwrap(),
            "--shard",
            bad,
        ]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains("--shard"), "{err}");
    }
    let (code, _, err) = vamp(&["cases", "--shard", "1/2"]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn the_slurm_job_scripts_run_by_hand_give_the_single_process_map() {
    let (one, sh) = pair("scripts", "map.toml", MAP);
    // one thread, as the merge job below gets from SLURM_CPUS_PER_TASK
    let mut args = vec![
        "map",
        "map.toml",
        "--out",
        "cluster",
        "--quiet",
        "--threads",
        "1",
    ];
    args.extend(MAP_ARGS);
    ok_in(&one, &args);
    let mut args = vec![
        "slurm",
        "map.toml",
        "--out",
        "cluster",
        "--tasks",
        "3",
        "--kind",
        "map",
        "--cpus-per-task",
        "1",
        "--time",
        "00:10:00",
        "--",
    ];
    args.extend(MAP_ARGS);
    ok_in(&sh, &args);
    let job = std::fs::read_to_string(sh.join("cluster/job.sbatch")).unwrap();
    assert!(job.contains("#SBATCH --array=1-3"), "{job}");
    assert!(job.contains("#SBATCH --cpus-per-task=1"), "{job}");
    assert!(job.contains("#SBATCH --time=00:10:00"), "{job}");
    assert!(
        job.contains("--shard \"${SLURM_ARRAY_TASK_ID}/3\""),
        "{job}"
    );
    let merge = std::fs::read_to_string(sh.join("cluster/merge.sbatch")).unwrap();
    assert!(merge.contains(" merge "), "{merge}");
    // what Slurm would do: each array task, then the merge, started elsewhere
    let script = |name: &str, task: Option<usize>| {
        let mut c = std::process::Command::new("bash");
        c.arg(sh.join("cluster").join(name))
            .env("SLURM_CPUS_PER_TASK", "1")
            .current_dir(std::env::temp_dir());
        if let Some(k) = task {
            c.env("SLURM_ARRAY_TASK_ID", k.to_string());
        }
        assert!(c.status().unwrap().success(), "{name} {task:?}");
    };
    for k in 1..=3 {
        script("job.sbatch", Some(k));
    }
    script("merge.sbatch", None);
    assert_same_reports(&one.join("cluster"), &sh.join("cluster"));
    // a bad SLURM_CPUS_PER_TASK is an error that names it
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vamp"))
        .current_dir(&one)
        .args(["map", "map.toml", "--out", "bad"])
        .args(MAP_ARGS)
        .env("SLURM_CPUS_PER_TASK", "lots")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("SLURM_CPUS_PER_TASK"), "{err}");
}

/// Wait until Slurm has no job of ours queued or running.
fn wait_for_slurm(ids: &[String], limit_s: u64) -> bool {
    let start = std::time::Instant::now();
    while start.elapsed().as_secs() < limit_s {
        let q = std::process::Command::new("squeue")
            .args(["--noheader", "--jobs", &ids.join(",")])
            .output();
        match q {
            Ok(o) if String::from_utf8_lossy(&o.stdout).trim().is_empty() => return true,
            Ok(_) => {}
            Err(_) => return false,
        }
        std::thread::sleep(std::time::Duration::from_secs(2));
    }
    false
}

/// Submit a study through `vamp slurm --submit` and return its two job ids.
fn submit(cwd: &Path, args: &[&str]) -> Vec<String> {
    let (code, out) = run_in(cwd, args);
    assert_eq!(code, 0, "{out}");
    let ids: Vec<String> = out
        .lines()
        .filter_map(|l| l.strip_prefix("submitted "))
        .filter_map(|l| l.split_whitespace().nth(2).map(str::to_string))
        .collect();
    assert_eq!(ids.len(), 2, "{out}");
    ids
}

/// On a machine with a Slurm cluster (CI starts a one-node one), a Sobol
/// study and a design map submitted as 4-task arrays merge to the
/// single-process results. Without `sbatch` it says so and passes.
#[test]
#[ignore = "needs a running Slurm cluster: .ci/slurm-up starts one"]
fn slurm_arrays_give_the_single_process_sobol_indices_and_map() {
    if std::process::Command::new("sinfo").output().is_err() {
        eprintln!(
            "skipped: no Slurm here (sinfo not found); .ci/slurm-up starts a one-node cluster"
        );
        return;
    }
    let (one, sh) = pair("slurm", "sobol.toml", SOBOL);
    study(&one, "map.toml", MAP);
    study(&sh, "map.toml", MAP);
    let start = std::time::Instant::now();
    let mut ids = submit(
        &sh,
        &[
            "slurm",
            "sobol.toml",
            "--out",
            "sobol",
            "--tasks",
            "4",
            "--cpus-per-task",
            "1",
            "--submit",
        ],
    );
    let mut args = vec![
        "slurm",
        "map.toml",
        "--out",
        "map",
        "--tasks",
        "4",
        "--kind",
        "map",
        "--cpus-per-task",
        "1",
        "--submit",
        "--",
    ];
    args.extend(MAP_ARGS);
    ids.extend(submit(&sh, &args));
    assert!(
        wait_for_slurm(&ids, 240),
        "the Slurm jobs did not finish in 4 minutes"
    );
    let array_wall = start.elapsed().as_secs_f64();
    for out in ["sobol", "map"] {
        assert!(
            sh.join(out).join("README.md").exists(),
            "the merge job wrote no {out}/README.md; its log is in {}",
            sh.join(out).join("shards").display()
        );
    }
    // one process each, one thread as each merge job had
    let start = std::time::Instant::now();
    ok_in(
        &one,
        &[
            "sensitivity",
            "sobol.toml",
            "--out",
            "sobol",
            "--quiet",
            "--threads",
            "1",
        ],
    );
    let mut args = vec![
        "map",
        "map.toml",
        "--out",
        "map",
        "--quiet",
        "--threads",
        "1",
    ];
    args.extend(MAP_ARGS);
    ok_in(&one, &args);
    let one_wall = start.elapsed().as_secs_f64();
    assert_same_reports(&one.join("sobol"), &sh.join("sobol"));
    assert_same_reports(&one.join("map"), &sh.join("map"));
    eprintln!(
        "Slurm arrays (submission to merged reports) {array_wall:.1} s; one process each {one_wall:.1} s"
    );
}
