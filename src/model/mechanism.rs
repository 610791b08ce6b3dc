//! The transmission between the beam and the generator (MODEL.md section
//! 11): the near-singular dyad or a gear of constant ratio.
//!
//! Both reduce to the same few quantities at the attachment coordinate:
//! the joint angles and rates as functions of `w_a`, the joint-space mass
//! matrix and velocity forces, the weight, the reach margin and the
//! actuator's force on the arm length. The simulator, the modal analysis and
//! the energy audit ask only for these, so they do not care which one they get.

use super::dyad::{Dyad, GeometryError, Pose, Rates, V2};
use crate::config::{MechanismConfig, MechanismKind};

/// A gearbox, belt or ball screw: the generator shaft turns at `G w_a`.
#[derive(Debug, Clone, Copy)]
pub struct Gear {
    /// G, rad/m.
    pub ratio: f64,
    /// Inertia of the transmission on the shaft, kg m^2.
    pub inertia: f64,
}

/// The transmission of a model.
#[derive(Debug, Clone, Copy)]
pub enum Transmission {
    Dyad(Dyad),
    Gear(Gear),
}

/// Where the transmission is at one instant.
#[derive(Debug, Clone, Copy)]
pub struct Placement {
    /// The gear's shaft angle and zero, rad (unused for the dyad, whose
    /// angles [`Placement::phi`] takes from its pose).
    pub shaft: V2,
    /// |P - O|, m (zero for the gear).
    pub reach: f64,
    /// The dyad's pose (None for the gear).
    pub pose: Option<Pose>,
}

impl Placement {
    /// Joint angles (phi1, phi2), rad; the gear's shaft angle and zero.
    /// Formed on request: their two `atan2` are most of an output row's
    /// cost, and a run that records no angles never needs them.
    pub fn phi(&self) -> V2 {
        match &self.pose {
            Some(pose) => [pose.phi1(), pose.phi2()],
            None => self.shaft,
        }
    }
}

/// Reach-margin motion and joint-1 motion at one instant, from `w_a` and its rate.
#[derive(Debug, Clone, Copy)]
pub struct Look {
    /// Reach margin, m (infinite for the gear).
    pub margin: f64,
    /// d margin / dt, m/s.
    pub margin_rate: f64,
    /// |P - O|, m.
    pub reach: f64,
    pub phi1: f64,
    pub phi1_dot: f64,
    /// w_a', m/s.
    pub wd: f64,
}

impl Transmission {
    /// The transmission a configuration names, the pivot placed relative to
    /// the attachment node at `x_a`.
    pub fn new(m: &MechanismConfig, x_a: f64) -> Transmission {
        match m.kind {
            MechanismKind::Dyad => Transmission::Dyad(Dyad::new(m, x_a)),
            MechanismKind::Gear => Transmission::Gear(Gear {
                ratio: m.gear_ratio,
                inertia: m.gear_inertia,
            }),
        }
    }

    /// The dyad, if this is one.
    pub fn dyad(&self) -> Option<&Dyad> {
        match self {
            Transmission::Dyad(d) => Some(d),
            Transmission::Gear(_) => None,
        }
    }

    /// Assemble with the attachment point at `p = (x_a, w_a)` and arm 2 of length `l2`.
    pub fn place(&self, p: V2, l2: f64) -> Result<Placement, GeometryError> {
        match self {
            Transmission::Dyad(d) => {
                let pose = d.pose(p, l2)?;
                Ok(Placement {
                    shaft: [0.0; 2],
                    reach: pose.reach,
                    pose: Some(pose),
                })
            }
            Transmission::Gear(g) => Ok(Placement {
                shaft: [g.ratio * p[1], 0.0],
                reach: 0.0,
                pose: None,
            }),
        }
    }

    /// Velocity and acceleration kinematics (see [`Dyad::rates`]).
    pub fn rates(&self, pl: &Placement, w_dot: f64, arm: &ArmState) -> Rates {
        match (self, &pl.pose) {
            (Transmission::Dyad(d), Some(pose)) => d.rates(pose, w_dot, arm.l2_dot, arm.l2_ddot),
            (Transmission::Gear(g), _) => Rates::constant_ratio(g.ratio, w_dot),
            (Transmission::Dyad(_), None) => unreachable!("a dyad placement has a pose"),
        }
    }

    /// Joint rates alone.
    pub fn joint_rates(&self, pl: &Placement, w_dot: f64, l2_dot: f64) -> V2 {
        match (self, &pl.pose) {
            (Transmission::Dyad(d), Some(pose)) => d.joint_rates(pose, w_dot, l2_dot),
            (Transmission::Gear(g), _) => [g.ratio * w_dot, 0.0],
            (Transmission::Dyad(_), None) => unreachable!("a dyad placement has a pose"),
        }
    }

    /// Joint-space mass matrix with the rotor on `rotor_joint`; the gear's
    /// shaft carries the rotor and the transmission's own inertia.
    pub fn mass_matrix(
        &self,
        pl: &Placement,
        rotor_joint: u8,
        rotor_inertia: f64,
    ) -> [[f64; 2]; 2] {
        match (self, &pl.pose) {
            (Transmission::Dyad(d), Some(pose)) => d.mass_matrix(pose, rotor_joint, rotor_inertia),
            (Transmission::Gear(g), _) => [[rotor_inertia + g.inertia, 0.0], [0.0, 0.0]],
            (Transmission::Dyad(_), None) => unreachable!("a dyad placement has a pose"),
        }
    }

    /// Velocity-product joint forces, N m (none for the gear).
    pub fn velocity_forces(&self, pl: &Placement, phi_dot: V2) -> V2 {
        match (self, &pl.pose) {
            (Transmission::Dyad(d), Some(pose)) => d.velocity_forces(pose, phi_dot),
            _ => [0.0; 2],
        }
    }

    /// Gradient of the arms' weight potential, N m (the gear's parts are not weighed).
    pub fn gravity_forces(&self, pl: &Placement, g: f64) -> V2 {
        match (self, &pl.pose) {
            (Transmission::Dyad(d), Some(pose)) if g != 0.0 => d.gravity_forces(pose, g),
            _ => [0.0; 2],
        }
    }

    /// Potential of the arms' weight, J.
    pub fn potential(&self, pl: &Placement, g: f64) -> f64 {
        match (self, &pl.pose) {
            (Transmission::Dyad(d), Some(pose)) if g != 0.0 => d.potential(pose, g),
            _ => 0.0,
        }
    }

    /// The actuator's force along the arm-2 length for the joint-space
    /// reaction `x` (see [`Dyad::length_force`]); zero for the gear.
    pub fn length_force(&self, pl: &Placement, rates: &Rates, x: V2) -> f64 {
        match (self, &pl.pose) {
            (Transmission::Dyad(d), Some(pose)) => d.length_force(pose, rates, x),
            _ => 0.0,
        }
    }

    /// Reach |P - O| of an attachment point (zero for the gear).
    pub fn reach(&self, p: V2) -> f64 {
        match self {
            Transmission::Dyad(d) => d.reach(p),
            Transmission::Gear(_) => 0.0,
        }
    }

    /// Reach margin at reach `r` and arm length `l2`; infinite for the gear,
    /// which has no hard limit.
    pub fn margin(&self, reach: f64, l2: f64) -> f64 {
        match self {
            Transmission::Dyad(d) => d.margin(reach, l2),
            Transmission::Gear(_) => f64::INFINITY,
        }
    }

    /// Margin, reach and joint-1 motion from `w_a`, its rate and the arm.
    pub fn look(&self, x_a: f64, w: f64, w_dot: f64, arm: &ArmState) -> Look {
        match self {
            Transmission::Gear(g) => Look {
                margin: f64::INFINITY,
                margin_rate: 0.0,
                reach: 0.0,
                phi1: g.ratio * w,
                phi1_dot: g.ratio * w_dot,
                wd: w_dot,
            },
            Transmission::Dyad(dyad) => {
                let p = [x_a, w];
                let reach = dyad.reach(p);
                let margin = dyad.margin(reach, arm.l2);
                let margin_rate = dyad.margin_rate(reach, w, w_dot, arm.l2, arm.l2_dot);
                let (phi1, phi1_dot) = match dyad.pose(p, arm.l2) {
                    Ok(pose) => {
                        let rates = dyad.rates(&pose, w_dot, arm.l2_dot, arm.l2_ddot);
                        (pose.phi1(), rates.phi_dot[0])
                    }
                    Err(_) => (f64::NAN, f64::NAN),
                };
                Look {
                    margin,
                    margin_rate,
                    reach,
                    phi1,
                    phi1_dot,
                    wd: w_dot,
                }
            }
        }
    }
}

/// Joint friction (MODEL.md section 10): regularised Coulomb plus viscous.
#[derive(Debug, Clone, Copy, Default)]
pub struct Friction {
    /// Coulomb torques tau_c,i, N m.
    pub coulomb: [f64; 2],
    /// Viscous coefficients c_i, N m s/rad.
    pub viscous: [f64; 2],
    /// omega_eps, rad/s.
    pub smoothing: f64,
}

impl Friction {
    pub fn new(m: &MechanismConfig) -> Friction {
        Friction {
            coulomb: m.friction_coulomb,
            viscous: m.friction_viscous,
            smoothing: m.friction_smoothing,
        }
    }

    /// Whether any joint has friction.
    pub fn is_active(&self) -> bool {
        self.coulomb.iter().chain(&self.viscous).any(|&v| v != 0.0)
    }

    /// Joint torques `tau_i = -(tau_c,i tanh(omega_i / omega_eps) + c_i omega_i)`, N m.
    pub fn torques(&self, omega: V2) -> V2 {
        std::array::from_fn(|i| {
            let mut t = -self.viscous[i] * omega[i];
            if self.coulomb[i] != 0.0 {
                t -= self.coulomb[i] * (omega[i] / self.smoothing).tanh();
            }
            t
        })
    }
}

/// Arm-2 length and its first two time derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmState {
    /// m
    pub l2: f64,
    /// m/s
    pub l2_dot: f64,
    /// m/s^2
    pub l2_ddot: f64,
}

impl ArmState {
    /// A constant length.
    pub fn fixed(l2: f64) -> ArmState {
        ArmState {
            l2,
            l2_dot: 0.0,
            l2_ddot: 0.0,
        }
    }
}
