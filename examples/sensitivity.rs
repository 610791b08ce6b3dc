//! Rank the variables of a design by their effect on its scores from Rust: a
//! small Morris study run through the library, its indices, figures and
//! README written to a folder.
//!
//! `cargo run --release --example sensitivity -- [DIR]` (default: `vamp-sensitivity` in
//! the system's temporary folder)

#[macro_use]
mod common;

use std::path::Path;
use vamp::study::sensitivity::run as sensitivity;
use vamp::study::StudySpec;

const STUDY: &str = r#"
[study]
name = "example-sensitivity"
seed = 3

[base]
case = "inertial-resistor"
set = ["simulation.duration=2.0"]

[[variable]]
key = "generator.resistance"
min = 2.0
max = 30.0
log = true

[[variable]]
key = "generator.k_phi"
min = 0.8
max = 1.2

[[variable]]
key = "mechanism.l2"
min = 0.2205
max = 0.2300

[objective]
score = "decay_rate_energy"

[[constraint]]
score = "min_reach_margin"
min = 0.0005

[sensitivity]
method = "morris"

[sensitivity.morris]
trajectories = 4
levels = 4
bootstrap = 200
"#;

fn main() -> anyhow::Result<()> {
    common::finish(run())
}

fn run() -> anyhow::Result<()> {
    let out = common::out_dir("vamp-sensitivity");
    let out = out.as_path();
    std::fs::create_dir_all(out)?;
    // the study beside its results, so that the README's command reruns it
    let file = out.join("study.toml");
    std::fs::write(&file, STUDY)?;
    let spec = StudySpec::from_toml_str(STUDY)?;
    spec.validate()?;
    let base = spec.base_model(Path::new("."))?;
    // no --method and no --at: the study's own method at its own base
    let plan = sensitivity::plan(spec, base, &file, None, None)?;
    let command = format!(
        "cargo run --release --example sensitivity -- {}",
        out.display()
    );
    // no journal, no progress bar: `()` listens to nothing
    let (mut report, records) =
        sensitivity::run(&plan, &file.display().to_string(), command, None, &());
    for warning in vamp::report::sensitivity::write(out, &mut report, &plan.nominal, &records)? {
        eprintln!("{warning}");
    }
    for line in vamp::report::sensitivity::summary(&report) {
        say!("{line}");
    }
    say!("results in {}", out.display());
    Ok(())
}
