//! The paper's claims (MODEL.md section 8) checked against our runs: the
//! six cases as the claims see them ([`case`]), the verdict on each claim
//! with the numbers that decide it ([`claims`]), and the driver of
//! `vamp paper` ([`run`](mod@run)). The measures read off a series live in
//! [`crate::sim::signal`]; the README and figures are made in
//! [`crate::report::paper`].
//!
//! The verdicts never tune anything: a claim that our runs do not bear out
//! is reported as not holding, with the numbers and the reason found.

pub mod case;
pub mod claims;
pub mod run;

pub use crate::sim::signal::{
    asymmetry, observed_frequency, turning_points, Asymmetry, Turn, ASYMMETRY_THRESHOLD,
    TURN_FRACTION,
};
pub use case::*;
pub use claims::*;
pub use run::run;
