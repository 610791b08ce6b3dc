//! The sections of a model, one plain serde struct per section of
//! MODEL.md with the paper's defaults: the beam, the mechanism, the
//! generator, the controller, the initial state, the excitation, the
//! simulation and the solver.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// Boundary conditions at the two beam ends (first word: node 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Supports {
    PinnedPinned,
    ClampedClamped,
    ClampedPinned,
    ClampedFree,
}

impl Supports {
    /// (fixes w, fixes theta) at the left and right ends.
    pub fn ends(self) -> [(bool, bool); 2] {
        const PINNED: (bool, bool) = (true, false);
        const CLAMPED: (bool, bool) = (true, true);
        const FREE: (bool, bool) = (false, false);
        match self {
            Supports::PinnedPinned => [PINNED, PINNED],
            Supports::ClampedClamped => [CLAMPED, CLAMPED],
            Supports::ClampedPinned => [CLAMPED, PINNED],
            Supports::ClampedFree => [CLAMPED, FREE],
        }
    }
}

/// `beam.*`: the Euler-Bernoulli beam and its finite-element mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BeamConfig {
    /// m
    pub length: f64,
    pub elements: usize,
    /// m^2
    pub area: f64,
    /// m^4
    pub second_moment: f64,
    /// kg/m^3
    pub density: f64,
    /// Pa
    pub youngs_modulus: f64,
    pub supports: Supports,
    /// Rayleigh damping ratio of the first two bare-beam modes.
    pub damping_ratio: f64,
}

impl Default for BeamConfig {
    fn default() -> Self {
        BeamConfig {
            length: 1.0,
            elements: 10,
            area: 1.0e-3,
            second_moment: 1.0e-8,
            density: 7.8e3,
            youngs_modulus: 2.1e9,
            supports: Supports::PinnedPinned,
            damping_ratio: 0.005,
        }
    }
}

/// Which assembly branch of the dyad.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Elbow {
    /// The elbow lies to the left of the direction pivot -> end.
    Right,
    Left,
}

/// Which transmission drives the generator (MODEL.md section 11).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MechanismKind {
    /// The two-arm linkage near its singular position (sections 3-5).
    Dyad,
    /// A transmission of constant ratio: gearbox, belt or ball screw.
    Gear,
}

/// `mechanism.*`: the transmission between the beam and the generator:
/// the two-arm dyad (default) or a constant-ratio gear, and joint friction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MechanismConfig {
    pub kind: MechanismKind,
    pub attach_node: usize,
    /// m
    pub pivot_height: f64,
    /// m
    pub pivot_offset: f64,
    /// m
    pub l1: f64,
    /// m, initial length of the telescopic arm 2
    pub l2: f64,
    /// kg
    pub mass: [f64; 2],
    /// kg m^2 about each mass centre
    pub inertia: [f64; 2],
    /// m from each arm's proximal joint
    pub com: [f64; 2],
    pub elbow: Elbow,
    /// Coulomb torque at joints 1 and 2, N m.
    pub friction_coulomb: [f64; 2],
    /// Viscous coefficient at joints 1 and 2, N m s/rad.
    pub friction_viscous: [f64; 2],
    /// omega_eps of the regularised Coulomb law `tanh(omega / omega_eps)`, rad/s.
    pub friction_smoothing: f64,
    /// Gear ratio G, rad/m: the generator shaft turns at G w_a.
    pub gear_ratio: f64,
    /// Inertia of the transmission on the generator shaft, kg m^2.
    pub gear_inertia: f64,
}

impl Default for MechanismConfig {
    fn default() -> Self {
        MechanismConfig {
            attach_node: 4,
            pivot_height: 0.40,
            pivot_offset: 0.0,
            l1: 0.20,
            l2: 0.224,
            mass: [1.0, 1.0],
            inertia: [0.05, 0.05],
            com: [0.10, 0.10],
            elbow: Elbow::Right,
            kind: MechanismKind::Dyad,
            friction_coulomb: [0.0, 0.0],
            friction_viscous: [0.0, 0.0],
            friction_smoothing: 0.01,
            gear_ratio: 7.5769,
            gear_inertia: 0.0,
        }
    }
}

/// The external resistance: a finite value in ohm, or an open circuit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Resistance {
    Ohm(f64),
    Open,
}

impl Serialize for Resistance {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Resistance::Ohm(r) => s.serialize_f64(*r),
            Resistance::Open => s.serialize_str("open"),
        }
    }
}

impl<'de> Deserialize<'de> for Resistance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Resistance;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a resistance in ohm (a number) or \"open\"")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Resistance, E> {
                Ok(Resistance::Ohm(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Resistance, E> {
                Ok(Resistance::Ohm(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Resistance, E> {
                Ok(Resistance::Ohm(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Resistance, E> {
                if v == "open" {
                    Ok(Resistance::Open)
                } else {
                    Err(E::custom(format!(
                        "`{v}` is not a resistance: give a number in ohm or \"open\""
                    )))
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// A capacitor in series with the resistor: none, or a capacitance in farad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Capacitance {
    None,
    Farad(f64),
}

impl Serialize for Capacitance {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Capacitance::Farad(c) => s.serialize_f64(*c),
            Capacitance::None => s.serialize_str("none"),
        }
    }
}

impl<'de> Deserialize<'de> for Capacitance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Capacitance;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a capacitance in farad (a number) or \"none\"")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Capacitance, E> {
                Ok(Capacitance::Farad(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Capacitance, E> {
                Ok(Capacitance::Farad(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Capacitance, E> {
                Ok(Capacitance::Farad(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Capacitance, E> {
                if v == "none" {
                    Ok(Capacitance::None)
                } else {
                    Err(E::custom(format!(
                        "`{v}` is not a capacitance: give a number in farad or \"none\""
                    )))
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// `generator.*`: the DC generator on one dyad joint and its circuit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeneratorConfig {
    /// 1: rotor on arm 1 against the ground; 2: at the elbow.
    pub joint: u8,
    /// V s/rad
    pub k_phi: f64,
    /// ohm
    pub internal_resistance: f64,
    /// H
    pub inductance: f64,
    /// ohm or "open"
    pub resistance: Resistance,
    /// kg m^2
    pub rotor_inertia: f64,
    /// F, in series with the resistor, or "none"
    pub capacitance: Capacitance,
}

impl Default for GeneratorConfig {
    fn default() -> Self {
        GeneratorConfig {
            joint: 1,
            k_phi: 1.0,
            internal_resistance: 1.0,
            inductance: 0.01,
            resistance: Resistance::Ohm(10.0),
            rotor_inertia: 0.0,
            capacitance: Capacitance::None,
        }
    }
}

/// Which arm-length controller runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    None,
    RangeThreshold,
}

/// `controller.*`: the arm-length control of MODEL.md section 5.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    pub kind: ControllerKind,
    /// rad
    pub threshold: f64,
    /// m per ramp
    pub step: f64,
    /// m/s mean shortening speed
    pub rate: f64,
    /// m of reach margin kept after a ramp
    pub margin: f64,
    /// m, shortest arm 2
    pub l2_min: f64,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        ControllerConfig {
            kind: ControllerKind::None,
            threshold: 0.16,
            step: 0.002,
            rate: 0.01,
            margin: 0.001,
            l2_min: 0.201,
        }
    }
}

/// `initial.*`: the released static deflection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialConfig {
    pub force_node: usize,
    /// m
    pub w_attach: f64,
}

impl Default for InitialConfig {
    fn default() -> Self {
        InitialConfig {
            force_node: 4,
            w_attach: -0.02,
        }
    }
}

/// Which external force acts on the beam.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExcitationKind {
    None,
    Harmonic,
}

/// `excitation.*`: a harmonic transverse force `F sin(2 pi f t)` at one node (MODEL.md section 10).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExcitationConfig {
    pub kind: ExcitationKind,
    /// Beam node of the force (its w must be free).
    pub node: usize,
    /// N
    pub amplitude: f64,
    /// Hz
    pub frequency: f64,
    /// s at the end of the run over which the steady amplitude is measured
    pub steady_window: f64,
}

impl Default for ExcitationConfig {
    fn default() -> Self {
        ExcitationConfig {
            kind: ExcitationKind::None,
            node: 6,
            amplitude: 0.0,
            frequency: 2.5,
            steady_window: 2.0,
        }
    }
}

/// `simulation.*`: the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationConfig {
    /// s
    pub duration: f64,
    /// s
    pub output_step: f64,
    /// m
    pub limit_tolerance: f64,
    /// m/s^2, acting in -y
    pub gravity: f64,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        SimulationConfig {
            duration: 10.0,
            output_step: 1.0e-3,
            limit_tolerance: 1.0e-4,
            gravity: 0.0,
        }
    }
}

/// `solver.*`: integrator settings (vamp's own keys, not MODEL.md's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverConfig {
    /// Local error tolerance, relative to the initial energy scale of each state.
    pub tolerance: f64,
    /// Upper bound on integrator steps before the run is declared diverged.
    pub max_steps: usize,
    /// How the beam enters the simulation: the full finite-element model (the
    /// default and the reference) or a reduced beam.
    pub reduction: ReductionKind,
    /// How many times a run whose energy audit misses MODEL.md's 1e-6 of
    /// E(0) is repeated at a 10x tighter tolerance before it counts as
    /// diverged.
    pub audit_refinements: u32,
}

impl Default for SolverConfig {
    fn default() -> Self {
        SolverConfig {
            tolerance: 1.0e-7,
            max_steps: 2_000_000,
            reduction: ReductionKind::None,
            audit_refinements: 2,
        }
    }
}

/// `solver.reduction`: the beam model the simulation integrates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReductionKind {
    /// Every mode of the finite-element beam.
    None,
    /// The lowest modes of the beam carrying the transmission's added mass
    /// at rest, with the static shapes of the attachment force and of the
    /// other loads (modal truncation with static correction).
    Modal,
}
