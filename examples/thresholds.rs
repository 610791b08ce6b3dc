//! Tune the controller threshold of one mechanism from Rust: a small
//! threshold study run through the library, its report written to a folder.
//!
//! `cargo run --release --example thresholds -- /tmp/vamp-thresholds`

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
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "/tmp/vamp-thresholds".into());
    let spec = ThresholdStudy::from_toml_str(STUDY)?;
    let models = spec.validate()?;
    // no journal, no progress bar: `()` listens to nothing
    let report = thresholds::run(&spec, &models, None, &())?;
    std::fs::create_dir_all(&out)?;
    vamp::report::thresholds::write(std::path::Path::new(&out), &report)?;
    for line in vamp::report::thresholds::summary(&report) {
        println!("{line}");
    }
    println!("results in {out}");
    Ok(())
}
