//! The paper's range-threshold controller (MODEL.md section 5).
//!
//! At every joint-1 extremum outside a ramp, the swing since the previous
//! extremum is compared with a threshold; a small swing starts a cycloidal
//! ramp that shortens arm 2 by one step, provided the arm stays above its
//! minimum and keeps a reach margin against the recent peak reach.

use super::{ArmState, Controller, Extremum};
use crate::config::ControllerConfig;
use std::f64::consts::PI;

/// A running ramp.
#[derive(Debug, Clone, Copy)]
struct Ramp {
    t0: f64,
    l_start: f64,
    duration: f64,
}

/// State of the range-threshold controller.
#[derive(Debug, Clone)]
pub struct RangeThreshold {
    l1: f64,
    threshold: f64,
    step: f64,
    rate: f64,
    margin: f64,
    l2_min: f64,
    /// Length before the current (or last) ramp, or the initial length.
    l_base: f64,
    ramp: Option<Ramp>,
    prev_phi1: f64,
    /// Reach peaks of the last two inter-extremum intervals (older first).
    peaks: [f64; 2],
    starts: Vec<f64>,
}

impl RangeThreshold {
    pub fn new(l1: f64, l2: f64, c: &ControllerConfig, phi1_0: f64) -> RangeThreshold {
        RangeThreshold {
            l1,
            threshold: c.threshold,
            step: c.step,
            rate: c.rate,
            margin: c.margin,
            l2_min: c.l2_min,
            l_base: l2,
            ramp: None,
            prev_phi1: phi1_0,
            peaks: [f64::NEG_INFINITY; 2],
            starts: Vec::new(),
        }
    }

    /// The length once any ramp has finished.
    fn settled_length(&self) -> f64 {
        match self.ramp {
            Some(r) => r.l_start - self.step,
            None => self.l_base,
        }
    }
}

impl Controller for RangeThreshold {
    fn arm(&self, t: f64) -> ArmState {
        let Some(r) = self.ramp else {
            return ArmState::fixed(self.l_base);
        };
        if t <= r.t0 {
            return ArmState::fixed(r.l_start);
        }
        let s = (t - r.t0) / r.duration;
        if s >= 1.0 {
            return ArmState::fixed(r.l_start - self.step);
        }
        let (sin, cos) = (2.0 * PI * s).sin_cos();
        ArmState {
            l2: r.l_start - self.step * (s - sin / (2.0 * PI)),
            l2_dot: -self.step / r.duration * (1.0 - cos),
            l2_ddot: -self.step / (r.duration * r.duration) * 2.0 * PI * sin,
        }
    }

    fn is_moving(&self, t: f64) -> bool {
        matches!(self.ramp, Some(r) if t > r.t0 && t < r.t0 + r.duration)
    }

    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        self.ramp.map(|r| r.t0 + r.duration).filter(|&end| end > t)
    }

    fn watches_extrema(&self) -> bool {
        true
    }

    fn on_extremum(&mut self, ext: Extremum) -> bool {
        self.peaks = [self.peaks[1], ext.reach_peak];
        let running = matches!(self.ramp, Some(r) if ext.time < r.t0 + r.duration);
        let rho = (ext.phi1 - self.prev_phi1).abs();
        self.prev_phi1 = ext.phi1;
        if running {
            return false;
        }
        let l2 = self.settled_length();
        let r_peak = self.peaks[0].max(self.peaks[1]);
        let start = rho < self.threshold
            && l2 - self.step >= self.l2_min
            && self.l1 + l2 - self.step - r_peak >= self.margin;
        if start {
            self.l_base = l2;
            self.ramp = Some(Ramp {
                t0: ext.time,
                l_start: l2,
                duration: self.step / self.rate,
            });
            self.starts.push(ext.time);
        }
        start
    }

    fn ramp_starts(&self) -> &[f64] {
        &self.starts
    }
}
