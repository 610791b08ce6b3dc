//! The coupled beam-transmission-generator system as a first-order ODE in
//! the beam's modal coordinates.
//!
//! The transmission's coordinates are eliminated exactly: given the
//! attachment displacement `w_a` and the imposed arm length, the dyad's pose
//! follows in closed form (the gear's shaft angle is `G w_a`), and its
//! inertia, velocity forces, electric and friction torques reduce (by
//! d'Alembert's principle with virtual motions `delta phi = g delta w_a`) to
//! one added mass `m = g^T M_d g` and one force at the attachment coordinate.
//! In the bare beam's mass-normalised modes `eta` the equations are
//!
//! ```text
//! eta'' + D eta' + Omega^2 eta = u f_a(w, w', w'', e, t) + f_g + u_e f(t),    w = u . eta,
//! ```
//!
//! with `u` the modes' values at the attachment node, `u_e` at the
//! excitation node and `e` the electrical states. The whole nonlinearity
//! enters through a few linear functionals of the state (`w`, `w'`, the
//! beam's own attachment acceleration `p`, the electrical states), so the
//! Rosenbrock matrix is block-diagonal plus rank one to three and is solved
//! in O(n) per stage.
//!
//! State layout: `[eta (n), nu = eta' (n), I (if inductive), q_c (if a
//! capacitor), D_s, D_j, W_a, D_f, W_f]`; the last five are the
//! energy-audit quadratures (structural, Joule and friction losses, actuator
//! and excitation work), integrated with the same method.

mod interaction;
mod jacobian;
mod rhs;
mod types;

pub use types::{Forcing, Interaction, Layout, Observation, Probe};

use crate::control::Controller;
use crate::model::generator::Generator;
use crate::model::mechanism::{Friction, Transmission};
use jacobian::JacobianParts;

/// Most functionals: w, w', p and two electrical states.
const NZ: usize = 5;
/// Outputs of the interaction: force, two electrical rates, P_j, P_a, P_f.
pub(crate) const NOUT: usize = 6;
/// Number of energy-audit quadratures.
pub const QUADRATURES: usize = 5;

/// The coupled system, ready to integrate.
pub struct Coupled {
    pub layout: Layout,
    /// omega_k^2, 1/s^2.
    pub omega2: Vec<f64>,
    /// Modal damping 2 zeta_k omega_k, 1/s.
    pub damp: Vec<f64>,
    /// Mode values at the attachment w coordinate.
    pub u: Vec<f64>,
    /// Modal gravity load (zero without gravity).
    pub fg: Vec<f64>,
    /// u . f_g, the weight's share of p, m/s^2.
    p_gravity: f64,
    /// sum u_k^2 = (M^-1)_aa, 1/kg.
    pub s: f64,
    pub transmission: Transmission,
    pub generator: Generator,
    pub friction: Friction,
    /// The harmonic force, if any.
    pub forcing: Option<Forcing>,
    /// x of the attachment node, m.
    pub x_a: f64,
    /// m/s^2
    pub gravity: f64,
    pub controller: Box<dyn Controller>,
    scale: Vec<f64>,
    /// Beam states of the full model that a reduced one leaves out: they
    /// count in the RMS error norm as states without error, so that a
    /// reduced run is held to the full model's step control.
    pub(crate) truncated_states: usize,
    jac: JacobianParts,
}

impl Coupled {
    /// Assemble the system from its parts. `scale` is the absolute error
    /// allowance per state.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        omega: &[f64],
        damp: Vec<f64>,
        u: Vec<f64>,
        fg: Vec<f64>,
        transmission: Transmission,
        generator: Generator,
        friction: Friction,
        forcing: Option<Forcing>,
        x_a: f64,
        gravity: f64,
        controller: Box<dyn Controller>,
    ) -> Coupled {
        let n = omega.len();
        let electrical = generator.states();
        let current = generator.current_is_state().then_some(2 * n);
        let charge = generator.charge_index().map(|j| 2 * n + j);
        let audit = 2 * n + electrical;
        let layout = Layout {
            n,
            electrical,
            current,
            charge,
            audit,
            len: audit + QUADRATURES,
        };
        let s = u.iter().map(|v| v * v).sum();
        let nb = 1 + electrical;
        let nz = 3 + electrical;
        let p_gravity = u.iter().zip(&fg).map(|(a, b)| a * b).sum();
        Coupled {
            p_gravity,
            layout,
            omega2: omega.iter().map(|w| w * w).collect(),
            damp,
            u,
            fg,
            s,
            transmission,
            generator,
            friction,
            forcing,
            x_a,
            gravity,
            controller,
            scale: vec![1.0; layout.len],
            truncated_states: 0,
            jac: JacobianParts::new(n, nb, nz),
        }
    }

    /// The error allowance of each state.
    pub fn error_scale_of(&self) -> &[f64] {
        &self.scale
    }

    /// Set the absolute error allowance of every state.
    pub fn set_error_scale(&mut self, scale: Vec<f64>) {
        assert_eq!(scale.len(), self.layout.len);
        self.scale = scale;
    }

    /// The harmonic force at time t, N (zero without one).
    pub fn force_at(&self, t: f64) -> f64 {
        self.forcing.as_ref().map_or(0.0, |f| f.force(t))
    }

    /// The functionals of a state at time t.
    pub fn probe(&self, t: f64, y: &[f64]) -> Probe {
        let mut pr = self.probe_linear(y);
        pr.p += self.p_gravity;
        if let Some(f) = &self.forcing {
            pr.p += f.s_ue * f.force(t);
        }
        pr
    }

    /// The linear part of the functionals (without the weight and the
    /// excitation), for increments such as dense-output coefficients.
    pub fn probe_linear(&self, v: &[f64]) -> Probe {
        let n = self.layout.n;
        let (eta, nu) = (&v[..n], &v[n..2 * n]);
        let mut pr = Probe::default();
        let modes = eta
            .iter()
            .zip(nu)
            .zip(&self.u[..n])
            .zip(&self.damp[..n])
            .zip(&self.omega2[..n]);
        for ((((&e, &w), &u), &dk), &w2) in modes {
            pr.w += u * e;
            pr.wd += u * w;
            pr.p -= u * (dk * w + w2 * e);
        }
        for j in 0..self.layout.electrical {
            pr.e[j] = v[2 * n + j];
        }
        pr
    }

    /// Rate of the excitation node's displacement, m/s.
    pub fn excitation_speed(&self, y: &[f64]) -> f64 {
        let n = self.layout.n;
        self.forcing
            .as_ref()
            .map_or(0.0, |f| (0..n).map(|k| f.ue[k] * y[n + k]).sum())
    }

    /// d(outputs)/d(functionals): central differences in w, w' and the
    /// Beam energy `q'^T M q' / 2 + q^T K q / 2` of a state, J.
    pub fn beam_energy(&self, y: &[f64]) -> f64 {
        let n = self.layout.n;
        y[..n]
            .iter()
            .zip(&y[n..2 * n])
            .zip(&self.omega2[..n])
            .map(|((&e, &v), &w2)| 0.5 * (v * v + w2 * e * e))
            .sum()
    }

    /// Potential of the beam's weight, `-f_g . eta`, J.
    pub fn beam_weight_potential(&self, y: &[f64]) -> f64 {
        -(0..self.layout.n).map(|k| self.fg[k] * y[k]).sum::<f64>()
    }
}
