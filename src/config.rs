//! The model configuration: one plain serde struct per section of MODEL.md,
//! with the paper's defaults, `--set` overrides and validation in one place.
//!
//! Every key has the name MODEL.md gives it (`beam.length`,
//! `generator.resistance`, ...). Unknown keys are rejected with their full
//! dotted path; out-of-range values are reported with the key, the value and
//! what is allowed.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use thiserror::Error;

/// A configuration problem, phrased for the person who wrote the file.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum ConfigError {
    /// A value outside its allowed range.
    #[error("{key} = {value}: {allowed}")]
    OutOfRange {
        key: String,
        value: String,
        allowed: String,
    },
    /// The file or override could not be read as a model.
    #[error("{0}")]
    Parse(String),
}

impl ConfigError {
    fn range(key: &str, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        ConfigError::OutOfRange {
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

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
    /// How the beam enters the simulation: reduced (the fast default) or
    /// the full finite-element model (the reference).
    pub reduction: ReductionKind,
}

impl Default for SolverConfig {
    fn default() -> Self {
        SolverConfig {
            tolerance: 1.0e-7,
            max_steps: 2_000_000,
            reduction: ReductionKind::None,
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

/// The whole model: what `vamp simulate` runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Model {
    pub beam: BeamConfig,
    pub mechanism: MechanismConfig,
    pub generator: GeneratorConfig,
    pub controller: ControllerConfig,
    pub initial: InitialConfig,
    pub excitation: ExcitationConfig,
    pub simulation: SimulationConfig,
    pub solver: SolverConfig,
}

impl Model {
    /// Read a model from TOML text; keys not given keep MODEL.md's defaults.
    pub fn from_toml_str(text: &str) -> Result<Model, ConfigError> {
        from_toml_str(text)
    }

    /// Build a model from a TOML table, naming the full key of any unknown or mistyped field.
    pub fn from_table(table: toml::Table) -> Result<Model, ConfigError> {
        from_table(table)
    }

    /// This model with a model file's keys (a table nested by section) on top.
    pub fn overlay(&self, file: toml::Table) -> Result<Model, ConfigError> {
        let mut table = self.to_table();
        for (section, value) in file {
            match (table.get_mut(&section), value) {
                (Some(toml::Value::Table(dst)), toml::Value::Table(src)) => {
                    for (k, v) in src {
                        dst.insert(k, v);
                    }
                }
                (_, value) => {
                    table.insert(section, value);
                }
            }
        }
        Model::from_table(table)
    }

    /// This model as a TOML table (the layout of a model file).
    pub fn to_table(&self) -> toml::Table {
        match toml::Value::try_from(self) {
            Ok(toml::Value::Table(t)) => t,
            _ => unreachable!("a Model always serialises to a table"),
        }
    }

    /// The numeric value of a `section.key` of this model, if it has one
    /// (an integer read as a float).
    pub fn number(&self, key: &str) -> Option<f64> {
        let (section, name) = key.split_once('.')?;
        let t = self.to_table();
        let v = t.get(section)?.as_table()?.get(name)?;
        v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
    }

    /// This model as TOML text that `Model::from_toml_str` reads back unchanged.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a Model always serialises")
    }

    /// Apply `key=value` overrides (MODEL.md keys) and validate the result.
    pub fn with_overrides<S: AsRef<str>>(&self, sets: &[S]) -> Result<Model, ConfigError> {
        let mut table = self.to_table();
        for s in sets {
            apply_override(&mut table, s.as_ref())?;
        }
        Model::from_table(table)
    }

    /// Whether the transmission is the constant-ratio gear.
    pub fn is_gear(&self) -> bool {
        self.mechanism.kind == MechanismKind::Gear
    }

    /// The open-circuit flag and the finite resistance, if any.
    pub fn external_resistance(&self) -> Option<f64> {
        match self.generator.resistance {
            Resistance::Ohm(r) => Some(r),
            Resistance::Open => None,
        }
    }

    /// Check every value against what the physics allows. Geometric checks that
    /// need the assembled beam (reach at the initial state) are done by the simulator.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let b = &self.beam;
        positive("beam.length", b.length, "m")?;
        if b.elements < 1 || b.elements > 2000 {
            return Err(ConfigError::range(
                "beam.elements",
                b.elements,
                "must be an integer from 1 to 2000",
            ));
        }
        positive("beam.area", b.area, "m^2")?;
        positive("beam.second_moment", b.second_moment, "m^4")?;
        positive("beam.density", b.density, "kg/m^3")?;
        positive("beam.youngs_modulus", b.youngs_modulus, "Pa")?;
        if !(b.damping_ratio.is_finite() && (0.0..1.0).contains(&b.damping_ratio)) {
            return Err(ConfigError::range(
                "beam.damping_ratio",
                b.damping_ratio,
                "must be in [0, 1)",
            ));
        }
        let nodes = b.elements + 1;
        let [left, right] = b.supports.ends();
        let w_fixed = |node: usize| (node == 1 && left.0) || (node == nodes && right.0);
        let m = &self.mechanism;
        node_ok(
            "mechanism.attach_node",
            m.attach_node,
            nodes,
            w_fixed(m.attach_node),
        )?;
        finite("mechanism.pivot_height", m.pivot_height)?;
        finite("mechanism.pivot_offset", m.pivot_offset)?;
        positive("mechanism.l1", m.l1, "m")?;
        positive("mechanism.l2", m.l2, "m")?;
        for i in 0..2 {
            nonneg(&format!("mechanism.mass[{i}]"), m.mass[i], "kg")?;
            nonneg(&format!("mechanism.inertia[{i}]"), m.inertia[i], "kg m^2")?;
            finite(&format!("mechanism.com[{i}]"), m.com[i])?;
            nonneg(
                &format!("mechanism.friction_coulomb[{i}]"),
                m.friction_coulomb[i],
                "N m",
            )?;
            nonneg(
                &format!("mechanism.friction_viscous[{i}]"),
                m.friction_viscous[i],
                "N m s/rad",
            )?;
        }
        positive(
            "mechanism.friction_smoothing",
            m.friction_smoothing,
            "rad/s",
        )?;
        positive("mechanism.gear_ratio", m.gear_ratio, "rad/m")?;
        nonneg("mechanism.gear_inertia", m.gear_inertia, "kg m^2")?;
        let g = &self.generator;
        if g.joint != 1 && g.joint != 2 {
            return Err(ConfigError::range(
                "generator.joint",
                g.joint,
                "must be 1 (rotor on arm 1) or 2 (rotor at the elbow)",
            ));
        }
        nonneg("generator.k_phi", g.k_phi, "V s/rad")?;
        nonneg(
            "generator.internal_resistance",
            g.internal_resistance,
            "ohm",
        )?;
        nonneg("generator.inductance", g.inductance, "H")?;
        nonneg("generator.rotor_inertia", g.rotor_inertia, "kg m^2")?;
        if let Resistance::Ohm(r) = g.resistance {
            if !(r.is_finite() && r >= 0.0) {
                return Err(ConfigError::range(
                    "generator.resistance",
                    r,
                    "must be a finite resistance >= 0 ohm, or \"open\"",
                ));
            }
            if r + g.internal_resistance <= 0.0 {
                return Err(ConfigError::range(
                    "generator.resistance",
                    r,
                    "the closed circuit needs generator.resistance + generator.internal_resistance > 0 ohm",
                ));
            }
        }
        if let Capacitance::Farad(cap) = g.capacitance {
            if !(cap.is_finite() && cap > 0.0) {
                return Err(ConfigError::range(
                    "generator.capacitance",
                    cap,
                    "must be a finite capacitance > 0 F, or \"none\" for no capacitor",
                ));
            }
        }
        let c = &self.controller;
        if m.kind == MechanismKind::Gear && c.kind == ControllerKind::RangeThreshold {
            return Err(ConfigError::range(
                "controller.kind",
                "\"range-threshold\"",
                "must be \"none\" with mechanism.kind = \"gear\": a constant-ratio transmission has no arm to shorten",
            ));
        }
        if c.kind == ControllerKind::RangeThreshold {
            positive("controller.threshold", c.threshold, "rad")?;
            positive("controller.step", c.step, "m")?;
            if c.step >= m.l2 {
                return Err(ConfigError::range(
                    "controller.step",
                    c.step,
                    format!("must be shorter than the arm, mechanism.l2 = {} m", m.l2),
                ));
            }
            positive("controller.rate", c.rate, "m/s")?;
            nonneg("controller.margin", c.margin, "m")?;
            positive("controller.l2_min", c.l2_min, "m")?;
            if c.l2_min > m.l2 {
                return Err(ConfigError::range(
                    "controller.l2_min",
                    c.l2_min,
                    format!(
                        "must not exceed the initial arm length mechanism.l2 = {} m",
                        m.l2
                    ),
                ));
            }
        }
        let i = &self.initial;
        node_ok(
            "initial.force_node",
            i.force_node,
            nodes,
            w_fixed(i.force_node),
        )?;
        finite("initial.w_attach", i.w_attach)?;
        let s = &self.simulation;
        let e = &self.excitation;
        if e.kind == ExcitationKind::Harmonic {
            node_ok("excitation.node", e.node, nodes, w_fixed(e.node))?;
            finite("excitation.amplitude", e.amplitude)?;
            positive("excitation.frequency", e.frequency, "Hz")?;
            positive("excitation.steady_window", e.steady_window, "s")?;
            if e.steady_window > s.duration {
                return Err(ConfigError::range(
                    "excitation.steady_window",
                    e.steady_window,
                    format!(
                        "must not be longer than the run, simulation.duration = {} s",
                        s.duration
                    ),
                ));
            }
        }
        positive("simulation.duration", s.duration, "s")?;
        positive("simulation.output_step", s.output_step, "s")?;
        if s.output_step > s.duration {
            return Err(ConfigError::range(
                "simulation.output_step",
                s.output_step,
                format!("must not exceed simulation.duration = {} s", s.duration),
            ));
        }
        if s.duration / s.output_step > 1.0e8 {
            return Err(ConfigError::range(
                "simulation.output_step",
                s.output_step,
                "gives more than 1e8 output rows; use a larger step",
            ));
        }
        nonneg("simulation.limit_tolerance", s.limit_tolerance, "m")?;
        finite("simulation.gravity", s.gravity)?;
        let v = &self.solver;
        if !(v.tolerance.is_finite() && v.tolerance > 1.0e-14 && v.tolerance <= 1.0e-2) {
            return Err(ConfigError::range(
                "solver.tolerance",
                v.tolerance,
                "must be in (1e-14, 1e-2]",
            ));
        }
        if v.max_steps < 10 {
            return Err(ConfigError::range(
                "solver.max_steps",
                v.max_steps,
                "must be at least 10",
            ));
        }
        Ok(())
    }
}

/// Deserialize any configuration type (a model, a study file) from a TOML
/// table, naming the full dotted path of an unknown or mistyped key.
pub fn from_table<T: serde::de::DeserializeOwned>(table: toml::Table) -> Result<T, ConfigError> {
    let value = toml::Value::Table(table);
    serde_path_to_error::deserialize(value.clone()).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner().to_string();
        if let Some(msg) = unknown_key_message(&value, &path, &inner) {
            return ConfigError::Parse(msg);
        }
        // the path is given in front; drop the TOML reader's own "in `key`" line
        let inner = inner
            .lines()
            .filter(|l| !l.starts_with("in `"))
            .collect::<Vec<_>>()
            .join(" ");
        let inner = inner.trim_end();
        if path.is_empty() || path == "." {
            ConfigError::Parse(inner.to_string())
        } else {
            ConfigError::Parse(format!("{path}: {inner}"))
        }
    })
}

/// The message for an unknown key: the whole dotted key (for an unknown
/// section, with the keys given under it), the nearest valid key where one
/// is close, and the valid keys or sections at that level. `None` when
/// `inner` is not serde's "unknown field" error.
fn unknown_key_message(value: &toml::Value, path: &str, inner: &str) -> Option<String> {
    let first = inner.lines().next().unwrap_or("");
    let rest = first.trim().strip_prefix("unknown field `")?;
    let (field, rest) = rest.split_once('`')?;
    let expected: Vec<&str> = rest
        .split('`')
        .skip(1)
        .step_by(2)
        .filter(|s| !s.is_empty())
        .collect();
    // the unknown key's parent path ("" at the top level) and its value
    let parent = path
        .strip_suffix(field)
        .map(|p| p.trim_end_matches('.'))
        .unwrap_or("");
    let join = |a: &str, b: &str| {
        if a.is_empty() {
            b.to_string()
        } else {
            format!("{a}.{b}")
        }
    };
    let full = join(parent, field);
    let mut node = value;
    for part in full.split('.') {
        node = node.get(part)?;
    }
    // an unknown section: name the keys given under it
    let (named, suggestion) = match node.as_table() {
        Some(t) if !t.is_empty() => {
            let keys: Vec<String> = t.keys().map(|k| format!("`{}`", join(&full, k))).collect();
            let first = t.keys().next().map(String::as_str).unwrap_or("");
            (
                keys.join(", "),
                nearest(field, &expected).map(|s| format!("`{}`", join(&join(parent, s), first))),
            )
        }
        _ => (
            format!("`{full}`"),
            nearest(field, &expected).map(|s| format!("`{}`", join(parent, s))),
        ),
    };
    let mut msg = if node.is_table() {
        format!("{named}: unknown field: `{full}` is not a section")
    } else {
        format!("{named}: unknown field `{field}`")
    };
    if !parent.is_empty() {
        msg.push_str(&format!(" in [{parent}]"));
    }
    if let Some(s) = suggestion {
        msg.push_str(&format!("; did you mean {s}?"));
    }
    if !expected.is_empty() {
        let level = if parent.is_empty() {
            "the sections are".to_string()
        } else {
            format!("the keys of [{parent}] are")
        };
        msg.push_str(&format!(" ({level} {})", expected.join(", ")));
    }
    Some(msg)
}

/// The candidate closest to `word` by edit distance, when it is close
/// (at most a third of the word's length, and at least one edit allowed).
fn nearest<'c>(word: &str, candidates: &[&'c str]) -> Option<&'c str> {
    let limit = (word.chars().count() / 3).max(1);
    candidates
        .iter()
        .map(|c| (levenshtein(word, c), *c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// The edit distance (insertions, deletions, substitutions) between two words.
fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = if ca == *cb {
                prev
            } else {
                1 + prev.min(cur).min(row[j])
            };
            prev = cur;
        }
    }
    row[b.len()]
}

/// Parse TOML text into any configuration type, keys named as in [`from_table`].
pub fn from_toml_str<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, ConfigError> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ConfigError::Parse(e.to_string()))?;
    from_table(table)
}

fn finite(key: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::range(key, v, "must be a finite number"))
    }
}

fn positive(key: &str, v: f64, unit: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::range(key, v, format!("must be > 0 {unit}")))
    }
}

fn nonneg(key: &str, v: f64, unit: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::range(key, v, format!("must be >= 0 {unit}")))
    }
}

fn node_ok(key: &str, node: usize, nodes: usize, w_fixed: bool) -> Result<(), ConfigError> {
    if node < 1 || node > nodes {
        return Err(ConfigError::range(
            key,
            node,
            format!("must be a beam node from 1 to {nodes} (beam.elements + 1)"),
        ));
    }
    if w_fixed {
        return Err(ConfigError::range(
            key,
            node,
            "is a support whose displacement w is fixed; choose a node that can move",
        ));
    }
    Ok(())
}

/// Parse a `--set` value: TOML syntax where it parses (numbers, arrays,
/// quoted strings), otherwise a bare word taken as a string (`open`, `left`).
pub fn parse_value(text: &str) -> toml::Value {
    let doc = format!("v = {text}");
    match doc.parse::<toml::Table>() {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| toml::Value::String(text.into())),
        Err(_) => toml::Value::String(text.trim().to_string()),
    }
}

/// Set `section.key=value` in a model table.
pub fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), ConfigError> {
    let (key, value) = assignment.split_once('=').ok_or_else(|| {
        ConfigError::Parse(format!(
            "override `{assignment}` is not of the form KEY=VALUE (for example mechanism.l2=0.21)"
        ))
    })?;
    let key = key.trim();
    let parts: Vec<&str> = key.split('.').collect();
    if parts.len() != 2 || parts.iter().any(|p| p.is_empty()) {
        return Err(ConfigError::Parse(format!(
            "override key `{key}` must be SECTION.KEY, for example generator.resistance"
        )));
    }
    let section = table
        .entry(parts[0].to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let section = section.as_table_mut().ok_or_else(|| {
        ConfigError::Parse(format!("`{}` is not a section of the model", parts[0]))
    })?;
    section.insert(parts[1].to_string(), parse_value(value.trim()));
    Ok(())
}
