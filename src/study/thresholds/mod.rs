//! Tuning the range-threshold controller's threshold, one mechanism at a
//! time: the study file of `vamp thresholds`, the plateau of a staircase
//! objective, and the inner 1-D tuning (a coarse sweep, then a bracketing
//! search inside the best bracket).
//!
//! The decay rate against the threshold is a staircase: a ramp starts at an
//! extremum whose swing is below the threshold, so the schedule of ramps, and
//! with it the run, changes only where the threshold crosses one of the
//! finitely many swings the run sees. Between those crossings the decay rate
//! is exactly constant; at a crossing it jumps, up or down. A "tuned
//! threshold" is therefore an interval, and this module reports it as one.
//!
//! **Plateau.** Given samples `(threshold, value)` of a maximised objective,
//! the optimum is the best sample (ties to the smallest threshold). The
//! near-optimal level is `best - rel * |best|` (`rel` = `tuning.plateau`,
//! 1 % by default). The plateau is the run of consecutive samples, in
//! threshold order, that contains the optimum and stays at or above that
//! level; an infeasible sample ends it. Its `lo` and `hi` are the outermost
//! samples in the run, so `hi - lo` is a lower bound of the true width; the
//! first samples outside (`outer_lo`, `outer_hi`) bound it from above. A
//! plateau that reaches the first or last sample is open on that side: it
//! may go on beyond the range searched.
//!
//! **Inner tuning.** `tuning.coarse` evenly spaced thresholds over
//! `[tuning.min, tuning.max]`, plus any extra thresholds asked for (the
//! paper's value), are evaluated in parallel; the bracket is the best
//! sample's two neighbours in threshold order; Brent's method (or golden
//! section) then spends `tuning.budget` evaluations inside it, through
//! [`crate::study::optimise::minimise`]. Every sample counts for the optimum and the
//! plateau. An infeasible threshold (hard limit, failed run) costs
//! [`INFEASIBLE_COST`] in the bracketing search, worse than any decaying run.

//!
//! The study file lives in [`spec`], the tuning in [`tune`](mod@tune), the results in
//! [`result`] and the driver of `vamp thresholds` in [`run`](mod@run); the files it
//! writes are made in [`crate::report::thresholds`].

pub mod result;
pub mod run;
pub mod spec;
pub mod tune;

pub use result::*;
pub use run::run;
pub use spec::*;
pub use tune::*;
