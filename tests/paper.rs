//! The paper reproduction: the measures and claim verdicts on series whose
//! answer is known, the figures' helpers, and the claims that hold with
//! MODEL.md's defaults (a change that breaks one fails here).

use std::f64::consts::PI;
use vamp::cases::{case, CASES};
use vamp::report::paper::{case_table, readme};
use vamp::report::plot::{decimate, format_tick};
use vamp::sim::{modal_analysis, simulate, Status, TimeSeries};
use vamp::study::paper::{
    assess, asymmetry, beam_non_symmetric, decay_order, frequency_lowered, joint1_non_symmetric,
    observed_frequency, turning_points, CaseOutcome, CaseScores, Circuit, FirstMode, Mechanism,
    Turn, ASYMMETRY_THRESHOLD,
};

const DT: f64 = 1e-3;

fn grid(duration: f64) -> Vec<f64> {
    let n = (duration / DT).round() as usize;
    (0..=n).map(|k| k as f64 * DT).collect()
}

/// `-exp(-delta t) cos(2 pi f t)`: starts at its minimum, like a released beam.
fn decaying(t: &[f64], f: f64, delta: f64) -> Vec<f64> {
    t.iter()
        .map(|&s| -(-delta * s).exp() * (2.0 * PI * f * s).cos())
        .collect()
}

/// A case from plain series: `w` for the beam, `phi1` about a zero equilibrium.
fn synthetic(
    name: &str,
    mechanism: Mechanism,
    circuit: Circuit,
    t: &[f64],
    w: Vec<f64>,
    phi1: Vec<f64>,
) -> CaseOutcome {
    let n = t.len();
    CaseOutcome {
        name: name.into(),
        about: format!("synthetic {name}"),
        mechanism,
        circuit,
        series: TimeSeries {
            t: t.to_vec(),
            w_attach: w,
            phi1,
            phi2: vec![0.0; n],
            current: vec![0.0; n],
            l2: vec![0.224; n],
            beam_energy: vec![1.0; n],
            reach_margin: vec![0.004; n],
        },
        scores: CaseScores::default(),
        phi1_rest: vec![0.0; n],
        first_mode: None,
    }
}

fn with_rates(mut c: CaseOutcome, energy: f64, envelope: f64) -> CaseOutcome {
    c.scores.decay_rate_energy = Some(energy);
    c.scores.decay_rate_envelope = Some(envelope);
    c.scores.initial_energy_j = 0.2857;
    c
}

fn blank(name: &str, mechanism: Mechanism, circuit: Circuit) -> CaseOutcome {
    let t = grid(0.01);
    let z = vec![0.0; t.len()];
    synthetic(name, mechanism, circuit, &t, z.clone(), z)
}

// ---- measures on series with a known answer ----

#[test]
fn turning_points_skip_ripples_of_higher_modes() {
    let t = grid(4.0);
    // 2 Hz swing with a 5 % ripple at 41 Hz: 16 turning points, not hundreds;
    // the start is one (it moves away from it), the end is not (it never comes back)
    let x: Vec<f64> = t
        .iter()
        .map(|&s| (2.0 * PI * 2.0 * s).cos() + 0.05 * (2.0 * PI * 41.0 * s).sin())
        .collect();
    let turns = turning_points(&x, 0.05);
    assert_eq!(turns.len(), 16, "{turns:?}");
    for pair in turns.windows(2) {
        assert_ne!(pair[0].1, pair[1].1, "turns must alternate");
    }
    // the first maximum is the swing's, near t = 0, shifted by the ripple
    assert_eq!(turns[0].1, Turn::Max);
    assert!(turns[0].0 < 10, "{:?}", turns[0]);
}

#[test]
fn a_decaying_sinusoid_is_symmetric() {
    let t = grid(10.0);
    // up to the fastest decay of the paper's cases (about 1 1/s)
    for delta in [0.03, 0.5, 1.1] {
        let x = decaying(&t, 2.58, delta);
        let a = asymmetry(&t, &x, None).expect("cycles");
        assert!(a.offset.abs() < 3e-3, "delta {delta}: offset {}", a.offset);
        assert!(a.shape.abs() < 3e-3, "delta {delta}: shape {}", a.shape);
        assert!(!a.is_non_symmetric());
        assert!(a.cycles > 10);
    }
}

#[test]
fn a_shifted_centre_is_measured_in_half_ranges() {
    let t = grid(10.0);
    let x: Vec<f64> = decaying(&t, 1.7, 0.0).iter().map(|v| v + 0.1).collect();
    let a = asymmetry(&t, &x, None).unwrap();
    // the centre sits 0.1 above the rest value, the half-range is 1
    assert!((a.offset - 0.1).abs() < 2e-3, "offset {}", a.offset);
    assert!(a.offset > ASYMMETRY_THRESHOLD);
    // blind to the shift: the shape about its own centre is symmetric
    assert!(a.shape.abs() < 3e-3, "shape {}", a.shape);
    // measured against a rest series equal to the centre, it is symmetric again
    let rest = vec![0.1; t.len()];
    let b = asymmetry(&t, &x, Some(&rest)).unwrap();
    assert!(b.offset.abs() < 1e-3, "offset {}", b.offset);
}

#[test]
fn a_nonlinear_map_of_a_symmetric_swing_is_not_symmetric() {
    // phi = w + k w^2 with w = A cos: mean k A^2 / 2 over a half-range A
    let t = grid(6.0);
    let k = 0.6;
    let x: Vec<f64> = t
        .iter()
        .map(|&s| {
            let w = (2.0 * PI * 2.0 * s).cos();
            w + k * w * w
        })
        .collect();
    let a = asymmetry(&t, &x, None).unwrap();
    assert!((a.offset - k / 2.0).abs() < 5e-3, "offset {}", a.offset);
    assert!(a.is_non_symmetric());
}

#[test]
fn a_linear_beam_with_a_phase_locked_second_mode_has_no_offset() {
    // pinned-pinned: mode 2 at four times mode 1 shifts the peaks and the
    // troughs alike, which the midpoint measure reads as asymmetry
    let t = grid(10.0);
    let x: Vec<f64> = t
        .iter()
        .map(|&s| {
            let c = 2.0 * PI * 2.58 * s;
            -(c.cos() + 0.04 * (4.0 * c).cos()) * (-0.04 * s).exp()
        })
        .collect();
    let a = asymmetry(&t, &x, None).unwrap();
    assert!(a.offset.abs() < 2e-3, "offset {}", a.offset);
    assert!(a.shape.abs() > ASYMMETRY_THRESHOLD, "shape {}", a.shape);
}

#[test]
fn no_cycle_no_measure() {
    let t = grid(1.0);
    assert!(asymmetry(&t, &vec![0.3; t.len()], None).is_none());
    let ramp: Vec<f64> = t.clone();
    assert!(asymmetry(&t, &ramp, None).is_none());
}

#[test]
fn observed_frequency_of_a_decaying_sinusoid() {
    let t = grid(10.0);
    let f = observed_frequency(&t, &decaying(&t, 2.58, 0.3)).unwrap();
    assert!((f - 2.58).abs() < 0.005, "{f}");
}

// ---- claim verdicts from known numbers ----

#[test]
fn decay_order_holds_when_rates_grow() {
    let m = Mechanism::InertiaFree;
    let o = with_rates(blank("o", m, Circuit::Open), 0.08, 0.07);
    let r = with_rates(blank("r", m, Circuit::Resistor), 0.52, 0.52);
    let c = with_rates(blank("c", m, Circuit::Control), 1.04, 0.93);
    let claim = decay_order(m, &o, &r, &c, None);
    assert!(claim.holds);
    assert!(claim.reason.is_none());
    assert_eq!(claim.id, "decay-order-inertia-free");
    assert!(
        claim
            .evidence
            .contains("open 0.0800 < resistor 0.5200 < control 1.0400"),
        "{}",
        claim.evidence
    );
}

#[test]
fn decay_order_fails_on_the_control_and_blames_the_actuator_work() {
    let m = Mechanism::Inertial;
    let o = with_rates(blank("o", m, Circuit::Open), 0.033, 0.033);
    let mut r = with_rates(blank("r", m, Circuit::Resistor), 0.250, 0.250);
    r.scores.joule_loss_j = 0.2454;
    r.scores.structural_loss_j = 0.0383;
    r.scores.min_reach_margin = 0.004;
    let mut c = with_rates(blank("c", m, Circuit::Control), 0.169, 0.172);
    c.scores.joule_loss_j = 0.2896;
    c.scores.structural_loss_j = 0.0403;
    c.scores.actuator_work_j = 0.0577;
    c.scores.ramp_starts = vec![3.93, 4.54];
    c.scores.min_reach_margin = 0.0027;
    let mut other = blank("free-c", Mechanism::InertiaFree, Circuit::Control);
    other.scores.actuator_work_j = 0.0084;
    other.scores.initial_energy_j = 0.2857;
    let claim = decay_order(m, &o, &r, &c, Some(&other));
    assert!(!claim.holds);
    assert!(
        claim.evidence.contains("resistor 0.2500 > control 0.1690"),
        "{}",
        claim.evidence
    );
    let why = claim.reason.expect("a reason");
    assert!(why.contains("W_a = 0.0577 J"), "{why}");
    assert!(why.contains("+0.0442 J"), "{why}");
    assert!(why.contains("2 ramps from t = 3.930 s"), "{why}");
    assert!(why.contains("0.0084 J"), "{why}");
}

#[test]
fn decay_order_reasons_follow_the_numbers() {
    let m = Mechanism::Inertial;
    let o = with_rates(blank("o", m, Circuit::Open), 0.033, 0.033);
    let r = with_rates(blank("r", m, Circuit::Resistor), 0.25, 0.25);
    // no ramp at all
    let c = with_rates(blank("c", m, Circuit::Control), 0.25, 0.25);
    let why = decay_order(m, &o, &r, &c, None).reason.unwrap();
    assert!(why.contains("never shortened"), "{why}");
    // stopped at the hard limit
    let mut c = with_rates(blank("c", m, Circuit::Control), 0.1, 0.1);
    c.scores.status = Status::Limit;
    c.scores.limit_time = Some(7.7);
    let why = decay_order(m, &o, &r, &c, None).reason.unwrap();
    assert!(why.contains("limit at t = 7.700 s"), "{why}");
    // the resistor no better than the open circuit
    let o = with_rates(blank("o", m, Circuit::Open), 0.3, 0.3);
    let c = with_rates(blank("c", m, Circuit::Control), 0.4, 0.4);
    let claim = decay_order(m, &o, &r, &c, None);
    assert!(!claim.holds);
    assert!(claim.reason.unwrap().contains("open circuit"));
    // a missing rate never holds
    let mut c = with_rates(blank("c", m, Circuit::Control), 0.4, 0.4);
    c.scores.decay_rate_energy = None;
    assert!(!decay_order(m, &o, &r, &c, None).holds);
}

#[test]
fn frequency_claim_compares_modes_and_runs() {
    let t = grid(6.0);
    let mut free = synthetic(
        "free",
        Mechanism::InertiaFree,
        Circuit::Resistor,
        &t,
        decaying(&t, 2.58, 0.5),
        vec![0.0; t.len()],
    );
    free.first_mode = Some(FirstMode {
        freq_hz: 2.5788,
        damping_ratio: 0.032,
    });
    let mut inertial = synthetic(
        "inertial",
        Mechanism::Inertial,
        Circuit::Resistor,
        &t,
        decaying(&t, 1.73, 0.25),
        vec![0.0; t.len()],
    );
    inertial.first_mode = Some(FirstMode {
        freq_hz: 1.7350,
        damping_ratio: 0.023,
    });
    let claim = frequency_lowered(&[(&free, &inertial)]);
    assert!(claim.holds, "{}", claim.evidence);
    assert!(claim.evidence.contains("resistor 2.5788 -> 1.7350 Hz"));
    // the other way round it fails
    assert!(!frequency_lowered(&[(&inertial, &free)]).holds);
    // and nothing to compare decides nothing
    assert!(!frequency_lowered(&[]).holds);
}

fn family(mechanism: Mechanism, w_shift: f64, phi_shift: f64) -> Vec<CaseOutcome> {
    let t = grid(8.0);
    Circuit::ALL
        .iter()
        .map(|&c| {
            let base = decaying(&t, 2.0, 0.3);
            synthetic(
                &format!("{}-{}", mechanism.label(), c.label()),
                mechanism,
                c,
                &t,
                base.iter().map(|v| 0.02 * v + 0.02 * w_shift).collect(),
                base.iter().map(|v| 0.15 * v + 0.15 * phi_shift).collect(),
            )
        })
        .collect()
}

#[test]
fn joint1_claim_reads_the_offset_of_every_case() {
    let mut cases = family(Mechanism::InertiaFree, 0.0, -0.1);
    cases.extend(family(Mechanism::Inertial, 0.0, -0.2));
    let claim = joint1_non_symmetric(&cases);
    assert!(claim.holds, "{}", claim.evidence);
    // one symmetric case breaks it
    cases[4] = family(Mechanism::Inertial, 0.0, 0.0).remove(1);
    let claim = joint1_non_symmetric(&cases);
    assert!(!claim.holds);
    assert!(claim.reason.unwrap().contains("inertial-resistor"));
}

#[test]
fn beam_claim_needs_the_inertial_offset_and_the_inertia_free_symmetry() {
    let mut cases = family(Mechanism::InertiaFree, 0.0, -0.1);
    cases.extend(family(Mechanism::Inertial, -0.1, -0.2));
    let claim = beam_non_symmetric(&cases);
    assert!(claim.holds, "{}", claim.evidence);
    assert!(claim.evidence.contains("below its rest position"));
    // an inertia-free beam that is just as shifted: no effect of the inertia
    let mut shifted = family(Mechanism::InertiaFree, -0.1, -0.1);
    shifted.extend(family(Mechanism::Inertial, -0.1, -0.2));
    assert!(!beam_non_symmetric(&shifted).holds);
    // a symmetric inertial beam
    let mut flat = family(Mechanism::InertiaFree, 0.0, -0.1);
    flat.extend(family(Mechanism::Inertial, 0.0, -0.2));
    assert!(!beam_non_symmetric(&flat).holds);
}

#[test]
fn table_and_readme_carry_the_numbers() {
    let mut cases = family(Mechanism::InertiaFree, 0.0, -0.1);
    cases.extend(family(Mechanism::Inertial, -0.1, -0.2));
    for (i, c) in cases.iter_mut().enumerate() {
        c.scores.decay_rate_energy = Some(0.1 * (i + 1) as f64);
        c.scores.decay_rate_envelope = Some(0.1 * (i + 1) as f64);
    }
    cases[5].scores.status = Status::Limit;
    cases[5].scores.limit_time = Some(7.5);
    let table = case_table(&cases);
    assert_eq!(table.lines().count(), 2 + cases.len());
    assert!(table.contains("| inertial-control | limit at 7.500 s | 0.6000 |"));
    let claims = assess(&cases);
    assert_eq!(claims.len(), 5);
    let text = readme(&cases, &claims, &[], "figures/overview");
    assert!(text.contains("](figures/overview.png)"));
    assert!(text.contains("cargo run --release -- paper --out results/paper"));
    assert!(text.contains(&table));
    for c in &claims {
        assert!(text.contains(&c.evidence));
    }
}

// ---- figure helpers ----

#[test]
fn decimation_keeps_every_peak() {
    let t = grid(10.0);
    let x = decaying(&t, 7.0, 0.2);
    let thin = decimate(&t, &x, 500);
    assert!(thin.len() <= 1002);
    let max = |v: &mut dyn Iterator<Item = f64>| v.fold(f64::NEG_INFINITY, f64::max);
    let min = |v: &mut dyn Iterator<Item = f64>| v.fold(f64::INFINITY, f64::min);
    assert_eq!(
        max(&mut thin.iter().map(|p| p.1)),
        max(&mut x.iter().copied())
    );
    assert_eq!(
        min(&mut thin.iter().map(|p| p.1)),
        min(&mut x.iter().copied())
    );
    assert_eq!(thin[0].0, 0.0);
    assert_eq!(thin.last().unwrap().0, t[t.len() - 1]);
    assert!(thin.windows(2).all(|p| p[0].0 < p[1].0));
}

#[test]
fn tick_labels() {
    assert_eq!(format_tick(-2.8e-17, 0.4), "0");
    assert_eq!(format_tick(0.15, 0.4), "0.15");
    assert_eq!(format_tick(-20.0, 40.0), "\u{2212}20");
    assert_eq!(format_tick(2.5, 10.0), "2.5");
}

#[test]
fn initial_shape_is_a_static_deflection_under_one_force() {
    let model = vamp::Model::default();
    let shape = vamp::report::shape::initial_shape(&model, 8).unwrap();
    let a = model.mechanism.attach_node - 1;
    assert!((shape.node_w[a] - model.initial.w_attach).abs() < 1e-12);
    assert_eq!(shape.node_w[0], 0.0);
    assert_eq!(shape.node_w[shape.node_w.len() - 1], 0.0);
    // K q has one non-zero entry: the force at the force node
    let asm = vamp::sim::run::assemble(&model).unwrap();
    let beam = &asm.beam;
    let n = beam.len();
    let q: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|k| beam.shapes[(i, k)] * asm.y0[k]).sum())
        .collect();
    let f: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|j| beam.stiffness[(i, j)] * q[j]).sum())
        .collect();
    let at = beam.coordinate(model.initial.force_node, false).unwrap();
    let scale = f[at].abs();
    assert!(f[at] < 0.0, "the force pushes down");
    for (i, v) in f.iter().enumerate() {
        if i != at {
            assert!(v.abs() < 1e-9 * scale, "load {v} at coordinate {i}");
        }
    }
    // the curve passes through the nodes
    for (x, w) in shape.node_x.iter().zip(&shape.node_w) {
        let k = shape.x.iter().position(|v| (v - x).abs() < 1e-12).unwrap();
        assert!((shape.w[k] - w).abs() < 1e-15);
    }
}

// ---- the paper's cases with MODEL.md's defaults ----

fn paper_outcomes() -> Vec<CaseOutcome> {
    CASES
        .iter()
        .map(|c| {
            let model = case(c.name).unwrap();
            let run = simulate(&model).unwrap();
            let modes = modal_analysis(&model).unwrap();
            vamp::study::paper::outcome(c, &model, &run, &modes)
        })
        .collect()
}

#[test]
fn the_claims_that_hold_with_the_defaults_keep_holding() {
    let cases = paper_outcomes();
    let claims = assess(&cases);
    let ids: Vec<&str> = claims.iter().map(|c| c.id).collect();
    assert_eq!(
        ids,
        [
            "decay-order-inertia-free",
            "decay-order-inertial",
            "inertial-lowers-frequency",
            "joint1-non-symmetric",
            "inertial-beam-non-symmetric"
        ]
    );
    for c in &claims {
        if c.id != "decay-order-inertial" {
            assert!(c.holds, "{}: {} ({:?})", c.id, c.evidence, c.reason);
        }
        // a verdict that fails always says why
        assert_eq!(c.holds, c.reason.is_none(), "{}", c.id);
    }
    // the README's statement about the linear beam's own offset
    let free_open = &cases[0];
    assert_eq!(
        (free_open.mechanism, free_open.circuit),
        (Mechanism::InertiaFree, Circuit::Open)
    );
    assert!(free_open.beam_asymmetry().unwrap().offset.abs() < 3e-3);
}

#[test]
fn the_inertial_control_verdict_is_explained_by_the_audit() {
    let cases = paper_outcomes();
    let claim = assess(&cases)
        .into_iter()
        .find(|c| c.id == "decay-order-inertial")
        .unwrap();
    let r = &cases[4].scores;
    let c = &cases[5].scores;
    let holds = r.decay_rate_energy.unwrap() < c.decay_rate_energy.unwrap()
        && cases[3].scores.decay_rate_energy.unwrap() < r.decay_rate_energy.unwrap();
    assert_eq!(claim.holds, holds);
    if !claim.holds {
        let why = claim.reason.unwrap();
        if c.actuator_work_j > c.joule_loss_j - r.joule_loss_j {
            assert!(
                why.contains(&format!("W_a = {:.4} J", c.actuator_work_j)),
                "{why}"
            );
        }
    }
}

#[test]
fn vamp_paper_writes_results_figures_and_readme() {
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("vamp-paper-test");
    let _ = std::fs::remove_dir_all(&out);
    let run = vamp::study::paper::run(&()).unwrap();
    vamp::report::paper::write(&out, &run).unwrap();
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("figures/overview.png"));
    for c in CASES {
        for f in ["timeseries.csv", "summary.json", "model.toml"] {
            assert!(out.join(c.name).join(f).is_file(), "{}/{f}", c.name);
        }
        assert!(readme.contains(&format!("| {} |", c.name)));
    }
    let figures = out.join("figures");
    let mut n = 0;
    for entry in std::fs::read_dir(&figures).unwrap() {
        let path = entry.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        match path.extension().and_then(|e| e.to_str()) {
            Some("png") => {
                assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
                n += 1;
            }
            Some("svg") => {
                let text = String::from_utf8(bytes).unwrap();
                assert!(
                    text.contains("<svg")
                        && (text.contains("time t (s)")
                            || text.contains("position along the beam")),
                    "{}",
                    path.display()
                );
            }
            _ => {}
        }
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        assert!(
            readme.contains(&format!("figures/{stem}.png")),
            "{stem} not listed"
        );
    }
    assert_eq!(n, 10, "Figs. 7-15 and the overview");
    std::fs::remove_dir_all(&out).unwrap();
}
