//! What the fixed-step integrator probes share: a case with its RODAS
//! reference and the coupled system at rest, and the check of each step's
//! end against MODEL.md's accuracy (the energy audit, `w_a`).

use vamp::sim::run::assemble_reduced;
use vamp::sim::system::Coupled;
use vamp::sim::{simulate_with, RunOptions};
use vamp::Model;

pub type Error = Box<dyn std::error::Error>;

/// The fixed steps in ms of a `--step=MS[,MS...]` value, s.
pub fn parse_steps(value: &str) -> Result<Vec<f64>, Error> {
    value
        .split(',')
        .map(|ms| match ms.parse::<f64>() {
            Ok(v) if v > 0.0 && v.is_finite() => Ok(v * 1e-3),
            _ => Err(format!(
                "--step = {value}: the steps in ms, positive numbers separated by commas"
            )
            .into()),
        })
        .collect()
}

/// The total energy E of a state, J, and its `w_a`, m, as the run's
/// output grid records them.
pub fn energy(sys: &Coupled, inductance: f64, t: f64, y: &[f64]) -> Option<(f64, f64)> {
    let pr = sys.probe(t, y);
    let it = sys.observe(&pr, &sys.controller.arm(t)).ok()?;
    let e = sys.beam_energy(y)
        + sys.beam_weight_potential(y)
        + it.kinetic
        + it.potential
        + it.capacitor
        + 0.5 * inductance * it.current * it.current;
    Some((e, pr.w))
}

/// What one fixed-step run gives.
#[derive(Default)]
pub struct Outcome {
    pub steps: usize,
    pub evaluations: usize,
    /// The largest energy audit at a step's end, a fraction of E(0).
    pub audit: f64,
    /// The largest `|w_a - w_a,ref|` at a step's end on the output grid, m.
    pub gap: f64,
    /// Where the run could not go on, and why, if it stopped.
    pub stopped: Option<(f64, &'static str)>,
}

impl Outcome {
    /// `, stopped at t = ... s (why)` where the run stopped, else nothing.
    pub fn stop_note(&self) -> String {
        self.stopped.map_or(String::new(), |(t, why)| {
            format!(" (stopped at t = {t:.3} s: {why})")
        })
    }
}

/// What a step's end is checked against: the audit and the reference's `w_a`.
pub struct Check {
    /// E(0), J.
    pub e0: f64,
    /// L_t, H (zero where the current is not a state).
    pub inductance: f64,
    /// The reference's `w_a` on the output grid, m.
    pub w_ref: Vec<f64>,
    /// `max |w_a,ref|`, m.
    pub peak: f64,
    /// The output step, s.
    pub dt: f64,
}

impl Check {
    /// Record the audit and the `w_a` gap at a step's end at `t`; false
    /// where the transmission cannot reach the state.
    pub fn step_end(&self, sys: &Coupled, t: f64, y: &[f64], out: &mut Outcome) -> bool {
        let Some((e, w)) = energy(sys, self.inductance, t, y) else {
            out.stopped = Some((t, "out of the transmission's reach"));
            return false;
        };
        let a = sys.layout.audit;
        let residual = self.e0 - e - y[a] - y[a + 1] - y[a + 3] + y[a + 2] + y[a + 4];
        out.audit = out.audit.max(residual.abs() / self.e0);
        let idx = (t / self.dt).round();
        if (idx * self.dt - t).abs() < 1e-9 * self.dt && (idx as usize) < self.w_ref.len() {
            out.gap = out.gap.max((w - self.w_ref[idx as usize]).abs());
        }
        true
    }
}

/// A case set up for a probe.
pub struct Setup {
    pub model: Model,
    /// The coupled system on the beam `solver.reduction` names, and its state at rest.
    pub sys: Coupled,
    pub y0: Vec<f64>,
    pub check: Check,
    /// RODAS at the model's own tolerance, checked like a probe's run
    /// (its audit is the run's own, over the output grid).
    pub rodas: Outcome,
}

impl Setup {
    /// The case `name` with `sets` applied, its reference (RODAS at 1e-10)
    /// and RODAS at the model's tolerance.
    pub fn new(name: &str, sets: &[String]) -> Result<Setup, Error> {
        let model = vamp::cases::case(name)?.with_overrides(sets)?;
        let reference = simulate_with(
            &model.with_overrides(&[
                "solver.tolerance=1e-10".to_string(),
                "solver.audit_refinements=0".to_string(),
            ])?,
            RunOptions::default(),
        )?;
        let w_ref = reference.series.w_attach;
        let peak = w_ref.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
        let rodas = simulate_with(&model, RunOptions::default())?;
        let gap = rodas
            .series
            .w_attach
            .iter()
            .zip(&w_ref)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        let asm = assemble_reduced(&model)?;
        let sys = asm.system;
        let inductance = match sys.layout.current {
            Some(_) => sys.generator.inductance,
            None => 0.0,
        };
        let (e0, _) =
            energy(&sys, inductance, 0.0, &asm.y0).ok_or("the initial state has no pose")?;
        Ok(Setup {
            rodas: Outcome {
                steps: rodas.summary.steps,
                evaluations: rodas.summary.rhs_evaluations,
                audit: rodas.summary.energy_audit_residual,
                gap,
                stopped: None,
            },
            check: Check {
                e0,
                inductance,
                w_ref,
                peak,
                dt: model.simulation.output_step,
            },
            model,
            sys,
            y0: asm.y0,
        })
    }
}
