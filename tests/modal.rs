//! The linear modal analysis against the reference values of MODEL.md
//! section 9 (two independent implementations agree on them to 1e-10).

use vamp::cases::case;
use vamp::sim::modal_analysis;
use vamp::Model;

fn close(a: f64, b: f64, digits_tol: f64, what: &str) {
    assert!((a - b).abs() <= digits_tol, "{what}: {a} vs reference {b}");
}

#[test]
fn bare_beam_reference_frequencies() {
    let r = modal_analysis(&Model::default()).unwrap();
    for (k, f) in [2.5774, 10.3107, 23.2090, 41.3068].iter().enumerate() {
        close(
            r.bare_beam[k].freq_hz,
            *f,
            6e-5,
            &format!("bare mode {}", k + 1),
        );
    }
}

#[test]
fn inertial_undamped_and_damped_reference() {
    let r = modal_analysis(&case("inertial-resistor").unwrap()).unwrap();
    for (k, f) in [1.7347, 7.8611, 22.6786, 37.5776].iter().enumerate() {
        close(
            r.undamped[k].freq_hz,
            *f,
            6e-5,
            &format!("undamped mode {}", k + 1),
        );
    }
    let damped = [
        (1.7350, 0.02289),
        (7.8615, 0.00553),
        (22.6787, 0.00928),
        (37.5783, 0.01492),
    ];
    for (k, (f, z)) in damped.iter().enumerate() {
        close(
            r.damped[k].freq_hz,
            *f,
            6e-5,
            &format!("damped mode {}", k + 1),
        );
        close(
            r.damped[k].damping_ratio,
            *z,
            6e-6,
            &format!("damping ratio {}", k + 1),
        );
    }
    close(r.dphi1_dw, 7.5769, 6e-5, "d phi1 / d w_a");
    close(r.dphi2_dw, -14.2477, 6e-5, "d phi2 / d w_a");
    close(r.added_mass_kg, 6.8354, 6e-5, "added mass");
    assert_eq!(r.real_poles.len(), 1, "{:?}", r.real_poles);
    close(r.real_poles[0], -1099.3, 0.06, "circuit pole");
}

#[test]
fn inertia_free_reference_and_undamped_equals_bare() {
    let r = modal_analysis(&case("inertia-free-resistor").unwrap()).unwrap();
    for k in 0..r.bare_beam.len() {
        close(
            r.undamped[k].freq_hz,
            r.bare_beam[k].freq_hz,
            1e-9,
            "undamped = bare",
        );
    }
    let damped = [
        (2.5788, 0.03205),
        (10.3152, 0.01434),
        (23.2102, 0.00988),
        (41.3150, 0.01713),
    ];
    for (k, (f, z)) in damped.iter().enumerate() {
        close(
            r.damped[k].freq_hz,
            *f,
            6e-5,
            &format!("damped mode {}", k + 1),
        );
        close(
            r.damped[k].damping_ratio,
            *z,
            6e-6,
            &format!("damping ratio {}", k + 1),
        );
    }
    close(r.real_poles[0], -1093.9, 0.06, "circuit pole");
}

#[test]
fn open_circuit_damping_is_the_beams_own() {
    // inertia-free and open: the coupled damped modes are the bare beam's
    // Rayleigh-damped modes, zeta_k = (a / w_k + b w_k) / 2
    let r = modal_analysis(&case("inertia-free-open").unwrap()).unwrap();
    assert!(r.real_poles.is_empty());
    for k in 0..2 {
        close(
            r.damped[k].damping_ratio,
            0.005,
            1e-9,
            "first two modes at beam.damping_ratio",
        );
    }
    // without an inductance the current is algebraic: no circuit pole
    let m = case("inertial-resistor")
        .unwrap()
        .with_overrides(&["generator.inductance=0"])
        .unwrap();
    let r = modal_analysis(&m).unwrap();
    assert!(r.real_poles.is_empty());
    // and the damping of mode 1 is close to the inductive circuit's
    assert!((r.damped[0].damping_ratio - 0.02289).abs() < 1e-3);
}

/// A coupling too large for f64 is refused with the key named; before, the
/// unbounded eigenvalue iteration never returned on the overflowed Jacobian.
#[test]
fn an_overflowing_coupling_is_refused_not_a_hang() {
    let mut m = Model::default();
    m.generator.k_phi = 1e308;
    let err = modal_analysis(&m).unwrap_err().to_string();
    assert!(err.contains("generator.k_phi"), "{err}");
    assert!(err.contains("not finite"), "{err}");
}

#[test]
fn a_generator_coupling_beyond_f64_is_refused_not_printed_as_round_off() {
    // a stiff coupling locks the generator: the low modes converge as k_phi
    // grows, as long as f64 resolves them beside the fast electromechanical mode
    let low = |k: &str| {
        let r = modal_analysis(
            &case("inertial-resistor")
                .unwrap()
                .with_overrides(&[format!("generator.k_phi={k}")])
                .unwrap(),
        );
        r.map(|r| r.damped[..3].to_vec())
    };
    // (converged to 1e-8 by k_phi = 1e6; at 1e12 round-off reaches 1e-6)
    let (near, far) = (low("1e6").unwrap(), low("1e12").unwrap());
    for (a, b) in near.iter().zip(&far) {
        close(
            b.freq_hz,
            a.freq_hz,
            1e-5 * a.freq_hz,
            "locked-generator mode",
        );
        close(b.damping_ratio, a.damping_ratio, 1e-5, "its damping ratio");
    }
    // beyond, QR's round-off (eps times the Jacobian's norm) exceeds the
    // beam's modes: spurious unstable poles came out before
    for k in ["1e14", "1e30"] {
        let err = low(k).unwrap_err().to_string();
        assert!(
            err.contains("generator.k_phi") && err.contains("f64"),
            "k_phi = {k}: {err}"
        );
    }
}
