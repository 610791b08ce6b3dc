//! One run of the model: set-up from the configuration, adaptive RODAS
//! steps, event location (joint-1 extrema, the hard limit), the uniform
//! output grid, the energy audit, the scores and the rating scores.
//!
//! The seam that everything else calls is [`simulate`].
//!
//! The parts: `result` (what a run yields), `assembly` (set-up),
//! `stepper` (the step loop and its settings), `events` (event location on
//! a step) and `recording` (the output grid and the audit).

mod assembly;
mod events;
mod recording;
mod result;
mod stepper;

pub use assembly::{
    assemble, assemble_controlled, assemble_reduced, initial_reach_margin, Assembly, MakeController,
};
pub use result::{Cause, Run, RunOptions, SimError, Status, Summary, TimeSeries};
pub use stepper::StepControl;

use super::scores::{score, steady_amplitude, Scores};
use super::system::QUADRATURES;
use crate::config::Model;
use std::time::Instant;
use stepper::Driver;

/// Run a model to its end time, the hard limit, or a breakdown.
pub fn simulate(model: &Model) -> Result<Run, SimError> {
    simulate_with(model, RunOptions::default())
}

/// MODEL.md's bound on the energy audit, a fraction of E(0).
pub const AUDIT_BOUND: f64 = 1.0e-6;

/// [`simulate`] with run options.
///
/// The energy audit is the run's own check of its integration error. A
/// run that ends `ok` with an audit above [`AUDIT_BOUND`] is repeated at a
/// 10x tighter `solver.tolerance`, up to `solver.audit_refinements` times
/// (the wall-clock limit covers all of them); one that still misses is
/// `diverged`, with the residual in its reason. A run that hit the limit
/// reports its audit as it is.
pub fn simulate_with(model: &Model, opts: RunOptions) -> Result<Run, SimError> {
    simulate_controlled(model, opts, &crate::control::from_model)
}

/// [`simulate_with`] under a caller's own arm-length controller: `make`
/// builds it from the model and the initial joint-1 angle (rad), in place
/// of the one `controller.kind` names, for every run the audit asks for.
/// It sees the same joint-1 extrema, and its actuator work enters the same
/// audit and scores. The gear has no arm: its runs ignore the length.
pub fn simulate_controlled(
    model: &Model,
    opts: RunOptions,
    make: MakeController<'_>,
) -> Result<Run, SimError> {
    let start = Instant::now();
    let mut tolerance = model.solver.tolerance;
    let mut refinements = 0;
    loop {
        let mut run = run_at(model, opts, tolerance, start, make)?;
        let s = &mut run.summary;
        if s.status != Status::Ok || s.energy_audit_residual < AUDIT_BOUND {
            return Ok(run);
        }
        if refinements == model.solver.audit_refinements {
            let cause = Cause::AuditMiss {
                residual: s.energy_audit_residual,
                tolerance,
                refinements,
            };
            s.status = cause.status();
            s.reason = Some(cause.to_string());
            s.cause = Some(cause);
            return Ok(run);
        }
        refinements += 1;
        tolerance /= 10.0;
    }
}

/// One run at the given local error tolerance.
fn run_at(
    model: &Model,
    opts: RunOptions,
    tol: f64,
    start: Instant,
    make: MakeController<'_>,
) -> Result<Run, SimError> {
    let Assembly {
        mut system,
        y0,
        e0,
        energy_scale,
        omega,
        ..
    } = assemble_controlled(model, make)?;
    let layout = system.layout;
    let n = layout.n;
    // error allowance: an energy scale for every state (a run that never
    // moves has none; any positive scale serves it)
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
    // tighter, where the weight's potential all but cancels E_b(0)); a run
    // from rest has E(0) = 0 and its own audit scale, and a run without
    // gravity has E(0) = E_b(0) and keeps its steps bit for bit
    let e_total = drv.total0.abs();
    if model.simulation.gravity != 0.0 && e_total > 0.0 && e_total < energy_scale {
        let f = (e_total / energy_scale).max(1e-4);
        let scale: Vec<f64> = drv
            .system
            .error_scale_of()
            .iter()
            .enumerate()
            .map(|(i, s)| {
                // energies (the audit integrals) by f, amplitudes by its root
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
        reason: drv.cause.map(|c| c.to_string()),
        cause: drv.cause,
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
        steady_current_a: steady_amplitude(&series.t, &series.current, window),
        l2_travel_m: model.mechanism.l2 - final_l2,
        ramp_starts: drv.system.controller.ramp_starts().to_vec(),
        fit_window_end: sc.window_end,
        envelope_peaks: sc.envelope_peaks,
        steps: drv.steps,
        rejected_steps: drv.rejected,
        rhs_evaluations: drv.rodas.evaluations,
        end_time: drv.t,
        solver_tolerance: tol,
        wall_time_s: start.elapsed().as_secs_f64(),
    };
    Ok(Run { series, summary })
}
