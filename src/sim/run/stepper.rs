//! The stepping loop: adaptive RODAS steps under named step-control
//! settings, with the step budget, the wall-clock limit and breakdowns.

use crate::config::Model;
use crate::model::generator::Circuit;
use crate::sim::integrator::{Rodas, StiffSystem};
use crate::sim::system::{Coupled, Probe};
use crate::sim::{Cause, RunOptions, Status, TimeSeries};
use std::time::Instant;

/// The step-size control of the stepping loop, by name. The run uses
/// [`StepControl::DEFAULT`]; the numbers are those the accuracy figures of
/// the README were measured with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepControl {
    /// First step as a fraction of the output step, ...
    pub first_step_fraction: f64,
    /// ... and at most this long, s.
    pub first_step_max: f64,
    /// Safety factor on the optimal step `h err^(-1/4)`.
    pub safety: f64,
    /// Exponent of the error in the step-size update (minus one over the
    /// embedded order plus one).
    pub exponent: f64,
    /// Least and largest ratio of one step to the previous.
    pub shrink_min: f64,
    pub grow_max: f64,
    /// Largest ratio after a rejected step (never grow on a rejection).
    pub reject_max: f64,
    /// Ratio after a step that left the model's domain.
    pub domain_shrink: f64,
    /// A step below this fraction of max(T, 1 s) is an underflow.
    pub underflow: f64,
    /// The wall-clock limit is checked every this many attempts.
    pub clock_every: usize,
    /// States below this fraction of their error allowance are set to zero.
    pub flush_below: f64,
}

impl StepControl {
    pub const DEFAULT: StepControl = StepControl {
        first_step_fraction: 0.1,
        first_step_max: 1.0e-4,
        safety: 0.9,
        exponent: -0.25,
        shrink_min: 0.2,
        grow_max: 4.0,
        reject_max: 0.9,
        domain_shrink: 0.25,
        underflow: 1.0e-13,
        clock_every: 64,
        flush_below: 1.0e-30,
    };

    /// Ratio of the next step to this one after a step with scaled error `err`.
    pub fn factor(&self, err: f64) -> f64 {
        (self.safety * err.max(1e-10).powf(self.exponent)).clamp(self.shrink_min, self.grow_max)
    }
}

impl Default for StepControl {
    fn default() -> Self {
        StepControl::DEFAULT
    }
}

/// The stepping loop's state.
pub(super) struct Driver {
    pub(super) system: Coupled,
    pub(super) rodas: Rodas,
    pub(super) t: f64,
    pub(super) y: Vec<f64>,
    pub(super) pr: Probe,
    pub(super) t_end: f64,
    pub(super) dt_out: f64,
    pub(super) next_out: usize,
    pub(super) n_out: usize,
    pub(super) limit_tol: f64,
    pub(super) max_steps: usize,
    pub(super) series: TimeSeries,
    pub(super) status: Status,
    pub(super) limit_time: Option<f64>,
    pub(super) cause: Option<Cause>,
    pub(super) min_margin: f64,
    pub(super) steps: usize,
    pub(super) rejected: usize,
    pub(super) audit_max: f64,
    pub(super) total0: f64,
    pub(super) peak_current: f64,
    /// sum of I^2 over the output rows, A^2
    pub(super) sum_current2: f64,
    pub(super) peak_generator_power: f64,
    pub(super) peak_joint_speed: f64,
    pub(super) peak_actuator_power: f64,
    /// largest |W_f| and largest E on the output grid, J (the audit's scale from rest)
    pub(super) max_work: f64,
    pub(super) max_energy: f64,
    pub(super) inductance: f64,
    /// sign of phi1' seen last (0 before the first motion)
    pub(super) phi1_sign: f64,
    /// largest reach since the last joint-1 extremum
    pub(super) reach_peak: f64,
    pub(super) ydense: Vec<f64>,
    /// record only the columns the scores read ([`RunOptions::scores_only`])
    pub(super) scores_only: bool,
}

impl Driver {
    pub(super) fn new(model: &Model, system: Coupled, y0: Vec<f64>, _e0: f64) -> Driver {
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
            cause: None,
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
            scores_only: false,
            system,
        };
        let y = d.y.clone();
        d.total0 = d.total_energy(&y, &d.pr.clone(), 0.0).total;
        let look = d.look(&d.pr.clone(), 0.0);
        d.min_margin = look.margin;
        d.reach_peak = look.reach;
        d
    }

    pub(super) fn fail(&mut self, cause: Cause) {
        self.status = cause.status();
        self.cause = Some(cause);
    }

    pub(super) fn run(&mut self, opts: &RunOptions, start: Instant) {
        self.scores_only = opts.scores_only;
        self.reserve();
        let pr = self.pr;
        self.record(0.0, None, &pr);
        self.next_out = 1;
        let ctl = StepControl::DEFAULT;
        let mut h = (self.dt_out * ctl.first_step_fraction)
            .min(ctl.first_step_max)
            .min(self.t_end);
        let watches = self.system.controller.watches_extrema();
        while self.t < self.t_end && self.status == Status::Ok {
            if self.steps + self.rejected >= self.max_steps {
                self.fail(Cause::StepBudget {
                    time: self.t,
                    max_steps: self.max_steps,
                });
                break;
            }
            if let Some(limit) = opts.wall_limit_s {
                if (self.steps + self.rejected).is_multiple_of(ctl.clock_every)
                    && start.elapsed().as_secs_f64() > limit
                {
                    self.fail(Cause::WallClock {
                        time: self.t,
                        limit_s: limit,
                    });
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
                    h = step * ctl.domain_shrink;
                    if h < ctl.underflow * self.t_end.max(1.0) {
                        self.fail(Cause::StepSizeTooSmall {
                            time: self.t,
                            left_domain: true,
                        });
                    }
                    continue;
                }
            };
            let factor = ctl.factor(err);
            if err > 1.0 {
                self.rejected += 1;
                h = step * factor.min(ctl.reject_max);
                if h < ctl.underflow * self.t_end.max(1.0) {
                    self.fail(Cause::StepSizeTooSmall {
                        time: self.t,
                        left_domain: false,
                    });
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
    /// Returns whether any state was changed.
    pub(super) fn flush_negligible(&mut self) -> bool {
        let scale = self.system.error_scale();
        let below = StepControl::DEFAULT.flush_below;
        let mut changed = false;
        for (v, s) in self.y.iter_mut().zip(scale) {
            if v.abs() < below * s {
                // -0.0 becomes +0.0 too
                changed |= v.to_bits() != 0;
                *v = 0.0;
            }
        }
        changed
    }
}

#[cfg(test)]
mod tests {
    use super::StepControl;

    /// The step ratio is the classical `safety err^(-1/4)` inside its
    /// bounds: a step at exactly the allowed error shrinks by the safety
    /// factor, a smaller error grows the step, a larger one shrinks it,
    /// and neither beyond the bounds.
    #[test]
    fn step_ratio_follows_the_error_within_bounds() {
        let c = StepControl::DEFAULT;
        assert!((c.factor(1.0) - c.safety).abs() < 1e-15);
        assert!((c.factor(1.0 / 16.0) - 2.0 * c.safety).abs() < 1e-12);
        assert_eq!(c.factor(0.0), c.grow_max);
        assert_eq!(c.factor(1e6), c.shrink_min);
        let mut last = f64::INFINITY;
        for k in -12..12 {
            let f = c.factor(2f64.powi(k));
            assert!(f <= last && (c.shrink_min..=c.grow_max).contains(&f));
            last = f;
        }
    }
}
