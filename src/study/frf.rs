//! Frequency-response studies: the steady amplitude of `w_a` under a
//! harmonic force swept over a band, simulated from rest (the controller
//! runs under the force too), beside the linear frequency response of the
//! modal analysis, `|(i W - A)^-1 b F|`.
//!
//! Point k of the band is request k of stream 0, so the records, the journal
//! and the outputs do not depend on the thread count; a resume answers every
//! finished frequency from the journal.

use super::evaluate::{Evaluation, Evaluator};
use super::space::Point;
use super::spec::{in_file, read_file, Base, Objective, Robust, StudyInfo, StudySpec, Variable};
use crate::config::{bad, ConfigError, Model};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[frf]`: the band, the force and the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrfSettings {
    /// Lowest frequency, Hz.
    pub f_min: f64,
    /// Highest frequency, Hz.
    pub f_max: f64,
    /// Frequencies in the band.
    #[serde(default = "default_points")]
    pub points: usize,
    /// Log-spaced frequencies (else linear).
    #[serde(default)]
    pub log: bool,
    /// Force amplitude F, N.
    pub amplitude: f64,
    /// Node of the force (default: the base's excitation.node).
    pub node: Option<usize>,
    /// Time from rest before the measuring window, s.
    pub settle_s: f64,
    /// The window over which the steady amplitude is measured, s.
    #[serde(default = "default_window")]
    pub window_s: f64,
}

fn default_points() -> usize {
    41
}
fn default_window() -> f64 {
    2.0
}

/// A frequency-response study file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrfStudy {
    pub study: StudyInfo,
    #[serde(default)]
    pub base: Base,
    pub frf: FrfSettings,
}

impl FrfStudy {
    /// Check the band and the run.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let f = &self.frf;
        if !(f.f_min.is_finite() && f.f_min > 0.0) {
            return Err(bad("frf.f_min", f.f_min, "must be > 0 Hz"));
        }
        if !(f.f_max.is_finite() && f.f_max > f.f_min) {
            return Err(bad(
                "frf.f_max",
                f.f_max,
                format!("must be above frf.f_min = {} Hz", f.f_min),
            ));
        }
        if f.points < 2 || f.points > 2000 {
            return Err(bad("frf.points", f.points, "must be from 2 to 2000"));
        }
        if !(f.amplitude.is_finite() && f.amplitude != 0.0) {
            return Err(bad(
                "frf.amplitude",
                f.amplitude,
                "must be a finite, non-zero force in N",
            ));
        }
        if !(f.settle_s.is_finite() && f.settle_s >= 0.0) {
            return Err(bad("frf.settle_s", f.settle_s, "must be >= 0 s"));
        }
        if !(f.window_s.is_finite() && f.window_s > 0.0) {
            return Err(bad("frf.window_s", f.window_s, "must be > 0 s"));
        }
        Ok(())
    }

    /// The frequencies of the band, Hz.
    pub fn frequencies(&self) -> Vec<f64> {
        let f = &self.frf;
        let v = self.variable();
        (0..f.points)
            .map(|k| v.value(k as f64 / (f.points - 1) as f64))
            .collect()
    }

    fn variable(&self) -> Variable {
        Variable::numeric(
            "excitation.frequency",
            self.frf.f_min,
            self.frf.f_max,
            self.frf.log,
        )
    }

    /// The study as the evaluator runs it: the frequency the one variable,
    /// the force on from rest, the steady amplitude the objective.
    pub fn as_spec(&self) -> StudySpec {
        let f = &self.frf;
        let mut base = self.base.clone();
        base.set.extend([
            "excitation.kind=harmonic".to_string(),
            format!("excitation.amplitude={:?}", f.amplitude),
            "initial.w_attach=0".to_string(),
            format!("simulation.duration={:?}", f.settle_s + f.window_s),
            format!("excitation.steady_window={:?}", f.window_s),
        ]);
        if let Some(n) = f.node {
            base.set.push(format!("excitation.node={n}"));
        }
        StudySpec {
            study: self.study.clone(),
            base,
            variables: vec![self.variable()],
            objective: Objective {
                score: "steady_amplitude_m".into(),
                robust: Some(Robust::None),
                ..Objective::default()
            },
            constraints: Vec::new(),
            optimiser: Default::default(),
            evaluation: Default::default(),
            sensitivity: None,
            designs: Vec::new(),
        }
    }
}

/// One frequency of the band.
#[derive(Debug, Clone, Serialize)]
pub struct FrfPoint {
    /// Hz
    pub frequency_hz: f64,
    /// The simulated run (its scores: steady_amplitude_m, final_l2, ...).
    pub evaluation: Evaluation,
    /// Linear steady amplitude of w_a, m (null where the analysis fails).
    pub linear_amplitude_m: Option<f64>,
    /// Linear steady amplitude of the current, A.
    pub linear_current_a: Option<f64>,
}

/// Run the band: every frequency simulated (in parallel, journaled) and
/// its linear response.
pub fn run(ev: &Evaluator<'_>, freqs: &[f64]) -> Vec<FrfPoint> {
    freqs
        .par_iter()
        .enumerate()
        .map(|(k, &f)| {
            let p = Point::numbers(&[f]);
            let evaluation = ev.evaluate_point(0, k, &p);
            let lin = ev
                .model_at_point(&p)
                .ok()
                .and_then(|m| crate::sim::modal::frequency_response(&m, f).ok());
            FrfPoint {
                frequency_hz: f,
                evaluation,
                linear_amplitude_m: lin.map(|l| l.0),
                linear_current_a: lin.map(|l| l.1),
            }
        })
        .collect()
}

/// Read and check a frequency-response study file: the study, the study an
/// evaluator runs, and its base design.
pub fn load(study: &Path) -> anyhow::Result<(FrfStudy, StudySpec, Model)> {
    use anyhow::Context as _;
    let fs: FrfStudy = read_file(study, "study", crate::config::from_toml_str)?;
    fs.validate().with_context(|| in_file("study", study))?;
    let spec = fs.as_spec();
    let dir = study.parent().unwrap_or(Path::new("."));
    let base = spec
        .base_model(dir)
        .with_context(|| in_file("study", study))?;
    Ok((fs, spec, base))
}
