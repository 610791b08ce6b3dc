//! Tune the controller threshold of one mechanism from Rust: a small
//! threshold study run through the library, its report written to a folder.
//!
//! `cargo run --release --example thresholds -- [DIR]` (default: `vamp-thresholds` in
//! the system's temporary folder)

#[macro_use]
mod common;

use vamp::study::thresholds::{self, ThresholdStudy};

const STUDY: &str = r#"
[study]
name = "example-thresholds"
seed = 1

[base]
set = ["simulation.duration=2.0"]

[[mechanism]]
name = "inertial"
case = "inertial-control"
paper = 0.12

[tuning]
min = 0.05
max = 0.45
coarse = 4
budget = 2

[sweep]
points = 5
"#;

fn main() -> anyhow::Result<()> {
    common::finish(run())
}

fn run() -> anyhow::Result<()> {
    let out = common::out_dir("vamp-thresholds");
    let spec = ThresholdStudy::from_toml_str(STUDY)?;
    let models = spec.validate()?;
    // no journal, no progress bar: `()` listens to nothing
    let report = thresholds::run(&spec, &models, None, &())?;
    std::fs::create_dir_all(&out)?;
    vamp::report::thresholds::write(&out, &report)?;
    for line in vamp::report::thresholds::summary(&report) {
        say!("{line}");
    }
    say!("results in {}", out.display());
    Ok(())
}
