//! The frequency response of a design from Rust: a short band of harmonic
//! forces, each simulated from rest through the library beside the linear
//! response, the table, figure and README written to a folder.
//!
//! `cargo run --release --example frf -- [DIR]` (default: `vamp-frf` in
//! the system's temporary folder)

#[macro_use]
mod common;

use std::path::Path;
use std::time::Instant;
use vamp::study::evaluate::Evaluator;
use vamp::study::frf::{self, FrfStudy};

const STUDY: &str = r#"
[study]
name = "example-frf"

[base]
case = "inertial-resistor"

[frf]
f_min = 2.0
f_max = 10.0
points = 6
log = true
amplitude = 0.05    # N
# far shorter than a real study's 14 s: the transient from rest has not died
# out yet, so the simulated amplitudes sit above the linear ones (with 14 s
# they meet)
settle_s = 1.5      # s from rest before the window
window_s = 1.0      # s over which the steady amplitude is measured
"#;

fn main() -> anyhow::Result<()> {
    common::finish(run())
}

fn run() -> anyhow::Result<()> {
    let out = common::out_dir("vamp-frf");
    let out = out.as_path();
    std::fs::create_dir_all(out)?;
    // the study beside its results, so that the README's command reruns it
    let file = out.join("study.toml");
    std::fs::write(&file, STUDY)?;
    let fs: FrfStudy = vamp::config::from_toml_str(STUDY)?;
    fs.validate()?;
    // the study an evaluator runs: the frequency its one variable, the force on from rest
    let spec = fs.as_spec();
    let base = spec.base_model(Path::new("."))?;
    let freqs = fs.frequencies();
    let start = Instant::now();
    // no journal
    let ev = Evaluator::new(&spec, base, None);
    let points = frf::run(&ev, &freqs);
    let wall = start.elapsed().as_secs_f64();
    let threads = rayon::current_num_threads();
    vamp::report::frf::write(out, &file, &fs, &spec, &points, wall, threads)?;
    say!(
        "{}: {} frequencies in {wall:.1} s on {threads} threads",
        spec.study.name,
        points.len(),
    );
    let steady = |p: &frf::FrfPoint| {
        p.evaluation
            .scores
            .get("steady_amplitude_m")
            .copied()
            .flatten()
    };
    if let Some((p, a)) = points
        .iter()
        .filter_map(|p| steady(p).map(|a| (p, a)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
    {
        say!(
            "largest steady amplitude {a:.3e} m at {:.2} Hz (linear {:.3e} m)",
            p.frequency_hz,
            p.linear_amplitude_m.unwrap_or(f64::NAN)
        );
    }
    say!("results in {}", out.display());
    Ok(())
}
