//! Sensitivity methods: Sobol and Morris on the Ishigami function, whose
//! indices are known exactly; local elasticities, jumps and failures on
//! analytic functions; and `vamp sensitivity` end to end on a tiny study
//! with each method, its resume and its thread-count independence.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use vamp::study::sensitivity::local::{self, Outcome, Stencil};
use vamp::study::sensitivity::{morris, oat, sobol, Scalar};
use vamp::study::sensitivity::{LocalSettings, MorrisSettings, OatSettings, SobolSettings};
use vamp::study::spec::Variable;

mod common;
use common::{tmp, vamp};

const A: f64 = 7.0;
const B: f64 = 0.1;

/// The Ishigami function of unit coordinates (each x in [-pi, pi]).
fn ishigami(u: &[f64]) -> f64 {
    let x: Vec<f64> = u.iter().map(|u| -PI + 2.0 * PI * u).collect();
    x[0].sin() + A * x[1].sin().powi(2) + B * x[2].powi(4) * x[0].sin()
}

/// Exact Sobol indices of the Ishigami function.
fn ishigami_indices() -> ([f64; 3], [f64; 3]) {
    let v1 = 0.5 * (1.0 + B * PI.powi(4) / 5.0).powi(2);
    let v2 = A * A / 8.0;
    let v13 = B * B * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
    let v = v1 + v2 + v13;
    ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
}

#[test]
fn ishigami_reference_values_are_the_published_ones() {
    let (s1, st) = ishigami_indices();
    for (x, want) in s1
        .iter()
        .chain(&st)
        .zip([0.3139, 0.4424, 0.0, 0.5576, 0.4424, 0.2437])
    {
        assert!((x - want).abs() < 1e-4, "{x} against {want}");
    }
}

#[test]
fn sobol_indices_of_ishigami_lie_in_their_bootstrap_intervals() {
    let (s1x, stx) = ishigami_indices();
    let s = SobolSettings {
        samples: 4096,
        bootstrap: 1000,
        confidence: 0.95,
    };
    let start = std::time::Instant::now();
    let r = sobol::run(&Scalar(|u: &[f64]| Some(ishigami(u))), 3, &s, 11);
    assert_eq!(r.evaluations, 4096 * 5);
    let o = &r.outputs[0];
    assert_eq!((o.rows_used, o.rows_dropped), (4096, 0));
    let idx = o.indices.as_ref().expect("indices");
    for i in 0..3 {
        let x = &idx[i];
        eprintln!(
            "x{}: S1 {:.4} [{:.4}, {:.4}] (exact {:.4}), ST {:.4} [{:.4}, {:.4}] (exact {:.4})",
            i + 1,
            x.s1,
            x.s1_ci[0],
            x.s1_ci[1],
            s1x[i],
            x.st,
            x.st_ci[0],
            x.st_ci[1],
            stx[i]
        );
        assert!(
            x.s1_ci[0] <= s1x[i] && s1x[i] <= x.s1_ci[1],
            "S1 of x{}: {x:?}",
            i + 1
        );
        assert!(
            x.st_ci[0] <= stx[i] && stx[i] <= x.st_ci[1],
            "ST of x{}: {x:?}",
            i + 1
        );
        // a modest sample: intervals a few hundredths wide
        assert!(
            x.s1_ci[1] - x.s1_ci[0] < 0.12 && x.st_ci[1] - x.st_ci[0] < 0.12,
            "{x:?}"
        );
    }
    eprintln!("sobol on ishigami: {:.2} s", start.elapsed().as_secs_f64());
    // the same seed, the same indices
    let again = sobol::run(&Scalar(|u: &[f64]| Some(ishigami(u))), 3, &s, 11);
    assert_eq!(again, r);
}

#[test]
fn sobol_drops_incomplete_rows_and_says_so() {
    // fail on a corner of the box: rows touching it are dropped and counted
    let f = |u: &[f64]| (u[0] < 0.9).then(|| ishigami(u));
    let s = SobolSettings {
        samples: 512,
        bootstrap: 100,
        confidence: 0.9,
    };
    let r = sobol::run(&Scalar(f), 3, &s, 3);
    let o = &r.outputs[0];
    assert!(
        o.rows_dropped > 0 && o.rows_used + o.rows_dropped == 512,
        "{o:?}"
    );
    assert!(o
        .indices
        .as_ref()
        .unwrap()
        .iter()
        .all(|x| x.s1.is_finite() && x.st.is_finite()));
    // a constant score has no indices and a reason, never a NaN
    let r = sobol::run(&Scalar(|_: &[f64]| Some(2.5)), 3, &s, 3);
    assert!(r.outputs[0].indices.is_none() && r.outputs[0].note.is_some());
    // nothing evaluates: no indices, a reason
    let r = sobol::run(&Scalar(|_: &[f64]| None), 2, &s, 3);
    assert_eq!(r.outputs[0].rows_used, 0);
    assert!(r.outputs[0].indices.is_none() && r.outputs[0].note.is_some());
}

/// Exact Morris measures of Ishigami for the level grid: every coordinate
/// is uniform over the grid and each step joins a lower-half level to the
/// level `delta` above it.
fn ishigami_morris_exact(levels: usize) -> Vec<(f64, f64, f64)> {
    let p = levels;
    let grid: Vec<f64> = (0..p).map(|k| k as f64 / (p - 1) as f64).collect();
    let delta = p as f64 / (2.0 * (p as f64 - 1.0));
    (0..3)
        .map(|i| {
            let mut e = Vec::new();
            for lo in 0..p / 2 {
                for &y in &grid {
                    for &z in &grid {
                        let mut u = [0.0; 3];
                        let others: Vec<usize> = (0..3).filter(|&j| j != i).collect();
                        u[others[0]] = y;
                        u[others[1]] = z;
                        u[i] = grid[lo];
                        let f0 = ishigami(&u);
                        u[i] = grid[lo] + delta;
                        e.push((ishigami(&u) - f0) / delta);
                    }
                }
            }
            let n = e.len() as f64;
            let mu = e.iter().sum::<f64>() / n;
            let mu_star = e.iter().map(|x| x.abs()).sum::<f64>() / n;
            let sigma = (e.iter().map(|x| (x - mu) * (x - mu)).sum::<f64>() / n).sqrt();
            (mu, mu_star, sigma)
        })
        .collect()
}

#[test]
fn morris_measures_of_ishigami_match_their_exact_values() {
    let s = MorrisSettings {
        trajectories: 400,
        levels: 4,
        bootstrap: 1000,
        confidence: 0.95,
    };
    let exact = ishigami_morris_exact(4);
    let r = morris::run(&Scalar(|u: &[f64]| Some(ishigami(u))), 3, &s, 5);
    assert!((r.delta - 2.0 / 3.0).abs() < 1e-15);
    // every point on the grid, every step of size delta in one variable
    for t in &r.trajectories {
        assert_eq!(t.points.len(), 4);
        for w in t.points.windows(2) {
            let moved: Vec<usize> = (0..3).filter(|&j| w[0][j] != w[1][j]).collect();
            assert_eq!(moved.len(), 1);
            assert!(((w[1][moved[0]] - w[0][moved[0]]).abs() - r.delta).abs() < 1e-12);
        }
        for p in &t.points {
            assert!(p
                .iter()
                .all(|&u| (u * 3.0 - (u * 3.0).round()).abs() < 1e-12 && (0.0..=1.0).contains(&u)));
        }
    }
    for (i, &(mu, mu_star, sigma)) in exact.iter().enumerate() {
        let m = &r.indices[i][0];
        eprintln!(
            "x{}: mu* {:.3} {:?} (exact {mu_star:.3}), sigma {:.3} {:?} (exact {sigma:.3}), mu {:.3} (exact {mu:.3})",
            i + 1,
            m.mu_star.unwrap(),
            m.mu_star_ci.unwrap(),
            m.sigma.unwrap(),
            m.sigma_ci.unwrap(),
            m.mu.unwrap()
        );
        assert_eq!((m.effects, m.failed), (400, 0));
        let ci = m.mu_star_ci.unwrap();
        assert!(
            ci[0] <= mu_star && mu_star <= ci[1],
            "mu* of x{}: {m:?}",
            i + 1
        );
        let ci = m.sigma_ci.unwrap();
        assert!(
            ci[0] <= sigma && sigma <= ci[1],
            "sigma of x{}: {m:?}",
            i + 1
        );
    }
    // x2 has no interactions: its effects do not depend on x1 and x3, while
    // x3 acts only through its interaction with x1 (mu = 0, sigma large)
    assert!(
        exact[2].0.abs() < 1e-12
            && r.indices[2][0].sigma.unwrap() > r.indices[2][0].mu_star.unwrap()
    );
    // a failed end drops the effect and counts it
    let f = |u: &[f64]| (u[1] < 0.5).then(|| ishigami(u));
    let r = morris::run(
        &Scalar(f),
        3,
        &MorrisSettings {
            trajectories: 50,
            ..s
        },
        5,
    );
    for i in 0..3 {
        let m = &r.indices[i][0];
        assert!(
            m.failed > 0 && m.effects + m.failed == 50,
            "x{}: {m:?}",
            i + 1
        );
    }
}

fn var(key: &str, min: f64, max: f64, log: bool) -> Variable {
    Variable::numeric(key, min, max, log)
}

#[test]
fn local_elasticities_of_an_analytic_function() {
    // f = x1^2 sqrt(x2) (2 + sin x3): elasticities 2, 1/2 and x3 cos x3 / (2 + sin x3)
    let vars = vec![
        var("x1", 1.0, 3.0, false),
        var("x2", 0.1, 10.0, true),
        var("x3", 0.0, 2.0, false),
    ];
    let f = |u: &[f64]| {
        let x: Vec<f64> = vars.iter().zip(u).map(|(v, u)| v.value(*u)).collect();
        Some(x[0] * x[0] * x[1].sqrt() * (2.0 + x[2].sin()))
    };
    let s = LocalSettings::default();
    let check = |base_x: [f64; 3], stencils: [Stencil; 3]| {
        let base: Vec<f64> = vars.iter().zip(base_x).map(|(v, x)| v.unit(x)).collect();
        let r = local::run(&Scalar(f), &vars, &base, &s);
        let x3 = base_x[2];
        let exact = [2.0, 0.5, x3 * x3.cos() / (2.0 + x3.sin())];
        for i in 0..3 {
            assert_eq!(r.probes[i].stencil, stencils[i]);
            match &r.indices[i][0].outcome {
                Outcome::Derivative {
                    elasticity: Some(e),
                    elasticity_error: Some(err),
                    df_dp,
                    ..
                } => {
                    eprintln!(
                        "x{}: e = {e:.8} +- {err:.1e} (exact {:.8})",
                        i + 1,
                        exact[i]
                    );
                    assert!(
                        (e - exact[i]).abs() <= 3.0 * err + 1e-9,
                        "x{}: {e} +- {err}",
                        i + 1
                    );
                    assert!(*err < 1e-3);
                    // the physical derivative agrees with the elasticity
                    let f0 = r.indices[i][0].base.unwrap();
                    assert!((df_dp * base_x[i] / f0 - e).abs() < 1e-9);
                }
                other => panic!("x{}: {other:?}", i + 1),
            }
        }
    };
    check([2.0, 1.0, 1.0], [Stencil::Central; 3]);
    // at or near a bound the stencil turns one-sided and stays second order
    check(
        [1.0, 10.0, 1.99],
        [Stencil::Forward, Stencil::Backward, Stencil::Backward],
    );
}

#[test]
fn local_reports_a_jump_and_its_location_instead_of_a_derivative() {
    let vars = vec![var("x1", 1.0, 3.0, false), var("x2", 1.0, 2.0, false)];
    let at = 2.0123;
    let f = |u: &[f64]| {
        let x1 = vars[0].value(u[0]);
        let x2 = vars[1].value(u[1]);
        Some(1.0 + x1 + x2 + if x1 > at { 0.5 } else { 0.0 })
    };
    let s = LocalSettings::default();
    let base = [vars[0].unit(2.0), vars[1].unit(1.5)];
    let r = local::run(&Scalar(f), &vars, &base, &s);
    match &r.indices[0][0].outcome {
        Outcome::Jump {
            jump,
            relative_jump,
            at: x,
            bracket,
            ..
        } => {
            let width = 0.02 / 2f64.powi(s.bisections as i32);
            assert!(
                (bracket[1] - bracket[0] - width).abs() < 1e-12,
                "{bracket:?}"
            );
            assert!(bracket[0] <= at && at <= bracket[1], "{bracket:?}");
            assert!((x - at).abs() <= width);
            assert!((jump - 0.5).abs() < 1e-4, "{jump}");
            assert!((relative_jump.unwrap() - jump / 4.5).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    // the smooth variable keeps its derivative: e = x2 / f = 1.5 / 4.5
    match &r.indices[1][0].outcome {
        Outcome::Derivative {
            elasticity: Some(e),
            ..
        } => assert!((e - 1.0 / 3.0).abs() < 1e-9),
        other => panic!("{other:?}"),
    }
    // a failure inside the stencil: no derivative, the nearest failed value
    let g = |u: &[f64]| {
        let x1 = vars[0].value(u[0]);
        (x1 < 2.03).then_some(1.0 + x1)
    };
    let r = local::run(&Scalar(g), &vars, &base, &s);
    match &r.indices[0][0].outcome {
        Outcome::Failed {
            failed_points,
            nearest,
        } => {
            assert_eq!(*failed_points, 1);
            assert!((nearest - 2.04).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn local_keeps_the_derivative_of_a_steep_smooth_score() {
    // 1 / (x - 0.99) near its pole: uneven increments, no jump; e = -x / (x - 0.99)
    let vars = vec![var("x1", 1.0, 3.0, false)];
    let f = |u: &[f64]| Some(1.0 / (vars[0].value(u[0]) - 0.99));
    let r = local::run(
        &Scalar(f),
        &vars,
        &[vars[0].unit(1.1)],
        &LocalSettings::default(),
    );
    match &r.indices[0][0].outcome {
        Outcome::Derivative {
            elasticity: Some(e),
            elasticity_error: Some(err),
            ..
        } => {
            let exact = -1.1 / 0.11;
            eprintln!("steep: e = {e} +- {err} (exact {exact})");
            assert!((e - exact).abs() <= 3.0 * err, "{e} +- {err}");
            assert!(*err < 0.05 * exact.abs());
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn oat_sweeps_include_the_base_and_count_failures() {
    let vars = vec![var("x1", 1.0, 3.0, false), var("x2", 0.1, 10.0, true)];
    let f = |u: &[f64]| {
        let x1 = vars[0].value(u[0]);
        let x2 = vars[1].value(u[1]);
        (x1 < 2.9).then_some(x1 * x2)
    };
    let base = [vars[0].unit(1.7), vars[1].unit(1.0)];
    let r = oat::run(&Scalar(f), &vars, &base, &OatSettings { points: 11 });
    // 11 points with the base added (x1) or coinciding with a grid point (x2 = 1)
    assert_eq!(r.sweeps[0].values.len(), 12);
    assert_eq!(r.sweeps[1].values.len(), 11);
    assert!((r.sweeps[0].values[r.sweeps[0].base] - 1.7).abs() < 1e-12);
    // log spacing for the log-scaled variable
    let v = &r.sweeps[1].values;
    assert!((v[1] / v[0] - v[2] / v[1]).abs() < 1e-9);
    let i = &r.indices[0][0];
    assert_eq!(i.failed, 1);
    assert_eq!(i.failed_at, vec![3.0]);
    assert!((i.swing.unwrap() - (2.8 - 1.0)).abs() < 1e-9);
    let i = &r.indices[1][0];
    assert!((i.swing.unwrap() - 1.7 * (10.0 - 0.1)).abs() < 1e-9);
    assert!((i.relative_swing.unwrap() - 9.9).abs() < 1e-9);
}

/// A tiny study: 2 s runs, two variables, a few evaluations per method.
/// Below l2 = 0.2202 m the arms cannot reach the initial position, so the
/// l2 range holds designs the model rejects: failures every method meets.
const TINY: &str = r#"
[study]
name = "tiny"
seed = 3

[base]
case = "inertial-control"
set = ["simulation.duration=2", "generator.resistance=3.0"]

[[variable]]
key = "mechanism.l2"
min = 0.2195
max = 0.2300

[[variable]]
key = "generator.resistance"
min = 1.0
max = 10.0
log = true

[sensitivity]
method = "oat"
scores = ["decay_rate_energy", "min_reach_margin"]

[sensitivity.oat]
points = 4

[sensitivity.local]
bisections = 6

[sensitivity.morris]
trajectories = 4
bootstrap = 20

[sensitivity.sobol]
samples = 8
bootstrap = 20
"#;

fn write_study(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("study.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn every_method_runs_end_to_end_into_one_folder() {
    let dir = tmp("e2e");
    let study = write_study(&dir, TINY);
    let out = dir.join("out");
    let (s, o) = (study.to_str().unwrap(), out.to_str().unwrap());
    // the study's method (oat), then the others into the same folder
    let (code, stdout, err) = vamp(&["sensitivity", s, "--out", o, "--quiet"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("tiny: oat, 10 evaluations"), "{stdout}");
    // without --resume a second run into the folder is refused
    let (code, _, err) = vamp(&["sensitivity", s, "--out", o, "--method", "local", "--quiet"]);
    assert_eq!(code, 2);
    assert!(err.contains("--resume"), "{err}");
    for m in ["local", "morris", "sobol"] {
        let (code, stdout, err) = vamp(&[
            "sensitivity",
            s,
            "--out",
            o,
            "--method",
            m,
            "--resume",
            "--quiet",
        ]);
        assert_eq!(code, 0, "{m}: {err}");
        assert!(stdout.contains(&format!("tiny: {m}, ")), "{stdout}");
    }
    for f in [
        "journal.jsonl",
        "README.md",
        "oat_mechanism_l2.png",
        "oat_generator_resistance.svg",
        "local_tornado.png",
        "morris.png",
        "sobol.png",
        "sobol.svg",
    ] {
        assert!(out.join(f).exists(), "missing {f}");
    }
    for m in ["oat", "local", "morris", "sobol"] {
        for f in [
            format!("{m}.csv"),
            format!("{m}.json"),
            format!("{m}_evaluations.csv"),
        ] {
            assert!(out.join(&f).exists(), "missing {f}");
        }
        let r = json(&out.join(format!("{m}.json")));
        assert_eq!(r["result"]["method"], m);
        // a ranking of both variables for both scores (Sobol: where defined)
        for sc in ["decay_rate_energy", "min_reach_margin"] {
            let rank = r["ranking"][sc].as_array().unwrap();
            assert!(rank.len() == 2 || m == "sobol", "{m} {sc}: {rank:?}");
        }
        // one CSV row per score and variable
        let csv = std::fs::read_to_string(out.join(format!("{m}.csv"))).unwrap();
        assert_eq!(csv.lines().count(), 1 + 2 * 2, "{m}: {csv}");
    }
    // the rejected designs are counted, never a NaN
    let r = json(&out.join("oat.json"));
    assert_eq!(r["not_ok"]["invalid"], 1);
    assert_eq!(r["result"]["indices"][0][0]["failed"], 1);
    assert_eq!(r["result"]["indices"][0][0]["failed_at"][0], 0.2195);
    let sob = json(&out.join("sobol.json"));
    let so = &sob["result"]["outputs"][0];
    assert_eq!(
        so["rows_used"].as_u64().unwrap() + so["rows_dropped"].as_u64().unwrap(),
        8
    );
    for m in ["oat", "local", "morris", "sobol"] {
        let text = std::fs::read_to_string(out.join(format!("{m}.csv"))).unwrap();
        assert!(!text.to_lowercase().contains("nan"), "{m}: {text}");
    }
    // the README has every method's table and figure, and the wall times
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    for h in [
        "## Ranking",
        "## One at a time (`oat`)",
        "## Local elasticities (`local`)",
        "## Morris elementary effects (`morris`)",
        "## Sobol indices (`sobol`)",
        "![sobol.png](sobol.png)",
        "![local_tornado.png](local_tornado.png)",
        "wall time",
    ] {
        assert!(readme.contains(h), "README lacks {h}");
    }
}

#[test]
fn indices_do_not_depend_on_threads_and_resume_answers_from_the_journal() {
    let dir = tmp("threads");
    let study = write_study(&dir, TINY);
    let s = study.to_str().unwrap();
    let mut csvs = Vec::new();
    for t in ["1", "2"] {
        let out = dir.join(format!("t{t}"));
        let (code, _, err) = vamp(&[
            "sensitivity",
            s,
            "--out",
            out.to_str().unwrap(),
            "--method",
            "morris",
            "--threads",
            t,
            "--quiet",
        ]);
        assert_eq!(code, 0, "{err}");
        csvs.push(std::fs::read_to_string(out.join("morris.csv")).unwrap());
        let r = json(&out.join("morris.json"));
        csvs.push(serde_json::to_string(&r["result"]).unwrap());
    }
    assert_eq!(csvs[0], csvs[2]);
    assert_eq!(csvs[1], csvs[3]);
    // a resumed run simulates nothing and gives the same indices
    let out = dir.join("t1");
    let (code, stdout, err) = vamp(&[
        "sensitivity",
        s,
        "--out",
        out.to_str().unwrap(),
        "--method",
        "morris",
        "--resume",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("12 evaluations (12 answered from the journal"),
        "{stdout}"
    );
    assert!(stdout.contains(", 0 simulations)"), "{stdout}");
    assert_eq!(
        std::fs::read_to_string(out.join("morris.csv")).unwrap(),
        csvs[0]
    );
}

#[test]
fn at_takes_the_base_design_from_a_best_json() {
    let dir = tmp("at");
    let study = write_study(&dir, TINY);
    let model = vamp::cases::case("inertial-control")
        .unwrap()
        .with_overrides(&[
            "simulation.duration=2",
            "generator.resistance=4.5",
            "mechanism.l2=0.226",
        ])
        .unwrap();
    let best = serde_json::json!({
        "best": { "variables": { "mechanism.l2": 0.226, "generator.resistance": 4.5 } },
        "model": serde_json::to_value(&model).unwrap(),
    });
    let at = dir.join("best.json");
    std::fs::write(&at, serde_json::to_string_pretty(&best).unwrap()).unwrap();
    let out = dir.join("out");
    let (code, _, err) = vamp(&[
        "sensitivity",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--method",
        "local",
        "--at",
        at.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let r = json(&out.join("local.json"));
    assert_eq!(r["base"]["values"], serde_json::json!([0.226, 4.5]));
    assert!(r["base"]["source"].as_str().unwrap().contains("best.json"));
    // the base design's score is that of the best.json's model
    let run = vamp::simulate(&model).unwrap();
    let base = r["result"]["indices"][1][0]["base"].as_f64().unwrap();
    assert_eq!(Some(base), run.summary.decay_rate_energy);
    assert!(std::fs::read_to_string(out.join("README.md"))
        .unwrap()
        .contains("best.json"));
}

#[test]
fn bad_settings_are_named_with_their_key() {
    let dir = tmp("bad");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let cases: [(&str, &str, &[&str]); 6] = [
        (
            "samples = 8",
            "samples = 2",
            &["sensitivity.sobol.samples", "2"],
        ),
        (
            "trajectories = 4",
            "trajectories = 4\nlevels = 3",
            &["sensitivity.morris.levels", "3"],
        ),
        (
            "points = 4",
            "points = 4\nwidth = 2",
            &["sensitivity.oat", "width"],
        ),
        (
            "method = \"oat\"",
            "method = \"anova\"",
            &["sensitivity.method", "anova"],
        ),
        (
            "\"min_reach_margin\"]",
            "\"margin\"]",
            &["sensitivity.scores[1]", "margin"],
        ),
        (
            "bisections = 6",
            "bisections = 6\nstep = 0.5",
            &["sensitivity.local.step", "0.5"],
        ),
    ];
    for (from, to, want) in cases {
        assert!(TINY.contains(from), "{from}");
        let study = write_study(&dir, &TINY.replace(from, to));
        let (code, _, err) = vamp(&[
            "sensitivity",
            study.to_str().unwrap(),
            "--out",
            o,
            "--quiet",
        ]);
        assert_eq!(code, 2, "{to}: {err}");
        for w in want {
            assert!(err.contains(w), "{to}: {err}");
        }
    }
    let study = write_study(&dir, TINY);
    let s = study.to_str().unwrap();
    let (code, _, err) = vamp(&["sensitivity", s, "--out", o, "--method", "fast", "--quiet"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("sensitivity.method") && err.contains("fast"),
        "{err}"
    );
    // a base design outside the bounds cannot be swept or differentiated about
    let study = write_study(
        &dir,
        &TINY.replace("generator.resistance=3.0", "generator.resistance=30.0"),
    );
    let (code, _, err) = vamp(&[
        "sensitivity",
        study.to_str().unwrap(),
        "--out",
        o,
        "--quiet",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("generator.resistance = 30") && err.contains("bounds"),
        "{err}"
    );
}
