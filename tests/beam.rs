//! Bare-beam frequencies against the analytic Euler-Bernoulli values, and
//! the finite-element error shrinking as elements are added.

use vamp::config::{BeamConfig, Supports};
use vamp::model::beam::Beam;

/// Analytic circular frequency of mode with eigenvalue `beta_l` (= beta * L).
fn analytic(cfg: &BeamConfig, beta_l: f64) -> f64 {
    let ei = cfg.youngs_modulus * cfg.second_moment;
    let rho_a = cfg.density * cfg.area;
    beta_l * beta_l * (ei / (rho_a * cfg.length.powi(4))).sqrt()
}

fn beta_l(supports: Supports) -> Vec<f64> {
    match supports {
        Supports::PinnedPinned => (1..=4).map(|n| n as f64 * std::f64::consts::PI).collect(),
        // roots of cos(bL) cosh(bL) = -1
        Supports::ClampedFree => vec![
            1.875104068711961,
            4.694091132974175,
            7.854757438237613,
            10.995540734875467,
        ],
        // roots of cos(bL) cosh(bL) = 1
        Supports::ClampedClamped => vec![
            4.730040744862704,
            7.853204624095838,
            10.995607838001671,
            14.137165491257464,
        ],
        // roots of tan(bL) = tanh(bL)
        Supports::ClampedPinned => vec![
            3.926602312047919,
            7.068582745628732,
            10.210176122813031,
            13.351768777756622,
        ],
    }
}

fn relative_errors(supports: Supports, elements: usize) -> Vec<f64> {
    let cfg = BeamConfig {
        supports,
        elements,
        ..BeamConfig::default()
    };
    let beam = Beam::new(&cfg).unwrap();
    beta_l(supports)
        .iter()
        .enumerate()
        .map(|(k, &b)| (beam.omega[k] - analytic(&cfg, b)) / analytic(&cfg, b))
        .collect()
}

#[test]
fn default_beam_matches_model_md_analytic_frequencies() {
    // MODEL.md section 9: analytic 2.5774, 10.3096, 23.1966, 41.2384 Hz
    let cfg = BeamConfig::default();
    let expected = [2.5774, 10.3096, 23.1966, 41.2384];
    for (k, f) in expected.iter().enumerate() {
        let a =
            analytic(&cfg, (k + 1) as f64 * std::f64::consts::PI) / (2.0 * std::f64::consts::PI);
        assert!((a - f).abs() < 1e-4, "analytic mode {} {a} vs {f}", k + 1);
    }
}

#[test]
fn every_support_converges_to_analytic_from_above() {
    for supports in [
        Supports::PinnedPinned,
        Supports::ClampedFree,
        Supports::ClampedClamped,
        Supports::ClampedPinned,
    ] {
        let coarse = relative_errors(supports, 10);
        let mid = relative_errors(supports, 20);
        let fine = relative_errors(supports, 40);
        for k in 0..4 {
            // consistent-mass Hermite elements are stiff: errors are positive
            assert!(
                coarse[k] > 0.0 && mid[k] > 0.0 && fine[k] > 0.0,
                "{supports:?} mode {}",
                k + 1
            );
            // ten elements resolve four modes to within 0.3 % (mode 4 clamped-clamped: beta L = 14.1)
            assert!(
                coarse[k] < 3e-3,
                "{supports:?} mode {} error {}",
                k + 1,
                coarse[k]
            );
            // the error of cubic elements falls like h^4: about 16x per halving
            assert!(
                mid[k] < coarse[k] / 10.0,
                "{supports:?} mode {}: {} -> {}",
                k + 1,
                coarse[k],
                mid[k]
            );
            assert!(
                fine[k] < mid[k] / 10.0,
                "{supports:?} mode {}: {} -> {}",
                k + 1,
                mid[k],
                fine[k]
            );
            assert!(fine[k] < coarse[k] / 150.0);
        }
    }
}

#[test]
fn modes_are_mass_normalised_and_rayleigh_fits_first_two() {
    let cfg = BeamConfig::default();
    let beam = Beam::new(&cfg).unwrap();
    let phi = &beam.shapes;
    let m = phi.transpose() * &beam.mass * phi;
    let k = phi.transpose() * &beam.stiffness * phi;
    for i in 0..beam.len() {
        for j in 0..beam.len() {
            let id = if i == j { 1.0 } else { 0.0 };
            assert!((m[(i, j)] - id).abs() < 1e-9);
            let kk = if i == j { beam.omega[i].powi(2) } else { 0.0 };
            assert!((k[(i, j)] - kk).abs() < 1e-7 * beam.omega[beam.len() - 1].powi(2));
        }
    }
    let d = beam.modal_damping();
    for k in 0..2 {
        let zeta = d[k] / (2.0 * beam.omega[k]);
        assert!((zeta - cfg.damping_ratio).abs() < 1e-12);
    }
    // higher modes are more damped under stiffness-proportional damping
    assert!(d[5] / (2.0 * beam.omega[5]) > cfg.damping_ratio);
}
