//! Arm-length control: the imposed (rheonomic) length of arm 2 over time.
//!
//! A controller owns the schedule `l2(t)` and may change it at the joint-1
//! extrema that the simulator reports. [`Fixed`] keeps the length;
//! [`RangeThreshold`] is the paper's algorithm (MODEL.md section 5).

mod range_threshold;

pub use range_threshold::RangeThreshold;

use crate::config::{ControllerKind, Model};

/// Arm-2 length and its first two time derivatives (a model type: the
/// mechanism's pose needs it, the controller sets it).
pub use crate::model::mechanism::ArmState;

/// A joint-1 extremum as the simulator reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremum {
    /// s
    pub time: f64,
    /// rad
    pub phi1: f64,
    /// Largest reach |P - O| between the previous extremum and this one, m.
    pub reach_peak: f64,
}

/// An arm-length controller.
pub trait Controller: Send {
    /// The imposed arm state at time `t`.
    fn arm(&self, t: f64) -> ArmState;
    /// Whether the length is changing at `t` (a ramp is running).
    fn is_moving(&self, t: f64) -> bool;
    /// The first time after `t` at which the imposed motion is not smooth
    /// (a ramp's end); integrator steps land on it.
    fn next_breakpoint(&self, t: f64) -> Option<f64>;
    /// Whether this controller needs the joint-1 extrema at all.
    fn watches_extrema(&self) -> bool;
    /// Take note of an extremum; returns true when a ramp starts at its time.
    fn on_extremum(&mut self, ext: Extremum) -> bool;
    /// Start times of the ramps so far, s.
    fn ramp_starts(&self) -> &[f64];
}

/// No control: arm 2 keeps its initial length.
#[derive(Debug, Clone)]
pub struct Fixed {
    pub l2: f64,
}

impl Controller for Fixed {
    fn arm(&self, _t: f64) -> ArmState {
        ArmState::fixed(self.l2)
    }
    fn is_moving(&self, _t: f64) -> bool {
        false
    }
    fn next_breakpoint(&self, _t: f64) -> Option<f64> {
        None
    }
    fn watches_extrema(&self) -> bool {
        false
    }
    fn on_extremum(&mut self, _ext: Extremum) -> bool {
        false
    }
    fn ramp_starts(&self) -> &[f64] {
        &[]
    }
}

/// The controller a model asks for, starting from joint-1 angle `phi1_0`.
pub fn from_model(model: &Model, phi1_0: f64) -> Box<dyn Controller> {
    let c = &model.controller;
    match c.kind {
        ControllerKind::None => Box::new(Fixed {
            l2: model.mechanism.l2,
        }),
        ControllerKind::RangeThreshold => Box::new(RangeThreshold::new(
            model.mechanism.l1,
            model.mechanism.l2,
            c,
            phi1_0,
        )),
    }
}
