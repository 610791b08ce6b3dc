//! vamp: velocity-amplified electromagnetic vibration damping.
//!
//! A flexible beam is damped by a DC generator driven through a two-arm
//! mechanism (a dyad) that sits near its kinematic singularity, so a small
//! beam motion turns the generator fast. The physics is free of I/O:
//! configuration ([`config`]), the model's parts ([`model`]), the
//! arm-length controller ([`control`]) and the simulator ([`sim`]). The
//! workflow sits around it: studies ([`study`], the paper's claims among
//! them in [`study::paper`]) and the files and figures they write
//! ([`report`]). The command line (`vamp`) is the binary around them.
//!
//! Every study kind has an entry point that returns a typed result and a
//! writer for its files: [`study::thresholds::run`](fn@study::thresholds::run) and
//! [`report::thresholds::write`], [`study::calibrate::run`](fn@study::calibrate::run),
//! [`study::compare::run`](fn@study::compare::run), [`study::sensitivity::run::run`],
//! [`study::optimise::search`], [`study::front::run`] and
//! [`study::paper::run`](fn@study::paper::run), each with its `report::<kind>` module. They run on
//! the current rayon pool and tell a [`Progress`] how far they have got
//! (`&()` listens to nothing); `examples/` has one of each kind.
//!
//! A caller's own [`Controller`] runs through [`simulate_controlled`], under
//! the same events, energy audit and scores as the built-in ones.
//!
//! ```
//! let model = vamp::cases::case("inertial-resistor").unwrap()
//!     .with_overrides(&["simulation.duration=0.5"]).unwrap();
//! let run = vamp::sim::simulate(&model).unwrap();
//! assert_eq!(run.summary.status, vamp::sim::Status::Ok);
//! assert!(run.summary.energy_audit_residual < 1e-6);
//! ```

pub mod cases;
pub mod config;
pub mod control;
pub mod model;
pub mod numfmt;
pub mod provenance;
pub mod report;
pub mod sim;
pub mod study;

pub use config::Model;
pub use control::Controller;
pub use sim::{simulate, simulate_controlled, Cause, Run, SimError, Status};
pub use study::progress::Progress;
