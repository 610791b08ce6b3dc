//! The data the coupled system exchanges with its callers: the functionals,
//! the interaction's and the output grid's view of the transmission, the
//! state layout and the harmonic forcing.

use crate::model::mechanism::Placement;

/// The linear functionals through which the nonlinearity acts.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Probe {
    /// Attachment displacement w_a, m.
    pub w: f64,
    /// Its rate, m/s.
    pub wd: f64,
    /// The attachment acceleration the beam would have without the transmission, m/s^2.
    pub p: f64,
    /// The electrical states in state order (current if inductive, then charge), A and C.
    pub e: [f64; 2],
}

impl Probe {
    pub(super) fn get(&self, k: usize) -> f64 {
        match k {
            0 => self.w,
            1 => self.wd,
            2 => self.p,
            _ => self.e[k - 3],
        }
    }
    pub(super) fn set(&mut self, k: usize, v: f64) {
        match k {
            0 => self.w = v,
            1 => self.wd = v,
            2 => self.p = v,
            _ => self.e[k - 3] = v,
        }
    }
}

/// What the transmission and generator do at one instant.
#[derive(Debug, Clone, Copy)]
pub struct Interaction {
    /// Force of the transmission on the beam at the attachment coordinate, N.
    pub force: f64,
    /// Rates of the electrical states, in state order.
    pub state_rates: [f64; 2],
    /// Joule power in R_t + R, W.
    pub joule_power: f64,
    /// Power the arm-length actuator puts in, W.
    pub actuator_power: f64,
    /// Power the joint friction takes out, W (>= 0).
    pub friction_power: f64,
    /// Armature current, A.
    pub current: f64,
    /// Attachment acceleration w_a'', m/s^2.
    pub w_ddot: f64,
    /// Effective mass of the transmission (and rotor) at the attachment, g^T M_d g, kg.
    pub added_mass: f64,
    /// d force / d p and d(actuator power) / d p: the outputs are affine in p.
    pub d_dp: [f64; 2],
    /// Joint rates, rad/s.
    pub phi_dot: [f64; 2],
    /// Where the transmission is.
    pub placement: Placement,
    /// Kinetic energy of the arms, rotor and gear, J.
    pub kinetic: f64,
    /// Potential energy of the arms under gravity, J.
    pub potential: f64,
}

/// The transmission and circuit as the output grid records them.
#[derive(Debug, Clone, Copy)]
pub struct Observation {
    pub placement: Placement,
    /// Armature current, A.
    pub current: f64,
    /// Angular speed of the generator's joint, rad/s.
    pub generator_speed: f64,
    /// Kinetic energy of the arms, rotor and gear, J.
    pub kinetic: f64,
    /// Potential energy of the arms under gravity, J.
    pub potential: f64,
    /// Energy stored in the capacitor, J.
    pub capacitor: f64,
}

/// Indices of the parts of the state vector.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Number of beam modes.
    pub n: usize,
    /// Number of electrical states (0 to 2), from index 2n.
    pub electrical: usize,
    /// Index of the current, if it is a state.
    pub current: Option<usize>,
    /// Index of the capacitor charge, if there is one.
    pub charge: Option<usize>,
    /// Index of the first quadrature (D_s; then D_j, W_a, D_f, W_f).
    pub audit: usize,
    /// Total number of states.
    pub len: usize,
}

/// The harmonic force on the beam, in modal form.
#[derive(Debug, Clone)]
pub struct Forcing {
    /// F, N.
    pub amplitude: f64,
    /// 2 pi f, rad/s.
    pub omega: f64,
    /// Mode values at the excitation node's w.
    pub ue: Vec<f64>,
    /// u . u_e: the force's share of p per newton, 1/kg.
    pub s_ue: f64,
}

impl Forcing {
    /// f(t), N.
    pub fn force(&self, t: f64) -> f64 {
        self.amplitude * (self.omega * t).sin()
    }
    /// f'(t), N/s.
    pub fn force_rate(&self, t: f64) -> f64 {
        self.amplitude * self.omega * (self.omega * t).cos()
    }
}
