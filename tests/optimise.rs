//! Optimisation studies: the optimisers on analytic functions with known
//! optima, a study end to end, determinism across thread counts, resume
//! after a kill, and bad study files.

use std::path::{Path, PathBuf};
use std::process::Command;
use vamp::study::optimise::minimise;
use vamp::study::spec::{Method, Optimiser};
use vamp::study::Problem;

mod common;
use common::{tmp, vamp};

struct Quadratic {
    centre: Vec<f64>,
}

impl Problem for Quadratic {
    type Input = [f64];
    type Output = f64;

    fn evaluate(&self, _stream: usize, _seq: usize, u: &[f64]) -> f64 {
        u.iter()
            .zip(&self.centre)
            .map(|(a, c)| (a - c) * (a - c))
            .sum()
    }
}

/// Records every request so the best point can be read back.
struct Logged<F: Problem<Input = [f64], Output = f64>> {
    f: F,
    log: std::sync::Mutex<Vec<(f64, Vec<f64>)>>,
}

impl<F: Problem<Input = [f64], Output = f64>> Problem for Logged<F> {
    type Input = [f64];
    type Output = f64;

    fn evaluate(&self, s: usize, q: usize, u: &[f64]) -> f64 {
        let c = self.f.evaluate(s, q, u);
        self.log.lock().unwrap().push((c, u.to_vec()));
        c
    }
}

fn best_point(method: Method, centre: Vec<f64>, budget: usize) -> (Vec<f64>, usize) {
    let d = centre.len();
    let f = Logged {
        f: Quadratic { centre },
        log: Default::default(),
    };
    let op = Optimiser {
        method,
        particles: 12,
        starts: 3,
        tolerance: 1e-6,
        ..Optimiser::default()
    };
    minimise(&f, d, &op, budget, 5);
    let log = f.log.into_inner().unwrap();
    let n = log.len();
    let best = log.into_iter().min_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
    (best.1, n)
}

#[test]
fn a_polished_swarm_ends_nearer_the_optimum_within_the_same_budget() {
    let centre = vec![0.31, 0.77, 0.52];
    let run = |polish: f64| {
        let f = Logged {
            f: Quadratic {
                centre: centre.clone(),
            },
            log: Default::default(),
        };
        let op = Optimiser {
            particles: 12,
            tolerance: 1e-6,
            polish,
            ..Optimiser::default()
        };
        let stopped = minimise(&f, 3, &op, 240, 5);
        let log = f.log.into_inner().unwrap();
        let best = log.iter().map(|(c, _)| *c).fold(f64::INFINITY, f64::min);
        (best, log.len(), stopped)
    };
    let (plain, n_plain, _) = run(0.0);
    let (polished, n, stopped) = run(0.25);
    assert_eq!(n_plain, 240);
    assert!(n <= 240, "{n} evaluations");
    assert!(
        stopped.len() == 2 && stopped[1].starts_with("polish"),
        "{stopped:?}"
    );
    assert!(
        polished < 1e-2 * plain,
        "squared distance {polished:e} polished against {plain:e}"
    );
}

/// A request: its stream, its number, the point and its cost.
type Request = (usize, usize, Vec<f64>, f64);

/// Records every request with its stream and number.
struct Streamed {
    f: Quadratic,
    log: std::sync::Mutex<Vec<Request>>,
}

impl Problem for Streamed {
    type Input = [f64];
    type Output = f64;

    fn evaluate(&self, s: usize, q: usize, u: &[f64]) -> f64 {
        let c = self.f.evaluate(s, q, u);
        self.log.lock().unwrap().push((s, q, u.to_vec(), c));
        c
    }
}

#[test]
fn several_swarms_share_the_budget_and_the_first_is_the_single_swarm() {
    let run = |swarms: usize, budget: usize| {
        let f = Streamed {
            f: Quadratic {
                centre: vec![0.2, 0.9, 0.6],
            },
            log: Default::default(),
        };
        let op = Optimiser {
            particles: 6,
            polish: 0.25,
            swarms,
            tolerance: 1e-9,
            ..Optimiser::default()
        };
        let stopped = minimise(&f, 3, &op, budget, 11);
        let mut log = f.log.into_inner().unwrap();
        log.sort_by_key(|(s, q, _, _)| (*s, *q));
        (log, stopped)
    };
    let (one, _) = run(1, 60);
    let (three, stopped) = run(3, 180);
    assert_eq!(stopped.len(), 6, "{stopped:?}");
    assert!(stopped[0].starts_with("swarm 1: ") && stopped[5].starts_with("swarm 3: polish"));
    for i in 0..3 {
        let n = three.iter().filter(|r| r.0 / 2 == i).count();
        assert!((40..=60).contains(&n), "swarm {i}: {n} evaluations");
    }
    assert!(three.iter().all(|r| r.0 < 6));
    // the first swarm and its polish are the single swarm, point for point
    let first: Vec<_> = three.iter().filter(|r| r.0 < 2).cloned().collect();
    assert_eq!(first, one);
    // the others are seeded apart: their first generations differ
    let start = |s: usize| -> Vec<Vec<f64>> {
        three
            .iter()
            .filter(|r| r.0 == s && r.1 < 6)
            .map(|r| r.2.clone())
            .collect()
    };
    assert_ne!(start(0), start(2));
    assert_ne!(start(2), start(4));
}

#[test]
fn every_optimiser_finds_a_bounded_optimum() {
    // interior optimum
    for (m, tol) in [(Method::ParticleSwarm, 2e-2), (Method::NelderMead, 1e-3)] {
        let (x, n) = best_point(m, vec![0.3, 0.8], 400);
        assert!(n <= 400, "{m:?} used {n} evaluations");
        assert!(
            (x[0] - 0.3).abs() < tol && (x[1] - 0.8).abs() < tol,
            "{m:?}: {x:?}"
        );
    }
    // optimum outside the box: the answer is on the bound
    for (m, tol) in [(Method::ParticleSwarm, 2e-2), (Method::NelderMead, 1e-3)] {
        let (x, _) = best_point(m, vec![1.4, 0.5], 400);
        assert!(
            (x[0] - 1.0).abs() < tol && (x[1] - 0.5).abs() < tol,
            "{m:?}: {x:?}"
        );
        assert!(x.iter().all(|v| (0.0..=1.0).contains(v)));
    }
    for m in [Method::Brent, Method::GoldenSection] {
        let (x, n) = best_point(m, vec![0.37], 100);
        assert!(n <= 100);
        assert!((x[0] - 0.37).abs() < 1e-4, "{m:?}: {x:?}");
        let (x, _) = best_point(m, vec![-0.2], 100);
        assert!(x[0] < 1e-3, "{m:?} at the lower bound: {x:?}");
    }
}

const SMALL: &str = r#"
[study]
name = "small"
seed = 9
budget = 12

[base]
case = "inertial-control"
set = ["simulation.duration=3"]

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
robust = "quantile"
quantile = 0.25

[[constraint]]
score = "min_reach_margin"
min = 0.0005

[optimiser]
method = "particle-swarm"
particles = 4
"#;

fn write_study(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("study.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// The study `text`, written to `dir/NAME.toml` and loaded with its base.
fn load_study(
    dir: &Path,
    name: &str,
    text: &str,
) -> (vamp::study::spec::StudySpec, vamp::config::Model) {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    vamp::study::spec::load(&path).unwrap()
}

/// `vamp optimise STUDY --out OUT --quiet`, then `more`: exit code, stdout, stderr.
fn optimise(study: &Path, out: &Path, more: &[&str]) -> (i32, String, String) {
    let mut args = vec![
        "optimise",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(more);
    vamp(&args)
}

/// A JSON file, parsed.
fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// `--resume` of a finished study: it exits 0 and its journal gains no
/// line, so every evaluation was answered from it. Its stdout.
fn resume_simulating_nothing(study: &Path, out: &Path) -> String {
    let lines = || {
        std::fs::read_to_string(out.join("journal.jsonl"))
            .unwrap()
            .lines()
            .count()
    };
    let before = lines();
    let (code, stdout, err) = optimise(study, out, &["--resume"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(lines(), before, "the resume simulated something");
    stdout
}

/// The baseline of a `best.json` with this label.
fn baseline<'a>(best: &'a serde_json::Value, label: &str) -> &'a serde_json::Value {
    best["baselines"]
        .as_array()
        .unwrap()
        .iter()
        .find(|b| b["label"] == label)
        .unwrap_or_else(|| panic!("no baseline {label:?} in {best}"))
}

/// `vamp simulate --config CONFIG`, then `more`, into `out`: its summary.
fn rerun(config: &Path, out: &Path, more: &[&str]) -> serde_json::Value {
    let mut args = vec!["simulate", "--config", config.to_str().unwrap()];
    args.extend_from_slice(more);
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    let (code, _, err) = vamp(&args);
    assert_eq!(code, 0, "{err}");
    json(&out.join("summary.json"))
}

#[test]
fn a_small_study_runs_end_to_end_and_its_best_design_reruns() {
    let dir = tmp("e2e");
    let study = write_study(&dir, SMALL);
    let out = dir.join("out");
    let (code, stdout, err) = optimise(&study, &out, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("12 evaluations"), "{stdout}");
    for f in [
        "evaluations.csv",
        "best.json",
        "best.toml",
        "convergence.png",
        "convergence.svg",
        "best_vs_base.png",
        "journal.jsonl",
    ] {
        assert!(out.join(f).exists(), "missing {f}");
    }
    let csv = std::fs::read_to_string(out.join("evaluations.csv")).unwrap();
    assert_eq!(csv.lines().count(), 13);
    assert!(csv.lines().next().unwrap().contains("generator.resistance"));
    let best = json(&out.join("best.json"));
    let b = &best["best"];
    assert!(b["objective_robust"].is_f64() && b["objective_nominal"].is_f64());
    assert_eq!(b["objective"], b["objective_robust"]);
    assert_eq!(best["model"]["simulation"]["duration"], 3.0);
    // searched on the full beam: nothing to check again
    assert!(best["full_beam_check"].is_null(), "{best}");
    // the model file reruns the best design's nominal scores exactly
    let s = rerun(&out.join("best.toml"), &dir.join("rerun"), &[]);
    assert_eq!(s["decay_rate_energy"], b["scores"]["decay_rate_energy"]);
    assert_eq!(s["decay_rate_energy"], b["objective_nominal"]);
    // a second run into the same folder is refused without --resume
    let (code, _, err) = optimise(&study, &out, &[]);
    assert_eq!(code, 2);
    assert!(err.contains("--resume"), "{err}");
}

#[test]
fn a_design_found_on_the_reduced_beam_is_checked_on_the_full_one() {
    let dir = tmp("full-beam");
    let study = write_study(
        &dir,
        &SMALL.replace(
            r#"set = ["simulation.duration=3"]"#,
            r#"set = ["simulation.duration=3", 'solver.reduction="modal"']"#,
        ),
    );
    let out = dir.join("out");
    let (code, stdout, err) = optimise(&study, &out, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("Checked on the full beam"), "{stdout}");
    // the check is outside the search's budget and records
    assert!(stdout.contains("12 evaluations"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("evaluations.csv")).unwrap();
    assert_eq!(csv.lines().count(), 13);
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("`full_beam_check`"), "{readme}");
    let best = json(&out.join("best.json"));
    assert_eq!(best["model"]["solver"]["reduction"], "modal");
    let check = &best["full_beam_check"];
    assert_eq!(check["feasible"], true, "{check}");
    assert!(best["verdict"]
        .as_str()
        .unwrap()
        .contains("every constraint holds there too"));
    // the check's nominal run is the best design simulated on the full beam,
    // through the command line: the same decay rate to the last bit
    let s = rerun(
        &out.join("best.toml"),
        &dir.join("rerun"),
        &["--set", r#"solver.reduction="none""#],
    );
    assert_eq!(s["decay_rate_energy"], check["objective_nominal"]);
    // and not the reduced run again, though within the reduction's 1e-3
    let (full, reduced) = (
        check["objective"].as_f64().unwrap(),
        best["best"]["objective"].as_f64().unwrap(),
    );
    assert_ne!(full, reduced);
    assert!(
        ((full - reduced) / reduced).abs() < 1e-3,
        "{full} vs {reduced}"
    );
    // a resume answers the check from the journal: nothing new is simulated
    let stdout = resume_simulating_nothing(&study, &out);
    assert!(stdout.contains("Checked on the full beam"), "{stdout}");
    assert_eq!(json(&out.join("best.json"))["full_beam_check"], *check);
}

#[test]
fn a_robust_answer_is_scored_again_on_a_fresh_ensemble() {
    let dir = tmp("fresh");
    // an ensemble whose every member is the design itself: on any draw, the
    // robust score is the nominal one, for the best design and a baseline
    let flat = SMALL.replace(
        "quantile = 0.25",
        "quantile = 0.25\namplitude_factors = [1.0]\njitter = 0.0\nmembers = 2",
    );
    let study = write_study(&dir, &flat);
    let out = dir.join("flat");
    let (code, stdout, err) = optimise(&study, &out, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("12 evaluations"), "{stdout}");
    let best = json(&out.join("best.json"));
    let fresh = &best["fresh_ensemble"];
    assert_eq!(fresh["members"], 8, "{fresh}");
    assert_eq!(fresh["search_members"], 2, "{fresh}");
    assert_eq!(
        fresh["best"]["objective"],
        best["best"]["objective_nominal"]
    );
    let label = fresh["strongest_baseline"]["label"].as_str().unwrap();
    let strongest = baseline(&best, label);
    assert_eq!(
        fresh["strongest_baseline"]["objective"], strongest["evaluation"]["nominal"],
        "{strongest}"
    );
    assert!(std::fs::read_to_string(out.join("README.md"))
        .unwrap()
        .contains("`fresh_ensemble`"));
    // the controller switched off is a baseline with an override beyond its
    // point: at thresholds of 0.3 rad and more the inertial dyad's ramps
    // cost it (0.21 1/s against 0.25 with the controller off), so with the
    // threshold the only variable that baseline is the strongest, and its
    // fresh score is its nominal one
    let off = flat
        .replace("min = 0.05\nmax = 0.3", "min = 0.3\nmax = 1.0")
        .replace(r#"set = ["simulation.duration=3"]"#, "set = []")
        .replace("budget = 12", "budget = 4")
        .replace(
            "[[variable]]\nkey = \"generator.resistance\"\nmin = 1.0\nmax = 50.0\nlog = true\n",
            "",
        );
    assert!(!off.contains("generator.resistance"));
    let study = write_study(&dir, &off);
    let out = dir.join("off");
    let (code, _, err) = optimise(&study, &out, &[]);
    assert_eq!(code, 0, "{err}");
    let best = json(&out.join("best.json"));
    let strongest = &best["fresh_ensemble"]["strongest_baseline"];
    assert_eq!(
        strongest["label"], "base with the controller off",
        "{strongest}"
    );
    let off_run = baseline(&best, "base with the controller off");
    assert_eq!(strongest["objective"], off_run["evaluation"]["nominal"]);
    let resistor = dir.join("resistor");
    let (code, _, err) = vamp(&[
        "simulate",
        "--case",
        "inertial-resistor",
        "--out",
        resistor.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let plain = json(&resistor.join("summary.json"));
    assert_eq!(strongest["objective"], plain["decay_rate_energy"]);
    // with jitter, the fresh draws are not the search's: another score
    let study = write_study(&dir, SMALL);
    let out = dir.join("jittered");
    let (code, stdout, err) = optimise(&study, &out, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains(
            "On a fresh ensemble (12 members drawn from another seed, against the search's 3)"
        ),
        "{stdout}"
    );
    let best = json(&out.join("best.json"));
    let fresh = best["fresh_ensemble"].clone();
    assert_eq!(fresh["best"]["feasible"], true, "{fresh}");
    assert_ne!(fresh["best"]["objective"], best["best"]["objective"]);
    // a resume answers it from the journal: nothing new is simulated
    resume_simulating_nothing(&study, &out);
    assert_eq!(json(&out.join("best.json"))["fresh_ensemble"], fresh);
    // a nominal objective has no ensemble to draw again
    let nominal = SMALL.replace(
        "robust = \"quantile\"\nquantile = 0.25",
        "robust = \"none\"",
    );
    let study = write_study(&dir, &nominal);
    let out = dir.join("nominal");
    let (code, stdout, err) = optimise(&study, &out, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(!stdout.contains("fresh ensemble"), "{stdout}");
    assert!(json(&out.join("best.json"))["fresh_ensemble"].is_null());
}

#[test]
fn the_same_seed_gives_the_same_best_with_one_and_two_threads() {
    let dir = tmp("threads");
    let study = write_study(
        &dir,
        &SMALL.replace(
            "method = \"particle-swarm\"\nparticles = 4",
            "method = \"nelder-mead\"\nstarts = 2",
        ),
    );
    let swarms = dir.join("swarms");
    std::fs::create_dir_all(&swarms).unwrap();
    // two swarms, each with its polish, run in parallel
    let swarms = write_study(
        &swarms,
        &SMALL
            .replace("budget = 12", "budget = 40")
            .replace("particles = 4", "particles = 4\nswarms = 2\npolish = 0.5"),
    );
    for study in [&study, &swarms] {
        same_best_with_one_and_two_threads(study);
    }
    // the README gives each swarm's best, the answer the best of them
    let out = swarms.parent().unwrap().join("out1");
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    let line = readme
        .lines()
        .find(|l| l.starts_with("The best of each of the 2 swarms"))
        .unwrap_or_else(|| panic!("no swarms line in\n{readme}"));
    let list = line.split("draws): ").nth(1).unwrap();
    let list = list.split(". The search's answer").next().unwrap();
    let bests: Vec<f64> = list.split(", ").map(|x| x.parse().unwrap()).collect();
    let best = json(&out.join("best.json"))["best"]["objective"]
        .as_f64()
        .unwrap();
    assert_eq!(bests.len(), 2, "{line}");
    let top = bests.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (top - best).abs() <= 1e-3 * best.abs(),
        "{line}: best {best}"
    );
    // and the convergence figure draws each swarm against its own evaluations
    let svg = std::fs::read_to_string(out.join("convergence.svg")).unwrap();
    for text in [
        "swarm 1: best so far",
        "swarm 2: best so far",
        "evaluations of the swarm",
    ] {
        assert!(svg.contains(text), "convergence.svg lacks `{text}`");
    }
    assert!(!svg.contains("swarm 3"));
}

fn same_best_with_one_and_two_threads(study: &Path) {
    let dir = study.parent().unwrap();
    let mut bests = Vec::new();
    for t in ["1", "2"] {
        let out = dir.join(format!("out{t}"));
        let (code, _, err) = optimise(study, &out, &["--threads", t]);
        assert_eq!(code, 0, "{err}");
        // the command lines differ (--threads, --out), nothing else may
        bests.push(common::stable_json(&out.join("best.json"), &["command"]));
    }
    assert_eq!(bests[0], bests[1]);
}

#[test]
fn a_killed_study_resumes_without_losing_or_repeating_evaluations() {
    let dir = tmp("resume");
    let text = SMALL
        .replace("budget = 12", "budget = 48")
        .replace("set = [\"simulation.duration=3\"]", "set = []");
    let study = write_study(&dir, &text);
    // the reference: uninterrupted
    let full = dir.join("full");
    let (code, _, err) = optimise(&study, &full, &["--threads", "2"]);
    assert_eq!(code, 0, "{err}");
    // killed once the journal holds a few evaluations
    let out = dir.join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_vamp"))
        .args([
            "optimise",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--threads",
            "2",
        ])
        .spawn()
        .unwrap();
    let journal = out.join("journal.jsonl");
    let t0 = std::time::Instant::now();
    loop {
        let n = std::fs::read_to_string(&journal)
            .map(|s| s.lines().count())
            .unwrap_or(0);
        if n >= 6 || t0.elapsed().as_secs() > 60 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = std::fs::read_to_string(&journal).unwrap();
    let finished = done
        .lines()
        .filter(|l| serde_json::from_str::<serde_json::Value>(l).is_ok())
        .count();
    assert!(
        (6..48).contains(&finished),
        "killed after {finished} evaluations"
    );
    // a torn last line, as a kill mid-write leaves it
    std::fs::write(&journal, format!("{done}{{\"key\": \"torn")).unwrap();
    let (code, _, err) = optimise(&study, &out, &["--resume"]);
    assert_eq!(code, 0, "{err}");
    let run = json(&out.join("run.json"));
    let reference = json(&full.join("run.json"));
    assert_eq!(run["evaluations"], 48);
    // nothing finished before the kill is simulated again, nothing is lost
    let before: u64 = done
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .map(|v| v["simulations"].as_u64().unwrap())
        .sum();
    assert_eq!(
        run["simulations_run"].as_u64().unwrap() + before,
        reference["simulations_run"].as_u64().unwrap()
    );
    let keys = |p: PathBuf| -> Vec<String> {
        let mut k: Vec<String> = std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
            .map(|v| v["key"].as_str().unwrap().to_string())
            .collect();
        k.sort();
        k
    };
    let resumed_keys = keys(journal.clone());
    let mut unique = resumed_keys.clone();
    unique.dedup();
    assert_eq!(
        unique.len(),
        resumed_keys.len(),
        "a design was simulated twice"
    );
    assert_eq!(resumed_keys, keys(full.join("journal.jsonl")));
    assert_eq!(
        common::stable_json(&out.join("best.json"), &["command"]),
        common::stable_json(&full.join("best.json"), &["command"])
    );
}

#[test]
fn bad_study_files_get_clear_errors() {
    let dir = tmp("bad");
    let cases: &[(&str, &str, &[&str])] = &[
        ("[study]\nname = \"x\"\n", "", &["variable"]),
        (
            "budget = 12",
            "budgt = 12",
            &["study.budgt", "unknown field"],
        ),
        (
            "min = 1.0\nmax = 50.0",
            "min = 50.0\nmax = 1.0",
            &["generator.resistance", "min < max"],
        ),
        (
            "[objective]",
            "[objective]\nscore = \"speed\"",
            &["objective.score", "speed", "decay_rate_energy"],
        ),
        (
            "particles = 4",
            "particles = 4\nmethod = \"brent\"",
            &["optimiser.method", "one variable"],
        ),
        (
            "particles = 4",
            "particles = 4\npolish = 0.95",
            &["optimiser.polish", "0.95", "[0, 0.9)"],
        ),
        (
            "particles = 4",
            "particles = 4\nswarms = 0",
            &["optimiser.swarms", "0", "at least 1"],
        ),
        (
            "particles = 4",
            "particles = 4\nswarms = 4",
            &["optimiser.swarms", "4", "study.budget (12)", "at least 16"],
        ),
        (
            "key = \"generator.resistance\"",
            "key = \"generator.resistanse\"",
            &["generator.resistanse"],
        ),
        ("case = \"inertial-control\"", "case = \"nope\"", &["nope"]),
        (
            "min = 0.0005",
            "min = 0.0005\nover = \"all\"",
            &["over", "all", "nominal", "ensemble"],
        ),
        (
            "robust = \"quantile\"\nquantile = 0.25\n\n[[constraint]]\nscore = \"min_reach_margin\"\nmin = 0.0005",
            "robust = \"none\"\n\n[[constraint]]\nscore = \"min_reach_margin\"\nmin = 0.0005\nover = \"ensemble\"",
            &["constraint[0].over", "ensemble", "robust objective"],
        ),
        (
            "robust = \"quantile\"\nquantile = 0.25",
            "robust = \"none\"\nworst_corner = true",
            &["objective.worst_corner", "robust objective"],
        ),
        // values that were accepted and then gave nonsense or ran out of memory
        (
            "min = 0.0005",
            "max = nan",
            &["constraint[0].max", "NaN", "finite"],
        ),
        (
            "min = 0.0005",
            "min = 0.5\nmax = 0.3",
            &["constraint[0].min/max", "min must not exceed max"],
        ),
        (
            "particles = 4",
            "particles = 4\n\n[evaluation]\npenalty = -100",
            &["evaluation.penalty", "-100", ">= 0"],
        ),
        (
            "quantile = 0.25",
            "quantile = 0.25\namplitude_factors = [1.0, inf]",
            &["objective.amplitude_factors", "finite"],
        ),
        (
            "quantile = 0.25",
            "quantile = 0.25\nmembers = 1000000000",
            &["objective.members", "1000000000", "at most 1000000"],
        ),
        (
            "min = 1.0\nmax = 50.0",
            "min = -1e308\nmax = 1e308",
            &["generator.resistance", "max - min finite"],
        ),
        (
            "method = \"particle-swarm\"\nparticles = 4",
            "method = \"nelder-mead\"\nstarts = 13",
            &["optimiser.starts", "13", "study.budget (12)"],
        ),
        (
            "key = \"generator.resistance\"\nmin = 1.0\nmax = 50.0\nlog = true",
            "key = \"mechanism.attach_node\"\nmin = 3.0\nmax = 9.0",
            &["mechanism.attach_node", "integer key", "integer = true"],
        ),
    ];
    for (from, to, words) in cases {
        let text = if to.is_empty() {
            from.to_string()
        } else {
            SMALL.replacen(from, to, 1)
        };
        let text = if text == *from {
            text
        } else {
            text.replace(
                "method = \"particle-swarm\"\n",
                if to.contains("brent") {
                    ""
                } else {
                    "method = \"particle-swarm\"\n"
                },
            )
        };
        let study = write_study(&dir, &text);
        let (code, _, err) = vamp(&[
            "optimise",
            study.to_str().unwrap(),
            "--out",
            dir.join("o").to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(code, 2, "{to}: {err}");
        assert!(!err.contains("panicked"));
        for w in *words {
            assert!(err.contains(w), "{to}: `{}` lacks `{w}`", err.trim());
        }
    }
}

/// The study of `a_constraint_over_the_ensemble_holds_on_every_member`: the
/// inertial dyad on its resistor, members at the nominal amplitude and 10 %
/// above it, a current bound between the two runs' peaks.
fn rating_study(max_a: f64, over: &str) -> String {
    format!(
        r#"
[study]
name = "rating"
budget = 1

[base]
case = "inertial-resistor"
set = ["simulation.duration=1.5"]

[[variable]]
key = "generator.resistance"
min = 5.0
max = 20.0

[objective]
robust = "mean"
amplitude_factors = [1.0, 1.1]
jitter = 0.0

[[constraint]]
score = "peak_current_a"
max = {max_a}
over = "{over}"
"#
    )
}

#[test]
fn a_constraint_over_the_ensemble_holds_on_every_member() {
    use vamp::study::space::Point;
    use vamp::study::Evaluator;
    let dir = tmp("over");
    // the two runs' peak currents, simulated directly
    let case = vamp::cases::case("inertial-resistor").unwrap();
    let peak = |factor: f64| {
        let w = case.initial.w_attach * factor;
        let m = case
            .with_overrides(&[
                "simulation.duration=1.5".to_string(),
                format!("initial.w_attach={w:?}"),
            ])
            .unwrap();
        vamp::sim::simulate(&m).unwrap().summary.peak_current_a
    };
    let (nominal, larger) = (peak(1.0), peak(1.1));
    assert!(larger > 1.05 * nominal, "{nominal} A, {larger} A");
    let max_a = 0.5 * (nominal + larger);
    let judge = |over: &str| {
        let (spec, base) = load_study(&dir, over, &rating_study(max_a, over));
        let r = base.external_resistance().unwrap();
        let e =
            Evaluator::new(&spec, base.clone(), None).evaluate_point(0, 0, &Point::numbers(&[r]));
        e
    };
    let on_nominal = judge("nominal");
    assert!(on_nominal.feasible, "{:?}", on_nominal.reason);
    let on_all = judge("ensemble");
    assert!(!on_all.feasible);
    let why = on_all.reason.unwrap_or_default();
    assert!(
        why.contains("member 2 (amplitude factor 1.1) breaks its constraint: peak_current_a"),
        "{why}"
    );
    assert!(on_all.objective.is_none() && on_all.cost > 0.0);
}

/// The study of `the_worst_corner_guards_the_start_the_draws_miss`: the arm
/// length alone, jittered by up to 5 %, two drawn members at the nominal
/// amplitude.
fn corner_study(seed: u64, corner: bool) -> String {
    format!(
        r#"
[study]
name = "corner"
seed = {seed}
budget = 1

[base]
case = "inertial-resistor"
set = ["simulation.duration=0.5"]

[[variable]]
key = "mechanism.l2"
min = 0.2
max = 0.3

[objective]
robust = "mean"
amplitude_factors = [1.0]
members = 2
jitter = 0.05
worst_corner = {corner}
"#
    )
}

#[test]
fn the_worst_corner_guards_the_start_the_draws_miss() {
    use vamp::study::space::Point;
    use vamp::study::Evaluator;
    let dir = tmp("corner");
    let load = |seed: u64, corner: bool| {
        load_study(
            &dir,
            &format!("{seed}-{corner}"),
            &corner_study(seed, corner),
        )
    };
    // a seed whose two draws shorten the arm by less than 2 %
    let seed = (1..200)
        .find(|&s| {
            let (spec, base) = load(s, false);
            let ev = Evaluator::new(&spec, base, None);
            ev.members.iter().all(|m| m.jitter[0] > -0.02)
        })
        .expect("a seed with mild draws");
    let (spec, base) = load(seed, false);
    // the arm length whose 5 % shorter corner starts half-way into the hard limit
    let tol = base.simulation.limit_tolerance;
    let outer = base.mechanism.l2 - vamp::sim::initial_reach_margin(&base);
    let l2 = (outer + 0.5 * tol) / 0.95;
    let design = Point::numbers(&[l2]);
    let plain = Evaluator::new(&spec, base.clone(), None).evaluate_point(0, 0, &design);
    assert!(plain.feasible, "{:?}", plain.reason);
    assert_eq!(plain.simulations, 3);
    let (spec, base) = load(seed, true);
    let guarded = Evaluator::new(&spec, base, None).evaluate_point(0, 0, &design);
    assert!(!guarded.feasible);
    assert_eq!(guarded.simulations, 4);
    let why = guarded.reason.unwrap_or_default();
    assert!(
        why.contains("the worst corner (amplitude factor 1,") && why.contains("cannot start"),
        "{why}"
    );
    // the corner guards feasibility only: where it passes, the robust mean is
    // the drawn members' alone
    let safe = Point::numbers(&[0.235]);
    let a =
        Evaluator::new(&load(seed, false).0, load(seed, false).1, None).evaluate_point(0, 0, &safe);
    let (spec, base) = load(seed, true);
    let b = Evaluator::new(&spec, base, None).evaluate_point(0, 0, &safe);
    assert!(a.feasible && b.feasible, "{:?} {:?}", a.reason, b.reason);
    assert_eq!(a.robust, b.robust);
}

/// A study of the arm length and the resistance, jittered by `jitter`
/// unless a variable gives its own: `arm` is the arm's `[[variable]]` extra
/// lines.
fn own_jitter_study(arm: &str, robust: &str) -> String {
    format!(
        r#"
[study]
name = "own-jitter"
seed = 5
budget = 1

[base]
case = "inertial-resistor"
set = ["simulation.duration=0.5"]

[[variable]]
key = "mechanism.l2"
min = 0.2
max = 0.3
{arm}

[[variable]]
key = "generator.resistance"
min = 1.0
max = 100.0

[objective]
robust = "{robust}"
amplitude_factors = [1.0]
members = 8
jitter = 0.05
worst_corner = {corner}
"#,
        corner = robust != "none"
    )
}

#[test]
fn a_variable_s_own_jitter_replaces_the_objective_s() {
    use vamp::study::space::Point;
    use vamp::study::Evaluator;
    let dir = tmp("own-jitter");
    let (spec, base) = load_study(&dir, "own", &own_jitter_study("jitter = 0.001", "mean"));
    let ev = Evaluator::new(&spec, base.clone(), None);
    // the arm's draws stay inside its own +-0.1 %, the resistance's use the
    // objective's +-5 %
    assert!(ev.members.iter().all(|m| m.jitter[0].abs() <= 0.001));
    assert!(ev.members.iter().any(|m| m.jitter[0].abs() > 0.0005));
    assert!(ev.members.iter().any(|m| m.jitter[1].abs() > 0.001));
    // an arm whose 5 % shorter corner starts half-way into the hard limit:
    // the worst corner moves it by its own 0.1 %, and it starts
    let tol = base.simulation.limit_tolerance;
    let outer = base.mechanism.l2 - vamp::sim::initial_reach_margin(&base);
    let design = Point::numbers(&[(outer + 0.5 * tol) / 0.95, 10.0]);
    let own = ev.evaluate_point(0, 0, &design);
    assert!(own.feasible, "{:?}", own.reason);
    let (spec, base) = load_study(&dir, "shared", &own_jitter_study("", "mean"));
    let shared = Evaluator::new(&spec, base, None).evaluate_point(0, 0, &design);
    assert!(!shared.feasible);
    assert!(
        shared.reason.unwrap_or_default().contains("cannot start"),
        "the objective's 5 % corner cannot start"
    );
    // where the jitter cannot apply, the error names the key and says why
    for (arm, robust, words) in [
        ("jitter = 0.5", "mean", "must be in [0, 0.5)"),
        ("jitter = 0.001", "none", "there is none"),
        (
            "integer = true\njitter = 0.001",
            "mean",
            "only real numbers",
        ),
    ] {
        let path = dir.join("bad.toml");
        std::fs::write(&path, own_jitter_study(arm, robust)).unwrap();
        let err = format!("{:#}", vamp::study::spec::load(&path).unwrap_err());
        assert!(
            err.contains("variable[0] (mechanism.l2).jitter") && err.contains(words),
            "{err}"
        );
    }
}

/// A study of two jittered variables whose base arm length is `l2`.
fn footing_study(l2: f64, jitter: f64, corner: bool, r_min: f64) -> String {
    format!(
        r#"
[study]
name = "footing"
seed = 3
budget = 1

[base]
case = "inertial-resistor"
set = ["simulation.duration=0.5", "mechanism.l2={l2}"]

[[variable]]
key = "mechanism.l2"
min = 0.2
max = 0.3

[[variable]]
key = "generator.resistance"
min = {r_min}
max = 100.0

[objective]
robust = "mean"
amplitude_factors = [1.0]
members = 2
jitter = {jitter}
worst_corner = {corner}
"#
    )
}

#[test]
fn a_baseline_is_judged_on_the_same_ensemble_as_the_design_it_is() {
    use vamp::study::space::{Level, Point};
    use vamp::study::Evaluator;
    let dir = tmp("footing");
    let load = |l2: f64, jitter: f64, corner: bool, r_min: f64| {
        let name = format!("{l2}-{jitter}-{corner}-{r_min}");
        load_study(&dir, &name, &footing_study(l2, jitter, corner, r_min))
    };
    // the base itself (every variable left at the base, as a baseline has
    // it) and the same design with its numbers set
    let at_base = Point {
        values: vec![0.0; 2],
        levels: vec![Level::Inactive; 2],
    };
    let judge = |l2: f64, jitter: f64, corner: bool, r_min: f64, p: &Point| {
        let (spec, base) = load(l2, jitter, corner, r_min);
        let e = Evaluator::new(&spec, base, None).evaluate_point(0, 0, p);
        e
    };
    let set = Point::numbers(&[0.23, 10.0]);
    let a = judge(0.23, 0.05, false, 1.0, &at_base);
    let b = judge(0.23, 0.05, false, 1.0, &set);
    assert!(a.feasible && b.feasible, "{:?} {:?}", a.reason, b.reason);
    assert_eq!(a.robust, b.robust);
    // and the jitter does act on the base's numbers
    let still = judge(0.23, 0.0, false, 1.0, &at_base);
    assert!(still.feasible);
    assert_ne!(a.robust, still.robust);
    // a base value outside a variable's bounds (10 ohm below [20, 100]) is
    // jittered too, freely, as no bound describes it: neither left at the
    // base nor clamped to 20 ohm, it gives the runs of the base inside them
    let outside = judge(0.23, 0.05, false, 20.0, &at_base);
    assert!(outside.feasible, "{:?}", outside.reason);
    assert_eq!(outside.robust, a.robust);
    // the worst corner takes the base's arm to its short end as well: an arm
    // whose 5 % shorter corner cannot start fails as a baseline as it does
    // as a design
    let (_, base) = load(0.23, 0.05, false, 1.0);
    let tol = base.simulation.limit_tolerance;
    let outer = base.mechanism.l2 - vamp::sim::initial_reach_margin(&base);
    let l2 = (outer + 0.5 * tol) / 0.95;
    let guarded_base = judge(l2, 0.05, true, 1.0, &at_base);
    let guarded_set = judge(l2, 0.05, true, 1.0, &Point::numbers(&[l2, 10.0]));
    assert!(!guarded_base.feasible && !guarded_set.feasible);
    assert_eq!(guarded_base.reason, guarded_set.reason);
}

#[test]
fn a_refined_answer_is_not_beaten_by_one_variable_tuned_alone() {
    let dir = tmp("refine");
    // one generation of four particles: a search that stops short
    let plain = write_study(&dir, &SMALL.replace("budget = 12", "budget = 4"));
    let refined_dir = dir.join("refined");
    std::fs::create_dir_all(&refined_dir).unwrap();
    let refined = write_study(
        &refined_dir,
        &SMALL
            .replace("budget = 12", "budget = 4")
            .replace("particles = 4", "particles = 4\nrefine = true"),
    );
    let (a_out, b_out) = (dir.join("plain"), refined_dir.join("out1"));
    let (code, _, err) = optimise(&plain, &a_out, &[]);
    assert_eq!(code, 0, "{err}");
    same_best_with_one_and_two_threads(&refined);
    let objective = |out: &Path| {
        json(&out.join("best.json"))["best"]["objective"]
            .as_f64()
            .unwrap()
    };
    let (a, b) = (objective(&a_out), objective(&b_out));
    // the refinement starts from the search's answer, keeps a move only
    // where it gains, and here gains (the threshold at its lower bound)
    assert!(b > a, "refined {b}, the search's {a}");
    let csv = std::fs::read_to_string(b_out.join("evaluations.csv")).unwrap();
    let refine_stream = vamp::study::optimise::refine::REFINE_STREAM;
    let moves = csv
        .lines()
        .skip(1)
        .filter(|l| l.split(',').next().unwrap().parse::<usize>().unwrap() >= refine_stream)
        .count();
    assert!(moves >= 13, "{moves} refinement evaluations");
    // a resume answers the refinement from the journal too
    let _ = resume_simulating_nothing(&refined, &b_out);
    // the refined design as the base of a copy: no variable tuned alone
    // from it (the copy's baselines) beats it, and the base scores it
    // as the refined study did
    let best = json(&b_out.join("best.json"));
    let sets: Vec<String> = best["best"]["variables"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| format!("\"{k}={v}\""))
        .collect();
    let check_dir = dir.join("check");
    std::fs::create_dir_all(&check_dir).unwrap();
    let check = write_study(
        &check_dir,
        &SMALL.replace(
            "set = [\"simulation.duration=3\"]",
            &format!("set = [\"simulation.duration=3\", {}]", sets.join(", ")),
        ),
    );
    let out = check_dir.join("out");
    let (code, _, err) = optimise(&check, &out, &[]);
    assert_eq!(code, 0, "{err}");
    for baseline in json(&out.join("best.json"))["baselines"]
        .as_array()
        .unwrap()
    {
        let e = &baseline["evaluation"];
        let Some(v) = e["objective"].as_f64() else {
            continue;
        };
        if baseline["kind"] == "base" {
            assert!(
                (v - b).abs() <= 1e-12 * b.abs(),
                "the base scores {v}, the refined study {b}"
            );
        }
        if baseline["kind"] != "alone" {
            continue; // the controller off is no move of a variable
        }
        assert!(
            v <= b * (1.0 + 1e-12),
            "{} ({v}) beats the refined answer ({b})",
            baseline["label"]
        );
    }
}
