//! Run one paper case and print its scores: the smallest use of the library.
//!
//! `cargo run --release --example paper_case -- inertial-control [REPEATS] [KEY=VALUE ...] [--scores-only]`
//!
//! Any `KEY=VALUE` overrides a model key, as `vamp simulate --set` does (for
//! example `solver.reduction="modal"`); REPEATS runs the case that many
//! times (for timing) and reports the last; `--scores-only` runs it as a
//! study does (`RunOptions::scores_only`).

#[macro_use]
mod common;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    common::finish(run())
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args
        .first()
        .cloned()
        .unwrap_or_else(|| "inertial-control".into());
    let mut repeats = 1;
    let mut sets: Vec<&str> = Vec::new();
    let mut opts = vamp::sim::RunOptions::default();
    for a in args.iter().skip(1) {
        if a == "--scores-only" {
            opts.scores_only = true;
        } else if a.contains('=') {
            sets.push(a);
        } else {
            repeats = a.parse().map_err(|_| {
                format!("`{a}` is neither a repeat count, KEY=VALUE nor --scores-only")
            })?;
        }
    }
    let model = vamp::cases::case(&name)?.with_overrides(&sets)?;
    let mut run = vamp::sim::simulate_with(&model, opts)?;
    for _ in 1..repeats {
        run = vamp::sim::simulate_with(&model, opts)?;
    }
    let s = &run.summary;
    say!(
        "{name}: status {:?}, decay_rate_energy {:?} 1/s, settling_time {:?} s, min_reach_margin {:.5} m, {} steps, energy audit {:.2e} of E(0), {:.2} ms",
        s.status,
        s.decay_rate_energy,
        s.settling_time,
        s.min_reach_margin,
        s.steps,
        s.energy_audit_residual,
        s.wall_time_s * 1e3
    );
    Ok(())
}
