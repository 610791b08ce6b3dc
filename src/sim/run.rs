//! One run of the model: set-up from the configuration, adaptive RODAS
//! steps, event location (joint-1 extrema, the hard limit), the uniform
//! output grid, the energy audit, the scores and the rating scores.
//!
//! The seam that everything else calls is [`simulate`].

use super::integrator::{dense_value, Rodas, StiffSystem};
use super::reduce::{reduce, Reduction, MODES};
use super::scores::{score, steady_amplitude, Scores};
use super::system::{Coupled, Forcing, Probe, QUADRATURES};
use crate::config::{ConfigError, ExcitationKind, Model, ReductionKind};
use crate::control::{self, Extremum};
use crate::model::beam::{Beam, BeamError};
use crate::model::generator::{Circuit, Generator};
use crate::model::mechanism::{Friction, Look, Transmission};
use serde::Serialize;
use std::time::Instant;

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

/// The uniform output grid, one entry per row of `timeseries.csv`.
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

    /// Row `k` in header order.
    pub fn row(&self, k: usize) -> [f64; 8] {
        [
            self.t[k],
            self.w_attach[k],
            self.phi1[k],
            self.phi2[k],
            self.current[k],
            self.l2[k],
            self.beam_energy[k],
            self.reach_margin[k],
        ]
    }
}

/// What a run reports besides its time series (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub status: Status,
    /// Time the hard limit was reached, s (null unless status is "limit").
    pub limit_time: Option<f64>,
    /// Why the run did not reach its end time, in words.
    pub reason: Option<String>,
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
}

/// The assembled model: beam, transmission, generator and the initial state.
pub struct Assembly {
    pub beam: Beam,
    pub system: Coupled,
    /// Initial state vector.
    pub y0: Vec<f64>,
    /// Initial beam energy, J.
    pub e0: f64,
    /// The energy scale of the run: E_b(0), or for a run from rest the
    /// static strain energy of the force amplitude at its node, J.
    pub energy_scale: f64,
    /// Initial joint-1 angle, rad.
    pub phi1_0: f64,
    /// Circular frequencies of the modes the system integrates, rad/s (the
    /// beam's own, or the reduced model's).
    pub omega: Vec<f64>,
    /// The reduction, if the system runs on a reduced beam.
    pub reduction: Option<Reduction>,
}

/// Build the coupled system and its initial state from a validated model,
/// on the full finite-element beam.
pub fn assemble(model: &Model) -> Result<Assembly, SimError> {
    assemble_as(model, ReductionKind::None)
}

/// [`assemble`] on the beam model that `solver.reduction` names.
pub fn assemble_reduced(model: &Model) -> Result<Assembly, SimError> {
    assemble_as(model, model.solver.reduction)
}

fn assemble_as(model: &Model, kind: ReductionKind) -> Result<Assembly, SimError> {
    model.validate()?;
    let beam = Beam::new(&model.beam)?;
    let m = &model.mechanism;
    let a = beam
        .coordinate(m.attach_node, false)
        .ok_or_else(|| SimError::Setup("mechanism.attach_node has no free w".into()))?;
    let f = beam
        .coordinate(model.initial.force_node, false)
        .ok_or_else(|| SimError::Setup("initial.force_node has no free w".into()))?;
    let n = beam.len();
    let u: Vec<f64> = (0..n).map(|k| beam.shapes[(a, k)]).collect();
    let uf: Vec<f64> = (0..n).map(|k| beam.shapes[(f, k)]).collect();
    // static deflection under a unit force at the force node, in modes
    let unit: Vec<f64> = (0..n)
        .map(|k| uf[k] / (beam.omega[k] * beam.omega[k]))
        .collect();
    let w_unit: f64 = (0..n).map(|k| u[k] * unit[k]).sum();
    if w_unit.abs() < 1e-300 {
        return Err(SimError::Setup(format!(
            "initial.force_node = {} does not move the attachment node {}",
            model.initial.force_node, m.attach_node
        )));
    }
    let force = model.initial.w_attach / w_unit;
    let forcing = match model.excitation.kind {
        ExcitationKind::None => None,
        ExcitationKind::Harmonic => {
            let e = &model.excitation;
            let c = beam.coordinate(e.node, false).ok_or_else(|| {
                SimError::Setup(format!("excitation.node = {} has no free w", e.node))
            })?;
            let ue: Vec<f64> = (0..n).map(|k| beam.shapes[(c, k)]).collect();
            let s_ue = u.iter().zip(&ue).map(|(a, b)| a * b).sum();
            Some(Forcing {
                amplitude: e.amplitude,
                omega: 2.0 * std::f64::consts::PI * e.frequency,
                ue,
                s_ue,
            })
        }
    };
    let g = model.simulation.gravity;
    let fg: Vec<f64> = if g != 0.0 {
        let load = beam.weight_load(&model.beam, g);
        (0..n).map(|k| beam.shapes.column(k).dot(&load)).collect()
    } else {
        vec![0.0; n]
    };
    let static_energy = forcing.as_ref().map_or(0.0, |f| {
        (0..n)
            .map(|k| 0.5 * (f.amplitude * f.ue[k] / beam.omega[k]).powi(2))
            .sum()
    });
    let x_a = beam.node_x[m.attach_node - 1];
    let transmission = Transmission::new(m, x_a);
    let w0 = model.initial.w_attach;
    let placement = transmission.place([x_a, w0], m.l2).map_err(|_| {
        let r = transmission.reach([x_a, w0]);
        SimError::Setup(format!(
            "the arms cannot reach the initial position: |P - O| = {r:.6} m at initial.w_attach = {w0} m, \
             but mechanism.l1 = {} m and mechanism.l2 = {} m reach only [{:.6}, {:.6}] m",
            m.l1,
            m.l2,
            (m.l1 - m.l2).abs(),
            m.l1 + m.l2
        ))
    })?;
    let mu0 = transmission.margin(placement.reach, m.l2);
    if mu0 <= model.simulation.limit_tolerance {
        return Err(SimError::Setup(format!(
            "the initial reach margin {mu0:.3e} m is already at the hard limit \
             (simulation.limit_tolerance = {} m)",
            model.simulation.limit_tolerance
        )));
    }
    let mut generator = Generator::new(&model.generator);
    if model.is_gear() {
        generator = generator.on_shaft();
    }
    let reduction = match kind {
        ReductionKind::None => None,
        ReductionKind::Modal => {
            let ue = forcing.as_ref().map_or(&[][..], |f| &f.ue[..]);
            Some(reduce(
                &beam.omega,
                &u,
                rest_added_mass(&transmission, &generator, x_a, m.l2, w0),
                &[&uf, ue, &fg],
                MODES,
            ))
        }
    };
    let (omega, damp, u, fg, unit, forcing) = match &reduction {
        None => (
            beam.omega.clone(),
            beam.modal_damping(),
            u,
            fg,
            unit,
            forcing,
        ),
        Some(r) => {
            let (a, b) = beam.rayleigh;
            let u = r.project(&u);
            let forcing = forcing.map(|f| {
                let ue = r.project(&f.ue);
                let s_ue = u.iter().zip(&ue).map(|(a, b)| a * b).sum();
                Forcing { ue, s_ue, ..f }
            });
            (
                r.omega.clone(),
                r.omega.iter().map(|w| a + b * w * w).collect(),
                u,
                r.project(&fg),
                r.project(&unit),
                forcing,
            )
        }
    };
    let n = omega.len();
    let phi1_0 = placement.phi[0];
    let controller = control::from_model(model, phi1_0);
    let system = Coupled::new(
        &omega,
        damp,
        u,
        fg,
        transmission,
        generator,
        Friction::new(m),
        forcing,
        x_a,
        g,
        controller,
    );
    let mut y0 = vec![0.0; system.layout.len];
    for k in 0..n {
        y0[k] = force * unit[k];
    }
    let e0 = system.beam_energy(&y0);
    let energy_scale = if e0 > 0.0 { e0 } else { static_energy };
    Ok(Assembly {
        beam,
        system,
        y0,
        e0,
        energy_scale,
        phi1_0,
        omega,
        reduction,
    })
}

/// The transmission's added mass at the attachment at rest (`w_a = 0`,
/// nothing moving), kg; at the initial position if rest is out of reach.
fn rest_added_mass(tr: &Transmission, gen: &Generator, x_a: f64, l2: f64, w0: f64) -> f64 {
    let arm = control::ArmState::fixed(l2);
    let at = |w: f64| {
        tr.place([x_a, w], l2).ok().map(|pl| {
            let g = tr.rates(&pl, 0.0, &arm).g;
            let md = tr.mass_matrix(&pl, gen.joint, gen.rotor_inertia);
            g[0] * (md[0][0] * g[0] + md[0][1] * g[1]) + g[1] * (md[1][0] * g[0] + md[1][1] * g[1])
        })
    };
    at(0.0).or_else(|| at(w0)).unwrap_or(0.0)
}

/// Run a model to its end time, the hard limit, or a breakdown.
pub fn simulate(model: &Model) -> Result<Run, SimError> {
    simulate_with(model, RunOptions::default())
}

/// [`simulate`] with run options.
pub fn simulate_with(model: &Model, opts: RunOptions) -> Result<Run, SimError> {
    let start = Instant::now();
    let Assembly {
        mut system,
        y0,
        e0,
        energy_scale,
        omega,
        ..
    } = assemble_reduced(model)?;
    let layout = system.layout;
    let n = layout.n;
    // error allowance: an energy scale for every state (a run that never
    // moves has none; any positive scale serves it)
    let tol = model.solver.tolerance;
    let e_ref = if energy_scale > 0.0 {
        energy_scale
    } else {
        1.0e-30
    };
    let amp = (2.0 * e_ref).sqrt();
    let omega1 = omega[0];
    let gen = system.generator;
    let mut scale = vec![0.0; layout.len];
    for k in 0..n {
        scale[k] = tol * amp / omega[k];
        scale[n + k] = tol * amp;
    }
    if let Some(ic) = layout.current {
        // the current whose Joule loss over one period equals E(0)
        let period = 2.0 * std::f64::consts::PI / omega1;
        scale[ic] = tol * (e_ref / (gen.r_total * period)).sqrt();
    }
    if let (Some(iq), Some(c)) = (layout.charge, gen.capacitance) {
        // the charge whose capacitor energy equals E(0)
        scale[iq] = tol * (2.0 * c * e_ref).sqrt();
    }
    for q in 0..QUADRATURES {
        scale[layout.audit + q] = tol * e_ref;
    }
    system.set_error_scale(scale);

    let mut drv = Driver::new(model, system, y0, e0);
    // the audit is relative to |E(0)|, which gravity can make smaller than
    // the beam's E_b(0): allow errors on that smaller scale (at most 100x
    // tighter, where the weight's potential all but cancels E_b(0))
    // (a run from rest has E(0) = 0 and its own audit scale; a run without
    // gravity has E(0) = E_b(0) and keeps its steps bit for bit)
    let e_total = drv.total0.abs();
    if model.simulation.gravity != 0.0 && e_total > 0.0 && e_total < energy_scale {
        let f = (e_total / energy_scale).max(1e-4);
        let scale: Vec<f64> = drv
            .system
            .error_scale_of()
            .iter()
            .enumerate()
            .map(|(i, s)| {
                if i >= layout.audit {
                    s * f
                } else {
                    s * f.sqrt()
                }
            })
            .collect();
        drv.system.set_error_scale(scale);
    }
    drv.run(&opts, start);
    let series = std::mem::take(&mut drv.series);
    let sc: Scores = score(&series.t, &series.w_attach, &series.beam_energy);
    let a = layout.audit;
    let final_l2 = drv.system.controller.arm(drv.t).l2;
    // relative to |E(0)| (with gravity E may be negative: its zero is the
    // weight's reference level), or from rest to max |W_f| + max |E|
    let audit_scale = if drv.total0 != 0.0 {
        drv.total0.abs()
    } else {
        drv.max_work + drv.max_energy
    };
    let rows = series.len().max(1) as f64;
    let window = model.excitation.steady_window;
    let summary = Summary {
        status: drv.status,
        limit_time: drv.limit_time,
        reason: drv.reason.clone(),
        decay_rate_energy: sc.decay_rate_energy,
        decay_rate_envelope: sc.decay_rate_envelope,
        settling_time: sc.settling_time,
        min_reach_margin: drv.min_margin,
        final_l2,
        energy_audit_residual: if audit_scale > 0.0 {
            drv.audit_max / audit_scale
        } else {
            0.0
        },
        initial_energy_j: drv.total0,
        structural_loss_j: drv.y[a],
        joule_loss_j: drv.y[a + 1],
        actuator_work_j: drv.y[a + 2],
        friction_loss_j: drv.y[a + 3],
        excitation_work_j: drv.y[a + 4],
        peak_current_a: drv.peak_current,
        rms_current_a: (drv.sum_current2 / rows).sqrt(),
        peak_generator_power_w: drv.peak_generator_power,
        peak_joint_speed_rad_s: drv.peak_joint_speed,
        peak_actuator_power_w: drv.peak_actuator_power,
        steady_amplitude_m: steady_amplitude(&series.t, &series.w_attach, window),
        l2_travel_m: model.mechanism.l2 - final_l2,
        ramp_starts: drv.system.controller.ramp_starts().to_vec(),
        fit_window_end: sc.window_end,
        envelope_peaks: sc.envelope_peaks,
        steps: drv.steps,
        rejected_steps: drv.rejected,
        rhs_evaluations: drv.rodas.evaluations,
        end_time: drv.t,
        wall_time_s: start.elapsed().as_secs_f64(),
    };
    Ok(Run { series, summary })
}

/// Scalar dense output of one functional over a step.
#[derive(Debug, Clone, Copy, Default)]
struct Dense4 {
    y0: f64,
    y1: f64,
    d2: f64,
    d3: f64,
}

impl Dense4 {
    fn at(&self, theta: f64) -> f64 {
        dense_value(self.y0, self.y1, self.d2, self.d3, theta)
    }
}

/// What the output grid records of one state.
#[derive(Debug, Clone, Copy)]
struct Recorded {
    /// Total energy E, J.
    total: f64,
    /// A
    current: f64,
    /// rad/s
    generator_speed: f64,
    /// Beam energy E_b, J.
    beam: f64,
    /// rad
    phi: [f64; 2],
}

/// The stepping loop's state.
struct Driver {
    system: Coupled,
    rodas: Rodas,
    t: f64,
    y: Vec<f64>,
    pr: Probe,
    t_end: f64,
    dt_out: f64,
    next_out: usize,
    n_out: usize,
    limit_tol: f64,
    max_steps: usize,
    series: TimeSeries,
    status: Status,
    limit_time: Option<f64>,
    reason: Option<String>,
    min_margin: f64,
    steps: usize,
    rejected: usize,
    audit_max: f64,
    total0: f64,
    peak_current: f64,
    /// sum of I^2 over the output rows, A^2
    sum_current2: f64,
    peak_generator_power: f64,
    peak_joint_speed: f64,
    peak_actuator_power: f64,
    /// largest |W_f| and largest E on the output grid, J (the audit's scale from rest)
    max_work: f64,
    max_energy: f64,
    inductance: f64,
    /// sign of phi1' seen last (0 before the first motion)
    phi1_sign: f64,
    /// largest reach since the last joint-1 extremum
    reach_peak: f64,
    ydense: Vec<f64>,
}

impl Driver {
    fn new(model: &Model, system: Coupled, y0: Vec<f64>, _e0: f64) -> Driver {
        let pr = system.probe(0.0, &y0);
        let len = system.layout.len;
        let t_end = model.simulation.duration;
        let dt_out = model.simulation.output_step;
        let n_out = (t_end / dt_out * (1.0 + 1e-12)).floor() as usize + 1;
        let inductance = if system.generator.circuit == Circuit::Inductive {
            system.generator.inductance
        } else {
            0.0
        };
        let mut d = Driver {
            rodas: Rodas::new(len),
            t: 0.0,
            y: y0,
            pr,
            t_end,
            dt_out,
            next_out: 0,
            n_out,
            limit_tol: model.simulation.limit_tolerance,
            max_steps: model.solver.max_steps,
            series: TimeSeries::default(),
            status: Status::Ok,
            limit_time: None,
            reason: None,
            min_margin: f64::INFINITY,
            steps: 0,
            rejected: 0,
            audit_max: 0.0,
            total0: 0.0,
            peak_current: 0.0,
            sum_current2: 0.0,
            peak_generator_power: 0.0,
            peak_joint_speed: 0.0,
            peak_actuator_power: 0.0,
            max_work: 0.0,
            max_energy: 0.0,
            inductance,
            phi1_sign: 0.0,
            reach_peak: 0.0,
            ydense: vec![0.0; len],
            system,
        };
        let y = d.y.clone();
        d.total0 = d.total_energy(&y, &d.pr.clone(), 0.0).total;
        let look = d.look(&d.pr.clone(), 0.0);
        d.min_margin = look.margin;
        d.reach_peak = look.reach;
        d.reserve();
        d
    }

    fn reserve(&mut self) {
        let s = &mut self.series;
        for v in [
            &mut s.t,
            &mut s.w_attach,
            &mut s.phi1,
            &mut s.phi2,
            &mut s.current,
            &mut s.l2,
            &mut s.beam_energy,
            &mut s.reach_margin,
        ] {
            v.reserve(self.n_out);
        }
    }

    /// Total energy and what the output grid records at a state.
    fn total_energy(&self, y: &[f64], pr: &Probe, t: f64) -> Recorded {
        let arm = self.system.controller.arm(t);
        let eb = self.system.beam_energy(y);
        match self.system.observe(pr, &arm) {
            Ok(it) => Recorded {
                total: eb
                    + it.kinetic
                    + it.potential
                    + it.capacitor
                    + self.system.beam_weight_potential(y)
                    + 0.5 * self.inductance * it.current * it.current,
                current: it.current,
                generator_speed: it.generator_speed,
                beam: eb,
                phi: it.placement.phi,
            },
            Err(_) => Recorded {
                total: f64::NAN,
                current: f64::NAN,
                generator_speed: f64::NAN,
                beam: eb,
                phi: [f64::NAN; 2],
            },
        }
    }

    /// [`Driver::look`] without the joint-1 angle (zero, or NaN where the
    /// arms cannot reach): the event scan's samples.
    fn scan_look(&self, pr: &Probe, t: f64) -> Look {
        match self.system.transmission.dyad() {
            Some(d) => {
                let arm = self.system.controller.arm(t);
                super::lean::dyad_look(d, self.system.x_a, pr.w, pr.wd, &arm)
            }
            None => self.look(pr, t),
        }
    }

    /// Margin, reach and joint-1 motion from the functionals at time t.
    fn look(&self, pr: &Probe, t: f64) -> Look {
        let arm = self.system.controller.arm(t);
        self.system
            .transmission
            .look(self.system.x_a, pr.w, pr.wd, &arm)
    }

    fn record(&mut self, t: f64, y_at: Option<&[f64]>, pr: &Probe) {
        let y_owned;
        let y = match y_at {
            Some(y) => y,
            None => {
                y_owned = self.y.clone();
                &y_owned
            }
        };
        let rec = self.total_energy(y, pr, t);
        let a = self.system.layout.audit;
        let residual = self.total0 - rec.total - y[a] - y[a + 1] - y[a + 3] + y[a + 2] + y[a + 4];
        if residual.is_finite() {
            self.audit_max = self.audit_max.max(residual.abs());
        }
        self.max_work = self.max_work.max(y[a + 4].abs());
        self.max_energy = self.max_energy.max(rec.total.abs());
        let arm = self.system.controller.arm(t);
        if arm.l2_dot != 0.0 {
            // the actuator's power needs the accelerations: the full interaction
            let full = self.system.probe(t, y);
            if let Ok(it) = self.system.interact(&full, &arm) {
                self.peak_actuator_power = self.peak_actuator_power.max(it.actuator_power.abs());
            }
        }
        let tr = &self.system.transmission;
        let margin = tr.margin(tr.reach([self.system.x_a, pr.w]), arm.l2);
        let current = rec.current;
        self.peak_current = self.peak_current.max(current.abs());
        self.sum_current2 += current * current;
        self.peak_joint_speed = self.peak_joint_speed.max(rec.generator_speed.abs());
        let power = (self.system.generator.k_phi * rec.generator_speed * current).abs();
        self.peak_generator_power = self.peak_generator_power.max(power);
        let s = &mut self.series;
        s.t.push(t);
        s.w_attach.push(pr.w);
        s.phi1.push(rec.phi[0]);
        s.phi2.push(rec.phi[1]);
        s.current.push(current);
        s.l2.push(arm.l2);
        s.beam_energy.push(rec.beam);
        s.reach_margin.push(margin);
    }

    fn fail(&mut self, status: Status, reason: String) {
        self.status = status;
        self.reason = Some(reason);
    }

    fn run(&mut self, opts: &RunOptions, start: Instant) {
        let pr = self.pr;
        self.record(0.0, None, &pr);
        self.next_out = 1;
        let mut h = (self.dt_out * 0.1).min(1e-4).min(self.t_end);
        let watches = self.system.controller.watches_extrema();
        while self.t < self.t_end && self.status == Status::Ok {
            if self.steps + self.rejected >= self.max_steps {
                self.fail(
                    Status::Diverged,
                    format!(
                        "step budget solver.max_steps = {} exhausted at t = {:.6} s",
                        self.max_steps, self.t
                    ),
                );
                break;
            }
            if let Some(limit) = opts.wall_limit_s {
                if (self.steps + self.rejected).is_multiple_of(64)
                    && start.elapsed().as_secs_f64() > limit
                {
                    self.fail(
                        Status::Timeout,
                        format!(
                            "wall-clock limit of {limit} s exceeded at t = {:.6} s",
                            self.t
                        ),
                    );
                    break;
                }
            }
            let mut step = h.min(self.t_end - self.t);
            if let Some(bp) = self.system.controller.next_breakpoint(self.t) {
                if bp < self.t + step * (1.0 + 1e-12) {
                    step = bp - self.t;
                }
            }
            if self.t_end - (self.t + step) < 1e-12 * self.t_end {
                step = self.t_end - self.t;
            }
            let t = self.t;
            let y = std::mem::take(&mut self.y);
            let attempt = self.rodas.attempt(&mut self.system, t, &y, step);
            self.y = y;
            let err = match attempt {
                Ok(e) => e,
                Err(_) => {
                    self.rejected += 1;
                    h = step * 0.25;
                    if h < 1e-13 * self.t_end.max(1.0) {
                        let reason = format!(
                            "step size underflow at t = {:.9} s (the state left the model's domain)",
                            self.t
                        );
                        self.fail(Status::Diverged, reason);
                    }
                    continue;
                }
            };
            let factor = (0.9 * err.max(1e-10).powf(-0.25)).clamp(0.2, 4.0);
            if err > 1.0 {
                self.rejected += 1;
                h = step * factor.min(0.9);
                if h < 1e-13 * self.t_end.max(1.0) {
                    let reason = format!("step size underflow at t = {:.9} s", self.t);
                    self.fail(Status::Diverged, reason);
                }
                continue;
            }
            self.steps += 1;
            let t1 = if step == self.t_end - t {
                self.t_end
            } else {
                t + step
            };
            self.finish_step(t, t1, watches);
            h = step * factor;
        }
    }

    /// Set to zero the states that have decayed 1e-30 below their error
    /// allowance. An overdamped beam mode decays to subnormal numbers within
    /// a fraction of a second when nothing re-excites it, and subnormal
    /// arithmetic is two orders of magnitude slower; the change is far below
    /// any tolerance.
    fn flush_negligible(&mut self) {
        let scale = self.system.error_scale();
        for (v, s) in self.y.iter_mut().zip(scale) {
            if v.abs() < 1e-30 * s {
                *v = 0.0;
            }
        }
    }

    /// Scalar dense outputs of the functionals over the last step.
    fn dense_probe(&self, t1: f64) -> [Dense4; 5] {
        let sys = &self.system;
        let p0 = self.pr;
        let p1 = sys.probe(t1, &self.rodas.y1);
        // dense coefficients are increments: no constant term
        let d2 = sys.probe_linear(&self.rodas.dense[0]);
        let d3 = sys.probe_linear(&self.rodas.dense[1]);
        let f = |g: fn(&Probe) -> f64| Dense4 {
            y0: g(&p0),
            y1: g(&p1),
            d2: g(&d2),
            d3: g(&d3),
        };
        [
            f(|p| p.w),
            f(|p| p.wd),
            f(|p| p.p),
            f(|p| p.e[0]),
            f(|p| p.e[1]),
        ]
    }

    fn probe_at(d: &[Dense4; 5], theta: f64) -> Probe {
        Probe {
            w: d[0].at(theta),
            wd: d[1].at(theta),
            p: d[2].at(theta),
            e: [d[3].at(theta), d[4].at(theta)],
        }
    }

    /// Dense state at fraction theta of the last step, into `ydense`.
    fn dense_state(&mut self, theta: f64) {
        let (y1, [d2, d3]) = (&self.rodas.y1, &self.rodas.dense);
        if theta == 1.0 {
            self.ydense.copy_from_slice(y1);
            return;
        }
        for i in 0..self.ydense.len() {
            self.ydense[i] = dense_value(self.y[i], y1[i], d2[i], d3[i], theta);
        }
    }

    /// Bisection for the root of `f(theta)` in [a, b] with f(a) f(b) <= 0.
    fn bisect(mut a: f64, mut b: f64, fa: f64, f: impl Fn(f64) -> f64) -> f64 {
        let mut sa = fa.signum();
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            let fm = f(m);
            if fm == 0.0 {
                return m;
            }
            if fm.signum() == sa {
                a = m;
                sa = fm.signum();
            } else {
                b = m;
            }
            if b - a < 1e-15 {
                break;
            }
        }
        0.5 * (a + b)
    }

    /// Scan an accepted step for events, write its output rows and advance.
    fn finish_step(&mut self, t: f64, t1: f64, watches: bool) {
        let h = t1 - t;
        let dp = self.dense_probe(t1);
        let look_at = |drv: &Driver, theta: f64| -> Look {
            drv.scan_look(&Self::probe_at(&dp, theta), t + theta * h)
        };
        // sample points: at most 1e-3 s and the output step apart
        let spacing = self.dt_out.min(1.0e-3);
        let m = ((h / spacing * (1.0 - 1e-12)).ceil() as usize).max(1);
        let mut prev_theta = 0.0;
        let mut prev = look_at(self, 0.0);
        let mut cut: Option<f64> = None; // truncate the step here (ramp start)
        let mut limit: Option<f64> = None;
        'scan: for j in 1..=m {
            let theta = j as f64 / m as f64;
            let cur = look_at(self, theta);
            // hard limit: at the sample, or at an interior minimum of the margin
            let mut lim_bracket = None;
            if cur.margin < self.limit_tol || !cur.phi1.is_finite() {
                lim_bracket = Some((prev_theta, theta));
            } else if prev.margin_rate < 0.0 && cur.margin_rate > 0.0 {
                let tm = Self::bisect(prev_theta, theta, prev.margin_rate, |th| {
                    look_at(self, th).margin_rate
                });
                let lm = look_at(self, tm);
                self.min_margin = self.min_margin.min(lm.margin);
                if lm.margin < self.limit_tol {
                    lim_bracket = Some((prev_theta, tm));
                }
            }
            if let Some((a, b)) = lim_bracket {
                let tol = self.limit_tol;
                let th = Self::bisect(a, b, prev.margin - tol, |th| look_at(self, th).margin - tol);
                limit = Some(th);
                break 'scan;
            }
            self.min_margin = self.min_margin.min(cur.margin);
            // reach peaks at turning points of w_a
            let mut turn: Option<(f64, f64)> = None;
            if prev.wd * cur.wd < 0.0 {
                let tr = Self::bisect(prev_theta, theta, prev.wd, |th| look_at(self, th).wd);
                turn = Some((tr, look_at(self, tr).reach));
            }
            // joint-1 extrema
            if watches && cur.phi1_dot != 0.0 {
                let s = cur.phi1_dot.signum();
                if self.phi1_sign != 0.0 && s != self.phi1_sign {
                    let te = Self::bisect(prev_theta, theta, prev.phi1_dot, |th| {
                        look_at(self, th).phi1_dot
                    });
                    let le = self.look(&Self::probe_at(&dp, te), t + te * h);
                    let mut peak = self.reach_peak.max(prev.reach).max(le.reach);
                    if let Some((tr, r)) = turn {
                        if tr <= te {
                            peak = peak.max(r);
                            turn = None;
                        }
                    }
                    let started = self.system.controller.on_extremum(Extremum {
                        time: t + te * h,
                        phi1: le.phi1,
                        reach_peak: peak,
                    });
                    self.reach_peak = le.reach;
                    self.phi1_sign = s;
                    if started {
                        cut = Some(te);
                        break 'scan;
                    }
                }
                self.phi1_sign = s;
            }
            if let Some((_, r)) = turn {
                self.reach_peak = self.reach_peak.max(r);
            }
            self.reach_peak = self.reach_peak.max(cur.reach);
            prev = cur;
            prev_theta = theta;
        }
        let end_theta = limit.or(cut).unwrap_or(1.0);
        let t_stop = if end_theta == 1.0 {
            t1
        } else {
            t + end_theta * h
        };
        // output rows in (t, t_stop]
        while self.next_out < self.n_out {
            let to = self.next_out as f64 * self.dt_out;
            if to > t_stop + 1e-9 * self.dt_out {
                break;
            }
            let theta = ((to - t) / h).clamp(0.0, 1.0);
            self.dense_state(theta);
            let pr = Self::probe_at(&dp, theta);
            let yd = std::mem::take(&mut self.ydense);
            self.record(to, Some(&yd), &pr);
            self.ydense = yd;
            self.next_out += 1;
        }
        if end_theta < 1.0 {
            self.dense_state(end_theta);
            std::mem::swap(&mut self.y, &mut self.ydense);
            self.t = t_stop;
            self.pr = Self::probe_at(&dp, end_theta);
            if let Some(_th) = limit {
                self.min_margin = self.min_margin.min(self.limit_tol);
                self.limit_time = Some(t_stop);
                self.fail(
                    Status::Limit,
                    format!(
                        "the reach margin fell below simulation.limit_tolerance = {} m at t = {:.6} s",
                        self.limit_tol, t_stop
                    ),
                );
            }
        } else {
            std::mem::swap(&mut self.y, &mut self.rodas.y1);
            self.t = t1;
            self.flush_negligible();
            self.pr = self.system.probe(self.t, &self.y);
        }
        if self.y.iter().any(|v| !v.is_finite()) {
            self.fail(
                Status::Diverged,
                format!("non-finite state at t = {:.6} s", self.t),
            );
        }
    }
}
