//! The DC generator and its armature circuit, equations (1)-(3) of MODEL.md,
//! with the optional series capacitor of section 10.
//!
//! `L dI/dt + (R_t + R) I + q_c / C + k_phi omega = 0`, `q_c' = I`, torque
//! `k_phi I` on the rotor's joint. With `L = 0` the current is algebraic; an
//! open circuit carries none and ignores the capacitor.

use crate::config::{Capacitance, GeneratorConfig, Resistance};

/// How the armature current evolves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Circuit {
    /// No current at any time.
    Open,
    /// `I = -(k omega + q_c / C) / R_total` at every instant (zero inductance).
    Resistive,
    /// The current is a state with time constant `L / R_total`.
    Inductive,
}

/// The generator's fixed data.
#[derive(Debug, Clone, Copy)]
pub struct Generator {
    /// Joint carrying the rotor: 1 (arm 1 against the ground, or the gear's
    /// shaft) or 2 (elbow).
    pub joint: u8,
    /// EMF and torque constant, V s/rad.
    pub k_phi: f64,
    /// R_t + R, ohm (unused when open).
    pub r_total: f64,
    /// Armature inductance, H.
    pub inductance: f64,
    /// Rotor inertia, kg m^2.
    pub rotor_inertia: f64,
    /// Series capacitance, F (None: no capacitor, or an open circuit).
    pub capacitance: Option<f64>,
    pub circuit: Circuit,
}

/// The circuit at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircuitState {
    /// Armature current, A.
    pub current: f64,
    /// Rates of the electrical states, in state order (`I` first if it is a
    /// state, then `q_c`), A/s and A.
    pub rates: [f64; 2],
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
        let capacitance = match (circuit, g.capacitance) {
            (Circuit::Open, _) | (_, Capacitance::None) => None,
            (_, Capacitance::Farad(c)) => Some(c),
        };
        Generator {
            joint: g.joint,
            k_phi: g.k_phi,
            r_total,
            inductance: g.inductance,
            rotor_inertia: g.rotor_inertia,
            capacitance,
            circuit,
        }
    }

    /// The same generator driven by a shaft on joint 1 (the gear's).
    pub fn on_shaft(mut self) -> Generator {
        self.joint = 1;
        self
    }

    /// Whether the current is a state of its own.
    pub fn current_is_state(&self) -> bool {
        self.circuit == Circuit::Inductive
    }

    /// Number of electrical states: the current (inductive circuit) and the
    /// capacitor charge (a capacitor in a closed circuit).
    pub fn states(&self) -> usize {
        usize::from(self.current_is_state()) + usize::from(self.capacitance.is_some())
    }

    /// The state index of the capacitor charge among the electrical states.
    pub fn charge_index(&self) -> Option<usize> {
        self.capacitance
            .map(|_| usize::from(self.current_is_state()))
    }

    /// The rotor's angular rate for joint rates `phi_dot`, rad/s.
    pub fn omega(&self, phi_dot: [f64; 2]) -> f64 {
        phi_dot[usize::from(self.joint - 1)]
    }

    /// The current and the rates of the electrical states `e` (in state
    /// order) at rotor rate `omega`.
    pub fn circuit(&self, e: [f64; 2], omega: f64) -> CircuitState {
        let cap_voltage = |q: f64| self.capacitance.map_or(0.0, |c| q / c);
        match self.circuit {
            Circuit::Open => CircuitState {
                current: 0.0,
                rates: [0.0; 2],
            },
            Circuit::Resistive => {
                let q = e[0];
                let current = -(self.k_phi * omega + cap_voltage(q)) / self.r_total;
                CircuitState {
                    current,
                    rates: [current, 0.0],
                }
            }
            Circuit::Inductive => {
                let (current, q) = (e[0], e[1]);
                let di = -(self.r_total * current + cap_voltage(q) + self.k_phi * omega)
                    / self.inductance;
                CircuitState {
                    current,
                    rates: [di, current],
                }
            }
        }
    }

    /// Energy stored in the capacitor at charge `q`, J.
    pub fn capacitor_energy(&self, q: f64) -> f64 {
        self.capacitance.map_or(0.0, |c| 0.5 * q * q / c)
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
