//! Linear modal analysis about the rest state (MODEL.md section 7): the bare
//! beam, the coupled undamped model and the coupled damped model. Friction
//! enters as its slope at rest (viscous `c_i + tau_c,i / omega_eps`), the
//! capacitor as the state `q_c`; the harmonic force does not enter.

use super::run::{assemble, SimError};
use crate::config::Model;
use crate::model::beam::generalized_modes;
use nalgebra::DMatrix;
use serde::Serialize;
use std::f64::consts::PI;

/// An undamped mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mode {
    /// Natural frequency, Hz.
    pub freq_hz: f64,
}

/// An oscillatory mode of the damped model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DampedMode {
    /// |lambda| / 2 pi, Hz.
    pub freq_hz: f64,
    /// Im(lambda) / 2 pi, Hz.
    pub damped_freq_hz: f64,
    /// -Re(lambda) / |lambda|.
    pub damping_ratio: f64,
}

/// The three analyses, lowest mode first.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModalReport {
    pub bare_beam: Vec<Mode>,
    pub undamped: Vec<Mode>,
    pub damped: Vec<DampedMode>,
    /// Real eigenvalues of the damped model (the circuit's L/R pole, overdamped modes), 1/s.
    pub real_poles: Vec<f64>,
    /// d phi1 / d w_a at rest, rad/m.
    pub dphi1_dw: f64,
    /// d phi2 / d w_a at rest, rad/m.
    pub dphi2_dw: f64,
    /// Effective mass of the dyad at the attachment node at rest, kg.
    pub added_mass_kg: f64,
}

/// Linearise about the rest state (w = 0, initial l2, at rest, I = 0).
pub fn modal_analysis(model: &Model) -> Result<ModalReport, SimError> {
    let asm = assemble(model)?;
    let beam = &asm.beam;
    let bare_beam = beam
        .omega
        .iter()
        .map(|w| Mode {
            freq_hz: w / (2.0 * PI),
        })
        .collect();
    let sys = &asm.system;
    let n = sys.layout.n;
    let rest = vec![0.0; sys.layout.len];
    let arm = sys.controller.arm(0.0);
    let pr = sys.probe(0.0, &rest);
    let it = sys.interact(&pr, &arm).map_err(|_| {
        SimError::Setup(format!(
            "the arms cannot reach the rest position w_a = 0 (|P - O| = {:.6} m)",
            sys.transmission.reach([sys.x_a, 0.0])
        ))
    })?;
    let rates =
        sys.transmission
            .rates(&it.placement, 1.0, &crate::control::ArmState::fixed(arm.l2));
    // undamped: (I + m u u^T) eta'' + Omega^2 eta = 0 in the bare modes
    let m0 = it.added_mass;
    let mc = DMatrix::from_fn(n, n, |i, j| {
        f64::from(u8::from(i == j)) + m0 * sys.u[i] * sys.u[j]
    });
    let kc = DMatrix::from_fn(n, n, |i, j| if i == j { sys.omega2[i] } else { 0.0 });
    let (w_und, _) = generalized_modes(&mc, &kc)?;
    let undamped = w_und
        .iter()
        .map(|w| Mode {
            freq_hz: w / (2.0 * PI),
        })
        .collect();
    // damped: eigenvalues of the first-order Jacobian with the circuit closed
    let jac = sys
        .jacobian_dense(0.0, &rest)
        .map_err(|_| SimError::Setup("the rest state is outside the model's domain".into()))?;
    let jac_dim = jac.nrows();
    if jac.iter().any(|v| !v.is_finite()) {
        return Err(SimError::Setup(
            "the linear model about the rest state overflows (an entry of its Jacobian is not finite): \
             a parameter is too large for f64 arithmetic, e.g. generator.k_phi, whose square enters the coupling"
                .into(),
        ));
    }
    // Balanced first, so that a huge coupling (k_phi^2 / L_t) does not
    // swamp the beam's entries; then a bounded QR iteration: nalgebra's
    // unbounded one never returns on a matrix whose scale spans more than
    // f64 can resolve.
    let mut jac = jac;
    balance(&mut jac);
    // The QR iteration resolves each eigenvalue to about eps times the
    // balanced matrix's norm: refuse where that would leave the beam's first
    // mode less than three digits, instead of printing round-off as modes.
    let norm = jac.norm();
    let scale = norm / beam.omega[0];
    if scale * f64::EPSILON > RESOLVED {
        let g = &model.generator;
        return Err(SimError::Setup(format!(
            "the linear model about the rest state spans more than f64 can resolve: its fastest \
             dynamics (the balanced Jacobian's norm, {:.3e} 1/s) is {:.3e} times the bare beam's first mode ({:.4} rad/s), more than \
             the {:.1e} at which the beam's modes keep three digits. The fast part is the \
             generator's: generator.k_phi = {:e} V s/rad sets an electromechanical mode at about \
             k_phi / sqrt(L_t J), generator.inductance = {:e} H the circuit pole (R_t + R) / L_t; \
             bring them nearer the defaults (1.0 V s/rad, 0.01 H)",
            norm,
            scale,
            beam.omega[0],
            RESOLVED / f64::EPSILON,
            g.k_phi,
            g.inductance
        )));
    }
    let eig = nalgebra::Schur::try_new(jac, f64::EPSILON, 1000 * jac_dim)
        .ok_or_else(|| {
            SimError::Setup(
                "the eigenvalues of the linear model about the rest state did not converge \
                 (its entries span more than f64 can resolve; check the parameters' sizes)"
                    .into(),
            )
        })?
        .complex_eigenvalues();
    let mut damped = Vec::new();
    let mut real_poles = Vec::new();
    for l in eig.iter() {
        let mag = l.norm();
        if l.im.abs() <= 1e-9 * mag.max(1e-300) {
            real_poles.push(l.re);
        } else if l.im > 0.0 {
            damped.push(DampedMode {
                freq_hz: mag / (2.0 * PI),
                damped_freq_hz: l.im / (2.0 * PI),
                damping_ratio: -l.re / mag,
            });
        }
    }
    damped.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    real_poles.sort_by(|a, b| b.total_cmp(a));
    Ok(ModalReport {
        bare_beam,
        undamped,
        damped,
        real_poles,
        dphi1_dw: rates.phi_dot[0],
        dphi2_dw: rates.phi_dot[1],
        added_mass_kg: m0,
    })
}

/// The largest relative round-off (eps times the balanced Jacobian's norm,
/// over the beam's first natural frequency) at which `modal_analysis` still
/// reports modes.
const RESOLVED: f64 = 1e-3;

/// Balance `a` in place by a diagonal similarity of powers of two (Parlett
/// and Reinsch's algorithm, as LAPACK's `dgebal` without permutations):
/// each row and column pair ends with comparable norms, the eigenvalues
/// are unchanged (the scaling is exact), and the QR iteration no longer
/// loses the small ones to the round-off of the large entries.
fn balance(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    const RADIX: f64 = 2.0;
    for _sweep in 0..256 {
        let mut converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                c += a[(j, i)].abs();
                r += a[(i, j)].abs();
            }
            if c == 0.0 || r == 0.0 || !(c + r).is_finite() {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            while c < r / RADIX {
                f *= RADIX;
                c *= RADIX * RADIX;
            }
            while c > r * RADIX {
                f /= RADIX;
                c /= RADIX * RADIX;
            }
            if (c + r) / f < 0.95 * s {
                converged = false;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
}

/// The linear steady response to the harmonic force of `model.excitation`
/// at `freq_hz`: amplitudes of `w_a` (m) and of the current (A), from
/// `|(i W - A)^-1 b F|` about the rest state, `b` the force's column of the
/// right-hand side (its direct modal load and, through the transmission's
/// inertia, its share of the attachment force).
pub fn frequency_response(model: &Model, freq_hz: f64) -> Result<(f64, f64), SimError> {
    use super::integrator::StiffSystem;
    use nalgebra::{Complex, DVector};
    let mut m = model.clone();
    m.excitation.kind = crate::config::ExcitationKind::Harmonic;
    m.excitation.frequency = freq_hz;
    let amplitude = m.excitation.amplitude;
    m.excitation.amplitude = 1.0;
    let asm = assemble(&m)?;
    let mut sys = asm.system;
    let n = sys.layout.n;
    let ny = 2 * n + sys.layout.electrical;
    let rest = vec![0.0; sys.layout.len];
    let domain = || SimError::Setup("the rest state is outside the model's domain".into());
    let a = sys.jacobian_dense(0.0, &rest).map_err(|_| domain())?;
    let mut dy = vec![0.0; sys.layout.len];
    sys.rhs(0.25 / freq_hz, &rest, &mut dy)
        .map_err(|_| domain())?;
    let w = 2.0 * PI * freq_hz;
    let mat = DMatrix::from_fn(ny, ny, |i, j| {
        Complex::new(-a[(i, j)], if i == j { w } else { 0.0 })
    });
    let b = DVector::from_fn(ny, |i, _| Complex::new(dy[i], 0.0));
    let x = mat
        .lu()
        .solve(&b)
        .ok_or_else(|| SimError::Setup(format!("the linear model is singular at {freq_hz} Hz")))?;
    let wa: Complex<f64> = (0..n).map(|k| x[k] * sys.u[k]).sum();
    // the current: a state of an inductive circuit, else linear in w_a' and q_c
    let arm = sys.controller.arm(0.0);
    let current = |wd: f64, e: [f64; 2]| -> Result<f64, SimError> {
        let pr = super::system::Probe {
            wd,
            e,
            ..Default::default()
        };
        sys.observe(&pr, &arm)
            .map(|o| o.current)
            .map_err(|_| domain())
    };
    let i = if let Some(ic) = sys.layout.current {
        x[ic]
    } else {
        let wd: Complex<f64> = (0..n).map(|k| x[n + k] * sys.u[k]).sum();
        let mut i = wd * current(1.0, [0.0; 2])?;
        if let Some(iq) = sys.layout.charge {
            i += x[iq] * current(0.0, [1.0, 0.0])?;
        }
        i
    };
    Ok((wa.norm() * amplitude.abs(), i.norm() * amplitude.abs()))
}
