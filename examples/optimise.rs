//! Optimise a design from Rust: a small particle-swarm search over the load
//! resistance and the initial arm length, checked against its simple
//! alternatives (the baselines), its report written to a folder.
//!
//! `cargo run --release --example optimise -- [DIR]` (default: `vamp-optimise` in
//! the system's temporary folder)

#[macro_use]
mod common;

use std::path::Path;
use vamp::study::{optimise, StudySpec};

const STUDY: &str = r#"
[study]
name = "example-optimise"
seed = 5
budget = 60

[base]
case = "inertia-free-resistor"
set = ["simulation.duration=2.0"]

[[variable]]
key = "generator.resistance"
min = 2.0
max = 40.0
log = true

[[variable]]
key = "mechanism.l2"
min = 0.2205
max = 0.2300

[objective]
score = "decay_rate_energy"

[[constraint]]
score = "min_reach_margin"
min = 0.0005

[optimiser]
method = "particle-swarm"
population = 10
"#;

fn main() -> anyhow::Result<()> {
    common::finish(run())
}

fn run() -> anyhow::Result<()> {
    let out = common::out_dir("vamp-optimise");
    let out = out.as_path();
    std::fs::create_dir_all(out)?;
    // the study beside its results, so that the README's command reruns it
    let file = out.join("study.toml");
    std::fs::write(&file, STUDY)?;
    let spec = StudySpec::from_toml_str(STUDY)?;
    spec.validate()?;
    let base = spec.base_model(Path::new("."))?;
    // no journal, no progress bar: `()` listens to nothing
    let searched = optimise::search(&spec, &base, None, &());
    let report = searched.conclude(&())?;
    vamp::report::optimise::write(out, &file, &report)?;
    for line in vamp::report::optimise::summary(&report, out) {
        say!("{line}");
    }
    say!("results in {}", out.display());
    Ok(())
}
