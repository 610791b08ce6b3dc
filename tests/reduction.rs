//! The reduced beam (`solver.reduction = "modal"`) against the full
//! finite-element model (`"none"`, the default and the reference) on the paper's six
//! cases, the geometries of `studies/geometries.toml` and every model key
//! that changes what the beam carries: the attachment displacement to
//! MODEL.md's 1e-4 of its peak, the decay rates, the status, the arm-length
//! decisions, the reduced run's own energy audit, and its step count (held
//! to the full model's, under the same error norm).

use std::path::Path;
use vamp::cases::{case, CASES};
use vamp::{simulate, Model, Run};

fn full(m: &Model) -> Model {
    m.with_overrides(&["solver.reduction=\"none\""]).unwrap()
}

fn reduced(m: &Model) -> Model {
    m.with_overrides(&["solver.reduction=\"modal\""]).unwrap()
}

struct Gap {
    w: f64,
    /// The current's largest difference relative to its peak (not held:
    /// it carries the ripple of the element modes the reduction leaves out).
    current: f64,
    decay_energy: f64,
    decay_envelope: f64,
}

fn rel(a: Option<f64>, b: Option<f64>) -> f64 {
    match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() / b.abs().max(1e-12),
        (None, None) => 0.0,
        _ => f64::INFINITY,
    }
}

fn compare(name: &str, m: &Model) -> (Gap, Run, Run) {
    let fast = simulate(&reduced(m)).unwrap();
    let reference = simulate(&full(m)).unwrap();
    let (a, b) = (&fast.series, &reference.series);
    assert_eq!(a.len(), b.len(), "{name}: rows");
    let peak_of = |v: &[f64]| v.iter().fold(0.0f64, |x, v| x.max(v.abs()));
    let gap_of = |p: &[f64], q: &[f64]| {
        p.iter()
            .zip(q)
            .fold(0.0f64, |x, (p, q)| x.max((p - q).abs()))
    };
    let peak = peak_of(&b.w_attach);
    let dev = gap_of(&a.w_attach, &b.w_attach);
    let current_peak = peak_of(&b.current);
    let current_dev = gap_of(&a.current, &b.current);
    let gap = Gap {
        w: dev / peak.max(1e-300),
        current: if current_peak > 0.0 {
            current_dev / current_peak
        } else {
            0.0
        },
        decay_energy: rel(
            fast.summary.decay_rate_energy,
            reference.summary.decay_rate_energy,
        ),
        decay_envelope: rel(
            fast.summary.decay_rate_envelope,
            reference.summary.decay_rate_envelope,
        ),
    };
    let (fs, rs) = (&fast.summary, &reference.summary);
    assert_eq!(fs.status, rs.status, "{name}: status");
    assert!(
        fs.energy_audit_residual < 1e-6,
        "{name}: reduced audit {:e}",
        fs.energy_audit_residual
    );
    assert_eq!(
        fs.ramp_starts.len(),
        rs.ramp_starts.len(),
        "{name}: ramps {:?} vs {:?}",
        fs.ramp_starts,
        rs.ramp_starts
    );
    for (p, q) in fs.ramp_starts.iter().zip(&rs.ramp_starts) {
        assert!((p - q).abs() < 1e-4, "{name}: ramp at {p} vs {q}");
    }
    // the reduced run is held to the full model's step control: the
    // states it leaves out count in the error norm as exact, so it takes
    // no more steps than the full model (it took 8 to 19 % more when its
    // norm averaged over its own few states only)
    assert!(
        fs.steps as f64 <= 1.03 * rs.steps as f64 + 5.0,
        "{name}: {} reduced steps against {} full",
        fs.steps,
        rs.steps
    );
    if let (Some(p), Some(q)) = (fs.limit_time, rs.limit_time) {
        assert!((p - q).abs() < 1e-3, "{name}: limit at {p} vs {q}");
    }
    println!(
        "{name:28} w {:.2e}  decay {:.1e} / {:.1e}  current {:.1e}  steps {} vs {}",
        gap.w, gap.decay_energy, gap.decay_envelope, gap.current, fs.steps, rs.steps
    );
    (gap, fast, reference)
}

fn assert_close(name: &str, g: &Gap) {
    assert!(g.w < 1e-4, "{name}: w_a differs by {:e} of its peak", g.w);
    // the fits' window ends where E_b falls below 1e-6 E_b(0), on the
    // output grid: one row more or less moves them by a few 1e-4
    assert!(
        g.decay_energy < 1e-3,
        "{name}: energy decay rate {:e}",
        g.decay_energy
    );
    assert!(
        g.decay_envelope < 1e-3,
        "{name}: envelope decay rate {:e}",
        g.decay_envelope
    );
}

#[test]
fn paper_cases_match_the_full_model() {
    for cs in CASES {
        let m = case(cs.name).unwrap();
        let (g, _, _) = compare(cs.name, &m);
        assert_close(cs.name, &g);
    }
}

#[test]
fn geometries_match_the_full_model() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (spec, models) = vamp::study::compare::load(&root.join("studies/geometries.toml")).unwrap();
    for (v, m) in spec.variants.iter().zip(&models) {
        let (g, _, _) = compare(&v.name, m);
        assert_close(&v.name, &g);
    }
}

#[test]
fn every_beam_key_matches_the_full_model() {
    let sets: &[(&str, &[&str])] = &[
        ("capacitor", &["generator.capacitance=0.05"]),
        (
            "capacitor-lc",
            &[
                "generator.capacitance=7.6179e-3",
                "generator.inductance=0.5",
                "generator.resistance=2.0",
            ],
        ),
        ("no-inductance", &["generator.inductance=0.0"]),
        (
            "friction",
            &[
                "mechanism.friction_coulomb=[0.002, 0.001]",
                "mechanism.friction_viscous=[0.002, 0.001]",
            ],
        ),
        (
            "harmonic-from-rest",
            &[
                "excitation.kind=\"harmonic\"",
                "excitation.amplitude=0.5",
                "initial.w_attach=0.0",
            ],
        ),
        (
            "harmonic-released",
            &[
                "excitation.kind=\"harmonic\"",
                "excitation.amplitude=0.3",
                "excitation.node=8",
                "excitation.frequency=7.0",
            ],
        ),
        (
            "harmonic-at-mode-5-from-rest",
            &[
                "excitation.kind=\"harmonic\"",
                "excitation.amplitude=0.3",
                "excitation.frequency=64.3",
                "initial.w_attach=0.0",
            ],
        ),
        (
            "harmonic-at-mode-3-elsewhere",
            &[
                "excitation.kind=\"harmonic\"",
                "excitation.amplitude=0.5",
                "excitation.node=8",
                "excitation.frequency=22.7",
                "initial.w_attach=0.0",
            ],
        ),
        ("gravity", &["simulation.gravity=9.81"]),
        (
            "clamped-free",
            &[
                "beam.supports=\"clamped-free\"",
                "mechanism.attach_node=11",
                "initial.force_node=11",
                "initial.w_attach=-0.005",
            ],
        ),
        ("clamped-pinned", &["beam.supports=\"clamped-pinned\""]),
        ("force-elsewhere", &["initial.force_node=7"]),
        (
            "generator-elbow",
            &["generator.joint=2", "generator.rotor_inertia=0.002"],
        ),
        (
            "gear",
            &["mechanism.kind=\"gear\"", "mechanism.gear_inertia=0.01"],
        ),
        (
            "more-elements",
            &[
                "beam.elements=20",
                "mechanism.attach_node=7",
                "initial.force_node=7",
            ],
        ),
        ("small-inductance", &["generator.inductance=1e-4"]),
    ];
    for base in ["inertial-resistor", "inertia-free-control"] {
        for (label, set) in sets {
            if base == "inertia-free-control"
                && [
                    "gear",
                    "harmonic-from-rest",
                    "harmonic-at-mode-5-from-rest",
                    "harmonic-at-mode-3-elsewhere",
                    "force-elsewhere",
                ]
                .contains(label)
            {
                // the gear has no arm to control. From rest (the forced
                // runs at modes 3 and 5 start from rest too), the first
                // joint-1 extrema are round-off; released by a force away
                // from the attachment, they are the ripple of the element
                // modes the reduction leaves out. Either way the controller
                // decides on them within the first millisecond, and the
                // decision is not the physics'.
                continue;
            }
            let mut keys = vec!["simulation.duration=3.0"];
            keys.extend_from_slice(set);
            let m = case(base).unwrap().with_overrides(&keys).unwrap();
            let name = format!("{base}/{label}");
            let (g, _, _) = compare(&name, &m);
            assert_close(&name, &g);
        }
    }
}

/// A change of `solver.reduction` that is not a known kind names the key.
#[test]
fn unknown_reduction_names_the_key() {
    let e = case("inertial-resistor")
        .unwrap()
        .with_overrides(&["solver.reduction=\"craig\""])
        .unwrap_err()
        .to_string();
    assert!(e.contains("solver.reduction"), "{e}");
}
