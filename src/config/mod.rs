//! The model configuration: one plain serde struct per section of MODEL.md,
//! with the paper's defaults, `--set` overrides and validation in one place.
//!
//! Every key has the name MODEL.md gives it (`beam.length`,
//! `generator.resistance`, ...). Unknown keys are rejected with their full
//! dotted path; out-of-range values are reported with the key, the value and
//! what is allowed.
//!
//! The sections are in [`sections`], reading files and overrides in
//! [`file`](mod@file); the model, its errors and its validation are here.

pub mod file;
pub mod sections;

pub use file::{apply_override, from_table, from_toml_str, parse_value};
pub use sections::*;

use serde::{Deserialize, Serialize};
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

/// `key = value` is not allowed, and what is: the one constructor of
/// [`ConfigError::OutOfRange`] that every validator (models, study files,
/// comparisons, sensitivity settings) uses.
pub fn bad(key: &str, value: impl fmt::Display, allowed: impl Into<String>) -> ConfigError {
    ConfigError::OutOfRange {
        key: key.to_string(),
        value: readable(value.to_string()),
        allowed: allowed.into(),
    }
}

/// A number's spelling as a person reads it: f64's `Display` writes 1e300
/// as 301 digits, so a number far from 1 is given in exponent form (and
/// 0.30000000000000004 is left as it is).
fn readable(value: String) -> String {
    match value.parse::<f64>() {
        Ok(v) if v.is_finite() && v != 0.0 && !(1e-5..1e15).contains(&v.abs()) => {
            format!("{v:e}")
        }
        _ => value,
    }
}

/// The most of anything a study counts (evaluations, members, points,
/// samples, starts): a million runs is days of computing, and a larger
/// number is a slip that would otherwise end in an allocation failure.
pub const COUNT_CAP: usize = 1_000_000;

/// `key = value` for a count: between `min` and [`COUNT_CAP`].
pub fn check_count(key: &str, value: usize, min: usize) -> Result<(), ConfigError> {
    if value < min {
        return Err(bad(key, value, format!("must be at least {min}")));
    }
    check_cap(key, value)
}

/// `key = value` for a count whose least value has a check of its own: at
/// most [`COUNT_CAP`].
pub fn check_cap(key: &str, value: usize) -> Result<(), ConfigError> {
    if value > COUNT_CAP {
        return Err(bad(key, value, format!("must be at most {COUNT_CAP}")));
    }
    Ok(())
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

    /// This model with one numeric key set (a MODEL.md key such as
    /// `mechanism.l2`, or one element such as `mechanism.friction_coulomb[0]`),
    /// the value kept exactly; the counterpart of [`Model::number`].
    pub fn with_number(&self, key: &str, value: f64) -> Result<Model, ConfigError> {
        self.with_overrides(&[format!("{key}={value:?}")])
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
            return Err(bad(
                "beam.elements",
                b.elements,
                "must be an integer from 1 to 2000",
            ));
        }
        positive("beam.area", b.area, "m^2")?;
        positive("beam.second_moment", b.second_moment, "m^4")?;
        positive("beam.density", b.density, "kg/m^3")?;
        positive("beam.youngs_modulus", b.youngs_modulus, "Pa")?;
        beam_scales(b)?;
        if !(b.damping_ratio.is_finite() && (0.0..1.0).contains(&b.damping_ratio)) {
            return Err(bad(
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
            return Err(bad(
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
                return Err(bad(
                    "generator.resistance",
                    r,
                    "must be a finite resistance >= 0 ohm, or \"open\"",
                ));
            }
            if r + g.internal_resistance <= 0.0 {
                return Err(bad(
                    "generator.resistance",
                    r,
                    "the closed circuit needs generator.resistance + generator.internal_resistance > 0 ohm",
                ));
            }
        }
        if let Capacitance::Farad(cap) = g.capacitance {
            if !(cap.is_finite() && cap > 0.0) {
                return Err(bad(
                    "generator.capacitance",
                    cap,
                    "must be a finite capacitance > 0 F, or \"none\" for no capacitor",
                ));
            }
        }
        let c = &self.controller;
        if m.kind == MechanismKind::Gear && c.kind == ControllerKind::RangeThreshold {
            return Err(bad(
                "controller.kind",
                "\"range-threshold\"",
                "must be \"none\" with mechanism.kind = \"gear\": a constant-ratio transmission has no arm to shorten",
            ));
        }
        if c.kind == ControllerKind::RangeThreshold {
            positive("controller.threshold", c.threshold, "rad")?;
            positive("controller.step", c.step, "m")?;
            if c.step >= m.l2 {
                return Err(bad(
                    "controller.step",
                    c.step,
                    format!("must be shorter than the arm, mechanism.l2 = {} m", m.l2),
                ));
            }
            positive("controller.rate", c.rate, "m/s")?;
            nonneg("controller.margin", c.margin, "m")?;
            positive("controller.l2_min", c.l2_min, "m")?;
            if c.l2_min > m.l2 {
                return Err(bad(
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
                return Err(bad(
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
        if s.duration > 1.0e6 {
            return Err(bad(
                "simulation.duration",
                s.duration,
                "must be at most 1e6 s (the vibration of interest dies out within seconds)",
            ));
        }
        positive("simulation.output_step", s.output_step, "s")?;
        if s.output_step > s.duration {
            return Err(bad(
                "simulation.output_step",
                s.output_step,
                format!("must not exceed simulation.duration = {} s", s.duration),
            ));
        }
        if s.duration / s.output_step > 1.0e8 {
            return Err(bad(
                "simulation.output_step",
                s.output_step,
                "gives more than 1e8 output rows; use a larger step",
            ));
        }
        nonneg("simulation.limit_tolerance", s.limit_tolerance, "m")?;
        finite("simulation.gravity", s.gravity)?;
        let v = &self.solver;
        if !(v.tolerance.is_finite() && v.tolerance > 1.0e-14 && v.tolerance <= 1.0e-2) {
            return Err(bad(
                "solver.tolerance",
                v.tolerance,
                "must be in (1e-14, 1e-2]",
            ));
        }
        if v.max_steps < 10 {
            return Err(bad("solver.max_steps", v.max_steps, "must be at least 10"));
        }
        if v.audit_refinements > 4 {
            return Err(bad(
                "solver.audit_refinements",
                v.audit_refinements,
                "must be 0 to 4 (each one a 10x tighter tolerance)",
            ));
        }
        Ok(())
    }
}

/// The beam's element matrices in f64: each element's stiffness (`E I / h`
/// to `12 E I / h^3`), mass (`rho A h` to `rho A h^3`) and their ratio (the
/// square of its frequencies, `E I / (rho A h^4)`) must lie within
/// [`BEAM_SCALE`] of 1, or the modes are lost to overflow. The key named is
/// the one farthest (in decades) from its default.
fn beam_scales(b: &sections::BeamConfig) -> Result<(), ConfigError> {
    let h = b.length / b.elements as f64;
    let (ei, rho_a) = (b.youngs_modulus * b.second_moment, b.density * b.area);
    let scales = [
        ("the stiffness E I / h^3", ei / h.powi(3), "N/m"),
        ("the stiffness E I / h", ei / h, "N m"),
        ("the mass rho A h", rho_a * h, "kg"),
        ("the rotary mass rho A h^3", rho_a * h.powi(3), "kg m^2"),
        (
            "the frequency scale E I / (rho A h^4)",
            ei / (rho_a * h.powi(4)),
            "1/s^2",
        ),
    ];
    let Some((what, v, unit)) = scales
        .into_iter()
        .find(|(_, v, _)| !(v.is_finite() && (1.0 / BEAM_SCALE..=BEAM_SCALE).contains(v)))
    else {
        return Ok(());
    };
    let d = sections::BeamConfig::default();
    let keys = [
        ("beam.length", b.length, d.length, "m"),
        ("beam.area", b.area, d.area, "m^2"),
        (
            "beam.second_moment",
            b.second_moment,
            d.second_moment,
            "m^4",
        ),
        ("beam.density", b.density, d.density, "kg/m^3"),
        (
            "beam.youngs_modulus",
            b.youngs_modulus,
            d.youngs_modulus,
            "Pa",
        ),
    ];
    let (key, value, default, key_unit) = keys
        .into_iter()
        .max_by(|a, b| {
            (a.1 / a.2)
                .log10()
                .abs()
                .total_cmp(&(b.1 / b.2).log10().abs())
        })
        .expect("five keys");
    Err(bad(
        key,
        value,
        format!(
            "with beam.elements = {} (elements of h = {h:.3e} m), E I = {ei:.3e} N m^2 and rho A = {rho_a:.3e} kg/m, \
             {what} of an element is {v:.3e} {unit}, outside the {:e} to {:e} that f64 holds the beam's \
             modes in; bring {key} (in {key_unit}) nearer its default {}",
            b.elements,
            1.0 / BEAM_SCALE,
            BEAM_SCALE,
            default
        ),
    ))
}

/// The widest scale, either side of 1, of the beam's element matrices.
const BEAM_SCALE: f64 = 1e100;

fn finite(key: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(bad(key, v, "must be a finite number"))
    }
}

fn positive(key: &str, v: f64, unit: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(key, v, format!("must be > 0 {unit}")))
    }
}

fn nonneg(key: &str, v: f64, unit: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(bad(key, v, format!("must be >= 0 {unit}")))
    }
}

fn node_ok(key: &str, node: usize, nodes: usize, w_fixed: bool) -> Result<(), ConfigError> {
    if node < 1 || node > nodes {
        return Err(bad(
            key,
            node,
            format!("must be a beam node from 1 to {nodes} (beam.elements + 1)"),
        ));
    }
    if w_fixed {
        return Err(bad(
            key,
            node,
            "is a support whose displacement w is fixed; choose a node that can move",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_number_set_by_key_reads_back_exactly() {
        let x = 0.212_345_678_901_234_5;
        let m = Model::default().with_number("mechanism.l2", x).unwrap();
        assert_eq!(m.number("mechanism.l2"), Some(x));
        assert_eq!(m.mechanism.l2, x);
        let f = Model::default()
            .with_number("mechanism.friction_coulomb[1]", 0.003)
            .unwrap();
        assert_eq!(f.mechanism.friction_coulomb, [0.0, 0.003]);
        // integers read as floats; an unknown key is an error that names it
        assert_eq!(m.number("beam.elements"), Some(10.0));
        let e = m.with_number("beam.lenght", 1.0).unwrap_err().to_string();
        assert!(e.contains("beam.lenght"), "{e}");
    }

    #[test]
    fn an_error_spells_a_far_off_number_in_exponent_form_only() {
        for (v, shown) in [
            (1e300, "1e300"),
            (-2.5e-40, "-2.5e-40"),
            (0.1 + 0.2, "0.30000000000000004"),
            (12.5, "12.5"),
            (0.0, "0"),
        ] {
            let e = bad("beam.length", v, "").to_string();
            assert!(
                e.starts_with(&format!("beam.length = {shown}:")),
                "{v}: {e}"
            );
        }
        assert!(bad("generator.resistance", "short", "")
            .to_string()
            .contains("= short"));
    }
}
