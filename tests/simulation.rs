//! Whole runs checked against what is known independently: the energy
//! audit, the closed constraint, convergence under tolerance refinement,
//! the exact solution of the bare beam, and the damped modal analysis.

use nalgebra::DVector;
use vamp::cases::{case, CASES};
use vamp::config::Model;
use vamp::model::beam::Beam;
use vamp::sim::{modal_analysis, simulate, Status};

fn run(model: &Model) -> vamp::Run {
    simulate(model).expect("valid model")
}

#[test]
fn energy_audit_closes_on_every_paper_case() {
    for c in CASES {
        let r = run(&case(c.name).unwrap());
        assert_eq!(r.summary.status, Status::Ok, "{}", c.name);
        assert!(
            r.summary.energy_audit_residual < 1e-6,
            "{}: audit residual {:e}",
            c.name,
            r.summary.energy_audit_residual
        );
        // losses are losses
        assert!(r.summary.structural_loss_j > 0.0);
        assert!(r.summary.joule_loss_j >= 0.0);
        if c.name.ends_with("open") {
            assert_eq!(r.summary.joule_loss_j, 0.0);
            assert!(r.series.current.iter().all(|&i| i == 0.0));
        }
        if !c.name.ends_with("control") {
            assert_eq!(r.summary.actuator_work_j, 0.0);
        }
    }
}

#[test]
fn constraint_closes_at_every_output_point() {
    // forward kinematics from the reported angles and length land on the beam
    for name in ["inertial-control", "inertia-free-control"] {
        let m = case(name).unwrap();
        let r = run(&m);
        let mech = &m.mechanism;
        let x_a = m.beam.length * (mech.attach_node - 1) as f64 / m.beam.elements as f64;
        let o = [x_a + mech.pivot_offset, mech.pivot_height];
        let s = &r.series;
        let mut worst: f64 = 0.0;
        for k in 0..s.len() {
            let (p1, p12) = (s.phi1[k], s.phi1[k] + s.phi2[k]);
            let px = o[0] + mech.l1 * p1.cos() + s.l2[k] * p12.cos();
            let py = o[1] + mech.l1 * p1.sin() + s.l2[k] * p12.sin();
            worst = worst.max((px - x_a).hypot(py - s.w_attach[k]));
        }
        assert!(worst < 1e-9, "{name}: constraint residual {worst:e} m");
    }
}

#[test]
fn tighter_tolerance_changes_w_attach_by_less_than_1e_4() {
    for name in ["inertial-control", "inertia-free-resistor", "inertial-open"] {
        let m = case(name).unwrap();
        let tight = m.with_overrides(&["solver.tolerance=1e-8"]).unwrap();
        let a = run(&m);
        let b = run(&tight);
        assert_eq!(a.series.len(), b.series.len());
        let peak = a.series.w_attach.iter().fold(0.0f64, |x, v| x.max(v.abs()));
        let dev = a
            .series
            .w_attach
            .iter()
            .zip(&b.series.w_attach)
            .fold(0.0f64, |x, (p, q)| x.max((p - q).abs()));
        assert!(
            dev < 1e-4 * peak,
            "{name}: deviation {:e} of peak {peak}",
            dev
        );
        // the refined run does more work: the tolerance is really in control
        assert!(b.summary.steps > a.summary.steps);
    }
}

/// The exact response of the bare beam released from the static deflection.
fn bare_beam_response(m: &Model, t: &[f64]) -> Vec<f64> {
    let beam = Beam::new(&m.beam).unwrap();
    let a = beam.coordinate(m.mechanism.attach_node, false).unwrap();
    let f = beam.coordinate(m.initial.force_node, false).unwrap();
    let mut load = DVector::zeros(beam.len());
    load[f] = 1.0;
    let q = beam.stiffness.clone().lu().solve(&load).unwrap();
    let q0 = &q * (m.initial.w_attach / q[a]);
    let eta0 = beam.shapes.transpose() * &beam.mass * &q0;
    let (ra, rb) = beam.rayleigh;
    t.iter()
        .map(|&t| {
            (0..beam.len())
                .map(|k| {
                    let w = beam.omega[k];
                    let zeta = (ra / w + rb * w) / 2.0;
                    let decay = zeta * w;
                    let shape = if zeta < 1.0 {
                        let wd = w * (1.0 - zeta * zeta).sqrt();
                        (-decay * t).exp() * ((wd * t).cos() + decay / wd * (wd * t).sin())
                    } else {
                        let s = w * (zeta * zeta - 1.0).sqrt();
                        let (l1, l2) = (-decay + s, -decay - s);
                        (l1 * (l2 * t).exp() - l2 * (l1 * t).exp()) / (l1 - l2)
                    };
                    beam.shapes[(a, k)] * eta0[k] * shape
                })
                .sum()
        })
        .collect()
}

#[test]
fn inertia_free_dyad_on_open_circuit_leaves_the_beam_untouched() {
    for extra in [&[][..], &["generator.joint=2", "mechanism.elbow=left"][..]] {
        let m = case("inertia-free-open")
            .unwrap()
            .with_overrides(extra)
            .unwrap();
        let r = run(&m);
        let exact = bare_beam_response(&m, &r.series.t);
        let peak = exact.iter().fold(0.0f64, |x, v| x.max(v.abs()));
        let dev = exact
            .iter()
            .zip(&r.series.w_attach)
            .fold(0.0f64, |x, (p, q)| x.max((p - q).abs()));
        assert!(dev < 1e-5 * peak, "{extra:?}: deviation {dev:e} of {peak}");
    }
}

#[test]
fn small_amplitude_runs_decay_at_the_modal_rate() {
    for name in [
        "inertial-resistor",
        "inertia-free-resistor",
        "inertial-open",
    ] {
        // 30 s: long enough that the slow open-circuit decay is fitted well
        let m = case(name)
            .unwrap()
            .with_overrides(&["initial.w_attach=-1e-4", "simulation.duration=30"])
            .unwrap();
        let modes = modal_analysis(&m).unwrap();
        let first = modes.damped[0];
        let predicted = first.damping_ratio * 2.0 * std::f64::consts::PI * first.freq_hz;
        let r = run(&m);
        let fitted = r.summary.decay_rate_envelope.unwrap();
        // the higher modes (a few per cent of the response) bias the fit slightly
        assert!(
            (fitted - predicted).abs() < 0.01 * predicted,
            "{name}: fitted {fitted} vs modal {predicted}"
        );
    }
}

#[test]
fn hard_limit_stops_the_run_with_its_time() {
    // released upwards, the beam swings down past the arms' reach
    let m = case("inertia-free-open")
        .unwrap()
        .with_overrides(&["initial.w_attach=0.02", "mechanism.l2=0.216"])
        .unwrap();
    let r = run(&m);
    assert_eq!(r.summary.status, Status::Limit);
    let t_lim = r.summary.limit_time.expect("limit time");
    assert!(t_lim > 0.05 && t_lim < 1.0, "limit at {t_lim}");
    assert!(r.series.t.last().unwrap() <= &t_lim);
    assert!((r.summary.min_reach_margin - m.simulation.limit_tolerance).abs() < 1e-9);
    assert!(r
        .series
        .reach_margin
        .iter()
        .all(|&mu| mu >= m.simulation.limit_tolerance));
    // the typed cause carries the same time and tolerance as the text
    match r.summary.cause {
        Some(vamp::Cause::Limit { time, tolerance }) => {
            assert_eq!(time, t_lim);
            assert_eq!(tolerance, m.simulation.limit_tolerance);
        }
        other => panic!("limit run with cause {other:?}"),
    }
    assert_eq!(r.summary.cause.unwrap().status(), Status::Limit);
    assert!(r.summary.reason.unwrap().contains("limit_tolerance"));
    assert!(r.summary.decay_rate_energy.unwrap().is_finite());
}

#[test]
fn exhausted_step_budget_is_reported_as_diverged() {
    let m = case("inertial-resistor")
        .unwrap()
        .with_overrides(&["solver.max_steps=50"])
        .unwrap();
    let r = run(&m);
    assert_eq!(r.summary.status, Status::Diverged);
    match r.summary.cause {
        Some(vamp::Cause::StepBudget { time, max_steps }) => {
            assert_eq!(max_steps, 50);
            // stopped where the run ended, short of the end time
            assert_eq!(time, r.summary.end_time);
            assert!(time > 0.0 && time < m.simulation.duration);
        }
        other => panic!("exhausted budget with cause {other:?}"),
    }
    assert!(r.summary.reason.unwrap().contains("max_steps"));
    assert!(r.series.t.last().unwrap() < &1.0);
}

#[test]
fn min_reach_margin_is_the_least_over_the_whole_run() {
    let r = run(&case("inertial-control").unwrap());
    let on_grid = r
        .series
        .reach_margin
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    assert!(r.summary.min_reach_margin <= on_grid);
    assert!(r.summary.min_reach_margin > on_grid - 1e-5);
}

#[test]
fn zero_inductance_and_gravity_keep_the_audit_closed() {
    for sets in [
        &["generator.inductance=0"][..],
        &["simulation.gravity=0.5", "simulation.duration=3"][..],
        &["generator.joint=2", "generator.rotor_inertia=0.002"][..],
        &[
            "beam.supports=clamped-free",
            "mechanism.attach_node=11",
            "initial.force_node=11",
            "simulation.duration=3",
        ][..],
    ] {
        let m = case("inertial-control")
            .unwrap()
            .with_overrides(sets)
            .unwrap();
        let r = run(&m);
        assert_eq!(
            r.summary.status,
            Status::Ok,
            "{sets:?}: {:?}",
            r.summary.reason
        );
        assert!(
            r.summary.energy_audit_residual < 1e-6,
            "{sets:?}: {:e}",
            r.summary.energy_audit_residual
        );
    }
}

/// A scores-only run (what a study asks for) skips the series columns no
/// score reads, and nothing else: its summary and the columns it keeps are
/// those of the full run to the last bit, on the paper cases and on runs
/// that take the other paths (the gear, a ramp under gravity to the limit,
/// a tuned circuit, friction, a harmonic force, the reduced beam).
#[test]
fn a_scores_only_run_gives_the_full_runs_summary_bit_for_bit() {
    use vamp::sim::{simulate_with, RunOptions};
    let mut models: Vec<(String, Model)> = CASES
        .iter()
        .map(|c| (c.name.to_string(), case(c.name).unwrap()))
        .collect();
    let variants: [(&str, &[&str]); 6] = [
        ("inertia-free-resistor", &["mechanism.kind=gear"]),
        ("inertial-control", &["simulation.gravity=9.81"]),
        ("inertia-free-resistor", &["generator.capacitance=0.02"]),
        (
            "inertial-resistor",
            &["mechanism.friction_coulomb=[0.002, 0.003]"],
        ),
        (
            "inertia-free-resistor",
            &[
                "excitation.kind=harmonic",
                "excitation.amplitude=0.5",
                "excitation.frequency=2.0",
                "excitation.steady_window=2",
            ],
        ),
        ("inertial-control", &["solver.reduction=\"modal\""]),
    ];
    for (base, sets) in variants {
        let m = case(base).unwrap().with_overrides(sets).unwrap();
        models.push((format!("{base} {sets:?}"), m));
    }
    let mut limit_seen = false;
    for (name, m) in &models {
        let full = simulate_with(m, RunOptions::default()).unwrap();
        let lean = simulate_with(
            m,
            RunOptions {
                scores_only: true,
                ..Default::default()
            },
        )
        .unwrap();
        let (mut a, mut b) = (full.summary.clone(), lean.summary.clone());
        a.wall_time_s = 0.0;
        b.wall_time_s = 0.0;
        assert_eq!(a, b, "{name}: summaries differ");
        limit_seen |= a.status == Status::Limit;
        let (f, l) = (&full.series, &lean.series);
        assert_eq!(f.t, l.t, "{name}");
        assert_eq!(f.w_attach, l.w_attach, "{name}");
        assert_eq!(f.current, l.current, "{name}");
        assert_eq!(f.beam_energy, l.beam_energy, "{name}");
        assert!(
            l.phi1.is_empty() && l.phi2.is_empty() && l.l2.is_empty() && l.reach_margin.is_empty()
        );
        assert_eq!(
            f.phi1.len(),
            f.len(),
            "{name}: the full run keeps every column"
        );
        // the missing columns read NaN, never a panic
        assert!(l.row(l.len() - 1)[2].is_nan());
    }
    assert!(limit_seen, "one variant should stop at the hard limit");
}

#[test]
fn the_initial_reach_margin_is_the_geometry_of_the_start() {
    // by hand: the pivot sits at (x_a + offset, height), so the reach of the
    // attachment point at (x_a, w0) is independent of x_a
    for name in ["inertial-resistor", "inertia-free-control"] {
        let m = case(name).unwrap();
        let mech = &m.mechanism;
        let r =
            (mech.pivot_offset.powi(2) + (m.initial.w_attach - mech.pivot_height).powi(2)).sqrt();
        let by_hand = (mech.l1 + mech.l2 - r).min(r - (mech.l1 - mech.l2).abs());
        let margin = vamp::sim::initial_reach_margin(&m);
        assert!(
            (margin - by_hand).abs() < 1e-12,
            "{name}: {margin} against {by_hand}"
        );
        // the run's least margin is never above its start
        let run = run(&m);
        assert!(run.summary.min_reach_margin <= margin + 1e-12);
        // at or below the hard limit the run refuses to start, naming that margin
        let l2 = mech.l2 - margin + 0.5 * m.simulation.limit_tolerance;
        let near = m.with_overrides(&[format!("mechanism.l2={l2:?}")]).unwrap();
        let at = vamp::sim::initial_reach_margin(&near);
        assert!(at > 0.0 && at < m.simulation.limit_tolerance, "{at}");
        let e = simulate(&near)
            .expect_err("a start at the hard limit")
            .to_string();
        assert!(e.contains(&format!("{at:.3e}")), "{e}");
    }
    let gear = case("inertia-free-resistor")
        .unwrap()
        .with_overrides(&["mechanism.kind=\"gear\""])
        .unwrap();
    assert_eq!(vamp::sim::initial_reach_margin(&gear), f64::INFINITY);
}
