//! What a run produces and how it can fail: the status, the output grid,
//! the summary of scores and statistics, and the run options.

use crate::config::ConfigError;
use crate::model::beam::BeamError;
use serde::Serialize;

/// Why a run could not be set up (bad input). A run that fails once it is
/// under way is not an error: it ends with status `limit` or `diverged`.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum SimError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Beam(#[from] BeamError),
    #[error("{0}")]
    Setup(String),
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Reached the end time.
    Ok,
    /// The reach margin fell below `simulation.limit_tolerance`: an impact, a failed design.
    Limit,
    /// The integration broke down (non-finite state, step size underflow, step budget).
    Diverged,
    /// Stopped by the caller's wall-clock limit (`RunOptions::wall_limit_s`):
    /// says nothing about the design, and a study never records it as a
    /// result (a resume runs it again).
    Timeout,
}

impl Status {
    /// The status as the outputs spell it: "ok", "limit", "diverged", "timeout".
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Limit => "limit",
            Status::Diverged => "diverged",
            Status::Timeout => "timeout",
        }
    }
}

/// Why a run stopped short of a clean end, with the time it happened (an
/// audit miss, found at the end, has none): the typed form of
/// [`Summary::reason`], which is its text.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cause {
    /// The reach margin fell below `simulation.limit_tolerance` (m): status `limit`.
    Limit { time: f64, tolerance: f64 },
    /// `solver.max_steps` attempts were spent: status `diverged`.
    StepBudget { time: f64, max_steps: usize },
    /// The step size fell below the underflow bound; `left_domain` when the
    /// state had left the model's domain (a dyad that cannot be assembled):
    /// status `diverged`.
    StepSizeTooSmall { time: f64, left_domain: bool },
    /// A state became infinite or NaN: status `diverged`.
    NonFinite { time: f64 },
    /// The caller's wall-clock limit (s) was exceeded: status `timeout`.
    WallClock { time: f64, limit_s: f64 },
    /// The run reached its end but its energy audit (a fraction of E(0))
    /// stayed above MODEL.md's bound at the last `solver.tolerance` tried,
    /// after `refinements` refinements: status `diverged`.
    AuditMiss {
        residual: f64,
        tolerance: f64,
        refinements: u32,
    },
}

impl Cause {
    /// The status a run with this cause ends with.
    pub fn status(self) -> Status {
        match self {
            Cause::Limit { .. } => Status::Limit,
            Cause::WallClock { .. } => Status::Timeout,
            _ => Status::Diverged,
        }
    }

    /// Simulated time at which the run stopped, s (none for an audit miss,
    /// which is found at the end).
    pub fn time(self) -> Option<f64> {
        match self {
            Cause::Limit { time, .. }
            | Cause::StepBudget { time, .. }
            | Cause::StepSizeTooSmall { time, .. }
            | Cause::NonFinite { time }
            | Cause::WallClock { time, .. } => Some(time),
            Cause::AuditMiss { .. } => None,
        }
    }
}

impl std::fmt::Display for Cause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Cause::Limit { time, tolerance } => write!(
                f,
                "the reach margin fell below simulation.limit_tolerance = {tolerance} m at t = {time:.6} s"
            ),
            Cause::StepBudget { time, max_steps } => write!(
                f,
                "step budget solver.max_steps = {max_steps} exhausted at t = {time:.6} s"
            ),
            Cause::StepSizeTooSmall {
                time,
                left_domain: true,
            } => write!(
                f,
                "step size underflow at t = {time:.9} s (the state left the model's domain)"
            ),
            Cause::StepSizeTooSmall {
                time,
                left_domain: false,
            } => write!(f, "step size underflow at t = {time:.9} s"),
            Cause::NonFinite { time } => write!(f, "non-finite state at t = {time:.6} s"),
            Cause::WallClock { time, limit_s } => write!(
                f,
                "wall-clock limit of {limit_s} s exceeded at t = {time:.6} s"
            ),
            Cause::AuditMiss {
                residual,
                tolerance,
                refinements,
            } => write!(
                f,
                "energy audit {residual:.3e} of E(0) is above MODEL.md's {:e} at \
                 solver.tolerance = {tolerance:e} (after {refinements} refinements)",
                super::AUDIT_BOUND
            ),
        }
    }
}

/// The uniform output grid, one entry per row of `timeseries.csv` (a
/// scores-only run fills `t`, `w_attach`, `current` and `beam_energy` alone).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TimeSeries {
    /// s
    pub t: Vec<f64>,
    /// m
    pub w_attach: Vec<f64>,
    /// rad
    pub phi1: Vec<f64>,
    /// rad
    pub phi2: Vec<f64>,
    /// A
    pub current: Vec<f64>,
    /// m
    pub l2: Vec<f64>,
    /// J
    pub beam_energy: Vec<f64>,
    /// m
    pub reach_margin: Vec<f64>,
}

impl TimeSeries {
    /// The CSV header that `vamp simulate` writes.
    pub const HEADER: [&'static str; 8] = [
        "t",
        "w_attach",
        "phi1",
        "phi2",
        "current",
        "l2",
        "beam_energy",
        "reach_margin",
    ];

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Row `k` in header order; a column that a scores-only run
    /// ([`RunOptions::scores_only`]) left empty reads NaN.
    pub fn row(&self, k: usize) -> [f64; 8] {
        let at = |v: &[f64]| v.get(k).copied().unwrap_or(f64::NAN);
        [
            self.t[k],
            self.w_attach[k],
            at(&self.phi1),
            at(&self.phi2),
            self.current[k],
            at(&self.l2),
            self.beam_energy[k],
            at(&self.reach_margin),
        ]
    }
}

/// What a run reports besides its time series (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub status: Status,
    /// Time the hard limit was reached, s (null unless status is "limit").
    pub limit_time: Option<f64>,
    /// Why the run did not reach its end time, in words (the text of `cause`).
    pub reason: Option<String>,
    /// The same, typed, with the time it happened where it has one (not
    /// written to `summary.json`, whose `reason` and `limit_time` carry it).
    #[serde(skip)]
    pub cause: Option<Cause>,
    /// 1/s (null if fewer than two points in the window)
    pub decay_rate_energy: Option<f64>,
    /// 1/s (null if fewer than two peaks in the window)
    pub decay_rate_envelope: Option<f64>,
    /// s (null when the beam starts at rest)
    pub settling_time: Option<f64>,
    /// Least reach margin over the whole run, m (null for the gear, which has no limit).
    #[serde(serialize_with = "finite_or_null")]
    pub min_reach_margin: f64,
    /// Arm-2 length at the end, m.
    pub final_l2: f64,
    /// Largest |E(0) - E(t) - D_s - D_j - D_f + W_a + W_f| over the output
    /// grid, as a fraction of E(0) (of max |W_f| + max E when E(0) = 0).
    pub energy_audit_residual: f64,
    /// Initial total energy E(0), J.
    pub initial_energy_j: f64,
    /// Structural loss D_s at the end, J.
    pub structural_loss_j: f64,
    /// Joule loss D_j at the end, J.
    pub joule_loss_j: f64,
    /// Actuator work W_a at the end, J.
    pub actuator_work_j: f64,
    /// Friction loss D_f at the end, J.
    pub friction_loss_j: f64,
    /// Work of the harmonic force W_f at the end, J.
    pub excitation_work_j: f64,
    /// Largest |I| on the output grid, A.
    pub peak_current_a: f64,
    /// sqrt(mean I^2) over the output grid, A.
    pub rms_current_a: f64,
    /// Largest |k_phi omega_g I| on the output grid, W.
    pub peak_generator_power_w: f64,
    /// Largest |omega_g| of the generator's joint on the output grid, rad/s.
    pub peak_joint_speed_rad_s: f64,
    /// Largest |P_a| of the arm-length drive on the output grid, W.
    pub peak_actuator_power_w: f64,
    /// Half the peak-to-peak of w_a over the last excitation.steady_window of the run, m.
    pub steady_amplitude_m: f64,
    /// Half the peak-to-peak of the current over the same window, A (0 on an
    /// open circuit): the steady current amplitude under a harmonic force.
    pub steady_current_a: f64,
    /// Total shortening of arm 2, m.
    pub l2_travel_m: f64,
    /// Start times of the arm-length ramps, s.
    pub ramp_starts: Vec<f64>,
    /// End of the fitting window t_w, s.
    pub fit_window_end: f64,
    /// Peaks of |w_a| used by the envelope fit.
    pub envelope_peaks: usize,
    /// Accepted integrator steps.
    pub steps: usize,
    /// Rejected integrator steps.
    pub rejected_steps: usize,
    /// Right-hand-side evaluations (not counting Jacobian differences).
    pub rhs_evaluations: usize,
    /// Simulated time actually run, s.
    pub end_time: f64,
    /// The local error tolerance of the run reported: `solver.tolerance`,
    /// or tighter where the energy audit asked for a refinement.
    pub solver_tolerance: f64,
    /// Wall-clock time of the run, s.
    pub wall_time_s: f64,
}

/// Infinite values (the gear's reach margin) are written as JSON null.
fn finite_or_null<S: serde::Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else {
        s.serialize_none()
    }
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct Run {
    pub series: TimeSeries,
    pub summary: Summary,
}

/// Options that are not part of the model (they do not change the physics).
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions {
    /// Stop with status "timeout" after this much wall time, s.
    pub wall_limit_s: Option<f64>,
    /// Record only the time-series columns that the scores read (`t`,
    /// `w_attach`, `current`, `beam_energy`) and leave `phi1`, `phi2`, `l2`
    /// and `reach_margin` empty: the summary is the same to the last bit,
    /// without the joint angles' two `atan2` per row. For studies, which
    /// keep only the summary.
    pub scores_only: bool,
}

#[cfg(test)]
mod tests {
    use super::{Cause, Status};

    /// Each cause reads as the reason `summary.json` has always given for
    /// it, maps to its status, and carries its time where it has one.
    #[test]
    fn causes_read_as_their_reasons_with_their_status_and_time() {
        let cases = [
            (
                Cause::Limit {
                    time: 0.25,
                    tolerance: 1e-4,
                },
                "the reach margin fell below simulation.limit_tolerance = 0.0001 m at t = 0.250000 s",
                Status::Limit,
                Some(0.25),
            ),
            (
                Cause::StepBudget {
                    time: 1.5,
                    max_steps: 50,
                },
                "step budget solver.max_steps = 50 exhausted at t = 1.500000 s",
                Status::Diverged,
                Some(1.5),
            ),
            (
                Cause::StepSizeTooSmall {
                    time: 2.0,
                    left_domain: true,
                },
                "step size underflow at t = 2.000000000 s (the state left the model's domain)",
                Status::Diverged,
                Some(2.0),
            ),
            (
                Cause::StepSizeTooSmall {
                    time: 2.0,
                    left_domain: false,
                },
                "step size underflow at t = 2.000000000 s",
                Status::Diverged,
                Some(2.0),
            ),
            (
                Cause::NonFinite { time: 3.125 },
                "non-finite state at t = 3.125000 s",
                Status::Diverged,
                Some(3.125),
            ),
            (
                Cause::WallClock {
                    time: 0.5,
                    limit_s: 30.0,
                },
                "wall-clock limit of 30 s exceeded at t = 0.500000 s",
                Status::Timeout,
                Some(0.5),
            ),
            (
                Cause::AuditMiss {
                    residual: 2.5e-6,
                    tolerance: 1e-9,
                    refinements: 2,
                },
                "energy audit 2.500e-6 of E(0) is above MODEL.md's 1e-6 at \
                 solver.tolerance = 1e-9 (after 2 refinements)",
                Status::Diverged,
                None,
            ),
        ];
        for (cause, text, status, time) in cases {
            assert_eq!(cause.to_string(), text);
            assert_eq!(cause.status(), status, "{text}");
            assert_eq!(cause.time(), time, "{text}");
        }
    }
}
