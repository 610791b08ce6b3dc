//! The command line end to end: outputs other tools read, and clear errors
//! (never a panic) for bad input.

mod common;
use common::{tmp, vamp};

#[test]
fn simulate_writes_the_documented_files() {
    let dir = tmp("sim");
    let (code, _, err) = vamp(&[
        "simulate",
        "--case",
        "inertial-control",
        "--set",
        "simulation.duration=2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,w_attach,phi1,phi2,current,l2,beam_energy,reach_margin"
    );
    assert_eq!(lines.count(), 2001);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for key in [
        "status",
        "limit_time",
        "decay_rate_energy",
        "decay_rate_envelope",
        "settling_time",
        "min_reach_margin",
        "final_l2",
        "energy_audit_residual",
        "steps",
        "wall_time_s",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["status"], "ok");
    assert!(summary["limit_time"].is_null());
    // the model file written beside the results reruns the same design
    let again = tmp("again");
    let (code, _, err) = vamp(&[
        "simulate",
        "--config",
        dir.join("model.toml").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let csv2 = std::fs::read_to_string(again.join("timeseries.csv")).unwrap();
    assert_eq!(csv, csv2);
}

#[test]
fn modes_json_has_the_documented_layout() {
    let (code, out, err) = vamp(&["modes", "--case", "inertial-resistor", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["bare_beam"][0]["freq_hz"].as_f64().unwrap() > 2.5);
    assert!(v["undamped"][0]["freq_hz"].as_f64().unwrap() < 2.0);
    let d = &v["damped"][0];
    assert!(d["freq_hz"].is_f64() && d["damped_freq_hz"].is_f64() && d["damping_ratio"].is_f64());
    assert!(v["real_poles"][0].as_f64().unwrap() < -1000.0);
    let (code, table, _) = vamp(&["modes", "--case", "inertial-resistor"]);
    assert_eq!(code, 0);
    assert!(table.contains("damping ratio"));
}

#[test]
fn cases_lists_the_six_paper_cases() {
    let (code, out, _) = vamp(&["cases"]);
    assert_eq!(code, 0);
    for name in [
        "inertia-free-open",
        "inertia-free-resistor",
        "inertia-free-control",
        "inertial-open",
        "inertial-resistor",
        "inertial-control",
    ] {
        assert!(out.contains(name));
        assert!(std::path::Path::new(&format!("studies/paper/{name}.toml")).exists());
    }
}

/// Each bad input: the words the error must contain.
#[test]
fn bad_input_gets_a_clear_error_and_no_panic() {
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["--set", "beam.lenght=1"],
            &["beam.lenght", "unknown field"],
        ),
        (&["--set", "foo.bar=1"], &["foo"]),
        (&["--set", "beam.length=-1"], &["beam.length", "-1", "> 0"]),
        (&["--set", "beam.elements=0"], &["beam.elements", "0"]),
        (&["--set", "mechanism.l1=0"], &["mechanism.l1", "> 0"]),
        (
            &["--set", "mechanism.mass=[-1.0, 1.0]"],
            &["mechanism.mass[0]", "-1", ">= 0"],
        ),
        (
            &["--set", "mechanism.inertia=[0.05, -0.1]"],
            &["mechanism.inertia[1]", ">= 0"],
        ),
        (
            &["--set", "mechanism.attach_node=1"],
            &["mechanism.attach_node", "fixed"],
        ),
        (
            &["--set", "mechanism.attach_node=12"],
            &["mechanism.attach_node", "1 to 11"],
        ),
        (
            &["--set", "initial.force_node=11"],
            &["initial.force_node", "fixed"],
        ),
        (
            &["--set", "mechanism.l2=0.1"],
            &["cannot reach", "mechanism.l2"],
        ),
        (
            &["--set", "mechanism.pivot_height=2.0"],
            &["cannot reach", "mechanism.pivot_height = 2 m"],
        ),
        (
            &["--set", "beam.youngs_modulus=1e308"],
            &[
                "beam.youngs_modulus = 1e308",
                "E I / h^3",
                "f64",
                "2100000000",
            ],
        ),
        (
            &["--set", "beam.length=1e300"],
            &["beam.length = 1e300", "E I / h^3", "0.000e0 N/m"],
        ),
        (
            &["--set", "beam.density=1e-300"],
            &["beam.density = 1e-300", "rho A h"],
        ),
        (
            &["--set", "generator.resistance=short"],
            &["generator.resistance", "open"],
        ),
        (
            &["--set", "generator.resistance=-5"],
            &["generator.resistance", "-5"],
        ),
        (&["--set", "generator.joint=3"], &["generator.joint", "3"]),
        (
            &["--set", "solver.audit_refinements=9"],
            &["solver.audit_refinements", "9", "0 to 4"],
        ),
        (
            &["--set", "beam.supports=free-free"],
            &["beam.supports", "free-free"],
        ),
        (
            &[
                "--set",
                "controller.kind=range-threshold",
                "--set",
                "controller.threshold=0",
            ],
            &["controller.threshold", "> 0"],
        ),
        (
            &[
                "--set",
                "controller.kind=range-threshold",
                "--set",
                "controller.step=0.5",
            ],
            &["controller.step", "shorter"],
        ),
        (
            &[
                "--set",
                "controller.kind=range-threshold",
                "--set",
                "controller.l2_min=0.3",
            ],
            &["controller.l2_min", "0.3"],
        ),
        (
            &["--set", "initial.w_attach=inf"],
            &["initial.w_attach", "finite"],
        ),
        // a number where a word is wanted: the allowed words are named
        (
            &["--set", "controller.kind=3"],
            &["controller.kind", "`3`", "none", "range-threshold"],
        ),
        (
            &["--set", "beam.supports=1"],
            &["beam.supports", "pinned-pinned", "clamped-free"],
        ),
        (
            &["--set", "simulation.duration=1e300"],
            &["simulation.duration", "at most 1e6 s"],
        ),
        (
            &["--set", "simulation.output_step=1e-8"],
            &["simulation.output_step", "1e8 output rows"],
        ),
        (
            &["--set", "generator.capacitance=0"],
            &["generator.capacitance", "> 0 F"],
        ),
        (
            &["--set", "generator.capacitance=-1e-3"],
            &["generator.capacitance", "> 0 F"],
        ),
        (
            &["--set", "generator.capacitance=big"],
            &["generator.capacitance", "none"],
        ),
        (
            &["--set", "mechanism.friction_smoothing=0"],
            &["mechanism.friction_smoothing", "> 0"],
        ),
        (
            &["--set", "mechanism.friction_coulomb=[-0.1,0]"],
            &["mechanism.friction_coulomb[0]", ">= 0"],
        ),
        (
            &["--set", "mechanism.friction_viscous=[0,-1]"],
            &["mechanism.friction_viscous[1]", ">= 0"],
        ),
        (
            &[
                "--set",
                "excitation.kind=harmonic",
                "--set",
                "excitation.node=1",
            ],
            &["excitation.node", "support"],
        ),
        (
            &[
                "--set",
                "excitation.kind=harmonic",
                "--set",
                "excitation.frequency=-2",
            ],
            &["excitation.frequency", "> 0 Hz"],
        ),
        (
            &[
                "--set",
                "excitation.kind=harmonic",
                "--set",
                "excitation.steady_window=-1",
            ],
            &["excitation.steady_window", "> 0 s"],
        ),
        (
            &[
                "--set",
                "excitation.kind=harmonic",
                "--set",
                "excitation.steady_window=20",
            ],
            &["excitation.steady_window", "longer than the run"],
        ),
        (
            &["--set", "excitation.kind=periodic"],
            &["excitation.kind", "harmonic"],
        ),
        (
            &[
                "--set",
                "mechanism.kind=gear",
                "--set",
                "mechanism.gear_ratio=0",
            ],
            &["mechanism.gear_ratio", "> 0"],
        ),
        (
            &["--set", "mechanism.gear_ratio=-3"],
            &["mechanism.gear_ratio", "> 0"],
        ),
        (
            &["--set", "mechanism.gear_inertia=-1"],
            &["mechanism.gear_inertia", ">= 0"],
        ),
        (
            &[
                "--case",
                "inertia-free-control",
                "--set",
                "mechanism.kind=gear",
            ],
            &["controller.kind", "gear"],
        ),
        (
            &["--set", "simulation.output_step=20"],
            &["simulation.output_step", "duration"],
        ),
        (&["--set", "beam.length"], &["KEY=VALUE"]),
        (
            &["--case", "no-such-case"],
            &["no-such-case", "inertial-control"],
        ),
        (
            &["--config", "/nonexistent/model.toml"],
            &["/nonexistent/model.toml"],
        ),
    ];
    for (args, words) in cases {
        let dir = tmp("bad");
        let mut full = vec!["simulate"];
        full.extend_from_slice(args);
        full.extend_from_slice(&["--out", dir.to_str().unwrap()]);
        let (code, _, err) = vamp(&full);
        assert_eq!(code, 2, "{args:?} should fail cleanly: {err}");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        for w in *words {
            assert!(
                err.contains(w),
                "{args:?}: error `{}` does not mention `{w}`",
                err.trim()
            );
        }
        assert!(!dir.join("summary.json").exists());
    }
}

/// A Slurm option is written into a `#SBATCH` line: a line break or a
/// second word in it would write lines of its own, so it is refused.
#[test]
fn slurm_options_that_would_break_the_job_script_are_refused() {
    let dir = tmp("slurm-bad");
    for (opt, v) in [
        ("--partition", "a\n#SBATCH --x"),
        ("--time", "abc; rm -rf /"),
    ] {
        let (code, _, err) = vamp(&[
            "slurm",
            "studies/sensitivity-inertial.toml",
            "--out",
            dir.to_str().unwrap(),
            "--tasks",
            "2",
            opt,
            v,
        ]);
        assert_eq!(code, 2, "{opt} {v:?} was accepted");
        assert!(err.contains(opt) && err.contains("one word"), "{err}");
        assert!(!dir.join("job.sbatch").exists());
    }
}

/// `--threads` asks for a pool of that size: zero or thousands are refused
/// before any work starts.
#[test]
fn a_thread_count_out_of_range_is_refused() {
    let dir = tmp("threads");
    for (t, words) in [("0", "at least 1"), ("100000", "at most 1024")] {
        let (code, _, err) = vamp(&[
            "optimise",
            "studies/optimise-inertial.toml",
            "--out",
            dir.to_str().unwrap(),
            "--threads",
            t,
            "--quiet",
        ]);
        assert_eq!(code, 2, "--threads {t}: {err}");
        assert!(err.contains("--threads") && err.contains(words), "{err}");
        assert!(!dir.join("best.json").exists());
    }
}

/// A folder where the journal goes is named as such, with or without
/// `--resume`, instead of a bare "Is a directory" or a false "already holds
/// a study journal".
#[test]
fn a_folder_in_the_journal_s_place_is_named() {
    let dir = tmp("journal-folder");
    std::fs::create_dir_all(dir.join("journal.jsonl")).unwrap();
    for resume in [false, true] {
        let mut args = vec![
            "optimise",
            "studies/optimise-controller.toml",
            "--out",
            dir.to_str().unwrap(),
            "--budget",
            "50",
            "--quiet",
        ];
        if resume {
            args.push("--resume");
        }
        let (code, _, err) = vamp(&args);
        assert_eq!(code, 2, "resume {resume}: {err}");
        assert!(
            err.contains("journal.jsonl is not a file") && !err.contains("already holds"),
            "resume {resume}: {err}"
        );
    }
}

/// `--budget` is checked as `study.budget` is: below what Nelder-Mead's
/// starts take it is refused, where before the starts overran it (50
/// evaluations for a budget of 6, and a mixed space's 40 starts 320 for a
/// budget of 100), and below what several swarms' first generations take.
#[test]
fn a_budget_override_too_small_for_the_starts_is_refused() {
    let dir = tmp("budget-override");
    // the error of `vamp optimise STUDY --budget B`, which must refuse it
    // before it journals anything
    let refused = |study: &str, b: &str| -> String {
        let (code, _, err) = vamp(&[
            "optimise",
            study,
            "--out",
            dir.to_str().unwrap(),
            "--budget",
            b,
            "--quiet",
        ]);
        assert_eq!(code, 2, "{study} --budget {b}: {err}");
        assert!(!dir.join("journal.jsonl").exists());
        err
    };
    for b in ["6", "49"] {
        let err = refused("studies/optimise-controller.toml", b);
        assert!(
            err.contains(&format!("--budget {b}"))
                && err.contains("optimiser.starts = 10")
                && err.contains("at least 50"),
            "{err}"
        );
    }
    // a mixed space: each combination's share must hold its starts
    let err = refused("studies/rlc-inertial.toml", "300");
    assert!(
        err.contains("optimiser.starts = 40")
            && err.contains("generator.capacitance = none gets 100")
            && err.contains("at least 120"),
        "{err}"
    );
    // and each of its swarms' first generation
    let err = refused("studies/optimise-inertial.toml", "200");
    assert!(
        err.contains("optimiser.swarms = 4")
            && err.contains("controller.kind = none gets 66")
            && err.contains("take 80"),
        "{err}"
    );
}

/// A resumed journal's unreadable lines are reported, not skipped in
/// silence; a line cut short by an interruption is expected and is not.
#[test]
fn a_resume_warns_of_corrupt_journal_lines() {
    let dir = tmp("journal-corrupt");
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        std::fs::read_to_string("studies/optimise-controller.toml")
            .unwrap()
            .replace("budget = 1000", "budget = 50")
            .replace(
                "case = \"inertial-control\"",
                "case = \"inertial-control\"\nset = [\"simulation.duration=2\"]",
            ),
    )
    .unwrap();
    let out = dir.join("out");
    let args = |resume: bool| {
        let mut a = vec![
            "optimise".to_string(),
            study.to_str().unwrap().to_string(),
            "--out".into(),
            out.to_str().unwrap().into(),
            "--quiet".into(),
        ];
        if resume {
            a.push("--resume".into());
        }
        a
    };
    let run = |resume: bool| {
        let a = args(resume);
        vamp(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let (code, _, err) = run(false);
    assert_eq!(code, 0, "{err}");
    let path = out.join("journal.jsonl");
    let mut lines: Vec<String> = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    // a torn line alone: no warning
    lines.insert(2, "{\"key\": \"abc\", \"sco".into());
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let (code, _, err) = run(true);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("could not be read"), "{err}");
    // two corrupt lines: named, with the journal
    lines.insert(3, "not json at all".into());
    lines.insert(5, "{\"key\": 12}".into());
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let (code, _, err) = run(true);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning: 2 line(s) of the journal") && err.contains("journal.jsonl"),
        "{err}"
    );
}

/// A setting the chosen method never reads is named in a note, where
/// before it was ignored in silence; the shipped study has none.
#[test]
fn a_setting_the_method_never_reads_gets_a_note() {
    let dir = tmp("unused-settings");
    let text = std::fs::read_to_string("studies/optimise-controller.toml").unwrap();
    for (extra, words) in [
        ("", None),
        (
            "particles = 30",
            Some("optimiser.particles = 30 has no effect"),
        ),
        (
            "population = 10",
            Some("optimiser.population = 10 has no effect"),
        ),
        ("swarms = 3", Some("optimiser.swarms = 3 has no effect")),
    ] {
        let study = dir.join("study.toml");
        std::fs::write(
            &study,
            text.replace("starts = 10", &format!("starts = 10\n{extra}"))
                .replace(
                    "case = \"inertial-control\"",
                    "case = \"inertial-control\"\nset = [\"simulation.duration=1\"]",
                ),
        )
        .unwrap();
        let out = dir.join(format!("out{}", extra.len()));
        let (code, _, err) = vamp(&[
            "optimise",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--budget",
            "50",
            "--quiet",
        ]);
        assert_eq!(code, 0, "{err}");
        match words {
            None => assert!(!err.contains("note: optimiser"), "{err}"),
            Some(w) => assert!(err.contains(w), "{extra}: {err}"),
        }
    }
}

/// A design map records why a point failed, beside its status, as the
/// journal does: an arm too short to reach the start is named so.
#[test]
fn a_map_names_the_reason_of_each_failed_point() {
    let dir = tmp("map-reason");
    std::fs::create_dir_all(&dir).unwrap();
    let study = dir.join("map.toml");
    std::fs::write(
        &study,
        r#"
[study]
name = "map-reason"

[base]
case = "inertial-resistor"
set = ["simulation.duration=0.2"]

[[variable]]
key = "mechanism.l2"
min = 0.15
max = 0.25

[[variable]]
key = "generator.resistance"
min = 5.0
max = 10.0

[objective]
robust = "none"
"#,
    )
    .unwrap();
    let out = dir.join("out");
    let (code, _, err) = vamp(&[
        "map",
        study.to_str().unwrap(),
        "--x",
        "generator.resistance",
        "--y",
        "mechanism.l2",
        "--points",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let mut rows = csv::Reader::from_path(out.join("map.csv")).unwrap();
    let header = rows.headers().unwrap().clone();
    let (status, reason) = (
        header.iter().position(|h| h == "status").unwrap(),
        header.iter().position(|h| h == "reason").unwrap(),
    );
    let rows: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let l2: f64 = r[1].parse().unwrap();
        if l2 < 0.2 {
            assert_ne!(&r[status], "ok");
            assert!(r[reason].contains("cannot reach"), "{:?}", r);
        } else {
            assert_eq!(&r[status], "ok");
            assert!(r[reason].is_empty(), "{:?}", r);
        }
    }
}
