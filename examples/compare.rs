//! Compare mechanism geometries from Rust: a few variants of the paper's
//! inertial dyad, each re-optimised over its load resistance, run, analysed
//! and ranked through the library, the table, figures and README written to
//! a folder.
//!
//! `cargo run --release --example compare -- [DIR]` (default: `vamp-compare` in
//! the system's temporary folder)

#[macro_use]
mod common;

use std::path::Path;
use std::time::Instant;
use vamp::study::compare::{self, ranking, ComparisonSpec, Outcome};
use vamp::study::Journal;

const COMPARISON: &str = r#"
[comparison]
name = "example-compare"
about = "The paper's dyad against three changes of its geometry, each at the load resistance that damps it most within a 0.25 A peak current."

[base]
case = "inertial-resistor"
set = ["simulation.duration=2.0"]

[[variant]]
name = "paper"
about = "the paper's dyad: pivot 0.40 m above node 4"
set = []

[[variant]]
name = "pivot-further"
about = "pivot 20 mm lower, further from the singular position"
set = ["mechanism.pivot_height=0.38"]

[[variant]]
name = "generator-elbow"
about = "the generator at the elbow (joint 2) instead of the pivot"
set = ["generator.joint=2"]

[[variant]]
name = "gear-rest-ratio"
about = "a constant-ratio gear at the dyad's rest ratio"
set = ["mechanism.kind=gear"]

[reoptimise]
seed = 1
budget = 6

[[reoptimise.variable]]
key = "generator.resistance"
min = 0.5
max = 200.0
log = true

[reoptimise.objective]
score = "decay_rate_energy"
sense = "maximise"

[[reoptimise.constraint]]
score = "peak_current_a"
max = 0.25

[[reoptimise.constraint]]
score = "min_reach_margin"
min = 0.0005

[reoptimise.optimiser]
method = "golden-section"
"#;

fn main() -> anyhow::Result<()> {
    common::finish(run())
}

fn run() -> anyhow::Result<()> {
    let out = common::out_dir("vamp-compare");
    let out = out.as_path();
    let start = Instant::now();
    std::fs::create_dir_all(out)?;
    // the comparison beside its results, so that the README's command reruns it
    let file = out.join("comparison.toml");
    std::fs::write(&file, COMPARISON)?;
    let spec = ComparisonSpec::from_toml_str(COMPARISON)?;
    spec.validate()?;
    let models = spec.models(Path::new("."))?;
    // no journal for any variant's re-optimisation, no progress bar
    let journals: Vec<Option<Journal>> = spec.variants.iter().map(|_| None).collect();
    let done = compare::run(&spec, &models, &journals, &())?;
    let ran = start.elapsed().as_secs_f64();
    let outcomes: Vec<Outcome> = done.iter().map(|d| d.outcome.clone()).collect();
    let order = ranking(&outcomes);
    let threads = rayon::current_num_threads();
    let wall = vamp::report::compare::write(out, &file, &spec, &done, &order, ran, threads, start)?;
    for line in vamp::report::compare::summary(&spec, &done, &order, wall, threads) {
        say!("{line}");
    }
    say!("results in {}", out.display());
    Ok(())
}
