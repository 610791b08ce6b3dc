//! Mixed design spaces, baselines and trade-off fronts: known optima of
//! test functions, the hypervolume on ZDT1 and ZDT2, the warning when the
//! box excludes a better baseline, encoding round trips, determinism across
//! thread counts and resume, and clear errors for bad variables.

mod common;

use common::{tmp, vamp};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use vamp::study::mixed::{relaxed_point, relaxed_unit, search};
use vamp::study::pareto::{self, hypervolume, Nsga2};
use vamp::study::space::{Level, Point, Space};
use vamp::study::spec::{Optimiser, Variable};
use vamp::study::Problem;
use vamp::Model;

/// A categorical choice picks one of two quadratic bowls with different
/// minima (and different depths); the second is the global one.
struct TwoBowls {
    log: Mutex<Vec<(f64, Point)>>,
}

impl Problem for TwoBowls {
    type Input = Point;
    type Output = f64;

    fn evaluate(&self, _stream: usize, _seq: usize, p: &Point) -> f64 {
        let x = p.values[1];
        let c = match p.levels[0] {
            Level::Choice(0) => (x - 0.2).powi(2) + 1.0,
            Level::Choice(1) => (x - 0.7).powi(2),
            l => panic!("unexpected level {l:?}"),
        };
        self.log.lock().unwrap().push((c, p.clone()));
        c
    }
}

fn categorical(key: &str, choices: &[&str]) -> Variable {
    Variable {
        choices: Some(
            choices
                .iter()
                .map(|c| toml::Value::String(c.to_string()))
                .collect(),
        ),
        ..Variable::numeric(key, f64::NAN, f64::NAN, false)
    }
}

#[test]
fn each_combination_is_searched_and_the_global_optimum_found() {
    let vars = vec![
        categorical("controller.kind", &["none", "range-threshold"]),
        Variable::numeric("mechanism.l2", 0.0, 1.0, false),
    ];
    let space = Space::new(&vars, &Model::default()).unwrap();
    for method in ["particle-swarm", "nelder-mead", "brent"] {
        let f = TwoBowls {
            log: Mutex::default(),
        };
        let op: Optimiser = toml::from_str(&format!("method = \"{method}\"")).unwrap();
        let s = search(&space, &f, &op, 400, 4);
        assert_eq!(s.strategy, "per-combination");
        assert_eq!(s.combinations.len(), 2);
        let log = f.log.into_inner().unwrap();
        let (best, p) = log
            .iter()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap()
            .clone();
        assert_eq!(p.levels[0], Level::Choice(1), "{method}");
        assert!(
            (p.values[1] - 0.7).abs() < 1e-3,
            "{method}: x = {}",
            p.values[1]
        );
        assert!(best < 1e-6, "{method}: {best}");
        // and the other combination's own best is its own bowl's minimum
        let other = log
            .iter()
            .filter(|(_, p)| p.levels[0] == Level::Choice(0))
            .map(|(c, p)| (*c, p.values[1]))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap();
        assert!((other.1 - 0.2).abs() < 1e-3, "{method}: {other:?}");
    }
}

#[test]
fn many_combinations_use_the_relaxed_swarm_and_still_find_the_optimum() {
    let vars = vec![
        categorical("controller.kind", &["none", "range-threshold"]),
        Variable::numeric("mechanism.l2", 0.0, 1.0, false),
    ];
    let space = Space::new(&vars, &Model::default()).unwrap();
    let f = TwoBowls {
        log: Mutex::default(),
    };
    let op: Optimiser = toml::from_str("max_combinations = 1\nparticles = 16").unwrap();
    let s = search(&space, &f, &op, 400, 9);
    assert_eq!(s.strategy, "relaxed particle swarm");
    let log = f.log.into_inner().unwrap();
    let (best, p) = log
        .iter()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap()
        .clone();
    assert_eq!(p.levels[0], Level::Choice(1));
    assert!(best < 1e-4, "{best} at {:?}", p.values);
}

#[test]
fn a_baseline_is_encoded_for_the_relaxed_search_exactly() {
    let mut threshold = Variable::numeric("controller.threshold", 0.02, 1.0, false);
    threshold.when = Some("controller.kind=range-threshold".into());
    let l2 = |min: f64| Variable::numeric("mechanism.l2", min, 0.2320, false);
    let vars = vec![
        categorical("controller.kind", &["none", "range-threshold"]),
        threshold.clone(),
        l2(0.2205),
    ];
    let base = Model::default();
    let space = Space::new(&vars, &base).unwrap();
    let model = |p: &Point| base.with_overrides(&space.sets(p)).unwrap();
    // the base design, every variable at the base: the controller off
    let at_base = Point {
        values: vec![0.0; 3],
        levels: vec![Level::Inactive; 3],
    };
    let (unit, explicit) = relaxed_unit(&space, &base, &at_base).unwrap();
    assert_eq!(
        explicit.levels,
        vec![Level::Choice(0), Level::Inactive, Level::Number]
    );
    assert_eq!(explicit.values[2], base.mechanism.l2);
    assert_eq!(model(&explicit), base);
    let back = relaxed_point(&space, &unit);
    assert_eq!(back.levels, explicit.levels);
    assert!((back.values[2] - base.mechanism.l2).abs() < 1e-12);
    // the threshold tuned alone with the controller on
    let alone = Point {
        values: vec![0.0, 0.4, 0.0],
        levels: vec![Level::Choice(1), Level::Number, Level::Inactive],
    };
    let (unit, explicit) = relaxed_unit(&space, &base, &alone).unwrap();
    assert_eq!(explicit.values[1..], [0.4, base.mechanism.l2]);
    assert_eq!(relaxed_point(&space, &unit).levels, explicit.levels);
    assert_eq!(model(&explicit).controller.threshold, 0.4);
    // a base value outside the bounds has no encoding
    let narrow = Space::new(
        &[vars[0].clone(), threshold, l2(base.mechanism.l2 + 1e-3)],
        &base,
    )
    .unwrap();
    assert!(relaxed_unit(&narrow, &base, &at_base).is_none());
}

#[test]
fn conditions_collapse_inactive_variables() {
    let mut threshold = Variable::numeric("controller.threshold", 0.02, 1.0, false);
    threshold.when = Some("controller.kind=range-threshold".into());
    let vars = vec![
        categorical("controller.kind", &["none", "range-threshold"]),
        threshold,
        Variable {
            integer: true,
            ..Variable::numeric("mechanism.attach_node", 3.0, 6.0, false)
        },
    ];
    let space = Space::new(&vars, &Model::default()).unwrap();
    let combos = space.combinations();
    assert_eq!(combos.len(), 2);
    // without the controller, only the node is searched; with it, both
    assert_eq!(space.numeric_dims(&combos[0]), vec![2]);
    assert_eq!(space.numeric_dims(&combos[1]), vec![1, 2]);
    let off = space.point(&combos[0], &[0.5]);
    assert_eq!(off.levels[1], Level::Inactive);
    let sets = space.sets(&off);
    assert_eq!(
        sets,
        vec!["controller.kind=none", "mechanism.attach_node=5"]
    );
}

/// ZDT1 and ZDT2 (30 variables): f1 = x1, g = 1 + 9 mean(x2..), f2 = g h.
struct Zdt(u8);

impl Problem for Zdt {
    type Input = [f64];
    type Output = (Vec<f64>, f64);

    fn evaluate(&self, _stream: usize, _seq: usize, x: &[f64]) -> (Vec<f64>, f64) {
        let f1 = x[0];
        let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64;
        let h = match self.0 {
            1 => 1.0 - (f1 / g).sqrt(),
            _ => 1.0 - (f1 / g).powi(2),
        };
        (vec![f1, g * h], 0.0)
    }
}

#[test]
fn nsga2_reaches_95_percent_of_the_true_hypervolume_on_zdt1_and_zdt2() {
    // budget: population 100, 20,000 evaluations
    let reference = [1.1, 1.1];
    for (k, true_front) in [
        (1u8, (|f: f64| 1.0 - f.sqrt()) as fn(f64) -> f64),
        (2, |f: f64| 1.0 - f * f),
    ] {
        let dense: Vec<Vec<f64>> = (0..=20_000)
            .map(|i| {
                let f = i as f64 / 20_000.0;
                vec![f, true_front(f)]
            })
            .collect();
        let exact = hypervolume(&dense, &reference);
        let all = pareto::run(
            &Zdt(k),
            30,
            &Nsga2 {
                population: 100,
                budget: 20_000,
                seed: 11,
            },
            &[],
        );
        let front: Vec<Vec<f64>> = pareto::non_dominated(&all)
            .into_iter()
            .map(|i| all[i].objectives.clone())
            .collect();
        let hv = hypervolume(&front, &reference);
        assert!(hv >= 0.95 * exact, "ZDT{k}: hypervolume {hv} of {exact}");
        assert!(
            hv <= exact * (1.0 + 1e-9),
            "ZDT{k}: {hv} above the true {exact}"
        );
    }
}

/// ZDT1 with a needle: within 1e-6 of one point the second objective drops
/// by 0.5, a design no random or evolved search of a few hundred lands on.
struct Needle(Vec<f64>);

impl Problem for Needle {
    type Input = [f64];
    type Output = (Vec<f64>, f64);

    fn evaluate(&self, s: usize, q: usize, x: &[f64]) -> (Vec<f64>, f64) {
        let (mut f, v) = Zdt(1).evaluate(s, q, x);
        if x.iter().zip(&self.0).all(|(a, b)| (a - b).abs() < 1e-6) {
            f[1] -= 0.5;
        }
        (f, v)
    }
}

#[test]
fn a_seeded_front_matches_or_dominates_its_seeds() {
    // on the true front (g = 1), where nothing else reaches f2 < 0
    let needle = vec![0.3, 0.0, 0.0, 0.0];
    let settings = Nsga2 {
        population: 12,
        budget: 240,
        seed: 3,
    };
    let covers = |all: &[pareto::Member], p: &[f64]| {
        pareto::non_dominated(all)
            .into_iter()
            .any(|i| all[i].objectives.iter().zip(p).all(|(a, b)| a <= b))
    };
    let target = Needle(needle.clone()).evaluate(0, 0, &needle).0;
    let plain = pareto::run(&Needle(needle.clone()), 4, &settings, &[]);
    assert!(
        !covers(&plain, &target),
        "the unseeded search found the needle"
    );
    let seeded = pareto::run(
        &Needle(needle.clone()),
        4,
        &settings,
        std::slice::from_ref(&needle),
    );
    // the random members are drawn as without the seed, which follows them
    assert_eq!(
        seeded[..12].iter().map(|m| &m.unit).collect::<Vec<_>>(),
        plain[..12].iter().map(|m| &m.unit).collect::<Vec<_>>()
    );
    assert_eq!(
        seeded[12].unit, needle,
        "the seed follows the random members"
    );
    assert!(covers(&seeded, &target), "the seeded front lost its seed");
    assert_eq!(seeded.len(), 240);
}

#[test]
fn hypervolume_of_known_sets() {
    let r = [1.0, 1.0];
    assert!((hypervolume(&[vec![0.5, 0.5]], &r) - 0.25).abs() < 1e-15);
    assert!((hypervolume(&[vec![0.0, 0.5], vec![0.5, 0.0]], &r) - 0.75).abs() < 1e-15);
    // a dominated point adds nothing
    assert!((hypervolume(&[vec![0.5, 0.5], vec![0.6, 0.6]], &r) - 0.25).abs() < 1e-15);
    let r3 = [1.0, 1.0, 1.0];
    assert!((hypervolume(&[vec![0.5, 0.5, 0.5]], &r3) - 0.125).abs() < 1e-15);
    let two = hypervolume(&[vec![0.0, 0.5, 0.5], vec![0.5, 0.0, 0.0]], &r3);
    // union of boxes 1 x 0.5 x 0.5 and 0.5 x 1 x 1, overlap 0.5 x 0.5 x 0.5
    assert!((two - (0.25 + 0.5 - 0.125)).abs() < 1e-15, "{two}");
}

/// Run `vamp COMMAND...` into `out` with `threads` threads (and `--resume`),
/// quietly; it must succeed. Returns what it printed.
fn run_into(command: &[&str], out: &Path, threads: &str, resume: bool) -> String {
    let mut args = command.to_vec();
    args.extend([
        "--out",
        out.to_str().unwrap(),
        "--threads",
        threads,
        "--quiet",
    ]);
    if resume {
        args.push("--resume");
    }
    let (code, o, e) = vamp(&args);
    assert_eq!(code, 0, "{o}\n{e}");
    o
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const MIXED: &str = r#"
[study]
name = "mixed"
seed = 5
budget = 30

[base]
case = "inertial-control"
set = ["simulation.duration=2"]

[[variable]]
key = "controller.kind"
choices = ["none", "range-threshold"]

[[variable]]
key = "generator.resistance"
choices = ["open", "range"]
min = 1.0
max = 50.0
log = true

[[variable]]
key = "controller.threshold"
min = 0.05
max = 0.5
when = "controller.kind=range-threshold"

[[variable]]
key = "initial.force_node"
min = 3
max = 5
integer = true

[objective]
robust = "none"

[optimiser]
particles = 4
"#;

fn strip_times(csv: &str) -> String {
    // drop the wall-time column (second to last)
    csv.lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(',').collect();
            let n = f.len();
            if n >= 2 {
                f.remove(n - 2);
            }
            f.join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn a_mixed_study_round_trips_through_journal_and_best_toml_and_is_deterministic() {
    let dir = tmp("mixed");
    let study = write(&dir, "mixed.toml", MIXED);
    let run = |out: &Path, threads: &str, resume: bool| {
        run_into(&["optimise", study.to_str().unwrap()], out, threads, resume)
    };
    let one = dir.join("one");
    let two = dir.join("two");
    run(&one, "1", false);
    run(&two, "2", false);
    let read = |d: &Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    let model_of = |d: &Path, f: &str| Model::from_toml_str(&read(d, f)).unwrap();
    assert_eq!(
        strip_times(&read(&one, "evaluations.csv")),
        strip_times(&read(&two, "evaluations.csv"))
    );
    assert_eq!(model_of(&one, "best.toml"), model_of(&two, "best.toml"));
    // 4 combinations: (none | threshold) x (open | range)
    let best: serde_json::Value = serde_json::from_str(&read(&one, "best.json")).unwrap();
    assert_eq!(best["combinations"].as_array().unwrap().len(), 4);
    // the convergence figure: a panel for each combination searched on its own
    assert_eq!(best["search"]["strategy"], "per-combination");
    let svg = read(&one, "convergence.svg");
    for c in best["combinations"].as_array().unwrap() {
        let heading = format!(
            "{}: best feasible objective so far",
            c["label"].as_str().unwrap()
        );
        let searched = c["dimensions"].as_u64().unwrap() > 0;
        assert_eq!(
            svg.contains(&heading),
            searched,
            "`{heading}` in convergence.svg"
        );
    }
    // choices, integers and inactive variables as a person reads them
    let csv = read(&one, "evaluations.csv");
    assert!(csv.lines().skip(1).any(|l| l.contains(",open,")), "{csv}");
    assert!(csv
        .lines()
        .skip(1)
        .any(|l| l.split(',').nth(2) == Some("none")));
    for l in csv.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        assert!(["3", "4", "5"].contains(&f[5]), "force node {}", f[5]);
        if f[2] == "none" {
            assert_eq!(f[4], "", "threshold inactive without the controller: {l}");
        }
    }
    // best.toml reruns, and is the design the report names
    let model = Model::from_toml_str(&read(&one, "best.toml")).unwrap();
    let vars = &best["best"]["variables"];
    let kind = vars["controller.kind"].as_str().unwrap();
    assert_eq!(
        serde_json::to_value(model.controller.kind)
            .unwrap()
            .as_str()
            .unwrap(),
        kind
    );
    assert_eq!(
        model.initial.force_node as i64,
        vars["initial.force_node"].as_i64().unwrap()
    );
    // a resume answers every evaluation from the journal and reproduces the files
    let resumed = run(&one, "2", true);
    assert!(resumed.contains(" 0 simulations)"), "{resumed}");
    assert_eq!(model_of(&one, "best.toml"), model_of(&two, "best.toml"));
    // designs that differ only in inactive variables were simulated once
    let journal = read(&one, "journal.jsonl");
    let keys: Vec<String> = journal
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .map(|v| v["key"].as_str().unwrap().to_string())
        .collect();
    let mut unique = keys.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(keys.len(), unique.len(), "a model journaled twice");
}

#[test]
fn a_box_that_excludes_a_better_baseline_gets_the_warning() {
    let dir = tmp("box");
    // the inertial dyad under control, the arm length boxed into a poor
    // corner; the base's own arm length and the controller off are outside
    let study = write(
        &dir,
        "box.toml",
        r#"
[study]
name = "box"
seed = 2
budget = 12

[base]
case = "inertial-control"
set = ["simulation.duration=4"]

[[variable]]
key = "mechanism.l2"
min = 0.2315
max = 0.2320

[objective]
robust = "none"

[optimiser]
method = "golden-section"
"#,
    );
    let out = dir.join("out");
    let (code, stdout, err) = vamp(&[
        "optimise",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let first = stdout.lines().next().unwrap();
    assert!(first.starts_with("WARNING"), "{stdout}");
    assert!(first.contains("the box excluded it"), "{first}");
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(
        readme.lines().nth(2).unwrap().contains("WARNING"),
        "{readme}"
    );
}

#[test]
fn bad_mixed_variables_get_clear_errors() {
    let dir = tmp("bad");
    let cases: &[(&str, &[&str])] = &[
        (
            "[[variable]]\nkey = \"controller.kind\"\nchoices = [\"none\", \"sometimes\"]",
            &["controller.kind", "sometimes", "choices"],
        ),
        (
            "[[variable]]\nkey = \"mechanism.l2\"\nmin = 0.21\nmax = 0.23\nwhen = \"no.such=1\"",
            &["when", "no.such", "not a variable"],
        ),
        (
            "[[variable]]\nkey = \"controller.kind\"\nchoices = [\"none\", \"range-threshold\"]\n[[variable]]\nkey = \"controller.threshold\"\nmin = 0.1\nmax = 0.3\nwhen = \"controller.kind=always\"",
            &["when", "always", "not one of the choices"],
        ),
        (
            "[[variable]]\nkey = \"mechanism.l2\"\nmin = 0.21\nmax = 0.23\ninteger = true",
            &["integer", "mechanism.l2", "real values"],
        ),
        (
            "[[variable]]\nkey = \"mechanism.l2\"\nmin = 0.21\nmax = 0.23\n[objective]\nscores = [\"decay_rate_energy\", \"peak_current_a\"]\nsenses = [\"maximise\"]",
            &["objective.senses", "conflicts", "one sense per score"],
        ),
        (
            "[[variable]]\nkey = \"mechanism.l2\"\nmin = 0.21\nmax = 0.23\n[objective]\nscores = [\"decay_rate_energy\", \"no_such_score\"]\nsenses = [\"maximise\", \"minimise\"]",
            &["objective.scores[1]", "no_such_score"],
        ),
        // a combination's optimiser streams are numbered apart from the next one's
        (
            "[[variable]]\nkey = \"controller.kind\"\nchoices = [\"none\", \"range-threshold\"]\n[[variable]]\nkey = \"mechanism.l2\"\nmin = 0.21\nmax = 0.23\n[optimiser]\nmethod = \"nelder-mead\"\nstarts = 1025",
            &["optimiser.starts", "1025", "at most 1024"],
        ),
        (
            "[[variable]]\nkey = \"controller.kind\"\nchoices = [\"none\", \"range-threshold\"]\n[[variable]]\nkey = \"mechanism.l2\"\nmin = 0.21\nmax = 0.23\n[optimiser]\nswarms = 513",
            &["optimiser.swarms", "513", "at most 512"],
        ),
        // known designs: each key a variable, each value allowed, and the
        // refinement on to start from them
        (
            "[[variable]]\nkey = \"controller.kind\"\nchoices = [\"none\", \"range-threshold\"]\n[[variable]]\nkey = \"mechanism.l2\"\nmin = 0.21\nmax = 0.23\n[[variable]]\nkey = \"controller.threshold\"\nmin = 0.1\nmax = 0.3\nwhen = \"controller.kind=range-threshold\"\n[optimiser]\nrefine = true\n[[design]]\nname = \"mine\"\nset = [\"no.such=1\"]",
            &["design[0].set", "no.such", "not a variable of this study", "mechanism.l2"],
        ),
        (
            "[[variable]]\nkey = \"controller.kind\"\nchoices = [\"none\", \"range-threshold\"]\n[[variable]]\nkey = \"mechanism.l2\"\nmin = 0.21\nmax = 0.23\n[[variable]]\nkey = \"controller.threshold\"\nmin = 0.1\nmax = 0.3\nwhen = \"controller.kind=range-threshold\"\n[optimiser]\nrefine = true\n[[design]]\nname = \"mine\"\nset = [\"mechanism.l2=0.3\"]",
            &["design[0].set", "mechanism.l2=0.3", "outside the variable's bounds [0.21, 0.23]"],
        ),
        (
            "[[variable]]\nkey = \"controller.kind\"\nchoices = [\"none\", \"range-threshold\"]\n[[variable]]\nkey = \"mechanism.l2\"\nmin = 0.21\nmax = 0.23\n[[variable]]\nkey = \"controller.threshold\"\nmin = 0.1\nmax = 0.3\nwhen = \"controller.kind=range-threshold\"\n[optimiser]\nrefine = true\n[[design]]\nname = \"mine\"\nset = [\"controller.kind=sometimes\"]",
            &["design[0].set", "controller.kind=sometimes", "none of its choices (none, range-threshold)"],
        ),
        (
            "[[variable]]\nkey = \"controller.kind\"\nchoices = [\"none\", \"range-threshold\"]\n[[variable]]\nkey = \"mechanism.l2\"\nmin = 0.21\nmax = 0.23\n[[variable]]\nkey = \"controller.threshold\"\nmin = 0.1\nmax = 0.3\nwhen = \"controller.kind=range-threshold\"\n[optimiser]\nrefine = true\n[[design]]\nname = \"mine\"\nset = [\"controller.kind=none\", \"controller.threshold=0.2\"]",
            &["design[0].set", "controller.threshold=0.2", "does not count", "controller.kind=range-threshold"],
        ),
        (
            "[[variable]]\nkey = \"controller.kind\"\nchoices = [\"none\", \"range-threshold\"]\n[[variable]]\nkey = \"mechanism.l2\"\nmin = 0.21\nmax = 0.23\n[[variable]]\nkey = \"controller.threshold\"\nmin = 0.1\nmax = 0.3\nwhen = \"controller.kind=range-threshold\"\n[[design]]\nname = \"mine\"\nset = [\"mechanism.l2=0.22\"]",
            &["design", "optimiser.refine = true"],
        ),
        // a variable left out takes the base's value, which must lie in its box
        (
            "[[variable]]\nkey = \"controller.kind\"\nchoices = [\"none\", \"range-threshold\"]\n[[variable]]\nkey = \"mechanism.l2\"\nmin = 0.1\nmax = 0.2\n[optimiser]\nrefine = true\n[[design]]\nname = \"mine\"\nset = [\"controller.kind=none\"]",
            &["design[0].set", "mechanism.l2=", "outside the variable's bounds [0.1, 0.2]", "the base design's value: set it"],
        ),
    ];
    for (i, (vars, words)) in cases.iter().enumerate() {
        let text = format!(
            "[study]\nname = \"bad\"\nbudget = 4\n[base]\ncase = \"inertial-control\"\n{vars}\n"
        );
        let study = write(&dir, &format!("bad{i}.toml"), &text);
        let out = dir.join(format!("out{i}"));
        let (code, _, err) = vamp(&[
            "optimise",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "case {i}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        for w in *words {
            assert!(
                err.contains(w),
                "case {i}: `{}` does not mention `{w}`",
                err.trim()
            );
        }
    }
}

#[test]
fn a_front_study_is_deterministic_and_resumes() {
    let dir = tmp("front");
    let study = write(&dir, "front.toml", &front_study("front", 24, ""));
    let run = |out: &Path, threads: &str, resume: bool| {
        run_into(&["optimise", study.to_str().unwrap()], out, threads, resume);
    };
    let (a, b) = (dir.join("a"), dir.join("b"));
    run(&a, "1", false);
    run(&b, "2", false);
    let read = |d: &Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    let model_of = |d: &Path, f: &str| Model::from_toml_str(&read(d, f)).unwrap();
    assert_eq!(read(&a, "pareto.csv"), read(&b, "pareto.csv"));
    assert_eq!(model_of(&a, "knee.toml"), model_of(&b, "knee.toml"));
    run(&a, "2", true);
    assert_eq!(read(&a, "pareto.csv"), read(&b, "pareto.csv"));
    let j: serde_json::Value = serde_json::from_str(&read(&a, "pareto.json")).unwrap();
    assert!(j["hypervolume"].as_f64().unwrap() > 0.0);
    assert_eq!(j["hypervolume_reference"].as_array().unwrap().len(), 2);
    // the feasible baselines in the box seeded the search, and the front
    // matches or dominates each of them
    let seeded = covered_baselines(&a);
    assert_eq!(j["seeded_baselines"].as_u64(), Some(seeded as u64));
    // every row of the front is non-dominated among the front
    let rows = front_rows(&a);
    for (i, p) in rows.iter().enumerate() {
        for (j, q) in rows.iter().enumerate() {
            if i != j {
                assert!(
                    !(q.0 >= p.0 && q.1 <= p.1 && q != p),
                    "{q:?} dominates {p:?}"
                );
            }
        }
    }
}

#[test]
fn a_design_map_is_deterministic_resumes_and_its_modal_map_is_vamp_modes() {
    let dir = tmp("map");
    let study = write(
        &dir,
        "map.toml",
        r#"
[study]
name = "map"
budget = 1

[base]
case = "inertial-resistor"
set = ["simulation.duration=1.5"]

[[variable]]
key = "generator.resistance"
min = 0.5
max = 50.0
log = true

[[variable]]
key = "mechanism.l2"
min = 0.2215
max = 0.2300

[objective]
robust = "none"

[[constraint]]
score = "peak_current_a"
max = 0.25
"#,
    );
    let run = |out: &Path, threads: &str, resume: bool| {
        let map = [
            "map",
            study.to_str().unwrap(),
            "--x",
            "generator.resistance",
            "--y",
            "mechanism.l2",
            "--points",
            "4",
        ];
        run_into(&map, out, threads, resume);
    };
    let (a, b) = (dir.join("a"), dir.join("b"));
    run(&a, "1", false);
    run(&b, "2", false);
    let read = |d: &Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    assert_eq!(read(&a, "map.csv"), read(&b, "map.csv"));
    assert_eq!(read(&a, "modal.csv"), read(&b, "modal.csv"));
    run(&a, "2", true);
    assert_eq!(read(&a, "map.csv"), read(&b, "map.csv"));
    for f in ["map.png", "map.svg", "map_peak_current_a.png", "README.md"] {
        assert!(a.join(f).exists(), "{f}");
    }
    // every modal grid point against `vamp modes --json` of the same design
    let modal = read(&a, "modal.csv");
    for line in modal.lines().skip(1).step_by(5) {
        let f: Vec<&str> = line.split(',').collect();
        let (r, l2, rate): (f64, f64, f64) = (
            f[0].parse().unwrap(),
            f[1].parse().unwrap(),
            f[2].parse().unwrap(),
        );
        let (code, json, err) = vamp(&[
            "modes",
            "--case",
            "inertial-resistor",
            "--set",
            &format!("generator.resistance={r:?}"),
            "--set",
            &format!("mechanism.l2={l2:?}"),
            "--json",
        ]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        let m = &v["damped"][0];
        let expect = m["damping_ratio"].as_f64().unwrap()
            * 2.0
            * std::f64::consts::PI
            * m["freq_hz"].as_f64().unwrap();
        assert!(
            (rate - expect).abs() <= 1e-9 * expect.abs(),
            "at R = {r}, l2 = {l2}: {rate} vs {expect}"
        );
    }
}

#[test]
fn a_gear_meets_the_margin_constraint_trivially_before_and_after_a_resume() {
    let dir = tmp("gear");
    let study = write(
        &dir,
        "gear.toml",
        r#"
[study]
name = "gear"
seed = 3
budget = 12

[base]
case = "inertia-free-resistor"
set = ["simulation.duration=1"]

[[variable]]
key = "mechanism.kind"
choices = ["dyad", "gear"]

[[variable]]
key = "mechanism.gear_ratio"
min = 2.0
max = 20.0
when = "mechanism.kind=gear"

[objective]
robust = "none"

[[constraint]]
score = "min_reach_margin"
min = 0.0005

[optimiser]
particles = 4
"#,
    );
    let out = dir.join("out");
    for resume in [false, true] {
        let mut args = vec![
            "optimise",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ];
        if resume {
            args.push("--resume");
        }
        let (code, o, e) = vamp(&args);
        assert_eq!(code, 0, "{o}\n{e}");
        assert!(e.contains("met trivially by the gear"), "{e}");
        let csv = std::fs::read_to_string(out.join("evaluations.csv")).unwrap();
        let gears: Vec<&str> = csv.lines().filter(|l| l.contains(",gear,")).collect();
        assert!(!gears.is_empty());
        for l in gears {
            assert!(
                l.contains(",ok,true,"),
                "a gear design infeasible (resume {resume}): {l}"
            );
        }
    }
}

/// The two-variable front study of the inertial dyad, with `objective`
/// lines added to its objective.
fn front_study(name: &str, budget: usize, objective: &str) -> String {
    format!(
        r#"
[study]
name = "{name}"
seed = 4
budget = {budget}

[base]
case = "inertial-resistor"
set = ["simulation.duration=2"]

[[variable]]
key = "generator.resistance"
min = 0.1
max = 50.0
log = true

[[variable]]
key = "mechanism.l2"
min = 0.2205
max = 0.2320

[objective]
scores = ["decay_rate_energy", "peak_current_a"]
senses = ["maximise", "minimise"]
{objective}

[optimiser]
population = 8
"#
    )
}

/// A front's rows: (decay_rate_energy, peak_current_a).
fn front_rows(out: &Path) -> Vec<(f64, f64)> {
    std::fs::read_to_string(out.join("pareto.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[2].parse().unwrap(), f[3].parse().unwrap())
        })
        .collect()
}

/// Assert that the front in `out` matches or dominates each feasible
/// baseline in the box (at least three); returns how many there are.
fn covered_baselines(out: &Path) -> usize {
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("pareto.json")).unwrap()).unwrap();
    let rows = front_rows(out);
    let feasible: Vec<(f64, f64)> = j["baselines"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| b["in_box"] == true && b["evaluation"]["feasible"] == true)
        .map(|b| {
            let o = &b["evaluation"]["objectives"];
            (o[0].as_f64().unwrap(), o[1].as_f64().unwrap())
        })
        .collect();
    assert!(feasible.len() >= 3, "{:?}", j["baselines"]);
    for b in &feasible {
        assert!(
            rows.iter().any(|r| r.0 >= b.0 && r.1 <= b.1),
            "baseline {b:?} beats the front {rows:?}"
        );
    }
    feasible.len()
}

#[test]
fn a_robust_front_covers_its_baselines_too() {
    // a baseline's ensemble jitters its numbers at the base like a design's,
    // so the seed it becomes scores what the baseline scores
    let dir = tmp("robust-front");
    let robust = "robust = \"mean\"\namplitude_factors = [0.9, 1.1]\njitter = 0.02";
    let study = write(&dir, "front.toml", &front_study("robust-front", 16, robust));
    let out = dir.join("out");
    run_into(&["optimise", study.to_str().unwrap()], &out, "2", false);
    covered_baselines(&out);
}

/// A front with no feasible design says so: no NaN reference point and a
/// nil hypervolume, where before the default reference widened an empty
/// front into NaN.
#[test]
fn a_front_without_a_feasible_design_is_empty_not_nan() {
    let dir = tmp("front-empty");
    let text = front_study("front-empty", 8, "")
        + "\n[[constraint]]\nscore = \"min_reach_margin\"\nmin = 1.0\n";
    let study = write(&dir, "front.toml", &text);
    let out = dir.join("out");
    run_into(&["optimise", study.to_str().unwrap()], &out, "2", false);
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("pareto.json")).unwrap()).unwrap();
    assert_eq!(j["front_size"].as_u64(), Some(0));
    assert_eq!(j["hypervolume"].as_f64(), Some(0.0));
    assert_eq!(j["hypervolume_reference"].as_array().map(Vec::len), Some(0));
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("the front is empty"), "{readme}");
    assert!(!readme.contains("NaN"), "{readme}");
}

#[test]
fn a_refined_mixed_study_carries_each_combinations_best_into_the_others() {
    use vamp::study::optimise::refine::{MAX_SWEEPS, REFINE_STREAM, START_STREAMS};
    let dir = tmp("mixed-refine");
    let study = write(
        &dir,
        "mixed.toml",
        &MIXED.replace("particles = 4", "particles = 4\nrefine = true"),
    );
    let run = |out: &Path, threads: &str, resume: bool| {
        run_into(&["optimise", study.to_str().unwrap()], out, threads, resume)
    };
    let (one, two) = (dir.join("one"), dir.join("two"));
    run(&one, "1", false);
    run(&two, "2", false);
    let read = |d: &Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    assert_eq!(
        strip_times(&read(&one, "evaluations.csv")),
        strip_times(&read(&two, "evaluations.csv"))
    );
    let best: serde_json::Value = serde_json::from_str(&read(&one, "best.json")).unwrap();
    let answer = best["best"]["objective"].as_f64().unwrap();
    // each combination's search best, as the report gives it
    let bests: Vec<&serde_json::Map<String, serde_json::Value>> = best["combinations"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|c| c["best"]["variables"].as_object())
        .collect();
    // the answer is the best of the combinations' searches and the
    // refinement's starts, as the report lists them
    let searched = best["combinations"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|c| c["best"]["objective"].as_f64());
    let climbed = best["refinement"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|c| c["best_objective"].as_f64());
    let top = searched.chain(climbed).fold(f64::MIN, f64::max);
    assert_eq!(answer, top, "the answer against the best listed");
    // every carried design (the first evaluation of a start's carried
    // streams) takes each number it shares with some other combination's
    // best from that best, and keeps its own combination
    let csv = read(&one, "evaluations.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let vars = [
        "controller.kind",
        "generator.resistance",
        "controller.threshold",
        "initial.force_node",
    ];
    let own = MAX_SWEEPS * vars.len();
    let mut carried = 0;
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let stream: usize = f[0].parse().unwrap();
        if stream < REFINE_STREAM || (stream - REFINE_STREAM) % START_STREAMS != own {
            continue;
        }
        carried += 1;
        let at = |key: &str| f[header.iter().position(|h| *h == key).unwrap()];
        let number = |s: &str| s.parse::<f64>().ok();
        let from_some_best = bests.iter().any(|b| {
            let mut shared = 0;
            let agrees =
                vars.iter().all(
                    |k| match (number(at(k)), b.get(*k).and_then(|v| v.as_f64())) {
                        (Some(x), Some(y)) => {
                            shared += 1;
                            x == y
                        }
                        _ => true,
                    },
                );
            let other = b.get("controller.kind").and_then(|v| v.as_str())
                != Some(at("controller.kind"))
                || b.get("generator.resistance")
                    .and_then(|v| v.as_str())
                    .is_some()
                    != at("generator.resistance").parse::<f64>().is_err();
            agrees && shared > 0 && other
        });
        assert!(
            from_some_best,
            "carried design {l} takes its numbers from no other combination's best"
        );
    }
    assert!(carried > 0, "no carried design in\n{csv}");
    // a resume answers the refinement from the journal too
    let resumed = run(&one, "2", true);
    assert!(resumed.contains(" 0 simulations)"), "{resumed}");
}

#[test]
fn a_known_design_is_evaluated_and_refined_and_the_answer_is_no_worse() {
    use vamp::study::optimise::refine::{MAX_SWEEPS, REFINE_STREAM, START_STREAMS};
    let dir = tmp("mixed-known");
    let text = MIXED.replace("particles = 4", "particles = 4\nrefine = true")
        + "[[design]]\nname = \"by hand\"\nset = [\"controller.kind=range-threshold\", \
           \"generator.resistance=7.5\", \"controller.threshold=0.2\"]\n";
    let study = write(&dir, "known.toml", &text);
    let out = dir.join("out");
    run_into(&["optimise", study.to_str().unwrap()], &out, "2", false);
    let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
    let best: serde_json::Value = serde_json::from_str(&read("best.json")).unwrap();
    let answer = best["best"]["objective"].as_f64().unwrap();
    // the known design is the refinement's second start (after the
    // search's best); its first evaluation is the design as written, with
    // initial.force_node (left out) at the base's value
    let climbs = best["refinement"].as_array().unwrap();
    let k = climbs
        .iter()
        .position(|c| c["from"].as_str().unwrap().contains("\"by hand\""))
        .expect("a refinement start from the known design");
    assert_eq!(k, 1, "{climbs:?}");
    let csv = read("evaluations.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let stream = REFINE_STREAM + k * START_STREAMS + MAX_SWEEPS * 4;
    let row: Vec<&str> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|f| f[0].parse::<usize>().unwrap() == stream)
        .expect("the known design's evaluation");
    assert_eq!(row[col("controller.kind")], "range-threshold");
    assert_eq!(
        row[col("generator.resistance")].parse::<f64>().unwrap(),
        7.5
    );
    assert_eq!(
        row[col("controller.threshold")].parse::<f64>().unwrap(),
        0.2
    );
    let base = vamp::cases::case("inertial-control").unwrap();
    let node = base.number("initial.force_node").unwrap();
    assert_eq!(row[col("initial.force_node")].parse::<f64>().unwrap(), node);
    // the climb from it starts at its objective, and the answer is no worse
    let start = climbs[k]["start_objective"].as_f64().unwrap();
    let reached = climbs[k]["best_objective"].as_f64().unwrap();
    assert!(reached >= start, "{reached} < {start}");
    assert!(
        answer >= reached,
        "the answer {answer} < the known design's climb {reached}"
    );
}
