//! What vamp guarantees (README, "What vamp guarantees"): no stale results on
//! resume, no lost study, no panic at the edges, one writer per folder,
//! atomic files and provenance in every output.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use vamp::study::evaluate::Evaluator;
use vamp::study::Journal;

mod common;
use common::{stable_json, tmp, vamp};

/// A study small enough to run in about a second: 12 evaluations of a
/// two-variable design over 0.5 s runs, with a 5-member ensemble.
const SMALL: &str = r#"
[study]
name = "small"
seed = 5
budget = 12

[base]
case = "inertial-control"
set = ["simulation.duration=0.5"]

[[variable]]
key = "generator.resistance"
min = 1.0
max = 50.0
log = true

[[variable]]
key = "controller.threshold"
min = 0.05
max = 0.3

[objective]
robust = "mean"

[optimiser]
method = "particle-swarm"
particles = 4
"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn journal_lines(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn journal_keys_change_with_the_code_fingerprint_and_only_with_it() {
    let dir = tmp("fingerprint");
    let study = write(&dir, "study.toml", SMALL);
    let (spec, base) = vamp::study::spec::load(&study).unwrap();
    let design = [0.3, 0.6];
    let key = |code: &str| {
        Evaluator::for_code(&spec, base.clone(), None, code)
            .evaluate(0, 0, &design)
            .key
    };
    assert_eq!(
        key("code A"),
        key("code A"),
        "identical code, identical key"
    );
    assert_ne!(key("code A"), key("code B"), "other code, other key");
    // the build's own fingerprint is what Evaluator::new uses
    assert_eq!(
        Evaluator::new(&spec, base.clone(), None)
            .evaluate(0, 0, &design)
            .key,
        key(vamp::provenance::FINGERPRINT)
    );
    assert_eq!(vamp::provenance::FINGERPRINT.len(), 64);

    // a journal written by other code answers nothing; by the same code, all
    let path = dir.join("journal.jsonl");
    {
        let j = Journal::<vamp::study::Evaluation>::open(&path, false).unwrap();
        let ev = Evaluator::for_code(&spec, base.clone(), Some(&j), "old physics");
        ev.evaluate(0, 0, &design);
        assert!(!ev.records()[0].reused);
    }
    let j = Journal::<vamp::study::Evaluation>::open(&path, true).unwrap();
    assert_eq!(j.len(), 1);
    let new_code = Evaluator::for_code(&spec, base.clone(), Some(&j), "new physics");
    new_code.evaluate(0, 0, &design);
    assert!(
        !new_code.records()[0].reused,
        "a resume after a code change answered from the old code's journal"
    );
    let same_code = Evaluator::for_code(&spec, base, Some(&j), "old physics");
    same_code.evaluate(0, 0, &design);
    assert!(same_code.records()[0].reused);
}

#[test]
fn journals_written_apart_and_concatenated_resume_without_simulating() {
    let dir = tmp("concat");
    let study = write(&dir, "study.toml", SMALL);
    // two separate processes and folders, as on two machines, two seeds
    for seed in ["1", "2"] {
        let out = dir.join(format!("seed{seed}"));
        let (code, _, err) = vamp(&[
            "optimise",
            s(&study),
            "--out",
            s(&out),
            "--seed",
            seed,
            "--quiet",
        ]);
        assert_eq!(code, 0, "{err}");
    }
    let merged = dir.join("merged");
    std::fs::create_dir_all(&merged).unwrap();
    let a = std::fs::read_to_string(dir.join("seed1/journal.jsonl")).unwrap();
    let b = std::fs::read_to_string(dir.join("seed2/journal.jsonl")).unwrap();
    assert!(!a.is_empty() && !b.is_empty());
    std::fs::write(merged.join("journal.jsonl"), a + &b).unwrap();
    for seed in ["1", "2"] {
        let (code, _, err) = vamp(&[
            "optimise",
            s(&study),
            "--out",
            s(&merged),
            "--seed",
            seed,
            "--resume",
            "--quiet",
        ]);
        assert_eq!(code, 0, "{err}");
        let run = read_json(&merged.join("run.json"));
        assert_eq!(run["evaluations"], 12);
        assert_eq!(
            run["simulations_run"], 0,
            "seed {seed}: the concatenated journal did not answer every evaluation"
        );
        assert_eq!(
            stable_json(&merged.join("best.json"), &["command"]),
            stable_json(&dir.join(format!("seed{seed}/best.json")), &["command"])
        );
    }
}

#[test]
fn a_wall_clock_timeout_is_its_own_status_counted_apart_and_never_journaled() {
    // the library: a run out of wall time is "timeout", not "diverged"
    let m = vamp::cases::case("inertial-control").unwrap();
    let run = vamp::sim::simulate_with(
        &m,
        vamp::sim::RunOptions {
            wall_limit_s: Some(1e-12),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(run.summary.status, vamp::Status::Timeout);
    assert!(matches!(
        run.summary.cause,
        Some(vamp::Cause::WallClock { limit_s, .. }) if limit_s == 1e-12
    ));
    assert!(run.summary.reason.unwrap().contains("wall-clock"));

    let dir = tmp("timeout");
    let study = write(
        &dir,
        "study.toml",
        &format!("{SMALL}\n[evaluation]\nwall_limit_s = 1e-12\n"),
    );
    let out = dir.join("out");
    let (code, stdout, err) = vamp(&["optimise", s(&study), "--out", s(&out), "--quiet"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("12 timed out"), "{stdout}");
    let best = read_json(&out.join("best.json"));
    assert_eq!(best["timeouts"], 12);
    assert_eq!(best["infeasible"], 12);
    let csv = std::fs::read_to_string(out.join("evaluations.csv")).unwrap();
    assert_eq!(
        csv.lines()
            .skip(1)
            .filter(|l| l.contains(",timeout,"))
            .count(),
        12
    );
    assert!(!csv.contains(",diverged,"));
    // nothing was journaled: a resume runs every evaluation again
    assert!(journal_lines(&out.join("journal.jsonl")).is_empty());
    let (code, _, err) = vamp(&[
        "optimise",
        s(&study),
        "--out",
        s(&out),
        "--resume",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let run = read_json(&out.join("run.json"));
    assert_eq!(
        run["reused"], 0,
        "a timed-out evaluation was answered from the journal"
    );
}

/// Run vamp with its standard output on a pipe whose reader is already
/// closed: every write fails with EPIPE.
fn vamp_into_closed_pipe(args: &[&str]) -> (i32, String) {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = Command::new(env!("CARGO_BIN_EXE_vamp"))
        .args(args)
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_closed_pipe_ends_quietly_and_a_full_device_is_a_clear_error() {
    for args in [
        &["cases"][..],
        &["modes"],
        &["modes", "--json"],
        &["modes", "--case", "inertial-resistor"],
    ] {
        let (code, err) = vamp_into_closed_pipe(args);
        assert_eq!(code, 0, "{args:?} into a closed pipe: {err}");
        assert!(err.is_empty(), "{args:?} into a closed pipe said: {err}");
    }
    // the study commands end with the same kind of report
    let dir = tmp("pipe");
    let study = write(&dir, "study.toml", SMALL);
    let (code, err) =
        vamp_into_closed_pipe(&["optimise", s(&study), "--out", s(&dir.join("o")), "--quiet"]);
    assert_eq!(code, 0, "{err}");
    assert!(dir.join("o/best.json").exists());

    if Path::new("/dev/full").exists() {
        for args in [&["cases"][..], &["modes", "--json"]] {
            let full = std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap();
            let out = Command::new(env!("CARGO_BIN_EXE_vamp"))
                .args(args)
                .stdout(full)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(1), "{args:?} > /dev/full: {err}");
            assert!(!err.contains("panicked"), "{err}");
            assert!(err.contains("cannot write to standard output"), "{err}");
        }
    }
}

#[test]
fn a_second_writer_on_one_folder_is_refused_with_the_holders_pid() {
    let dir = tmp("lock");
    let out = dir.join("out");
    let lock = vamp::report::files::OutLock::acquire(&out).unwrap();
    let holder = std::fs::read_to_string(lock.path()).unwrap();
    assert_eq!(holder.trim(), std::process::id().to_string());
    let study = write(&dir, "study.toml", SMALL);
    for args in [
        vec!["simulate", "--out", s(&out)],
        vec!["optimise", s(&study), "--out", s(&out), "--quiet"],
        vec![
            "optimise",
            s(&study),
            "--out",
            s(&out),
            "--resume",
            "--quiet",
        ],
    ] {
        let (code, _, err) = vamp(&args);
        assert_eq!(code, 2, "{args:?} ran beside another writer");
        assert!(
            err.contains(&format!("pid {}", std::process::id())),
            "{args:?}: {err}"
        );
        assert!(!out.join("summary.json").exists() && !out.join("journal.jsonl").exists());
    }
    drop(lock);
    // released: the folder is free again
    let (code, _, err) = vamp(&[
        "simulate",
        "--set",
        "simulation.duration=0.2",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn simulate_replaces_its_own_files_only_and_leaves_no_temporary_file() {
    let dir = tmp("own");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("summary.json"), "old").unwrap();
    let (code, _, err) = vamp(&[
        "simulate",
        "--set",
        "simulation.duration=0.2",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    assert_eq!(read_json(&out.join("summary.json"))["status"], "ok");
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.iter().all(|n| !n.contains(".tmp")),
        "a temporary file was left: {names:?}"
    );
}

#[test]
fn an_unknown_key_is_named_whole_with_the_valid_ones_and_the_nearest() {
    let dir = tmp("unknown");
    let cases: &[(&str, &[&str])] = &[
        (
            "no.such_key=1",
            &["no.such_key", "not a section", "beam, mechanism, generator"],
        ),
        (
            "beam.lenght=1",
            &["beam.lenght", "did you mean `beam.length`", "elements"],
        ),
        (
            "bem.length=1",
            &["bem.length", "did you mean `beam.length`"],
        ),
        ("generator.k_ph=1", &["did you mean `generator.k_phi`"]),
    ];
    for (set, words) in cases {
        let (code, _, err) = vamp(&["simulate", "--set", set, "--out", s(&dir.join("o"))]);
        assert_eq!(code, 2, "{set}: {err}");
        for w in *words {
            assert!(err.contains(w), "--set {set}: `{}` lacks `{w}`", err.trim());
        }
    }
    // a far-off key gets no suggestion
    let (_, _, err) = vamp(&[
        "simulate",
        "--set",
        "beam.zzzzzz=1",
        "--out",
        s(&dir.join("o")),
    ]);
    assert!(
        err.contains("beam.zzzzzz") && !err.contains("did you mean"),
        "{err}"
    );
    // a model file
    let model = write(&dir, "model.toml", "[solvr]\ntolerance = 1e-8\n");
    let (code, _, err) = vamp(&[
        "simulate",
        "--config",
        s(&model),
        "--out",
        s(&dir.join("o")),
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("solvr.tolerance") && err.contains("did you mean `solver.tolerance`"),
        "{err}"
    );
    // a study file's base sets and its own keys
    let study = write(
        &dir,
        "study.toml",
        &SMALL.replace(
            "set = [\"simulation.duration=0.5\"]",
            "set = [\"simulation.duraton=0.5\"]",
        ),
    );
    let (code, _, err) = vamp(&["optimise", s(&study), "--out", s(&dir.join("s")), "--quiet"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("simulation.duraton") && err.contains("did you mean `simulation.duration`"),
        "{err}"
    );
    let study = write(
        &dir,
        "study2.toml",
        &SMALL.replace("budget = 12", "budgt = 12"),
    );
    let (code, _, err) = vamp(&[
        "optimise",
        s(&study),
        "--out",
        s(&dir.join("s2")),
        "--quiet",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("did you mean `study.budget`"), "{err}");
}

/// The provenance fields every JSON output carries.
fn assert_provenance(path: &Path, seed: Option<u64>) {
    let v = read_json(path);
    let p = path.display();
    assert_eq!(v["schema_version"], vamp::provenance::SCHEMA_VERSION, "{p}");
    assert_eq!(v["vamp_version"], env!("CARGO_PKG_VERSION"), "{p}");
    assert_eq!(v["fingerprint"], vamp::provenance::FINGERPRINT, "{p}");
    if let Some(r) = vamp::provenance::REVISION {
        assert_eq!(v["revision"], r, "{p}");
    }
    assert!(v["command"].as_str().unwrap().contains("--out"), "{p}");
    let date = v["date"].as_str().unwrap();
    // RFC 3339, UTC: 2026-01-31T12:00:00Z
    assert_eq!(date.len(), 20, "{p}: {date}");
    assert!(date.ends_with('Z') && &date[10..11] == "T", "{p}: {date}");
    match seed {
        Some(s) => assert_eq!(v["seed"], s, "{p}"),
        None => assert!(v.get("seed").is_none(), "{p}"),
    }
}

#[test]
fn every_json_output_carries_its_provenance_and_identical_runs_differ_only_in_dates() {
    let dir = tmp("provenance");
    let args = |out: &Path| {
        vec![
            "simulate".to_string(),
            "--case".into(),
            "inertial-control".into(),
            "--set".into(),
            "simulation.duration=0.5".into(),
            "--out".into(),
            s(out).into(),
        ]
    };
    // the same command twice into the same folder
    let out = dir.join("sim");
    let a: Vec<String> = args(&out);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    assert_eq!(vamp(&a).0, 0);
    let first = stable_json(&out.join("summary.json"), &[]);
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert_eq!(vamp(&a).0, 0);
    assert_eq!(stable_json(&out.join("summary.json"), &[]), first);
    assert_eq!(
        std::fs::read_to_string(out.join("timeseries.csv")).unwrap(),
        csv
    );
    assert_provenance(&out.join("summary.json"), None);
    // the units of timeseries.csv, column by column
    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["timeseries"]["file"], "timeseries.csv");
    let header = csv.lines().next().unwrap();
    for col in header.split(',') {
        assert!(
            summary["timeseries"]["units"][col].is_string(),
            "no unit for {col}"
        );
    }
    assert_eq!(summary["timeseries"]["units"]["t"], "s");
    assert_eq!(summary["timeseries"]["units"]["current"], "A");

    let study = write(&dir, "study.toml", SMALL);
    let out = dir.join("opt");
    assert_eq!(
        vamp(&["optimise", s(&study), "--out", s(&out), "--quiet"]).0,
        0
    );
    assert_provenance(&out.join("best.json"), Some(5));
    // the modal analysis as JSON on standard output too
    let (code, json, _) = vamp(&["modes", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["fingerprint"], vamp::provenance::FINGERPRINT);
    assert!(v["date"].is_string() && v["bare_beam"].is_array());
    assert_provenance(&out.join("run.json"), Some(5));
}

/// Kill a study with SIGKILL at ten seeded random moments, resuming each
/// time; it must end as the uninterrupted run does.
#[test]
fn a_study_killed_at_ten_random_moments_ends_as_an_uninterrupted_one() {
    let dir = tmp("kill9");
    let text = SMALL.replace("budget = 12", "budget = 40");
    let study = write(&dir, "study.toml", &text);
    let full = dir.join("full");
    let t0 = std::time::Instant::now();
    let (code, _, err) = vamp(&["optimise", s(&study), "--out", s(&full), "--quiet"]);
    assert_eq!(code, 0, "{err}");
    let reference_s = t0.elapsed().as_secs_f64();

    let out = dir.join("killed");
    // a fixed seed: the same ten moments on every run of the test
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut killed = 0;
    for round in 0..10 {
        let mut args = vec!["optimise", s(&study), "--out", s(&out), "--quiet"];
        if round > 0 {
            args.push("--resume");
        }
        let mut child = Command::new(env!("CARGO_BIN_EXE_vamp"))
            .args(&args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let wait = next() * reference_s * 0.6;
        std::thread::sleep(std::time::Duration::from_secs_f64(wait));
        // Child::kill sends SIGKILL
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap();
            killed += 1;
        }
        child.wait().unwrap();
    }
    assert!(killed >= 3, "only {killed} of the 10 runs were cut off");
    let (code, _, err) = vamp(&[
        "optimise",
        s(&study),
        "--out",
        s(&out),
        "--resume",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        stable_json(&out.join("best.json"), &["command"]),
        stable_json(&full.join("best.json"), &["command"])
    );
    // the same set of evaluations, each journaled once
    let keys = |p: PathBuf| {
        let mut k: Vec<String> = journal_lines(&p)
            .iter()
            .map(|v| v["key"].as_str().unwrap().to_string())
            .collect();
        k.sort();
        k
    };
    let got = keys(out.join("journal.jsonl"));
    let mut unique = got.clone();
    unique.dedup();
    assert_eq!(unique.len(), got.len(), "an evaluation was journaled twice");
    assert_eq!(got, keys(full.join("journal.jsonl")));
    // every column but the wall time must match
    let strip = |p: PathBuf| {
        let mut r = csv::Reader::from_path(p).unwrap();
        let wall = r
            .headers()
            .unwrap()
            .iter()
            .position(|h| h == "wall_time (s)")
            .expect("a wall-time column");
        r.records()
            .map(|row| {
                let mut row: Vec<String> = row.unwrap().iter().map(String::from).collect();
                row.remove(wall);
                row
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(
        strip(out.join("evaluations.csv")),
        strip(full.join("evaluations.csv"))
    );
}

/// Files committed together (a run's three) land whole, replace what was
/// there, and leave no temporary file; where one cannot be renamed into
/// place, the error names it, the files before it are in place and no
/// temporary file is left of any of them.
#[test]
fn files_committed_together_land_whole_or_leave_no_temporary_file() {
    use vamp::report::files::{commit_all, staged};
    let dir = tmp("commit-all");
    let (a, b) = (dir.join("a"), dir.join("b"));
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    std::fs::write(a.join("one.csv"), "old").unwrap();
    let files = vec![
        staged(a.join("one.csv"), "1\n").unwrap(),
        staged(a.join("two.json"), "{}\n").unwrap(),
        staged(b.join("three.toml"), "x = 3\n").unwrap(),
    ];
    commit_all(files).unwrap();
    assert_eq!(std::fs::read_to_string(a.join("one.csv")).unwrap(), "1\n");
    assert_eq!(std::fs::read_to_string(a.join("two.json")).unwrap(), "{}\n");
    assert_eq!(
        std::fs::read_to_string(b.join("three.toml")).unwrap(),
        "x = 3\n"
    );
    let temporary = |d: &Path| -> Vec<String> {
        std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp"))
            .collect()
    };
    assert!(temporary(&a).is_empty() && temporary(&b).is_empty());

    // a folder where the second file should go: its rename fails
    std::fs::create_dir_all(a.join("blocked.json").join("inside")).unwrap();
    let files = vec![
        staged(a.join("one.csv"), "2\n").unwrap(),
        staged(a.join("blocked.json"), "{}\n").unwrap(),
        staged(b.join("three.toml"), "x = 4\n").unwrap(),
    ];
    let err = format!("{:#}", commit_all(files).unwrap_err());
    assert!(err.contains("blocked.json"), "{err}");
    assert_eq!(std::fs::read_to_string(a.join("one.csv")).unwrap(), "2\n");
    assert_eq!(
        std::fs::read_to_string(b.join("three.toml")).unwrap(),
        "x = 3\n"
    );
    assert!(temporary(&a).is_empty(), "{:?}", temporary(&a));
    assert!(temporary(&b).is_empty(), "{:?}", temporary(&b));
    let _ = std::fs::remove_dir_all(&dir);
}
