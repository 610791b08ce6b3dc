//! One of the paper's six cases as the claims see it: which dyad and
//! circuit it has, its scores, its first mode and its series.

use crate::cases::Case;
use crate::config::{ControllerKind, Model, Resistance};
use crate::model::dyad::Dyad;
use crate::sim::signal::{asymmetry, observed_frequency, Asymmetry};
use crate::sim::{ModalReport, Run, Status, Summary, TimeSeries};

/// Which dyad a case uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mechanism {
    /// `m_i = J_i = 0`.
    InertiaFree,
    /// The arms have mass and inertia.
    Inertial,
}

impl Mechanism {
    pub fn label(self) -> &'static str {
        match self {
            Mechanism::InertiaFree => "inertia-free",
            Mechanism::Inertial => "inertial",
        }
    }
}

/// The generator circuit and control of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Circuit {
    /// Open circuit, no control.
    Open,
    /// Closed on a resistor, no control.
    Resistor,
    /// Closed on a resistor, with the arm-length control.
    Control,
}

impl Circuit {
    pub fn label(self) -> &'static str {
        match self {
            Circuit::Open => "open",
            Circuit::Resistor => "resistor",
            Circuit::Control => "control",
        }
    }

    /// All three, in the paper's order.
    pub const ALL: [Circuit; 3] = [Circuit::Open, Circuit::Resistor, Circuit::Control];
}

/// The scores of a run that the claims and the table use (from `summary.json`).
#[derive(Debug, Clone, PartialEq)]
pub struct CaseScores {
    pub status: Status,
    /// s
    pub limit_time: Option<f64>,
    /// 1/s
    pub decay_rate_energy: Option<f64>,
    /// 1/s
    pub decay_rate_envelope: Option<f64>,
    /// s
    pub settling_time: f64,
    /// m
    pub min_reach_margin: f64,
    /// m
    pub final_l2: f64,
    /// Total energy E(0), J.
    pub initial_energy_j: f64,
    /// D_s at the end, J.
    pub structural_loss_j: f64,
    /// D_j at the end, J.
    pub joule_loss_j: f64,
    /// W_a at the end, J.
    pub actuator_work_j: f64,
    /// s
    pub ramp_starts: Vec<f64>,
    /// End of the fitting window t_w, s.
    pub fit_window_end: f64,
    /// s
    pub end_time: f64,
}

impl Default for CaseScores {
    fn default() -> Self {
        CaseScores {
            status: Status::Ok,
            limit_time: None,
            decay_rate_energy: None,
            decay_rate_envelope: None,
            settling_time: 0.0,
            min_reach_margin: 0.0,
            final_l2: 0.0,
            initial_energy_j: 0.0,
            structural_loss_j: 0.0,
            joule_loss_j: 0.0,
            actuator_work_j: 0.0,
            ramp_starts: Vec::new(),
            fit_window_end: 0.0,
            end_time: 0.0,
        }
    }
}

impl From<&Summary> for CaseScores {
    fn from(s: &Summary) -> Self {
        CaseScores {
            status: s.status,
            limit_time: s.limit_time,
            decay_rate_energy: s.decay_rate_energy,
            decay_rate_envelope: s.decay_rate_envelope,
            settling_time: s.settling_time.unwrap_or(s.end_time),
            min_reach_margin: s.min_reach_margin,
            final_l2: s.final_l2,
            initial_energy_j: s.initial_energy_j,
            structural_loss_j: s.structural_loss_j,
            joule_loss_j: s.joule_loss_j,
            actuator_work_j: s.actuator_work_j,
            ramp_starts: s.ramp_starts.clone(),
            fit_window_end: s.fit_window_end,
            end_time: s.end_time,
        }
    }
}

impl CaseScores {
    /// The energy left at the end by the audit, `E(0) - D_s - D_j + W_a`, J.
    pub fn final_energy_j(&self) -> f64 {
        self.initial_energy_j - self.structural_loss_j - self.joule_loss_j + self.actuator_work_j
    }
}

/// The first oscillatory mode of the damped modal analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstMode {
    /// Natural frequency |lambda| / 2 pi, Hz.
    pub freq_hz: f64,
    pub damping_ratio: f64,
}

/// One finished case, with what the claims need besides its run.
#[derive(Debug, Clone)]
pub struct CaseOutcome {
    pub name: String,
    /// One line about the case.
    pub about: String,
    pub mechanism: Mechanism,
    pub circuit: Circuit,
    pub series: TimeSeries,
    pub scores: CaseScores,
    /// The equilibrium joint-1 angle (beam at rest, arm 2 as long as it is
    /// then) at each output time, rad.
    pub phi1_rest: Vec<f64>,
    pub first_mode: Option<FirstMode>,
}

impl CaseOutcome {
    /// Asymmetry of the joint-1 angle about its equilibrium.
    pub fn joint1_asymmetry(&self) -> Option<Asymmetry> {
        asymmetry(&self.series.t, &self.series.phi1, Some(&self.phi1_rest))
    }

    /// Asymmetry of the attachment-node displacement about the beam's rest
    /// position `w = 0` (displacements are measured from the static
    /// equilibrium, MODEL.md section 1).
    pub fn beam_asymmetry(&self) -> Option<Asymmetry> {
        asymmetry(&self.series.t, &self.series.w_attach, None)
    }

    /// The frequency of the attachment-node oscillation, Hz.
    pub fn observed_frequency(&self) -> Option<f64> {
        observed_frequency(&self.series.t, &self.series.w_attach)
    }
}

/// Which dyad and circuit a model has.
pub fn classify(model: &Model) -> (Mechanism, Circuit) {
    let m = &model.mechanism;
    let mechanism = if m.mass.iter().chain(&m.inertia).all(|&v| v == 0.0) {
        Mechanism::InertiaFree
    } else {
        Mechanism::Inertial
    };
    let circuit = match (model.generator.resistance, model.controller.kind) {
        (Resistance::Open, _) => Circuit::Open,
        (_, ControllerKind::None) => Circuit::Resistor,
        (_, ControllerKind::RangeThreshold) => Circuit::Control,
    };
    (mechanism, circuit)
}

/// The equilibrium joint-1 angle (beam at rest, `w_a = 0`) for each arm-2
/// length of a run, rad; NaN where the arms cannot reach.
pub fn equilibrium_phi1(model: &Model, l2: &[f64]) -> Vec<f64> {
    let m = &model.mechanism;
    let h = model.beam.length / model.beam.elements as f64;
    let x_a = (m.attach_node - 1) as f64 * h;
    let dyad = Dyad::new(m, x_a);
    let mut last: Option<(f64, f64)> = None;
    l2.iter()
        .map(|&l| match last {
            Some((ll, v)) if ll == l => v,
            _ => {
                let v = dyad
                    .pose([x_a, 0.0], l)
                    .map(|p| p.phi1())
                    .unwrap_or(f64::NAN);
                last = Some((l, v));
                v
            }
        })
        .collect()
}

/// What the claims need from one finished case.
pub fn outcome(case: &Case, model: &Model, run: &Run, modes: &ModalReport) -> CaseOutcome {
    let (mechanism, circuit) = classify(model);
    CaseOutcome {
        name: case.name.into(),
        about: case.about.into(),
        mechanism,
        circuit,
        phi1_rest: equilibrium_phi1(model, &run.series.l2),
        series: run.series.clone(),
        scores: CaseScores::from(&run.summary),
        first_mode: modes.damped.first().map(|m| FirstMode {
            freq_hz: m.freq_hz,
            damping_ratio: m.damping_ratio,
        }),
    }
}
