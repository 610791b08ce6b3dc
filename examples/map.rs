//! Map a design over two of its variables from Rust: a small grid simulated
//! through the library beside the finer modal map of its first coupled
//! mode, the maps, heat maps and README written to a folder.
//!
//! `cargo run --release --example map -- [DIR]` (default: `vamp-map` in
//! the system's temporary folder)

#[macro_use]
mod common;

use std::path::Path;
use std::time::Instant;
use vamp::study::evaluate::Evaluator;
use vamp::study::map::{axes, modal_map, simulate_map};
use vamp::study::StudySpec;

const STUDY: &str = r#"
[study]
name = "example-map"
budget = 1

[base]
case = "inertial-resistor"
set = ["simulation.duration=2.0"]

[[variable]]
key = "generator.resistance"
min = 0.1
max = 100.0
log = true

[[variable]]
key = "mechanism.l2"
min = 0.2205
max = 0.2320

[objective]
score = "decay_rate_energy"
robust = "none"

[[constraint]]
score = "min_reach_margin"
min = 0.0005

[[constraint]]
score = "peak_current_a"
max = 0.252
"#;

/// Simulated points per axis; the modal map takes `4 n - 3`, as the command does.
const POINTS: usize = 4;

fn main() -> anyhow::Result<()> {
    common::finish(run())
}

fn run() -> anyhow::Result<()> {
    let out = common::out_dir("vamp-map");
    let out = out.as_path();
    std::fs::create_dir_all(out)?;
    // the study beside its results, so that the README's command reruns it
    let file = out.join("study.toml");
    std::fs::write(&file, STUDY)?;
    let spec = StudySpec::from_toml_str(STUDY)?;
    spec.validate()?;
    let base = spec.base_model(Path::new("."))?;
    let (ix, iy) = axes(&spec.variables, "generator.resistance", "mechanism.l2")?;
    let (n, m) = (POINTS, 4 * POINTS - 3);
    let start = Instant::now();
    // no journal; the other variables (none here) at the base
    let ev = Evaluator::new(&spec, base, None);
    let sim = simulate_map(&ev, ix, iy, n, &[]);
    let sim_wall = start.elapsed().as_secs_f64();
    let modal = modal_map(&ev, ix, iy, m, &[]);
    let wall = start.elapsed().as_secs_f64();
    let threads = rayon::current_num_threads();
    vamp::report::map::write(
        out,
        &vamp::report::map::MapView {
            study: &file,
            spec: &spec,
            sim: &sim,
            modal: &modal,
            n,
            m,
            at: None,
            wall,
            sim_wall,
            threads,
        },
    )?;
    say!(
        "{}: {} simulated points and {} modal analyses in {wall:.1} s on {threads} threads",
        spec.study.name,
        n * n,
        m * m,
    );
    say!("results in {}", out.display());
    Ok(())
}
