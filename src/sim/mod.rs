//! Simulation: the coupled ODE, its stiff integrator, the run with its events
//! and outputs, the scores, and the linear modal analysis.

pub mod integrator;
mod lean;
pub mod modal;
pub mod reduce;
pub mod run;
pub mod scores;
pub mod signal;
pub mod system;

pub use modal::{modal_analysis, ModalReport};
pub use run::{
    initial_reach_margin, simulate, simulate_controlled, simulate_with, Cause, Run, RunOptions,
    SimError, Status, Summary, TimeSeries,
};
