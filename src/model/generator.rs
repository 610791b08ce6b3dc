//! The DC generator and its armature circuit, equations (1)-(3) of MODEL.md.
//!
//! `L dI/dt + (R_t + R) I + k_phi omega = 0`, torque `k_phi I` on the rotor's
//! joint. With `L = 0` the current is algebraic; an open circuit carries none.

use crate::config::{GeneratorConfig, Resistance};

/// How the armature current evolves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Circuit {
    /// No current at any time.
    Open,
    /// `I = -k omega / R_total` at every instant (zero inductance).
    Resistive,
    /// The current is a state with time constant `L / R_total`.
    Inductive,
}

/// The generator's fixed data.
#[derive(Debug, Clone, Copy)]
pub struct Generator {
    /// Joint carrying the rotor: 1 (arm 1 against the ground) or 2 (elbow).
    pub joint: u8,
    /// EMF and torque constant, V s/rad.
    pub k_phi: f64,
    /// R_t + R, ohm (unused when open).
    pub r_total: f64,
    /// Armature inductance, H.
    pub inductance: f64,
    /// Rotor inertia, kg m^2.
    pub rotor_inertia: f64,
    pub circuit: Circuit,
}

impl Generator {
    pub fn new(g: &GeneratorConfig) -> Generator {
        let (circuit, r_total) = match g.resistance {
            Resistance::Open => (Circuit::Open, f64::INFINITY),
            Resistance::Ohm(r) if g.inductance > 0.0 => {
                (Circuit::Inductive, r + g.internal_resistance)
            }
            Resistance::Ohm(r) => (Circuit::Resistive, r + g.internal_resistance),
        };
        Generator {
            joint: g.joint,
            k_phi: g.k_phi,
            r_total,
            inductance: g.inductance,
            rotor_inertia: g.rotor_inertia,
            circuit,
        }
    }

    /// The rotor's angular rate for joint rates `phi_dot`, rad/s.
    pub fn omega(&self, phi_dot: [f64; 2]) -> f64 {
        phi_dot[usize::from(self.joint - 1)]
    }

    /// Current for a non-inductive circuit at rotor rate `omega`, A.
    pub fn algebraic_current(&self, omega: f64) -> f64 {
        match self.circuit {
            Circuit::Resistive => -self.k_phi * omega / self.r_total,
            _ => 0.0,
        }
    }

    /// dI/dt of an inductive circuit, A/s.
    pub fn current_rate(&self, current: f64, omega: f64) -> f64 {
        -(self.r_total * current + self.k_phi * omega) / self.inductance
    }

    /// Generalised joint forces of the electric torque, N m.
    pub fn joint_torque(&self, current: f64) -> [f64; 2] {
        let t = self.k_phi * current;
        if self.joint == 1 {
            [t, 0.0]
        } else {
            [0.0, t]
        }
    }

    /// Joule power in R_t + R, W.
    pub fn joule_power(&self, current: f64) -> f64 {
        if self.circuit == Circuit::Open {
            0.0
        } else {
            self.r_total * current * current
        }
    }
}
