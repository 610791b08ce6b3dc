//! Threshold tuning and calibration: the plateau of a staircase and the
//! inner tuning on synthetic functions with known answers, both commands
//! end to end on short runs (with resume and thread-count independence),
//! and bad study files.

use std::sync::Mutex;
use vamp::study::spec::Method;
use vamp::study::thresholds::{best, distance_to_optimal, plateau, tune, Point, Tuning};
use vamp::study::Problem;

mod common;
use common::{tmp, vamp};

fn pts(v: &[(f64, Option<f64>)]) -> Vec<Point> {
    v.iter()
        .map(|&(threshold, value)| Point { threshold, value })
        .collect()
}

#[test]
fn plateau_of_a_hand_made_staircase() {
    // shuffled on purpose: the plateau works in threshold order
    let p = pts(&[
        (0.5, Some(1.5)),
        (0.1, Some(1.0)),
        (0.3, Some(2.0)),
        (0.6, Some(2.0)),
        (0.2, Some(1.995)),
        (0.4, Some(1.99)),
    ]);
    let b = best(&p).unwrap();
    assert_eq!(b.threshold, 0.3, "ties go to the smallest threshold");
    let pl = plateau(&p, 0.01).unwrap();
    assert_eq!((pl.at, pl.value), (0.3, 2.0));
    assert!((pl.level - 1.98).abs() < 1e-12);
    assert_eq!((pl.lo, pl.hi), (0.2, 0.4));
    assert!((pl.width - 0.2).abs() < 1e-12);
    assert_eq!((pl.outer_lo, pl.outer_hi), (Some(0.1), Some(0.5)));
    assert_eq!(pl.samples, 3);
    assert!(!pl.open_below() && !pl.open_above());
    assert!(pl.contains(0.25) && !pl.contains(0.45));
    assert!((pl.distance(0.45) - 0.05).abs() < 1e-12);
    // 0.6 is as good as the optimum, on another plateau: 0.55 is 0.05 from it
    assert!((distance_to_optimal(&p, 0.01, 0.55).unwrap() - 0.05).abs() < 1e-12);
    assert_eq!(distance_to_optimal(&p, 0.01, 0.2), Some(0.0));
    // with no tolerance the plateau is the optimum alone
    let pl = plateau(&p, 0.0).unwrap();
    assert_eq!((pl.lo, pl.hi, pl.samples), (0.3, 0.3, 1));
}

#[test]
fn an_infeasible_sample_ends_the_plateau_and_open_ends_are_flagged() {
    let p = pts(&[
        (0.1, None),
        (0.2, Some(2.0)),
        (0.3, Some(2.0)),
        (0.4, Some(2.0)),
    ]);
    let pl = plateau(&p, 0.01).unwrap();
    assert_eq!((pl.lo, pl.hi), (0.2, 0.4));
    assert_eq!(pl.outer_lo, Some(0.1));
    assert!(pl.open_above() && !pl.open_below());
    assert!(plateau(&pts(&[(0.1, None), (0.2, None)]), 0.01).is_none());
    assert!(plateau(&[], 0.01).is_none());
}

/// A synthetic objective that logs its requests.
struct Synthetic<F: Fn(f64) -> Option<f64> + Sync> {
    f: F,
    log: Mutex<Vec<(usize, usize, f64)>>,
}

impl<F: Fn(f64) -> Option<f64> + Sync> Problem for Synthetic<F> {
    type Input = f64;
    type Output = Option<f64>;

    fn evaluate(&self, stream: usize, seq: usize, t: &f64) -> Option<f64> {
        self.log.lock().unwrap().push((stream, seq, *t));
        (self.f)(*t)
    }
}

fn settings(coarse: usize, budget: usize, method: Method, plateau: f64) -> Tuning {
    Tuning {
        min: 0.01,
        max: 0.5,
        coarse,
        budget,
        method,
        tolerance: 1e-4,
        plateau,
    }
}

#[test]
fn the_inner_tuning_finds_the_top_step_of_a_quantised_parabola() {
    // a staircase under a parabola peaking at 0.3: the top step (value 1.0)
    // is |t - 0.3| < sqrt(0.0045) = 0.0671
    let f = |t: f64| Some((10.0 * (1.0 - (t - 0.3) * (t - 0.3) / 0.09)).round() / 10.0);
    let half = 0.0045f64.sqrt();
    for method in [Method::Brent, Method::GoldenSection] {
        let obj = Synthetic {
            f,
            log: Mutex::new(Vec::new()),
        };
        let s = settings(25, 12, method, 0.0);
        let t = tune(&obj, &s, &[0.16], 1, 5);
        let pl = t.plateau.unwrap();
        assert_eq!(pl.value, 1.0, "{method:?}");
        assert!((pl.at - 0.3).abs() < half, "{method:?}: {pl:?}");
        assert!(
            pl.lo > 0.3 - half && pl.hi < 0.3 + half,
            "{method:?}: {pl:?}"
        );
        // the coarse grid is 0.0204 apart: the sampled plateau is nearly the whole step
        assert!(pl.width > 2.0 * half - 2.0 * 0.0205, "{method:?}: {pl:?}");
        let outer = (pl.outer_lo.unwrap(), pl.outer_hi.unwrap());
        assert!(
            outer.0 < 0.3 - half && outer.1 > 0.3 + half,
            "{method:?}: {pl:?}"
        );
        // the bracket holds the optimum; the budget is kept; the extra is sampled
        assert!(t.bracket.0 <= pl.at && pl.at <= t.bracket.1);
        let log = obj.log.into_inner().unwrap();
        assert!(
            log.len() <= 25 + 1 + 12,
            "{method:?}: {} requests",
            log.len()
        );
        assert_eq!(log.iter().filter(|r| r.0 == 5).count(), 26);
        assert!(log.iter().filter(|r| r.0 == 6).count() >= 1);
        assert_eq!(t.value_at(0.16), Some(f(0.16)));
    }
}

#[test]
fn the_inner_tuning_on_a_staircase_with_a_spike_and_an_infeasible_top() {
    // steps rising to a plateau, a narrow spike of the best value in
    // [0.20, 0.23), and the hard limit above 0.45
    let f = |t: f64| {
        if t > 0.45 {
            None
        } else if (0.20..0.23).contains(&t) {
            Some(1.0)
        } else if t < 0.1 {
            Some(0.5)
        } else if t < 0.2 {
            Some(0.8)
        } else if t < 0.3 {
            Some(0.7)
        } else {
            Some(0.9)
        }
    };
    let obj = Synthetic {
        f,
        log: Mutex::new(Vec::new()),
    };
    let t = tune(&obj, &settings(25, 8, Method::Brent, 0.01), &[], 3, 0);
    let pl = t.plateau.unwrap();
    assert_eq!(pl.value, 1.0);
    assert!((0.20..0.23).contains(&pl.at), "{pl:?}");
    assert!(pl.lo >= 0.20 && pl.hi < 0.23, "{pl:?}");
    // the infeasible thresholds are sampled, never chosen
    assert!(t.samples.iter().any(|p| p.value.is_none()));
    // the 0.9 plateau is a lower step: 0.35 is 0.12 from the nearest best sample at most
    let d = distance_to_optimal(&t.samples, 0.01, 0.35).unwrap();
    assert!(d > 0.35 - 0.23 && d <= 0.35 - 0.20, "{d}");
}

#[test]
fn no_feasible_threshold_is_reported_not_hidden() {
    let obj = Synthetic {
        f: |_| None,
        log: Mutex::new(Vec::new()),
    };
    let t = tune(&obj, &settings(5, 4, Method::Brent, 0.01), &[], 1, 0);
    assert!(t.plateau.is_none() && t.optimum().is_none());
    assert_eq!(t.samples.len(), 5);
    assert!(t.stopped.contains("no feasible"));
}

const TINY_THRESHOLDS: &str = r#"
[study]
name = "tiny-thresholds"
seed = 3

[base]
set = ["simulation.duration=2.0"]

[[mechanism]]
name = "inertia-free"
case = "inertia-free-control"
paper = 0.16

[[mechanism]]
name = "inertial"
case = "inertial-control"
paper = 0.12

[tuning]
min = 0.05
max = 0.45
coarse = 4
budget = 2

[robust]
amplitude_factors = [0.95, 1.05]

[sweep]
points = 5

[[assumption]]
key = "controller.step"
values = [0.0015, 0.003]
"#;

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn thresholds_end_to_end_with_resume_and_any_thread_count() {
    let dir = tmp("e2e");
    let study = dir.join("tiny.toml");
    std::fs::write(&study, TINY_THRESHOLDS).unwrap();
    let out1 = dir.join("one");
    let s = study.to_str().unwrap();
    let (code, stdout, err) = vamp(&[
        "thresholds",
        s,
        "--out",
        out1.to_str().unwrap(),
        "--threads",
        "1",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("paper's ordering"), "{stdout}");
    for f in [
        "thresholds.json",
        "sweep.csv",
        "assumptions.csv",
        "README.md",
        "journal.jsonl",
        "decay_vs_threshold.png",
        "decay_vs_threshold.svg",
        "threshold_vs_assumptions.png",
        "threshold_vs_assumptions.svg",
    ] {
        assert!(out1.join(f).exists(), "missing {f}");
    }
    let r = json(&out1.join("thresholds.json"));
    let mechs = r["mechanisms"].as_array().unwrap();
    assert_eq!(mechs.len(), 2);
    for m in mechs {
        assert_eq!(m["sweep"].as_array().unwrap().len(), 5);
        assert!(m["nominal_plateau"]["at"].is_number(), "{m}");
        assert!(m["robust_plateau"]["width"].is_number(), "{m}");
    }
    assert_eq!(r["assumptions"].as_array().unwrap().len(), 4);
    let readme = std::fs::read_to_string(out1.join("README.md")).unwrap();
    assert!(readme.contains("wall time") || readme.contains("Wall time"));
    // the same study on two threads gives the same numbers
    let out2 = dir.join("two");
    let (code, _, err) = vamp(&[
        "thresholds",
        s,
        "--out",
        out2.to_str().unwrap(),
        "--threads",
        "2",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let r2 = json(&out2.join("thresholds.json"));
    assert_eq!(r["mechanisms"], r2["mechanisms"]);
    assert_eq!(r["assumptions"], r2["assumptions"]);
    // without --resume an existing journal is refused; with it, nothing is simulated
    let (code, _, err) = vamp(&["thresholds", s, "--out", out1.to_str().unwrap(), "--quiet"]);
    assert_ne!(code, 0);
    assert!(err.contains("--resume"), "{err}");
    let (code, _, err) = vamp(&[
        "thresholds",
        s,
        "--out",
        out1.to_str().unwrap(),
        "--resume",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let r3 = json(&out1.join("thresholds.json"));
    assert_eq!(r3["simulations"], 0);
    assert_eq!(r["mechanisms"], r3["mechanisms"]);
}

const TINY_CALIBRATION: &str = r#"
[study]
name = "tiny-calibration"
seed = 5
budget = 4

[base]
set = ["simulation.duration=1.5"]

[[mechanism]]
name = "inertia-free"
case = "inertia-free-control"
paper = 0.16

[[mechanism]]
name = "inertial"
case = "inertial-control"
paper = 0.12

[[variable]]
key = "generator.k_phi"
min = 0.5
max = 2.0
log = true

[[variable]]
key = "controller.margin"
min = 0.0005
max = 0.002

[optimiser]
particles = 2

[tuning]
min = 0.05
max = 0.40
coarse = 3
budget = 1

[region]
points = 2
sweep = 3
"#;

#[test]
fn calibrate_end_to_end_and_resume() {
    let dir = tmp("cal");
    let study = dir.join("tiny.toml");
    std::fs::write(&study, TINY_CALIBRATION).unwrap();
    let out = dir.join("out");
    let s = study.to_str().unwrap();
    let (code, stdout, err) = vamp(&["calibrate", s, "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("best mismatch"), "{stdout}");
    for f in [
        "calibration.json",
        "evaluations.csv",
        "README.md",
        "journal.jsonl",
        "outer/journal.jsonl",
        "convergence.png",
        "slices.png",
        "best_set_decay_vs_threshold.png",
    ] {
        assert!(out.join(f).exists(), "missing {f}");
    }
    let r = json(&out.join("calibration.json"));
    assert_eq!(r["evaluations"].as_array().unwrap().len(), 4);
    let best = &r["best"];
    assert_eq!(best["claims"].as_array().unwrap().len(), 7);
    assert!(best["claims"][0]["evidence"].as_str().unwrap().len() > 10);
    assert_eq!(r["slices"].as_array().unwrap().len(), 2);
    let (code, _, err) = vamp(&[
        "calibrate",
        s,
        "--out",
        out.to_str().unwrap(),
        "--resume",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let r2 = json(&out.join("calibration.json"));
    assert_eq!(r["evaluations"], r2["evaluations"]);
    assert_eq!(r["best"], r2["best"]);
    // `region.points = 0` asks for no slices: the report goes without them
    let study = dir.join("no-slices.toml");
    std::fs::write(&study, TINY_CALIBRATION.replace("points = 2", "points = 0")).unwrap();
    let out = dir.join("no-slices");
    let (code, _, err) = vamp(&[
        "calibrate",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.join("README.md").exists() && !out.join("slices.png").exists());
    assert_eq!(
        json(&out.join("calibration.json"))["slices"],
        serde_json::json!([])
    );
}

#[test]
fn bad_study_files_name_the_key() {
    let dir = tmp("bad");
    let check = |cmd: &str, text: &str, needle: &str| {
        let p = dir.join("bad.toml");
        std::fs::write(&p, text).unwrap();
        let out = dir.join("out");
        let _ = std::fs::remove_dir_all(&out);
        let (code, _, err) = vamp(&[cmd, p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_ne!(code, 0, "{cmd} accepted {text}");
        assert!(err.contains(needle), "{cmd}: `{needle}` not in: {err}");
        assert!(!err.contains("panicked"), "{err}");
    };
    let good = TINY_THRESHOLDS;
    check(
        "thresholds",
        &good.replace("coarse = 4", "coarse = 4\nbogus = 1"),
        "tuning",
    );
    check(
        "thresholds",
        &good.replace("coarse = 4", "coarse = 2"),
        "tuning.coarse",
    );
    check(
        "thresholds",
        &good.replace("min = 0.05", "min = 0.6"),
        "tuning.min/max",
    );
    check(
        "thresholds",
        &good.replace(
            "case = \"inertial-control\"",
            "case = \"inertial-resistor\"",
        ),
        "mechanism[1].case",
    );
    check(
        "thresholds",
        &good.replace("key = \"controller.step\"", "key = \"controller.stepp\""),
        "assumption[0].key",
    );
    check(
        "thresholds",
        &good.replace("budget = 2", "budget = 2\nmethod = \"nelder-mead\""),
        "tuning.method",
    );
    check("thresholds", "[study]\nname = \"x\"\n", "mechanism");
    let cal = TINY_CALIBRATION;
    check(
        "calibrate",
        &cal.replace(
            "key = \"generator.k_phi\"",
            "key = \"controller.threshold\"",
        ),
        "controller.threshold",
    );
    check(
        "calibrate",
        &cal.replace("[region]", "[match]\ntolerance = -1\n\n[region]"),
        "match.tolerance",
    );
    check(
        "calibrate",
        &cal.replace("budget = 4", "budget = 4\nextra = true"),
        "study",
    );
}
