//! Studies: many simulations driven by an outer method. A study file names a
//! base design, variables with bounds, an objective and constraints
//! ([`spec`]); designs are evaluated in parallel with a robust ensemble and
//! an append-only journal ([`evaluate`], [`journal`]); optimisers search the
//! variables ([`optimise`]); sensitivity methods rank them around a design
//! and over the box ([`sensitivity`]). Every method asks for its
//! evaluations through one [`Problem`] trait, bounded on the input and
//! output it needs ([`problem`]).

pub mod baselines;
pub mod best;
pub mod calibrate;
pub mod compare;
pub mod evaluate;
pub mod fresh_ensemble;
pub mod frf;
pub mod front;
pub mod full_beam;
pub mod independent;
pub mod journal;
pub mod map;
pub mod memo;
pub mod mixed;
pub mod optimise;
pub mod paper;
pub mod pareto;
pub mod problem;
pub mod progress;
pub mod score;
pub mod sensitivity;
pub mod shards;
pub mod space;
pub mod spec;
pub mod thresholds;

pub use evaluate::{Evaluation, Evaluator, Record};
pub use journal::Journal;
pub use problem::Problem;
pub use spec::{load, StudySpec};
