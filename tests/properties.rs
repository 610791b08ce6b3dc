//! Property tests over the whole model: random valid configurations drawn
//! across every key of MODEL.md sections 1-9 never panic and always report
//! the truth (a documented status, an `ok` run that stayed clear of the
//! limit, a closed energy audit, a closed constraint); and the study and
//! model readers answer arbitrary text and arbitrary TOML with an error,
//! never a panic.

use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed};
use vamp::config::Model;
use vamp::sim::simulate;
use vamp::Status;

/// The beam's supports, as MODEL.md names them.
const SUPPORTS: [&str; 4] = [
    "pinned-pinned",
    "clamped-clamped",
    "clamped-pinned",
    "clamped-free",
];

/// A valid model drawn across MODEL.md's keys, as `--set` overrides.
/// Geometry is drawn so that the arms reach the initial position, with a
/// rest reach margin from 1 mm to 30 mm; runs are 0.3-1 s long.
fn model() -> impl Strategy<Value = Vec<String>> {
    let beam = (
        0.6f64..1.6,     // length
        2usize..=14,     // elements
        -3.5f64..-2.5,   // log10 area
        -8.5f64..-7.5,   // log10 second_moment
        2.0e3f64..1.2e4, // density
        8.7f64..10.5,    // log10 youngs_modulus
        0usize..4,       // supports
        0.0f64..0.1,     // damping_ratio
    );
    let mechanism = (
        0.0f64..1.0,    // attach node (fraction of the free nodes)
        0.3f64..0.5,    // pivot_height
        -0.05f64..0.05, // pivot_offset
        0.15f64..0.25,  // l1
        -3.0f64..-1.5,  // log10 rest reach margin
        prop_oneof![Just((0.0, 0.0)), (0.0f64..2.0, 0.0f64..2.0)], // mass (0: inertia-free)
        prop_oneof![Just((0.0, 0.0)), (0.0f64..0.1, 0.0f64..0.1)], // inertia
        (0.0f64..0.2, 0.0f64..0.2), // com
        any::<bool>(),  // elbow right
        (0.0f64..1.0, 0.002f64..0.03), // force node fraction, |w_attach|
    );
    let generator = (
        any::<bool>(),                                          // joint 1
        0.0f64..2.0,                                            // k_phi
        0.0f64..2.0,                                            // internal_resistance
        prop_oneof![Just(0.0), 1e-3f64..0.05],                  // inductance
        prop_oneof![Just(None), (-1.0f64..2.0).prop_map(Some)], // log10 resistance or open
        prop_oneof![Just(0.0), 0.0f64..1e-3],                   // rotor_inertia
    );
    let controller = (
        any::<bool>(), // range-threshold
        0.02f64..1.0,  // threshold
        5e-4f64..5e-3, // step
        2e-3f64..5e-2, // rate
        0.0f64..3e-3,  // margin
        0.0f64..0.03,  // l2 - l2_min
    );
    let run = (
        0.3f64..1.0,                            // duration
        prop_oneof![Just(1e-3), 5e-4f64..5e-3], // output_step
        0.0f64..5e-4,                           // limit_tolerance
        prop_oneof![Just(0.0), Just(9.81)],     // gravity
        any::<bool>(),                          // w_attach downwards (towards the singularity)
    );
    // MODEL.md sections 10 and 11: capacitor, friction, harmonic force, gear
    let extensions = (
        prop_oneof![Just(None), (-3.0f64..0.0).prop_map(Some)], // log10 capacitance
        prop_oneof![Just((0.0, 0.0)), (0.0f64..0.05, 0.0f64..0.05)], // Coulomb
        prop_oneof![Just((0.0, 0.0)), (0.0f64..0.01, 0.0f64..0.01)], // viscous
        0.005f64..0.1,                                          // smoothing
        prop_oneof![
            Just(None),
            (0.0f64..1.0, -2.0f64..2.0, 0.5f64..20.0, 0.1f64..1.0).prop_map(Some)
        ],
        prop_oneof![Just(None), (1.0f64..20.0, 0.0f64..1e-3).prop_map(Some)], // gear ratio, inertia
    );
    (beam, mechanism, generator, controller, run, extensions).prop_map(|(b, m, g, c, r, x)| {
        let elements = b.1;
        let supports = SUPPORTS[b.6];
        // nodes whose w can move: 2..=elements, and the last one too when it is free
        let last_free = supports == "clamped-free";
        let movable = elements - 1 + usize::from(last_free);
        let node = |f: f64| 2 + ((f * movable as f64) as usize).min(movable - 1);
        let w_attach = if r.4 { -m.9 .1 } else { m.9 .1 };
        // the rest reach |P - O| and an l2 that leaves the drawn margin
        let reach = (m.2 * m.2 + (m.1 - w_attach).powi(2)).sqrt();
        let margin = 10f64.powf(m.4);
        let l2 = reach + margin - m.3;
        let mut sets = vec![
            format!("beam.length={:?}", b.0),
            format!("beam.elements={elements}"),
            format!("beam.area={:?}", 10f64.powf(b.2)),
            format!("beam.second_moment={:?}", 10f64.powf(b.3)),
            format!("beam.density={:?}", b.4),
            format!("beam.youngs_modulus={:?}", 10f64.powf(b.5)),
            format!("beam.supports={supports}"),
            format!("beam.damping_ratio={:?}", b.7),
            format!("mechanism.attach_node={}", node(m.0)),
            format!("mechanism.pivot_height={:?}", m.1),
            format!("mechanism.pivot_offset={:?}", m.2),
            format!("mechanism.l1={:?}", m.3),
            format!("mechanism.l2={l2:?}"),
            format!("mechanism.mass=[{:?}, {:?}]", m.5 .0, m.5 .1),
            format!("mechanism.inertia=[{:?}, {:?}]", m.6 .0, m.6 .1),
            format!("mechanism.com=[{:?}, {:?}]", m.7 .0, m.7 .1),
            format!("mechanism.elbow={}", if m.8 { "right" } else { "left" }),
            format!("generator.joint={}", if g.0 { 1 } else { 2 }),
            format!("generator.k_phi={:?}", g.1),
            format!("generator.internal_resistance={:?}", g.2),
            format!("generator.inductance={:?}", g.3),
            match g.4 {
                Some(lr) => format!("generator.resistance={:?}", 10f64.powf(lr)),
                None => "generator.resistance=open".into(),
            },
            format!("generator.rotor_inertia={:?}", g.5),
            format!("initial.force_node={}", node(m.9 .0)),
            format!("initial.w_attach={w_attach:?}"),
            format!("simulation.duration={:?}", r.0),
            format!("simulation.output_step={:?}", r.1),
            format!("simulation.limit_tolerance={:?}", r.2),
            format!("simulation.gravity={:?}", r.3),
        ];
        if let Some(lc) = x.0 {
            sets.push(format!("generator.capacitance={:?}", 10f64.powf(lc)));
        }
        sets.extend([
            format!("mechanism.friction_coulomb=[{:?}, {:?}]", x.1 .0, x.1 .1),
            format!("mechanism.friction_viscous=[{:?}, {:?}]", x.2 .0, x.2 .1),
            format!("mechanism.friction_smoothing={:?}", x.3),
        ]);
        if let Some((nf, amp, f, win)) = x.4 {
            sets.extend([
                "excitation.kind=harmonic".to_string(),
                format!("excitation.node={}", node(nf)),
                format!("excitation.amplitude={amp:?}"),
                format!("excitation.frequency={f:?}"),
                format!("excitation.steady_window={:?}", win * r.0),
            ]);
        }
        if let Some((ratio, inertia)) = x.5 {
            sets.extend([
                "mechanism.kind=gear".to_string(),
                format!("mechanism.gear_ratio={ratio:?}"),
                format!("mechanism.gear_inertia={inertia:?}"),
            ]);
            return sets;
        }
        if c.0 {
            sets.extend([
                "controller.kind=range-threshold".to_string(),
                format!("controller.threshold={:?}", c.1),
                format!("controller.step={:?}", c.2),
                format!("controller.rate={:?}", c.3),
                format!("controller.margin={:?}", c.4),
                format!("controller.l2_min={:?}", (l2 - c.5).max(c.2 * 1.01)),
            ]);
        }
        sets
    })
}

/// Proptest's settings: `cases` cases from a fixed seed (so that CI is
/// repeatable; `PROPTEST_RNG_SEED=N` explores another), failures kept in
/// tests/proptest-regressions/properties.txt and replayed first.
fn config(cases: u32) -> Config {
    let seed = std::env::var("PROPTEST_RNG_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_261_216);
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "tests/proptest-regressions/properties.txt",
        ))),
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config(48))]

    #[test]
    fn every_valid_model_runs_to_a_truthful_status(sets in model()) {
        let m = Model::default().with_overrides(&sets);
        prop_assert!(m.is_ok(), "{sets:?}: {m:?}");
        let m = m.unwrap();
        prop_assert!(m.validate().is_ok(), "{sets:?}: {:?}", m.validate());
        // a setup the simulator refuses (say, a beam too soft to hold the
        // start) is an error with a reason; anything else must be a run
        let run = match simulate(&m) {
            Ok(r) => r,
            Err(e) => {
                prop_assert!(!e.to_string().is_empty());
                return Ok(());
            }
        };
        let s = &run.summary;
        prop_assert!(
            matches!(s.status, Status::Ok | Status::Limit | Status::Diverged),
            "{sets:?}: status {:?} without a wall-clock limit", s.status
        );
        match s.status {
            Status::Ok => {
                prop_assert!(
                    s.min_reach_margin >= m.simulation.limit_tolerance,
                    "{sets:?}: ok with min_reach_margin {} below the tolerance {}",
                    s.min_reach_margin, m.simulation.limit_tolerance
                );
                // MODEL.md's bound on the audit: a run that misses it at
                // the default tolerance is refined by the simulator, and
                // one that still misses is not ok
                prop_assert!(
                    s.energy_audit_residual < 1e-6,
                    "{sets:?}: ok with an energy audit of {} of E(0)", s.energy_audit_residual
                );
                prop_assert!(s.solver_tolerance <= m.solver.tolerance);
                prop_assert!(s.limit_time.is_none());
            }
            Status::Limit => {
                let t = s.limit_time;
                prop_assert!(t.is_some_and(|t| t > 0.0 && t <= m.simulation.duration), "{sets:?}: {t:?}");
            }
            _ => prop_assert!(s.reason.is_some(), "{sets:?}: {:?} without a reason", s.status),
        }
        if m.is_gear() {
            // no hard limit, and the shaft turns at G w_a
            prop_assert!(s.status != Status::Limit, "{sets:?}: a gear reported a limit");
            for k in 0..run.series.len() {
                let (p, w) = (run.series.phi1[k], run.series.w_attach[k]);
                prop_assert!((p - m.mechanism.gear_ratio * w).abs() <= 1e-12 * (1.0 + p.abs()));
            }
            return Ok(());
        }
        // the closed-form kinematics closes the loop at every output point
        let mech = &m.mechanism;
        let ts = &run.series;
        for k in 0..ts.len() {
            let (p1, p12) = (ts.phi1[k], ts.phi1[k] + ts.phi2[k]);
            let rx = mech.pivot_offset + mech.l1 * p1.cos() + ts.l2[k] * p12.cos();
            let ry = mech.pivot_height + mech.l1 * p1.sin() + ts.l2[k] * p12.sin() - ts.w_attach[k];
            let r = rx.hypot(ry);
            prop_assert!(r < 1e-9, "{sets:?}: constraint residual {r} m at t = {}", ts.t[k]);
        }
    }
}

/// The model the property test found (shrunk by hand to the keys that
/// matter for it): gravity on, heavy structural damping, a two-element beam,
/// a massless dyad with rotational inertia, control ramps. At the default
/// solver.tolerance (1e-7) its energy audit is 1.1e-6 of E(0), above
/// MODEL.md's 1e-6; E(0) counts the weight's potential from the released
/// state, so it is small against the energy exchanged. Integration error,
/// not bookkeeping: each 10x tighter tolerance shrinks it about tenfold.
const AUDIT_CASE: &[&str] = &[
    "beam.length=1.4651066586497907",
    "beam.elements=2",
    "beam.area=0.0005045690571314591",
    "beam.second_moment=1.250491793374733e-8",
    "beam.density=10361.855097792062",
    "beam.youngs_modulus=23629715612.028374",
    "beam.damping_ratio=0.09946861974087882",
    "mechanism.attach_node=2",
    "mechanism.pivot_height=0.4089420937446136",
    "mechanism.l1=0.15",
    "mechanism.l2=0.30136999635828765",
    "mechanism.mass=[0.0, 0.0]",
    "mechanism.inertia=[0.009703453135834959, 0.0027974555261393594]",
    "mechanism.com=[0.0, 0.0]",
    "mechanism.elbow=left",
    "generator.joint=2",
    "generator.k_phi=0.0",
    "generator.internal_resistance=0.0",
    "generator.resistance=open",
    "generator.inductance=0.0",
    "generator.rotor_inertia=0.0007558536100265854",
    "initial.force_node=2",
    "initial.w_attach=-0.025366317804342505",
    "simulation.duration=0.7260791947763852",
    "simulation.limit_tolerance=0.0",
    "simulation.gravity=9.81",
    "controller.kind=range-threshold",
    "controller.threshold=0.6451704705813458",
    "controller.step=0.003401109047747777",
    "controller.rate=0.030684522719057472",
    "controller.margin=0.0",
    "controller.l2_min=0.2756077698859032",
];

/// The audit of a model at a given tolerance, as the integration leaves
/// it (no refinement).
fn raw_audit(sets: &[&str], tolerance: f64) -> f64 {
    let m = Model::default()
        .with_overrides(sets)
        .unwrap()
        .with_overrides(&[
            format!("solver.tolerance={tolerance:?}"),
            "solver.audit_refinements=0".to_string(),
        ])
        .unwrap();
    m.validate().unwrap();
    simulate(&m).unwrap().summary.energy_audit_residual
}

fn audit_at(tolerance: f64) -> f64 {
    raw_audit(AUDIT_CASE, tolerance)
}

#[test]
fn the_audit_gap_of_the_regression_case_is_integration_error() {
    let (a, b, c) = (audit_at(1e-7), audit_at(1e-8), audit_at(1e-9));
    assert!(b < 1e-6, "not closed at a 10x tighter tolerance: {b:e}");
    assert!(
        a > 5.0 * b && b > 5.0 * c,
        "audit {a:e}, {b:e}, {c:e} does not converge"
    );
}

/// MODEL.md's audit bound at the default tolerance on the regression case:
/// met since the error allowance follows |E(0)| where gravity makes it
/// smaller than the beam's E_b(0) (it was 1.1e-6 on the E_b(0) scale).
#[test]
fn the_regression_case_meets_the_audit_bound_at_the_default_tolerance() {
    let a = audit_at(Model::default().solver.tolerance);
    assert!(a < 1e-6, "energy audit {a:e} of E(0)");
}

/// The property test's case without gravity: a massless dyad with inertia,
/// a 0.02 rad threshold and ramps whose actuator puts in 3.6 E(0). The
/// per-step allowance is on the E(0) scale, so the audit, which sums the
/// local errors over the run, misses 1e-6 at the default tolerance
/// (1.3e-6).
const RAMP_CASE: &[&str] = &[
    "beam.length=1.1679467023429817",
    "beam.area=0.0013432269337904216",
    "beam.second_moment=1.3907471558213499e-8",
    "beam.density=4378.228393496113",
    "beam.youngs_modulus=13057563363.73778",
    "beam.supports=clamped-free",
    "beam.damping_ratio=0.08005711590007274",
    "mechanism.attach_node=7",
    "mechanism.pivot_height=0.3",
    "mechanism.l1=0.227965164943759",
    "mechanism.l2=0.08593691838442985",
    "mechanism.mass=[0.0, 0.0]",
    "mechanism.inertia=[0.0, 0.09295446928858218]",
    "mechanism.com=[0.0, 0.0]",
    "mechanism.elbow=left",
    "generator.k_phi=0.0",
    "generator.internal_resistance=0.0",
    "generator.inductance=0.0",
    "generator.resistance=open",
    "initial.force_node=11",
    "initial.w_attach=0.002",
    "simulation.duration=0.3",
    "simulation.limit_tolerance=0.0",
    "controller.kind=range-threshold",
    "controller.threshold=0.02",
    "controller.step=0.001850361176332055",
    "controller.rate=0.030070759034535478",
    "controller.margin=0.0",
    "controller.l2_min=0.08207761316242397",
];

/// The simulator holds its audit to MODEL.md's bound by refining: the ramp
/// case misses at the default tolerance without refinement, converges as
/// the tolerance shrinks, and the default run (with refinement) is ok at a
/// 10x tighter tolerance with the bound met. Without refinement the miss is
/// a diverged run that says why, never an ok one.
#[test]
fn a_run_that_misses_the_audit_bound_is_refined_or_not_ok() {
    let tol = Model::default().solver.tolerance;
    let (a, b) = (raw_audit(RAMP_CASE, tol), raw_audit(RAMP_CASE, tol / 10.0));
    assert!(a > 1e-6, "the case no longer misses the bound: {a:e}");
    assert!(b < 0.5 * a && b < 1e-6, "audit {a:e}, then {b:e}");

    let m = Model::default().with_overrides(RAMP_CASE).unwrap();
    let s = simulate(&m).unwrap().summary;
    assert_eq!(s.status, Status::Ok, "{:?}", s.reason);
    assert!(s.energy_audit_residual < 1e-6);
    assert_eq!(s.solver_tolerance, tol / 10.0);

    let once = m.with_overrides(&["solver.audit_refinements=0"]).unwrap();
    let s = simulate(&once).unwrap().summary;
    assert_eq!(s.status, Status::Diverged);
    match s.cause {
        Some(vamp::Cause::AuditMiss {
            residual,
            tolerance,
            refinements,
        }) => {
            assert_eq!(residual, s.energy_audit_residual);
            assert_eq!((tolerance, refinements), (tol, 0));
        }
        other => panic!("audit miss with cause {other:?}"),
    }
    let why = s.reason.unwrap();
    assert!(
        why.contains("energy audit") && why.contains("solver.tolerance"),
        "{why}"
    );

    // a run that meets the bound is not repeated
    let paper = simulate(&Model::default()).unwrap().summary;
    assert_eq!(paper.solver_tolerance, tol);
}

/// Arbitrary TOML, its keys drawn mostly from the names the readers know so
/// that the text gets past the first table.
fn toml_value() -> impl Strategy<Value = toml::Value> {
    let names = prop_oneof![
        Just("study"),
        Just("base"),
        Just("variable"),
        Just("objective"),
        Just("constraint"),
        Just("optimiser"),
        Just("evaluation"),
        Just("case"),
        Just("set"),
        Just("model"),
        Just("key"),
        Just("min"),
        Just("max"),
        Just("log"),
        Just("score"),
        Just("name"),
        Just("seed"),
        Just("budget"),
        Just("method"),
        Just("beam"),
        Just("length"),
        Just("mechanism"),
        Just("l2"),
        Just("generator"),
        Just("resistance"),
        Just("solver"),
        Just("tolerance"),
        Just("simulation"),
        Just("duration"),
        Just("variant"),
        Just("mechanisms"),
        Just("tuning"),
        Just("reoptimise"),
        Just("sensitivity"),
        Just("comparison"),
        Just("match"),
        Just("robust"),
        Just("particles"),
        Just("x"),
    ]
    .prop_map(String::from);
    let leaf = prop_oneof![
        any::<i64>().prop_map(toml::Value::Integer),
        any::<f64>().prop_map(toml::Value::Float),
        any::<bool>().prop_map(toml::Value::Boolean),
        ".{0,12}".prop_map(toml::Value::String),
        prop_oneof![
            Just("inertial-control"),
            Just("open"),
            Just("particle-swarm"),
            Just("nelder-mead"),
            Just("decay_rate_energy"),
            Just("mechanism.l2=0.22"),
            Just("beam.length"),
            Just("maximise"),
            Just("quantile"),
            Just("mean"),
        ]
        .prop_map(|s| toml::Value::String(s.into())),
    ];
    leaf.prop_recursive(4, 48, 6, move |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(toml::Value::Array),
            prop::collection::btree_map(names.clone(), inner, 0..6)
                .prop_map(|m| toml::Value::Table(m.into_iter().collect())),
        ]
    })
}

/// Every reader of a study or model, on one text: none may panic.
fn read_everything(text: &str) {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("vamp-properties");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("study.toml");
    std::fs::write(&path, text).unwrap();
    let _ = Model::from_toml_str(text);
    if let Ok(table) = text.parse::<toml::Table>() {
        let _ = Model::default().overlay(table);
    }
    let _ = vamp::study::spec::load(&path);
    let _ = vamp::study::thresholds::load(&path);
    let _ = vamp::study::calibrate::load(&path);
    let _ = vamp::study::compare::load(&path);
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn readers_answer_arbitrary_text_with_an_error_not_a_panic(text in "\\PC{0,200}") {
        read_everything(&text);
    }

    #[test]
    fn readers_answer_arbitrary_toml_with_an_error_not_a_panic(v in toml_value()) {
        if let toml::Value::Table(t) = &v {
            if let Ok(text) = toml::to_string(t) {
                read_everything(&text);
            }
        }
    }

    #[test]
    fn overrides_answer_arbitrary_assignments_with_an_error_not_a_panic(
        key in "[a-z_.]{0,24}",
        value in "\\PC{0,24}",
    ) {
        let _ = Model::default().with_overrides(&[format!("{key}={value}")]);
        let _ = Model::default().with_overrides(&[format!("{key}{value}")]);
    }
}
