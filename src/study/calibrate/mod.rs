//! The inverse question: which assumed parameters (those MODEL.md marks
//! "assumed": the generator constant, its inductance and internal
//! resistance, the controller's step, rate and margin) make the paper's
//! tuned thresholds and claims come out? A bilevel study: an outer
//! optimiser over the assumptions, and at each outer point the inner 1-D
//! threshold tuning of [`super::thresholds`] for every mechanism plus the
//! paper's six cases for the claims of MODEL.md section 8.
//!
//! **Mismatch.** At one set of assumptions, for each mechanism `i` with the
//! paper's threshold `p_i`:
//! - `d_i` is the distance from `p_i` to the nearest near-optimal sample of
//!   the inner tuning (a sample within `tuning.plateau` of the best decay
//!   rate; the paper's threshold is itself evaluated, so `d_i = 0` exactly
//!   when it is near-optimal). The tuning's resolution is its coarse grid
//!   plus the bracketing search's points.
//! - for each claim `j` of [`crate::study::paper::assess`] (run on the six cases,
//!   the control cases at the paper's thresholds), a shortfall `s_j >= 0`,
//!   0 when the claim holds: for a decay order open < resistor < control,
//!   the violated gaps relative to the resistor's rate; for an asymmetry
//!   claim, each run's distance from the side of
//!   [`crate::study::paper::ASYMMETRY_THRESHOLD`] the claim needs, over the
//!   threshold; 1 for a frequency claim that fails or a run that could not
//!   be measured; at least 0.001 for any claim that does not hold.
//!
//! - with `match.control_gain` > 0 ("the control damps *significantly*
//!   better", MODEL.md section 8), a check per mechanism that the control
//!   case's decay rate is at least `1 + control_gain` times the resistor
//!   case's, its shortfall the missing gain relative to the resistor's rate.
//!
//! The outer optimiser minimises `sum_i d_i / match.tolerance +
//! match.claim_weight * sum_j s_j`. A set *reproduces the paper* when every
//! `d_i <= match.tolerance` and every claim and check holds. A set the model rejects
//! costs [`INVALID_COST`], and the record says why.
//!
//! **Journal.** Inner evaluations go through the [`Evaluator`](crate::study::evaluate::Evaluator) and its
//! journal; each whole outer point ([`outer::OuterEval`]) is journaled
//! too, in a journal of its own, so a resumed study answers it at once.
//!
//! The study file lives in [`spec`], the claims in [`claims`], the outer
//! points in [`outer`], their evaluation in [`calibrator`], the results in
//! [`result`] and the driver of `vamp calibrate` in [`run`](mod@run); the files it
//! writes are made in [`crate::report::calibrate`].

pub mod calibrator;
pub mod claims;
pub mod outer;
pub mod result;
pub mod run;
pub mod spec;

pub use calibrator::*;
pub use claims::*;
pub use outer::*;
pub use result::*;
pub use run::run;
pub use spec::*;
