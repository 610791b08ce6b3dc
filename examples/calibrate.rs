//! Search an assumed parameter for a value under which the paper's
//! thresholds and claims come out, from Rust: a tiny calibration (an outer
//! search over the assumption, each point tuning the controller threshold
//! of both mechanisms and running the six cases) through the library, its
//! report written to a folder.
//!
//! `cargo run --release --example calibrate -- [DIR]` (default: `vamp-calibrate` in
//! the system's temporary folder)

#[macro_use]
mod common;

use vamp::study::calibrate::{self, CalibrationStudy};

const STUDY: &str = r#"
[study]
name = "example-calibrate"
seed = 5
budget = 4                   # outer evaluations

[base]
set = ["simulation.duration=2.0"]

[[mechanism]]
name = "inertia-free"
case = "inertia-free-control"
paper = 0.16

[[mechanism]]
name = "inertial"
case = "inertial-control"
paper = 0.12

[[variable]]
key = "generator.k_phi"
min = 0.5
max = 2.0
log = true

[optimiser]
method = "golden-section"

[tuning]
min = 0.05
max = 0.40
coarse = 4
budget = 2

[region]
points = 3                   # a slice through the best set
sweep = 5                    # each threshold at the best set
"#;

fn main() -> anyhow::Result<()> {
    common::finish(run())
}

fn run() -> anyhow::Result<()> {
    let out = common::out_dir("vamp-calibrate");
    let spec = CalibrationStudy::from_toml_str(STUDY)?;
    let controls = spec.validate()?;
    // no inner or outer journal, no progress bar: `()` listens to nothing
    let report = calibrate::run(&spec, controls, None, None, &())?;
    std::fs::create_dir_all(&out)?;
    vamp::report::calibrate::write(&out, &report)?;
    for line in vamp::report::calibrate::summary(&report) {
        say!("{line}");
    }
    say!("results in {}", out.display());
    Ok(())
}
