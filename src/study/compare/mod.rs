//! Comparison files: named variants of one base design, each optionally
//! re-optimised over the same variables, and the ranking that compares them.
//!
//! A comparison is a TOML file (see `studies/geometries.toml`):
//!
//! ```toml
//! [comparison]
//! name = "geometries"
//!
//! [base]                      # as in a study file
//! case = "inertial-resistor"
//!
//! [[variant]]
//! name = "paper"              # also the folder of its results
//! about = "the paper's dyad"
//! set = []                    # MODEL.md keys, KEY=VALUE, applied on the base
//!
//! [reoptimise]                # optional: per variant, a study of these variables
//! budget = 30
//! [[reoptimise.variable]]
//! key = "generator.resistance"
//! min = 0.5
//! max = 200.0
//! log = true
//! ```
//!
//! `[reoptimise]` takes the keys of a study file's `[study]` (`seed`,
//! `budget`), `[[variable]]`, `[objective]`, `[[constraint]]`, `[optimiser]`
//! and `[evaluation]`; each variant becomes one [`StudySpec`](crate::study::StudySpec) whose base is the
//! variant, run by the study layer's optimiser. Unknown keys are rejected with
//! their full path.
//!
//! Variants are ranked by `decay_rate_energy` (MODEL.md's primary score),
//! whatever the re-optimisation's objective; a variant whose run could not
//! start or did not end `ok` is listed after the ranked ones, with its status
//! and reason. The linear modal analysis predicts the ranking: the first
//! damped mode's `zeta * omega` is the decay rate of the beam energy in the
//! linear limit ([`modal_ranking`], [`modal_disagreements`]).
//!
//! The comparison file lives in [`spec`], what each variant gave and the
//! rankings in [`outcome`], the driver of `vamp compare` in [`run`](mod@run); the
//! files it writes are made in [`crate::report::compare`].

pub mod outcome;
pub mod run;
pub mod spec;

pub use outcome::*;
pub use run::{run, VariantRun};
pub use spec::*;
