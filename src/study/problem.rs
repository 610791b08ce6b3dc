//! What a study method asks of what it studies: one [`Problem`], the seam
//! between the methods (the optimisers, the mixed search, NSGA-II, the
//! threshold tuning, the sensitivity methods) and the evaluations they
//! request, in the spirit of argmin's split of problem, solver and executor.
//!
//! Every request is tagged `(stream, seq)`: the stream of the method's run
//! that asks (a Nelder-Mead start, a combination of a mixed space, a sweep;
//! 0 where there is one) and the request's number within it. The tag, never
//! the order in which threads finish, orders the records and the reports,
//! so that a study's result does not depend on the thread count; a method
//! numbers its requests before it runs them in parallel. (The journal holds
//! evaluations in the order they finish and is read back by design key, so
//! its order does not matter.)
//!
//! Each method is bounded on the input and output it needs:
//!
//! | method | input | output |
//! |---|---|---|
//! | [`super::optimise::minimise`] | unit coordinates `[f64]` | cost `f64`, minimised |
//! | [`super::mixed::search`] | a design [`super::space::Point`] | cost `f64`, minimised |
//! | [`super::pareto::run`] (stream 0) | unit coordinates `[f64]` | objectives (minimised) and violation `(Vec<f64>, f64)` |
//! | [`super::thresholds::tune()`] | a threshold `f64`, rad | `Option<f64>`, maximised; `None` where infeasible |
//! | [`super::sensitivity::Response`] | unit coordinates `[f64]` | `Vec<Option<f64>>`, one per output; `None` where undefined |
//!
//! The study's [`super::Evaluator`] is seen through a small view for each
//! (its cost at unit coordinates, or of a design; a score picked from its
//! evaluation), and a method's own change of coordinates (a bracket, a
//! subspace, the relaxed encoding) is a problem over the problem it wraps.

/// A function of the method's input, told which stream and request asks.
pub trait Problem: Sync {
    /// Where the method evaluates: unit coordinates, a design, a threshold.
    type Input: ?Sized;
    /// What the method reads off an evaluation: a cost, objectives, scores.
    type Output;
    /// The output at `input`, for request `seq` of stream `stream`.
    fn evaluate(&self, stream: usize, seq: usize, input: &Self::Input) -> Self::Output;
}
