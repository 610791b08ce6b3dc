//! Cross-check of `vamp::sim::simulate` against a second, independent
//! formulation of MODEL.md written here from the page alone.
//!
//! # Formulation
//!
//! * Beam: physical finite-element coordinates `q` (the `w` and `theta` of
//!   every node whose coordinate is not fixed by a support), consistent
//!   Hermite-cubic mass matrix `M_b`, bending stiffness `K_b`, Rayleigh
//!   damping `C_b = a M_b + b K_b` fitted to the first two bare-beam modes
//!   (MODEL.md section 2).
//! * Dyad: the two joint angles `phi = (phi1, phi2)` are kept as coordinates
//!   with their own joint-space mass matrix `M_d(phi2)` (arm masses, centroidal
//!   inertias and the rotor inertia on the generator joint) and the
//!   centrifugal/Coriolis terms of the double pendulum.
//! * Closure: the two constraint equations `g(q, phi, t) = P(phi, l2(t)) -
//!   (x_a, w_a(q)) = 0` are enforced by Lagrange multipliers. At every
//!   evaluation the augmented system
//!
//!   ```text
//!   [ M   G^T ] [ x'' ]   [ F                  ]
//!   [ G   0   ] [ lam ] = [ -(dG/dt) x' - g_tt ]
//!   ```
//!
//!   is solved densely, with `x = (q, phi)`, `M = blockdiag(M_b, M_d)`,
//!   `G = dg/dx` and the imposed arm-length terms in `g_tt`.
//! * Generator and circuit (MODEL.md sections 4 and 10): with `L > 0` the
//!   current `I` is a state, `L dI/dt + (R_t + R) I + q_c / C + k_phi omega =
//!   0`; with `L = 0` it is algebraic, `I = -(k_phi omega + q_c / C) / (R_t +
//!   R)`, evaluated from the state wherever it is needed. A series capacitor
//!   adds the charge `q_c` as a state, `q_c' = I`, `q_c(0) = 0` (without one
//!   the `q_c / C` terms are absent; an open circuit has `I = 0` and ignores
//!   `C`). The torque `k_phi I` acts on the generator joint.
//! * Joint friction (MODEL.md section 10): `tau_i = -(tau_c,i tanh(omega_i /
//!   omega_eps) + c_i omega_i)` with `omega = (phi1', phi2')` is added to the
//!   generalised forces of the joint coordinates, like the generator torque.
//!   The inertia-free dyad is the same system with a zero joint-space mass
//!   matrix: the augmented matrix stays regular because `M_b` is positive
//!   definite on the velocities the closure allows, so the joint torques
//!   reach the beam through the multipliers with no separate formulation.
//! * Harmonic force (MODEL.md section 10): `F sin(2 pi f t)` is added to the
//!   generalised force of the `w` of `excitation.node`, from `t = 0`.
//! * Gravity (`simulation.gravity = g`, in `-y`; vamp's README, "What is
//!   simulated"): the beam's weight is the consistent nodal load vector
//!   `f_g` of a uniform load `-rho A g` per unit length on every element
//!   (`q h / 2, q h^2 / 12, q h / 2, -q h^2 / 12` on `(w1, theta1, w2,
//!   theta2)`), restricted to the free coordinates and added to the beam's
//!   generalised forces. Arm `i`'s weight `-m_i g` at its mass centre acts on
//!   the joint coordinates as `-d V_d / d phi`, `V_d = g (m_1 y_c1 + m_2
//!   y_c2)` (nothing for the massless dyad; the generator has no mass). The
//!   initial state stays MODEL.md section 6's (the static deflection under the
//!   releasing force alone), so with gravity the beam also sags from there.
//!   The potentials `-f_g . q` and `V_d` are part of the total energy, whose
//!   zero is the undeformed beam with the arms' mass centres at the pivot's
//!   height. The level is a convention that no trajectory and no energy
//!   difference sees; it does set the audit's scale `|E(0)|`, and it is the
//!   level of the crate's `initial_energy_j` (this side's `E(0)` with `y_c`
//!   from the beam axis is larger by exactly `(m_1 + m_2) g y_O`).
//! * Integration: classical fixed-step RK4. After every step the angles are
//!   projected back onto the position constraint (Newton on `phi` with `q`
//!   held) and the joint rates onto the velocity constraint, so the closure
//!   residual stays at round-off level. A step that takes the reach margin
//!   below `simulation.limit_tolerance` is cut where the margin meets it
//!   (bisection on the step length) and the run stops there (MODEL.md
//!   section 3's limit), with the losses and works of the span it ran.
//! * Control (MODEL.md section 5): joint-1 extrema are located by regula
//!   falsi on the step length, the decision rule and the cycloidal ramp are
//!   implemented as the page states them; ramp ends are step boundaries.
//!
//! The structural loss `D_s`, the Joule loss `D_j`, the actuator work `W_a`
//! (`lam . dg/dt`), the friction loss `D_f = int -tau . omega dt` and the work
//! of the force `W_f = int f w'_node dt` are integrated alongside, and the
//! total energy includes the inductor's `L I^2 / 2` and the capacitor's
//! `q_c^2 / (2 C)`, so the formulation audits its own energy balance
//! `E(0) - E(t) - D_s - D_j - D_f + W_a + W_f` (relative to `|E(0)|`, or to
//! `max |W_f| + max E` from rest) before it is compared with the crate. With
//! gravity `E` holds the weights' potentials and `E(0)` may be negative.
//!
//! # Comparisons
//!
//! Every case compares `w_a` on the output grid relative to its peak, the
//! joint angles relative to their ranges, the current and the beam energy
//! relative to their peaks, all against MODEL.md section 6's 1e-4. The
//! section 10 cases, at the default large initial amplitude where they
//! start released, also compare the summary's `joule_loss_j`,
//! `friction_loss_j` and `excitation_work_j` (relative to the audit's energy
//! scale), `steady_amplitude_m` (relative to max |w_a|) and
//! `decay_rate_energy`, all computed here from this side's series by the
//! page's definitions. The gravity cases compare the same, `E(0)` with the
//! weights' potentials included; where the weight drives the dyad into its
//! limit, they compare the limit time and the series up to it.

use nalgebra::{DMatrix, DVector, Matrix2, Vector2};
use std::f64::consts::PI;
use vamp::config::{
    Capacitance, ControllerKind, Elbow, ExcitationKind, MechanismKind, Model, Resistance, Supports,
};

/// The supported bare beam in physical finite-element coordinates.
struct Beam {
    m: DMatrix<f64>,
    k: DMatrix<f64>,
    c: DMatrix<f64>,
    /// Index of the attachment node's `w` among the free coordinates.
    attach: usize,
    /// Initial shape: static deflection scaled to `initial.w_attach`.
    q0: DVector<f64>,
    /// Index of `excitation.node`'s `w` among the free coordinates.
    excited: usize,
    /// Undamped circular frequencies of the bare beam, ascending.
    omega: Vec<f64>,
    /// Consistent nodal loads of the beam's weight `-rho A g` per unit
    /// length on the free coordinates, N and N m (zero without gravity).
    weight: DVector<f64>,
}

impl Beam {
    fn new(model: &Model) -> Beam {
        let b = &model.beam;
        let ne = b.elements;
        let h = b.length / ne as f64;
        let nd = 2 * (ne + 1);
        let mu = b.density * b.area * h / 420.0;
        let me = [
            [156.0, 22.0 * h, 54.0, -13.0 * h],
            [22.0 * h, 4.0 * h * h, 13.0 * h, -3.0 * h * h],
            [54.0, 13.0 * h, 156.0, -22.0 * h],
            [-13.0 * h, -3.0 * h * h, -22.0 * h, 4.0 * h * h],
        ];
        let ei = b.youngs_modulus * b.second_moment / (h * h * h);
        let ke = [
            [12.0, 6.0 * h, -12.0, 6.0 * h],
            [6.0 * h, 4.0 * h * h, -6.0 * h, 2.0 * h * h],
            [-12.0, -6.0 * h, 12.0, -6.0 * h],
            [6.0 * h, 2.0 * h * h, -6.0 * h, 4.0 * h * h],
        ];
        // the work-equivalent loads of a uniform load per unit length on
        // one element, on (w1, theta1, w2, theta2)
        let load = -b.density * b.area * model.simulation.gravity;
        let fe = [
            load * h / 2.0,
            load * h * h / 12.0,
            load * h / 2.0,
            -load * h * h / 12.0,
        ];
        let mut m_full = DMatrix::<f64>::zeros(nd, nd);
        let mut k_full = DMatrix::<f64>::zeros(nd, nd);
        let mut f_full = DVector::<f64>::zeros(nd);
        for e in 0..ne {
            for i in 0..4 {
                f_full[2 * e + i] += fe[i];
                for j in 0..4 {
                    m_full[(2 * e + i, 2 * e + j)] += mu * me[i][j];
                    k_full[(2 * e + i, 2 * e + j)] += ei * ke[i][j];
                }
            }
        }
        // (fixes w, fixes theta) at the left and the right end
        let (left, right) = match b.supports {
            Supports::PinnedPinned => ((true, false), (true, false)),
            Supports::ClampedClamped => ((true, true), (true, true)),
            Supports::ClampedPinned => ((true, true), (true, false)),
            Supports::ClampedFree => ((true, true), (false, false)),
        };
        let mut fixed = vec![false; nd];
        fixed[0] = left.0;
        fixed[1] = left.1;
        fixed[nd - 2] = right.0;
        fixed[nd - 1] = right.1;
        let free: Vec<usize> = (0..nd).filter(|&i| !fixed[i]).collect();
        let nf = free.len();
        let m = DMatrix::from_fn(nf, nf, |i, j| m_full[(free[i], free[j])]);
        let k = DMatrix::from_fn(nf, nf, |i, j| k_full[(free[i], free[j])]);
        let weight = DVector::from_fn(nf, |i, _| f_full[free[i]]);
        let w_index = |node: usize| {
            free.iter()
                .position(|&d| d == 2 * (node - 1))
                .expect("node with a free w")
        };
        let attach = w_index(model.mechanism.attach_node);
        let force = w_index(model.initial.force_node);
        let excited = w_index(model.excitation.node);

        // modes of K v = w^2 M v through the Cholesky factor of M
        let l_inv = m
            .clone()
            .cholesky()
            .expect("M positive definite")
            .l()
            .try_inverse()
            .expect("invertible factor");
        let a = &l_inv * &k * l_inv.transpose();
        let a = (&a + a.transpose()) * 0.5;
        let mut w2: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
        w2.sort_by(|x, y| x.partial_cmp(y).unwrap());
        let omega: Vec<f64> = w2.iter().map(|v| v.sqrt()).collect();
        let (w1, w2) = (omega[0], omega[1]);
        let zeta = b.damping_ratio;
        let ra = 2.0 * zeta * w1 * w2 / (w1 + w2);
        let rb = 2.0 * zeta / (w1 + w2);
        let c = &m * ra + &k * rb;

        let mut f = DVector::<f64>::zeros(nf);
        f[force] = 1.0;
        let q_unit = k.clone().cholesky().expect("K positive definite").solve(&f);
        let q0 = &q_unit * (model.initial.w_attach / q_unit[attach]);

        Beam {
            m,
            k,
            c,
            attach,
            q0,
            excited,
            omega,
            weight,
        }
    }

    fn len(&self) -> usize {
        self.m.nrows()
    }
}

/// The two-arm dyad in joint coordinates, relative to its pivot `O`.
struct Dyad {
    l1: f64,
    m: [f64; 2],
    j: [f64; 2],
    c: [f64; 2],
    /// Rotor inertia added to joint 1 and joint 2.
    rotor: [f64; 2],
    /// `x` of `O` minus `x_a`.
    offset: f64,
    /// `y` of `O`.
    height: f64,
    /// `g`, acting in `-y`.
    gravity: f64,
}

impl Dyad {
    /// Joint-space mass matrix.
    fn mass(&self, phi2: f64) -> Matrix2<f64> {
        let [m1, m2] = self.m;
        let [j1, j2] = self.j;
        let [c1, c2] = self.c;
        let cross = m2 * self.l1 * c2 * phi2.cos();
        let m11 = m1 * c1 * c1 + j1 + m2 * (self.l1 * self.l1 + c2 * c2) + 2.0 * cross + j2;
        let m12 = m2 * c2 * c2 + cross + j2;
        let m22 = m2 * c2 * c2 + j2;
        Matrix2::new(m11 + self.rotor[0], m12, m12, m22 + self.rotor[1])
    }

    /// Centrifugal and Coriolis terms, on the left-hand side of the equations.
    fn velocity_terms(&self, phi2: f64, w: Vector2<f64>) -> Vector2<f64> {
        let hs = self.m[1] * self.l1 * self.c[1] * phi2.sin();
        Vector2::new(-hs * (2.0 * w[0] * w[1] + w[1] * w[1]), hs * w[0] * w[0])
    }

    /// Potential of the arms' weights, `g (m_1 y_c1 + m_2 y_c2)`, with the
    /// mass centres' `y` measured from the pivot's height (a constant away
    /// from the frame of MODEL.md section 1; the level is a convention).
    fn potential(&self, phi: Vector2<f64>) -> f64 {
        let [m1, m2] = self.m;
        let [c1, c2] = self.c;
        let y1 = c1 * phi[0].sin();
        let y2 = self.l1 * phi[0].sin() + c2 * (phi[0] + phi[1]).sin();
        self.gravity * (m1 * y1 + m2 * y2)
    }

    /// The arms' weights as generalised forces on the joint coordinates,
    /// `-d potential / d phi`.
    fn weight_forces(&self, phi: Vector2<f64>) -> Vector2<f64> {
        let [m1, m2] = self.m;
        let [c1, c2] = self.c;
        let tip = m2 * c2 * (phi[0] + phi[1]).cos();
        let g = self.gravity;
        Vector2::new(
            -g * ((m1 * c1 + m2 * self.l1) * phi[0].cos() + tip),
            -g * tip,
        )
    }

    /// `P - O`.
    fn end(&self, phi: Vector2<f64>, l2: f64) -> Vector2<f64> {
        let s = phi[0] + phi[1];
        Vector2::new(
            self.l1 * phi[0].cos() + l2 * s.cos(),
            self.l1 * phi[0].sin() + l2 * s.sin(),
        )
    }

    /// `d(P - O) / d phi`.
    fn jacobian(&self, phi: Vector2<f64>, l2: f64) -> Matrix2<f64> {
        let s = phi[0] + phi[1];
        let (a, b) = (l2 * s.sin(), l2 * s.cos());
        Matrix2::new(
            -self.l1 * phi[0].sin() - a,
            -a,
            self.l1 * phi[0].cos() + b,
            b,
        )
    }

    /// Where the beam wants `P - O` to be.
    fn target(&self, w_a: f64) -> Vector2<f64> {
        Vector2::new(-self.offset, w_a - self.height)
    }

    /// The terms of `d^2 (P - O) / dt^2` that do not contain `phi''`.
    fn end_bias(&self, phi: Vector2<f64>, w: Vector2<f64>, l2: [f64; 3]) -> Vector2<f64> {
        let s = phi[0] + phi[1];
        let ws = w[0] + w[1];
        let (c1, s1) = (phi[0].cos(), phi[0].sin());
        let (c12, s12) = (s.cos(), s.sin());
        let [l, dl, ddl] = l2;
        Vector2::new(
            -self.l1 * c1 * w[0] * w[0] - l * c12 * ws * ws - 2.0 * dl * s12 * ws + ddl * c12,
            -self.l1 * s1 * w[0] * w[0] - l * s12 * ws * ws + 2.0 * dl * c12 * ws + ddl * s12,
        )
    }

    /// `d(P - O) / d l2`.
    fn arm_direction(&self, phi: Vector2<f64>) -> Vector2<f64> {
        let s = phi[0] + phi[1];
        Vector2::new(s.cos(), s.sin())
    }
}

/// The imposed length of arm 2: constant, or one cycloidal ramp at a time.
#[derive(Clone, Copy)]
struct Arm {
    length: f64,
    /// `(t0, l_s)` of the running ramp.
    ramp: Option<(f64, f64)>,
    step: f64,
    duration: f64,
}

impl Arm {
    /// `(l2, l2', l2'')` at `t`.
    fn at(&self, t: f64) -> [f64; 3] {
        match self.ramp {
            None => [self.length, 0.0, 0.0],
            Some((t0, ls)) => {
                let s = ((t - t0) / self.duration).clamp(0.0, 1.0);
                let tr = self.duration;
                [
                    ls - self.step * (s - (2.0 * PI * s).sin() / (2.0 * PI)),
                    -self.step / tr * (1.0 - (2.0 * PI * s).cos()),
                    -self.step / (tr * tr) * 2.0 * PI * (2.0 * PI * s).sin(),
                ]
            }
        }
    }

    fn ramp_end(&self) -> Option<f64> {
        self.ramp.map(|(t0, _)| t0 + self.duration)
    }
}

/// One run of the independent formulation on the output grid.
#[derive(Default)]
struct Series {
    t: Vec<f64>,
    w_attach: Vec<f64>,
    phi1: Vec<f64>,
    phi2: Vec<f64>,
    current: Vec<f64>,
    l2: Vec<f64>,
    beam_energy: Vec<f64>,
    /// Total energy `E` (beam, dyad, rotor, inductor and capacitor).
    energy: Vec<f64>,
    /// Largest |E(0) - E(t) - D_s - D_j - D_f + W_a + W_f| on the grid,
    /// relative to E(0), or to max |W_f| + max E when E(0) = 0.
    audit: f64,
    /// The denominator of `audit`, J.
    audit_scale: f64,
    /// Joule loss `D_j` at the end (at the limit time for a run that stopped
    /// there), J; likewise the next two.
    joule_loss: f64,
    /// Friction loss `D_f` at the end, J.
    friction_loss: f64,
    /// Work of the harmonic force `W_f` at the end, J.
    excitation_work: f64,
    /// Largest closure residual |P - (x_a, w_a)| on the grid, m.
    residual: f64,
    min_margin: f64,
    /// When the reach margin fell to `simulation.limit_tolerance`, s (the
    /// run stops there, MODEL.md section 3).
    limit_time: Option<f64>,
    ramp_starts: Vec<f64>,
    /// Smallest slack of the reach-margin condition over the decisions that
    /// passed the other two conditions, m (how close a decision came to flipping).
    decision_slack: f64,
}

/// The coupled model in the Lagrange-multiplier formulation.
struct Independent {
    beam: Beam,
    dyad: Dyad,
    l1: f64,
    elbow_right: bool,
    k_phi: f64,
    /// `R_t + R`, or `None` for an open circuit.
    r_total: Option<f64>,
    /// `L_t`; 0 makes the current algebraic.
    inductance: f64,
    /// `C` of the series capacitor (`None` without one or on an open circuit).
    capacitance: Option<f64>,
    /// `tau_c,i` of the regularised Coulomb law at joints 1 and 2.
    coulomb: [f64; 2],
    /// `c_i`, viscous friction at joints 1 and 2.
    viscous: [f64; 2],
    /// `omega_eps` of the regularised Coulomb law.
    smoothing: f64,
    /// `(F, 2 pi f)` of the harmonic force on `excitation.node`.
    force: Option<(f64, f64)>,
    /// 0 for joint 1, 1 for joint 2.
    gen: usize,
    control: bool,
    threshold: f64,
    margin: f64,
    l2_min: f64,
    arm0: Arm,
    limit_tolerance: f64,
    duration: f64,
    output_step: f64,
}

impl Independent {
    fn new(model: &Model) -> Independent {
        assert_eq!(
            model.mechanism.kind,
            MechanismKind::Dyad,
            "only the dyad is modelled here"
        );
        let mech = &model.mechanism;
        let g = &model.generator;
        let gen = (g.joint - 1) as usize;
        let mut rotor = [0.0; 2];
        rotor[gen] = g.rotor_inertia;
        let r_total = match g.resistance {
            Resistance::Ohm(r) => Some(r + g.internal_resistance),
            Resistance::Open => None,
        };
        if let Some(r) = r_total {
            assert!(
                g.inductance > 0.0 || r > 0.0,
                "L = 0 needs R_t + R > 0 for the algebraic current"
            );
        }
        let capacitance = match (r_total, g.capacitance) {
            (Some(_), Capacitance::Farad(c)) => Some(c),
            _ => None,
        };
        let ex = &model.excitation;
        let force = match ex.kind {
            ExcitationKind::Harmonic => Some((ex.amplitude, 2.0 * PI * ex.frequency)),
            ExcitationKind::None => None,
        };
        let ctl = &model.controller;
        Independent {
            beam: Beam::new(model),
            dyad: Dyad {
                l1: mech.l1,
                m: mech.mass,
                j: mech.inertia,
                c: mech.com,
                rotor,
                offset: mech.pivot_offset,
                height: mech.pivot_height,
                gravity: model.simulation.gravity,
            },
            l1: mech.l1,
            elbow_right: mech.elbow == Elbow::Right,
            k_phi: g.k_phi,
            r_total,
            inductance: g.inductance,
            capacitance,
            coulomb: mech.friction_coulomb,
            viscous: mech.friction_viscous,
            smoothing: mech.friction_smoothing,
            force,
            gen,
            control: ctl.kind == ControllerKind::RangeThreshold,
            threshold: ctl.threshold,
            margin: ctl.margin,
            l2_min: ctl.l2_min,
            arm0: Arm {
                length: mech.l2,
                ramp: None,
                step: ctl.step,
                duration: ctl.step / ctl.rate,
            },
            limit_tolerance: model.simulation.limit_tolerance,
            duration: model.simulation.duration,
            output_step: model.simulation.output_step,
        }
    }

    // State layout: [q (n), phi (2), q' (n), phi' (2), I, q_c, D_s, D_j, W_a,
    // D_f, W_f]; the slots after phi' are at `2 n + 4 +` the offsets below.
    const I: usize = 0;
    const QC: usize = 1;
    const DS: usize = 2;
    const DJ: usize = 3;
    const WA: usize = 4;
    const DF: usize = 5;
    const WF: usize = 6;
    const EXTRA: usize = 7;

    fn n(&self) -> usize {
        self.beam.len()
    }
    fn phi(&self, y: &DVector<f64>) -> Vector2<f64> {
        let n = self.n();
        Vector2::new(y[n], y[n + 1])
    }
    fn rates(&self, y: &DVector<f64>) -> Vector2<f64> {
        let n = self.n();
        Vector2::new(y[2 * n + 2], y[2 * n + 3])
    }
    fn w_a(&self, y: &DVector<f64>) -> f64 {
        y[self.beam.attach]
    }
    fn dw_a(&self, y: &DVector<f64>) -> f64 {
        y[self.n() + 2 + self.beam.attach]
    }
    /// Index of one of the slots after `phi'`.
    fn slot(&self, offset: usize) -> usize {
        2 * self.n() + 4 + offset
    }

    /// `q_c / C`, the capacitor voltage (0 without a capacitor).
    fn capacitor_voltage(&self, y: &DVector<f64>) -> f64 {
        self.capacitance.map_or(0.0, |c| y[self.slot(Self::QC)] / c)
    }

    /// The armature current: 0 on an open circuit, the state `I` when
    /// `L_t > 0`, else the algebraic `-(k_phi omega_g + q_c / C) / (R_t + R)`.
    fn current(&self, y: &DVector<f64>) -> f64 {
        match self.r_total {
            None => 0.0,
            Some(_) if self.inductance > 0.0 => y[self.slot(Self::I)],
            Some(r) => -(self.k_phi * self.rates(y)[self.gen] + self.capacitor_voltage(y)) / r,
        }
    }

    /// Joint friction torques `tau_i = -(tau_c,i tanh(omega_i / omega_eps) +
    /// c_i omega_i)` for the joint rates `w = (phi1', phi2')`.
    fn friction(&self, w: Vector2<f64>) -> Vector2<f64> {
        Vector2::from_fn(|i, _| {
            -(self.coulomb[i] * (w[i] / self.smoothing).tanh() + self.viscous[i] * w[i])
        })
    }

    /// The harmonic force on `excitation.node` at `t`, N.
    fn excitation(&self, t: f64) -> f64 {
        self.force.map_or(0.0, |(f, omega)| f * (omega * t).sin())
    }

    /// Time derivative of the state.
    fn rhs(&self, t: f64, y: &DVector<f64>, arm: &Arm) -> DVector<f64> {
        let n = self.n();
        let nx = n + 2;
        let l2 = arm.at(t);
        let q = y.rows(0, n);
        let v = y.rows(nx, n);
        let phi = self.phi(y);
        let w = self.rates(y);
        let current = self.current(y);
        let tau = self.friction(w);
        let push = self.excitation(t);

        let mut a = DMatrix::<f64>::zeros(nx + 2, nx + 2);
        a.view_mut((0, 0), (n, n)).copy_from(&self.beam.m);
        a.view_mut((n, n), (2, 2))
            .copy_from(&self.dyad.mass(phi[1]));
        // G = d g / d x with g = (P - O)(phi) - target(w_a)
        let jac = self.dyad.jacobian(phi, l2[0]);
        for r in 0..2 {
            for c in 0..2 {
                a[(nx + r, n + c)] = jac[(r, c)];
                a[(n + c, nx + r)] = jac[(r, c)];
            }
        }
        a[(nx + 1, self.beam.attach)] = -1.0;
        a[(self.beam.attach, nx + 1)] = -1.0;

        let mut rhs = DVector::<f64>::zeros(nx + 2);
        let beam_force = &self.beam.weight - (&self.beam.k * q) - (&self.beam.c * v);
        rhs.rows_mut(0, n).copy_from(&beam_force);
        rhs[self.beam.excited] += push;
        // generator and friction torques are generalised forces on the joint
        // coordinates, for the massless arms as much as for the inertial ones
        let mut dyad_force =
            -self.dyad.velocity_terms(phi[1], w) + tau + self.dyad.weight_forces(phi);
        dyad_force[self.gen] += self.k_phi * current;
        rhs[n] = dyad_force[0];
        rhs[n + 1] = dyad_force[1];
        // g'' = G x'' + bias = 0 (the beam part of g is linear in q)
        let bias = self.dyad.end_bias(phi, w, l2);
        rhs[nx] = -bias[0];
        rhs[nx + 1] = -bias[1];

        let sol = a.lu().solve(&rhs).expect("augmented system solvable");
        let lambda = Vector2::new(sol[nx], sol[nx + 1]);

        let mut dy = DVector::<f64>::zeros(y.len());
        dy.rows_mut(0, nx).copy_from(&y.rows(nx, nx));
        dy.rows_mut(nx, nx).copy_from(&sol.rows(0, nx));
        if let Some(r) = self.r_total {
            if self.inductance > 0.0 {
                dy[self.slot(Self::I)] =
                    -(r * current + self.capacitor_voltage(y) + self.k_phi * w[self.gen])
                        / self.inductance;
            }
            if self.capacitance.is_some() {
                dy[self.slot(Self::QC)] = current;
            }
            dy[self.slot(Self::DJ)] = r * current * current;
        }
        dy[self.slot(Self::DS)] = v.dot(&(&self.beam.c * v));
        // power of the constraint forces -G^T lam, = lam . dg/dt (rheonomic part)
        dy[self.slot(Self::WA)] = l2[1] * lambda.dot(&self.dyad.arm_direction(phi));
        dy[self.slot(Self::DF)] = -tau.dot(&w);
        dy[self.slot(Self::WF)] = push * v[self.beam.excited];
        dy
    }

    /// Move `phi` and `phi'` onto the constraint manifold for the beam state.
    fn project(&self, t: f64, y: &mut DVector<f64>, arm: &Arm) {
        let n = self.n();
        let l2 = arm.at(t);
        let target = self.dyad.target(self.w_a(y));
        let mut phi = self.phi(y);
        for _ in 0..20 {
            let g = self.dyad.end(phi, l2[0]) - target;
            if g.norm() < 1e-15 {
                break;
            }
            let d = self.dyad.jacobian(phi, l2[0]).lu().solve(&g).unwrap();
            phi -= d;
        }
        y[n] = phi[0];
        y[n + 1] = phi[1];
        // J phi' + l2' dir = (0, w_a')
        let rhs = Vector2::new(0.0, self.dw_a(y)) - self.dyad.arm_direction(phi) * l2[1];
        let w = self.dyad.jacobian(phi, l2[0]).lu().solve(&rhs).unwrap();
        y[2 * n + 2] = w[0];
        y[2 * n + 3] = w[1];
    }

    /// One projected RK4 step.
    fn step(&self, t: f64, y: &DVector<f64>, h: f64, arm: &Arm) -> DVector<f64> {
        let k1 = self.rhs(t, y, arm);
        let k2 = self.rhs(t + 0.5 * h, &(y + &k1 * (0.5 * h)), arm);
        let k3 = self.rhs(t + 0.5 * h, &(y + &k2 * (0.5 * h)), arm);
        let k4 = self.rhs(t + h, &(y + &k3 * h), arm);
        let mut y1 = y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        self.project(t + h, &mut y1, arm);
        y1
    }

    /// The assembled initial state (MODEL.md section 6).
    fn initial_state(&self) -> DVector<f64> {
        let n = self.n();
        let mut y = DVector::<f64>::zeros(2 * n + 4 + Self::EXTRA);
        y.rows_mut(0, n).copy_from(&self.beam.q0);
        let d = self.dyad.target(self.w_a(&y));
        let (l1, l2) = (self.l1, self.arm0.length);
        let r = d.norm();
        let cos_a = (l1 * l1 + r * r - l2 * l2) / (2.0 * l1 * r);
        assert!(cos_a.abs() < 1.0, "the dyad cannot reach the initial pose");
        let alpha = cos_a.acos();
        let base = d[1].atan2(d[0]);
        // "right": E lies counter-clockwise of P - O
        let phi1 = if self.elbow_right {
            base + alpha
        } else {
            base - alpha
        };
        let e = Vector2::new(l1 * phi1.cos(), l1 * phi1.sin());
        let pe = d - e;
        let mut phi2 = pe[1].atan2(pe[0]) - phi1;
        while phi2 > PI {
            phi2 -= 2.0 * PI;
        }
        while phi2 <= -PI {
            phi2 += 2.0 * PI;
        }
        y[n] = phi1;
        y[n + 1] = phi2;
        self.project(0.0, &mut y, &self.arm0);
        let e = Vector2::new(l1 * y[n].cos(), l1 * y[n].sin());
        let cross = d[0] * e[1] - d[1] * e[0];
        assert_eq!(cross > 0.0, self.elbow_right, "assembly branch");
        y
    }

    fn energy(&self, y: &DVector<f64>) -> f64 {
        let n = self.n();
        let q = y.rows(0, n);
        let v = y.rows(n + 2, n);
        let w = self.rates(y);
        let phi = self.phi(y);
        let i = self.current(y);
        let qc = y[self.slot(Self::QC)];
        0.5 * v.dot(&(&self.beam.m * v))
            + 0.5 * q.dot(&(&self.beam.k * q))
            + 0.5 * w.dot(&(self.dyad.mass(phi[1]) * w))
            + 0.5 * self.inductance * i * i
            + 0.5 * qc * self.capacitor_voltage(y)
            - self.beam.weight.dot(&q)
            + self.dyad.potential(phi)
    }

    fn beam_energy(&self, y: &DVector<f64>) -> f64 {
        let n = self.n();
        let q = y.rows(0, n);
        let v = y.rows(n + 2, n);
        0.5 * v.dot(&(&self.beam.m * v)) + 0.5 * q.dot(&(&self.beam.k * q))
    }

    fn reach(&self, y: &DVector<f64>) -> f64 {
        self.dyad.target(self.w_a(y)).norm()
    }

    fn reach_margin(&self, y: &DVector<f64>, l2: f64) -> f64 {
        let r = self.reach(y);
        (self.l1 + l2 - r).min(r - (self.l1 - l2).abs())
    }

    /// Simulate with fixed RK4 steps of at most `h`.
    fn run(&self, h: f64) -> Series {
        let n = self.n();
        let mut arm = self.arm0;
        let mut y = self.initial_state();
        let mut t = 0.0;
        let e0 = self.energy(&y);
        let mut balance = Vec::new();
        let mut work_peak = 0.0f64;
        let mut out = Series {
            min_margin: f64::INFINITY,
            decision_slack: f64::INFINITY,
            ..Series::default()
        };
        // controller memory: extrema (t, phi1) and the largest reach between consecutive ones
        let mut extrema = vec![(0.0, y[n])];
        let mut peaks = vec![self.reach(&y)];
        let mut last_sign = 0.0;
        let phi1_rate = |y: &DVector<f64>| y[2 * n + 2];

        let n_out = (self.duration / self.output_step * (1.0 + 1e-12)).floor() as usize + 1;
        'run: for k in 0..n_out {
            let t_out = k as f64 * self.output_step;
            while t < t_out - 1e-12 {
                let stop = match arm.ramp_end() {
                    Some(te) if te > t + 1e-12 && te < t_out => te,
                    _ => t_out,
                };
                let steps = ((stop - t) / h - 1e-9).ceil().max(1.0);
                let hh = (stop - t) / steps;
                let mut y1 = self.step(t, &y, hh, &arm);
                let mut t1 = if steps == 1.0 { stop } else { t + hh };
                let below = |y: &DVector<f64>, t: f64| {
                    self.reach_margin(y, arm.at(t)[0]) - self.limit_tolerance
                };
                if below(&y1, t1) < 0.0 {
                    // bisection on the step length for margin = tolerance
                    let (mut a, mut b) = (0.0, t1 - t);
                    while b - a > 1e-13 {
                        let c = 0.5 * (a + b);
                        if below(&self.step(t, &y, c, &arm), t + c) < 0.0 {
                            b = c;
                        } else {
                            a = c;
                        }
                    }
                    let tau = 0.5 * (a + b);
                    // the losses and works of the span the run covered
                    let y = self.step(t, &y, tau, &arm);
                    out.joule_loss = y[self.slot(Self::DJ)];
                    out.friction_loss = y[self.slot(Self::DF)];
                    out.excitation_work = y[self.slot(Self::WF)];
                    out.limit_time = Some(t + tau);
                    out.min_margin = self.limit_tolerance;
                    break 'run;
                }
                let s1 = phi1_rate(&y1).signum();
                let mut extremum = false;
                if self.control && last_sign != 0.0 && s1 == -last_sign {
                    // regula falsi (Illinois) on the step length for phi1' = 0
                    let (mut a, mut fa) = (0.0, phi1_rate(&y));
                    let (mut b, mut fb) = (hh, phi1_rate(&y1));
                    let mut side = 0;
                    for _ in 0..60 {
                        if b - a < 1e-13 {
                            break;
                        }
                        let c = (a * fb - b * fa) / (fb - fa);
                        let yc = self.step(t, &y, c, &arm);
                        let fc = phi1_rate(&yc);
                        if fc.signum() == fa.signum() {
                            a = c;
                            fa = fc;
                            if side == -1 {
                                fb *= 0.5;
                            }
                            side = -1;
                        } else {
                            b = c;
                            fb = fc;
                            if side == 1 {
                                fa *= 0.5;
                            }
                            side = 1;
                        }
                        if fc == 0.0 {
                            break;
                        }
                    }
                    let tau = 0.5 * (a + b);
                    y1 = self.step(t, &y, tau, &arm);
                    t1 = t + tau;
                    extremum = true;
                }
                y = y1;
                t = t1;
                if !extremum && s1 != 0.0 {
                    last_sign = s1;
                }
                if let Some(te) = arm.ramp_end() {
                    if t >= te - 1e-12 {
                        arm = Arm {
                            length: arm.at(te)[0],
                            ramp: None,
                            ..arm
                        };
                    }
                }
                let r = self.reach(&y);
                let last = peaks.len() - 1;
                peaks[last] = peaks[last].max(r);
                let l2 = arm.at(t)[0];
                out.min_margin = out.min_margin.min(self.reach_margin(&y, l2));
                if extremum {
                    last_sign = -last_sign;
                    extrema.push((t, y[n]));
                    let j = extrema.len() - 1;
                    if arm.ramp.is_none() {
                        let rho = (extrema[j].1 - extrema[j - 1].1).abs();
                        let r_peak = if j >= 2 {
                            peaks[j - 2].max(peaks[j - 1])
                        } else {
                            peaks[0]
                        };
                        let slack = self.l1 + l2 - arm.step - r_peak - self.margin;
                        if rho < self.threshold && l2 - arm.step >= self.l2_min {
                            out.decision_slack = out.decision_slack.min(slack.abs());
                            if slack >= 0.0 {
                                arm.ramp = Some((t, l2));
                                out.ramp_starts.push(t);
                            }
                        }
                    }
                    peaks.push(r);
                }
            }
            t = t_out;
            // record
            let l2 = arm.at(t);
            let phi = self.phi(&y);
            let g = self.dyad.end(phi, l2[0]) - self.dyad.target(self.w_a(&y));
            out.residual = out.residual.max(g.norm());
            let e = self.energy(&y);
            let [ds, dj, wa, df, wf] =
                [Self::DS, Self::DJ, Self::WA, Self::DF, Self::WF].map(|k| y[self.slot(k)]);
            balance.push(e0 - e - ds - dj - df + wa + wf);
            out.joule_loss = dj;
            out.friction_loss = df;
            out.excitation_work = wf;
            work_peak = work_peak.max(wf.abs());
            out.t.push(t);
            out.w_attach.push(self.w_a(&y));
            out.phi1.push(phi[0]);
            out.phi2.push(phi[1]);
            out.current.push(self.current(&y));
            out.l2.push(l2[0]);
            out.beam_energy.push(self.beam_energy(&y));
            out.energy.push(e);
        }
        // MODEL.md section 10: relative to E(0), or to max |W_f| + max E from
        // rest; with gravity E(0) holds the weight's potential and may be
        // negative, so the scale is |E(0)|
        let scale = if e0 != 0.0 {
            e0.abs()
        } else {
            work_peak + max_abs(&out.energy)
        };
        out.audit = max_abs(&balance) / scale;
        out.audit_scale = scale;
        out
    }
}

/// Largest |a - b| divided by `scale`.
fn deviation(a: &[f64], b: &[f64], scale: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn range(a: &[f64]) -> f64 {
    let hi = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = a.iter().copied().fold(f64::INFINITY, f64::min);
    hi - lo
}

/// RK4 step used for the comparisons: halving it changes `w_a` by about
/// 1e-11 of max |w_a| and the current by less than 1e-8 of its peak.
const H: f64 = 2.0e-5;

/// Run both simulators on `model` and return the relative deviations
/// `(w_a, phi1, phi2, current, beam_energy, l2)`.
fn compare(name: &str, model: &Model) -> ([f64; 6], Series, vamp::Run) {
    let run = vamp::sim::simulate(model).expect("crate simulation");
    assert_eq!(run.summary.status, vamp::Status::Ok, "{name}: crate status");
    let ours = Independent::new(model).run(H);
    assert_eq!(ours.limit_time, None, "{name}: this side hit the limit");
    let d = deviations(name, &ours, &run);
    (d, ours, run)
}

/// The relative deviations of `compare` between the two runs, on their
/// common output grid, after this side's own checks (closure residual and
/// energy audit).
fn deviations(name: &str, ours: &Series, run: &vamp::Run) -> [f64; 6] {
    let s = &run.series;
    assert_eq!(s.t.len(), ours.t.len(), "{name}: output grid length");
    assert!(deviation(&s.t, &ours.t, 1.0) < 1e-12, "{name}: output grid");
    assert!(ours.residual < 1e-11, "{name}: residual {}", ours.residual);
    assert!(ours.audit < 1e-7, "{name}: own energy audit {}", ours.audit);
    let d = [
        deviation(&s.w_attach, &ours.w_attach, max_abs(&ours.w_attach)),
        deviation(&s.phi1, &ours.phi1, range(&ours.phi1)),
        deviation(&s.phi2, &ours.phi2, range(&ours.phi2)),
        deviation(
            &s.current,
            &ours.current,
            max_abs(&ours.current).max(1e-300),
        ),
        deviation(
            &s.beam_energy,
            &ours.beam_energy,
            max_abs(&ours.beam_energy),
        ),
        deviation(&s.l2, &ours.l2, 1.0),
    ];
    eprintln!(
        "{name}: w_a {:.2e}, phi1 {:.2e}, phi2 {:.2e}, I {:.2e}, E_b {:.2e}, l2 {:.2e} m; \
         own audit {:.1e}, residual {:.1e} m, min margin {:.4e} m",
        d[0], d[1], d[2], d[3], d[4], d[5], ours.audit, ours.residual, ours.min_margin
    );
    d
}

fn assert_close(name: &str, d: [f64; 6]) {
    let labels = ["w_a", "phi1", "phi2", "current", "beam_energy"];
    for (label, v) in labels.iter().zip(d) {
        assert!(v < 1e-4, "{name}: {label} deviates by {v:.3e} (relative)");
    }
}

/// MODEL.md section 7's `decay_rate_energy`: `-0.5 *` the least-squares
/// slope of `ln E_b` over the output times up to the last one at which
/// `E_b >= 1e-6 E_b(0)`; `None` when the beam starts at rest (section 10).
fn decay_rate_energy(t: &[f64], beam_energy: &[f64]) -> Option<f64> {
    let e0 = beam_energy[0];
    if e0 <= 0.0 {
        return None;
    }
    let end = beam_energy.iter().rposition(|&e| e >= 1e-6 * e0).unwrap() + 1;
    let (x, y): (Vec<f64>, Vec<f64>) = (0..end).map(|k| (t[k], beam_energy[k].ln())).unzip();
    let n = end as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    Some(-0.5 * sxy / sxx)
}

/// MODEL.md section 10's `steady_amplitude_m`: half the peak-to-peak of `w_a`
/// over the output times in the last `window` of the run (both ends included).
fn steady_amplitude(t: &[f64], w_attach: &[f64], window: f64) -> f64 {
    let start = t[t.len() - 1] - window - 1e-9;
    let tail: Vec<f64> = t
        .iter()
        .zip(w_attach)
        .filter(|(tk, _)| **tk >= start)
        .map(|(_, w)| *w)
        .collect();
    0.5 * range(&tail)
}

/// Deviations of the section 10 outputs of the run summary from this
/// formulation's: `D_j`, `D_f` and `W_f` relative to the energy scale of the
/// audit (`E(0)`, or `max |W_f| + max E` from rest) and to their own size,
/// the steady amplitude relative to `max |w_a|` (the scale of the `w_a`
/// criterion), and the energy decay rate relative to its value.
struct Extras {
    /// `(label, crate, ours, |crate - ours| / scale, |crate - ours| / |ours|)`.
    losses: Vec<(&'static str, f64, f64, f64, f64)>,
    steady_amplitude: f64,
    decay_rate: f64,
}

/// The crate's summary against this formulation's series: `E(0)` must be
/// the same, and a beam that starts at rest must have no decay rates and no
/// settling time (MODEL.md section 10).
fn compare_extras(name: &str, model: &Model, ours: &Series, run: &vamp::Run) -> Extras {
    let sum = &run.summary;
    if ours.beam_energy[0] == 0.0 {
        assert!(
            sum.decay_rate_envelope.is_none() && sum.settling_time.is_none(),
            "{name}: from rest, envelope rate {:?} and settling time {:?} must be null",
            sum.decay_rate_envelope,
            sum.settling_time
        );
    }
    let e0 = ours.energy[0];
    let scale = ours.audit_scale;
    assert!(
        (sum.initial_energy_j - e0).abs() <= 1e-9 * scale,
        "{name}: E(0) {} against {e0}",
        sum.initial_energy_j
    );
    let losses: Vec<_> = [
        ("joule_loss", sum.joule_loss_j, ours.joule_loss),
        ("friction_loss", sum.friction_loss_j, ours.friction_loss),
        (
            "excitation_work",
            sum.excitation_work_j,
            ours.excitation_work,
        ),
    ]
    .into_iter()
    .map(|(label, a, b)| {
        let d = (a - b).abs();
        (label, a, b, d / scale, d / b.abs().max(1e-300))
    })
    .collect();
    let window = model.excitation.steady_window;
    let steady = steady_amplitude(&ours.t, &ours.w_attach, window);
    let steady_dev = (sum.steady_amplitude_m - steady).abs() / max_abs(&ours.w_attach);
    let rate = decay_rate_energy(&ours.t, &ours.beam_energy);
    let rate_dev = match (rate, sum.decay_rate_energy) {
        (Some(a), Some(b)) => (a - b).abs() / a.abs(),
        (None, None) => 0.0,
        (a, b) => panic!("{name}: decay rate {b:?} against {a:?}"),
    };
    for (label, a, b, ds, dr) in losses.iter().filter(|l| l.2 != 0.0) {
        eprintln!("{name}: {label} {a:.6e} J (ours {b:.6e}): {ds:.2e} of the energy scale, {dr:.2e} of itself");
    }
    eprintln!(
        "{name}: steady amplitude {:.6e} m (ours {steady:.6e}): {steady_dev:.2e}; \
         decay rate {:?} (ours {rate:?}): {rate_dev:.2e}",
        sum.steady_amplitude_m, sum.decay_rate_energy
    );
    Extras {
        losses,
        steady_amplitude: steady_dev,
        decay_rate: rate_dev,
    }
}

fn model(case: &str, sets: &[&str]) -> Model {
    vamp::cases::case(case)
        .unwrap()
        .with_overrides(sets)
        .unwrap()
}

#[test]
fn bare_beam_frequencies_match_model_md() {
    // MODEL.md section 9: 2.5774 and 10.3107 Hz for the default mesh
    let beam = Beam::new(&model("inertial-resistor", &[]));
    let hz: Vec<f64> = beam.omega.iter().map(|w| w / (2.0 * PI)).collect();
    assert!((hz[0] - 2.5774).abs() < 1e-4, "{hz:?}");
    assert!((hz[1] - 10.3107).abs() < 1e-4, "{hz:?}");
}

#[test]
fn inertial_resistor_matches() {
    let m = model("inertial-resistor", &["simulation.duration=1.5"]);
    let (d, _, _) = compare("inertial-resistor", &m);
    assert_close("inertial-resistor", d);
}

#[test]
fn generator_at_elbow_with_rotor_inertia_matches() {
    let m = model(
        "inertial-resistor",
        &[
            "simulation.duration=1.5",
            "generator.joint=2",
            "generator.rotor_inertia=0.01",
            "generator.inductance=0.02",
        ],
    );
    let (d, _, _) = compare("generator-joint-2", &m);
    assert_close("generator-joint-2", d);
}

#[test]
fn left_elbow_with_pivot_offset_matches() {
    // |P - O| = sqrt(0.05^2 + 0.42^2) = 0.4230 m at the start, against
    // l1 + l2 = 0.43 m: the pose exists, 7 mm from the extended singularity.
    let m = model(
        "inertial-resistor",
        &[
            "simulation.duration=1.5",
            "mechanism.elbow=left",
            "mechanism.pivot_offset=0.05",
            "mechanism.l2=0.23",
        ],
    );
    let (d, _, _) = compare("left-elbow-offset", &m);
    assert_close("left-elbow-offset", d);
}

#[test]
fn inertia_free_resistor_matches() {
    let m = model("inertia-free-resistor", &["simulation.duration=1.5"]);
    let (d, _, _) = compare("inertia-free-resistor", &m);
    assert_close("inertia-free-resistor", d);
}

#[test]
fn range_threshold_control_matches() {
    let m = model(
        "inertial-control",
        &["simulation.duration=1.0", "controller.threshold=10.0"],
    );
    let (d, ours, run) = compare("range-threshold", &m);
    eprintln!(
        "range-threshold: ramps {:?} (crate {:?}), decision slack {:.2e} m",
        ours.ramp_starts, run.summary.ramp_starts, ours.decision_slack
    );
    assert!(!ours.ramp_starts.is_empty(), "a ramp must start");
    assert!(ours.decision_slack > 1e-5, "a decision too close to call");
    assert_eq!(ours.ramp_starts.len(), run.summary.ramp_starts.len());
    for (a, b) in ours.ramp_starts.iter().zip(&run.summary.ramp_starts) {
        assert!((a - b).abs() < 1e-4, "ramp start {a} vs {b}");
    }
    assert_close("range-threshold", d);
    assert!(d[5] < 1e-7, "l2 deviates by {:.3e} m", d[5]);
}

/// This side at the steps `H` and `H / 2` on one model, with the changes of
/// `w_a` and of the current relative to their peaks: its own step error.
struct Halving {
    coarse: Series,
    fine: Series,
    w: f64,
    current: f64,
}

fn halve_step(m: &Model) -> Halving {
    let ind = Independent::new(m);
    let coarse = ind.run(H);
    let fine = ind.run(H / 2.0);
    let w = deviation(&coarse.w_attach, &fine.w_attach, max_abs(&fine.w_attach));
    let current = deviation(&coarse.current, &fine.current, max_abs(&fine.current));
    Halving {
        coarse,
        fine,
        w,
        current,
    }
}

#[test]
fn own_solution_is_step_converged() {
    // MODEL.md section 6 criterion, applied far more strictly to this side.
    let m = model("inertia-free-resistor", &["simulation.duration=0.5"]);
    let Halving {
        w: dw, current: di, ..
    } = halve_step(&m);
    eprintln!("step halving: w_a {dw:.2e}, current {di:.2e}");
    assert!(dw < 1e-9 && di < 1e-7, "w_a {dw:.3e}, current {di:.3e}");
}

#[test]
fn tight_tolerance_converges_to_independent_solution() {
    // With a 100x tighter solver tolerance the crate's solution must move
    // towards this one: the remaining deviation at the default tolerance is
    // the crate's own integration error, not a modelling difference.
    let m = model(
        "inertial-control",
        &[
            "simulation.duration=1.0",
            "controller.threshold=10.0",
            "solver.tolerance=1e-9",
        ],
    );
    let (d, _, _) = compare("range-threshold, tolerance 1e-9", &m);
    let labels = ["w_a", "phi1", "phi2", "current", "beam_energy"];
    let limits = [1e-7, 1e-7, 1e-7, 1e-6, 1e-6];
    for ((label, v), lim) in labels.iter().zip(d).zip(limits) {
        assert!(
            v < lim,
            "{label} deviates by {v:.3e} (relative), limit {lim:.0e}"
        );
    }
}

/// Capacitor, friction at both joints (with a wider smoothing than the
/// default) and a harmonic force at once, with the generator at the elbow.
const ALL_EXTENSIONS: [&str; 8] = [
    "generator.joint=2",
    "generator.capacitance=0.05",
    "mechanism.friction_coulomb=[0.002, 0.001]",
    "mechanism.friction_viscous=[0.002, 0.001]",
    "mechanism.friction_smoothing=0.05",
    "excitation.kind=harmonic",
    "excitation.amplitude=0.3",
    "excitation.steady_window=1.0",
];

/// The series circuit tuned to the first beam mode (MODEL.md section 10's
/// first reference row), where the circuit and the beam exchange energy.
const TUNED_CIRCUIT: [&str; 3] = [
    "generator.capacitance=7.6179e-3",
    "generator.inductance=0.5",
    "generator.resistance=2.0",
];

/// Coulomb friction at the elbow only: the least step-converged case of
/// this formulation (the regularised law turns over within 0.01 rad/s).
const ELBOW_COULOMB: [&str; 1] = ["mechanism.friction_coulomb=[0.0, 0.002]"];

/// No external resistor and no inductance: the algebraic current with no
/// capacitor term, `I = -k_phi omega / R_t`, the heaviest electrical damping.
const SHORT_CIRCUIT: [&str; 2] = ["generator.resistance=0.0", "generator.inductance=0.0"];

/// `sets` preceded by a `simulation.duration` override.
fn with_duration<'a>(duration: &'a str, sets: &[&'a str]) -> Vec<&'a str> {
    let mut all = vec![duration];
    all.extend_from_slice(sets);
    all
}

/// Limit on the section 10 outputs of the summary: `D_j`, `D_f` and `W_f`
/// relative to the audit's energy scale, the steady amplitude relative to
/// max |w_a| and the energy decay rate relative to itself. It is the series'
/// MODEL.md section 6 criterion (`assert_close`), which a trajectory error of
/// that size carries into these integrals and fits. This side's own step
/// error on the same cases is at most 2.1e-8 in `w_a` and 1.4e-9 of `E(0)` in
/// the losses (`extensions_are_step_converged`), so a miss is the crate's.
const EXTRAS_LIMIT: f64 = 1e-4;

/// Compare the crate with this formulation on `case` with `sets`: the series
/// (`assert_close`) and the section 10 outputs of the summary.
fn check_extension(name: &str, case: &str, sets: &[&str]) {
    let m = model(case, sets);
    let (d, ours, run) = compare(name, &m);
    check_series_and_extras(name, &m, d, &ours, &run);
}

/// `assert_close` on the series deviations `d` and `EXTRAS_LIMIT` on the
/// summary's section 10 outputs, `E(0)` included.
fn check_series_and_extras(name: &str, m: &Model, d: [f64; 6], ours: &Series, run: &vamp::Run) {
    let x = compare_extras(name, m, ours, run);
    assert_close(name, d);
    for (label, a, b, ds, _) in &x.losses {
        assert!(
            *ds < EXTRAS_LIMIT,
            "{name}: {label} {a:.6e} against {b:.6e} J, {ds:.3e} of the energy scale"
        );
    }
    assert!(
        x.steady_amplitude < EXTRAS_LIMIT,
        "{name}: steady amplitude deviates by {:.3e} of max |w_a|",
        x.steady_amplitude
    );
    assert!(
        x.decay_rate < EXTRAS_LIMIT,
        "{name}: decay rate deviates by {:.3e} (relative)",
        x.decay_rate
    );
}

/// A series capacitor with the default inductance: `q_c` and `I` both states.
#[test]
fn series_capacitor_matches() {
    check_extension(
        "capacitor",
        "inertial-resistor",
        &["simulation.duration=2.5", "generator.capacitance=0.05"],
    );
}

/// The tuned circuit with massless arms: the largest effect of the
/// circuit on the beam among these cases.
#[test]
fn tuned_series_circuit_with_inertia_free_dyad_matches() {
    check_extension(
        "tuned-circuit",
        "inertia-free-resistor",
        &with_duration("simulation.duration=2.5", &TUNED_CIRCUIT),
    );
}

/// `L = 0`: the current is algebraic and `q_c` is the only circuit state.
#[test]
fn capacitor_with_algebraic_current_matches() {
    check_extension(
        "capacitor-L0",
        "inertial-resistor",
        &[
            "simulation.duration=2.5",
            "generator.inductance=0.0",
            "generator.capacitance=0.05",
        ],
    );
}

/// The short-circuited generator without inductance.
#[test]
fn short_circuit_with_algebraic_current_matches() {
    check_extension(
        "short-circuit-L0",
        "inertial-resistor",
        &with_duration("simulation.duration=2.0", &SHORT_CIRCUIT),
    );
}

/// Coulomb and viscous friction at both joints of the inertial dyad.
#[test]
fn joint_friction_matches() {
    check_extension(
        "friction",
        "inertial-resistor",
        &[
            "simulation.duration=2.5",
            "mechanism.friction_coulomb=[0.002, 0.001]",
            "mechanism.friction_viscous=[0.002, 0.001]",
        ],
    );
}

/// Friction on a joint of the massless dyad that carries no generator: its
/// torque reaches the beam only through the closure.
#[test]
fn coulomb_friction_at_elbow_of_inertia_free_dyad_matches() {
    check_extension(
        "friction-inertia-free",
        "inertia-free-resistor",
        &with_duration("simulation.duration=2.5", &ELBOW_COULOMB),
    );
}

/// The force from rest: `E(0) = 0`, so the audit and the losses are relative
/// to `max |W_f| + max E` and the decay rates and settling time are null.
#[test]
fn harmonic_force_from_rest_matches() {
    check_extension(
        "harmonic-from-rest",
        "inertial-resistor",
        &[
            "simulation.duration=3.0",
            "initial.w_attach=0.0",
            "excitation.kind=harmonic",
            "excitation.amplitude=0.5",
            "excitation.steady_window=1.0",
        ],
    );
}

/// A force away from the attachment node, between the first and second
/// modes, on a released beam: free and forced response together.
#[test]
fn harmonic_force_on_released_beam_matches() {
    check_extension(
        "harmonic-released",
        "inertia-free-resistor",
        &[
            "simulation.duration=2.5",
            "excitation.kind=harmonic",
            "excitation.node=8",
            "excitation.frequency=7.0",
            "excitation.amplitude=0.3",
            "excitation.steady_window=1.0",
        ],
    );
}

/// Every extension at once, with the generator on the relative joint.
#[test]
fn all_extensions_with_generator_at_elbow_match() {
    check_extension(
        "all-extensions",
        "inertial-resistor",
        &with_duration("simulation.duration=2.5", &ALL_EXTENSIONS),
    );
}

/// Halving the step changes this side at least 100x less than the
/// comparisons' limits (1e-4), so that a failed comparison is the crate's
/// deviation. The elbow Coulomb case is the loosest: 2.1e-8 in `w_a`,
/// 1.8e-7 in the current and 1.4e-9 of `E(0)` in `D_j`.
#[test]
fn extensions_are_step_converged() {
    for (name, case, sets) in [
        ("all-extensions", "inertial-resistor", &ALL_EXTENSIONS[..]),
        (
            "friction-inertia-free",
            "inertia-free-resistor",
            &ELBOW_COULOMB[..],
        ),
        ("tuned-circuit", "inertia-free-resistor", &TUNED_CIRCUIT[..]),
        ("short-circuit-L0", "inertial-resistor", &SHORT_CIRCUIT[..]),
    ] {
        let m = model(case, &with_duration("simulation.duration=0.5", sets));
        let Halving {
            coarse: a,
            fine: b,
            w: dw,
            current: di,
        } = halve_step(&m);
        let dl = [
            a.joule_loss - b.joule_loss,
            a.friction_loss - b.friction_loss,
            a.excitation_work - b.excitation_work,
        ]
        .map(|x| x.abs() / b.audit_scale);
        eprintln!(
            "{name} step halving: w_a {dw:.2e}, current {di:.2e}, D_j {:.2e}, D_f {:.2e}, W_f {:.2e}",
            dl[0], dl[1], dl[2]
        );
        assert!(
            dw < 1e-7 && di < 1e-6,
            "{name}: w_a {dw:.3e}, current {di:.3e}"
        );
        assert!(dl.iter().all(|x| *x < 1e-8), "{name}: losses {dl:?}");
    }
}

/// As for the controlled run: at a 100x tighter tolerance the crate's
/// deviation on the section 10 cases shrinks to this side's own step error
/// (the elbow Coulomb case stops at it), so what remains at the default
/// tolerance is the crate's integration error, not another reading of
/// MODEL.md.
#[test]
fn tight_tolerance_converges_on_extensions() {
    for (name, case, sets) in [
        ("all-extensions", "inertial-resistor", &ALL_EXTENSIONS[..]),
        ("tuned-circuit", "inertia-free-resistor", &TUNED_CIRCUIT[..]),
        (
            "friction-inertia-free",
            "inertia-free-resistor",
            &ELBOW_COULOMB[..],
        ),
    ] {
        let mut sets = with_duration("simulation.duration=1.0", sets);
        sets.push("solver.tolerance=1e-9");
        let m = model(case, &sets);
        let name = format!("{name}, tolerance 1e-9");
        let (d, ours, run) = compare(&name, &m);
        let x = compare_extras(&name, &m, &ours, &run);
        let labels = ["w_a", "phi1", "phi2", "current", "beam_energy"];
        let limits = [1e-7, 1e-7, 1e-7, 1e-6, 1e-6];
        for ((label, v), lim) in labels.iter().zip(d).zip(limits) {
            assert!(
                v < lim,
                "{name}: {label} deviates by {v:.3e} (relative), limit {lim:.0e}"
            );
        }
        for (label, _, _, ds, _) in &x.losses {
            assert!(
                *ds < 1e-9,
                "{name}: {label} deviates by {ds:.3e} of the energy scale"
            );
        }
        assert!(
            x.steady_amplitude < 1e-7 && x.decay_rate < 1e-7,
            "{name}: steady amplitude {:.3e}, decay rate {:.3e}",
            x.steady_amplitude,
            x.decay_rate
        );
    }
}

/// Earth's gravity. Released from `w_a = -0.02` m at the default geometry,
/// the beam falls towards its sag of about -0.04 m and the weight drives the
/// dyad into its extended singularity within 0.15 s
/// (`gravity_drives_dyad_into_limit_at_the_same_time`), so the runs that go
/// the distance lower the pivot: 7 cm lower leaves the inertial dyad a least
/// margin of 22 mm, 4 cm lower the massless one 6 mm.
const GRAVITY: &str = "simulation.gravity=9.81";

/// The gravity cases that run their course: (name, case, overrides).
const GRAVITY_CASES: [(&str, &str, &[&str]); 3] = [
    (
        "gravity-inertial",
        "inertial-resistor",
        &[GRAVITY, "mechanism.pivot_height=0.33"],
    ),
    (
        "gravity-joint-2-offset",
        "inertial-resistor",
        &[
            GRAVITY,
            "generator.joint=2",
            "mechanism.pivot_offset=0.05",
            "mechanism.pivot_height=0.30",
        ],
    ),
    (
        "gravity-inertia-free",
        "inertia-free-resistor",
        &[GRAVITY, "mechanism.pivot_height=0.36"],
    ),
];

/// The weight's effect on `w_a`: the largest difference between this side's
/// `w_a` and the crate's run of the same model without gravity, relative to
/// max |w_a|. A test that sees gravity must find it far above the 1e-4 the
/// comparisons allow.
fn sag(case: &str, sets: &[&str], ours: &Series) -> f64 {
    let without: Vec<&str> = sets.iter().copied().filter(|s| *s != GRAVITY).collect();
    let run = vamp::sim::simulate(&model(case, &without)).expect("crate simulation");
    deviation(
        &run.series.w_attach,
        &ours.w_attach,
        max_abs(&ours.w_attach),
    )
}

/// Gravity on the inertial and the massless dyad, the generator on either
/// joint: the series, `E(0)` (with the weight's potential) and the section
/// 10 outputs against `assert_close` and `EXTRAS_LIMIT`, and the weight's
/// effect on `w_a` far above those limits.
#[test]
fn gravity_matches() {
    for (name, case, sets) in GRAVITY_CASES {
        let m = model(case, &with_duration("simulation.duration=2.5", sets));
        let (d, ours, run) = compare(name, &m);
        check_series_and_extras(name, &m, d, &ours, &run);
        let sag = sag(case, &with_duration("simulation.duration=2.5", sets), &ours);
        eprintln!(
            "{name}: E(0) {:.9e} J (ours {:.9e}), E_b(0) {:.6e} J; gravity moves w_a by {sag:.3} of max |w_a|",
            run.summary.initial_energy_j, ours.energy[0], ours.beam_energy[0]
        );
        assert!(sag > 0.5, "{name}: gravity moves w_a by only {sag:.3e}");
    }
}

/// At the default geometry the weight pulls the released beam past the
/// dyad's reach: both sides stop at the limit, at the same time and with
/// the same series up to it. A limit time off by `dt` moves `w_a` by about
/// `|w_a'| dt`, so MODEL.md section 6's 1e-4 of max |w_a| at the speed of
/// the last output interval bounds `dt`.
#[test]
fn gravity_drives_dyad_into_limit_at_the_same_time() {
    for (name, sets) in [
        ("gravity-limit", &[GRAVITY][..]),
        (
            "gravity-limit-joint-2-offset",
            &[GRAVITY, "generator.joint=2", "mechanism.pivot_offset=0.05"],
        ),
    ] {
        let m = model("inertial-resistor", sets);
        let run = vamp::sim::simulate(&m).expect("crate simulation");
        assert_eq!(
            run.summary.status,
            vamp::Status::Limit,
            "{name}: crate status"
        );
        let ours = Independent::new(&m).run(H);
        let (a, b) = (
            ours.limit_time.expect("this side's limit"),
            run.summary.limit_time.unwrap(),
        );
        let k = ours.t.len() - 1;
        let speed = (ours.w_attach[k] - ours.w_attach[k - 1]).abs() / (ours.t[k] - ours.t[k - 1]);
        let bound = 1e-4 * max_abs(&ours.w_attach) / speed;
        eprintln!(
            "{name}: limit at {b:.12} s (ours {a:.12}), {:.2e} s against {bound:.2e} s",
            (a - b).abs()
        );
        assert!((a - b).abs() < bound, "{name}: limit at {b} against {a}");
        let d = deviations(name, &ours, &run);
        check_series_and_extras(name, &m, d, &ours, &run);
    }
}

/// With gravity, halving the step changes this side at least 100x less than
/// the comparisons' limits, and the limit time far less than its bound.
#[test]
fn gravity_is_step_converged() {
    for (name, case, sets) in GRAVITY_CASES {
        let m = model(case, &with_duration("simulation.duration=0.5", sets));
        let Halving {
            coarse: a,
            fine: b,
            w: dw,
            current: di,
        } = halve_step(&m);
        let de = (a.energy[0] - b.energy[0]).abs() / b.audit_scale;
        let dj = (a.joule_loss - b.joule_loss).abs() / b.audit_scale;
        eprintln!(
            "{name} step halving: w_a {dw:.2e}, current {di:.2e}, D_j {dj:.2e}; audit {:.1e}",
            b.audit
        );
        assert!(
            dw < 1e-7 && di < 1e-6,
            "{name}: w_a {dw:.3e}, current {di:.3e}"
        );
        assert!(
            de == 0.0 && dj < 1e-8,
            "{name}: E(0) {de:.3e}, D_j {dj:.3e}"
        );
    }
    let m = model("inertial-resistor", &[GRAVITY]);
    let ind = Independent::new(&m);
    let (a, b) = (
        ind.run(H).limit_time.unwrap(),
        ind.run(H / 2.0).limit_time.unwrap(),
    );
    eprintln!(
        "gravity-limit step halving: limit time {:.2e} s",
        (a - b).abs()
    );
    assert!((a - b).abs() < 1e-9, "limit time {a} against {b}");
}
