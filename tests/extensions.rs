//! MODEL.md sections 10 and 11 against what is known independently: the
//! reference values of the modal analysis, the energy balance, the linear
//! state-space solution at small amplitude, the linear frequency response at
//! a small force, a joint locked by friction, and the gear against the
//! inertia-free dyad it replaces.

mod common;

use nalgebra::{Complex, DMatrix, DVector};
use vamp::cases::case;
use vamp::sim::integrator::StiffSystem;
use vamp::sim::run::assemble;
use vamp::sim::{modal_analysis, simulate, Status};
use vamp::Model;

fn model<S: AsRef<str>>(name: &str, sets: &[S]) -> Model {
    case(name).unwrap().with_overrides(sets).unwrap()
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs reference {b}");
}

/// Damped modes (Hz, zeta) of the first three modes and the real poles.
fn damped(m: &Model) -> (Vec<(f64, f64)>, Vec<f64>) {
    let r = modal_analysis(m).unwrap();
    (
        r.damped
            .iter()
            .map(|d| (d.freq_hz, d.damping_ratio))
            .collect(),
        r.real_poles,
    )
}

fn check_modes(m: &Model, modes: &[(f64, f64)], poles: &[f64], pole_tol: f64, what: &str) {
    let (got, real) = damped(m);
    for (k, (f, z)) in modes.iter().enumerate() {
        close(got[k].0, *f, 6e-5, &format!("{what}: mode {} Hz", k + 1));
        close(got[k].1, *z, 6e-6, &format!("{what}: mode {} zeta", k + 1));
    }
    assert_eq!(real.len(), poles.len(), "{what}: real poles {real:?}");
    for (a, b) in real.iter().zip(poles) {
        close(*a, *b, pole_tol, &format!("{what}: real pole"));
    }
}

#[test]
fn section_10_modal_reference_values() {
    check_modes(
        &model(
            "inertia-free-resistor",
            &[
                "generator.resistance=2",
                "generator.inductance=0.5",
                "generator.capacitance=7.6179e-3",
            ],
        ),
        &[(2.3251, 0.09560), (2.8483, 0.09283), (10.3454, 0.00531)],
        &[],
        0.0,
        "series RLC",
    );
    check_modes(
        &model(
            "inertial-resistor",
            &["generator.inductance=0", "generator.capacitance=0.05"],
        ),
        &[(1.7291, 0.02242), (7.8606, 0.00553), (22.6786, 0.00928)],
        &[-1.83],
        0.006,
        "RC",
    );
    check_modes(
        &model(
            "inertial-resistor",
            &["mechanism.friction_viscous=[0.002, 0.001]"],
        ),
        &[(1.7350, 0.02408), (7.8615, 0.00561), (22.6787, 0.00928)],
        &[-1099.32],
        0.006,
        "viscous friction",
    );
    check_modes(
        &model(
            "inertia-free-resistor",
            &["mechanism.friction_coulomb=[0.001, 0]"],
        ),
        &[(2.5801, 0.06184), (10.3110, 0.02464), (23.2098, 0.01037)],
        &[-1093.87],
        0.006,
        "Coulomb friction",
    );
}

#[test]
fn gear_at_the_rest_ratio_has_the_inertia_free_dyads_modes() {
    // MODEL.md section 9: inertia-free, damped, R = 10 ohm
    let gear = model("inertia-free-resistor", &["mechanism.kind=gear"]);
    check_modes(
        &gear,
        &[(2.5788, 0.03205), (10.3152, 0.01434), (23.2102, 0.00988)],
        &[-1093.9],
        0.06,
        "gear",
    );
    let r = modal_analysis(&gear).unwrap();
    close(r.dphi1_dw, 7.5769, 1e-12, "gear ratio");
    close(r.added_mass_kg, 0.0, 0.0, "massless gear");
    for (u, b) in r.undamped.iter().zip(&r.bare_beam).take(4) {
        close(u.freq_hz, b.freq_hz, 1e-9, "undamped gear = bare beam");
    }
    // rotor and gear inertia reflect as (J_r + J_g) G^2 at the attachment
    let heavy = model(
        "inertia-free-resistor",
        &[
            "mechanism.kind=gear",
            "generator.rotor_inertia=0.02",
            "mechanism.gear_inertia=0.03",
        ],
    );
    let r = modal_analysis(&heavy).unwrap();
    close(
        r.added_mass_kg,
        0.05 * 7.5769 * 7.5769,
        1e-12,
        "reflected inertia",
    );
}

#[test]
fn energy_audit_closes_with_each_addition_alone_and_together() {
    let cases: &[(&str, &[&str])] = &[
        ("inertial-resistor", &["generator.capacitance=0.05"]),
        (
            "inertial-resistor",
            &["generator.capacitance=0.05", "generator.inductance=0"],
        ),
        (
            "inertia-free-resistor",
            &[
                "generator.resistance=2",
                "generator.inductance=0.5",
                "generator.capacitance=7.6179e-3",
            ],
        ),
        (
            "inertial-control",
            &["mechanism.friction_coulomb=[0.01, 0.005]"],
        ),
        (
            "inertia-free-control",
            &["mechanism.friction_viscous=[0.002, 0.003]"],
        ),
        (
            "inertial-resistor",
            &[
                "initial.w_attach=0",
                "excitation.kind=harmonic",
                "excitation.amplitude=1",
                "excitation.frequency=1.7",
            ],
        ),
        (
            "inertia-free-open",
            &[
                "excitation.kind=harmonic",
                "excitation.amplitude=0.5",
                "excitation.node=3",
            ],
        ),
        (
            "inertial-control",
            &[
                "generator.capacitance=0.02",
                "mechanism.friction_coulomb=[0.005, 0.002]",
                "mechanism.friction_viscous=[0.001, 0.001]",
                "excitation.kind=harmonic",
                "excitation.amplitude=0.3",
                "excitation.frequency=2.0",
            ],
        ),
        ("inertia-free-resistor", &["mechanism.kind=gear"]),
        (
            "inertial-resistor",
            &[
                "mechanism.kind=gear",
                "mechanism.gear_ratio=12",
                "generator.rotor_inertia=0.01",
                "mechanism.gear_inertia=0.02",
            ],
        ),
        (
            "inertia-free-resistor",
            &[
                "mechanism.kind=gear",
                "mechanism.gear_inertia=0.01",
                "generator.capacitance=0.01",
                "mechanism.friction_coulomb=[0.01, 0.5]",
                "excitation.kind=harmonic",
                "excitation.amplitude=0.5",
            ],
        ),
    ];
    for (name, sets) in cases {
        let run = simulate(&model(name, sets)).unwrap();
        let s = &run.summary;
        assert_eq!(s.status, Status::Ok, "{name} {sets:?}: {:?}", s.reason);
        assert!(
            s.energy_audit_residual < 1e-6,
            "{name} {sets:?}: audit {:e}",
            s.energy_audit_residual
        );
        assert!(s.friction_loss_j >= 0.0, "{name} {sets:?}: D_f < 0");
    }
}

/// The linear state-space response of w_a from the model's initial state,
/// `x(t) = exp(A t) x0`, on the output grid up to `t_end`, for the beam the
/// simulation runs on (`solver.reduction`; tests/reduction.rs holds the
/// reduced beam against the full one).
fn linear_response(m: &Model, t_end: f64) -> Vec<f64> {
    let asm = vamp::sim::run::assemble_reduced(m).unwrap();
    let sys = &asm.system;
    let n = sys.layout.n;
    let ny = 2 * n + sys.layout.electrical;
    let rest = vec![0.0; sys.layout.len];
    let a = sys.jacobian_dense(0.0, &rest).unwrap();
    let dt = m.simulation.output_step;
    let step = (a * dt).exp();
    let mut x = DVector::from_fn(ny, |i, _| asm.y0[i]);
    let u = DVector::from_vec(sys.u.clone());
    let steps = (t_end / dt).round() as usize;
    let mut w = Vec::with_capacity(steps + 1);
    for _ in 0..=steps {
        w.push(u.dot(&x.rows(0, n)));
        x = &step * x;
    }
    w
}

/// max |w_sim - w_lin| / max |w_lin| over the first `t_end` seconds.
fn linear_misfit(m: &Model, t_end: f64) -> f64 {
    let lin = linear_response(m, t_end);
    let run = simulate(m).unwrap();
    assert_eq!(run.summary.status, Status::Ok);
    let peak = lin.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    lin.iter()
        .zip(&run.series.w_attach)
        .map(|(l, s)| (l - s).abs())
        .fold(0.0, f64::max)
        / peak
}

#[test]
fn small_amplitude_runs_follow_the_linear_state_space_solution() {
    let cases: &[(&str, &[&str])] = &[
        ("inertial-resistor", &["generator.capacitance=0.05"]),
        (
            "inertial-resistor",
            &["generator.capacitance=0.05", "generator.inductance=0"],
        ),
        (
            "inertial-resistor",
            &["mechanism.friction_viscous=[0.002, 0.001]"],
        ),
        (
            "inertia-free-resistor",
            &[
                "generator.resistance=2",
                "generator.inductance=0.5",
                "generator.capacitance=7.6179e-3",
            ],
        ),
    ];
    for (name, sets) in cases {
        let misfit = |w0: f64| {
            let mut all: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            all.push(format!("initial.w_attach={w0}"));
            all.push("simulation.duration=2".into());
            linear_misfit(&model(name, &all), 2.0)
        };
        let (a, b) = (misfit(-1e-3), misfit(-2e-3));
        assert!(a < 0.05, "{name} {sets:?}: misfit {a} at 1 mm");
        // the nonlinearity is of second order: the misfit halves with the amplitude
        let ratio = b / a;
        assert!(
            (1.7..2.3).contains(&ratio),
            "{name} {sets:?}: misfit {a} at 1 mm, {b} at 2 mm (ratio {ratio})"
        );
    }
}

#[test]
fn a_gear_is_linear_so_it_follows_the_state_space_solution_at_any_amplitude() {
    for sets in [
        &["mechanism.kind=gear"][..],
        &[
            "mechanism.kind=gear",
            "generator.capacitance=0.01",
            "mechanism.gear_inertia=0.01",
            "mechanism.friction_viscous=[0.01, 0]",
            "simulation.duration=2",
        ],
    ] {
        let mut m = model("inertia-free-resistor", sets);
        m.simulation.duration = 2.0;
        let misfit = linear_misfit(&m, 2.0);
        assert!(misfit < 1e-5, "{sets:?}: misfit {misfit}");
    }
}

#[test]
fn gear_and_inertia_free_dyad_agree_in_proportion_to_the_amplitude() {
    let diff = |w0: f64| {
        let sets = [
            format!("initial.w_attach={w0}"),
            "simulation.duration=3".to_string(),
        ];
        let dyad = simulate(&model("inertia-free-resistor", &sets)).unwrap();
        let mut gsets = sets.to_vec();
        gsets.push("mechanism.kind=gear".into());
        let gear = simulate(&model("inertia-free-resistor", &gsets)).unwrap();
        let peak = dyad
            .series
            .w_attach
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        dyad.series
            .w_attach
            .iter()
            .zip(&gear.series.w_attach)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / peak
    };
    let (a, b) = (diff(-1e-3), diff(-2e-3));
    assert!(a < 0.05, "relative difference {a} at 1 mm");
    let ratio = b / a;
    assert!(
        (1.7..2.3).contains(&ratio),
        "difference {a} at 1 mm, {b} at 2 mm (ratio {ratio})"
    );
}

/// Linear steady amplitude of w_a under a unit harmonic force at `f` Hz:
/// `|u . (i W - A)^-1 b|`, b the force's column.
fn linear_frf(m: &Model, f: f64) -> f64 {
    let mut asm = assemble(m).unwrap();
    let sys = &mut asm.system;
    let n = sys.layout.n;
    let ny = 2 * n + sys.layout.electrical;
    let rest = vec![0.0; sys.layout.len];
    let a = sys.jacobian_dense(0.0, &rest).unwrap();
    let w = 2.0 * std::f64::consts::PI * f;
    let mat = DMatrix::from_fn(ny, ny, |i, j| {
        Complex::new(-a[(i, j)], if i == j { w } else { 0.0 })
    });
    // b: the right-hand side at rest when the force peaks, per newton (the
    // force's direct modal load and, through the transmission's inertia,
    // its share of the attachment force)
    let amplitude = m.excitation.amplitude;
    let mut dy = vec![0.0; sys.layout.len];
    sys.rhs(0.25 / f, &rest, &mut dy).unwrap();
    let b = DVector::from_fn(ny, |i, _| Complex::new(dy[i] / amplitude, 0.0));
    let x = mat.lu().solve(&b).unwrap();
    (0..n).map(|k| x[k] * sys.u[k]).sum::<Complex<f64>>().norm()
}

#[test]
fn small_force_steady_amplitude_matches_the_linear_frequency_response() {
    for (name, extra, f) in [
        ("inertia-free-resistor", None, 2.2),
        ("inertial-resistor", Some("generator.capacitance=0.05"), 1.7),
        ("inertial-resistor", None, 7.0),
        ("inertia-free-resistor", Some("mechanism.kind=gear"), 3.0),
    ] {
        let force = 0.01;
        let mut sets = vec![
            "initial.w_attach=0".to_string(),
            "excitation.kind=harmonic".into(),
            format!("excitation.amplitude={force}"),
            format!("excitation.frequency={f}"),
            "simulation.duration=40".into(),
            "excitation.steady_window=2".into(),
        ];
        sets.extend(extra.map(String::from));
        let m = model(name, &sets);
        let run = simulate(&m).unwrap();
        assert_eq!(run.summary.status, Status::Ok);
        assert!(run.summary.decay_rate_energy.is_none());
        assert!(run.summary.settling_time.is_none());
        let sim = run.summary.steady_amplitude_m;
        let lin = linear_frf(&m, f) * force;
        // the library's frequency response is the same solve
        let (lib, lib_current) = vamp::sim::modal::frequency_response(&m, f).unwrap();
        assert!(((lib - lin) / lin).abs() < 1e-9, "library {lib} vs {lin}");
        assert!(
            ((sim - lin) / lin).abs() < 2e-3,
            "{name} {extra:?} at {f} Hz: simulated {sim} m, linear {lin} m"
        );
        // the steady current amplitude against the linear one
        let sim_current = run.summary.steady_current_a;
        assert!(lib_current > 0.0);
        assert!(
            ((sim_current - lib_current) / lib_current).abs() < 2e-3,
            "{name} {extra:?} at {f} Hz: simulated {sim_current} A, linear {lib_current} A"
        );
        assert!(run.summary.excitation_work_j > 0.0);
    }
}

/// Natural frequencies (Hz) of the bare beam's finite-element model with the
/// attachment node's w pinned as well: assembled here from the Hermite
/// element matrices, independently of the simulator.
fn pinned_beam_frequencies(m: &Model) -> Vec<f64> {
    let b = &m.beam;
    let ne = b.elements;
    let le = b.length / ne as f64;
    let (ei, rho_a) = (b.youngs_modulus * b.second_moment, b.density * b.area);
    let nd = 2 * (ne + 1);
    let mut kk = DMatrix::<f64>::zeros(nd, nd);
    let mut mm = DMatrix::<f64>::zeros(nd, nd);
    let l = le;
    let ke = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
    ];
    let me = [
        [156.0, 22.0 * l, 54.0, -13.0 * l],
        [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
        [54.0, 13.0 * l, 156.0, -22.0 * l],
        [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
    ];
    for e in 0..ne {
        for i in 0..4 {
            for j in 0..4 {
                kk[(2 * e + i, 2 * e + j)] += ei / l.powi(3) * ke[i][j];
                mm[(2 * e + i, 2 * e + j)] += rho_a * l / 420.0 * me[i][j];
            }
        }
    }
    // pinned-pinned ends and the attachment node's w
    let fixed = [0, 2 * ne, 2 * (m.mechanism.attach_node - 1)];
    let free: Vec<usize> = (0..nd).filter(|i| !fixed.contains(i)).collect();
    let k = kk.select_rows(&free).select_columns(&free);
    let mass = mm.select_rows(&free).select_columns(&free);
    let chol = mass.cholesky().unwrap();
    let linv = chol.l().try_inverse().unwrap();
    let sym = &linv * k * linv.transpose();
    let mut f: Vec<f64> = sym
        .symmetric_eigenvalues()
        .iter()
        .map(|l| l.sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    f.sort_by(f64::total_cmp);
    f
}

#[test]
fn friction_that_locks_the_joints_makes_the_dyad_a_rigid_support() {
    for name in ["inertia-free-open", "inertial-open"] {
        let base = model::<&str>(name, &[]);
        let pinned = pinned_beam_frequencies(&base);
        let locked = model(name, &["mechanism.friction_coulomb=[1000, 1000]"]);
        let r = modal_analysis(&locked).unwrap();
        for k in 0..3 {
            let got = r.damped[k].freq_hz;
            assert!(
                ((got - pinned[k]) / pinned[k]).abs() < 1e-3,
                "{name}: mode {} at {got} Hz, pinned beam {} Hz",
                k + 1,
                pinned[k]
            );
        }
        // and far from the free beam's first frequency
        assert!((r.damped[0].freq_hz - r.bare_beam[0].freq_hz).abs() > 0.5);
    }
}

#[test]
fn the_gear_never_reaches_a_limit() {
    // far beyond what the dyad could reach
    let m = model(
        "inertia-free-resistor",
        &["mechanism.kind=gear", "initial.w_attach=-0.5"],
    );
    let run = simulate(&m).unwrap();
    let s = &run.summary;
    assert_eq!(s.status, Status::Ok);
    assert!(s.limit_time.is_none());
    assert!(s.min_reach_margin.is_infinite());
    assert!(run.series.reach_margin.iter().all(|v| v.is_infinite()));
    assert!(run.series.phi2.iter().all(|&v| v == 0.0));
    assert!(run.series.l2.iter().all(|&v| v == m.mechanism.l2));
    for (phi, w) in run.series.phi1.iter().zip(&run.series.w_attach) {
        assert!((phi - m.mechanism.gear_ratio * w).abs() < 1e-12);
    }
    let json = serde_json::to_value(s).unwrap();
    assert!(json["min_reach_margin"].is_null());
}

#[test]
fn vanishing_friction_and_force_converge_to_the_run_without_them() {
    let base = simulate(&case("inertial-control").unwrap()).unwrap();
    let peak = base
        .series
        .w_attach
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    for sets in [
        &["mechanism.friction_viscous=[1e-12, 1e-12]"][..],
        &["mechanism.friction_coulomb=[1e-12, 1e-12]"],
        &["excitation.kind=harmonic", "excitation.amplitude=1e-12"],
    ] {
        let run = simulate(&model("inertial-control", sets)).unwrap();
        assert_eq!(
            run.summary.ramp_starts.len(),
            base.summary.ramp_starts.len()
        );
        let d = base
            .series
            .w_attach
            .iter()
            .zip(&run.series.w_attach)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        // within MODEL.md's accuracy: the error norm now counts one more quadrature
        assert!(d < 1e-4 * peak, "{sets:?}: max |dw| = {d:e} m");
    }
}

#[test]
fn rating_scores_follow_their_definitions_on_the_output_grid() {
    let m = case("inertial-control").unwrap();
    let run = simulate(&m).unwrap();
    let s = &run.summary;
    let i = &run.series.current;
    let peak = i.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let rms = (i.iter().map(|v| v * v).sum::<f64>() / i.len() as f64).sqrt();
    close(s.peak_current_a, peak, 1e-15, "peak current");
    close(s.rms_current_a, rms, 1e-12, "rms current");
    // with L_t > 0 the generator's power |k I omega| is bounded by the joint speed
    assert!(
        s.peak_generator_power_w <= m.generator.k_phi * s.peak_current_a * s.peak_joint_speed_rad_s
    );
    assert!(s.peak_joint_speed_rad_s > 0.0);
    // the drive's work is the audit's W_a; its power peaks only during ramps
    assert!(s.actuator_work_j != 0.0 && s.peak_actuator_power_w > 0.0);
    let free = simulate(&case("inertial-resistor").unwrap()).unwrap();
    assert_eq!(free.summary.peak_actuator_power_w, 0.0);
    assert_eq!(free.summary.actuator_work_j, 0.0);
}

#[test]
fn vamp_frf_follows_the_linear_response_resumes_and_names_bad_keys() {
    let dir = common::tmp("frf");
    let study = dir.join("frf.toml");
    let text = "[study]\nname = \"frf\"\n[base]\ncase = \"inertial-resistor\"\n[frf]\nf_min = 1.2\nf_max = 3.0\npoints = 5\namplitude = 0.01\nsettle_s = 28.0\nwindow_s = 2.0\n";
    std::fs::write(&study, text).unwrap();
    let vamp = |args: &[&str]| {
        let (code, _, err) = common::vamp(args);
        (code, err)
    };
    let (a, b) = (dir.join("a"), dir.join("b"));
    for (out, threads, resume) in [(&a, "1", false), (&b, "2", false), (&a, "2", true)] {
        let mut args = vec![
            "frf",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
            "--quiet",
        ];
        if resume {
            args.push("--resume");
        }
        let (code, err) = vamp(&args);
        assert_eq!(code, 0, "{err}");
    }
    let read = |d: &std::path::Path| std::fs::read_to_string(d.join("frf.csv")).unwrap();
    assert_eq!(read(&a), read(&b));
    for line in read(&a).lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (sim, lin): (f64, f64) = (f[2].parse().unwrap(), f[3].parse().unwrap());
        assert!(((sim - lin) / lin).abs() < 3e-3, "{line}");
    }
    for (bad, words) in [
        ("f_max = 3.0", &["frf.f_max", "above"][..]),
        ("amplitude = 0.01", &["frf.amplitude", "non-zero"]),
        ("settle_s = 28.0", &["frf.settle_s", ">= 0"]),
    ] {
        let broken = text.replace(
            bad,
            match bad {
                "f_max = 3.0" => "f_max = 1.0",
                "amplitude = 0.01" => "amplitude = 0.0",
                _ => "settle_s = -1.0",
            },
        );
        std::fs::write(&study, broken).unwrap();
        let out = dir.join("bad");
        let (code, err) = vamp(&[
            "frf",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{err}");
        for w in words {
            assert!(err.contains(w), "`{err}` does not mention `{w}`");
        }
    }
}

/// One element of a joint-pair key can be set alone (a study variable such
/// as `mechanism.friction_coulomb[0]`), and a bad element is named.
#[test]
fn one_element_of_a_joint_pair_is_set_alone_and_a_bad_one_is_named() {
    let m = Model::default()
        .with_overrides(&[
            "mechanism.friction_coulomb=[0.002, 0.003]",
            "mechanism.friction_coulomb[0]=0.001",
        ])
        .unwrap();
    assert_eq!(m.mechanism.friction_coulomb, [0.001, 0.003]);
    let m = m.with_overrides(&["mechanism.inertia[1]=0.5"]).unwrap();
    assert_eq!(m.mechanism.inertia[1], 0.5);
    for (set, says) in [
        (
            "mechanism.friction_coulomb[2]=0.1",
            "index 2 is out of range",
        ),
        ("mechanism.l2[0]=0.2", "is not a list"),
        ("mechanism.friction_coulomb[x]=0.1", "KEY[INDEX]"),
        ("mechanism.nothing[0]=0.1", "has no list `nothing`"),
    ] {
        let e = Model::default()
            .with_overrides(&[set])
            .unwrap_err()
            .to_string();
        assert!(e.contains(says), "{set}: {e}");
    }
    // the value is still validated as a whole
    let e = Model::default()
        .with_overrides(&["mechanism.friction_coulomb[1]=-1"])
        .and_then(|m| m.validate().map(|_| m))
        .unwrap_err()
        .to_string();
    assert!(e.contains("friction_coulomb[1]"), "{e}");
}
